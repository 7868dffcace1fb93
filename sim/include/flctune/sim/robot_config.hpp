// Robot configuration files (configs/robots/*.toml): the robot, its range
// sensor, the physics step and the odometry model, as TOML. The tables are
// the same ones a campaign file holds ([robot], [sensor], [world],
// [odometry]) with the same keys: each key is a field of RobotDef,
// SensorDef, WorldDef or OdometryDef, spelled as the member (units in the
// name: radians, seconds), declared once in the field tables below
// (base/schema.hpp). Every key is optional: missing keys keep the defaults
// (the TurtleBot2 with the Xtion in near mode at 60 Hz physics); unknown keys
// are errors, so a typo never silently falls back to a default, and the old
// spellings (max_w_degps, fov_deg, subsector_span_deg, [physics] hz,
// preset = "lidar") are refused with the new key.
//
//   name = "turtlebot2"
//   [robot]    RobotSchema()    radius_m, wheel_separation_m, ..., max_w_radps, ...
//   [sensor]   preset = "near" | "far" | "lidar360" (applied first), then SensorSchema()
//   [world]    WorldSchema()    physics_dt_s, velocity_iterations, position_iterations, contact_gate_m, ...
//   [odometry] OdometrySchema() drift, wheel_scale_sigma, wheel_speed_sigma
//
// The reference table of every key is configs/robots/README.md
// (RobotConfigReference(); a test keeps the two equal).
//
// Errors are flctune::ParseError with what() = "file:line: table.key: message":
// TOML syntax, unknown table or key, wrong value type, and a value outside
// its field's rule (at that key's line).
#pragma once

#include <ostream>
#include <string>

#include "flctune/base/error.hpp"
#include "flctune/base/schema.hpp"
#include "flctune/base/toml_reader.hpp"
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
  // The [sensor] preset the sensor started from ("near", "far", "lidar360"),
  // or "" when none was named. Written back first by WriteRobotTables.
  std::string sensor_preset;
};

// The field tables (one entry per key; base/schema.hpp). Validate(RobotDef)
// and the others are these tables' Validate().
const base::Schema<RobotDef>& RobotSchema();
const base::Schema<SensorDef>& SensorSchema();
const base::Schema<WorldDef>& WorldSchema();
const base::Schema<OdometryDef>& OdometrySchema();

// Reads the tables [robot], [sensor], [world] and [odometry] of `root` (the
// top level of a robot file or of a campaign file) over `cfg`, which keeps
// every value a table does not set. Marks the four table names (and the old
// [physics]) as known keys of `root`; root.Finish() stays the caller's.
// Also checks that physics_dt_s divides the sensor's control period.
void ReadRobotTables(base::toml_reader::Reader& root, RobotConfig& cfg, const std::string& file);
// Writes the four tables with every field (and the preset, when named), so
// that ReadRobotTables reads back `cfg` exactly.
void WriteRobotTables(std::ostream& out, const RobotConfig& cfg);
// The markdown reference of the four tables (configs/robots/README.md).
std::string RobotConfigReference();

// Throws flctune::ParseError (also when the file cannot be read: line 0).
RobotConfig LoadRobotConfig(const std::string& path);
// `file` names the text in messages.
RobotConfig ParseRobotConfigToml(const std::string& text, const std::string& file);

}  // namespace flctune::sim
