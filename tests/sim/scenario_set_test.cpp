#include "flctune/sim/scenario_set.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sys/wait.h>

#include "flctune/base/error.hpp"
#include "flctune/sim/generators.hpp"
#include "flctune/sim/grid.hpp"
#include "flctune/sim/static_scene.hpp"

namespace flctune::sim {
namespace {

std::string Fixture(const std::string& name) { return std::string(FLCTUNE_FIXTURES_DIR) + "/sim/scenarios/" + name; }
std::string Shared(const std::string& rel) { return std::string(FLCTUNE_SHARED_DATA_DIR) + "/" + rel; }
std::string Config(const std::string& name) { return std::string(FLCTUNE_SOURCE_DIR) + "/configs/scenarios/" + name; }

TEST(Shorthand, RoomMatchesTheGeneratorAndSetsEveryKey) {
  const std::vector<Scenario> set = LoadScenarioSet("room:count=3,seed=7,obstacle_count=12,width_m=8,timeout_s=45");
  ASSERT_EQ(set.size(), 3u);
  RoomOptions o;
  o.obstacle_count = 12;
  o.width_m = 8.0;
  o.common.timeout_s = 45.0;
  for (std::size_t i = 0; i < set.size(); ++i) {
    const Scenario direct = GenerateRoom(o, 7, i);
    EXPECT_EQ(set[i].name, direct.name);
    EXPECT_EQ(set[i].start.x_m, direct.start.x_m);
    EXPECT_EQ(set[i].obstacles.size(), 16u);
    EXPECT_EQ(set[i].timeout_s, 45.0);
    EXPECT_EQ(set[i].shortest_path_m, direct.shortest_path_m);
    EXPECT_LE(set[i].max_corner.x_m, 8.2);
  }
}

TEST(Shorthand, CorridorDynamicAndFirstIndex) {
  const std::vector<Scenario> c = LoadScenarioSet("corridor:count=2,seed=4,first=5,segments=2");
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].name, "corridor:seed=4/5");
  EXPECT_EQ(c[1].name, "corridor:seed=4/6");
  const std::vector<Scenario> d = LoadScenarioSet("dynamic:count=2,seed=4,moving_count=2,loop_probability=1");
  ASSERT_EQ(d.size(), 2u);
  for (const Scenario& sc : d) {
    int moving = 0;
    for (const Obstacle& o : sc.obstacles) {
      if (o.moving()) {
        ++moving;
        EXPECT_TRUE(o.loop);
      }
    }
    EXPECT_EQ(moving, 2);
  }
  // Robot radius of LoadOptions reaches the generator's grid.
  LoadOptions thin;
  thin.robot_radius_m = 0.05;
  EXPECT_GT(LoadScenarioSet("room:count=1,seed=1", {}).at(0).shortest_path_m, 0.0);
  EXPECT_GT(LoadScenarioSet("room:count=1,seed=1", thin).at(0).shortest_path_m, 0.0);
}

TEST(Shorthand, SdfAndMapNeedStartAndGoal) {
  LoadOptions lo;
  lo.base_dir = std::string(FLCTUNE_FIXTURES_DIR) + "/sim/scenarios";
  const std::vector<Scenario> s = LoadScenarioSet("sdf:box.sdf,start_x=0,start_y=4,goal_x=6,goal_y=4", lo);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].obstacles.size(), 1u);
  // Around the 1 m-wide, 2 m-tall (rotated) box at (3, 4): longer than 6 m.
  EXPECT_GT(s[0].shortest_path_m, 6.3);
  EXPECT_LT(s[0].shortest_path_m, 7.2);
  const std::vector<Scenario> m =
      LoadScenarioSet("map:tiny_p5.yaml,start_x=1.25,start_y=2.25,goal_x=2.25,goal_y=3.25,unknown_is_occupied=false", lo);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_GT(m[0].shortest_path_m, 1.5);
  try {
    LoadScenarioSet("sdf:box.sdf,start_x=0,start_y=4", lo);
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_EQ(e.file(), "sdf:box.sdf,start_x=0,start_y=4");
    EXPECT_NE(e.message().find("a start and a goal are required"), std::string::npos) << e.what();
  }
}

