#include "flctune/apps/cost.hpp"

#include "flctune/base/schema.hpp"

namespace flctune::apps {

const base::Schema<CostWeights>& CostWeightsSchema() {
  using W = CostWeights;
  using namespace base;
  const Range weight = AtLeast(0).Finite(), positive = Above(0).Finite();
  static const Schema<W> s{
      "fitness.weights",
      "CostWeights",
      {Number<W>("failure", &W::failure, "", weight, "added once for a failed episode"),
       Number<W>("progress", &W::progress, "", weight, "failed episodes: * the fraction of the way still to go"),
       Number<W>("collision", &W::collision, "", weight, "extra for a collision over a timeout"),
       Number<W>("time", &W::time, "", weight, "* min(time / optimal_time - 1, time_cap)"),
       Number<W>("path", &W::path, "", weight, "* min(path_ratio - 1, path_cap)"),
       Number<W>("smoothness", &W::smoothness, "", weight, "* mean |dw/dt| of the yaw-rate command"),
       Number<W>("clearance", &W::clearance, "", weight, "* max(0, 1 - min_clearance / clearance_target_m)"),
       Number<W>("clearance_target_m", &W::clearance_target_m, "m", positive, "clearance below which the term starts"),
       Number<W>("time_cap", &W::time_cap, "", positive, "cap of the time term"),
       Number<W>("path_cap", &W::path_cap, "", positive, "cap of the path term")},
      {}};
  return s;
}

std::vector<std::string> CostWeights::Validate() const { return CostWeightsSchema().Problems(*this); }

const char* ToString(CostAggregate a) { return a == CostAggregate::kCvar ? "cvar" : "mean"; }

}  // namespace flctune::apps
