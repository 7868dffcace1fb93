// CMA-ES (Hansen's covariance matrix adaptation evolution strategy,
// "The CMA Evolution Strategy: A Tutorial", 2016) with IPOP restarts
// (Auger & Hansen 2005), on Eigen, as an ask/tell value like GaState.
//
// Coordinates: the search runs in the unit box u in [0,1]^n, x = lower +
// u * (upper - lower), so sigma is a fraction of each box width and the
// default step sigma0 = 0.3 means the same for any box (for genomes already
// in [0,1]^n it is 0.3 itself: about 95% of the first samples fall within
// +-0.6 of the mean).
//
// Model (n genes, lambda_0 = population_size or 4 + floor(3 ln n), mu = lambda / 2,
// log weights w_i = ln(mu + 1/2) - ln i normalised to sum 1, mueff = 1 / sum w_i^2,
// c_c, c_s, c_1, c_mu, d_s and E||N(0,I)|| as in the tutorial, Table 1):
//
//   generation 0: lambda_0 genomes, Start()'s initial genomes first, the rest
//                 uniform in the box; evaluate; m = the best of them (ties:
//                 first), sigma = sigma0, C = I, p_s = p_c = 0
//   generation g >= 1 (draws of sample k from Stream{seed, kOptimizer, g, k, 0}):
//     z_k ~ N(0, I); u_k = m + sigma * B D z_k          (C = B D^2 B^T)
//     REPAIR: u_k is projected onto [0,1]^n (each coordinate clamped), and
//     the projected point is both evaluated and learned from:
//     y_k = (clamp(u_k) - m) / sigma (pagmo's force_bounds; the mean, a
//     convex combination of repaired points, never leaves the box)
//     injected genomes (Inject, e.g. a refined incumbent or a migrant) take
//     the first slots, their y clipped to Mahalanobis length sqrt(n) + 2n/(n+2)
//     (Hansen 2011, "Injecting external solutions into CMA-ES")
//     evaluate; rank by (f, slot); y_w = sum_{i<=mu} w_i y_{i:lambda}
//     m += sigma y_w
//     p_s = (1 - c_s) p_s + sqrt(c_s (2 - c_s) mueff) C^{-1/2} y_w
//     h_s = |p_s| / sqrt(1 - (1 - c_s)^{2t}) < (1.4 + 2 / (n + 1)) E||N(0,I)||  (t = updates since the restart)
//     p_c = (1 - c_c) p_c + h_s sqrt(c_c (2 - c_c) mueff) y_w
//     C   = (1 - c_1 - c_mu + (1 - h_s) c_1 c_c (2 - c_c)) C + c_1 p_c p_c^T + c_mu sum w_i y_i y_i^T
//     sigma *= exp(min(1, (c_s / d_s) (|p_s| / E||N(0,I)|| - 1)))
//     flat fitness (f_1 == f_{ceil(0.1 + lambda/4)}): sigma *= exp(0.2 + c_s / d_s)
//     B, D from C every max(1, floor(1 / (10 n (c_1 + c_mu)))) generations
//     RESTART (IPOP) when, in the current run of the distribution,
//       tol_fun:   the best values of the last 10 + ceil(30 n / lambda)
//                  generations and all values of this generation lie within tol_fun;
//       tol_x:     sigma * max_i max(sqrt(C_ii), |p_c,i|) < tol_x (unit-box units);
//       condition: cond(C) > max_condition;
//     and fewer than max_restarts restarts were made: lambda = round(lambda_0 *
//     population_growth^r) (r = restart number), m uniform in the box
//     (Stream{seed, kInitialPopulation, g, 0, r}), sigma = sigma0, C = I, paths 0.
//     After max_restarts the last distribution goes on until the budget ends.
//
// The budget and the other stopping rules are StoppingOptions' (types.hpp):
// the restart criteria never end a run, so IPOP spends the whole budget.
// Non-finite fitness is +inf (ranked last, ties by slot) and counted.
// Every draw is keyed by (seed, generation, slot) and the batch is evaluated
// by index, so a run is bit-identical for any thread count and any resume
// point (Eigen is used single-threaded: EIGEN_DONT_PARALLELIZE).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "flctune/optimizers/problem.hpp"
#include "flctune/optimizers/types.hpp"

namespace flctune::opt {

struct CmaesOptions {
  // lambda_0, samples per generation of the first run; 0 = 4 + floor(3 ln n)
  // (11 for the quick campaign's 12 genes). 0 or >= 4; default 0.
  int population_size = 0;
  // Initial step size as a fraction of each box width. (0, 1]; default 0.3
  // (Hansen: about a third of the range when the optimum's location is unknown).
  double sigma0 = 0.3;
  // IPOP restarts at most; 0 = a single run. >= 0; default 9 (Auger & Hansen).
  int max_restarts = 9;
  // lambda multiplier per restart. [1, 10]; default 2 (IPOP).
  double population_growth = 2.0;
  // Restart when the best values of the recent generations and all of this
  // generation lie within tol_fun. >= 0; default 1e-12.
  double tol_fun = 1e-12;
  // Restart when the search distribution is narrower than tol_x (unit-box
  // units, so 1e-12 of the box width). >= 0; default 1e-12.
  double tol_x = 1e-12;
  // Restart when the condition number of C exceeds this. > 1; default 1e14.
  double max_condition = 1e14;
  // Seed of every draw. Default 1.
  std::uint64_t seed = 1;
};
// The keys of a campaign's [optimizer.cmaes]: every field above but seed, with
// their rules (base/schema.hpp). Validate() is this table's check.
const base::Schema<CmaesOptions>& CmaesOptionsSchema();
std::optional<std::string> Validate(const CmaesOptions& options);
Specs CmaesSpecs();
// lambda_0 for n genes: options.population_size, or 4 + floor(3 ln n) (4 for n <= 1).
int CmaesPopulationSize(const CmaesOptions& options, std::size_t n);

class CmaesState {
 public:
  static constexpr const char* kFormat = "flctune.opt.cmaes_state";  // ToJson()'s "format"

