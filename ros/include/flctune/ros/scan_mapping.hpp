// From a sensor_msgs/LaserScan to the depth readings the controller sees.
//
// A scan (what depthimage_to_laserscan makes from the Xtion, or a LiDAR
// driver) is resampled onto the rays of the controller's SensorDef by the
// real angle of every scan ray, never by its index:
//   scan ray j   angle  angle_min + j * angle_increment   (wrapped to (-pi, pi])
//   sensor ray i covers [a_i - w/2, a_i + w/2), a_i = -fov/2 + (i + 1/2) w,
//                w = fov / num_rays  (sensor.hpp; i = 0 is the rightmost)
//   ray i        = the minimum valid range of the scan rays inside it; NaN
//                  when there is none (nothing seen, or the scan does not
//                  cover that angle).
// Valid range: finite, inside the scan's [range_min, range_max] and the
// sensor's [min_range_m, max_range_m]; everything else is NaN, as the
// simulated sensor reports it. The scan's frame is taken to be the sensor's
// (the camera's optical centre, x along the base heading).
//
// RangeSensor::Adopt (sensor.hpp) then makes the sub-sectors, the three
// sectors and obstacle_distance from those rays with the same code as a
// simulated reading. A scan published by flctune_ros_sim (one ray per
// sensor ray, at the ray centres) comes back exactly as the simulator read it.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "flctune/sim/sensor.hpp"

namespace flctune::ros {

// The fields of a sensor_msgs/LaserScan that matter here (ranges are
// float32 in the message).
struct ScanView {
  double angle_min_rad = 0.0;
  double angle_max_rad = 0.0;
  double angle_increment_rad = 0.0;  // may be negative (angles decreasing)
  double range_min_m = 0.0;
  double range_max_m = 0.0;
  const float* ranges_m = nullptr;
  int num_ranges = 0;
  int num_intensities = 0;           // 0, or num_ranges
};

// Why the scan is malformed, or nullopt: no ranges; non-finite angles or
// range limits; a zero increment; a ranges count that does not match
// (angle_max - angle_min) / angle_increment + 1 (within one ray, as drivers
// round); intensities neither empty nor one per range; range_max <= range_min.
std::optional<std::string> ValidateScan(const ScanView& scan);

// Resamples a valid scan (ValidateScan) onto the sensor's rays; `rays_m`
// gets sensor.def().num_rays values.
void ResampleScan(const ScanView& scan, const sim::SensorDef& sensor, std::vector<double>* rays_m);

}  // namespace flctune::ros
