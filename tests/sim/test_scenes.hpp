// Small hand-made scenes shared by the navigation-pipeline tests
// (planner_test, guidance_test, apps/controller_file_test).
#pragma once

#include "flctune/sim/grid.hpp"
#include "flctune/sim/scenario.hpp"

namespace flctune::sim::test {

// An axis-aligned box of w x h metres centred on (x, y).
inline Obstacle Box(double x, double y, double w, double h) {
  Obstacle o;
  o.shape = Obstacle::Shape::kBox;
  o.pose = {x, y, 0.0};
  o.half_width_m = 0.5 * w;
  o.half_height_m = 0.5 * h;
  return o;
}

inline Obstacle Segment(double ax, double ay, double bx, double by) {
  Obstacle o;
  o.shape = Obstacle::Shape::kSegment;
  o.a = {ax, ay};
  o.b = {bx, by};
  return o;
}

// A U-shaped trap opening towards the robot, between it and the goal: arms
// y = +-1.2 from x = 1.5 to 3.6, back wall at x = 3.5; start (0, 0) facing
// the goal (7, 0). No map (the BARN rules): only online guidance may plan.
inline Scenario UTrap() {
  Scenario s;
  s.name = "u-trap";
  s.source = "test";
  s.min_corner = {-1.5, -4.0};
  s.max_corner = {9.0, 4.0};
  s.obstacles = {Box(3.5, 0.0, 0.2, 2.6), Box(2.55, 1.2, 2.1, 0.2), Box(2.55, -1.2, 2.1, 0.2)};
  s.start = {0.0, 0.0, 0.0};
  s.goal = {7.0, 0.0};
  s.timeout_s = 90.0;
  s.map_known = false;
  ComputeShortestPath(s);
  return s;
}

}  // namespace flctune::sim::test
