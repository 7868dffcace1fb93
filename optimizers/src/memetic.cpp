#include "flctune/optimizers/memetic.hpp"

#include "memetic_hooks.hpp"

namespace flctune::opt {

namespace {
template <class State>
Summary RefineAndInject(Problem& problem, State& state, const NloptOptions& options) {
  if (!state.started()) throw std::logic_error("RefineIncumbent before generation 0 was told");
  const Summary r = Refine(problem, state.best_x(), options, static_cast<std::uint64_t>(state.generation()),
                           state.best_f());
  if (r.IsSolutionUsable()) {
    state.Inject(r.best_x, r.best_f, r.evaluations);
  } else if (r.evaluations > 0) {
    state.Inject(state.best_x(), state.best_f(), r.evaluations);  // count the spent budget anyway
  }
  return r;
}

bool UsesNlopt(Method m) { return m == Method::kGaNlopt || m == Method::kPsoNlopt; }

template <class State>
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
  summary.message += "; end refinement " + r.method + ": " + ToString(r.termination) + " (" + r.message + "), " +
                     std::to_string(r.evaluations) + " evaluations";
  return summary;
}
}  // namespace

std::optional<std::string> Validate(const MemeticOptions& o) {
  if (auto e = Validate(o.stopping)) return e;
  if (o.refine_every < 0) return "MemeticOptions::refine_every = " + std::to_string(o.refine_every) + "; must be >= 0";
  if (o.method == Method::kGa || o.method == Method::kGaNlopt) {
    if (auto e = Validate(o.ga)) return e;
  } else {
    if (auto e = Validate(o.pso)) return e;
  }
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

Summary Optimize(Problem& problem, GaState& state, const MemeticOptions& options, const Observer& observer) {
  if (auto wrong = internal::CheckMethodFor(state, options.method)) return *wrong;
  return Memetic(problem, state, options, observer);
}

Summary Optimize(Problem& problem, PsoState& state, const MemeticOptions& options, const Observer& observer) {
  if (auto wrong = internal::CheckMethodFor(state, options.method)) return *wrong;
  return Memetic(problem, state, options, observer);
}

namespace internal {
namespace {
std::optional<Summary> MethodMismatch(bool fits, Method method, const char* state) {
  if (fits) return std::nullopt;
  Summary s;
  s.method = ToString(method);
  s.message = "MemeticOptions::method = " + ToString(method) + " cannot continue a " + state;
  return s;
}
}  // namespace
std::optional<Summary> CheckMethodFor(const GaState&, Method m) {
  return MethodMismatch(m == Method::kGa || m == Method::kGaNlopt, m, "GaState");
}
std::optional<Summary> CheckMethodFor(const PsoState&, Method m) {
  return MethodMismatch(m == Method::kPso || m == Method::kPsoNlopt, m, "PsoState");
}

// Like Optimize(problem, state, ...) without the method check (the island
// driver checked it): the memetic schedule plus the caller's hooks.
Summary OptimizeWithHooks(Problem& problem, GaState& state, const MemeticOptions& options, const Observer& observer,
                          const DriveHooks<GaState>& hooks) {
  return Memetic(problem, state, options, observer, hooks);
}
Summary OptimizeWithHooks(Problem& problem, PsoState& state, const MemeticOptions& options, const Observer& observer,
                          const DriveHooks<PsoState>& hooks) {
  return Memetic(problem, state, options, observer, hooks);
}
}  // namespace internal

Summary RefineIncumbent(Problem& problem, GaState& state, const NloptOptions& options) {
  return RefineAndInject(problem, state, options);
}
Summary RefineIncumbent(Problem& problem, PsoState& state, const NloptOptions& options) {
  return RefineAndInject(problem, state, options);
}

Summary Optimize(Problem& problem, const MemeticOptions& options, const Observer& observer) {
  if (auto error = Validate(options)) {
    Summary s;
    s.method = ToString(options.method);
    s.message = *error;
    return s;
  }
  if (options.method == Method::kGa || options.method == Method::kGaNlopt) {
    GaState state = GaState::Start(problem.bounds(), options.ga);
    return Optimize(problem, state, options, observer);
  }
  PsoState state = PsoState::Start(problem.bounds(), options.pso);
  return Optimize(problem, state, options, observer);
}

}  // namespace flctune::opt
