// Per-step episode traces as CSV (the data of the paper's Fig. 11).
//
// Format: one header line naming the columns, then one line per control
// step; numbers printed with 17 significant digits (round-trip exact), NaN
// as "nan". Columns, in order (units in the names):
//   time_s, x_m, y_m, yaw_rad, v_mps, w_radps, cmd_v_mps, cmd_w_radps,
//   tracking_v_mps, tracking_w_radps, avoid_v_mps, avoid_w_radps, fusion,
//   goal_distance_m, goal_heading_rad, sector_left_m, sector_center_m,
//   sector_right_m, obstacle_distance_m, clearance_m, odom_x_m, odom_y_m,
//   odom_yaw_rad, carrot_x_m, carrot_y_m, input_goal_distance_m,
//   input_goal_heading_rad, input_sector_left_m, input_sector_center_m,
//   input_sector_right_m, input_obstacle_distance_m
// (the odometry estimate, and what the local controller saw after the
// navigation pipeline's perception and guidance, pipeline.hpp; NaN where the
// controller has no such stage)
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "flctune/base/error.hpp"
#include "flctune/sim/episode.hpp"

namespace flctune::sim {

// The column names above, in order.
const std::vector<std::string>& TraceColumns();

void WriteTraceCsv(std::ostream& out, const std::vector<TraceRow>& rows);
// Writes to `path` atomically (a temp file in the same folder, then rename).
// Throws std::runtime_error when the file cannot be written.
void WriteTraceCsvFile(const std::string& path, const std::vector<TraceRow>& rows);

// Reads a trace written by WriteTraceCsv. Columns are matched by header name
// (order free; unknown columns ignored; missing ones stay 0). Throws
// flctune::ParseError "file:line: ..." for a missing header, a wrong field
// count or a bad number.
std::vector<TraceRow> ReadTraceCsv(std::istream& in, const std::string& filename);
std::vector<TraceRow> ReadTraceCsvFile(const std::string& path);

}  // namespace flctune::sim
