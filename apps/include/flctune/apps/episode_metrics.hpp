// The episode metrics a multi-objective campaign can optimise
// ([fitness] objectives = [...], method "nsga2"), each a number over a set
// of episodes:
//
//   failure_rate     episodes that did not reach the goal / episodes       (minimised)
//   mean_time_s      mean time of the successful episodes [s]; none      (minimised)
//                    succeeded: the largest scenario timeout
//   mean_abs_dw_dt   mean over episodes of mean |dw/dt| [rad/s^2]         (minimised)
//   min_clearance_m  mean over episodes of the episode's minimum          (MAXIMISED: the
//                    clearance to obstacles [m]                           optimizer minimises its negative)
//   path_ratio       mean path ratio of the successful episodes with a    (minimised)
//                    known shortest path; none: 3 (sim/metrics.hpp)
// Values are the metric itself everywhere a person reads them (front.csv,
// the report); only the optimizer sees MinimisedValue().
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "flctune/sim/metrics.hpp"
#include "flctune/sim/scenario.hpp"

namespace flctune::apps {

enum class EpisodeMetric { kFailureRate, kMeanTime, kMeanAbsDwDt, kMinClearance, kPathRatio };

const char* ToString(EpisodeMetric m);  // "failure_rate", ...
std::optional<EpisodeMetric> EpisodeMetricFromString(const std::string& s);
// "failure_rate, mean_time_s, ..." (for messages).
std::string EpisodeMetricNames();

// The metric over `episodes` (episodes[s] ran scenarios[s]). Never NaN.
double MetricValue(EpisodeMetric m, const std::vector<sim::EpisodeResult>& episodes,
                   const std::vector<sim::Scenario>& scenarios);
// The value the optimizer minimises (the negative for min_clearance_m), and back.
double MinimisedValue(EpisodeMetric m, double value);

}  // namespace flctune::apps
