// ros/src/controller_core.cpp: the controller node's logic. The closed loop
// through it (the messages' fields, no ROS) reproduces `flctune eval`
// exactly; stale or missing input, a malformed scan, no goal and a reached
// goal stop the robot.
#include "flctune/ros/controller_core.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "flctune/apps/controller_file.hpp"
#include "flctune/sim/episode.hpp"
#include "flctune/sim/robot_config.hpp"
#include "flctune/sim/scenario_set.hpp"

namespace flctune::ros {
namespace {

const char* kController = FLCTUNE_SOURCE_DIR "/configs/controllers/paper_handmade.fll";

// The LaserScan flctune_ros_sim publishes for an observation (float ranges).
struct Scan {
  std::vector<float> ranges;
  ScanView view;
};
Scan ScanOf(const sim::RangeSensor& sensor, const sim::Observation& o) {
  Scan s;
  s.ranges.resize(static_cast<std::size_t>(o.num_rays));
  for (int i = 0; i < o.num_rays; ++i) s.ranges[static_cast<std::size_t>(i)] = static_cast<float>(o.ray_m[i]);
  const sim::SensorDef& d = sensor.def();
  s.view.angle_min_rad = static_cast<float>(sensor.ray_angle_rad(0));
  s.view.angle_max_rad = static_cast<float>(sensor.ray_angle_rad(d.num_rays - 1));
  s.view.angle_increment_rad = static_cast<float>(d.fov_rad / d.num_rays);
  s.view.range_min_m = static_cast<float>(d.min_range_m);
  s.view.range_max_m = static_cast<float>(d.max_range_m);
  s.view.ranges_m = s.ranges.data();
  s.view.num_ranges = o.num_rays;
  return s;
}

TEST(ControllerCore, TheLoopThroughTheNodeLogicIsTheEvalLoop) {
  const sim::RobotConfig robot;
  const apps::ControllerFile file = apps::LoadControllerFile(kController);
  const sim::ControllerFactory factory = apps::MakeControllerFactory(file, robot);
  sim::LoadOptions lo;
  lo.robot_radius_m = robot.robot.radius_m;
  const std::vector<sim::Scenario> scenarios = sim::LoadScenarioSet("room:count=4,seed=3", lo);
  sim::EpisodeOptions eo;
  eo.sensor_noise = false;
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    eo.noise_key = i;
    auto reference_controller = factory();
    const sim::EpisodeResult want = sim::RunEpisode(scenarios[i], robot.robot, robot.sensor, *reference_controller, eo);

    ControllerCore core(factory, robot.sensor, ControllerNodeOptions{});
    sim::EpisodeStepper episode(scenarios[i], robot.robot, robot.sensor, eo);
    core.SetGoal(scenarios[i].goal, 0.0);
    while (!episode.done()) {
      const sim::Observation& o = episode.Observe();
      const Scan scan = ScanOf(episode.sensor(), o);
      ASSERT_TRUE(core.SetScan(scan.view, o.time_s, nullptr));
      ASSERT_FALSE(core.Poll(o.time_s)) << "a scan waits for odometry as new as itself";
      core.SetOdom(o.odom_pose, o.v_mps, o.w_radps, o.time_s);
      const auto out = core.Poll(o.time_s);
      ASSERT_TRUE(out);
      ASSERT_TRUE(out->stepped) << ToString(out->state) << ": " << out->reason;
      for (const auto& [node, sim_value] : {std::pair{out->sector_left_m, o.sector_left_m}, std::pair{out->sector_center_m, o.sector_center_m},
                                            std::pair{out->sector_right_m, o.sector_right_m},
                                            std::pair{out->obstacle_distance_m, o.obstacle_distance_m}}) {
        EXPECT_TRUE(node == sim_value || (std::isnan(node) && std::isnan(sim_value))) << node << " vs " << sim_value;
      }
      sim::Command cmd;
      cmd.v_mps = out->v_mps;
      cmd.w_radps = out->w_radps;
      episode.Apply(cmd);
      ASSERT_FALSE(core.Poll(o.time_s)) << "one command per scan";
    }
    const sim::EpisodeResult got = episode.Result();
    EXPECT_EQ(got.outcome, want.outcome) << scenarios[i].name;
    EXPECT_EQ(got.time_s, want.time_s) << scenarios[i].name;
    EXPECT_EQ(got.path_length_m, want.path_length_m) << scenarios[i].name;
  }
}

// A controller that always drives: what reaches the robot is the node's.
sim::ControllerFactory Forward() {
  return [] { return std::make_unique<sim::FunctionController>([](const sim::Observation&) { return sim::Command{0.4, 0.1}; }); };
}

struct Inputs {
  std::vector<float> ranges = std::vector<float>(20, 2.0f);
  ScanView scan;
  Inputs() {
    const sim::SensorDef d;
    const double w = d.fov_rad / 20;
    scan.angle_min_rad = -0.5 * d.fov_rad + 0.5 * w;
    scan.angle_max_rad = scan.angle_min_rad + 19 * w;
    scan.angle_increment_rad = w;
    scan.range_min_m = 0.4;
    scan.range_max_m = 3.0;
    scan.ranges_m = ranges.data();
    scan.num_ranges = 20;
  }
};

TEST(ControllerCore, WithoutAGoalItIsIdleAndStill) {
  ControllerCore core(Forward(), sim::SensorDef{}, ControllerNodeOptions{});
  Inputs in;
  core.SetScan(in.scan, 0.0, nullptr);
  core.SetOdom({0, 0, 0}, 0, 0, 0.0);
  const auto out = core.Poll(0.0);
  ASSERT_TRUE(out);
  EXPECT_EQ(out->state, NodeState::kIdle);
  EXPECT_EQ(out->v_mps, 0.0);
  EXPECT_FALSE(out->stepped);
}

TEST(ControllerCore, StaleOrMissingInputStops) {
  ControllerNodeOptions o;
  o.scan_timeout_s = 0.5;
  ControllerCore core(Forward(), sim::SensorDef{}, o);
  Inputs in;
  core.SetGoal({5.0, 0.0}, 0.0);
  auto out = core.Poll(0.1);
  ASSERT_TRUE(out);
  EXPECT_EQ(out->state, NodeState::kStale);
  EXPECT_EQ(out->reason, "no scan yet");
  core.SetScan(in.scan, 0.1, nullptr);
  EXPECT_FALSE(core.Poll(0.1));  // the scan waits a control period for odometry
  out = core.Poll(0.2);
  ASSERT_TRUE(out);
  EXPECT_EQ(out->state, NodeState::kStale);
  EXPECT_EQ(out->reason, "no odometry yet");
  EXPECT_EQ(out->v_mps, 0.0);
  core.SetOdom({0, 0, 0}, 0, 0, 0.1);
  out = core.Poll(0.1);
  ASSERT_TRUE(out && out->stepped);
  EXPECT_EQ(out->v_mps, 0.4);
  EXPECT_EQ(out->w_radps, 0.1);
  // Odometry keeps coming, the scans stop: stale after scan_timeout_s.
  core.SetOdom({0.1, 0, 0}, 0.4, 0, 0.55);
  EXPECT_FALSE(core.Poll(0.55));  // 0.45 s: still fresh, nothing new to act on
  core.SetOdom({0.2, 0, 0}, 0.4, 0, 0.65);
  out = core.Poll(0.65);
  ASSERT_TRUE(out);
  EXPECT_EQ(out->state, NodeState::kStale);
  EXPECT_EQ(out->v_mps, 0.0);
  EXPECT_EQ(out->w_radps, 0.0);
  EXPECT_NE(out->reason.find("scan"), std::string::npos);
  // A fresh scan but old odometry: it waits one control period for newer
  // odometry, then the odometry is stale.
  core.SetScan(in.scan, 1.0, nullptr);
  EXPECT_FALSE(core.Poll(1.0));
  out = core.Poll(1.2);
  ASSERT_TRUE(out);
  EXPECT_EQ(out->state, NodeState::kStale);
  EXPECT_NE(out->reason.find("odometry"), std::string::npos);
  // Both fresh again: driving.
  core.SetScan(in.scan, 1.2, nullptr);
  core.SetOdom({0.2, 0, 0}, 0, 0, 1.2);
  out = core.Poll(1.2);
  ASSERT_TRUE(out && out->stepped);
  EXPECT_EQ(out->state, NodeState::kDriving);
}

TEST(ControllerCore, AMalformedScanIsRefusedAndStops) {
  ControllerCore core(Forward(), sim::SensorDef{}, ControllerNodeOptions{});
  Inputs in;
  core.SetGoal({5.0, 0.0}, 0.0);
  core.SetOdom({0, 0, 0}, 0, 0, 0.0);
  ASSERT_TRUE(core.SetScan(in.scan, 0.0, nullptr));
  ASSERT_TRUE(core.Poll(0.0)->stepped);
  ScanView bad = in.scan;
  bad.angle_increment_rad = std::nan("");
  std::string error;
  EXPECT_FALSE(core.SetScan(bad, 0.033, &error));
  EXPECT_NE(error.find("finite"), std::string::npos);
  core.SetOdom({0, 0, 0}, 0, 0, 0.033);
  auto out = core.Poll(0.033);
  ASSERT_TRUE(out);
  EXPECT_EQ(out->state, NodeState::kBadScan);
  EXPECT_FALSE(out->stepped);
  EXPECT_EQ(out->v_mps, 0.0);
  bad = in.scan;
  bad.num_ranges = 7;  // wrong size for its angles
  EXPECT_FALSE(core.SetScan(bad, 0.066, &error));
  EXPECT_EQ(core.Poll(0.066)->state, NodeState::kBadScan);
  // A good scan again: driving.
  ASSERT_TRUE(core.SetScan(in.scan, 0.1, nullptr));
  core.SetOdom({0, 0, 0}, 0, 0, 0.1);
  out = core.Poll(0.1);
  ASSERT_TRUE(out && out->stepped);
}

TEST(ControllerCore, AtTheGoalItStopsInStateReached) {
  ControllerNodeOptions o;
  o.goal_tolerance_m = 0.25;
  ControllerCore core(Forward(), sim::SensorDef{}, o);
  Inputs in;
  core.SetGoal({1.0, 0.0}, 0.0);
  core.SetScan(in.scan, 0.0, nullptr);
  core.SetOdom({0.8, 0.0, 0.0}, 0.3, 0, 0.0);
  auto out = core.Poll(0.0);
  ASSERT_TRUE(out);
  EXPECT_EQ(out->state, NodeState::kReached);
  EXPECT_EQ(out->v_mps, 0.0);
  EXPECT_EQ(out->w_radps, 0.0);
  // Stays reached until a new goal.
  core.SetScan(in.scan, 0.033, nullptr);
  core.SetOdom({1.5, 0.0, 0.0}, 0.0, 0, 0.033);
  EXPECT_EQ(core.Poll(0.033)->state, NodeState::kReached);
  core.SetGoal({4.0, 0.0}, 0.05);
  core.SetScan(in.scan, 0.066, nullptr);
  core.SetOdom({1.5, 0.0, 0.0}, 0.0, 0, 0.066);
  out = core.Poll(0.066);
  ASSERT_TRUE(out && out->stepped);
}

// guidance mode "map" on a robot: the controller follows the plan topic's
// path (guidance.hpp), a new goal elsewhere drops it, a non-finite pose is
// refused.
TEST(ControllerCore, AMapModeControllerFollowsThePlan) {
  const sim::RobotConfig robot;
  const apps::ControllerFile file = apps::LoadControllerFile(FLCTUNE_SOURCE_DIR "/configs/controllers/handmade_map.toml");
  ASSERT_EQ(file.pipeline.guidance.mode, sim::GuidanceMode::kMap);
  ControllerCore core(apps::MakeControllerFactory(file, robot), robot.sensor, ControllerNodeOptions{});
  Inputs in;
  const auto step = [&](double t) {
    core.SetScan(in.scan, t, nullptr);
    core.SetOdom({0.0, 0.0, 0.0}, 0.0, 0.0, t);
    const auto out = core.Poll(t);
    EXPECT_TRUE(out && out->stepped);
    return out ? out->command : sim::Command{};
  };
  core.SetGoal({0.0, 3.0}, 0.0);
  sim::Command c = step(0.0);
  EXPECT_TRUE(std::isnan(c.carrot_x_m)) << "no plan yet: the goal itself";
  const std::vector<sim::Vec2> plan = {{0.0, 0.0}, {2.0, 0.0}, {2.0, 3.0}, {0.0, 3.0}};
  std::string error;
  ASSERT_TRUE(core.SetPlan(plan, &error)) << error;
  c = step(0.1);
  EXPECT_NEAR(c.carrot_x_m, 0.8, 1e-12) << "lookahead_m = 0.8 along the path";
  EXPECT_NEAR(c.carrot_y_m, 0.0, 1e-12);
  EXPECT_FALSE(core.SetPlan({{0.0, 0.0}, {std::nan(""), 1.0}}, &error));
  EXPECT_NE(error.find("pose 1 of 2"), std::string::npos) << error;
  c = step(0.2);
  EXPECT_NEAR(c.carrot_x_m, 0.8, 1e-12) << "the refused plan left the old one";
  // A goal where the plan ends keeps it (the plan may come first); another drops it.
  core.SetGoal({0.0, 3.1}, 0.25);
  c = step(0.3);
  EXPECT_NEAR(c.carrot_x_m, 0.8, 1e-12);
  core.SetGoal({-3.0, 0.0}, 0.35);
  c = step(0.4);
  EXPECT_TRUE(std::isnan(c.carrot_x_m));
}

TEST(ControllerCore, BadOptionsAreRefused) {
  ControllerNodeOptions o;
  o.rate_hz = 0.0;
  EXPECT_THROW(ControllerCore(Forward(), sim::SensorDef{}, o), std::invalid_argument);
  o = ControllerNodeOptions{};
  o.scan_timeout_s = -1.0;
  EXPECT_THROW(ControllerCore(Forward(), sim::SensorDef{}, o), std::invalid_argument);
}

}  // namespace
}  // namespace flctune::ros
