// One entry point for the campaign's optimizer.method: "ga", "pso", "cmaes",
// "ga+nlopt", "pso+nlopt", "cmaes+nlopt" (global search, optionally with
// NLopt refinement).
//
// Model (method X+nlopt; B = stopping.max_evaluations, R = nlopt.max_evaluations):
//   global stage: Run X with stopping, its budget reduced to B - R when
//                 refine_at_end and B > 0 (the end refinement's share is reserved)
//     after every refine_every-th generation (0 = never):
//       r = Refine(problem, incumbent, nlopt)     -- within what remains of the budget
//       state.Inject(r.best_x, r.best_f, r.evaluations)   -- Lamarckian: the refined
//                                                            point replaces the worst
//   end stage (refine_at_end, unless the run failed or the observer stopped it,
//   so that a resumed run refines exactly once at its real end):
//       r = Refine(problem, incumbent, nlopt) with min(R, B - used) evaluations
// Every refinement is deterministic given its start point, so the whole
// method is replayable from (seed, state); periodic refinements happen in
// the driver between Tell() and the observer, so a checkpoint written by the
// observer already contains them.
//
// The driver is written once, on PopulationState (state.hpp); which global
// algorithm a method runs, its options and its state come from the registry
// (optimizers/src/registry.cpp): StartState() and InitialBatchSize() below.
#pragma once

#include <ostream>
#include <string>

#include "flctune/optimizers/cmaes.hpp"
#include "flctune/optimizers/ga.hpp"
#include "flctune/optimizers/nlopt_refine.hpp"
#include "flctune/optimizers/nsga2.hpp"
#include "flctune/optimizers/problem.hpp"
#include "flctune/optimizers/pso.hpp"
#include "flctune/optimizers/state.hpp"
#include "flctune/optimizers/types.hpp"

namespace flctune::base::toml_reader {
class Reader;  // base/toml_reader.hpp
}  // namespace flctune::base::toml_reader

namespace flctune::opt {

struct MemeticOptions {
  Method method = Method::kGa;  // default "ga"
  GaOptions ga;                 // used by kGa, kGaNlopt
  PsoOptions pso;               // used by kPso, kPsoNlopt
  CmaesOptions cmaes;           // used by kCmaes, kCmaesNlopt
  Nsga2Options nsga2;           // used by kNsga2
  NloptOptions nlopt;           // used by the +nlopt methods
  // Refine the incumbent after every K-th generation; 0 = only at the end. >= 0; default 0.
  int refine_every = 0;
  // Refine the final incumbent (+nlopt methods). Default true.
  bool refine_at_end = true;
  StoppingOptions stopping;
};
std::optional<std::string> Validate(const MemeticOptions& options);

// A fresh state of options.method's global algorithm (its options in
// `options`: ga, pso, ...); `initial` genomes take the first slots of the
// initial population. Throws std::invalid_argument on invalid options,
// bounds or initial genomes.
PopulationState StartState(const MemeticOptions& options, const Bounds& bounds, const Batch& initial = {});
// The size of the initial population (generation 0's batch) of
// options.method on a problem of `dimension` genes.
int InitialBatchSize(const MemeticOptions& options, std::size_t dimension);

// A campaign file's [optimizer.ga], [optimizer.pso], ... tables: one per
// registered algorithm, each read and written through its options' schema
// (GaOptionsSchema(), ...). `optimizer` is the reader of [optimizer]; an
// absent table keeps `options`' values; a broken rule is a ParseError at its
// key's line. The writer writes every algorithm's table but NSGA-II's, which
// only nsga2 runs write (resolved files of older runs keep their bytes).
void ReadAlgorithmTables(base::toml_reader::Reader& optimizer, MemeticOptions& options);
void WriteAlgorithmTables(std::ostream& out, const MemeticOptions& options);
// The reference docs of those tables (base::TableReference), with the
// defaults of `defaults`, in registration order.
std::string AlgorithmTablesReference(const MemeticOptions& defaults);
// Every registered algorithm's options get this seed.
void SetSeeds(MemeticOptions& options, std::uint64_t seed);

// Runs options.method from scratch. Never throws for bad options (kFailure Summary).
Summary Optimize(Problem& problem, const MemeticOptions& options, const Observer& observer = {});
// Continues a state (fresh from StartState() or read from a checkpoint) with
// the refinement schedule of `options`; options.method's algorithm must be
// the state's (else a kFailure Summary: "... cannot continue a GaState").
Summary Optimize(Problem& problem, PopulationState& state, const MemeticOptions& options,
                 const Observer& observer = {});

// One memetic step for a caller that drives generations itself (the campaign
// layer): refines state.best_x() with `options` (its evaluations go through
// `problem`, BatchKind::kRefinement, generation = state.generation()) and
// injects the result (Lamarckian), counting the evaluations in the state.
// Returns the refinement's Summary. Throws std::logic_error before generation 0.
Summary RefineIncumbent(Problem& problem, PopulationState& state, const NloptOptions& options);

// The same on a typed state (GaState, PsoState, ...), which is wrapped as a
// PopulationState for the call and holds the result afterwards.
template <class T, class = std::enable_if_t<!std::is_same_v<T, PopulationState>>>
Summary Optimize(Problem& problem, T& state, const MemeticOptions& options, const Observer& observer = {}) {
  return OnPopulationState(state, [&](PopulationState& s) { return Optimize(problem, s, options, observer); });
}
template <class T, class = std::enable_if_t<!std::is_same_v<T, PopulationState>>>
Summary RefineIncumbent(Problem& problem, T& state, const NloptOptions& options) {
  return OnPopulationState(state, [&](PopulationState& s) { return RefineIncumbent(problem, s, options); });
}

}  // namespace flctune::opt
