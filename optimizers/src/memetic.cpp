#include "flctune/optimizers/memetic.hpp"

#include "memetic_hooks.hpp"
#include "registry.hpp"

namespace flctune::opt {

namespace {
Summary RefineAndInject(Problem& problem, PopulationState& state, const NloptOptions& options) {
  if (!state.started()) throw std::logic_error("RefineIncumbent before generation 0 was told");
  const Summary r = Refine(problem, state.best_x(), options, static_cast<std::uint64_t>(state.generation()),
                           options.reevaluate_start ? std::nullopt : std::optional<double>(state.best_f()));
  if (r.IsSolutionUsable()) {
    state.Inject(r.best_x, r.best_f, r.evaluations);
  } else if (r.evaluations > 0) {
    state.Inject(state.best_x(), state.best_f(), r.evaluations);  // count the spent budget anyway
  }
  return r;
}

using State = PopulationState;

Summary Memetic(Problem& problem, State& state, const MemeticOptions& options, const Observer& observer,
                const internal::DriveHooks<State>& extra = {}) {
  if (auto error = Validate(options)) {
    Summary s;
    s.method = ToString(options.method);
    s.message = *error;
    return s;
  }
  const bool nlopt = UsesNlopt(options.method);
  const std::uint64_t budget = options.stopping.max_evaluations;
  const std::uint64_t reserve =
      nlopt && options.refine_at_end ? static_cast<std::uint64_t>(options.nlopt.max_evaluations) : 0;
  StoppingOptions global = options.stopping;
  if (budget > 0) global.max_evaluations = budget > reserve ? budget - reserve : 1;

  // Periodic refinement within what the global stage may still spend.
  auto refine_periodically = [&](State& s, Problem& p) {
    if (s.generation() == 0 || s.generation() % options.refine_every != 0) return;
    NloptOptions local = options.nlopt;
    if (global.max_evaluations > 0) {
      const std::uint64_t used = s.evaluations();
      if (used >= global.max_evaluations) return;
      local.max_evaluations = static_cast<int>(
          std::min<std::uint64_t>(static_cast<std::uint64_t>(local.max_evaluations), global.max_evaluations - used));
    }
    RefineAndInject(p, s, local);
  };
  internal::DriveHooks<State> hooks;
  hooks.agree = extra.agree;
  hooks.after_tell = [&](State& s, Problem& p) {
    if (nlopt && options.refine_every > 0) refine_periodically(s, p);
    if (extra.after_tell) extra.after_tell(s, p);  // e.g. migration, after this island's own refinement
  };
  Summary summary = internal::Drive<State>(problem, state, global, observer, ToString(options.method), hooks);
  if (!nlopt || !options.refine_at_end || summary.termination == Termination::kFailure ||
      summary.termination == Termination::kUserStop || !state.started()) {
    return summary;
  }
  NloptOptions local = options.nlopt;
  if (budget > 0) {
    if (state.evaluations() >= budget) return summary;
    local.max_evaluations = static_cast<int>(
        std::min<std::uint64_t>(static_cast<std::uint64_t>(local.max_evaluations), budget - state.evaluations()));
  }
  const Summary r = RefineAndInject(problem, state, local);
  summary.best_x = state.best_x();
  summary.best_f = state.best_f();
  summary.evaluations = state.evaluations();
  summary.nonfinite_evaluations = state.nonfinite_evaluations();
  summary.history = state.history();
  summary.total_time_s += r.total_time_s;
  if (r.IsSolutionUsable()) {
    summary.refined_x = r.best_x;
    summary.refined_f = r.best_f;
  }
  summary.message += "; end refinement " + r.method + ": " + ToString(r.termination) + " (" + r.message + "), " +
                     std::to_string(r.evaluations) + " evaluations";
  return summary;
}
}  // namespace

std::optional<std::string> Validate(const MemeticOptions& o) {
  if (auto e = Validate(o.stopping)) return e;
  if (o.refine_every < 0) return "MemeticOptions::refine_every = " + std::to_string(o.refine_every) + "; must be >= 0";
  if (auto e = internal::EntryFor(o.method).validate(o)) return e;
  if (UsesNlopt(o.method)) {
    if (auto e = Validate(o.nlopt)) return e;
    if (o.refine_at_end && o.stopping.max_evaluations > 0 &&
        o.stopping.max_evaluations <= static_cast<std::uint64_t>(o.nlopt.max_evaluations)) {
      return "MemeticOptions: stopping.max_evaluations = " + std::to_string(o.stopping.max_evaluations) +
             " must exceed nlopt.max_evaluations = " + std::to_string(o.nlopt.max_evaluations) +
             " (the end refinement's reserved share)";
    }
  }
  return std::nullopt;
}

Summary Optimize(Problem& problem, PopulationState& state, const MemeticOptions& options, const Observer& observer) {
  if (auto wrong = internal::CheckMethodFor(state, options.method)) return *wrong;
  return Memetic(problem, state, options, observer);
}

namespace internal {
std::optional<Summary> CheckMethodFor(const PopulationState& state, Method m) {
  const AlgorithmEntry& e = EntryFor(m);
  if (std::string(state.format()) == e.format) return std::nullopt;
  const AlgorithmEntry* has = EntryForFormat(state.format());
  Summary s;
  s.method = ToString(m);
  s.message = "MemeticOptions::method = " + ToString(m) + " cannot continue a " +
              (has ? std::string(has->state_name) : std::string(state.format()));
  return s;
}

// Like Optimize(problem, state, ...) without the method check (the island
// driver checked it): the memetic schedule plus the caller's hooks.
Summary OptimizeWithHooks(Problem& problem, PopulationState& state, const MemeticOptions& options,
                          const Observer& observer, const DriveHooks<PopulationState>& hooks) {
  return Memetic(problem, state, options, observer, hooks);
}
}  // namespace internal

Summary RefineIncumbent(Problem& problem, PopulationState& state, const NloptOptions& options) {
  return RefineAndInject(problem, state, options);
}

Summary Optimize(Problem& problem, const MemeticOptions& options, const Observer& observer) {
  if (auto error = Validate(options)) {
    Summary s;
    s.method = ToString(options.method);
    s.message = *error;
    return s;
  }
  PopulationState state = StartState(options, problem.bounds());
  return Optimize(problem, state, options, observer);
}

}  // namespace flctune::opt
