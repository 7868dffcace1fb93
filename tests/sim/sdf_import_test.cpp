#include "flctune/sim/sdf_import.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "flctune/base/error.hpp"
#include "flctune/sim/grid.hpp"

namespace flctune::sim {
namespace {

std::string Fixture(const std::string& name) { return std::string(FLCTUNE_FIXTURES_DIR) + "/sim/scenarios/" + name; }

bool HasWarning(const SdfWorld& w, const std::string& part) {
  for (const std::string& s : w.warnings) {
    if (s.find(part) != std::string::npos) return true;
  }
  return false;
}

TEST(SdfImport, RotatedBoxModelPose) {
  const SdfWorld w = ImportSdfWorld(Fixture("box.sdf"));
  EXPECT_EQ(w.world_name, "box_world");
  ASSERT_EQ(w.obstacles.size(), 1u);  // the ground plane is not an obstacle
  EXPECT_TRUE(w.warnings.empty());
  const Obstacle& b = w.obstacles[0];
  EXPECT_EQ(b.shape, Obstacle::Shape::kBox);
  EXPECT_NEAR(b.pose.x_m, 3.0, 1e-12);
  EXPECT_NEAR(b.pose.y_m, 4.0, 1e-12);
  EXPECT_NEAR(b.pose.yaw_rad, M_PI / 2, 1e-12);
  EXPECT_NEAR(b.half_width_m, 1.0, 1e-12);
  EXPECT_NEAR(b.half_height_m, 0.5, 1e-12);
  // Rotated: it extends 0.5 m along x and 1 m along y.
  EXPECT_NEAR(w.min_corner.x_m, 2.5, 1e-12);
  EXPECT_NEAR(w.max_corner.y_m, 5.0, 1e-12);
}

TEST(SdfImport, Cylinder) {
  const SdfWorld w = ImportSdfWorld(Fixture("cylinder.sdf"));
  ASSERT_EQ(w.obstacles.size(), 1u);
  EXPECT_EQ(w.obstacles[0].shape, Obstacle::Shape::kCircle);
  EXPECT_DOUBLE_EQ(w.obstacles[0].pose.x_m, -1.5);
  EXPECT_DOUBLE_EQ(w.obstacles[0].pose.y_m, 2.5);
  EXPECT_DOUBLE_EQ(w.obstacles[0].radius_m, 0.25);
}

TEST(SdfImport, NestedPosesCompose) {
  const SdfWorld w = ImportSdfWorld(Fixture("nested.sdf"));
  ASSERT_EQ(w.obstacles.size(), 2u);
  const Obstacle& box = w.obstacles[0];
  EXPECT_NEAR(box.pose.x_m, 0.0, 1e-12);
  EXPECT_NEAR(box.pose.y_m, 2.0, 1e-12);
  EXPECT_NEAR(std::abs(box.pose.yaw_rad), M_PI, 1e-12);
  EXPECT_NEAR(box.half_width_m, 0.2, 1e-12);
  EXPECT_NEAR(box.half_height_m, 0.1, 1e-12);
  const Obstacle& cyl = w.obstacles[1];
  EXPECT_EQ(cyl.shape, Obstacle::Shape::kCircle);
  EXPECT_NEAR(cyl.pose.x_m, -2.0, 1e-12);
  EXPECT_NEAR(cyl.pose.y_m, 0.0, 1e-12);
}

TEST(SdfImport, MeshesIncludesAndHighGeometryAreSkippedWithWarningsStateIgnored) {
  const SdfWorld w = ImportSdfWorld(Fixture("mesh_state.sdf"));
  // Only the shelf side: the mesh and the 1.2 m-high top are skipped.
  ASSERT_EQ(w.obstacles.size(), 1u);
  EXPECT_NEAR(w.obstacles[0].pose.x_m, 5.45, 1e-12);  // the <world><model> pose, not <state>'s (-50, -50)
  EXPECT_NEAR(w.obstacles[0].pose.y_m, 5.0, 1e-12);
  ASSERT_EQ(w.warnings.size(), 3u);
  EXPECT_TRUE(HasWarning(w, "model://dumpster/meshes/dumpster.dae"));
  EXPECT_TRUE(HasWarning(w, "model://sun"));
  EXPECT_TRUE(HasWarning(w, "collision 'top'"));
  // Warnings are located.
  EXPECT_TRUE(HasWarning(w, "mesh_state.sdf:8: model 'dumpster'")) << w.warnings[1];
}

TEST(SdfImport, TiltedBoxFootprintBoundsTheProjection) {
  // A 2 x 0.2 x 0.2 bar pitched by 90 deg stands upright: its footprint is 0.2 x 0.2.
  const std::string text =
      "<sdf><world name='w'><model name='m'><pose>0 0 1 0 1.5707963267948966 0</pose><link name='l'>"
      "<collision name='c'><geometry><box><size>2 0.2 0.2</size></box></geometry></collision>"
      "</link></model></world></sdf>";
  const SdfWorld w = ParseSdfWorld(text, "inline.sdf");
  ASSERT_EQ(w.obstacles.size(), 1u);
  const Obstacle& o = w.obstacles[0];
  EXPECT_NEAR(2 * std::max(o.half_width_m, o.half_height_m), 0.2, 1e-9);
  EXPECT_NEAR(2 * std::min(o.half_width_m, o.half_height_m), 0.2, 1e-9);
}

TEST(SdfImport, PoseDegreesAndRelativeTo) {
  // SDF 1.7+: degrees="true" gives the angles in degrees (45 deg, not 45 rad);
  // relative_to naming the default frame changes nothing.
  auto world = [](const std::string& model_pose, const std::string& link_pose) {
    return "<sdf version='1.7'><world name='w'><model name='m'>" + model_pose + "<link name='l'>" + link_pose +
           "<collision name='c'><geometry><box><size>1 0.5 1</size></box></geometry></collision>"
           "</link></model></world></sdf>";
  };
  const SdfWorld deg = ParseSdfWorld(world("<pose degrees='true'>1 2 0 0 0 45</pose>", ""), "deg.sdf");
  const SdfWorld rad = ParseSdfWorld(world("<pose>1 2 0 0 0 0.78539816339744828</pose>", ""), "rad.sdf");
  ASSERT_EQ(deg.obstacles.size(), 1u);
  EXPECT_NEAR(deg.obstacles[0].pose.yaw_rad, 0.78539816339744828, 1e-15);
  EXPECT_NEAR(deg.obstacles[0].pose.yaw_rad, rad.obstacles[0].pose.yaw_rad, 1e-15);
  const SdfWorld rel = ParseSdfWorld(
      world("<pose relative_to='world'>1 2 0 0 0 0.5</pose>", "<pose relative_to='m'>0.5 0 0 0 0 0</pose>"), "rel.sdf");
  const SdfWorld plain = ParseSdfWorld(world("<pose>1 2 0 0 0 0.5</pose>", "<pose>0.5 0 0 0 0 0</pose>"), "plain.sdf");
  EXPECT_EQ(rel.obstacles[0].pose.x_m, plain.obstacles[0].pose.x_m);
  EXPECT_EQ(rel.obstacles[0].pose.yaw_rad, plain.obstacles[0].pose.yaw_rad);
  // Other frames and formats are refused with file:line, never read as radians in the wrong frame.
  try {
    ParseSdfWorld(world("", "\n<pose relative_to='other_link'>0 0 0 0 0 0</pose>"), "other.sdf");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 2) << e.what();
    EXPECT_NE(std::string(e.what()).find("relative_to='other_link' is not supported"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ParseSdfWorld(world("<pose degrees='yes'>0 0 0 0 0 1</pose>", ""), "x.sdf"), ParseError);
  EXPECT_THROW(ParseSdfWorld(world("<pose rotation_format='quat_xyzw'>0 0 0 0 0 0 1</pose>", ""), "x.sdf"), ParseError);
}

struct BadSdf {
  const char* file;
  int line;
  const char* message_part;
};

class SdfBadInput : public ::testing::TestWithParam<BadSdf> {};

TEST_P(SdfBadInput, GivesFileLineMessage) {
  const BadSdf& c = GetParam();
  try {
    ImportSdfWorld(Fixture(c.file));
    FAIL() << "expected ParseError for " << c.file;
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), c.line) << e.what();
    EXPECT_NE(std::string(e.what()).find(c.message_part), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(std::string(c.file) + ":" + std::to_string(c.line) + ": "),
              std::string::npos)
        << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Corpus, SdfBadInput,
    ::testing::Values(BadSdf{"bad_unclosed.sdf", 9, "mismatched end tag </world>: expected </model>"},
                      BadSdf{"bad_eof.sdf", 3, "unclosed element <model>"},
                      BadSdf{"bad_missing_size.sdf", 7, "<box> has no <size>"},
                      BadSdf{"bad_negative_radius.sdf", 8, "<radius> = -0.5; must be > 0"},
                      BadSdf{"bad_nan_pose.sdf", 4, "not finite"},
                      BadSdf{"bad_no_world.sdf", 1, "no <world> element"}));

TEST(SdfImport, MissingFileAndGarbage) {
  EXPECT_THROW(ImportSdfWorld(Fixture("does_not_exist.sdf")), ParseError);
  EXPECT_THROW(ParseSdfWorld("", "empty.sdf"), ParseError);
  EXPECT_THROW(ParseSdfWorld("<sdf><world></sdf>", "x.sdf"), ParseError);
  EXPECT_THROW(ParseSdfWorld("<sdf a=1></sdf>", "x.sdf"), ParseError);
  EXPECT_THROW(ParseSdfWorld("<sdf><world/></sdf>trailing", "x.sdf"), ParseError);
  EXPECT_THROW(ParseSdfWorld("<sdf>&bogus;</sdf>", "x.sdf"), ParseError);
  try {
    ParseSdfWorld("<sdf>\n<world>\n<model><pose>1 2 3</pose></model></world></sdf>", "short.sdf");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_EQ(std::string(e.what()), "short.sdf:3: <pose> of <model>: expected 6 numbers, found 3 ('1 2 3')");
  }
  // Deep nesting is refused, not a stack overflow.
  std::string deep;
  for (int i = 0; i < 1000; ++i) deep += "<a>";
  EXPECT_THROW(ParseSdfWorld(deep, "deep.sdf"), ParseError);
}

// The shared data: BARN worlds 0-99 and the TurtleBot2 Gazebo worlds.
std::string Shared(const std::string& rel) { return std::string(FLCTUNE_SHARED_DATA_DIR) + "/" + rel; }

TEST(Barn, AllWorldsLoadWithCylindersAndAreReachable) {
  if (!std::filesystem::is_directory(Shared("barn"))) GTEST_SKIP() << "no " << Shared("barn");
  const std::vector<std::string> files = BarnWorldFiles(Shared("barn"));
  ASSERT_EQ(files.size(), 100u);
  EXPECT_NE(files[10].find("world_10.world"), std::string::npos);  // numeric order
  for (const std::string& f : files) {
    const Scenario sc = BarnScenario(f);
    SCOPED_TRACE(sc.name);
    EXPECT_GE(sc.obstacles.size(), 150u);
    EXPECT_LE(sc.obstacles.size(), 650u);
    for (const Obstacle& o : sc.obstacles) {
      ASSERT_EQ(o.shape, Obstacle::Shape::kCircle);
      ASSERT_DOUBLE_EQ(o.radius_m, 0.075);
    }
    EXPECT_DOUBLE_EQ(sc.start.x_m, -2.25);
    EXPECT_DOUBLE_EQ(sc.start.y_m, 3.0);
    EXPECT_DOUBLE_EQ(sc.goal.y_m, 13.0);
    EXPECT_DOUBLE_EQ(sc.goal_tolerance_m, 1.0);
    EXPECT_DOUBLE_EQ(sc.timeout_s, 100.0);
    const PathResult p = ScenarioShortestPath(sc);
    ASSERT_TRUE(p.found()) << p.message;
    EXPECT_GE(p.length_m, 10.0 - 1e-9);
    EXPECT_LT(p.length_m, 14.0);
  }
}

TEST(SdfImport, StatePosesOverrideOnlyWhenAsked) {
  SdfImportOptions o;
  o.use_state_poses = true;
  const SdfWorld w = ImportSdfWorld(Fixture("mesh_state.sdf"), o);
  ASSERT_EQ(w.obstacles.size(), 1u);  // still one obstacle: no duplicate from <state>
  // The state's link pose (-50, -50) is a world pose; the side sits 0.45 m along x.
  EXPECT_NEAR(w.obstacles[0].pose.x_m, -49.55, 1e-12);
  EXPECT_NEAR(w.obstacles[0].pose.y_m, -50.0, 1e-12);
}

// The README says 16 box walls; the file has 8 grey_wall models with one
// collision box each (the other 8 <box> elements are their visuals).
TEST(GazeboWorlds, CorridorWallsAndPlaygroundSkipsMeshes) {
  if (!std::filesystem::is_directory(Shared("gazebo"))) GTEST_SKIP() << "no " << Shared("gazebo");
  const SdfWorld corridor = ImportSdfWorld(Shared("gazebo/turtlebot_corridor.world"));
  EXPECT_EQ(corridor.obstacles.size(), 8u);
  for (const Obstacle& o : corridor.obstacles) {
    EXPECT_EQ(o.shape, Obstacle::Shape::kBox);
    EXPECT_NEAR(2 * o.half_width_m, 7.5, 1e-12);
    EXPECT_NEAR(2 * o.half_height_m, 0.2, 1e-12);
  }
  SdfImportOptions state;
  state.use_state_poses = true;
  const SdfWorld as_loaded = ImportSdfWorld(Shared("gazebo/turtlebot_corridor.world"), state);
  ASSERT_EQ(as_loaded.obstacles.size(), 8u);
  // grey_wall_1 is turned by -1.53854 rad in the saved state (a cross wall).
  EXPECT_NEAR(as_loaded.obstacles[2].pose.x_m, -8.24091, 1e-9);
  EXPECT_NEAR(as_loaded.obstacles[2].pose.yaw_rad, -1.53854, 1e-9);
  const SdfWorld playground = ImportSdfWorld(Shared("gazebo/turtlebot_playground.world"));
  EXPECT_GT(playground.obstacles.size(), 5u);
  EXPECT_TRUE(HasWarning(playground, "<mesh>"));
}

}  // namespace
}  // namespace flctune::sim
