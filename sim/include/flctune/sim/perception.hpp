// Perception stage of the navigation pipeline: an obstacle memory around the
// narrow depth camera, and the sector inputs of the local controller
// computed from it.
//
// Why: the Xtion sees 58.5 degrees. A corner the robot turns around leaves
// the field of view about a second before the robot's side reaches it, and
// the paper's controller, which sees only the current frame, then steers
// into it. A costmap does the same job for ROS's planners; this is the
// smallest version of it that the fuzzy controller's sector inputs need.
//
// Model (one Update per control step, all in the odometry frame):
//   1. forget   every remembered point older than memory_s, or farther than
//               memory_range_m from the sensor origin;
//   2. clear    a remembered point inside the field of view that a ray of
//               this frame passes: the ray's bearing is the nearest to the
//               point's, it passes within clear_width_m of the point, and
//               it reads at least clear_margin_m beyond it (a NaN ray
//               counts as "nothing up to max range" for points farther than
//               clear_nan_beyond_m, and clears nothing nearer, where NaN may
//               be the blind spot). So a person who walked away leaves no
//               ghost, and an obstacle in the blind spot is not forgotten;
//   3. remember every valid hit of this frame as a point (one point per
//               memory_cell_m square cell: a hit in an occupied cell
//               refreshes that cell's point instead of adding one);
//   4. sectors  left / centre / right = the minimum range from the sensor
//               origin of the points and this frame's hits whose bearing
//               lies in [c, o] / [-c, c] / [-o, -c] (c = center_half_rad,
//               o = side_outer_rad, + = left); obstacle_distance = the same
//               minimum over [-obstacle_half_rad, obstacle_half_rad] (and,
//               with obstacle_band_m > 0, over the points ahead within that
//               lateral distance of the sensor axis only). NaN
//               where nothing is there (the controller's NaN policy then
//               says "far").
// With memory_s = 0 and the sensor's own sectors (custom_sectors = false),
// the stage is the identity: the controller gets the sensor's reading bit
// for bit (the paper's camera-only controller).
//
// Cost: O(points + rays) per step, no allocation after construction (the
// point pool, the cell hash and the scan lists are sized once). The pool
// holds `capacity` points; when it is full new hits are dropped until old
// ones are forgotten (never happens at the defaults: a camera frame adds at
// most 20 points and the cells deduplicate a wall seen again).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "flctune/sim/controller.hpp"
#include "flctune/sim/sensor.hpp"

namespace flctune::sim {

struct PerceptionOptions {
  // How long a hit is remembered [s]; [0, 60]. 0 = no memory.
  double memory_s = 0.0;
  // Points farther than this from the sensor origin are forgotten [m]; (0, 50].
  double memory_range_m = 4.0;
  // Deduplication cell [m]; [0.005, 1].
  double memory_cell_m = 0.05;
  // A ray clears a point when it reads at least this much beyond it [m]; [0, 2].
  // Larger than the depth noise at 3 m (about 0.013 m) by a wide margin.
  double clear_margin_m = 0.15;
  // ... and passes within this lateral distance of it [m]; [0, 1].
  double clear_width_m = 0.05;
  // A NaN ray clears points farther than this [m]; NaN nearer may be the
  // blind spot; >= 0. Default 0.8 (the blind-spot rule's near distance).
  double clear_nan_beyond_m = 0.8;
  // Point pool size; [16, 1048576].
  int capacity = 4096;

  // false: the sensor's own three sectors and obstacle window (sensor.hpp:
  // the sub-sector window split in thirds; obstacle_distance over all rays).
  // true: the three angles below.
  bool custom_sectors = false;
  double center_half_rad = 0.17453292519943295;   // 10 deg; (0, side_outer_rad)
  double side_outer_rad = 1.5707963267948966;     // 90 deg; (center_half_rad, pi]
  double obstacle_half_rad = 1.5707963267948966;  // 90 deg; (0, pi]
  // > 0: obstacle_distance counts only points ahead of the sensor and within
  // this lateral distance of its axis [m] (the band the robot sweeps when it
  // drives straight on), so walls beside a robot that drives along them do
  // not pull the fusion towards avoidance. 0: the whole window. [0, 5].
  double obstacle_band_m = 0.0;

  // True when the stage passes the sensor's reading through unchanged.
  bool identity() const { return memory_s == 0.0 && !custom_sectors; }
};

// "PerceptionOptions::memory_s = -1; must be in [0, 60]" or nullopt.
std::optional<std::string> Validate(const PerceptionOptions& options);

// The sector inputs after perception [m from the sensor origin; NaN = nothing].
struct SectorInputs {
  double left_m = 0.0, center_m = 0.0, right_m = 0.0, obstacle_m = 0.0;
};

class ObstacleMemory {
 public:
  // Throws std::invalid_argument for invalid options or sensor.
  ObstacleMemory(const PerceptionOptions& options, const SensorDef& sensor);

  // A new episode: forget every point.
  void Reset();

  // One control step (the model above). `o` carries the odometry pose, the
  // time and the rays; the sensor's own sectors are used when identity().
  SectorInputs Update(const Observation& o);

  // The remembered points, odometry frame (for renders and tests).
  std::vector<Vec2> Points() const;
  // The same into `out` (cleared; reuses its capacity: no allocation once grown).
  void PointsInto(std::vector<Vec2>* out) const;
  std::size_t size() const { return alive_.size(); }
  const PerceptionOptions& options() const { return options_; }

 private:
  struct Point {
    double x = 0.0, y = 0.0, seen_s = 0.0;
    std::int32_t cx = 0, cy = 0;  // deduplication cell
  };
  std::uint32_t Slot(std::int32_t cx, std::int32_t cy) const;
  void Remember(double x, double y, double t);

  PerceptionOptions options_;
  SensorDef sensor_;
  std::vector<double> ray_angle_, ray_cos_, ray_sin_;
  // Sector edge directions (cos, sin) in the sensor frame.
  double c_cos_ = 1.0, c_sin_ = 0.0, o_cos_ = 0.0, o_sin_ = 1.0, ob_cos_ = 0.0, ob_sin_ = 1.0;
  double ray_step_rad_ = 0.0;  // angle between neighbouring rays
  std::vector<Point> pool_;
  std::vector<std::int32_t> free_;   // unused pool indices
  std::vector<std::int32_t> alive_;  // used pool indices, any order
  std::vector<std::int32_t> slots_;  // cell hash -> pool index (or -1); may be stale
  std::uint32_t slot_mask_ = 0;
};

}  // namespace flctune::sim
