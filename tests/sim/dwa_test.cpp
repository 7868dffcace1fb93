// The DWA baseline (sim/dwa.hpp): the dynamic window's samples against the
// robot's limits, the exact arcs, each cost term, and whole episodes (the
// goal of an empty room, a wall it must stop before, determinism).
#include "flctune/sim/dwa.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "flctune/sim/episode.hpp"
#include "flctune/sim/generators.hpp"
#include "sim/test_scenes.hpp"

namespace flctune::sim {
namespace {

constexpr double kPi = 3.141592653589793;

PipelineOptions Memory(GuidanceMode mode) {
  PipelineOptions p;
  p.perception.memory_s = 3.0;
  p.guidance.mode = mode;
  p.guidance.lookahead_m = 0.8;
  return p;
}

TEST(DwaWindow, SamplesStayInsideTheWindowAndTheLimits) {
  const DwaOptions o;
  const RobotDef robot;
  const double dv = robot.max_accel_mps2 * o.sim_period_s, dw = robot.max_alpha_radps2 * o.sim_period_s;
  for (double v : {0.0, 0.05, 0.3, 0.65, 0.7}) {
    for (double w : {-3.1, -1.0, 0.0, 0.2, 3.0}) {
      const std::vector<DwaVelocity> s = DynamicWindowSamples(o, robot, v, w);
      ASSERT_FALSE(s.empty()) << v << " " << w;
      double v_hi = -1.0, w_lo = 1e9, w_hi = -1e9;
      for (const DwaVelocity& x : s) {
        EXPECT_GE(x.v_mps, 0.0);
        EXPECT_LE(x.v_mps, robot.max_v_mps);
        EXPECT_GE(x.v_mps, v - dv - 1e-12);
        EXPECT_LE(x.v_mps, v + dv + 1e-12);
        EXPECT_LE(std::fabs(x.w_radps), robot.max_w_radps);
        EXPECT_GE(x.w_radps, w - dw - 1e-12);
        EXPECT_LE(x.w_radps, w + dw + 1e-12);
        // ROS's minimum-velocity rule.
        EXPECT_TRUE(x.v_mps + 1e-4 >= o.min_trans_vel_mps || std::fabs(x.w_radps) + 1e-4 >= o.min_rot_vel_radps);
        v_hi = std::max(v_hi, x.v_mps);
        w_lo = std::min(w_lo, x.w_radps);
        w_hi = std::max(w_hi, x.w_radps);
      }
      // The ends of the window are sampled.
      EXPECT_DOUBLE_EQ(v_hi, std::min(robot.max_v_mps, v + dv)) << v;
      EXPECT_DOUBLE_EQ(w_hi, std::min(robot.max_w_radps, w + dw)) << w;
      EXPECT_DOUBLE_EQ(w_lo, std::max(-robot.max_w_radps, w - dw)) << w;
    }
  }
}

TEST(DwaWindow, AtRestTheSamplesAreTheDocumentedGrid) {
  const DwaOptions o;  // 3 x 20 samples, window 0.2 s: v in [0, 0.2], w in [-0.4, 0.4]
  const std::vector<DwaVelocity> s = DynamicWindowSamples(o, RobotDef{}, 0.0, 0.0);
  // v = 0: only the two in-place turns at +-0.4 rad/s pass the minimum
  // velocities; v = 0.1 and 0.2: all 20 w values and the inserted zero.
  ASSERT_EQ(s.size(), 2u + 21u + 21u);
  EXPECT_EQ(s[0].v_mps, 0.0);
  EXPECT_DOUBLE_EQ(s[0].w_radps, -0.4);
  EXPECT_DOUBLE_EQ(s[1].w_radps, 0.4);
  EXPECT_DOUBLE_EQ(s[2].v_mps, 0.1);
  EXPECT_DOUBLE_EQ(s[2].w_radps, -0.4);
  EXPECT_EQ(s[12].w_radps, 0.0);  // inserted between -0.021 and +0.021
  EXPECT_DOUBLE_EQ(s.back().v_mps, 0.2);
  EXPECT_DOUBLE_EQ(s.back().w_radps, 0.4);
}

TEST(DwaArc, EndpointsAreTheAnalyticArc) {
  // Half a circle of radius v / w = 0.5 from the origin facing +x.
  const Pose2 half = ArcPose({0.0, 0.0, 0.0}, 0.5, 1.0, kPi);
  EXPECT_NEAR(half.x_m, 0.0, 1e-12);
  EXPECT_NEAR(half.y_m, 1.0, 1e-12);
  EXPECT_NEAR(half.yaw_rad, kPi, 1e-12);
  // A quarter turn to the right from (1, 2) facing +y: radius 0.4.
  const Pose2 q = ArcPose({1.0, 2.0, kPi / 2}, 0.2, -0.5, kPi);
  EXPECT_NEAR(q.x_m, 1.4, 1e-12);
  EXPECT_NEAR(q.y_m, 2.4, 1e-12);
  EXPECT_NEAR(q.yaw_rad, 0.0, 1e-12);
  // Straight.
  const Pose2 s = ArcPose({1.0, 1.0, kPi / 4}, 0.5, 0.0, 2.0);
  EXPECT_NEAR(s.x_m, 1.0 + std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(s.y_m, 1.0 + std::sqrt(0.5), 1e-12);
  // In place.
  const Pose2 r = ArcPose({1.0, 1.0, 0.0}, 0.0, 2.0, 0.5);
  EXPECT_EQ(r.x_m, 1.0);
  EXPECT_EQ(r.y_m, 1.0);
  EXPECT_NEAR(r.yaw_rad, 1.0, 1e-12);
}

TEST(DwaArc, StepsFollowTheGranularities) {
  const DwaOptions o;  // 1.7 s, 0.025 m, 0.1 rad
  EXPECT_EQ(ArcSteps(o, 0.5, 0.0), 34);   // 0.85 m / 0.025
  EXPECT_EQ(ArcSteps(o, 0.1, 2.0), 34);   // 3.4 rad / 0.1
  EXPECT_EQ(ArcSteps(o, 0.0, 0.0), 1);
}

TEST(DwaCost, InflationFollowsCostmap2d) {
  const DwaOptions o;  // radius 0.178 + padding 0.01, inflation 0.55, factor 10
  EXPECT_EQ(InflationCost(o, 0.178, 0.0), kDwaLethal);
  EXPECT_EQ(InflationCost(o, 0.178, 0.1), kDwaInscribed);
  EXPECT_EQ(InflationCost(o, 0.178, 0.188), kDwaInscribed);
  EXPECT_EQ(InflationCost(o, 0.178, 0.3), static_cast<std::uint8_t>(252.0 * std::exp(-10.0 * (0.3 - 0.188))));
  EXPECT_EQ(InflationCost(o, 0.178, 0.56), 0);
  for (double d = 0.19; d < 0.55; d += 0.01) EXPECT_GE(InflationCost(o, 0.178, d), InflationCost(o, 0.178, d + 0.01));
}

// A local plan along the x axis from the robot at the origin to (10, 0).
DwaLocalPlan AlongX(const DwaOptions& o) {
  DwaLocalPlan plan;
  MakeLocalPlan(o, {{-1.0, 0.0}, {10.0, 0.0}}, {0.0, 0.0}, {10.0, 0.0}, &plan);
  return plan;
}

TEST(DwaCost, TheLocalPlanEndsWhereThePathLeavesTheWindow) {
  DwaOptions o;
  const DwaLocalPlan plan = AlongX(o);
  ASSERT_EQ(plan.points.size(), 2u);
  EXPECT_EQ(plan.points[0].x_m, 0.0);                     // the robot's projection
  EXPECT_NEAR(plan.local_goal().x_m, 2.0, 1e-12);         // half of the 4 m window
  EXPECT_NEAR(plan.local_goal().y_m, 0.0, 1e-12);
  // No path: the straight line to the goal, cut at the window too; a goal
  // inside it is the local goal, and the front goal lies beyond it.
  DwaLocalPlan line;
  MakeLocalPlan(o, {}, {0.0, 0.0}, {0.0, 5.0}, &line);
  EXPECT_NEAR(line.local_goal().y_m, 2.0, 1e-12);
  MakeLocalPlan(o, {}, {0.0, 0.0}, {1.0, 0.0}, &line);
  EXPECT_NEAR(line.local_goal().x_m, 1.0, 1e-12);
  EXPECT_NEAR(line.front_goal.x_m, 1.0 + o.forward_point_distance_m, 1e-12);
}

TEST(DwaCost, EachTermOfAnEmptyCostmap) {
  DwaOptions o;
  const RobotDef robot;
  DwaCostmap costmap(o, robot.radius_m, 1.5);
  costmap.Build({0.0, 0.0}, {});
  const DwaLocalPlan plan = AlongX(o);
  // A left arc: its end lies off the path by |y|, short of the local goal.
  const DwaVelocity s{0.4, 0.3};
  const Pose2 end = ArcPose({0.0, 0.0, 0.0}, s.v_mps, s.w_radps, o.sim_time_s);
  const DwaScore score = ScoreTrajectory(o, costmap, plan, {0.0, 0.0, 0.0}, s);
  ASSERT_TRUE(score.valid);
  EXPECT_NEAR(score.path_m, end.y_m, 1e-9);
  EXPECT_NEAR(score.goal_m, std::hypot(2.0 - end.x_m, end.y_m), 1e-9);
  EXPECT_EQ(score.obstacle_cost, 0.0);
  const double fx = end.x_m + o.forward_point_distance_m * std::cos(end.yaw_rad);
  const double fy = end.y_m + o.forward_point_distance_m * std::sin(end.yaw_rad);
  const double expected = o.path_distance_bias * (end.y_m + fy) +
                          o.goal_distance_bias * (score.goal_m + std::hypot(2.0 - fx, fy));
  EXPECT_NEAR(score.total, expected, 1e-9);
  // Only the weights change the total.
  DwaOptions path_only = o;
  path_only.goal_distance_bias = 0.0;
  path_only.forward_point_distance_m = 0.0;
  EXPECT_NEAR(ScoreTrajectory(path_only, costmap, plan, {0.0, 0.0, 0.0}, s).total, o.path_distance_bias * end.y_m, 1e-9);
}

TEST(DwaCost, ObstacleCostIsTheMaximumCellCostAndLethalRejects) {
  DwaOptions o;
  const RobotDef robot;
  DwaCostmap costmap(o, robot.radius_m, 1.5);
  const DwaLocalPlan plan = AlongX(o);
  // A point 0.35 m beside the straight trajectory: passable, costed.
  costmap.Build({0.0, 0.0}, {{0.5125, 0.3625}});
  const DwaVelocity straight{0.5, 0.0};
  const DwaScore beside = ScoreTrajectory(o, costmap, plan, {0.0, 0.0, 0.0}, straight);
  ASSERT_TRUE(beside.valid);
  double max_cost = 0.0;
  const int n = ArcSteps(o, straight.v_mps, straight.w_radps);
  for (int k = 0; k <= n; ++k) {
    const Pose2 p = ArcPose({0.0, 0.0, 0.0}, straight.v_mps, straight.w_radps, o.sim_time_s * k / n);
    max_cost = std::max(max_cost, static_cast<double>(*costmap.Cost(p.x_m, p.y_m)));
  }
  EXPECT_GT(max_cost, 0.0);
  EXPECT_EQ(beside.obstacle_cost, max_cost);
  DwaCostmap empty(o, robot.radius_m, 1.5);
  empty.Build({0.0, 0.0}, {});
  const double free_total = ScoreTrajectory(o, empty, plan, {0.0, 0.0, 0.0}, straight).total;
  EXPECT_NEAR(beside.total - free_total, o.occdist_scale * max_cost, 1e-9);
  // A point on the trajectory: rejected.
  costmap.Build({0.0, 0.0}, {{0.5125, 0.0125}});
  EXPECT_FALSE(ScoreTrajectory(o, costmap, plan, {0.0, 0.0, 0.0}, straight).valid);
  // Beyond the costmap's reach: rejected (ROS rejects a trajectory leaving the local costmap).
  DwaCostmap small(o, robot.radius_m, 0.3);
  small.Build({0.0, 0.0}, {});
  EXPECT_FALSE(ScoreTrajectory(o, small, plan, {0.0, 0.0, 0.0}, straight).valid);
}

Scenario EmptyRoom() {
  Scenario s;
  s.name = "empty";
  s.source = "test";
  s.min_corner = {-1.0, -2.0};
  s.max_corner = {6.0, 3.0};
  s.start = {0.0, 0.0, 0.0};
  s.goal = {4.5, 1.5};
  s.timeout_s = 30.0;
  ComputeShortestPath(s);
  return s;
}

EpisodeResult RunDwa(const Scenario& s, const PipelineOptions& p, const DwaOptions& o = DwaOptions{}) {
  const ControllerFactory f = MakeDwaFactory(o, p, RobotDef{}, SensorDef{});
  std::unique_ptr<Controller> c = f();
  EpisodeOptions eo;
  eo.noise_seed = 7;
  return RunEpisode(s, RobotDef{}, SensorDef{}, *c, eo);
}

TEST(DwaEpisode, ReachesTheGoalOfAnEmptyRoom) {
  for (GuidanceMode mode : {GuidanceMode::kGoal, GuidanceMode::kOnline}) {
    const EpisodeResult r = RunDwa(EmptyRoom(), Memory(mode));
    EXPECT_EQ(r.outcome, Outcome::kSuccess) << ToString(mode);
    EXPECT_LT(r.time_s, 15.0) << ToString(mode);
  }
}

TEST(DwaEpisode, StopsBeforeAWallItCannotPass) {
  Scenario s = EmptyRoom();
  s.min_corner = {-1.0, -12.0};
  s.max_corner = {6.0, 12.0};
  s.goal = {4.5, 0.0};
  s.obstacles = {test::Box(2.0, 0.0, 0.2, 24.0)};  // wall to wall
  s.timeout_s = 20.0;
  const EpisodeResult r = RunDwa(s, Memory(GuidanceMode::kGoal));
  EXPECT_EQ(r.outcome, Outcome::kTimeout);
  EXPECT_GT(r.min_clearance_m, 0.0);
}

TEST(DwaEpisode, DeterministicForAnyThreadCount) {
  std::vector<Scenario> v;
  for (int i = 0; i < 3; ++i) v.push_back(GenerateRoom(RoomOptions{}, 4101, i));
  v.push_back(GenerateDynamic(DynamicOptions{}, 4103, 0));
  const ControllerFactory f = MakeDwaFactory(DwaOptions{}, Memory(GuidanceMode::kOnline), RobotDef{}, SensorDef{});
  BatchOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const std::vector<EpisodeResult> a = RunBatch({f}, v, RobotDef{}, SensorDef{}, one);
  const std::vector<EpisodeResult> b = RunBatch({f}, v, RobotDef{}, SensorDef{}, two);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].outcome, b[k].outcome) << k;
    EXPECT_EQ(a[k].time_s, b[k].time_s) << k;
    EXPECT_EQ(a[k].path_length_m, b[k].path_length_m) << k;
    EXPECT_EQ(a[k].min_clearance_m, b[k].min_clearance_m) << k;
  }
}

TEST(DwaOptions, ValidateNamesTheField) {
  DwaOptions o;
  EXPECT_FALSE(Validate(o));
  o.vth_samples = 0;
  ASSERT_TRUE(Validate(o));
  EXPECT_EQ(*Validate(o), "DwaOptions::vth_samples = 0; must be in [1, 200]");
  EXPECT_THROW(DwaController(o, RobotDef{}), std::invalid_argument);
  PipelineOptions no_memory;
  EXPECT_THROW(MakeDwaFactory(DwaOptions{}, no_memory, RobotDef{}, SensorDef{}), std::invalid_argument);
}

}  // namespace
}  // namespace flctune::sim
