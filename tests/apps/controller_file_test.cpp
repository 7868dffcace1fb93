// Controller files: located errors (file:line: message) in the library and
// through the CLI, the guidance-mode check against the scenarios, the exact
// write/read round trip, and the shipped online controller on a dead end.
#include "flctune/apps/controller_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli.hpp"
#include "flctune/base/error.hpp"
#include "flctune/sim/episode.hpp"
#include "flctune/sim/grid.hpp"
#include "flctune/sim/pipeline.hpp"
#include "sim/test_scenes.hpp"

namespace flctune::apps {
namespace {

namespace fs = std::filesystem;
using sim::test::Box;
using sim::test::UTrap;

fs::path Root() { return test::TempRoot("flctune_controller_file_test"); }
std::string Rules() { return std::string(FLCTUNE_SOURCE_DIR) + "/configs/controllers/paper_handmade.fll"; }
std::string Shipped(const std::string& name) { return std::string(FLCTUNE_SOURCE_DIR) + "/configs/controllers/" + name; }

// Writes `text` to Root()/name and returns the path.
std::string Write(const std::string& name, const std::string& text) {
  const fs::path p = Root() / name;
  std::ofstream(p) << text;
  return p.string();
}

// The 1-based line of the first line of `text` that starts with `prefix`.
int LineOf(const std::string& text, const std::string& prefix) {
  std::istringstream in(text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.rfind(prefix, 0) == 0) return n;
  }
  return -1;
}

struct Failure {
  int line = -1;
  std::string what;
};
Failure ParseFails(const std::string& text, const std::string& file) {
  try {
    ParseControllerToml(text, file);
  } catch (const ParseError& e) {
    return {e.line(), e.what()};
  }
  return {};
}

// Each bad file: its text, the line the error must name, and a piece of the message.
struct Bad {
  std::string name, text;
  int line;
  std::string message;
};
std::vector<Bad> BadFiles() {
  const std::string rules = "rules = \"" + Rules() + "\"\n";
  return {
      {"typo.toml", rules + "[perception]\nmemory_s = 3.0\nmemroy_range_m = 4.0\n", 4,
       "unknown key 'perception.memroy_range_m' (did you mean 'perception.memory_range_m'?)"},
      {"missing_rules.toml", "description = \"x\"\nrules = \"no_such_rules.fll\"\n", 2, "does not exist"},
      {"negative_memory.toml", rules + "\n[perception]\nmemory_s = -1.0\n", 4,
       "perception.memory_s: PerceptionOptions::memory_s = -1; must be in [0, 60]"},
      {"angles_without_custom.toml", rules + "[perception]\nmemory_s = 1.0\ncenter_deg = 12.0\n", 4,
       "perception.center_deg: needs sectors = \"custom\""},
      {"band_without_custom.toml", rules + "[perception]\nsectors = \"sensor\"\nobstacle_band_m = 0.5\n", 4,
       "perception.obstacle_band_m: needs sectors = \"custom\""},
      {"bad_mode.toml", rules + "[perception]\nmemory_s = 1.0\n[guidance]\nlookahead_m = 1.0\nmode = \"gps\"\n", 6,
       "guidance.mode: unknown guidance mode 'gps'"},
      {"bad_angle.toml", rules + "[perception]\nsectors = \"custom\"\ncenter_deg = 50.0\nouter_deg = 45.0\n", 4,
       "perception.center_deg: PerceptionOptions::center_half_rad"},
      {"bad_lookahead.toml", rules + "[guidance]\nmode = \"online\"\nlookahead_m = 0.0\n", 4,
       "guidance.lookahead_m: GuidanceOptions::lookahead_m = 0"},
      {"wrong_type.toml", rules + "[perception]\nmemory_s = \"three\"\n", 3, "perception.memory_s"},
      {"dwa_typo.toml", "description = \"d\"\n[perception]\nmemory_s = 3.0\n[dwa]\nsim_time_s = 1.0\nvx_sample = 3\n", 6,
       "unknown key 'dwa.vx_sample' (did you mean 'dwa.vx_samples'?)"},
      {"dwa_bad_value.toml", "[perception]\nmemory_s = 3.0\n[dwa]\nsim_time_s = 1.0\nvx_samples = 0\n", 5,
       "dwa.vx_samples: DwaOptions::vx_samples = 0; must be in [1, 100]"},
      {"dwa_wrong_type.toml", "[perception]\nmemory_s = 3.0\n[dwa]\npath_distance_bias = \"high\"\n", 4,
       "dwa.path_distance_bias"},
      {"dwa_and_rules.toml", rules + "[perception]\nmemory_s = 3.0\n[dwa]\n", 1, "a DWA controller ([dwa]) has no rule set"},
      {"dwa_no_memory.toml", "description = \"d\"\n[dwa]\nsim_time_s = 1.7\n", 2,
       "dwa: the DWA builds its costmap from the obstacle memory: [perception] memory_s must be > 0"},
  };
}

TEST(ControllerFile, ErrorsNameTheFileAndLine) {
  for (const Bad& b : BadFiles()) {
    const std::string path = Write(b.name, b.text);
    const Failure f = ParseFails(b.text, path);
    EXPECT_EQ(f.line, b.line) << b.name << ": " << f.what;
    EXPECT_NE(f.what.find(path + ":" + std::to_string(b.line) + ": "), std::string::npos) << b.name << ": " << f.what;
    EXPECT_NE(f.what.find(b.message), std::string::npos) << b.name << ": " << f.what;
    // LoadControllerFile reads the same file the same way.
    try {
      LoadControllerFile(path);
      ADD_FAILURE() << b.name << " loaded";
    } catch (const ParseError& e) {
      EXPECT_EQ(e.line(), b.line) << b.name;
    }
  }
}

TEST(ControllerFile, CliExitsOneWithTheLocatedMessageOnStderr) {
  for (const Bad& b : BadFiles()) {
    const std::string path = Write(b.name, b.text);
    const fs::path log = Root() / (b.name + ".eval");
    const int code = test::RunCli({"eval", path, "--scenarios", "room:count=1,seed=3"}, log);
    const std::string err = test::Slurp(log.string() + ".err");
    EXPECT_EQ(code, 1) << b.name << ": " << err;
    EXPECT_NE(err.find(path + ":" + std::to_string(b.line) + ": "), std::string::npos) << b.name << ": " << err;
    EXPECT_NE(err.find(b.message), std::string::npos) << b.name << ": " << err;
  }
}

TEST(ControllerFile, BareRuleSetIsCameraOnlyGoalGuidance) {
  const ControllerFile c = LoadControllerFile(Rules());
  EXPECT_FALSE(c.is_toml());
  EXPECT_TRUE(c.pipeline.identity());
  EXPECT_EQ(c.rules_path, Rules());
  // A TOML naming only the rules is the same controller.
  const std::string p = Write("only_rules.toml", "rules = \"" + Rules() + "\"\n");
  const ControllerFile t = LoadControllerFile(p);
  EXPECT_TRUE(t.is_toml());
  EXPECT_TRUE(t.pipeline.identity());
  EXPECT_EQ(t.rules_path, Rules());
  // `rules` relative to the TOML's folder.
  fs::copy_file(Rules(), Root() / "rel.fll", fs::copy_options::overwrite_existing);
  const ControllerFile r = LoadControllerFile(Write("relative.toml", "rules = \"rel.fll\"\n"));
  EXPECT_EQ(fs::path(r.rules_path), Root() / "rel.fll");
}

TEST(ControllerFile, ShippedControllersLoad) {
  for (const char* name : {"handmade_memory.toml", "handmade_map.toml", "handmade_online.toml"}) {
    const ControllerFile c = LoadControllerFile(Shipped(name));
    EXPECT_FALSE(c.pipeline.identity()) << name;
    EXPECT_EQ(c.pipeline.perception.memory_s, 3.0) << name;
    EXPECT_TRUE(c.pipeline.perception.custom_sectors) << name;
  }
  EXPECT_EQ(LoadControllerFile(Shipped("handmade_map.toml")).pipeline.guidance.mode, sim::GuidanceMode::kMap);
  const ControllerFile dwa = LoadControllerFile(Shipped("dwa.toml"));
  ASSERT_TRUE(dwa.is_dwa());
  EXPECT_EQ(dwa.pipeline.perception.memory_s, 3.0);
  EXPECT_EQ(dwa.pipeline.guidance.mode, sim::GuidanceMode::kOnline);
  EXPECT_EQ(dwa.dwa->sim_time_s, 1.7);
  EXPECT_EQ(dwa.dwa->vx_samples, 3);
  EXPECT_EQ(dwa.dwa->vth_samples, 20);
  EXPECT_EQ(dwa.dwa->path_distance_bias, 32.0);
  EXPECT_EQ(dwa.dwa->goal_distance_bias, 24.0);
  EXPECT_EQ(dwa.dwa->occdist_scale, 0.01);
  EXPECT_TRUE(MakeControllerFactory(dwa, sim::RobotConfig{})() != nullptr);
  EXPECT_EQ(LoadControllerFile(Shipped("handmade_online.toml")).pipeline.guidance.mode, sim::GuidanceMode::kOnline);
}


sim::Scenario OpenWorld(bool map_known) {
  sim::Scenario s;
  s.name = map_known ? "open" : "barn-like/world_0";
  s.source = map_known ? "test" : "barn:test";
  s.min_corner = {-1.0, -3.0};
  s.max_corner = {6.0, 3.0};
  s.obstacles = {Box(2.5, 1.5, 0.5, 0.5)};
  s.start = {0.0, 0.0, 0.0};
  s.goal = {5.0, 0.0};
  s.map_known = map_known;
  return s;
}

TEST(ControllerFile, MapModeOnAWorldWithoutAMapNamesTheModeLine) {
  const std::string text = test::Slurp(Shipped("handmade_map.toml"));
  const int mode_line = LineOf(text, "mode =");
  ASSERT_GT(mode_line, 0);
  const ControllerFile map = LoadControllerFile(Shipped("handmade_map.toml"));
  EXPECT_EQ(map.mode_line, mode_line);
  const sim::RobotDef robot;
  EXPECT_NO_THROW(CheckControllerOnScenarios(map, {OpenWorld(true)}, robot));
  try {
    CheckControllerOnScenarios(map, {OpenWorld(true), OpenWorld(false)}, robot);
    ADD_FAILURE() << "map mode accepted a world without a map";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), mode_line);
    EXPECT_EQ(e.file(), Shipped("handmade_map.toml"));
    EXPECT_NE(std::string(e.what()).find("guidance.mode: scenario 'barn-like/world_0' comes without a map"),
              std::string::npos)
        << e.what();
  }
  // Online guidance is fine there; a start inside an obstacle is not.
  const ControllerFile online = LoadControllerFile(Shipped("handmade_online.toml"));
  EXPECT_NO_THROW(CheckControllerOnScenarios(online, {OpenWorld(false)}, robot));
  sim::Scenario inside = OpenWorld(false);
  inside.start = {2.5, 1.5, 0.0};
  try {
    CheckControllerOnScenarios(online, {inside}, robot);
    ADD_FAILURE() << "a start inside an obstacle was accepted";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), LineOf(test::Slurp(Shipped("handmade_online.toml")), "mode ="));
    EXPECT_NE(std::string(e.what()).find("the start (2.5, 1.5) is inside an obstacle"), std::string::npos) << e.what();
  }
}