TEST(SetToml, ExplicitScenariosAndGeneratorsInFileOrder) {
  const std::vector<Scenario> set = LoadScenarioSet(Fixture("set_explicit.toml"));
  ASSERT_EQ(set.size(), 4u);
  EXPECT_EQ(set[0].name, "wall_with_gap");
  EXPECT_EQ(set[1].name, "room:seed=5/0");
  EXPECT_EQ(set[2].name, "room:seed=5/1");
  EXPECT_EQ(set[3].name, "mover");
  const Scenario& w = set[0];
  EXPECT_EQ(w.obstacles.size(), 2u);
  EXPECT_DOUBLE_EQ(w.goal_tolerance_m, 0.3);
  EXPECT_DOUBLE_EQ(w.timeout_s, 30.0);
  EXPECT_DOUBLE_EQ(w.min_corner.y_m, -3.0);
  // Gap of 1 m at x = 2 between y = -0.5 and 0.5: the straight line fits.
  EXPECT_NEAR(w.shortest_path_m, 4.0, 1e-9);
  const Scenario& m = set[3];
  ASSERT_EQ(m.obstacles.size(), 2u);
  EXPECT_TRUE(m.obstacles[0].moving());
  EXPECT_DOUBLE_EQ(m.obstacles[0].speed_mps, 0.5);
  EXPECT_EQ(m.obstacles[1].shape, Obstacle::Shape::kSegment);
  // Default extent: bounds of everything + 1 m.
  EXPECT_DOUBLE_EQ(m.min_corner.x_m, -1.0);
  EXPECT_DOUBLE_EQ(m.max_corner.y_m, 3.0);
}

TEST(SetToml, ImportPathsAreRelativeToTheTomlFile) {
  const std::vector<Scenario> set = LoadScenarioSet(Fixture("set_imports.toml"));
  ASSERT_EQ(set.size(), 2u);
  EXPECT_EQ(set[0].name, "sdf/box");
  EXPECT_EQ(set[1].name, "tiny");
  EXPECT_EQ(set[1].obstacles.size(), 2u);
}

struct BadSet {
  const char* spec;  // fixture name, or a shorthand when it contains ':'
  int line;
  const char* message_part;
};

class SetBadInput : public ::testing::TestWithParam<BadSet> {};

TEST_P(SetBadInput, GivesLocatedMessage) {
  const BadSet& c = GetParam();
  const std::string spec = std::string(c.spec).find(':') != std::string::npos ? c.spec : Fixture(c.spec);
  try {
    LoadScenarioSet(spec);
    FAIL() << "expected ParseError for " << spec;
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), c.line) << e.what();
    EXPECT_NE(std::string(e.what()).find(c.message_part), std::string::npos) << e.what();
    const std::string prefix = c.line > 0 ? ":" + std::to_string(c.line) + ": " : ": ";
    EXPECT_NE(std::string(e.what()).find(prefix), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Corpus, SetBadInput,
    ::testing::Values(
        BadSet{"bad_typo.toml", 4, "unknown key 'room.obstacle_cont' (did you mean 'room.obstacle_count'?)"},
        BadSet{"bad_type.toml", 4, "room.width_m: expected a number, found a string"},
        BadSet{"bad_empty.toml", 0, "the set defines no scenario"},
        BadSet{"bad_count0.toml", 3, "count = 0; must be in [1, 100000]"},
        BadSet{"bad_unknown_generator.toml", 4, "unknown table or key 'forest'"},
        BadSet{"bad_unreachable.toml", 2, "boxed_in': goal unreachable"},
        BadSet{"bad_goal_blocked.toml", 1, "goal blocked"},
        BadSet{"bad_syntax.toml", 3, ""},
        BadSet{"bad_validate.toml", 1, "RoomOptions::min_size_m = 0.9; must be in (0, max_size_m]"},
        BadSet{"bad_shape.toml", 5, "shape = \"triangle\""},
        BadSet{"bad_single_table.toml", 1, "write [[room]]"},
        BadSet{"does_not_exist.toml", 0, "cannot open scenario set file"},
        BadSet{"room:count=0,seed=1", 0, "count = 0"},
        BadSet{"room:count=2,seed=1,obstacle_cont=3", 0, "did you mean 'room.obstacle_count'"},
        BadSet{"room:count=two", 0, "room.count: expected an integer, found a string"},
        BadSet{"room:count=2,count=3", 0, "given twice"},
        BadSet{"room:count=2,width_m=1", 0, "RoomOptions::width_m = 1"},
        BadSet{"rooom:count=2", 0, "unknown scenario set kind 'rooom'; did you mean 'room'?"},
        BadSet{"dynamic:count=1,min_speed_mps=2", 0, "min_speed_mps"},
        BadSet{"barn:/nonexistent/barn", 0, "does not exist"},
        BadSet{"sdf:,start_x=0", 0, "needs a path first"},
        BadSet{"map:nothing.yaml,start_x=0,start_y=0,goal_x=1,goal_y=1", 0, "cannot open file"}));

