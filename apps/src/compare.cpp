#include "flctune/apps/compare.hpp"


#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "flctune/apps/controller_file.hpp"
#include "flctune/apps/objective.hpp"
#include "flctune/core/navigation.hpp"
#include "flctune/control/fuzzy_controller.hpp"
#include "number_text.hpp"

namespace flctune::apps {

namespace {

using number_text::Fmt;
std::string Rate(const Interval& i) {
  return Fmt("%.3f", i.estimate) + " [" + Fmt("%.3f", i.lower) + ", " + Fmt("%.3f", i.upper) + "]";
}
std::string Med(const Interval& i, const char* f) {
  if (std::isnan(i.estimate)) return "n/a";
  return Fmt(f, i.estimate) + " [" + Fmt(f, i.lower) + ", " + Fmt(f, i.upper) + "]";
}
std::string P(double p) {
  if (p < 1e-4) return Fmt("%.2e", p);
  return Fmt("%.4f", p);
}
nlohmann::json J(double v) {
  if (std::isnan(v)) return nullptr;
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}
nlohmann::json J(const Interval& i) {
  return {{"estimate", J(i.estimate)}, {"lower", J(i.lower)}, {"upper", J(i.upper)}, {"confidence", i.confidence}};
}

}  // namespace

Comparison Analyse(std::vector<ControllerRow> rows, const std::vector<sim::Scenario>& scenarios,
                   const std::string& label, const CompareOptions& o) {
  if (!(o.alpha > 0 && o.alpha < 1)) throw std::invalid_argument("CompareOptions::alpha must be in (0, 1)");
  Comparison c;
  c.scenarios = label;
  c.scenario_count = scenarios.size();
  c.seed = o.seed;
  c.alpha = o.alpha;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    ControllerRow& r = rows[k];
    if (r.results.size() != scenarios.size() || r.costs.size() != scenarios.size()) {
      throw std::invalid_argument("Analyse: row '" + r.label + "' has " + std::to_string(r.results.size()) +
                                  " results for " + std::to_string(scenarios.size()) + " scenarios");
    }
    const long n = static_cast<long>(r.results.size());
    long success = 0, collision = 0, timeout = 0;
    std::vector<double> times, ratios;
    double barn = 0.0, cost = 0.0;
    for (std::size_t i = 0; i < r.results.size(); ++i) {
      const sim::EpisodeResult& e = r.results[i];
      success += e.outcome == sim::Outcome::kSuccess;
      collision += e.outcome == sim::Outcome::kCollision;
      timeout += e.outcome == sim::Outcome::kTimeout;
      if (e.success()) {
        times.push_back(e.time_s);
        if (scenarios[i].shortest_path_m > 0 && std::isfinite(e.path_ratio)) ratios.push_back(e.path_ratio);
      }
      barn += e.barn_score;
      cost += r.costs[i];
    }
    r.episodes = r.results.size();
    r.success = WilsonInterval(success, n);
    r.collision = WilsonInterval(collision, n);
    r.timeout = WilsonInterval(timeout, n);
    BootstrapOptions bo;
    bo.resamples = o.bootstrap_resamples;
    bo.seed = o.seed;
    bo.key = k * 16 + 0;
    r.median_time_s = BootstrapMedianInterval(times, bo);
    bo.key = k * 16 + 1;
    r.median_path_ratio = BootstrapMedianInterval(ratios, bo);
    r.mean_barn_score = n ? barn / static_cast<double>(n) : std::nan("");
    r.mean_cost = n ? cost / static_cast<double>(n) : std::nan("");
  }
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const ControllerRow& a = rows[0];
    const ControllerRow& b = rows[k];
    PairedTest t;
    t.first = a.label;
    t.second = b.label;
    t.cost = WilcoxonSignedRank(a.costs, b.costs);
    std::vector<bool> sa, sb;
    for (const auto& e : a.results) sa.push_back(e.success());
    for (const auto& e : b.results) sb.push_back(e.success());
    t.success = McNemar(sa, sb);
    t.median_cost_difference = MedianDifference(a.costs, b.costs);
    t.cliffs_delta = CliffsDelta(a.costs, b.costs);
    const long n = static_cast<long>(a.results.size());
    const double d = n ? static_cast<double>(t.success.only_second - t.success.only_first) / static_cast<double>(n) : 0.0;
    if (d != 0.0 && std::fabs(d) < 1.0) {
      const double pd = static_cast<double>(t.success.only_first + t.success.only_second) / static_cast<double>(n);
      t.episodes_needed = McNemarSampleSize(pd, d, o.alpha, 0.8);
      t.power_at_observed = McNemarPower(n, pd, d, o.alpha);
    }
    c.tests.push_back(t);
  }
  // Holm over every test of the comparison: (cost, success) of each pair.
  std::vector<double> raw;
  for (const PairedTest& t : c.tests) {
    raw.push_back(t.cost.p_value);
    raw.push_back(t.success.p_value);
  }
  const std::vector<double> adjusted = HolmAdjust(raw);
  for (std::size_t k = 0; k < c.tests.size(); ++k) {
    PairedTest& t = c.tests[k];
    t.cost_p_adjusted = adjusted[2 * k];
    t.success_p_adjusted = adjusted[2 * k + 1];
    const ControllerRow& a = rows[0];
    const ControllerRow& b = rows[k + 1];
    const double ra = a.success.estimate, rb = b.success.estimate;
    const bool success_sig = t.success_p_adjusted < o.alpha;
    const bool cost_sig = t.cost_p_adjusted < o.alpha;
    // Direction of the cost difference from the signed-rank sums: W+ > W-
    // means A's costs are larger on more/larger pairs (B cheaper).
    const bool b_cheaper = t.cost.w_plus > t.cost.w_minus;
    const std::string holm = " (Holm-adjusted)";
    if (rb > ra && success_sig) {
      t.verdict = b.label + " better (higher success rate, McNemar p = " + P(t.success_p_adjusted) + holm + ")";
      t.second_better = true;
    } else if (rb < ra && success_sig) {
      t.verdict = b.label + " worse (lower success rate, McNemar p = " + P(t.success_p_adjusted) + holm + ")";
    } else if (!success_sig && cost_sig && b_cheaper) {
      t.verdict = b.label + " better (success rates not significantly different, lower cost, Wilcoxon p = " +
                  P(t.cost_p_adjusted) + holm + ")";
      t.second_better = true;
    } else if (!success_sig && cost_sig && !b_cheaper) {
      t.verdict = b.label + " worse (success rates not significantly different, higher cost, Wilcoxon p = " +
                  P(t.cost_p_adjusted) + holm + ")";
    } else {
      t.verdict = "no significant difference at alpha = " + Fmt("%g", o.alpha) + " (Holm-adjusted p)";
    }
  }
  c.rows = std::move(rows);
  return c;
}

