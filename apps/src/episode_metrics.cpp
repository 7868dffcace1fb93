#include "flctune/apps/episode_metrics.hpp"

#include <algorithm>
#include <cmath>

namespace flctune::apps {

namespace {
constexpr const char* kNames[] = {"failure_rate", "mean_time_s", "mean_abs_dw_dt", "min_clearance_m", "path_ratio"};
constexpr double kNoPathRatio = 3.0;
}  // namespace

const char* ToString(EpisodeMetric m) { return kNames[static_cast<int>(m)]; }

std::optional<EpisodeMetric> EpisodeMetricFromString(const std::string& s) {
  for (int i = 0; i < 5; ++i) {
    if (s == kNames[i]) return static_cast<EpisodeMetric>(i);
  }
  return std::nullopt;
}

std::string EpisodeMetricNames() {
  std::string out;
  for (const char* n : kNames) out += std::string(out.empty() ? "" : ", ") + n;
  return out;
}

double MetricValue(EpisodeMetric m, const std::vector<sim::EpisodeResult>& episodes,
                   const std::vector<sim::Scenario>& scenarios) {
  const double n = static_cast<double>(std::max<std::size_t>(episodes.size(), 1));
  double sum = 0.0, count = 0.0;
  switch (m) {
    case EpisodeMetric::kFailureRate:
      for (const auto& e : episodes) sum += e.success() ? 0.0 : 1.0;
      return sum / n;
    case EpisodeMetric::kMeanTime: {
      double timeout = 0.0;
      for (const auto& s : scenarios) timeout = std::max(timeout, s.timeout_s);
      for (const auto& e : episodes) {
        if (e.success() && std::isfinite(e.time_s)) {
          sum += e.time_s;
          count += 1;
        }
      }
      return count > 0 ? sum / count : timeout;
    }
    case EpisodeMetric::kMeanAbsDwDt:
      for (const auto& e : episodes) sum += std::isfinite(e.mean_abs_dw_dt_radps2) ? e.mean_abs_dw_dt_radps2 : 0.0;
      return sum / n;
    case EpisodeMetric::kMinClearance:
      for (const auto& e : episodes) sum += std::isfinite(e.min_clearance_m) ? std::max(0.0, e.min_clearance_m) : 0.0;
      return sum / n;
    case EpisodeMetric::kPathRatio:
      for (const auto& e : episodes) {
        if (e.success() && std::isfinite(e.path_ratio) && e.path_ratio > 0) {
          sum += e.path_ratio;
          count += 1;
        }
      }
      return count > 0 ? sum / count : kNoPathRatio;
  }
  return 0.0;
}

double MinimisedValue(EpisodeMetric m, double value) { return m == EpisodeMetric::kMinClearance ? -value : value; }

}  // namespace flctune::apps
