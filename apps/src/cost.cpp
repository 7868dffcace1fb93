#include "flctune/apps/cost.hpp"

#include <cmath>

#include "flctune/core/numbers.hpp"

namespace flctune::apps {

std::vector<std::string> CostWeights::Validate() const {
  std::vector<std::string> out;
  auto nonneg = [&](const char* name, double v) {
    if (!(v >= 0.0) || !std::isfinite(v)) out.push_back(std::string("CostWeights::") + name + " = " + core::FormatNumber(v) + "; must be finite and >= 0");
  };
  auto positive = [&](const char* name, double v) {
    if (!(v > 0.0) || !std::isfinite(v)) out.push_back(std::string("CostWeights::") + name + " = " + core::FormatNumber(v) + "; must be finite and > 0");
  };
  nonneg("failure", failure);
  nonneg("progress", progress);
  nonneg("collision", collision);
  nonneg("time", time);
  nonneg("path", path);
  nonneg("smoothness", smoothness);
  nonneg("clearance", clearance);
  positive("clearance_target_m", clearance_target_m);
  positive("time_cap", time_cap);
  positive("path_cap", path_cap);
  return out;
}

const char* ToString(CostAggregate a) { return a == CostAggregate::kCvar ? "cvar" : "mean"; }

}  // namespace flctune::apps