Comparison Compare(const std::vector<CompareEntry>& controllers, const std::vector<sim::Scenario>& scenarios,
                   const std::string& label, const CompareOptions& o) {
  if (controllers.empty()) throw std::invalid_argument("Compare: no controllers");
  if (scenarios.empty()) throw std::invalid_argument("Compare: no scenarios");
  const auto weight_problems = o.weights.Validate();
  if (!weight_problems.empty()) throw std::invalid_argument(weight_problems.front());
  std::vector<sim::ControllerFactory> factories;
  for (const CompareEntry& e : controllers) {
    try {
      if (e.dwa) {
        factories.push_back(MakeDwaControllerFactory(*e.dwa, e.pipeline, o.robot, o.sensor));
        continue;
      }
      const core::NavigationOptions nav = control::NavigationOptionsFor(o.robot, o.sensor, e.pipeline.perception);
      factories.push_back(MakeControllerFactory(std::make_shared<const core::NavigationController>(e.engine, nav),
                                                e.pipeline, o.robot, o.sensor));
    } catch (const std::exception& ex) {
      throw std::invalid_argument(e.label + ": " + ex.what());
    }
  }
  sim::BatchOptions bo;
  bo.threads = o.threads;
  bo.noise_seed = o.seed;
  bo.sensor_noise = o.sensor_noise;
  bo.world = o.world;
  bo.odometry = o.odometry;
  bo.progress = o.progress;
  const std::size_t ns = scenarios.size();
  std::vector<ControllerRow> rows(controllers.size());
  const std::size_t traced = std::min(o.traced_scenarios, ns);
  for (ControllerRow& r : rows) r.traces.resize(traced);
  if (traced > 0) {
    bo.trace = [&](std::size_t c, std::size_t s) { return s < traced ? &rows[c].traces[s] : nullptr; };
  }
  const std::vector<sim::EpisodeResult> results = sim::RunBatch(factories, scenarios, o.robot, o.sensor, bo);
  for (std::size_t k = 0; k < controllers.size(); ++k) {
    rows[k].label = controllers[k].label;
    for (std::size_t s = 0; s < ns; ++s) {
      const sim::EpisodeResult& e = results[k * ns + s];
      rows[k].results.push_back(e);
      rows[k].costs.push_back(EpisodeCost(e, scenarios[s], o.robot, o.weights).total);
    }
  }
  return Analyse(std::move(rows), scenarios, label, o);
}

