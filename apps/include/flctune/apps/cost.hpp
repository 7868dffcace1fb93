// The cost of an episode and of a set of episodes: the weights of
// EpisodeCost (objective.hpp, which has the formula), how a set's costs are
// aggregated, and the [fitness] table of a campaign (campaign_config.hpp)
// that holds them. Plain types, shared by the campaign, its objective and
// `flctune compare`.
#pragma once

#include <string>
#include <vector>

#include "flctune/apps/episode_metrics.hpp"

namespace flctune::base {
template <class S>
struct Schema;  // base/schema.hpp
}  // namespace flctune::base

namespace flctune::apps {

// Per-episode cost (objective.hpp, EpisodeCost) = sum of weighted terms.
// Every weight >= 0; a zero weight switches its term off.
struct CostWeights {
  // Added once for a failed episode (collision or timeout). Default 10: a
  // failure always costs more than any success (the other terms are capped).
  double failure = 10.0;
  // Failed episodes only: * the fraction of the start-goal distance still to
  // go at the end (in [0, 1]), so that "nearly there" beats "never left"
  // and the search gets a gradient among failures. Default 5.
  double progress = 5.0;
  // Extra for a collision over a timeout (a crash is worse than being slow). Default 2.
  double collision = 2.0;
  // * min(time / optimal_time - 1, time_cap); a failure counts time_cap.
  // Optimal time = shortest path / robot max_v_mps. Default 1.
  double time = 1.0;
  // * min(path_ratio - 1, path_cap); a failure counts path_cap. Default 1.
  double path = 1.0;
  // * mean |dw/dt| of the yaw-rate command [rad/s^2] (chattering). Default 0.01.
  double smoothness = 0.01;
  // * max(0, 1 - min_clearance / clearance_target_m) (close shaves). Default 1.
  double clearance = 1.0;
  // Clearance below which the clearance term starts [m]; > 0. Default 0.10.
  double clearance_target_m = 0.10;
  // Caps of the time and path terms; > 0. Defaults 4 and 2.
  double time_cap = 4.0;
  double path_cap = 2.0;

  // Every problem "CostWeights::time = -1; must be >= 0"; empty = valid.
  std::vector<std::string> Validate() const;
};

// The keys of a campaign's [fitness.weights]: every field above, with its
// rule (base/schema.hpp). CostWeights::Validate() is this table's check.
const base::Schema<CostWeights>& CostWeightsSchema();

enum class CostAggregate { kMean, kCvar };  // "mean", "cvar"
const char* ToString(CostAggregate a);

struct FitnessOptions {
  CostWeights weights;
  // Over the training scenarios: the mean cost, or CVaR_alpha = the mean of
  // the worst ceil(alpha * n) costs (robust tuning: optimise the bad cases).
  CostAggregate aggregate = CostAggregate::kMean;
  double cvar_alpha = 0.25;  // (0, 1]; used by kCvar
  bool sensor_noise = true;  // depth noise on (sensor.hpp); draws are common random numbers
  // Multi-objective runs (optimizer.method = "nsga2"): the episode metrics
  // NSGA-II optimises on the training set (episode_metrics.hpp, front.hpp);
  // empty = the scalar cost above. Default empty.
  std::vector<EpisodeMetric> objectives;
};

}  // namespace flctune::apps
