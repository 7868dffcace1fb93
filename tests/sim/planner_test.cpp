// The costmap and its A*: stamps, lethal cells, the cost that keeps paths in
// the middle of passages, walls without gaps, and escaping a squeezed start.
#include "flctune/sim/planner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "flctune/sim/generators.hpp"
#include "flctune/sim/grid.hpp"
#include "sim/test_scenes.hpp"

namespace flctune::sim {
namespace {

using test::Box;
using test::Segment;


// A 10 x 6 m room (inner faces x = 0, 10 and y = 0, 6) split by a wall at
// x = 5 (0.2 m thick) with a gap of `gap_m` centred on y = gap_y (no gap
// when gap_m = 0).
Scenario SplitRoom(double gap_m, double gap_y = 3.0) {
  Scenario s;
  s.name = "split-room";
  s.min_corner = {-0.1, -0.1};
  s.max_corner = {10.1, 6.1};
  s.obstacles = {Box(5.0, -0.05, 10.2, 0.1), Box(5.0, 6.05, 10.2, 0.1), Box(-0.05, 3.0, 0.1, 6.2), Box(10.05, 3.0, 0.1, 6.2)};
  if (gap_m <= 0.0) {
    s.obstacles.push_back(Box(5.0, 3.0, 0.2, 6.0));
  } else {
    const double lo = gap_y - 0.5 * gap_m, hi = gap_y + 0.5 * gap_m;
    s.obstacles.push_back(Box(5.0, 0.5 * lo, 0.2, lo));
    s.obstacles.push_back(Box(5.0, 0.5 * (hi + 6.0), 0.2, 6.0 - hi));
  }
  s.start = {1.0, 5.0, 0.0};
  s.goal = {9.0, 5.0};
  return s;
}

// The least static clearance along the path, sampled every 1 cm on every segment.
double PathClearance(const std::vector<Obstacle>& obstacles, const std::vector<Vec2>& path) {
  double c = StaticClearance(obstacles, path.front());
  for (std::size_t k = 1; k < path.size(); ++k) {
    const Vec2 a = path[k - 1], b = path[k];
    const int n = 1 + static_cast<int>(std::hypot(b.x_m - a.x_m, b.y_m - a.y_m) / 0.01);
    for (int j = 1; j <= n; ++j) {
      const double f = static_cast<double>(j) / n;
      c = std::min(c, StaticClearance(obstacles, {a.x_m + f * (b.x_m - a.x_m), a.y_m + f * (b.y_m - a.y_m)}));
    }
  }
  return c;
}

// y where the path crosses x = x0 (first crossing).
double CrossingY(const std::vector<Vec2>& path, double x0) {
  for (std::size_t k = 1; k < path.size(); ++k) {
    const Vec2 a = path[k - 1], b = path[k];
    if ((a.x_m - x0) * (b.x_m - x0) <= 0.0 && a.x_m != b.x_m) {
      return a.y_m + (x0 - a.x_m) / (b.x_m - a.x_m) * (b.y_m - a.y_m);
    }
  }
  return std::nan("");
}

TEST(CostLayer, StampsFollowTheHeaderFormula) {
  PlannerOptions o;  // res 0.1, radius 0.178, margin 0.1, cost radius 0.6
  CostLayer L({0.0, 0.0}, 41, 41, o);
  L.AddObstacle(20, 20);
  const auto at = [&](int dx, int dy) { return L.Index(20 + dx, 20 + dy); };
  EXPECT_TRUE(L.obstacle(at(0, 0)));
  EXPECT_FALSE(L.obstacle(at(1, 0)));
  // d = 0, 0.1, 0.141 <= 0.178: lethal; d = 0.2 is not.
  EXPECT_EQ(L.lethal(at(0, 0)), 1u);
  EXPECT_EQ(L.lethal(at(1, 0)), 1u);
  EXPECT_EQ(L.lethal(at(1, 1)), 1u);
  EXPECT_EQ(L.lethal(at(2, 0)), 0u);
  // d = 0.2, 0.224 <= 0.278: the inscribed band, 253.
  EXPECT_EQ(L.cost(at(2, 0)), 253u);
  EXPECT_EQ(L.cost(at(2, 1)), 253u);
  // d = 0.3: 253 (0.6 - 0.3) / (0.6 - 0.278) = 235.7 -> 236; d = 0.5: 78.6 -> 79.
  EXPECT_EQ(L.cost(at(0, 3)), 236u);
  EXPECT_EQ(L.cost(at(-5, 0)), 79u);
  // d = 0.6 and beyond: nothing.
  EXPECT_EQ(L.cost(at(6, 0)), 0u);
  EXPECT_EQ(L.cost(at(0, -7)), 0u);
  // A second obstacle adds its stamps (the raw sum is kept; A* caps at 253).
  L.AddObstacle(22, 20);
  EXPECT_EQ(L.cost(at(-5, 0)), 79u);             // 0.7 from the second: nothing added
  EXPECT_EQ(L.cost(at(1, 0)), 253u + 253u);      // 0.1 from both
  EXPECT_EQ(L.lethal(at(1, 0)), 2u);
  // Adding the same cell again changes nothing.
  L.AddObstacle(22, 20);
  EXPECT_EQ(L.lethal(at(1, 0)), 2u);
  // Outside the grid: no-op, and stamps near the edge are clipped.
  L.AddObstacle(-1, 5);
  L.AddObstacle(0, 0);
  EXPECT_EQ(L.lethal(L.Index(0, 0)), 1u);
}

TEST(CostLayer, RemoveUndoesAddExactly) {
  const Scenario s = SplitRoom(1.2);
  const CostLayer base = CostLayer::FromScenario(s, PlannerOptions{});
  CostLayer L = base;
  const std::vector<std::pair<int, int>> cells = {{30, 30}, {31, 30}, {31, 31}, {60, 12}, {0, 0}, {49, 30}, {30, 30}};
  for (auto [x, y] : cells) L.AddObstacle(x, y);
  bool changed = false;
  for (std::size_t i = 0; i < static_cast<std::size_t>(L.width()) * L.height(); ++i) {
    changed = changed || L.cost(i) != base.cost(i) || L.lethal(i) != base.lethal(i);
  }
  ASSERT_TRUE(changed);
  // Remove in another order; a cell that was already a wall cell stays (it
  // was not added), the others go.
  for (auto it = cells.rbegin(); it != cells.rend(); ++it) {
    if (!base.obstacle(base.Index(it->first, it->second))) L.RemoveObstacle(it->first, it->second);
  }
  for (std::size_t i = 0; i < static_cast<std::size_t>(L.width()) * L.height(); ++i) {
    ASSERT_EQ(L.cost(i), base.cost(i)) << i;
    ASSERT_EQ(L.lethal(i), base.lethal(i)) << i;
    ASSERT_EQ(L.obstacle(i), base.obstacle(i)) << i;
  }
  // On an empty layer, add then remove leaves zeros; Clear does too.
  CostLayer E({0.0, 0.0}, 30, 30, PlannerOptions{});
  E.AddObstacle(3, 4);
  E.AddObstacle(4, 4);
  E.RemoveObstacle(3, 4);
  E.RemoveObstacle(4, 4);
  E.RemoveObstacle(4, 4);  // twice: no underflow
  for (std::size_t i = 0; i < 900; ++i) {
    ASSERT_EQ(E.cost(i), 0u);
    ASSERT_EQ(E.lethal(i), 0u);
  }
  E.AddObstacle(10, 10);
  E.Clear();
  for (std::size_t i = 0; i < 900; ++i) ASSERT_EQ(E.cost(i) + E.lethal(i) + E.obstacle(i), 0u);
}

TEST(Planner, ShortestOnAnEmptyGridIsTheOctileDistance) {
  PlannerOptions o;
  o.cost_weight = 0.0;
  CostLayer L({0.0, 0.0}, 50, 30, o);
  Planner p;
  // From cell (0, 0) to cell (30, 10), both at their centres: 20 straight
  // and 10 diagonal steps.
  const PlanResult r = p.Plan(L, nullptr, L.CellCentre(0, 0), L.CellCentre(30, 10));
  ASSERT_TRUE(r.found);
  EXPECT_NEAR(r.length_m, 0.1 * (20.0 + 10.0 * std::sqrt(2.0)), 1e-9);
  EXPECT_EQ(r.points.front().x_m, 0.05);
  EXPECT_EQ(r.points.back().x_m, L.CellCentre(30, 10).x_m);
  // Outside the grid: not found.
  EXPECT_FALSE(p.Plan(L, nullptr, {-1.0, 0.5}, {1.0, 1.0}).found);
  EXPECT_FALSE(p.Plan(L, nullptr, {0.5, 0.5}, {5.5, 1.0}).found);
}

TEST(Planner, PathsKeepTheRobotRadiusFromStaticObstacles) {
  // Every point of every path, and the segments between them, at least the
  // robot radius from the scenario's static obstacles (exact distances).
  std::vector<Scenario> scenarios;
  for (int i = 0; i < 6; ++i) scenarios.push_back(GenerateRoom(RoomOptions{}, 31, i));
  for (int i = 0; i < 4; ++i) scenarios.push_back(GenerateCorridor(CorridorOptions{}, 32, i));
  scenarios.push_back(SplitRoom(0.9));
  const PlannerOptions o;
  Planner planner;
  for (const Scenario& s : scenarios) {
    const CostLayer L = CostLayer::FromScenario(s, o);
    const PlanResult r = planner.Plan(L, nullptr, {s.start.x_m, s.start.y_m}, s.goal);
    ASSERT_TRUE(r.found) << s.name;
    ASSERT_GE(r.points.size(), 2u);
    EXPECT_EQ(r.points.front().x_m, s.start.x_m) << s.name;
    EXPECT_EQ(r.points.back().y_m, s.goal.y_m) << s.name;
    EXPECT_GE(PathClearance(s.obstacles, r.points), o.robot_radius_m) << s.name;
    // Not absurdly long: within 1.5x the any-angle shortest path.
    if (s.shortest_path_m > 0.0) {
      EXPECT_LT(r.length_m, 1.5 * s.shortest_path_m + 0.5) << s.name;
    }
  }
}

TEST(Planner, AWideGapIsCrossedInItsMiddle) {
  // A 1.2 m gap at y in [2.4, 3.6]; start and goal at y = 5, so the shortest
  // route would graze the gap's upper edge. The cost term pulls it to the middle.
  const Scenario s = SplitRoom(1.2);
  Planner planner;
  const CostLayer L = CostLayer::FromScenario(s, PlannerOptions{});
  const PlanResult r = planner.Plan(L, nullptr, {s.start.x_m, s.start.y_m}, s.goal);
  ASSERT_TRUE(r.found);
  EXPECT_NEAR(CrossingY(r.points, 5.0), 3.0, 0.1);  // within one cell of the middle
  // Without the cost term it takes the upper edge, inflated by the robot radius.
  PlannerOptions flat;
  flat.cost_weight = 0.0;
  const CostLayer F = CostLayer::FromScenario(s, flat);
  const PlanResult f = planner.Plan(F, nullptr, {s.start.x_m, s.start.y_m}, s.goal);
  ASSERT_TRUE(f.found);
  EXPECT_GT(CrossingY(f.points, 5.0), 3.6 - flat.robot_radius_m - 0.2);
  EXPECT_LT(f.length_m, r.length_m);
}

TEST(Planner, NoPathThroughAWallWithoutAGap) {
  Planner planner;
  for (double gap : {0.0, 0.3}) {  // no gap; a gap narrower than the 0.356 m robot
    const Scenario s = SplitRoom(gap);
    const CostLayer L = CostLayer::FromScenario(s, PlannerOptions{});
    const PlanResult r = planner.Plan(L, nullptr, {s.start.x_m, s.start.y_m}, s.goal);
    EXPECT_FALSE(r.found) << "gap " << gap;
    EXPECT_TRUE(r.points.empty());
    EXPECT_GT(r.expanded, 100) << "it searched the start's half of the room";
  }
  // The same planner object still finds a path where there is one.
  const Scenario open = SplitRoom(0.9);
  const CostLayer L = CostLayer::FromScenario(open, PlannerOptions{});
  EXPECT_TRUE(planner.Plan(L, nullptr, {open.start.x_m, open.start.y_m}, open.goal).found);
}

TEST(Planner, ObstaclesOnTheExtraLayerBlockToo) {
  // A static map with a wide gap; the observed layer closes it.
  const Scenario s = SplitRoom(1.2);
  const PlannerOptions o;
  const CostLayer L = CostLayer::FromScenario(s, o);
  CostLayer seen(L.origin(), L.width(), L.height(), o);
  for (double y = 2.3; y <= 3.7; y += 0.05) seen.AddObstacle(seen.CellX(5.0), seen.CellY(y));
  Planner planner;
  EXPECT_FALSE(planner.Plan(L, &seen, {1.0, 5.0}, {9.0, 5.0}).found);
  for (double y = 2.3; y <= 3.7; y += 0.05) seen.RemoveObstacle(seen.CellX(5.0), seen.CellY(y));
  EXPECT_TRUE(planner.Plan(L, &seen, {1.0, 5.0}, {9.0, 5.0}).found);
}

TEST(Planner, EscapeLetsASqueezedStartLeave) {
  // A robot 0.1 m from a wall (less than its 0.178 m radius) on a 5 cm grid:
  // its cell and all eight neighbours are lethal.
  Scenario s;
  s.name = "squeezed";
  s.min_corner = {-2.0, -2.0};
  s.max_corner = {2.0, 2.0};
  s.obstacles = {Segment(0.0, -2.0, 0.0, 2.0)};
  const Vec2 start{0.1, 0.0}, goal{1.5, 1.0};
  PlannerOptions o;
  o.resolution_m = 0.05;
  o.escape_m = 0.0;
  Planner planner;
  const CostLayer stuck = CostLayer::FromScenario(s, o);
  const int sx = stuck.CellX(start.x_m), sy = stuck.CellY(start.y_m);
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) ASSERT_GT(stuck.lethal(stuck.Index(sx + dx, sy + dy)), 0u);
  }
  EXPECT_FALSE(planner.Plan(stuck, nullptr, start, goal).found);
  o.escape_m = 0.3;
  const CostLayer L = CostLayer::FromScenario(s, o);
  const PlanResult r = planner.Plan(L, nullptr, start, goal);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.points.front().x_m, start.x_m);
  // Once out of the escape zone the path keeps the radius: every point
  // farther than escape_m from the start has clearance >= the radius.
  for (const Vec2& p : r.points) {
    const double from_start = std::max(std::fabs(p.x_m - start.x_m), std::fabs(p.y_m - start.y_m));
    if (from_start > o.escape_m + o.resolution_m) {
      EXPECT_GE(StaticClearance(s.obstacles, p), o.robot_radius_m) << p.x_m << ", " << p.y_m;
    }
  }
}

TEST(Planner, ValidateAndSizesAreChecked) {
  PlannerOptions o;
  EXPECT_FALSE(Validate(o).has_value());
  o.cost_radius_m = 0.2;  // inside radius + margin
  ASSERT_TRUE(Validate(o).has_value());
  EXPECT_NE(Validate(o)->find("cost_radius_m"), std::string::npos);
  EXPECT_THROW(CostLayer({0.0, 0.0}, 10, 10, o), std::invalid_argument);
  EXPECT_THROW(CostLayer({0.0, 0.0}, 0, 10, PlannerOptions{}), std::invalid_argument);
  EXPECT_THROW(CostLayer({0.0, 0.0}, 5000, 5000, PlannerOptions{}), std::invalid_argument);
}

}  // namespace
}  // namespace flctune::sim
