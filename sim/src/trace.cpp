#include "flctune/sim/trace.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "flctune/base/atomic_file.hpp"
#include "flctune/base/error.hpp"

namespace flctune::sim {
namespace {

using Field = double TraceRow::*;
const std::vector<Field>& Fields() {
  static const std::vector<Field> f = {
      &TraceRow::time_s, &TraceRow::x_m, &TraceRow::y_m, &TraceRow::yaw_rad, &TraceRow::v_mps, &TraceRow::w_radps,
      &TraceRow::cmd_v_mps, &TraceRow::cmd_w_radps, &TraceRow::tracking_v_mps, &TraceRow::tracking_w_radps,
      &TraceRow::avoid_v_mps, &TraceRow::avoid_w_radps, &TraceRow::fusion, &TraceRow::goal_distance_m,
      &TraceRow::goal_heading_rad, &TraceRow::sector_left_m, &TraceRow::sector_center_m, &TraceRow::sector_right_m,
      &TraceRow::obstacle_distance_m, &TraceRow::clearance_m, &TraceRow::odom_x_m, &TraceRow::odom_y_m,
      &TraceRow::odom_yaw_rad, &TraceRow::carrot_x_m, &TraceRow::carrot_y_m, &TraceRow::input_goal_distance_m,
      &TraceRow::input_goal_heading_rad, &TraceRow::input_sector_left_m, &TraceRow::input_sector_center_m,
      &TraceRow::input_sector_right_m, &TraceRow::input_obstacle_distance_m};
  return f;
}

void PutNumber(std::ostream& out, double v) {
  if (std::isnan(v)) {
    out << "nan";
    return;
  }
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  out << buf;
}

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

}  // namespace

const std::vector<std::string>& TraceColumns() {
  static const std::vector<std::string> c = {
      "time_s", "x_m", "y_m", "yaw_rad", "v_mps", "w_radps", "cmd_v_mps", "cmd_w_radps", "tracking_v_mps",
      "tracking_w_radps", "avoid_v_mps", "avoid_w_radps", "fusion", "goal_distance_m", "goal_heading_rad",
      "sector_left_m", "sector_center_m", "sector_right_m", "obstacle_distance_m", "clearance_m", "odom_x_m",
      "odom_y_m", "odom_yaw_rad", "carrot_x_m", "carrot_y_m", "input_goal_distance_m", "input_goal_heading_rad",
      "input_sector_left_m", "input_sector_center_m", "input_sector_right_m", "input_obstacle_distance_m"};
  return c;
}

void WriteTraceCsv(std::ostream& out, const std::vector<TraceRow>& rows) {
  const auto& cols = TraceColumns();
  for (std::size_t i = 0; i < cols.size(); ++i) out << (i ? "," : "") << cols[i];
  out << "\n";
  for (const TraceRow& r : rows) {
    for (std::size_t i = 0; i < Fields().size(); ++i) {
      if (i) out << ",";
      PutNumber(out, r.*Fields()[i]);
    }
    out << "\n";
  }
}

void WriteTraceCsvFile(const std::string& path, const std::vector<TraceRow>& rows) {
  std::ostringstream os;
  WriteTraceCsv(os, rows);
  WriteFileAtomic(path, os.str());
}

std::vector<TraceRow> ReadTraceCsv(std::istream& in, const std::string& filename) {
  std::string line;
  int lineno = 0;
  std::vector<int> map;  // column -> field index or -1
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line != "\r") break;
  }
  if (lineno == 0 || line.empty()) throw ParseError(filename, lineno, "empty trace: expected a header line");
  const auto header = SplitCsv(line);
  const auto& cols = TraceColumns();
  bool any = false;
  for (const std::string& h : header) {
    int idx = -1;
    for (std::size_t i = 0; i < cols.size(); ++i) {
      if (cols[i] == h) idx = static_cast<int>(i);
    }
    any = any || idx >= 0;
    map.push_back(idx);
  }
  if (!any) throw ParseError(filename, lineno, "header names none of the trace columns (expected e.g. 'time_s,x_m,...')");
  std::vector<TraceRow> rows;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line == "\r") continue;
    const auto fields = SplitCsv(line);
    if (fields.size() != header.size()) {
      throw ParseError(filename, lineno, "expected " + std::to_string(header.size()) + " fields, found " +
                                             std::to_string(fields.size()));
    }
    TraceRow row;
    for (std::size_t i = 0; i < fields.size(); ++i) {
      if (map[i] < 0) continue;
      const std::string& f = fields[i];
      double v = 0.0;
      if (f == "nan" || f == "NaN") {
        v = std::nan("");
      } else {
        char* end = nullptr;
        v = std::strtod(f.c_str(), &end);
        if (f.empty() || end != f.c_str() + f.size()) {
          throw ParseError(filename, lineno, "column '" + header[i] + "': '" + f + "' is not a number");
        }
      }
      row.*Fields()[static_cast<std::size_t>(map[i])] = v;
    }
    rows.push_back(row);
  }
  return rows;
}

std::vector<TraceRow> ReadTraceCsvFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ParseError(path, 0, "cannot open trace file");
  return ReadTraceCsv(in, path);
}

}  // namespace flctune::sim
