#include "flctune/apps/objective.hpp"


#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <functional>
#include <limits>
#include <stdexcept>

#include <omp.h>

#include "flctune/apps/controller_file.hpp"
#include "flctune/base/random.hpp"

namespace flctune::apps {

namespace {
double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}
double StraightLine(const sim::Scenario& s) { return std::hypot(s.goal.x_m - s.start.x_m, s.goal.y_m - s.start.y_m); }
}  // namespace

EpisodeCostTerms EpisodeCost(const sim::EpisodeResult& r, const sim::Scenario& s, const sim::RobotDef& robot,
                             const CostWeights& w) {
  EpisodeCostTerms c;
  const double straight = StraightLine(s);
  const double reference = s.shortest_path_m > 0 ? s.shortest_path_m : straight;
  if (r.success()) {
    const double optimal_time = reference / robot.max_v_mps;
    double t = optimal_time > 0 ? r.time_s / optimal_time - 1.0 : 0.0;
    t = std::isfinite(t) ? std::clamp(t, 0.0, w.time_cap) : w.time_cap;
    // The simulator's path ratio when the shortest path is known (it adds
    // the straight remainder inside the goal tolerance, metrics.hpp);
    // otherwise the same against the straight start-goal line.
    double p = s.shortest_path_m > 0 ? r.path_ratio - 1.0
               : straight > 0        ? (r.path_length_m + r.final_goal_distance_m) / straight - 1.0
                                     : 0.0;
    p = std::isfinite(p) ? std::clamp(p, 0.0, w.path_cap) : w.path_cap;
    c.time = w.time * t;
    c.path = w.path * p;
  } else {
    c.failure = w.failure;
    double remaining = straight > 0 ? r.final_goal_distance_m / straight : 1.0;
    remaining = std::isfinite(remaining) ? std::clamp(remaining, 0.0, 1.0) : 1.0;
    c.progress = w.progress * remaining;
    c.collision = r.outcome == sim::Outcome::kCollision ? w.collision : 0.0;
    c.time = w.time * w.time_cap;
    c.path = w.path * w.path_cap;
  }
  // Smoothness: an unbounded chattering rate is capped at 1000 rad/s^2 so one
  // pathological episode cannot dominate (a 180 deg/s flip at 30 Hz is ~190).
  const double dw = std::isfinite(r.mean_abs_dw_dt_radps2) ? std::min(r.mean_abs_dw_dt_radps2, 1000.0) : 1000.0;
  c.smoothness = w.smoothness * dw;
  const double clear = std::isfinite(r.min_clearance_m) ? r.min_clearance_m : 0.0;
  c.clearance = w.clearance * std::clamp(1.0 - clear / w.clearance_target_m, 0.0, 1.0);
  c.total = c.failure + c.progress + c.collision + c.time + c.path + c.smoothness + c.clearance;
  return c;
}