std::string ComparisonMarkdown(const Comparison& c) {
  std::ostringstream o;
  o << "Scenarios: `" << c.scenarios << "` (" << c.scenario_count << " episodes per controller, paired: same scenarios and "
    << "sensor-noise draws, seed " << c.seed << ")\n\n";
  o << "| controller | success [95% CI] | collision [95% CI] | timeout [95% CI] | median time s [95% CI] | "
       "median path ratio [95% CI] | mean BARN | mean cost |\n";
  o << "|---|---|---|---|---|---|---|---|\n";
  for (const ControllerRow& r : c.rows) {
    o << "| " << r.label << " | " << Rate(r.success) << " | " << Rate(r.collision) << " | " << Rate(r.timeout) << " | "
      << Med(r.median_time_s, "%.2f") << " | " << Med(r.median_path_ratio, "%.3f") << " | "
      << Fmt("%.4f", r.mean_barn_score) << " | " << Fmt("%.4f", r.mean_cost) << " |\n";
  }
  if (!c.tests.empty()) {
    o << "\nPaired tests against `" << c.rows.front().label << "` (alpha = " << Fmt("%g", c.alpha) << "):\n\n";
    o << "| vs | Wilcoxon p (cost) | Holm p | W+ / W- (n) | median cost diff (first - this) | Cliff's delta "
         "| McNemar p (success) | Holm p | only first / only this succeeded | verdict |\n";
    o << "|---|---|---|---|---|---|---|---|---|---|\n";
    for (const PairedTest& t : c.tests) {
      o << "| " << t.second << " | " << P(t.cost.p_value) << " | " << P(t.cost_p_adjusted) << " | "
        << Fmt("%.1f", t.cost.w_plus) << " / " << Fmt("%.1f", t.cost.w_minus) << " (" << t.cost.n << ") | "
        << Fmt("%.4f", t.median_cost_difference) << " | " << Fmt("%.3f", t.cliffs_delta) << " ("
        << CliffsDeltaMagnitude(t.cliffs_delta) << ") | " << P(t.success.p_value) << " | " << P(t.success_p_adjusted)
        << " | " << t.success.only_first << " / " << t.success.only_second << " | " << t.verdict << " |\n";
    }
    for (const PairedTest& t : c.tests) {
      if (t.episodes_needed <= static_cast<long>(c.scenario_count)) continue;
      const double d = static_cast<double>(t.success.only_second - t.success.only_first) / static_cast<double>(c.scenario_count);
      o << "\nWarning: " << t.second << " vs " << t.first << ": " << c.scenario_count
        << " episodes are too few for the success difference observed (" << Fmt("%+.1f", 100.0 * d)
        << " points): McNemar at alpha = " << Fmt("%g", c.alpha) << " needs about " << t.episodes_needed
        << " for 80% power at this discordance (power here " << Fmt("%.2f", t.power_at_observed)
        << "); a larger --scenarios set would tell it from noise.\n";
    }
  }
  return o.str();
}

nlohmann::json ComparisonJson(const Comparison& c) {
  nlohmann::json j;
  j["format"] = "flctune-comparison";
  j["version"] = 1;
  j["scenarios"] = c.scenarios;
  j["scenario_count"] = c.scenario_count;
  j["seed"] = c.seed;
  j["alpha"] = c.alpha;
  nlohmann::json rows = nlohmann::json::array();
  for (const ControllerRow& r : c.rows) {
    nlohmann::json row;
    row["label"] = r.label;
    row["episodes"] = r.episodes;
    row["success_rate"] = J(r.success);
    row["collision_rate"] = J(r.collision);
    row["timeout_rate"] = J(r.timeout);
    row["median_time_s"] = J(r.median_time_s);
    row["median_path_ratio"] = J(r.median_path_ratio);
    row["mean_barn_score"] = J(r.mean_barn_score);
    row["mean_cost"] = J(r.mean_cost);
    nlohmann::json episodes = nlohmann::json::array();
    for (std::size_t i = 0; i < r.results.size(); ++i) {
      const sim::EpisodeResult& e = r.results[i];
      episodes.push_back({{"outcome", sim::ToString(e.outcome)},
                          {"time_s", J(e.time_s)},
                          {"path_ratio", J(e.path_ratio)},
                          {"min_clearance_m", J(e.min_clearance_m)},
                          {"barn_score", J(e.barn_score)},
                          {"cost", J(r.costs[i])}});
    }
    row["episodes_detail"] = episodes;
    rows.push_back(row);
  }
  j["controllers"] = rows;
  nlohmann::json tests = nlohmann::json::array();
  for (const PairedTest& t : c.tests) {
    tests.push_back({{"first", t.first},
                     {"second", t.second},
                     {"wilcoxon", {{"p_value", t.cost.p_value}, {"p_adjusted", t.cost_p_adjusted}, {"w_plus", t.cost.w_plus}, {"w_minus", t.cost.w_minus},
                                   {"n", t.cost.n}, {"zeros_dropped", t.cost.zeros_dropped}, {"exact", t.cost.exact}}},
                     {"mcnemar", {{"p_value", t.success.p_value}, {"p_adjusted", t.success_p_adjusted}, {"only_first", t.success.only_first},
                                  {"only_second", t.success.only_second}, {"both", t.success.both},
                                  {"neither", t.success.neither}, {"exact", t.success.exact}}},
                     {"median_cost_difference", J(t.median_cost_difference)},
                     {"cliffs_delta", J(t.cliffs_delta)},
                     {"second_better", t.second_better},
                     {"episodes_needed", t.episodes_needed},
                     {"power_at_observed", t.power_at_observed},
                     {"verdict", t.verdict}});
  }
  j["tests"] = tests;
  return j;
}

}  // namespace flctune::apps
