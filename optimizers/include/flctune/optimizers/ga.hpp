// Real-coded genetic algorithm: tournament selection, SBX crossover,
// polynomial mutation, elitism and culling (the operators of the paper).
//
// Model (generation g = 1, 2, ...; N = population_size, E = elites,
// C = round(cull_fraction * N) immigrants):
//
//   P0 = N genomes uniform in the box (slots filled first by Start()'s
//        initial genomes, e.g. the hand-made controller); evaluate P0
//   repeat
//     rank P by (fitness, slot)                     -- ties broken by slot: deterministic
//     elites   = the E best of P, kept with their fitness
//                (re-evaluated when reevaluate_elites, for noisy fitness)
//     children = N - E - C genomes, made in pairs k = 0, 1, ...:
//                  a, b = Tournament(P, tournament_size), Tournament(...)
//                  with probability crossover_rate: (c1, c2) = SBX(a, b, sbx_eta)
//                  else (c1, c2) = (a, b)
//                  each variable of c1, c2 mutated with probability mutation_rate
//                  by bounded polynomial mutation (mutation_eta)
//     immigrants = C genomes uniform in the box     -- "culling": the worst C die
//     evaluate children + immigrants (+ elites); P = elites + children + immigrants
//
//   SBX and polynomial mutation are Deb's bounded forms (Deb & Agrawal 1995;
//   NSGA-II reference code): children never leave the box, so no repair.
//   Every draw of generation g, pair k comes from
//   Stream{seed, Purpose::kOptimizer, g, k, 0}; immigrant i from
//   Stream{seed, Purpose::kInitialPopulation, g, i, 0}; so the offspring are a
//   pure function of (state, seed): any thread count, any resume point gives
//   the same populations.
//
// Ask/tell: GaState is a copyable value.
//   GaState s = GaState::Start(bounds, options);      // throws on bad options
//   while (...) { const Batch& b = s.Ask(); s.Tell(problem.Evaluate(b, ctx)); }
//   s.ToJson() / GaState::FromJson(j): exact (hex floats), see checkpoint.hpp.
// Run(problem, options, stopping) drives this loop and returns a Summary.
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

struct GaOptions {
  // Individuals per generation. >= 4; default 40 (small, so a fitness of
  // dozens of rollouts still gets many generations).
  int population_size = 40;
  // Contestants per tournament, drawn with replacement. [1, population_size];
  // default 3 (measured: binary tournaments were too weak at budgets of
  // ~1000 evaluations per variable, see optimizers/README.md).
  int tournament_size = 3;
  // Probability that a pair is recombined by SBX. [0, 1]; default 0.9.
  double crossover_rate = 0.9;
  // SBX distribution index: large = children near parents. > 0; default 15
  // (Deb's recommended range 10..20 for real-coded GAs).
  double sbx_eta = 15.0;
  // Probability that SBX touches each variable of a recombined pair. [0, 1];
  // default 1.0 (every variable is recombined and then swapped between the
  // two children with probability 1/2, i.e. SBX on top of uniform crossover;
  // the NSGA-II code's 0.5 was clearly worse in our measurements).
  double sbx_variable_rate = 1.0;
  // Per-variable mutation probability; <= 0 means 1/n (n = dimension). [0, 1]; default 0 (1/n).
  double mutation_rate = 0.0;
  // Polynomial mutation distribution index. > 0; default 20.
  double mutation_eta = 20.0;
  // Best individuals copied unchanged to the next generation.
  // [0, population_size - immigrants - 2]; default 8 (20% of 40: strong
  // elitism pays at small budgets; 2 and 4 were measured worse).
  int elites = 8;
  // Fraction of the population replaced each generation by uniform random
  // immigrants (the paper's culling of the worst). [0, 0.5]; default 0.05 (2 of 40).
  double cull_fraction = 0.05;
  // Re-evaluate the elites every generation (a noisy fitness with common
  // random numbers per generation should: an elite's old value was measured
  // on other scenarios). Default false.
  bool reevaluate_elites = false;
  // Seed of every draw. Default 1.
  std::uint64_t seed = 1;
};
// The keys of a campaign's [optimizer.ga]: every field above but seed, with
// its rule (base/schema.hpp). Validate() is this table's check.
const base::Schema<GaOptions>& GaOptionsSchema();
// Names the field, its value and the rule it breaks; nothing when valid.
std::optional<std::string> Validate(const GaOptions& options);
Specs GaSpecs();