  // `initial` genomes (inside the box, at most lambda_0) take the first
  // slots of generation 0. Throws std::invalid_argument on invalid options,
  // bounds or initial genomes.
  static CmaesState Start(const Bounds& bounds, const CmaesOptions& options, const Batch& initial = {});

  const Batch& Ask();                                                   // idempotent until Tell()
  const std::vector<std::uint64_t>& AskSlots() const { return slots_; }  // 0..lambda-1
  // Throws std::logic_error without a pending Ask(), std::invalid_argument on a size mismatch.
  GenerationRecord Tell(const std::vector<double>& fitness, double elapsed_s = 0.0);

  // Queues x (inside the box) to be sampled in the next generation (it is
  // evaluated there, so its value is measured under that generation's
  // conditions) and counts `evaluations`; f updates the best point. Returns
  // false when the queue already holds lambda - 1 genomes (x is then only
  // counted). Throws std::invalid_argument when x is outside the box,
  // std::logic_error before generation 0 was told.
  bool Inject(const Genome& x, double f, std::uint64_t evaluations = 0);
  // The k best (genome, fitness) of the last generation, best first.
  std::vector<std::pair<Genome, double>> Best(int k) const;

  int generation() const { return progress_.generation; }
  bool started() const { return progress_.generation >= 0; }
  const Genome& best_x() const { return progress_.best_x; }
  double best_f() const { return progress_.best_f; }
  std::uint64_t evaluations() const { return progress_.evaluations; }
  std::uint64_t nonfinite_evaluations() const { return progress_.nonfinite; }
  const std::vector<GenerationRecord>& history() const { return progress_.history; }
  const CmaesOptions& options() const { return options_; }
  const Bounds& bounds() const { return bounds_; }
  double elapsed_s() const { return progress_.history.empty() ? 0.0 : progress_.history.back().elapsed_s; }
  std::uint64_t seed() const { return options_.seed; }

  const Batch& population() const { return population_; }   // last evaluated generation
  const std::vector<double>& fitness() const { return fitness_; }
  const std::vector<double>& mean() const { return mean_; }  // unit-box coordinates
  double sigma() const { return sigma_; }
  const std::vector<double>& covariance() const { return c_; }  // n x n, row-major
  int lambda() const { return lambda_; }      // samples of the next generation
  int restarts() const { return restarts_; }  // IPOP restarts so far
  // Why the last restart happened ("tol_fun", "tol_x", "condition"), "" before any.
  const std::string& last_restart_reason() const { return restart_reason_; }

  // "format": "flctune.opt.cmaes_state", "version": 1; exact (hex floats).
  // history_from > 0 leaves out the first history_from records (a caller that
  // keeps them elsewhere; state.hpp, "History kept elsewhere").
  nlohmann::json ToJson(std::size_t history_from = 0) const;
  // Throws std::invalid_argument naming the field.
  // `earlier`: the records a ToJson(history_from) left out.
  static CmaesState FromJson(const nlohmann::json& j, const std::vector<GenerationRecord>& earlier = {});
  friend bool operator==(const CmaesState& a, const CmaesState& b);  // all but records' elapsed_s

 private:
  void Sample();
  void Update(const std::vector<std::size_t>& rank);
  void Decompose();
  void Restart(const char* reason);
  void ResetDistribution();  // sigma0, C = I, paths 0, a new run from the next generation
  CmaesOptions options_;
  Bounds bounds_;
  RunProgress progress_;
  Batch initial_;
  Batch population_;
  std::vector<double> fitness_;
  // The search distribution (unit box), row-major matrices.
  std::vector<double> mean_, ps_, pc_, c_, b_, d_;
  double sigma_ = 0.0;
  int lambda_ = 0;
  int restarts_ = 0;
  int run_start_ = 1;        // first generation of the current run (after the last restart)
  int decomposed_at_ = 0;    // generation of the last eigendecomposition
  std::vector<double> recent_best_;  // best value of each generation of this run (the last ones)
  std::string restart_reason_;
  Batch injected_;           // queued by Inject, sampled next generation
  // Not serialised: rebuilt by Ask().
  bool has_pending_ = false;
  Batch pending_;
  std::vector<std::vector<double>> steps_;  // y_k of the pending samples
  std::vector<std::uint64_t> slots_;
};

Summary Run(Problem& problem, const CmaesOptions& options, const StoppingOptions& stopping,
            const Observer& observer = {});
Summary Run(Problem& problem, CmaesState& state, const StoppingOptions& stopping, const Observer& observer = {});

}  // namespace flctune::opt
