// Local refinement with NLopt (derivative-free, bound constrained).
//
// Model:
//   x0 = clamp(start, bounds)
//   NLopt algorithm (LN_BOBYQA by default) minimises f over the box from x0,
//   initial step = initial_step_fraction * box width per variable,
//   until max_evaluations, ftol_rel, xtol_rel or max_wall_time_s.
//   Every evaluation goes through Problem::Evaluate as a batch of ONE genome
//   (BatchContext{generation, kRefinement, {evaluation number}}): NLopt's
//   algorithms here are sequential, each point depends on the previous ones,
//   so a refinement cannot be parallelised over points; a problem that is
//   itself parallel (genome x scenarios episodes) still uses every core.
//   The best point ever evaluated is kept by this wrapper, so whatever NLopt
//   does (roundoff_limited, forced_stop, invalid_argument, a failure code or
//   an exception from the problem) the Summary holds the best point seen.
//   A non-finite fitness is shown to NLopt as a large finite penalty
//   (1e30, or the worst finite value seen + |worst| + 1) so BOBYQA's quadratic
//   models stay finite; the Summary counts it as non-finite.
//   Deterministic: same start, same options => same points, same result.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "flctune/optimizers/problem.hpp"
#include "flctune/optimizers/types.hpp"

namespace flctune::opt {

// "bobyqa", "sbplx", "neldermead", "cobyla" (NLopt LN_BOBYQA, LN_SBPLX, LN_NELDERMEAD, LN_COBYLA).
enum class LocalAlgorithm { kBobyqa, kSbplx, kNelderMead, kCobyla };
std::string ToString(LocalAlgorithm a);
std::optional<LocalAlgorithm> LocalAlgorithmFromString(const std::string& s);

struct NloptOptions {
  // BOBYQA builds quadratic models: fewest evaluations on smooth costs.
  // SBPLX/Nelder-Mead tolerate noise and kinks better. Default kBobyqa.
  LocalAlgorithm algorithm = LocalAlgorithm::kBobyqa;
  // Evaluation budget of one refinement. >= 1; default 200.
  int max_evaluations = 200;
  // Stop when one step changes f by less than ftol_rel * |f|; 0 = off. >= 0; default 1e-10.
  double ftol_rel = 1e-10;
  // Stop when one step changes x by less than xtol_rel * |x|; 0 = off. >= 0; default 1e-8.
  double xtol_rel = 1e-8;
  // Initial step per variable as a fraction of its box width. (0, 1]; default 0.05
  // (a refinement is local: it starts from an incumbent of a global search).
  double initial_step_fraction = 0.05;
  // Wall time of one refinement in seconds; 0 = unlimited. >= 0; default 0.
  double max_wall_time_s = 0.0;
  // Memetic refinements (memetic.hpp): measure the start point again under
  // the refinement's own batch context (one evaluation more) instead of
  // starting from the incumbent's stored fitness. On a noisy objective the
  // stored value was drawn under another noise and selected as the luckiest
  // of many, so no refined point beats it; re-measured, the refinement
  // compares like with like, and the end refinement's point is reported as
  // Summary::refined_x for the caller to validate (the campaign does).
  // Default false (a deterministic objective gains nothing from it).
  bool reevaluate_start = false;
};
// The keys of a campaign's [optimizer.nlopt]: every field above, with
// their rules (base/schema.hpp). Validate() is this table's check.
const base::Schema<NloptOptions>& NloptOptionsSchema();
std::optional<std::string> Validate(const NloptOptions& options);
Specs NloptSpecs();  // deterministic, sequential (parallel_evaluation = false)

// Refines from `start` (clamped into the box; must have the problem's
// dimension). `generation` is copied into each BatchContext. Never throws:
// invalid options or a start of the wrong length give kFailure; otherwise the
// Summary's best point is the best evaluated (termination kLocalConverged,
// kMaxEvaluations, kMaxWallTime, or kFailure with NLopt's reason and the
// best point still usable). `start_f`, when known, avoids re-evaluating start.
Summary Refine(Problem& problem, const Genome& start, const NloptOptions& options, std::uint64_t generation = 0,
               std::optional<double> start_f = std::nullopt);

}  // namespace flctune::opt
