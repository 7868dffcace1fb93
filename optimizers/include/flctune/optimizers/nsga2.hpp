// NSGA-II (Deb, Pratap, Agarwal & Meyarivan 2002): multi-objective,
// elitist, with constraint domination.
//
// Model (N = population_size, m = objectives; every objective minimised):
//
//   P0 = N genomes uniform in the box (the first slots filled by Start()'s
//        initial genomes); evaluate P0; rank P0 (below)
//   repeat, generation g = 1, 2, ...
//     Q = N children, made in pairs k = 0, 1, ..., N/2 - 1:
//           a, b = two binary tournaments on P by the crowded comparison
//                  (lower rank wins, then larger crowding distance, then a
//                  coin), between consecutive entries of one of two random
//                  permutations of P (Deb's scheme: every member enters two
//                  tournaments per permutation; pagmo's too)
//           with probability crossover_rate: (c1, c2) = SBX(a, b, sbx_eta),
//                  each variable recombined with probability sbx_variable_rate
//           each variable of c1, c2 mutated with probability mutation_rate
//           by bounded polynomial mutation (mutation_eta)
//     evaluate Q; R = P + Q (slots 0..N-1 parents, N..2N-1 children)
//     fronts F1, F2, ... = NonDominatedSort(R) (constraint domination)
//     P = F1 + F2 + ... while they fit; the front that does not fit
//         contributes its members of largest crowding distance (ties: lower slot)
//     rank P again (rank and crowding within P, for the next tournaments)
//
//   Constraint domination (Deb 2000): a dominates b when a's violation is
//   smaller, or the violations are equal and a is no worse in every objective
//   and better in one. A feasible genome has violation 0, so this is Pareto
//   dominance among feasible genomes, and any feasible genome dominates any
//   infeasible one.
//   Non-finite values: a genome with any NaN or infinite objective or
//   violation counts as violation = +inf with every objective +inf (counted in
//   nonfinite_evaluations): it survives only when the feasible genomes do not
//   fill the population, and never enters the front.
//
//   SBX and polynomial mutation are the GA's (Deb's bounded forms: children
//   never leave the box, so no repair). Every draw of generation g, pair k
//   comes from Stream{seed, Purpose::kOptimizer, g, k, 0}, permutation p
//   from Stream{seed, Purpose::kOptimizer, g, 2^40, p}; initial genome i
//   from Stream{seed, Purpose::kInitialPopulation, 0, i, 0}: the populations
//   are a pure function of (options, told values), for any thread count and
//   any resume point.
//
// Ask/tell, as the GA: Nsga2State is a copyable value.
//   Nsga2State s = Nsga2State::Start(bounds, options);
//   while (...) { const Batch& b = s.Ask(); s.Tell(objectives of b, row-major); }
// Tell takes batch.size() * objectives values: genome i's objective j at
// [i * objectives + j]. With objectives = 1 NSGA-II is an elitist GA with
// (mu + lambda) survival, and fits every single-objective driver
// (memetic.hpp's method "nsga2", islands).
// best_x / best_f (and so the stopping rules and log.csv's "best") follow
// objective 0 over the feasible genomes evaluated so far.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "flctune/optimizers/problem.hpp"
#include "flctune/optimizers/types.hpp"

namespace flctune::opt {

// The objective values of one genome (every one minimised).
using ObjectiveVector = std::vector<double>;

struct Nsga2Options {
  // Individuals per generation (and children per generation). A multiple of 4;
  // default 100 (Deb et al.'s setting for the ZDT problems).
  int population_size = 100;
  // Objectives per genome. >= 1; default 1 (a campaign sets it from
  // [fitness] objectives).
  int objectives = 1;
  // Probability that a pair is recombined by SBX. [0, 1]; default 0.95.
  double crossover_rate = 0.95;
  // SBX distribution index. Finite, > 0; default 10.
  // The defaults of crossover_rate, sbx_eta, mutation_rate and mutation_eta
  // are pagmo's nsga2 defaults: of the settings tried in `flctune-bench
  // multiobjective` (RESULTS.md) the only one within 1% of pagmo on all four
  // problems; Deb's (0.9, 20, 1/n, 20) lost 2% on DTLZ2.
  double sbx_eta = 10.0;
  // Probability that SBX touches each variable of a recombined pair.
  // [0, 1]; default 0.5 (Deb's NSGA-II code).
  double sbx_variable_rate = 0.5;
  // Per-variable mutation probability; <= 0 means 1/n. [0, 1]; default 0.01.
  double mutation_rate = 0.01;
  // Polynomial mutation distribution index. Finite, > 0; default 50.
  double mutation_eta = 50.0;
  // Seed of every draw. Default 1.
  std::uint64_t seed = 1;
};
// Names the field, its value and the rule it breaks; nothing when valid.
// The keys of a campaign's [optimizer.nsga2]: every field above but objectives (the campaign's fitness.objectives) and seed, with
// their rules (base/schema.hpp). Validate() is this table's check.
const base::Schema<Nsga2Options>& Nsga2OptionsSchema();
std::optional<std::string> Validate(const Nsga2Options& options);

// True when a constraint-dominates b (header comment); values already finite
// or +inf (no NaN). a and b have the same length.
bool ConstrainedDominates(const ObjectiveVector& a, double violation_a, const ObjectiveVector& b, double violation_b);

// Deb's fast non-dominated sort: the fronts of `points` (indices into it,
// increasing within a front), best front first. `violations` empty = all 0,
// else one per point. Every point is in exactly one front. O(m n^2).
// Throws std::invalid_argument on ragged input or a NaN.
std::vector<std::vector<std::size_t>> NonDominatedSort(const std::vector<ObjectiveVector>& points,
                                                       const std::vector<double>& violations = {});

// Crowding distance of each member of `front` (indices into `points`), in
// the order of `front`: per objective, the members sorted by value (ties by
// position in `front`); the two ends get +inf, every other member adds
// (next - previous) / (max - min) of its neighbours. An objective whose
// range is 0 or not finite adds nothing (its ends still get +inf).
std::vector<double> CrowdingDistance(const std::vector<ObjectiveVector>& points, const std::vector<std::size_t>& front);

class Nsga2State {
 public:
  static constexpr const char* kFormat = "flctune.opt.nsga2_state";  // ToJson()'s "format"
  // A state before generation 0. `initial` genomes (inside the box, at most
  // population_size of them) take the first slots of P0. Throws
  // std::invalid_argument on invalid options, bounds or initial genomes.
  static Nsga2State Start(const Bounds& bounds, const Nsga2Options& options, const Batch& initial = {});

