// The campaign's objective: genome -> controller -> rollouts -> cost.
//
// Model (NavigationObjective::fitness, one batch = one generation's genomes):
//
//   for each genome i, in parallel:           controllers[i] =
//       engine_i = codec.DecodeInto(genome_i)        (valid by construction)
//       NavigationController(engine_i, options from robot + sensor)
//       inside the pipeline codec.DecodePipeline(genome_i) (memory, guidance)
//   for each (genome i, scenario s), in parallel (OpenMP, dynamic schedule,
//   sim::RunBatch; result index i * S + s, so bit-identical for any thread count):
//       episode = RunEpisode(train[s], controllers[i],
//                            noise seed = NoiseSeed(seed, kTraining, generation),
//                            noise key  = s)
//       cost[i][s] = EpisodeCost(episode, train[s]).total
//   fitness[i] = mean_s cost[i][s]                    (FitnessOptions::aggregate = mean)
//              | mean of the worst ceil(alpha S) costs (cvar)
//
// Common random numbers: the sensor-noise stream of an episode depends on
// (campaign seed, generation, scenario) only, NOT on the genome, so every
// genome of a generation meets exactly the same scenarios and noise draws,
// and differences in fitness are differences of controllers. A new
// generation draws new noise (no genome overfits one noise realisation).
// An NLopt refinement after generation g (BatchKind::kRefinement) uses the
// noise of generation g, so its points compare with that generation's.
// Validation and test episodes use their own fixed seeds (NoiseSeed with
// kValidation / kTest), the same for every genome and every generation.
//
// Per-episode cost (CostWeights, cost.hpp; OT = optimal time =
// shortest path / max_v, the straight start-goal line when the shortest path
// is unknown; PR = the episode's path_ratio (sim/metrics.hpp), or (path
// length + final goal distance) / straight line when the shortest path is unknown):
//   success:  time * min(T/OT - 1, time_cap) + path * min(PR - 1, path_cap)
//   failure:  failure + progress * remaining + collision * [collision]
//             + time * time_cap + path * path_cap,
//             remaining = clamp(final goal distance / start goal distance, 0, 1)
//   always:   + smoothness * mean|dw/dt| + clearance * max(0, 1 - min_clearance / clearance_target_m)
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "flctune/apps/cost.hpp"
#include "flctune/apps/controller_codec.hpp"
#include "flctune/control/fuzzy_controller.hpp"
#include "flctune/core/codec.hpp"
#include "flctune/core/navigation.hpp"
#include "flctune/optimizers/problem.hpp"
#include "flctune/sim/controller.hpp"
#include "flctune/sim/episode.hpp"

namespace flctune::apps {

// The terms of one episode's cost (already weighted); total = their sum.
struct EpisodeCostTerms {
  double failure = 0.0, progress = 0.0, collision = 0.0, time = 0.0, path = 0.0, smoothness = 0.0, clearance = 0.0;
  double total = 0.0;
};

// See the header comment. Pure; never throws (non-finite metrics count as
// the capped worst value of their term).
EpisodeCostTerms EpisodeCost(const sim::EpisodeResult& result, const sim::Scenario& scenario,
                             const sim::RobotDef& robot, const CostWeights& weights);

// Mean, or CVaR_alpha (mean of the worst ceil(alpha n) values). `costs` is
// reordered (partial sort). NaN for an empty input.
double AggregateCosts(std::vector<double>& costs, CostAggregate aggregate, double cvar_alpha);

// What the noise of a batch of episodes is for.
enum class NoisePurpose : std::uint64_t { kTraining = 1, kValidation = 2, kTest = 3 };
// The sensor-noise seed of a batch: a hash of (campaign seed, purpose,
// generation) through flctune::Stream (Purpose::kCampaign). Pure.
std::uint64_t NoiseSeed(std::uint64_t campaign_seed, NoisePurpose purpose, std::uint64_t generation = 0);

// The controller of a genome runs as control::FuzzyController (control/fuzzy_controller.hpp)
// with control::NavigationOptionsFor(robot, sensor, perception), inside the
// genome's navigation pipeline (sim/pipeline.hpp; MakeControllerFactory).

// Time spent by the objective, for the throughput report (shared by copies
// of one objective; updated from the calling thread only).
struct ObjectiveStats {
  std::uint64_t batches = 0;
  std::uint64_t genomes = 0;
  std::uint64_t episodes = 0;
  double decode_s = 0.0;    // decode + compile
  double rollout_s = 0.0;   // inside sim::RunBatch
  double total_s = 0.0;     // whole fitness() / Evaluate calls
};

// Everything an objective needs, immutable once built.
struct ObjectiveSetup {
  std::shared_ptr<const ControllerCodec> codec;
  std::vector<sim::Scenario> train;
  sim::RobotDef robot;
  sim::SensorDef sensor;
  sim::WorldDef world;
  sim::OdometryDef odometry;
  FitnessOptions fitness;
  std::uint64_t seed = 1;
  int threads = 0;  // OpenMP threads of the episode batches; 0 = default
};

// An opt::Problem user type (batch fitness). Copies share the setup and stats.
class NavigationObjective {
 public:
  // Throws std::invalid_argument when the codec is null, train is empty or
  // the robot/sensor/world are invalid.
  explicit NavigationObjective(ObjectiveSetup setup);

  opt::Bounds bounds() const;
  // See the header comment. Throws what the simulator throws for bad input
  // (never for a genome: every genome decodes to a valid controller).
  std::vector<double> fitness(const opt::Batch& genomes, const opt::BatchContext& context) const;

  // Costs of genomes on any scenario set with a given noise seed:
  // costs[i * scenarios.size() + s], episodes likewise (when not null).
  // `noise_keys` (sim::BatchOptions::noise_keys): the scenarios' episode keys
  // when they are a share of a larger set, so each cost equals its entry in
  // the costs of the whole set; empty = the scenario index.
  std::vector<double> Costs(const opt::Batch& genomes, const std::vector<sim::Scenario>& scenarios,
                            std::uint64_t noise_seed, std::vector<sim::EpisodeResult>* episodes = nullptr,
                            const std::vector<std::uint64_t>& noise_keys = {}) const;
  // Aggregated cost of each genome on `scenarios` (the fitness's aggregate).
  std::vector<double> AggregatedCosts(const opt::Batch& genomes, const std::vector<sim::Scenario>& scenarios,
                                      std::uint64_t noise_seed) const;

  // The controller of one genome (decode + compile + its pipeline).
  sim::ControllerFactory Factory(const opt::Genome& genome) const;

  const ObjectiveSetup& setup() const { return *setup_; }
  const ObjectiveStats& stats() const { return *stats_; }
  void ResetStats() const { *stats_ = ObjectiveStats{}; }

 private:
  std::shared_ptr<const ObjectiveSetup> setup_;
  std::shared_ptr<ObjectiveStats> stats_;
};

}  // namespace flctune::apps