class GaState {
 public:
  static constexpr const char* kFormat = "flctune.opt.ga_state";  // ToJson()'s "format"
  // A state before generation 0. `initial` genomes (each inside the box, at
  // most population_size of them) take the first slots of P0.
  // Throws std::invalid_argument on invalid options, bounds or initial genomes.
  static GaState Start(const Bounds& bounds, const GaOptions& options, const Batch& initial = {});

  // The genomes to evaluate next (P0, then each generation's new genomes).
  // Calling Ask() again before Tell() returns the same batch.
  const Batch& Ask();
  // Slot indices of the last Ask() batch in the next population (for BatchContext::index).
  const std::vector<std::uint64_t>& AskSlots() const { return pending_slots_; }
  // Fitness of the last Ask() batch, in order (NaN/inf -> +inf, counted).
  // Throws std::logic_error without a pending Ask(), std::invalid_argument on a size mismatch.
  // elapsed_s goes into the record (wall time of the whole run, caller's clock).
  GenerationRecord Tell(const std::vector<double>& fitness, double elapsed_s = 0.0);

  // Replace the worst individual by (x, f) if f is better than it (memetic
  // refinement, island migration); returns whether it did. `evaluations`
  // spent to find x are added to the counters. Throws std::invalid_argument
  // when x is outside the box. Invalidates a pending Ask().
  bool Inject(const Genome& x, double f, std::uint64_t evaluations = 0);
  // The k best (genome, fitness) of the population, best first (emigrants).
  std::vector<std::pair<Genome, double>> Best(int k) const;

  int generation() const { return progress_.generation; }  // last told generation; -1 before P0
  bool started() const { return progress_.generation >= 0; }
  const Batch& population() const { return population_; }
  const std::vector<double>& fitness() const { return fitness_; }
  const Genome& best_x() const { return progress_.best_x; }
  double best_f() const { return progress_.best_f; }
  std::uint64_t evaluations() const { return progress_.evaluations; }
  std::uint64_t nonfinite_evaluations() const { return progress_.nonfinite; }
  const std::vector<GenerationRecord>& history() const { return progress_.history; }
  const GaOptions& options() const { return options_; }
  const Bounds& bounds() const { return bounds_; }
  double elapsed_s() const { return progress_.history.empty() ? 0.0 : progress_.history.back().elapsed_s; }
  std::uint64_t seed() const { return options_.seed; }

  // Complete state as JSON ("format": "flctune.opt.ga_state", "version": 1).
  // history_from > 0 leaves out the first history_from records (a caller that
  // keeps them elsewhere; state.hpp, "History kept elsewhere").
  nlohmann::json ToJson(std::size_t history_from = 0) const;
  // Throws std::invalid_argument naming the field when j is not a valid state.
  // `earlier`: the records a ToJson(history_from) left out.
  static GaState FromJson(const nlohmann::json& j, const std::vector<GenerationRecord>& earlier = {});

  friend bool operator==(const GaState& a, const GaState& b);  // all fields except records' elapsed_s

 private:
  void MakeOffspring();
  GaOptions options_;
  Bounds bounds_;
  RunProgress progress_;
  Batch population_;
  std::vector<double> fitness_;
  // Not serialised: a pure function of the fields above, rebuilt by Ask().
  bool has_pending_ = false;
  Batch pending_;
  std::vector<std::uint64_t> pending_slots_;
  Batch next_population_;
  std::vector<double> next_fitness_;
  Batch initial_;
};

// Runs the GA from scratch. Invalid options give a kFailure Summary (no throw);
// exceptions from the problem give kFailure with their message.
Summary Run(Problem& problem, const GaOptions& options, const StoppingOptions& stopping,
            const Observer& observer = {});
// Continues an existing state (e.g. read from a checkpoint) until `stopping`;
// `state` is left at the last completed generation.
Summary Run(Problem& problem, GaState& state, const StoppingOptions& stopping, const Observer& observer = {});

}  // namespace flctune::opt
