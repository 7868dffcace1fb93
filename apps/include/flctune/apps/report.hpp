// Small SVG plots and the campaign's report.md.
//
//   ConvergenceSvg   training best / population mean per generation, the
//                    validation cost of the incumbent and (when given) the
//                    test cost of each generation's incumbent (x: generation)
//   MembershipSvg    the terms of one input variable before (dashed) and
//                    after tuning (solid), sampled at 400 points over the universe
//   ConstantsSvg     the Constant terms of outputs before/after as bars
//   TrajectorySvg    one scenario (walls, obstacles, moving obstacles' paths,
//                    start, goal) with the robot paths of several controllers
// Plots are self-contained SVG 1.1 text (no scripts, no external fonts), so a
// markdown viewer shows them with ![](file.svg). Pure functions: no I/O.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "flctune/core/engine.hpp"
#include "flctune/sim/episode.hpp"
#include "flctune/sim/scenario.hpp"

namespace flctune::apps {

// One line of log.csv.
struct LogRow {
  int generation = 0;
  std::uint64_t evaluations = 0;
  double best = 0.0;        // best training fitness so far
  double mean = 0.0;        // population mean (finite values)
  double std = 0.0;         // population standard deviation
  double validation = 0.0;  // validation cost of the incumbent (NaN when not validated this generation)
  double elapsed_s = 0.0;
};

// "generation,evaluations,best,mean,std,validation,elapsed_s" + rows; numbers
// with 17 significant digits ("nan" when not validated).
std::string LogCsv(const std::vector<LogRow>& rows);
// LogCsv's first line and one of its rows (for writing a long log in pieces).
inline constexpr const char* kLogCsvHeader = "generation,evaluations,best,mean,std,validation,elapsed_s\n";
std::string LogCsvRow(const LogRow& row);

// `test_cost`: empty, or one value per row (NaN: none), drawn as a fourth line.
std::string ConvergenceSvg(const std::vector<LogRow>& rows, const std::vector<double>& test_cost = {});
// "generation,best,validation,test_cost" + one line per row (17 significant
// digits, "nan" when absent); `test_cost` has one value per row.
std::string GeneralisationCsv(const std::vector<LogRow>& rows, const std::vector<double>& test_cost);
// Axis ticks at round values: the multiples in [lo, hi] of the smallest step
// of the form {1, 2, 5} x 10^k not below (hi - lo) / target, e.g. [0.25,
// 0.55] with target 5 -> step 0.1: 0.3 0.4 0.5. Empty for hi <= lo or
// non-finite bounds (the plots use target 6).
std::vector<double> NiceTicks(double lo, double hi, int target);
// A tick value printed with the decimals its step needs (0.3, not 0.300).
std::string TickLabel(double v, double step);
// Throws std::invalid_argument when `variable` is not an input of both engines.
std::string MembershipSvg(const core::Engine& before, const core::Engine& after, const std::string& variable);
// Constant terms of the named outputs, before vs after.
std::string ConstantsSvg(const core::Engine& before, const core::Engine& after, const std::vector<std::string>& outputs);

struct TrajectoryTrace {
  std::string label;
  std::string color;  // SVG colour, e.g. "#1f77b4"
  std::vector<sim::TraceRow> rows;
  sim::EpisodeResult result;
};
std::string TrajectorySvg(const sim::Scenario& scenario, const std::vector<TrajectoryTrace>& traces);

// The front of a multi-objective run (front.hpp): members (x = first, y =
// second value of each) as labelled dots, the hand-made controller as a red cross.
std::string FrontSvg(const std::vector<std::vector<double>>& members, const std::vector<double>& handmade,
                     const std::string& x_label, const std::string& y_label);

}  // namespace flctune::apps
