// Analytic geometry of a scenario at one instant: ray casts and distances.
//
// Why analytic instead of b2World::RayCast: the sensor casts 20 rays per
// control step; a min-reduction over obstacles stored as a structure of
// arrays (circles, segments, boxes) is several times faster than Box2D's
// tree query + virtual callback, and it never sees the robot's own fixture.
// Box2D stays the authority on contacts (bumpers, world.hpp).
//
// Model
//   RayScene scene(scenario);          // static part shared (StaticScene), movers copied
//   scene.SetTime(t_s);                // moves the moving obstacles (ObstaclePath)
//   t = scene.CastRay(origin, unit direction, max_t)   // first hit in [0, max_t] or +inf
//   d = scene.Distance(point)          // signed distance to the nearest surface
//
//   Ray vs circle: |o + t d - c| = r, smallest t >= 0 (0 when o is inside).
//   Ray vs segment a + u e, u in [0, 1]: t = cross(a - o, e) / cross(d, e).
//   Ray vs box: slab test in the box frame (rotated boxes supported).
//   Arithmetic is single precision (as Box2D's), so results carry ~1e-6 m
//   of rounding at 10 m coordinates.
//
// Cost: the static obstacles are a StaticScene (static_scene.hpp): brute
// force over all of them in small scenes, a uniform grid walked along the ray
// in large ones (maps, BARN), so a cast costs what is near the ray, not the
// whole map. The result is the same float either way. Moving obstacles are
// always brute force (few, and they move). The static part comes from
// Scenario::static_scene when its fingerprint matches, else it is built here.
#pragma once

#include <cstddef>
#include <limits>
#include <memory>
#include <vector>

#include "flctune/sim/scenario.hpp"
#include "flctune/sim/static_scene.hpp"

namespace flctune::sim {

// The motion of a moving obstacle: its centre runs along the polyline of its
// waypoints at constant speed, starting at waypoints[0] at t = 0; with
// `loop` the path closes back to waypoints[0], otherwise it reverses at each
// end (ping-pong). A pure function of time, so moving obstacles are
// reproducible and need no state.
class ObstaclePath {
 public:
  ObstaclePath() = default;
  // Throws std::invalid_argument when the obstacle is not moving() or its
  // waypoints have zero total length.
  explicit ObstaclePath(const Obstacle& obstacle);

  Vec2 PositionAt(double t_s) const;
  double length_m() const { return cycle_m_; }

 private:
  std::vector<Vec2> points_;       // closed for loops
  std::vector<double> cumulative_; // arc length at each point
  double speed_mps_ = 0.0;
  double path_m_ = 0.0;            // length of the open (or closed) polyline
  double cycle_m_ = 0.0;           // length of one period: path_m_ (loop) or 2 path_m_
  bool loop_ = false;
};

class RayScene {
 public:
  RayScene() = default;
  // Throws std::invalid_argument for an obstacle with a negative or NaN size.
  explicit RayScene(const Scenario& scenario);

  // Places the moving obstacles at their positions at time t_s (>= 0).
  void SetTime(double t_s);

  // Distance along the unit direction (dx, dy) from (ox, oy) to the first
  // surface, in [0, max_t]; +infinity when nothing is hit within max_t.
  // 0 when the origin is inside an obstacle.
  float CastRay(float ox, float oy, float dx, float dy, float max_t) const;

  // Signed distance from (px, py) to the nearest obstacle surface (negative
  // inside); +infinity for an empty scene.
  float Distance(float px, float py) const;

  std::size_t obstacle_count() const {
    return (static_ ? static_->obstacles().size() : 0) + circles_.size() + boxes_.size();
  }
  // The static part (shared; null for a default-constructed scene).
  const std::shared_ptr<const StaticScene>& static_scene() const { return static_; }
  // Centres of the moving obstacles at the last SetTime, in scenario order.
  const std::vector<Vec2>& moving_positions() const { return moving_now_; }
  // Thread safety: const members may be called concurrently; SetTime may not.

 private:
  enum class Kind { kCircle, kBox };
  struct Moving {
    Kind kind;
    std::size_t slot;  // index in circles_ or boxes_
    ObstaclePath path;
  };

  std::shared_ptr<const StaticScene> static_;
  CircleArrays circles_;  // moving circles
  BoxArrays boxes_;       // moving boxes
  std::vector<Moving> moving_;
  std::vector<Vec2> moving_now_;
};

}  // namespace flctune::sim