  // P0, then each generation's N children. Idempotent until Tell().
  const Batch& Ask();
  // Slots of the last Ask() batch: 0..N-1 for P0, N..2N-1 (their slots in R) after.
  const std::vector<std::uint64_t>& AskSlots() const { return pending_slots_; }
  // The objectives of the last Ask() batch, row-major (header comment), all
  // feasible. Throws std::logic_error without a pending Ask(),
  // std::invalid_argument on a size mismatch.
  GenerationRecord Tell(const std::vector<double>& objectives, double elapsed_s = 0.0);
  // As Tell, with one constraint violation per genome (>= 0, 0 = feasible).
  GenerationRecord TellWithViolations(const std::vector<double>& objectives, const std::vector<double>& violations,
                                      double elapsed_s = 0.0);

  // Single-objective states only (objectives == 1): replaces the last member
  // by (rank, crowding) when f is better than its value, re-ranks, and
  // returns whether it did. A multi-objective state takes no scalar
  // immigrant: it returns false and only counts `evaluations`. Throws
  // std::invalid_argument when x is outside the box.
  bool Inject(const Genome& x, double f, std::uint64_t evaluations = 0);
  // The k first members by (violation, rank, objective 0, slot), with their objective 0.
  std::vector<std::pair<Genome, double>> Best(int k) const;

  // The current population's first front: feasible rank-0 members, one per
  // distinct genome, sorted by objective 0 (then the others, then slot).
  std::vector<std::pair<Genome, ObjectiveVector>> Front() const;

  int generation() const { return progress_.generation; }
  bool started() const { return progress_.generation >= 0; }
  const Batch& population() const { return population_; }
  const std::vector<ObjectiveVector>& objectives() const { return objectives_; }
  const std::vector<double>& violations() const { return violations_; }
  const std::vector<int>& ranks() const { return rank_; }        // 0 = first front
  const std::vector<double>& crowding() const { return crowding_; }
  const Genome& best_x() const { return progress_.best_x; }
  double best_f() const { return progress_.best_f; }
  std::uint64_t evaluations() const { return progress_.evaluations; }
  std::uint64_t nonfinite_evaluations() const { return progress_.nonfinite; }
  const std::vector<GenerationRecord>& history() const { return progress_.history; }
  const Nsga2Options& options() const { return options_; }
  const Bounds& bounds() const { return bounds_; }
  double elapsed_s() const { return progress_.history.empty() ? 0.0 : progress_.history.back().elapsed_s; }
  std::uint64_t seed() const { return options_.seed; }

  // Complete state ("format": "flctune.opt.nsga2_state", "version": 1),
  // exact (hex floats); ranks and crowding are recomputed on reading.
  // history_from > 0 leaves out the first history_from records (a caller that
  // keeps them elsewhere; state.hpp, "History kept elsewhere").
  nlohmann::json ToJson(std::size_t history_from = 0) const;
  // Throws std::invalid_argument naming the field when j is not a valid state.
  // `earlier`: the records a ToJson(history_from) left out.
  static Nsga2State FromJson(const nlohmann::json& j, const std::vector<GenerationRecord>& earlier = {});

  friend bool operator==(const Nsga2State& a, const Nsga2State& b);  // all fields except records' elapsed_s

 private:
  void MakeOffspring();
  void RankPopulation();
  Nsga2Options options_;
  Bounds bounds_;
  RunProgress progress_;
  Batch population_;
  std::vector<ObjectiveVector> objectives_;
  std::vector<double> violations_;
  Batch initial_;
  // Not serialised: functions of the fields above.
  std::vector<int> rank_;
  std::vector<double> crowding_;
  bool has_pending_ = false;
  Batch pending_;
  std::vector<std::uint64_t> pending_slots_;
};

// A multi-objective problem for RunNsga2: objectives(batch) returns
// batch.size() * m values, row-major; violations may be empty (all feasible).
struct MultiObjectiveResult {
  std::vector<double> objectives;
  std::vector<double> violations;
};
using MultiObjectiveFunction = std::function<MultiObjectiveResult(const Batch&, const BatchContext&)>;

// Runs `state` until `stopping` (generations, evaluations, wall time; the
// target and stagnation rules look at objective 0) or the observer stops it.
Summary RunNsga2(const MultiObjectiveFunction& function, Nsga2State& state, const StoppingOptions& stopping,
                 const Observer& observer = {});

}  // namespace flctune::opt