TEST(ControllerFile, MapModeOnBarnThroughTheCli) {
  const std::string barn = std::string(FLCTUNE_SHARED_DATA_DIR) + "/barn";
  if (!fs::is_directory(barn)) GTEST_SKIP() << "no " << barn;
  const std::string file = Shipped("handmade_map.toml");
  const int mode_line = LineOf(test::Slurp(file), "mode =");
  const fs::path log = Root() / "barn_map";
  const int code = test::RunCli({"eval", file, "--scenarios", "barn:" + barn + ",first=0,count=1"}, log);
  const std::string err = test::Slurp(log.string() + ".err");
  EXPECT_EQ(code, 1) << err;
  EXPECT_NE(err.find(file + ":" + std::to_string(mode_line) + ": guidance.mode: "), std::string::npos) << err;
  EXPECT_NE(err.find("comes without a map"), std::string::npos) << err;
}

void ExpectSameOptions(const sim::PipelineOptions& a, const sim::PipelineOptions& b) {
  const sim::PerceptionOptions &p = a.perception, &q = b.perception;
  EXPECT_EQ(p.memory_s, q.memory_s);
  EXPECT_EQ(p.memory_range_m, q.memory_range_m);
  EXPECT_EQ(p.memory_cell_m, q.memory_cell_m);
  EXPECT_EQ(p.clear_margin_m, q.clear_margin_m);
  EXPECT_EQ(p.clear_width_m, q.clear_width_m);
  EXPECT_EQ(p.clear_nan_beyond_m, q.clear_nan_beyond_m);
  EXPECT_EQ(p.capacity, q.capacity);
  EXPECT_EQ(p.custom_sectors, q.custom_sectors);
  EXPECT_EQ(p.center_half_rad, q.center_half_rad);
  EXPECT_EQ(p.side_outer_rad, q.side_outer_rad);
  EXPECT_EQ(p.obstacle_half_rad, q.obstacle_half_rad);
  EXPECT_EQ(p.obstacle_band_m, q.obstacle_band_m);
  const sim::GuidanceOptions &g = a.guidance, &h = b.guidance;
  EXPECT_EQ(g.mode, h.mode);
  EXPECT_EQ(g.lookahead_m, h.lookahead_m);
  EXPECT_EQ(g.observe_in_map_mode, h.observe_in_map_mode);
  EXPECT_EQ(g.update_period_s, h.update_period_s);
  EXPECT_EQ(g.replan_distance_m, h.replan_distance_m);
  EXPECT_EQ(g.replan_lookahead_m, h.replan_lookahead_m);
  EXPECT_EQ(g.min_replan_interval_s, h.min_replan_interval_s);
  EXPECT_EQ(g.stuck_s, h.stuck_s);
  EXPECT_EQ(g.online_margin_m, h.online_margin_m);
  EXPECT_EQ(g.clear_nan_beyond_m, h.clear_nan_beyond_m);
  EXPECT_EQ(g.planner.resolution_m, h.planner.resolution_m);
  EXPECT_EQ(g.planner.margin_m, h.planner.margin_m);
  EXPECT_EQ(g.planner.cost_radius_m, h.planner.cost_radius_m);
  EXPECT_EQ(g.planner.cost_weight, h.planner.cost_weight);
  EXPECT_EQ(g.planner.heuristic_weight, h.planner.heuristic_weight);
  EXPECT_EQ(g.planner.escape_m, h.planner.escape_m);
}