TEST(SetBadInput, ShorthandErrorsNameTheSpec) {
  try {
    LoadScenarioSet("room:count=0,seed=1");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_EQ(std::string(e.what()), "room:count=0,seed=1: count = 0; must be in [1, 100000]");
  }
}

TEST(SetBadInput, TooBigWorldIsRefusedNotHung) {
  // 200 x 200 m at 0.05 m = 16e6 cells > 4e6.
  EXPECT_THROW(LoadScenarioSet("room:count=1,width_m=100,height_m=100"), std::exception);
}

TEST(SharedData, BarnShorthandAndConfigs) {
  if (!std::filesystem::is_directory(Shared("barn"))) GTEST_SKIP() << "no " << Shared("barn");
  const std::vector<Scenario> some = LoadScenarioSet("barn:" + Shared("barn") + ",first=10,count=3");
  ASSERT_EQ(some.size(), 3u);
  EXPECT_EQ(some[0].name, "barn/world_10");
  EXPECT_EQ(some[2].name, "barn/world_12");
  const std::vector<Scenario> one = LoadScenarioSet("barn:" + Shared("barn/world_7.world"));
  ASSERT_EQ(one.size(), 1u);
  EXPECT_GE(one[0].shortest_path_m, 10.0);
  const std::vector<Scenario> barn = LoadScenarioSet(Config("barn.toml"));
  EXPECT_EQ(barn.size(), 100u);
}

TEST(SharedData, EveryCommittedSetConfigLoads) {
  if (!std::filesystem::is_directory(Shared("gazebo")) || !std::filesystem::is_directory(Shared("maps"))) {
    GTEST_SKIP() << "no shared data in " << Shared("");
  }
  for (const char* name : {"room_train.toml", "room_validation.toml", "room_test.toml", "corridor.toml", "dynamic.toml",
                           "gazebo_corridor.toml", "maps_playground.toml", "mixed_example.toml"}) {
    SCOPED_TRACE(name);
    const std::vector<Scenario> set = LoadScenarioSet(Config(name));
    EXPECT_FALSE(set.empty());
    for (const Scenario& sc : set) EXPECT_GT(sc.shortest_path_m, 0.0) << sc.name;
  }
}

