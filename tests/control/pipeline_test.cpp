// The navigation pipeline (sim/pipeline.hpp) around the fuzzy controller
// (control/fuzzy_controller.hpp): the identity when everything is off
// (today's episodes bit for bit), determinism across thread counts with
// memory and every guidance mode, and episode isolation.
#include "flctune/sim/pipeline.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "flctune/control/fuzzy_controller.hpp"
#include "flctune/core/formats.hpp"
#include "flctune/sim/episode.hpp"
#include "flctune/sim/generators.hpp"

namespace flctune::sim {
namespace {

using control::FuzzyController;
using control::MakeFuzzyControllerFactory;

constexpr double kDeg = 3.141592653589793 / 180.0;

std::shared_ptr<const core::NavigationController> Handmade(const PerceptionOptions& perception = {}) {
  static const core::Engine engine =
      core::ReadRuleSetFile(std::string(FLCTUNE_SOURCE_DIR) + "/configs/controllers/paper_handmade.fll");
  return std::make_shared<const core::NavigationController>(
      engine, control::NavigationOptionsFor(RobotDef{}, SensorDef{}, perception));
}

std::vector<Scenario> Mixed() {
  std::vector<Scenario> v;
  for (int i = 0; i < 3; ++i) v.push_back(GenerateRoom(RoomOptions{}, 4101, i));
  for (int i = 0; i < 2; ++i) v.push_back(GenerateCorridor(CorridorOptions{}, 4102, i));
  for (int i = 0; i < 2; ++i) v.push_back(GenerateDynamic(DynamicOptions{}, 4103, i));
  return v;
}

// The shipped controllers' perception (configs/controllers/handmade_*.toml).
PipelineOptions Shipped(GuidanceMode mode) {
  PipelineOptions p;
  p.perception.memory_s = 3.0;
  p.perception.custom_sectors = true;
  p.perception.center_half_rad = 10.0 * kDeg;
  p.perception.side_outer_rad = 45.0 * kDeg;
  p.perception.obstacle_half_rad = 90.0 * kDeg;
  p.perception.obstacle_band_m = mode == GuidanceMode::kGoal ? 0.0 : 0.5;
  p.guidance.mode = mode;
  p.guidance.lookahead_m = 0.8;
  return p;
}

void ExpectSameResult(const EpisodeResult& a, const EpisodeResult& b, const std::string& what) {
  EXPECT_EQ(a.outcome, b.outcome) << what;
  EXPECT_EQ(a.time_s, b.time_s) << what;
  EXPECT_EQ(a.path_length_m, b.path_length_m) << what;
  EXPECT_TRUE(a.path_ratio == b.path_ratio || (std::isnan(a.path_ratio) && std::isnan(b.path_ratio))) << what;
  EXPECT_EQ(a.min_clearance_m, b.min_clearance_m) << what;
  EXPECT_EQ(a.mean_abs_dw_dt_radps2, b.mean_abs_dw_dt_radps2) << what;
  EXPECT_EQ(a.barn_score, b.barn_score) << what;
  EXPECT_EQ(a.final_goal_distance_m, b.final_goal_distance_m) << what;
  EXPECT_EQ(a.final_pose.x_m, b.final_pose.x_m) << what;
  EXPECT_EQ(a.final_pose.y_m, b.final_pose.y_m) << what;
  EXPECT_EQ(a.final_pose.yaw_rad, b.final_pose.yaw_rad) << what;
  EXPECT_EQ(a.control_steps, b.control_steps) << what;
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Every TraceRow field that does not come from the pipeline's diagnostics.
const std::vector<double TraceRow::*>& CoreFields() {
  static const std::vector<double TraceRow::*> f = {
      &TraceRow::time_s,         &TraceRow::x_m,             &TraceRow::y_m,
      &TraceRow::yaw_rad,        &TraceRow::v_mps,           &TraceRow::w_radps,
      &TraceRow::cmd_v_mps,      &TraceRow::cmd_w_radps,     &TraceRow::tracking_v_mps,
      &TraceRow::tracking_w_radps, &TraceRow::avoid_v_mps,   &TraceRow::avoid_w_radps,
      &TraceRow::fusion,         &TraceRow::goal_distance_m, &TraceRow::goal_heading_rad,
      &TraceRow::sector_left_m,  &TraceRow::sector_center_m, &TraceRow::sector_right_m,
      &TraceRow::obstacle_distance_m, &TraceRow::clearance_m, &TraceRow::odom_x_m,
      &TraceRow::odom_y_m,       &TraceRow::odom_yaw_rad};
  return f;
}

EpisodeResult RunOne(const Scenario& s, Controller& c, std::uint64_t key, std::vector<TraceRow>* trace) {
  EpisodeOptions eo;
  eo.noise_seed = 17;
  eo.noise_key = key;
  eo.sensor_noise = true;
  eo.trace = trace;
  return RunEpisode(s, RobotDef{}, SensorDef{}, c, eo);
}

TEST(Pipeline, DefaultOptionsReproduceTheBareControllerBitForBit) {
  const auto nav = Handmade();
  const std::vector<Scenario> scenarios = Mixed();
  ASSERT_TRUE(PipelineOptions{}.identity());
  int steps = 0;
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    const Scenario& s = scenarios[i];
    FuzzyController bare(nav);
    PipelineController wrapped(std::make_unique<FuzzyController>(nav), PipelineOptions{}, SensorDef{});
    std::vector<TraceRow> ta, tb;
    const EpisodeResult a = RunOne(s, bare, i, &ta), b = RunOne(s, wrapped, i, &tb);
    ExpectSameResult(a, b, s.name);
    ASSERT_EQ(ta.size(), tb.size()) << s.name;
    for (std::size_t k = 0; k < ta.size(); ++k) {
      for (double TraceRow::*f : CoreFields()) {
        ASSERT_TRUE(SameBits(ta[k].*f, tb[k].*f)) << s.name << " step " << k;
      }
      // The diagnostics: the inputs the local controller saw are the observation's.
      ASSERT_TRUE(SameBits(tb[k].input_goal_distance_m, tb[k].goal_distance_m)) << s.name << " step " << k;
      ASSERT_TRUE(SameBits(tb[k].input_goal_heading_rad, tb[k].goal_heading_rad));
      ASSERT_TRUE(SameBits(tb[k].input_sector_left_m, tb[k].sector_left_m));
      ASSERT_TRUE(SameBits(tb[k].input_sector_center_m, tb[k].sector_center_m));
      ASSERT_TRUE(SameBits(tb[k].input_sector_right_m, tb[k].sector_right_m));
      ASSERT_TRUE(SameBits(tb[k].input_obstacle_distance_m, tb[k].obstacle_distance_m));
      ASSERT_TRUE(std::isnan(tb[k].carrot_x_m));
    }
    steps += static_cast<int>(ta.size());
  }
  EXPECT_GT(steps, 1000);
}

TEST(Pipeline, IdentityFactoryIsTheLocalFactoryAndTracesAreByteIdentical) {
  const ControllerFactory local = MakeFuzzyControllerFactory(Handmade());
  const ControllerFactory f = MakePipelineFactory(local, PipelineOptions{}, SensorDef{});
  std::unique_ptr<Controller> c = f();
  EXPECT_NE(dynamic_cast<FuzzyController*>(c.get()), nullptr) << "identity options must not wrap";
  EXPECT_NE(dynamic_cast<PipelineController*>(MakePipelineFactory(local, Shipped(GuidanceMode::kGoal), SensorDef{})().get()),
            nullptr);
  const std::vector<Scenario> scenarios = Mixed();
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    std::unique_ptr<Controller> a = local(), b = f();
    std::vector<TraceRow> ta, tb;
    ExpectSameResult(RunOne(scenarios[i], *a, i, &ta), RunOne(scenarios[i], *b, i, &tb), scenarios[i].name);
    ASSERT_EQ(ta.size(), tb.size());
    EXPECT_EQ(std::memcmp(ta.data(), tb.data(), ta.size() * sizeof(TraceRow)), 0) << scenarios[i].name;
  }
  // Through RunBatch too.
  BatchOptions b;
  b.noise_seed = 17;
  const auto ra = RunBatch({local}, scenarios, RobotDef{}, SensorDef{}, b);
  const auto rb = RunBatch({f}, scenarios, RobotDef{}, SensorDef{}, b);
  for (std::size_t i = 0; i < ra.size(); ++i) ExpectSameResult(ra[i], rb[i], scenarios[i].name);
}

TEST(Pipeline, BatchWithMemoryAndEveryGuidanceModeIsIdenticalForOneAndTwoThreads) {
  std::vector<Scenario> scenarios = Mixed();
  AttachPriorMapCaches(scenarios);
  for (Scenario& s : scenarios) s.timeout_s = 30.0;  // keeps the test fast; long enough to diverge
  std::vector<ControllerFactory> factories;
  for (GuidanceMode m : {GuidanceMode::kGoal, GuidanceMode::kMap, GuidanceMode::kOnline}) {
    const PipelineOptions p = Shipped(m);
    factories.push_back(MakePipelineFactory(MakeFuzzyControllerFactory(Handmade(p.perception)), p, SensorDef{}));
  }
  for (bool drift : {false, true}) {
    BatchOptions b;
    b.noise_seed = 23;
    b.odometry.drift = drift;
    b.threads = 1;
    const auto one = RunBatch(factories, scenarios, RobotDef{}, SensorDef{}, b);
    b.threads = 2;
    const auto two = RunBatch(factories, scenarios, RobotDef{}, SensorDef{}, b);
    ASSERT_EQ(one.size(), factories.size() * scenarios.size());
    ASSERT_EQ(two.size(), one.size());
    for (std::size_t i = 0; i < one.size(); ++i) {
      ExpectSameResult(one[i], two[i], scenarios[i % scenarios.size()].name + " controller " +
                                           std::to_string(i / scenarios.size()) + (drift ? " drift" : ""));
    }
    // The modes do steer differently (the comparison is not vacuous).
    int differ = 0;
    for (std::size_t s = 0; s < scenarios.size(); ++s) {
      differ += one[s].final_pose.x_m != one[scenarios.size() + s].final_pose.x_m;
      differ += one[s].final_pose.x_m != one[2 * scenarios.size() + s].final_pose.x_m;
    }
    EXPECT_GT(differ, 0);
  }
}

TEST(Pipeline, BeginForgetsThePreviousEpisode) {
  // One controller reused for episode A then B gives B exactly as a fresh one.
  std::vector<Scenario> scenarios = Mixed();
  AttachPriorMapCaches(scenarios);
  for (GuidanceMode m : {GuidanceMode::kGoal, GuidanceMode::kMap, GuidanceMode::kOnline}) {
    const PipelineOptions p = Shipped(m);
    const ControllerFactory f = MakePipelineFactory(MakeFuzzyControllerFactory(Handmade(p.perception)), p, SensorDef{});
    std::unique_ptr<Controller> reused = f(), fresh = f();
    RunOne(scenarios[0], *reused, 0, nullptr);
    const EpisodeResult a = RunOne(scenarios[1], *reused, 1, nullptr);
    const EpisodeResult b = RunOne(scenarios[1], *fresh, 1, nullptr);
    ExpectSameResult(a, b, std::string("mode ") + ToString(m));
    // Map mode across two scenarios with the same grid (the observed layer is reused).
    RunOne(scenarios[2], *reused, 2, nullptr);
    std::unique_ptr<Controller> fresh2 = f();
    ExpectSameResult(RunOne(scenarios[0], *reused, 0, nullptr), RunOne(scenarios[0], *fresh2, 0, nullptr),
                     std::string("mode ") + ToString(m) + " again");
  }
}

TEST(Pipeline, MemoryRewritesTheSectorInputsTheLocalControllerSees) {
  // A recording local controller: what reaches it after the pipeline.
  struct Recorder : Controller {
    std::vector<Observation>* seen;
    explicit Recorder(std::vector<Observation>* s) : seen(s) {}
    Command Act(const Observation& o) override {
      seen->push_back(o);
      return Command{0.0, 0.8};  // turn left on the spot
    }
  };
  // A pillar 1.5 m ahead; the robot turns left on the spot, so the pillar
  // leaves the camera's view on the right after about 25 deg.
  Scenario s;
  s.name = "pillar";
  Obstacle pillar;
  pillar.shape = Obstacle::Shape::kCircle;
  pillar.pose = {1.5, 0.0, 0.0};
  pillar.radius_m = 0.2;
  s.obstacles = {pillar};
  s.start = {0.0, 0.0, 0.0};
  s.goal = {0.0, 3.0};
  s.timeout_s = 1.5;
  std::vector<Observation> seen;
  PipelineOptions p = Shipped(GuidanceMode::kGoal);
  PipelineController c(std::make_unique<Recorder>(&seen), p, SensorDef{});
  std::vector<TraceRow> trace;
  RunOne(s, c, 0, &trace);
  ASSERT_EQ(seen.size(), trace.size());
  int more = 0;
  for (std::size_t k = 0; k < seen.size(); ++k) {
    // Goal guidance: the goal inputs are untouched.
    EXPECT_EQ(seen[k].goal_distance_m, trace[k].goal_distance_m);
    EXPECT_EQ(seen[k].goal_heading_rad, trace[k].goal_heading_rad);
    EXPECT_TRUE(SameBits(seen[k].sector_left_m, trace[k].input_sector_left_m));
    // Memory and the 45 deg sides only ever add readings: never farther than the camera's.
    if (!std::isnan(trace[k].sector_left_m)) {
      EXPECT_LE(seen[k].sector_left_m, trace[k].sector_left_m + 1e-12) << k;
    }
    if (!std::isnan(trace[k].sector_right_m)) {
      EXPECT_LE(seen[k].sector_right_m, trace[k].sector_right_m + 1e-12) << k;
    }
    // Turning left, what was seen ahead passes to the robot's right.
    more += std::isnan(trace[k].sector_right_m) && !std::isnan(seen[k].sector_right_m);
  }
  EXPECT_GT(more, 5) << "turning left, memory keeps the pillar the camera no longer sees";
  // ... at its distance from the sensor: 1.5 + 0.087 - 0.2 m, give or take
  // the pillar's curvature and the depth noise.
  for (std::size_t k = 0; k < seen.size(); ++k) {
    if (std::isnan(trace[k].sector_right_m) && !std::isnan(seen[k].sector_right_m)) {
      EXPECT_NEAR(seen[k].sector_right_m, 1.5 + 0.087 - 0.2, 0.05) << k;
    }
  }
}

TEST(Pipeline, InvalidOptionsAreRefused) {
  PipelineOptions p;
  p.perception.memory_s = -1.0;
  ASSERT_TRUE(Validate(p).has_value());
  EXPECT_EQ(Validate(p)->rfind("PerceptionOptions::memory_s", 0), 0u);
  const ControllerFactory local = MakeFuzzyControllerFactory(Handmade());
  EXPECT_THROW(MakePipelineFactory(local, p, SensorDef{}), std::invalid_argument);
  EXPECT_THROW(MakePipelineFactory(ControllerFactory{}, PipelineOptions{}, SensorDef{}), std::invalid_argument);
  EXPECT_THROW(PipelineController(nullptr, PipelineOptions{}, SensorDef{}), std::invalid_argument);
  p = PipelineOptions{};
  p.guidance.lookahead_m = 20.0;
  EXPECT_THROW(MakePipelineFactory(local, p, SensorDef{}), std::invalid_argument);
}

}  // namespace
}  // namespace flctune::sim