TEST(ControllerFile, WriteThenParseGivesTheSameOptions) {
  // Every field away from its default, with values that are not short
  // decimals (as a tuned genome's are).
  sim::PipelineOptions p;
  p.perception.memory_s = 2.718281828459045;
  p.perception.memory_range_m = 3.3;
  p.perception.memory_cell_m = 0.07;
  p.perception.clear_margin_m = 0.2;
  p.perception.clear_width_m = 0.06;
  p.perception.clear_nan_beyond_m = 0.9;
  p.perception.capacity = 2000;
  p.perception.custom_sectors = true;
  p.perception.center_half_rad = 0.1234567890123;
  p.perception.side_outer_rad = 0.9876543210987;
  p.perception.obstacle_half_rad = 1.1;
  p.perception.obstacle_band_m = 0.45;
  p.guidance.mode = sim::GuidanceMode::kOnline;
  p.guidance.lookahead_m = 0.7777;
  p.guidance.observe_in_map_mode = false;
  p.guidance.update_period_s = 0.2;
  p.guidance.replan_distance_m = 0.5;
  p.guidance.replan_lookahead_m = 2.5;
  p.guidance.min_replan_interval_s = 0.4;
  p.guidance.stuck_s = 5.0;
  p.guidance.online_margin_m = 3.0;
  p.guidance.clear_nan_beyond_m = 0.7;
  p.guidance.planner.resolution_m = 0.08;
  p.guidance.planner.margin_m = 0.12;
  p.guidance.planner.cost_radius_m = 0.7;
  p.guidance.planner.cost_weight = 2.5;
  p.guidance.planner.heuristic_weight = 1.2;
  p.guidance.planner.escape_m = 0.35;
  ASSERT_FALSE(sim::Validate(p).has_value());
  const std::string text = WriteControllerToml("round trip", Rules(), p);
  const std::string file = Write("round_trip.toml", text);
  const ControllerFile c = ParseControllerToml(text, file);
  EXPECT_EQ(c.description, "round trip");
  EXPECT_EQ(c.rules_path, Rules());
  ExpectSameOptions(p, c.pipeline);
  // Many angles as the parser and a genome in degrees make them (deg * pi /
  // 180): the degrees written must give back the radians exactly.
  const double kDeg = 3.141592653589793 / 180.0;
  int inexact = 0;
  for (int k = 1; k <= 300; ++k) {
    sim::PipelineOptions a;
    a.perception.custom_sectors = true;
    a.perception.center_half_rad = (0.5 + 0.1234567 * k) * kDeg;
    a.perception.side_outer_rad = (40.0 + 0.4567891 * k) * kDeg;
    a.perception.obstacle_half_rad = (30.0 + 0.0123457 * k) * kDeg;
    const ControllerFile b = ParseControllerToml(WriteControllerToml("", Rules(), a), file);
    inexact += b.pipeline.perception.center_half_rad != a.perception.center_half_rad ||
               b.pipeline.perception.side_outer_rad != a.perception.side_outer_rad ||
               b.pipeline.perception.obstacle_half_rad != a.perception.obstacle_half_rad;
  }
  EXPECT_EQ(inexact, 0) << "of 300 sector-angle triples, these did not survive the round trip";
  // An angle set in radians that no degree value maps onto (about one in
  // ten) comes back within an ulp: the file holds degrees.
  for (int k = 1; k <= 100; ++k) {
    sim::PipelineOptions a;
    a.perception.custom_sectors = true;
    a.perception.center_half_rad = 0.01 + 0.0037 * k;
    const double back = ParseControllerToml(WriteControllerToml("", Rules(), a), file).pipeline.perception.center_half_rad;
    EXPECT_LE(std::fabs(back - a.perception.center_half_rad), 2.3e-16 * a.perception.center_half_rad) << k;
  }
  // Round numbers stay round on disk.
  sim::PipelineOptions ten;
  ten.perception.custom_sectors = true;
  ten.perception.center_half_rad = 10.0 * kDeg;
  EXPECT_NE(WriteControllerToml("", Rules(), ten).find("center_deg = 10.0\n"), std::string::npos);
  // Writing the parsed options again gives the same text.
  EXPECT_EQ(WriteControllerToml("round trip", Rules(), c.pipeline), text);
}