double AggregateCosts(std::vector<double>& costs, CostAggregate aggregate, double cvar_alpha) {
  if (costs.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::size_t k = costs.size();
  if (aggregate == CostAggregate::kCvar) {
    k = static_cast<std::size_t>(std::ceil(cvar_alpha * static_cast<double>(costs.size()) - 1e-12));
    k = std::clamp<std::size_t>(k, 1, costs.size());
    // The worst k, summed in a fixed (descending) order: deterministic.
    std::partial_sort(costs.begin(), costs.begin() + static_cast<std::ptrdiff_t>(k), costs.end(), std::greater<double>());
  }
  double sum = 0.0;
  for (std::size_t i = 0; i < k; ++i) sum += costs[i];
  return sum / static_cast<double>(k);
}

std::uint64_t NoiseSeed(std::uint64_t campaign_seed, NoisePurpose purpose, std::uint64_t generation) {
  Stream s(StreamKey{campaign_seed, Purpose::kCampaign, static_cast<std::uint64_t>(purpose), generation, 0});
  return s.NextU64();
}

NavigationObjective::NavigationObjective(ObjectiveSetup setup)
    : setup_(std::make_shared<const ObjectiveSetup>(std::move(setup))), stats_(std::make_shared<ObjectiveStats>()) {
  if (!setup_->codec) throw std::invalid_argument("NavigationObjective: null codec");
  if (setup_->train.empty()) throw std::invalid_argument("NavigationObjective: empty training set");
  if (auto e = sim::Validate(setup_->robot)) throw std::invalid_argument(*e);
  if (auto e = sim::Validate(setup_->sensor)) throw std::invalid_argument(*e);
  if (auto e = sim::Validate(setup_->world)) throw std::invalid_argument(*e);
  if (setup_->threads < 0) throw std::invalid_argument("NavigationObjective: threads must be >= 0");
}

opt::Bounds NavigationObjective::bounds() const {
  auto [lower, upper] = setup_->codec->bounds();
  return opt::Bounds{std::move(lower), std::move(upper)};
}

sim::ControllerFactory NavigationObjective::Factory(const opt::Genome& genome) const {
  const ObjectiveSetup& s = *setup_;
  const core::Engine engine = s.codec->Decode(genome);
  const sim::PipelineOptions pipeline = s.codec->DecodePipeline(genome);
  return MakeControllerFactory(std::make_shared<const core::NavigationController>(
                                   engine, control::NavigationOptionsFor(s.robot, s.sensor, pipeline.perception)),
                               pipeline, s.robot, s.sensor);
}

std::vector<double> NavigationObjective::Costs(const opt::Batch& genomes, const std::vector<sim::Scenario>& scenarios,
                                               std::uint64_t noise_seed,
                                               std::vector<sim::EpisodeResult>* episodes,
                                               const std::vector<std::uint64_t>& noise_keys) const {
  const auto t0 = std::chrono::steady_clock::now();
  const ObjectiveSetup& s = *setup_;
  // 1. Decode + compile every genome once (parallel over genomes; each
  //    thread decodes into its own engine, so nothing allocates per genome
  //    beyond the compiled controller itself).
  std::vector<sim::ControllerFactory> factories(genomes.size());
  std::exception_ptr error;
  const int threads = s.threads > 0 ? s.threads : omp_get_max_threads();
  const long long n = static_cast<long long>(genomes.size());
#pragma omp parallel num_threads(threads)
  {
    core::Engine engine = s.codec->template_engine();
#pragma omp for schedule(dynamic, 1)
    for (long long i = 0; i < n; ++i) {
      try {
        const double* genome = genomes[static_cast<std::size_t>(i)].data();
        s.codec->DecodeInto(genome, engine);
        const sim::PipelineOptions pipeline = s.codec->DecodePipeline(genome);
        factories[static_cast<std::size_t>(i)] = MakeControllerFactory(
            std::make_shared<const core::NavigationController>(
                engine, control::NavigationOptionsFor(s.robot, s.sensor, pipeline.perception)),
            pipeline, s.robot, s.sensor);
      } catch (...) {
#pragma omp critical(flctune_objective_error)
        if (!error) error = std::current_exception();
      }
    }
  }
  if (error) std::rethrow_exception(error);
  const double decode_s = Seconds(t0);

  // 2. Every (genome, scenario) episode in one parallel batch.
  sim::BatchOptions bo;
  bo.threads = s.threads;
  bo.noise_seed = noise_seed;
  bo.noise_keys = noise_keys;
  bo.sensor_noise = s.fitness.sensor_noise;
  bo.world = s.world;
  bo.odometry = s.odometry;
  const auto t1 = std::chrono::steady_clock::now();
  std::vector<sim::EpisodeResult> results = sim::RunBatch(factories, scenarios, s.robot, s.sensor, bo);
  const double rollout_s = Seconds(t1);

  std::vector<double> costs(results.size());
  const std::size_t ns = scenarios.size();
  for (std::size_t i = 0; i < results.size(); ++i) {
    costs[i] = EpisodeCost(results[i], scenarios[i % ns], s.robot, s.fitness.weights).total;
  }
  if (episodes) *episodes = std::move(results);
  ObjectiveStats& st = *stats_;
  st.batches += 1;
  st.genomes += genomes.size();
  st.episodes += costs.size();
  st.decode_s += decode_s;
  st.rollout_s += rollout_s;
  st.total_s += Seconds(t0);
  return costs;
}

std::vector<double> NavigationObjective::AggregatedCosts(const opt::Batch& genomes,
                                                         const std::vector<sim::Scenario>& scenarios,
                                                         std::uint64_t noise_seed) const {
  const std::vector<double> costs = Costs(genomes, scenarios, noise_seed);
  const std::size_t ns = scenarios.size();
  std::vector<double> out(genomes.size());
  std::vector<double> row(ns);
  for (std::size_t i = 0; i < genomes.size(); ++i) {
    std::copy(costs.begin() + static_cast<std::ptrdiff_t>(i * ns), costs.begin() + static_cast<std::ptrdiff_t>((i + 1) * ns),
              row.begin());
    out[i] = AggregateCosts(row, setup_->fitness.aggregate, setup_->fitness.cvar_alpha);
  }
  return out;
}

std::vector<double> NavigationObjective::fitness(const opt::Batch& genomes, const opt::BatchContext& context) const {
  // Common random numbers: the noise depends on the generation only (see header).
  return AggregatedCosts(genomes, setup_->train, NoiseSeed(setup_->seed, NoisePurpose::kTraining, context.generation));
}

}  // namespace flctune::apps
