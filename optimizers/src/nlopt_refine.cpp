#include "flctune/optimizers/nlopt_refine.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <nlopt.hpp>

#include "flctune/base/schema.hpp"
#include "common.hpp"

namespace flctune::opt {

namespace {
constexpr const char* kNames[] = {"bobyqa", "sbplx", "neldermead", "cobyla"};

nlopt::algorithm ToNlopt(LocalAlgorithm a) {
  switch (a) {
    case LocalAlgorithm::kBobyqa: return nlopt::LN_BOBYQA;
    case LocalAlgorithm::kSbplx: return nlopt::LN_SBPLX;
    case LocalAlgorithm::kNelderMead: return nlopt::LN_NELDERMEAD;
    case LocalAlgorithm::kCobyla: return nlopt::LN_COBYLA;
  }
  return nlopt::LN_BOBYQA;
}

struct Objective {
  Problem* problem = nullptr;
  std::uint64_t generation = 0;
  std::uint64_t evaluations = 0;
  std::uint64_t nonfinite = 0;
  Genome best_x;
  double best_f = std::numeric_limits<double>::infinity();
  double worst_finite = -std::numeric_limits<double>::infinity();
  std::exception_ptr error;
  Batch one{Genome{}};
  BatchContext context;

  double operator()(const std::vector<double>& x) {
    one[0] = x;
    context.generation = generation;
    context.kind = BatchKind::kRefinement;
    context.index.assign(1, evaluations);
    double f;
    try {
      f = problem->Evaluate(one, context)[0];
    } catch (...) {
      error = std::current_exception();
      throw nlopt::forced_stop();
    }
    ++evaluations;
    if (f < best_f || best_x.empty()) {
      best_f = f;
      best_x = x;
    }
    if (std::isfinite(f)) {
      worst_finite = std::max(worst_finite, f);
      return f;
    }
    ++nonfinite;
    return std::isfinite(worst_finite) ? worst_finite + std::fabs(worst_finite) + 1.0 : 1e30;
  }
};
}  // namespace

std::string ToString(LocalAlgorithm a) { return kNames[static_cast<int>(a)]; }
std::optional<LocalAlgorithm> LocalAlgorithmFromString(const std::string& s) {
  for (int i = 0; i < 4; ++i) {
    if (s == kNames[i]) return static_cast<LocalAlgorithm>(i);
  }
  return std::nullopt;
}

const base::Schema<NloptOptions>& NloptOptionsSchema() {
  using O = NloptOptions;
  using namespace base;
  static const Schema<O> s{
      "optimizer.nlopt",
      "NloptOptions",
      {Choice<O, LocalAlgorithm>("algorithm", &O::algorithm,
                                 {{ToString(LocalAlgorithm::kBobyqa), LocalAlgorithm::kBobyqa},
                                  {ToString(LocalAlgorithm::kSbplx), LocalAlgorithm::kSbplx},
                                  {ToString(LocalAlgorithm::kNelderMead), LocalAlgorithm::kNelderMead},
                                  {ToString(LocalAlgorithm::kCobyla), LocalAlgorithm::kCobyla}},
                                 "NLopt's derivative-free local algorithm"),
       Integer<O>("max_evaluations", &O::max_evaluations, AtLeast(1), "evaluations of one refinement at most"),
       Number<O>("ftol_rel", &O::ftol_rel, "", AtLeast(0).Finite(), "stop when f changes by less (relative)"),
       Number<O>("xtol_rel", &O::xtol_rel, "", AtLeast(0).Finite(), "stop when x changes by less (relative)"),
       Number<O>("initial_step_fraction", &O::initial_step_fraction, "", Above(0).AtMost(1),
                 "first step as a fraction of each box width"),
       Number<O>("max_wall_time_s", &O::max_wall_time_s, "s", AtLeast(0).Finite().Note("0 = off"),
                 "wall time of one refinement at most"),
       // Added after campaigns were fingerprinted: written only when set.
       Flag<O>("reevaluate_start", &O::reevaluate_start, "re-measure the start point on the refinement's scenarios")
           .WrittenWhen([](const O& o) { return o.reevaluate_start; })},
      {}};
  return s;
}

std::optional<std::string> Validate(const NloptOptions& o) { return NloptOptionsSchema().Validate(o); }

Specs NloptSpecs() { return Specs{true, false, true, false}; }

Summary Refine(Problem& problem, const Genome& start, const NloptOptions& options, std::uint64_t generation,
               std::optional<double> start_f) {
  Summary summary;
  summary.method = "nlopt:" + ToString(options.algorithm);
  const auto t0 = std::chrono::steady_clock::now();
  if (auto error = Validate(options)) {
    summary.message = *error;
    return summary;
  }
  const Bounds& b = problem.bounds();
  const std::size_t n = b.dimension();
  if (start.size() != n) {
    summary.message = "start has " + std::to_string(start.size()) + " values; the dimension is " + std::to_string(n);
    return summary;
  }
  Genome x(n);
  std::vector<double> step(n);
  for (std::size_t d = 0; d < n; ++d) {
    x[d] = std::clamp(std::isnan(start[d]) ? b.lower[d] : start[d], b.lower[d], b.upper[d]);
    const double w = b.upper[d] - b.lower[d];
    step[d] = w > 0 ? options.initial_step_fraction * w : 1.0;  // pinned variables are eliminated by NLopt
  }
  Objective objective;
  objective.problem = &problem;
  objective.generation = generation;
  if (start_f && start.size() == n && b.Contains(start)) {
    objective.best_x = x;
    objective.best_f = std::isfinite(*start_f) ? *start_f : std::numeric_limits<double>::infinity();
  }
  summary.initial_f = objective.best_f;
  const std::uint64_t nonfinite_before = problem.nonfinite_evaluations();

  nlopt::result result = nlopt::FAILURE;
  std::string reason;
  try {
    nlopt::opt opt(ToNlopt(options.algorithm), static_cast<unsigned>(n));
    opt.set_lower_bounds(b.lower);
    opt.set_upper_bounds(b.upper);
    opt.set_maxeval(options.max_evaluations);
    opt.set_ftol_rel(options.ftol_rel);
    opt.set_xtol_rel(options.xtol_rel);
    if (options.max_wall_time_s > 0) opt.set_maxtime(options.max_wall_time_s);
    opt.set_initial_step(step);
    opt.set_min_objective(
        [](unsigned, const double* xx, double*, void* data) {
          auto* o = static_cast<Objective*>(data);
          return (*o)(std::vector<double>(xx, xx + o->problem->dimension()));
        },
        &objective);
    double f = 0.0;
    result = opt.optimize(x, f);
  } catch (const nlopt::roundoff_limited&) {
    result = nlopt::ROUNDOFF_LIMITED;
    reason = "NLopt stopped: roundoff limited (best point kept)";
  } catch (const nlopt::forced_stop&) {
    result = nlopt::FORCED_STOP;
    reason = "NLopt forced stop";
  } catch (const std::exception& e) {
    result = nlopt::FAILURE;
    reason = std::string("NLopt failed: ") + e.what();
  }
  if (objective.error) {
    try {
      std::rethrow_exception(objective.error);
    } catch (const std::exception& e) {
      reason = std::string("exception from the problem: ") + e.what();
    } catch (...) {
      reason = "unknown exception from the problem";
    }
    result = nlopt::FAILURE;
  }
  switch (result) {
    case nlopt::SUCCESS:
    case nlopt::STOPVAL_REACHED:
    case nlopt::FTOL_REACHED:
    case nlopt::XTOL_REACHED:
      summary.termination = Termination::kLocalConverged;
      summary.message = "NLopt converged (result code " + std::to_string(static_cast<int>(result)) + ")";
      break;
    case nlopt::MAXEVAL_REACHED:
      summary.termination = Termination::kMaxEvaluations;
      summary.message = "reached max_evaluations = " + std::to_string(options.max_evaluations);
      break;
    case nlopt::MAXTIME_REACHED:
      summary.termination = Termination::kMaxWallTime;
      summary.message = "reached max_wall_time_s";
      break;
    case nlopt::ROUNDOFF_LIMITED:
      // Roundoff means "cannot make more progress": as good as converged.
      summary.termination = Termination::kLocalConverged;
      summary.message = reason;
      break;
    default:
      summary.termination = Termination::kFailure;
      summary.message = reason.empty() ? "NLopt result code " + std::to_string(static_cast<int>(result)) : reason;
      break;
  }
  summary.best_x = objective.best_x;
  summary.best_f = objective.best_f;
  summary.evaluations = objective.evaluations;
  summary.nonfinite_evaluations = problem.nonfinite_evaluations() - nonfinite_before;
  summary.total_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return summary;
}

}  // namespace flctune::opt
