// `flctune compare`: run several controllers on the SAME episodes (same
// scenarios, same sensor-noise draws: noise seed fixed, noise key = scenario
// index) and compare them with paired statistics (statistics.hpp).
//
// Per controller (over the N episodes of the scenario set):
//   success, collision, timeout rate    Wilson 95% interval
//   median time, median path ratio      over successful episodes, bootstrap 95% interval
//   mean BARN score, mean cost          cost = EpisodeCost (objective.hpp) with the given weights
// Between the first controller A and each other B (paired by episode):
//   Wilcoxon signed-rank on the per-episode costs (A - B: positive W+ = B cheaper)
//   McNemar on success
//   median cost difference A - B, Cliff's delta of A's costs over B's
// Multiple tests: Holm's step-down adjustment (HolmAdjust, R's
// p.adjust(method = "holm")) over ALL the tests of the comparison, i.e. the
// Wilcoxon and the McNemar test of every pair A-B (2 (k - 1) p-values for k
// controllers); both the raw and the adjusted p are reported.
// Verdict at significance alpha (default 0.01), on the ADJUSTED p-values: B
// beats A when its success rate is higher with McNemar p < alpha, or its
// success rate is not significantly different and its per-episode cost is
// lower with Wilcoxon p < alpha; B loses in the mirrored cases; otherwise
// "no significant difference".
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "flctune/apps/cost.hpp"
#include "flctune/apps/statistics.hpp"
#include "flctune/core/engine.hpp"
#include "flctune/sim/dwa.hpp"
#include "flctune/sim/episode.hpp"
#include "flctune/sim/pipeline.hpp"

namespace flctune::apps {

struct CompareEntry {
  std::string label;    // e.g. the file name; unique labels read best
  core::Engine engine;  // a navigation-schema engine
  sim::PipelineOptions pipeline{};  // the navigation pipeline around it (default: none)
  std::optional<sim::DwaOptions> dwa = std::nullopt;  // set: the DWA baseline (engine unused)
};

struct CompareOptions {
  sim::RobotDef robot;
  sim::SensorDef sensor = sim::DepthCameraNearMode();
  sim::WorldDef world;
  sim::OdometryDef odometry;    // the robot's pose estimate (default: the true pose)
  bool sensor_noise = true;
  std::uint64_t seed = 1;       // noise seed of every episode, and the bootstrap seed
  int threads = 0;              // OpenMP threads; 0 = OpenMP default
  CostWeights weights;          // the cost of each episode
  int bootstrap_resamples = 2000;
  double alpha = 0.01;          // significance level of the verdict; (0, 1)
  // Called after each finished episode with (done, total); may be empty.
  std::function<void(std::size_t, std::size_t)> progress;
  // Every controller's episodes on the first N scenarios keep their
  // per-step trace (ControllerRow::traces), for drawing them. Default 0.
  std::size_t traced_scenarios = 0;
};

struct ControllerRow {
  std::string label;
  std::size_t episodes = 0;
  Interval success, collision, timeout;  // rates with Wilson intervals
  Interval median_time_s;                // successful episodes; NaN when none
  Interval median_path_ratio;            // successful episodes with a known shortest path
  double mean_barn_score = 0.0;
  double mean_cost = 0.0;
  std::vector<sim::EpisodeResult> results;  // per scenario, in set order
  std::vector<double> costs;                // per scenario
  // The traces of the episodes on the first CompareOptions::traced_scenarios
  // scenarios (fewer when the set is smaller); empty from Analyse.
  std::vector<std::vector<sim::TraceRow>> traces;
};

struct PairedTest {
  std::string first, second;  // labels (A, B)
  WilcoxonResult cost;        // on costs A - B
  McNemarResult success;      // A's success vs B's
  double cost_p_adjusted = 1.0;     // Holm over all tests of the comparison
  double success_p_adjusted = 1.0;  // idem
  double median_cost_difference = 0.0;  // median of (cost A - cost B); > 0: B cheaper
  double cliffs_delta = 0.0;            // of A's costs over B's; > 0: A costlier
  std::string verdict;                  // "B better", "B worse", "no significant difference"
  bool second_better = false;
  // Power of this comparison for the success difference it observed (d =
  // B's rate - A's, discordance pd = discordant pairs / n): the episodes
  // McNemar needs to detect d at 80% power and level alpha
  // (McNemarSampleSize), 0 when d = 0. When it exceeds the episodes run,
  // the report warns: the set is too small for the difference it reports.
  long episodes_needed = 0;
  double power_at_observed = 0.0;  // McNemarPower(n, pd, d, alpha); 0 when d = 0
};

struct Comparison {
  std::string scenarios;  // the set's description (spec)
  std::size_t scenario_count = 0;
  std::uint64_t seed = 1;
  double alpha = 0.01;
  std::vector<ControllerRow> rows;
  std::vector<PairedTest> tests;  // rows[0] vs rows[k], k >= 1
};

// Runs every controller on every scenario (one batch, in parallel) and
// computes the statistics. Throws std::invalid_argument for no controllers,
// no scenarios, an engine without the navigation schema or invalid options.
Comparison Compare(const std::vector<CompareEntry>& controllers, const std::vector<sim::Scenario>& scenarios,
                   const std::string& scenarios_label, const CompareOptions& options);

// The statistics alone, from per-episode results already run (same
// scenario order for every controller). Throws std::invalid_argument when
// sizes differ.
Comparison Analyse(std::vector<ControllerRow> rows, const std::vector<sim::Scenario>& scenarios,
                   const std::string& scenarios_label, const CompareOptions& options);

// A markdown report: a table of rows, a table of paired tests, the verdicts.
std::string ComparisonMarkdown(const Comparison& comparison);
// Everything above as JSON, plus per-episode outcome, time, path ratio,
// BARN score and cost of each controller.
nlohmann::json ComparisonJson(const Comparison& comparison);

}  // namespace flctune::apps