// Entries on the same map share one import and one StaticScene (grid); a
// small map (the maze, 16 boxes) gets none; equal obstacles, equal scenes.
TEST(SharedData, MapEntriesShareOneStaticScene) {
  if (!std::filesystem::is_directory(Shared("maps"))) GTEST_SKIP() << "no " << Shared("maps");
  const std::string play = Shared("maps/playground.yaml"), maze = Shared("maps/maze.yaml");
  const std::string toml = "[[map]]\npath = \"" + play + "\"\nstart = [-6.0, -3.0, 0.8]\ngoal = [-1.5, 1.5]\n" +
                           "[[map]]\npath = \"" + maze + "\"\nstart = [1.0, 1.0, 0.0]\ngoal = [9.0, 9.0]\n" +
                           "[[map]]\npath = \"" + play + "\"\nstart = [-1.5, 1.5, 0.0]\ngoal = [-6.0, -3.0]\n";
  const std::vector<Scenario> set = ParseScenarioSetToml(toml, "inline.toml");
  ASSERT_EQ(set.size(), 3u);
  ASSERT_NE(set[0].static_scene, nullptr);
  EXPECT_TRUE(set[0].static_scene->has_grid());
  EXPECT_EQ(set[0].static_scene, set[2].static_scene);
  EXPECT_EQ(set[0].static_scene->obstacles().size(), set[0].obstacles.size());
  EXPECT_EQ(set[1].static_scene, nullptr);
  EXPECT_EQ(set[0].obstacles.size(), set[2].obstacles.size());
}

TEST(SharedData, TrainValidationTestSetsAreDisjoint) {
  const auto train = LoadScenarioSet(Config("room_train.toml"));
  const auto validation = LoadScenarioSet(Config("room_validation.toml"));
  const auto test = LoadScenarioSet(Config("room_test.toml"));
  for (const auto& a : train) {
    for (const auto& b : validation) EXPECT_NE(a.start.x_m, b.start.x_m);
    for (const auto& b : test) EXPECT_NE(a.start.x_m, b.start.x_m);
  }
}

// The CLI: `flctune scenarios SET` lists a shorthand; bad input exits non-zero.
std::pair<int, std::string> RunCli(const std::string& args) {
  const std::string cmd = std::string(FLCTUNE_CLI) + " " + args + " 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  std::string out;
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe.get())) > 0) out.append(buf.data(), n);
  const int status = pclose(pipe.release());
  return {WEXITSTATUS(status), out};
}

TEST(ScenariosCli, ListsAShorthandAsTableAndJson) {
  if (!std::filesystem::exists(FLCTUNE_CLI)) GTEST_SKIP() << "no CLI at " << FLCTUNE_CLI;
  const auto table = RunCli("scenarios room:count=2,seed=3");
  EXPECT_EQ(table.first, 0) << table.second;
  EXPECT_NE(table.second.find("room:seed=3/0"), std::string::npos) << table.second;
  EXPECT_NE(table.second.find("room:seed=3/1"), std::string::npos) << table.second;
  const auto json = RunCli("scenarios dynamic:count=1,seed=2,moving_count=3 --json -");
  EXPECT_EQ(json.first, 0) << json.second;
  EXPECT_NE(json.second.find("\"moving\": 3"), std::string::npos) << json.second;
  EXPECT_NE(json.second.find("\"shortest_path_m\""), std::string::npos) << json.second;
  const Scenario sc = LoadScenarioSet("dynamic:count=1,seed=2,moving_count=3").at(0);
  EXPECT_NE(json.second.find("\"name\": \"" + sc.name + "\""), std::string::npos);
}

TEST(ScenariosCli, BadSetExitsNonZeroWithTheMessage) {
  if (!std::filesystem::exists(FLCTUNE_CLI)) GTEST_SKIP() << "no CLI at " << FLCTUNE_CLI;
  const auto r = RunCli("scenarios " + Fixture("bad_typo.toml"));
  EXPECT_NE(r.first, 0);
  EXPECT_NE(r.second.find("bad_typo.toml:4: unknown key 'room.obstacle_cont'"), std::string::npos) << r.second;
  const auto s = RunCli("scenarios room:count=0");
  EXPECT_NE(s.first, 0);
  EXPECT_NE(s.second.find("room:count=0: count = 0"), std::string::npos) << s.second;
}

}  // namespace
}  // namespace flctune::sim
