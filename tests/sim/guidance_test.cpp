// Path guidance: the carrot and the remaining path length, the prior map
// shared between scenario copies and threads, online replanning around a
// dead end, and the refusals of CheckGuidance.
#include "flctune/sim/guidance.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <thread>
#include <vector>

#include "flctune/sim/episode.hpp"
#include "flctune/sim/grid.hpp"
#include "flctune/sim/pipeline.hpp"
#include "sim/test_scenes.hpp"

namespace flctune::sim {
namespace {

constexpr double kPi = 3.141592653589793;
using test::Box;
using test::UTrap;


// An 8 x 6 m room with a 2 x 3 m block in the middle, start and goal on
// either side of it: the path must bend around the block.
Scenario BlockRoom() {
  Scenario s;
  s.name = "block-room";
  s.source = "test";
  s.min_corner = {-0.1, -0.1};
  s.max_corner = {8.1, 6.1};
  s.obstacles = {Box(4.0, -0.05, 8.2, 0.1), Box(4.0, 6.05, 8.2, 0.1), Box(-0.05, 3.0, 0.1, 6.2), Box(8.05, 3.0, 0.1, 6.2),
                 Box(4.0, 2.5, 2.0, 3.0)};
  s.start = {1.0, 2.5, 0.0};
  s.goal = {7.0, 2.5};
  return s;
}

GuidanceOptions Mode(GuidanceMode m, double lookahead_m = 1.0) {
  GuidanceOptions g;
  g.mode = m;
  g.lookahead_m = lookahead_m;
  return g;
}

EpisodeInfo InfoFor(const Scenario& s) {
  EpisodeInfo info;
  info.scenario = &s;
  info.start = s.start;
  info.goal_odom = s.goal;
  return info;
}

Observation At(const Pose2& p, double t, const Vec2& goal) {
  Observation o;
  o.time_s = t;
  o.odom_pose = p;
  o.goal_odom = goal;
  GoalInRobotFrame(p, goal, &o.goal_distance_m, &o.goal_heading_rad);
  return o;  // no rays: nothing observed
}

// Arc length of a polyline up to the point nearest q (the first nearest),
// and that distance.
struct Projection {
  double s = 0.0, distance = 0.0;
  Vec2 point;
};
Projection Project(const std::vector<Vec2>& path, Vec2 q) {
  Projection best{0.0, std::numeric_limits<double>::infinity(), {}};
  double s = 0.0;
  for (std::size_t k = 0; k + 1 < path.size(); ++k) {
    const Vec2 a = path[k], b = path[k + 1];
    const double ex = b.x_m - a.x_m, ey = b.y_m - a.y_m, len = std::hypot(ex, ey);
    double f = len > 0.0 ? ((q.x_m - a.x_m) * ex + (q.y_m - a.y_m) * ey) / (len * len) : 0.0;
    f = std::max(0.0, std::min(1.0, f));
    const Vec2 p{a.x_m + f * ex, a.y_m + f * ey};
    const double d = std::hypot(p.x_m - q.x_m, p.y_m - q.y_m);
    if (d < best.distance) best = {s + f * len, d, p};
    s += len;
  }
  return best;
}
double Length(const std::vector<Vec2>& path) {
  double l = 0.0;
  for (std::size_t k = 1; k < path.size(); ++k) l += std::hypot(path[k].x_m - path[k - 1].x_m, path[k].y_m - path[k - 1].y_m);
  return l;
}
// The point at arc length s.
Vec2 PointAt(const std::vector<Vec2>& path, double s) {
  for (std::size_t k = 0; k + 1 < path.size(); ++k) {
    const double len = std::hypot(path[k + 1].x_m - path[k].x_m, path[k + 1].y_m - path[k].y_m);
    if (s <= len && len > 0.0) {
      const double f = s / len;
      return {path[k].x_m + f * (path[k + 1].x_m - path[k].x_m), path[k].y_m + f * (path[k + 1].y_m - path[k].y_m)};
    }
    s -= len;
  }
  return path.back();
}

TEST(Guidance, GoalModePassesTheGoalInputsThrough) {
  Guidance g(Mode(GuidanceMode::kGoal), SensorDef{});
  const Scenario s = BlockRoom();
  g.Begin(InfoFor(s));
  Observation o = At({2.0, 1.0, 0.4}, 0.0, s.goal);
  const GuidanceOutput out = g.Update(o);
  EXPECT_EQ(out.goal_distance_m, o.goal_distance_m);
  EXPECT_EQ(out.goal_heading_rad, o.goal_heading_rad);
  EXPECT_FALSE(out.has_carrot);
  EXPECT_EQ(g.plans(), 0);
}

TEST(Guidance, OnlineFirstPlanIsTheStraightLineAndTheCarrotIsLookaheadAlongIt) {
  Scenario s;  // nothing known: the first plan ignores the world
  s.start = {0.5, -1.0, 0.3};
  s.goal = {5.5, 1.0};
  Guidance g(Mode(GuidanceMode::kOnline, 1.2), SensorDef{});
  g.Begin(InfoFor(s));
  const GuidanceOutput out = g.Update(At(s.start, 0.0, s.goal));
  ASSERT_TRUE(out.has_carrot);
  EXPECT_EQ(g.plans(), 1);
  ASSERT_EQ(g.path().size(), 2u);
  const double dx = s.goal.x_m - s.start.x_m, dy = s.goal.y_m - s.start.y_m, d = std::hypot(dx, dy);
  EXPECT_NEAR(out.carrot.x_m, s.start.x_m + 1.2 * dx / d, 1e-9);
  EXPECT_NEAR(out.carrot.y_m, s.start.y_m + 1.2 * dy / d, 1e-9);
  EXPECT_NEAR(out.goal_distance_m, d, 1e-9);
  EXPECT_NEAR(out.goal_heading_rad, std::atan2(dy, dx) - 0.3, 1e-9);
  // 0.3 m to the side of the line, 2 m along it: the carrot is 1.2 m beyond
  // the projection, not 1.2 m from the robot.
  const Vec2 u{dx / d, dy / d}, n{-dy / d, dx / d};
  const Pose2 off{s.start.x_m + 2.0 * u.x_m + 0.3 * n.x_m, s.start.y_m + 2.0 * u.y_m + 0.3 * n.y_m, 0.0};
  const GuidanceOutput o2 = g.Update(At(off, 0.1, s.goal));
  EXPECT_NEAR(o2.carrot.x_m, s.start.x_m + 3.2 * u.x_m, 1e-9);
  EXPECT_NEAR(o2.carrot.y_m, s.start.y_m + 3.2 * u.y_m, 1e-9);
  EXPECT_NEAR(o2.goal_distance_m, d - 2.0, 1e-9);
  // Near the goal the carrot is the goal itself.
  const Pose2 end{s.start.x_m + (d - 0.5) * u.x_m, s.start.y_m + (d - 0.5) * u.y_m, 0.0};
  const GuidanceOutput o3 = g.Update(At(end, 0.2, s.goal));
  EXPECT_NEAR(o3.carrot.x_m, s.goal.x_m, 1e-9);
  EXPECT_NEAR(o3.carrot.y_m, s.goal.y_m, 1e-9);
  EXPECT_NEAR(o3.goal_distance_m, 0.5, 1e-9);
  EXPECT_EQ(g.plans(), 1);  // on the path: no replanning
}

TEST(Guidance, MapModeCarrotIsLookaheadAheadAndGoalDistanceIsTheRemainingPath) {
  Scenario s = BlockRoom();
  std::vector<Scenario> one = {s};
  AttachPriorMapCaches(one);
  const double lookahead = 0.8;
  Guidance g(Mode(GuidanceMode::kMap, lookahead), SensorDef{});
  g.Begin(InfoFor(one[0]));
  const std::vector<Vec2> path = g.path();
  ASSERT_GE(path.size(), 3u);
  const double L = Length(path);
  // The path bends around the block: longer than the straight line.
  EXPECT_GT(L, std::hypot(s.goal.x_m - s.start.x_m, s.goal.y_m - s.start.y_m) + 0.5);
  int checked = 0;
  for (double along = 0.0; along < L - 0.3; along += 0.2) {
    // The robot 3 cm beside the path, heading along it.
    const Vec2 p = PointAt(path, along), q = PointAt(path, std::min(L, along + 0.05));
    const double yaw = std::atan2(q.y_m - p.y_m, q.x_m - p.x_m);
    const Pose2 pose{p.x_m - 0.03 * std::sin(yaw), p.y_m + 0.03 * std::cos(yaw), yaw};
    const GuidanceOutput out = g.Update(At(pose, 0.1 * checked, s.goal));
    ASSERT_TRUE(out.has_carrot);
    ASSERT_EQ(g.path().size(), path.size()) << "no replanning on the path";
    const Projection robot = Project(path, {pose.x_m, pose.y_m});
    const Projection carrot = Project(path, out.carrot);
    EXPECT_LT(carrot.distance, 1e-9) << "the carrot lies on the path";
    EXPECT_NEAR(carrot.s - robot.s, std::min(lookahead, L - robot.s), 1e-6) << "at " << along;
    EXPECT_NEAR(out.goal_distance_m, L - robot.s, 1e-6) << "at " << along;
    EXPECT_NEAR(std::remainder(out.goal_heading_rad -
                                   (std::atan2(out.carrot.y_m - pose.y_m, out.carrot.x_m - pose.x_m) - yaw),
                               2.0 * kPi),
                0.0, 1e-12);
    ++checked;
  }
  EXPECT_GT(checked, 20);
  EXPECT_EQ(g.plans(), 0);  // the shared plan from the start was used throughout
  // The path keeps the robot radius from the block.
  for (const Vec2& p : path) EXPECT_GE(StaticClearance(s.obstacles, p), 0.178);
}

TEST(Guidance, FarFromThePathItReplans) {
  std::vector<Scenario> v = {BlockRoom()};
  AttachPriorMapCaches(v);
  const Scenario& s = v[0];
  Guidance g(Mode(GuidanceMode::kMap), SensorDef{});
  g.Begin(InfoFor(s));
  ASSERT_FALSE(g.path().empty());
  const Pose2 away{2.0, 5.3, 0.0};  // 1 m or more from the first path
  ASSERT_GT(Project(g.path(), {away.x_m, away.y_m}).distance, 0.6);
  const GuidanceOutput out = g.Update(At(away, 1.0, s.goal));
  EXPECT_EQ(g.plans(), 1);
  EXPECT_NEAR(g.path().front().x_m, away.x_m, 1e-12);
  EXPECT_NEAR(g.path().front().y_m, away.y_m, 1e-12);
  EXPECT_NEAR(out.goal_distance_m, Length(g.path()), 1e-9);
  // Within min_replan_interval_s (0.5 s) it does not plan again, even far away.
  g.Update(At({6.5, 0.5, 0.0}, 1.2, s.goal));
  EXPECT_EQ(g.plans(), 1);
  g.Update(At({6.5, 0.5, 0.0}, 1.6, s.goal));
  EXPECT_EQ(g.plans(), 2);
}

// A robot has no scenario map (the ROS node): map mode follows the path a
// planner gives with the observations and never plans itself.
TEST(Guidance, MapModeWithoutAMapFollowsTheOutsidePath) {
  Scenario s;
  s.map_known = false;
  s.start = {0.0, 0.0, 0.0};
  s.goal = {4.0, 3.0};
  Guidance g(Mode(GuidanceMode::kMap, 1.0), SensorDef{});
  g.Begin(InfoFor(s));
  EXPECT_TRUE(g.path().empty());
  // No path yet: the goal fallback.
  Observation o = At(s.start, 0.0, s.goal);
  GuidanceOutput out = g.Update(o);
  EXPECT_FALSE(out.has_carrot);
  EXPECT_EQ(out.goal_distance_m, o.goal_distance_m);
  EXPECT_EQ(out.goal_heading_rad, o.goal_heading_rad);
  EXPECT_EQ(g.plans(), 0);
  // An L-shaped path that stops 1 m short of the goal: extended to it.
  const std::vector<Vec2> plan = {{0.0, 0.0}, {4.0, 0.0}, {4.0, 2.0}};
  const auto with_plan = [&](const Pose2& p, double t) {
    Observation q = At(p, t, s.goal);
    q.plan_m = plan.data();
    q.num_plan_points = static_cast<int>(plan.size());
    q.plan_version = 7;
    return q;
  };
  out = g.Update(with_plan({1.0, 0.2, 0.0}, 0.1));
  ASSERT_TRUE(out.has_carrot);
  EXPECT_EQ(g.plans(), 1);
  ASSERT_EQ(g.path().size(), 4u);
  EXPECT_EQ(g.path().back().x_m, s.goal.x_m);
  EXPECT_EQ(g.path().back().y_m, s.goal.y_m);
  EXPECT_NEAR(out.carrot.x_m, 2.0, 1e-12);
  EXPECT_NEAR(out.carrot.y_m, 0.0, 1e-12);
  EXPECT_NEAR(out.goal_distance_m, 3.0 + 2.0 + 1.0, 1e-12);
  EXPECT_NEAR(out.goal_heading_rad, std::atan2(-0.2, 1.0), 1e-12);
  // Round the corner: the carrot follows the path, not the straight line.
  out = g.Update(with_plan({3.5, 0.1, 0.0}, 0.2));
  EXPECT_NEAR(out.carrot.x_m, 4.0, 1e-12);
  EXPECT_NEAR(out.carrot.y_m, 0.5, 1e-12);
  // Far from the path and stuck for long: still no planning of its own.
  out = g.Update(with_plan({0.0, 2.5, 0.0}, 30.0));
  EXPECT_TRUE(out.has_carrot);
  EXPECT_EQ(g.plans(), 1);
  // An empty path (the planner has none): the goal fallback again.
  o = At({1.0, 1.0, 0.0}, 30.1, s.goal);
  o.plan_version = 8;
  out = g.Update(o);
  EXPECT_FALSE(out.has_carrot);
  EXPECT_EQ(out.goal_distance_m, o.goal_distance_m);
  EXPECT_EQ(g.plans(), 2);
  // A new episode forgets the path until the next one.
  g.Begin(InfoFor(s));
  o = At(s.start, 0.0, s.goal);
  EXPECT_FALSE(g.Update(o).has_carrot);
}

TEST(Guidance, MapModeDoesNotDependOnWhetherTheScenarioHasACache) {
  // The cache is derived data (scenario.hpp): an episode on a scenario
  // without one must guide exactly as on one with one.
  std::vector<Scenario> cached = {BlockRoom()};
  AttachPriorMapCaches(cached);
  const Scenario bare = BlockRoom();
  ASSERT_FALSE(bare.prior_maps);
  Guidance a(Mode(GuidanceMode::kMap), SensorDef{}), b(Mode(GuidanceMode::kMap), SensorDef{});
  a.Begin(InfoFor(cached[0]));
  b.Begin(InfoFor(bare));
  const Pose2 p = cached[0].start;
  const GuidanceOutput oa = a.Update(At(p, 0.0, cached[0].goal)), ob = b.Update(At(p, 0.0, bare.goal));
  ASSERT_EQ(a.path().size(), b.path().size());
  for (std::size_t k = 0; k < a.path().size(); ++k) {
    EXPECT_EQ(a.path()[k].x_m, b.path()[k].x_m) << k;
    EXPECT_EQ(a.path()[k].y_m, b.path()[k].y_m) << k;
  }
  EXPECT_EQ(oa.carrot.x_m, ob.carrot.x_m);
  EXPECT_EQ(oa.goal_distance_m, ob.goal_distance_m);
  EXPECT_EQ(a.plans(), b.plans());
  // And whole episodes.
  const SensorDef sensor;
  GoalSeekerOptions gs;
  gs.stop_m = 0.5;
  PipelineOptions po;
  po.guidance = Mode(GuidanceMode::kMap, 0.8);
  PipelineController ca(std::make_unique<GoalSeeker>(gs), po, sensor), cb(std::make_unique<GoalSeeker>(gs), po, sensor);
  const EpisodeResult ra = RunEpisode(cached[0], RobotDef{}, sensor, ca, EpisodeOptions{});
  const EpisodeResult rb = RunEpisode(bare, RobotDef{}, sensor, cb, EpisodeOptions{});
  EXPECT_EQ(ra.outcome, rb.outcome);
  EXPECT_EQ(ra.time_s, rb.time_s);
  EXPECT_EQ(ra.final_pose.x_m, rb.final_pose.x_m);
  EXPECT_EQ(ra.path_length_m, rb.path_length_m);
}

TEST(PriorMapCache, CopiesOfAScenarioShareOneMap) {
  std::vector<Scenario> v = {BlockRoom()};
  AttachPriorMapCaches(v);
  const Scenario a = v[0], b = v[0];  // copies share the cache
  const GuidanceOptions o = Mode(GuidanceMode::kMap);
  const std::shared_ptr<const PriorMap> m = a.prior_maps->Get(a, o.planner);
  ASSERT_TRUE(m);
  EXPECT_EQ(m.get(), b.prior_maps->Get(b, o.planner).get());
  ASSERT_TRUE(m->initial.found);
  const long before = m.use_count();
  Guidance ga(o, SensorDef{}), gb(o, SensorDef{});
  ga.Begin(InfoFor(a));
  gb.Begin(InfoFor(b));
  EXPECT_EQ(m.use_count(), before + 2) << "each Guidance holds the cached map, none built its own";
  EXPECT_EQ(ga.path().size(), m->initial.points.size());
  for (std::size_t k = 0; k < ga.path().size(); ++k) {
    EXPECT_EQ(ga.path()[k].x_m, m->initial.points[k].x_m);
    EXPECT_EQ(gb.path()[k].y_m, m->initial.points[k].y_m);
  }
  // Other planner settings: another map.
  PlannerOptions coarse = o.planner;
  coarse.resolution_m = 0.2;
  const auto c = a.prior_maps->Get(a, coarse);
  EXPECT_NE(c.get(), m.get());
  EXPECT_EQ(c->layer.resolution_m(), 0.2);
  EXPECT_LT(c->layer.width(), m->layer.width());
  EXPECT_EQ(a.prior_maps->Get(a, coarse).get(), c.get());
}

TEST(PriorMapCache, ConcurrentGetsReturnOneMap) {
  for (int round = 0; round < 5; ++round) {
    std::vector<Scenario> v = {BlockRoom()};
    AttachPriorMapCaches(v);
    const PlannerOptions o;
    std::atomic<int> ready{0};
    const PriorMap* got[4] = {nullptr, nullptr, nullptr, nullptr};
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t) {
      threads.emplace_back([&, t] {
        const Scenario copy = v[0];
        ++ready;
        while (ready.load() < 4) {
        }
        got[t] = copy.prior_maps->Get(copy, o).get();
      });
    }
    for (std::thread& t : threads) t.join();
    ASSERT_NE(got[0], nullptr);
    for (int t = 1; t < 4; ++t) EXPECT_EQ(got[t], got[0]) << "round " << round;
  }
}


TEST(Guidance, OnlineRoutesAroundADeadEndItDiscovered) {
  const Scenario s = UTrap();
  const SensorDef sensor;
  GoalSeekerOptions gs;
  gs.v_max_mps = 0.4;
  gs.k_w = 2.0;
  gs.stop_m = 0.5;
  // Camera only, steering to the goal: it drives into the U and stays there.
  GoalSeeker bare(gs);
  const EpisodeResult trapped = RunEpisode(s, RobotDef{}, sensor, bare, EpisodeOptions{});
  EXPECT_FALSE(trapped.success());
  // Online guidance: the back wall, then the arms, become walls on the grid
  // and the plan leads out of the U and around it.
  PipelineOptions p;
  p.guidance.mode = GuidanceMode::kOnline;
  p.guidance.lookahead_m = 0.8;
  PipelineController online(std::make_unique<GoalSeeker>(gs), p, sensor);
  std::vector<TraceRow> trace;
  EpisodeOptions eo;
  eo.trace = &trace;
  const EpisodeResult r = RunEpisode(s, RobotDef{}, sensor, online, eo);
  EXPECT_TRUE(r.success()) << ToString(r.outcome) << " at (" << r.final_pose.x_m << ", " << r.final_pose.y_m << ")";
  EXPECT_GT(online.guidance().plans(), 1);
  // The first plan was the straight line into the trap; the robot got out of it.
  ASSERT_EQ(online.guidance().first_path().size(), 2u);
  bool left_the_line = false;
  for (const TraceRow& t : trace) left_the_line = left_the_line || std::fabs(t.y_m) > 1.2;
  EXPECT_TRUE(left_the_line);
  ASSERT_NE(online.guidance().observed(), nullptr);
}

TEST(CheckGuidance, RefusesBadStartsAndGoalsAndMapModeWithoutAMap) {
  Scenario s = BlockRoom();
  const GuidanceOptions map = Mode(GuidanceMode::kMap), online = Mode(GuidanceMode::kOnline), goal = Mode(GuidanceMode::kGoal);
  EXPECT_FALSE(CheckGuidance(s, map).has_value());
  EXPECT_FALSE(CheckGuidance(s, online).has_value());
  // The start inside the block.
  Scenario bad = s;
  bad.start = {4.0, 2.5, 0.0};
  auto e = CheckGuidance(bad, map);
  ASSERT_TRUE(e.has_value());
  EXPECT_NE(e->find("the start (4, 2.5) is inside an obstacle"), std::string::npos) << *e;
  EXPECT_TRUE(CheckGuidance(bad, online).has_value());
  EXPECT_FALSE(CheckGuidance(bad, goal).has_value()) << "goal mode plans nothing";
  // The goal 0.1 m from the block's face: closer than the robot radius.
  bad = s;
  bad.goal = {5.1, 2.5};
  e = CheckGuidance(bad, online);
  ASSERT_TRUE(e.has_value());
  EXPECT_NE(e->find("the goal (5.1, 2.5)"), std::string::npos) << *e;
  EXPECT_NE(e->find("clearance 0.1"), std::string::npos) << *e;
  // No map (a BARN world): map mode refused, online and goal fine.
  Scenario barn = s;
  barn.map_known = false;
  barn.name = "barn/world_3";
  barn.source = "barn:/data/barn";
  e = CheckGuidance(barn, map);
  ASSERT_TRUE(e.has_value());
  EXPECT_NE(e->find("'barn/world_3' comes without a map"), std::string::npos) << *e;
  EXPECT_NE(e->find("\"online\""), std::string::npos) << *e;
  EXPECT_FALSE(CheckGuidance(barn, online).has_value());
  EXPECT_FALSE(CheckGuidance(barn, goal).has_value());
}

TEST(Guidance, ValidateAndModeNames) {
  GuidanceOptions o;
  EXPECT_FALSE(Validate(o).has_value());
  o.lookahead_m = 0.0;
  ASSERT_TRUE(Validate(o).has_value());
  EXPECT_EQ(*Validate(o), "GuidanceOptions::lookahead_m = 0; must be in (0, 10]");
  EXPECT_THROW(Guidance(o, SensorDef{}), std::invalid_argument);
  o = GuidanceOptions{};
  o.planner.resolution_m = 0.0;
  ASSERT_TRUE(Validate(o).has_value());
  EXPECT_EQ(Validate(o)->rfind("GuidanceOptions::planner: PlannerOptions::resolution_m", 0), 0u) << *Validate(o);
  for (GuidanceMode m : {GuidanceMode::kGoal, GuidanceMode::kMap, GuidanceMode::kOnline}) {
    EXPECT_EQ(GuidanceModeFromString(ToString(m)), m);
  }
  EXPECT_THROW(GuidanceModeFromString("gps"), std::invalid_argument);
}

}  // namespace
}  // namespace flctune::sim