TEST(ControllerFile, DwaWritesAndReadsBackExactly) {
  const ControllerFile shipped = LoadControllerFile(Shipped("dwa.toml"));
  sim::DwaOptions d = *shipped.dwa;
  d.sim_time_s = 1.3;
  d.vx_samples = 5;
  d.occdist_scale = 0.1 / 3.0;
  const std::string text = WriteControllerToml("dwa", "", shipped.pipeline, d);
  EXPECT_EQ(text.find("rules ="), std::string::npos);
  const ControllerFile back = ParseControllerToml(text, Write("dwa_round_trip.toml", text));
  ASSERT_TRUE(back.is_dwa());
  EXPECT_EQ(back.dwa->sim_time_s, 1.3);
  EXPECT_EQ(back.dwa->vx_samples, 5);
  EXPECT_EQ(back.dwa->occdist_scale, 0.1 / 3.0);
  EXPECT_EQ(back.dwa->footprint_padding_m, shipped.dwa->footprint_padding_m);
  EXPECT_EQ(WriteControllerToml("dwa", "", back.pipeline, back.dwa), text);
}


TEST(ControllerFile, ShippedOnlineControllerGetsOutOfADeadEnd) {
  const sim::Scenario s = UTrap();
  const sim::RobotConfig robot;
  sim::EpisodeOptions eo;
  eo.noise_seed = 5;
  // Camera only (the bare rules): trapped.
  const ControllerFile bare = LoadControllerFile(Rules());
  std::unique_ptr<sim::Controller> b = MakeControllerFactory(bare, robot)();
  const sim::EpisodeResult trapped = sim::RunEpisode(s, robot.robot, robot.sensor, *b, eo);
  EXPECT_FALSE(trapped.success()) << sim::ToString(trapped.outcome);
  // handmade_online.toml: discovers the dead end and goes around.
  const ControllerFile online = LoadControllerFile(Shipped("handmade_online.toml"));
  CheckControllerOnScenarios(online, {s}, robot.robot);
  std::unique_ptr<sim::Controller> c = MakeControllerFactory(online, robot)();
  auto* pipeline = dynamic_cast<sim::PipelineController*>(c.get());
  ASSERT_NE(pipeline, nullptr);
  const sim::EpisodeResult r = sim::RunEpisode(s, robot.robot, robot.sensor, *c, eo);
  EXPECT_TRUE(r.success()) << sim::ToString(r.outcome) << " at (" << r.final_pose.x_m << ", " << r.final_pose.y_m
                           << ") after " << r.time_s << " s";
  EXPECT_GT(pipeline->guidance().plans(), 1);
}

}  // namespace
}  // namespace flctune::apps
