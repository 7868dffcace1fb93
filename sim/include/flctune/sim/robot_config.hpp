// Robot configuration files (configs/robots/*.toml): the robot, its range
// sensor and the physics step, as TOML. Every key is optional (missing keys
// keep the RobotDef / SensorDef / WorldDef defaults: the TurtleBot2 with the
// Xtion in near mode at 60 Hz physics); unknown keys are errors, so a typo
// never silently falls back to a default.
//
//   name = "turtlebot2"
//   [robot]   radius_m, wheel_separation_m, wheel_radius_m, mass_kg, max_v_mps,
//             max_w_degps (deg/s), max_accel_mps2, max_alpha_radps2, max_wheel_mps
//   [sensor]  kind = "depth_camera" | "lidar", fov_deg, num_rays, mount_x_m,
//             rate_hz, min_range_m, max_range_m, noise_constant_m,
//             noise_quadratic_per_m, subsector_span_deg
//             preset = "near" | "far" | "lidar360"  (applied first, then the other keys)
//   [physics] hz (physics steps per second; 1/hz must divide the control period),
//             contact_gate_m (<= 0: step Box2D every time, world.hpp),
//             velocity_iterations, position_iterations
//   [odometry] drift (false: the true pose), wheel_scale_sigma, wheel_speed_sigma
//             (odometry.hpp)
//
// Errors are flctune::ParseError with what() = "file:line: message": TOML
// syntax, unknown table or key, wrong value type, and a value the defs'
// Validate() rejects (located at that key's line).
#pragma once

#include <string>

#include "flctune/core/error.hpp"
#include "flctune/sim/odometry.hpp"
#include "flctune/sim/robot.hpp"
#include "flctune/sim/sensor.hpp"
#include "flctune/sim/world.hpp"

namespace flctune::sim {

struct RobotConfig {
  std::string name = "turtlebot2";
  RobotDef robot;
  SensorDef sensor;
  WorldDef world;
  OdometryDef odometry;  // default: the controller gets the true pose
};

// Throws flctune::ParseError (also when the file cannot be read: line 0).
RobotConfig LoadRobotConfig(const std::string& path);
// `file` names the text in messages.
RobotConfig ParseRobotConfigToml(const std::string& text, const std::string& file);

}  // namespace flctune::sim
