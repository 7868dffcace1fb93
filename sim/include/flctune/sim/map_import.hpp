// ROS map_server maps (YAML + PGM or PNG) -> box obstacles.
//
// Model (map_server's trinary mode, http://wiki.ros.org/map_server)
//   YAML keys: image (path relative to the YAML file), resolution (m/cell,
//   > 0), origin [x, y, yaw] (pose of the LOWER-LEFT pixel's corner),
//   negate (0/1), occupied_thresh, free_thresh (in [0, 1], free < occupied),
//   mode (only "trinary" is accepted; default). Other keys are errors.
//   Pixel value v in [0, maxval], scaled to 8 bits as v * 255 / maxval:
//     p = (255 - v) / 255  (negate = 0)   or   p = v / 255  (negate = 1)
//     p > occupied_thresh -> occupied; p < free_thresh -> free; else unknown.
//   Pixels with alpha < 255 (PNG) are unknown, as in map_server.
//   Image row 0 is the TOP of the map: pixel (col, row) covers
//     x in origin.x + [col, col + 1] * resolution
//     y in origin.y + [H - 1 - row, H - row] * resolution    (before the yaw)
//   Occupied cells (and unknown ones when `unknown_is_occupied`) are merged
//   into few axis-aligned boxes by greedy maximal rectangles: scanning rows
//   from the top, each unmerged cell grows right as far as it can, then down
//   while the whole row span is available. The boxes cover exactly the
//   occupied cells (no cell twice). A nonzero origin yaw rotates every box
//   about the origin point.
//
// Default for unknown cells: OCCUPIED. Unknown space in a SLAM map is mostly
// outside the walls or unseen; treating it as free would let paths (and the
// shortest-path reference) leak through holes in the map.
//
// Image formats: PGM P5 (binary) and P2 (ASCII), maxval 1..65535, '#'
// comments in the header; PNG (8 or 16 bit, gray, gray+alpha, RGB, RGBA;
// colour is converted to gray by libpng's simplified API).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "flctune/sim/scenario.hpp"

namespace flctune::sim {

struct MapImportOptions {
  bool unknown_is_occupied = true;  // see above
  std::int64_t max_pixels = 16'000'000;  // refuse bigger images; >= 1
};

// A grey image, 8-bit values after scaling to 0..255; row 0 is the top.
struct GrayImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> value;  // row-major, width * height
  std::vector<std::uint8_t> alpha;  // empty, or width * height (255 = opaque)
};

// The parsed YAML (resolved image path).
struct MapMetadata {
  std::string image_path;     // resolved against the YAML's folder
  double resolution_m = 0.0;  // > 0
  Pose2 origin;
  bool negate = false;
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
};

// Throws flctune::ParseError "file:line: message" for a bad magic number,
// bad or missing width/height/maxval (maxval must be 1..65535), a value above
// maxval (P2), truncated pixel data, an image larger than max_pixels.
GrayImage ReadPgm(const std::string& path, std::int64_t max_pixels = 16'000'000);
GrayImage ParsePgm(const std::string& bytes, const std::string& file, std::int64_t max_pixels = 16'000'000);
// Throws ParseError(path, 0, libpng's message) for a file libpng cannot read.
// iCCP, zTXt and iTXt chunks are skipped unread (libpng would inflate them
// whole before the pixel limit is checked), and a chunk longer than the rest
// of the file is refused before libpng allocates it.
GrayImage ReadPng(const std::string& path, std::int64_t max_pixels = 16'000'000);

// Throws ParseError for a missing `image` or `resolution`, an unknown key, a
// resolution <= 0 or not a number, an origin that is not [x, y, yaw],
// thresholds outside [0, 1] or free_thresh >= occupied_thresh.
MapMetadata ParseMapYaml(const std::string& text, const std::string& file);

struct MapCells {
  int width = 0, height = 0;
  std::vector<std::uint8_t> occupied;  // row-major, row 0 = top; 1 = obstacle (after the unknown policy)
};
MapCells ClassifyCells(const GrayImage& image, const MapMetadata& meta, const MapImportOptions& options);

// Greedy maximal rectangles over occupied cells: {col, row, cols, rows}, row 0 = top.
struct CellRect {
  int col = 0, row = 0, cols = 0, rows = 0;
};
std::vector<CellRect> MergeCells(const MapCells& cells);

struct ImportedMap {
  MapMetadata meta;
  int width = 0, height = 0;      // pixels
  std::vector<Obstacle> obstacles;  // kBox, one per merged rectangle
  Vec2 min_corner, max_corner;    // the image's extent in world metres (axis-aligned bounds when yawed)
};

// Reads the YAML and its image (by extension: .pgm or .png).
ImportedMap ImportMap(const std::string& yaml_path, const MapImportOptions& options = {});

}  // namespace flctune::sim
