// Shared vocabulary of the optimizers: stopping rules, the per-generation
// record and observer, the Summary of a run, capability specs.
//
// Stopping (StoppingOptions), checked after every generation, first match wins:
//   target        best_f <= target_f                          -> kConverged
//   stagnation    best_f improved by less than stagnation_tolerance (absolute)
//                 over the last stagnation_generations generations -> kStagnation
//   generations   generation >= max_generations                -> kMaxGenerations
//   evaluations   the next batch would exceed max_evaluations  -> kMaxEvaluations
//                 (a run never exceeds its evaluation budget; it stops one batch early)
//   wall time     elapsed_s >= max_wall_time_s                 -> kMaxWallTime
//   observer      the Observer returned kStop                  -> kUserStop
// Generation counters, evaluations and elapsed time are totals over the
// whole run including resumed parts, so a resumed run stops where the
// uninterrupted run would (except for wall time, which is never replayable).
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace flctune::base {
template <class S>
struct Schema;  // base/schema.hpp: a config table's field list
}  // namespace flctune::base

namespace flctune::opt {

struct StoppingOptions {
  // Hard stop after this many generations (the initial population is
  // generation 0, so a run evaluates generations 0..max_generations). >= 0; default 100.
  int max_generations = 100;
  // Evaluation budget including the initial population; 0 = unlimited. Default 0.
  std::uint64_t max_evaluations = 0;
  // Wall-clock limit in seconds; 0 = unlimited. >= 0; default 0.
  double max_wall_time_s = 0.0;
  // Stop as soon as the best fitness is <= target_f. Default -inf (never).
  double target_f = -std::numeric_limits<double>::infinity();
  // Stop when the best fitness improved by less than stagnation_tolerance in
  // the last stagnation_generations generations; 0 = off. >= 0; default 0.
  int stagnation_generations = 0;
  // Absolute improvement that counts as progress. >= 0; default 0 (any strict improvement).
  double stagnation_tolerance = 0.0;
};
// The keys of a campaign's [budget]: every field above, as generations, evaluations, wall_time_s, stagnation_generations, stagnation_tolerance and target_cost, with
// their rules (base/schema.hpp). Validate() is this table's check.
const base::Schema<StoppingOptions>& StoppingOptionsSchema();
std::optional<std::string> Validate(const StoppingOptions& options);

// Why a run ended (what it means for the returned best point).
enum class Termination {
  kConverged,       // target_f reached: best_f <= target_f
  kMaxGenerations,  // budget of generations used up; best point usable
  kMaxEvaluations,  // evaluation budget used up; best point usable
  kMaxWallTime,     // time limit; best point usable
  kStagnation,      // no progress for stagnation_generations; best point usable
  kUserStop,        // the observer asked to stop; state can be resumed
  kLocalConverged,  // NLopt met its ftol/xtol criteria
  kFailure,         // invalid options or an exception; message says which; best point may be empty
};
std::string ToString(Termination t);
std::optional<Termination> TerminationFromString(const std::string& s);

// Statistics of one generation, after its batch was told.
struct GenerationRecord {
  int generation = 0;                   // 0 = initial population
  double best_f = 0.0;                  // best fitness seen so far in the run
  double mean_f = 0.0;                  // mean over the current population's finite values
  double std_f = 0.0;                   // population standard deviation of the same values
  // Mean distance of the population to its centroid, each coordinate divided
  // by its box width (0 = collapsed; about 0.29*sqrt(n) for uniform samples).
  double diversity = 0.0;
  std::uint64_t evaluations = 0;        // total so far
  std::uint64_t nonfinite_evaluations = 0;  // total NaN/inf fitness values seen so far
  double elapsed_s = 0.0;               // wall time since the run started (totals across resumes)
};

// What a population-based run has done so far: the counters and records a
// checkpoint holds besides the population itself (GaState and PsoState each
// keep one, and share the code that updates and serialises it).
struct RunProgress {
  int generation = -1;                   // last told generation; -1 before the initial population
  std::vector<double> best_x;            // best point seen (empty before the first evaluation)
  double best_f = 0.0;                   // its fitness
  std::uint64_t evaluations = 0;         // total, refinements and injections included
  std::uint64_t nonfinite = 0;           // NaN/inf fitness values seen
  std::vector<GenerationRecord> history; // one record per told generation
};

enum class Decision { kContinue, kStop };
// Called after every generation (including generation 0); kStop ends the run
// with kUserStop, leaving the state ready to serialise and resume.
using Observer = std::function<Decision(const GenerationRecord&)>;

struct Summary {
  Termination termination = Termination::kFailure;
  std::string message = "Run was not called";
  std::string method;                 // "ga", "pso", "nlopt:bobyqa", "ga+nlopt", ...
  std::uint64_t seed = 0;             // for replay
  std::vector<double> best_x;         // empty until something was evaluated
  double best_f = std::numeric_limits<double>::infinity();
  double initial_f = std::numeric_limits<double>::infinity();  // best of generation 0 (or start point)
  std::uint64_t evaluations = 0;
  std::uint64_t nonfinite_evaluations = 0;
  int generations = 0;                // last completed generation
  std::vector<GenerationRecord> history;
  double total_time_s = 0.0;
  // The end refinement's best point and its value under the refinement's
  // noise (+nlopt methods; empty when there was none): may differ from
  // best_x when it did not beat the stored best (NloptOptions::reevaluate_start).
  std::vector<double> refined_x;
  double refined_f = std::numeric_limits<double>::infinity();

  // True when best_x holds an evaluated point with finite fitness.
  bool IsSolutionUsable() const;
  // One line: method, termination, best_f, evaluations, time.
  std::string Brief() const;
  // Brief() plus the message and a table of the generation records.
  std::string Full() const;
};

// Capabilities, so a caller can reject a bad pairing before running it.
struct Specs {
  bool bounded_only = true;          // needs a finite box
  bool needs_gradient = false;
  bool deterministic = true;         // same seed/start => same result
  bool parallel_evaluation = true;   // evaluates batches larger than one
};

// "ga", "pso", "ga+nlopt", "pso+nlopt", "cmaes", "cmaes+nlopt", "nsga2" (the
// campaign TOML's optimizer.method; "nsga2" is multi-objective in a campaign
// with [fitness] objectives, nsga2.hpp).
enum class Method { kGa, kPso, kGaNlopt, kPsoNlopt, kCmaes, kCmaesNlopt, kNsga2 };
std::string ToString(Method m);
std::optional<Method> MethodFromString(const std::string& s);
// The global algorithm of a method: ToString(m) without "+nlopt" ("ga" for kGaNlopt).
std::string GlobalAlgorithm(Method m);
// Whether the method refines with NLopt (the "+nlopt" methods).
bool UsesNlopt(Method m);

}  // namespace flctune::opt
