#include "flctune/sim/map_import.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "flctune/base/error.hpp"
#include "flctune/sim/grid.hpp"

namespace flctune::sim {
namespace {

std::string Fixture(const std::string& name) { return std::string(FLCTUNE_FIXTURES_DIR) + "/sim/scenarios/" + name; }

// The 4 x 3 fixture (row 0 = top; # occupied, ? unknown, . free):
//   # # . .
//   # # . ?
//   . . . #
// at 0.5 m/cell, origin (1, 2).
void ExpectBox(const Obstacle& o, double x, double y, double hw, double hh) {
  EXPECT_EQ(o.shape, Obstacle::Shape::kBox);
  EXPECT_NEAR(o.pose.x_m, x, 1e-12);
  EXPECT_NEAR(o.pose.y_m, y, 1e-12);
  EXPECT_NEAR(o.half_width_m, hw, 1e-12);
  EXPECT_NEAR(o.half_height_m, hh, 1e-12);
  EXPECT_EQ(o.pose.yaw_rad, 0.0);
}

class TinyMap : public ::testing::TestWithParam<const char*> {};

TEST_P(TinyMap, UnknownOccupiedGivesTwoExactBoxes) {
  const ImportedMap m = ImportMap(Fixture(GetParam()));
  EXPECT_EQ(m.width, 4);
  EXPECT_EQ(m.height, 3);
  ASSERT_EQ(m.obstacles.size(), 2u);
  ExpectBox(m.obstacles[0], 1.5, 3.0, 0.5, 0.5);     // cols 0-1, rows 0-1
  ExpectBox(m.obstacles[1], 2.75, 2.5, 0.25, 0.5);   // col 3, rows 1-2 (unknown + occupied)
  EXPECT_DOUBLE_EQ(m.min_corner.x_m, 1.0);
  EXPECT_DOUBLE_EQ(m.min_corner.y_m, 2.0);
  EXPECT_DOUBLE_EQ(m.max_corner.x_m, 3.0);
  EXPECT_DOUBLE_EQ(m.max_corner.y_m, 3.5);
}

TEST_P(TinyMap, UnknownFreeLeavesTheOccupiedPixelOnly) {
  MapImportOptions o;
  o.unknown_is_occupied = false;
  const ImportedMap m = ImportMap(Fixture(GetParam()), o);
  ASSERT_EQ(m.obstacles.size(), 2u);
  ExpectBox(m.obstacles[0], 1.5, 3.0, 0.5, 0.5);
  ExpectBox(m.obstacles[1], 2.75, 2.25, 0.25, 0.25);
}

INSTANTIATE_TEST_SUITE_P(Formats, TinyMap,
                         ::testing::Values("tiny_p5.yaml", "tiny_p2.yaml", "tiny_png.yaml",
                                           // YAML forms (yaml-cpp): block-list origin, flow map, negated image
                                           "tiny_block_origin.yaml", "tiny_flow_map.yaml", "tiny_negated.yaml"));

TEST(MapImport, YamlFormsGiveTheSameMetadataAndGrid) {
  const MapMetadata flow = ParseMapYaml("image: a.pgm\nresolution: 0.5\norigin: [1, 2, 0.5]\n", "flow.yaml");
  const MapMetadata block =
      ParseMapYaml("image: 'a.pgm'\nresolution: 0.5\norigin:\n  - 1\n  - 2\n  - 0.5  # yaw\n", "block.yaml");
  EXPECT_EQ(flow.image_path, block.image_path);
  EXPECT_EQ(flow.origin.x_m, block.origin.x_m);
  EXPECT_EQ(flow.origin.y_m, block.origin.y_m);
  EXPECT_EQ(flow.origin.yaw_rad, block.origin.yaw_rad);
  EXPECT_EQ(block.origin.yaw_rad, 0.5);
  const ImportedMap a = ImportMap(Fixture("tiny_p5.yaml")), b = ImportMap(Fixture("tiny_block_origin.yaml")),
                    c = ImportMap(Fixture("tiny_negated.yaml"));
  ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
  ASSERT_EQ(a.obstacles.size(), c.obstacles.size());
  for (std::size_t i = 0; i < a.obstacles.size(); ++i) {
    EXPECT_EQ(a.obstacles[i].pose.x_m, b.obstacles[i].pose.x_m);
    EXPECT_EQ(a.obstacles[i].pose.x_m, c.obstacles[i].pose.x_m);
    EXPECT_EQ(a.obstacles[i].half_width_m, c.obstacles[i].half_width_m);
  }
}

TEST(MapImport, PgmAndPngDecodeTheSamePixels) {
  const GrayImage p5 = ReadPgm(Fixture("tiny_p5.pgm"));
  const GrayImage png = ReadPng(Fixture("tiny.png"));
  EXPECT_EQ(p5.value, png.value);
  EXPECT_EQ(p5.value, (std::vector<std::uint8_t>{0, 0, 255, 255, 0, 0, 255, 128, 255, 255, 255, 0}));
  const GrayImage p2 = ReadPgm(Fixture("tiny_p2.pgm"));
  EXPECT_EQ(p2.value[7], 136);  // 8 of maxval 15, rounded
  // The same image with zTXt, iTXt and iCCP chunks, which are skipped.
  EXPECT_EQ(ReadPng(Fixture("tiny_with_text.png")).value, png.value);
}

TEST(MapImport, NegateAndThresholds) {
  GrayImage img;
  img.width = 3;
  img.height = 1;
  img.value = {0, 100, 255};
  MapMetadata meta;
  meta.resolution_m = 1.0;
  MapImportOptions free_unknown;
  free_unknown.unknown_is_occupied = false;
  // p = (255 - v) / 255: 1.0, 0.61 (unknown), 0.0.
  EXPECT_EQ(ClassifyCells(img, meta, free_unknown).occupied, (std::vector<std::uint8_t>{1, 0, 0}));
  EXPECT_EQ(ClassifyCells(img, meta, MapImportOptions{}).occupied, (std::vector<std::uint8_t>{1, 1, 0}));
  meta.negate = true;  // p = v / 255
  EXPECT_EQ(ClassifyCells(img, meta, free_unknown).occupied, (std::vector<std::uint8_t>{0, 0, 1}));
  // Transparent pixels are unknown.
  meta.negate = false;
  img.alpha = {255, 255, 0};
  EXPECT_EQ(ClassifyCells(img, meta, MapImportOptions{}).occupied, (std::vector<std::uint8_t>{1, 1, 1}));
}

TEST(MergeCells, CoversEveryOccupiedCellExactlyOnce) {
  MapCells c;
  c.width = 7;
  c.height = 5;
  c.occupied = {1, 1, 1, 0, 1, 1, 0,  //
                1, 1, 1, 0, 1, 1, 0,  //
                0, 1, 0, 0, 0, 0, 1,  //
                1, 1, 1, 1, 1, 1, 1,  //
                0, 0, 0, 0, 0, 0, 1};
  const std::vector<CellRect> rects = MergeCells(c);
  std::vector<int> cover(c.occupied.size(), 0);
  for (const CellRect& r : rects) {
    for (int y = r.row; y < r.row + r.rows; ++y) {
      for (int x = r.col; x < r.col + r.cols; ++x) ++cover[static_cast<std::size_t>(y) * c.width + x];
    }
  }
  for (std::size_t i = 0; i < cover.size(); ++i) EXPECT_EQ(cover[i], c.occupied[i]) << i;
  EXPECT_EQ(rects.size(), 6u);  // 3x2, 2x2, (1,2), (6,2)-(6,4) column... greedy result
}

TEST(MapImport, YawedOriginRotatesBoxesAboutTheOrigin) {
  const ImportedMap m = ImportMap(Fixture("tiny_yaw.yaml"));
  ASSERT_EQ(m.obstacles.size(), 2u);
  // Local centre (0.5, 1.0) turned by 90 deg about (1, 2): (0.0, 2.5).
  EXPECT_NEAR(m.obstacles[0].pose.x_m, 0.0, 1e-12);
  EXPECT_NEAR(m.obstacles[0].pose.y_m, 2.5, 1e-12);
  EXPECT_NEAR(m.obstacles[0].pose.yaw_rad, 1.5707963267948966, 1e-15);
  // Local (1.75, 0.5) -> (0.5, 3.75).
  EXPECT_NEAR(m.obstacles[1].pose.x_m, 0.5, 1e-12);
  EXPECT_NEAR(m.obstacles[1].pose.y_m, 3.75, 1e-12);
  // The extent bounds the turned image: x in [-0.5, 1], y in [2, 4].
  EXPECT_NEAR(m.min_corner.x_m, -0.5, 1e-12);
  EXPECT_NEAR(m.max_corner.y_m, 4.0, 1e-12);
}

struct BadMap {
  const char* file;
  int line;
  const char* message_part;
};

class MapBadInput : public ::testing::TestWithParam<BadMap> {};

TEST_P(MapBadInput, GivesFileLineMessage) {
  const BadMap& c = GetParam();
  try {
    const std::string path = Fixture(c.file);
    if (path.size() > 5 && path.substr(path.size() - 5) == ".yaml") {
      ImportMap(path);
    } else if (path.substr(path.size() - 4) == ".png") {
      ReadPng(path);
    } else {
      ReadPgm(path);
    }
    FAIL() << "expected ParseError for " << c.file;
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), c.line) << e.what();
    EXPECT_NE(std::string(e.what()).find(c.message_part), std::string::npos) << e.what();
    // The file at fault: the image for an image error reached through a YAML.
    const std::string stem = std::filesystem::path(c.file).stem().string();
    EXPECT_NE(std::string(e.what()).find(stem), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Corpus, MapBadInput,
    ::testing::Values(BadMap{"bad_magic.pgm", 1, "magic number 'P6'"},
                      BadMap{"bad_truncated.pgm", 5, "pixel data truncated"},
                      BadMap{"bad_maxval.pgm", 3, "maxval = 70000; must be in [1, 65535]"},
                      BadMap{"bad_maxval_zero.pgm", 3, "maxval = 0"},
                      BadMap{"bad_value_above_maxval.pgm", 4, "pixel value 16 exceeds maxval 15"},
                      BadMap{"bad_png.png", 0, "PNG: "},
                      // fuzz_png: 65 bytes declaring a 1.7 GB chunk (libpng allocated it: 23 s, 1.7 GB).
                      BadMap{"bad_png_huge_chunk.png", 0,
                             "chunk 'zTXt' at byte 33 declares 1766015824 bytes of data, more than the 20 left"},
                      BadMap{"bad_missing_image.yaml", 3, "missing key 'image'"},
                      BadMap{"bad_resolution.yaml", 2, "resolution = -0.05; must be > 0"},
                      BadMap{"bad_resolution_text.yaml", 2, "resolution: 'fine' is not a number"},
                      BadMap{"bad_origin.yaml", 3, "origin: expected 3 numbers"},
                      BadMap{"bad_key.yaml", 3, "unknown key 'occupied_tresh'"},
                      BadMap{"bad_truncated.yaml", 5, "bad_truncated.pgm:5: PGM: pixel data truncated"},
                      BadMap{"bad_yaml_syntax.yaml", 4, "YAML: "},
                      BadMap{"bad_origin_scalar.yaml", 3, "origin: expected [x, y, yaw]"}));

TEST(MapImport, OversizedImagesAreRefused) {
  EXPECT_THROW(ParsePgm("P5 100000 100000 255\n", "huge.pgm"), ParseError);
  EXPECT_THROW(ParsePgm("P2 2 2 255 1 2 3", "short.pgm"), ParseError);
  EXPECT_THROW(ParsePgm("", "empty.pgm"), ParseError);
  EXPECT_THROW(ReadPgm(Fixture("does_not_exist.pgm")), ParseError);
}

std::string Shared(const std::string& rel) { return std::string(FLCTUNE_SHARED_DATA_DIR) + "/" + rel; }

TEST(SharedMaps, PlaygroundAndMazeLoadIntoFewBoxes) {
  if (!std::filesystem::is_directory(Shared("maps"))) GTEST_SKIP() << "no " << Shared("maps");
  const ImportedMap pg = ImportMap(Shared("maps/playground.yaml"));
  EXPECT_EQ(pg.width, 231);
  EXPECT_EQ(pg.height, 194);
  EXPECT_NEAR(pg.min_corner.x_m, -6.9, 1e-9);
  EXPECT_NEAR(pg.max_corner.y_m, -5.9 + 194 * 0.05, 1e-9);
  EXPECT_GT(pg.obstacles.size(), 10u);
  EXPECT_LT(pg.obstacles.size(), 1000u);  // merged: far fewer boxes than occupied cells
  const ImportedMap maze = ImportMap(Shared("maps/maze.yaml"));
  EXPECT_EQ(maze.width, 200);
  EXPECT_EQ(maze.height, 200);
  EXPECT_LT(maze.obstacles.size(), 1000u);
  // A straight stretch of the maze's outer wall is one box, not 200 cells.
  const double longest = std::max_element(maze.obstacles.begin(), maze.obstacles.end(),
                                          [](const Obstacle& a, const Obstacle& b) {
                                            return std::max(a.half_width_m, a.half_height_m) <
                                                   std::max(b.half_width_m, b.half_height_m);
                                          })
                             ->half_width_m;
  EXPECT_GT(2 * std::max(longest, 0.0), 1.0);
}

}  // namespace
}  // namespace flctune::sim
