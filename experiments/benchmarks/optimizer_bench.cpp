// flctune-bench optimizers [--json] [--seeds N] [--dims 10,30] [--overhead-evals N]
//                          [--set ga.FIELD=VALUE | pso.FIELD=VALUE]...
//
// --set overrides one of OUR options for every function (how the defaults
// were chosen; see RESULTS.md), e.g. --set pso.ring_radius=2. Fields:
//   ga.population_size, ga.tournament_size, ga.crossover_rate, ga.sbx_eta,
//   ga.sbx_variable_rate, ga.mutation_rate, ga.mutation_eta, ga.elites,
//   ga.cull_fraction; pso.swarm_size, pso.ring_radius, pso.max_velocity_fraction,
//   pso.topology (gbest|ring), pso.variant (constriction|inertia), pso.chi, pso.c (c1 = c2).
//
// Quality at equal evaluation budgets: median (over seeds) best value of our
// GA vs pagmo::sga, our PSO vs pagmo::pso and our CMA-ES vs pagmo::cmaes, on
// the shifted test functions of test_functions.hpp in 10 and 30
// dimensions. Every method gets the same budget B = 1000 * n evaluations
// (population/swarm 40 for all but CMA-ES, which uses its default lambda):
// pagmo runs gen = B/40 - 1 generations (40 + gen * 40 evaluations, counted
// by pagmo's own fevals), our methods get max_evaluations = pagmo's fevals.
// CMA-ES: both lambda = 4 + floor(3 ln n); pagmo's cmaes (sigma0 0.5, bounds
// forced, no restarts) gets B / lambda - 1 generations and may stop earlier
// at its ftol/xtol 1e-6; ours (defaults: sigma0 0.3, IPOP) gets the same
// B = the sga's fevals.
// Both sides use their documented defaults, no per-function tuning.
//
// Overhead: the optimizer's own time per evaluation with a trivial fitness
// (x[0]), dimension 10, one thread, large budget; pagmo's measured the same way.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/algorithms/pso.hpp>
#include <pagmo/algorithms/sga.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>

#include "bench.hpp"
#include "flctune/optimizers/cmaes.hpp"
#include "flctune/optimizers/ga.hpp"
#include "flctune/optimizers/pso.hpp"
#include "flctune/optimizers/test_functions.hpp"

namespace flctune::bench {

namespace {
using opt::TestFunction;
using opt::TestFunctionKind;

struct PagmoProblem {
  TestFunction f;
  pagmo::vector_double fitness(const pagmo::vector_double& x) const { return {f.evaluate(x)}; }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const { return {f.box.lower, f.box.upper}; }
};

struct Trivial {
  std::size_t n = 10;
  opt::Bounds bounds() const { return {std::vector<double>(n, -1.0), std::vector<double>(n, 1.0)}; }
  double evaluate(const opt::Genome& x) const { return x[0]; }
  pagmo::vector_double fitness(const pagmo::vector_double& x) const { return {x[0]}; }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    return {std::vector<double>(n, -1.0), std::vector<double>(n, 1.0)};
  }
};

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

template <class Algo>
std::pair<double, std::uint64_t> RunPagmo(const TestFunction& f, Algo algo, unsigned pop_size, unsigned seed) {
  pagmo::problem prob{PagmoProblem{f}};
  pagmo::population pop{prob, pop_size, seed};
  pop = algo.evolve(pop);
  return {pop.champion_f()[0], pop.get_problem().get_fevals()};
}

std::vector<int> ParseDims(const std::string& s) {
  std::vector<int> dims;
  std::size_t start = 0;
  while (start < s.size()) {
    const std::size_t comma = s.find(',', start);
    dims.push_back(std::stoi(s.substr(start, comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return dims;
}

struct Seconds {
  double wall = 0.0;
  double cpu = 0.0;  // process CPU time: what the optimizer itself costs, unaffected
                     // by other jobs sharing the machine (one thread here)
};

double ProcessCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Applies "ga.FIELD=VALUE" / "pso.FIELD=VALUE"; returns an error message or "".
std::string ApplySetting(const std::string& setting, opt::GaOptions& ga, opt::PsoOptions& pso) {
  const auto eq = setting.find('=');
  if (eq == std::string::npos) return "expected FIELD=VALUE, got '" + setting + "'";
  const std::string key = setting.substr(0, eq), value = setting.substr(eq + 1);
  try {
    if (key == "ga.population_size") ga.population_size = std::stoi(value);
    else if (key == "ga.tournament_size") ga.tournament_size = std::stoi(value);
    else if (key == "ga.crossover_rate") ga.crossover_rate = std::stod(value);
    else if (key == "ga.sbx_eta") ga.sbx_eta = std::stod(value);
    else if (key == "ga.sbx_variable_rate") ga.sbx_variable_rate = std::stod(value);
    else if (key == "ga.mutation_rate") ga.mutation_rate = std::stod(value);
    else if (key == "ga.mutation_eta") ga.mutation_eta = std::stod(value);
    else if (key == "ga.elites") ga.elites = std::stoi(value);
    else if (key == "ga.cull_fraction") ga.cull_fraction = std::stod(value);
    else if (key == "pso.swarm_size") pso.swarm_size = std::stoi(value);
    else if (key == "pso.ring_radius") pso.ring_radius = std::stoi(value);
    else if (key == "pso.max_velocity_fraction") pso.max_velocity_fraction = std::stod(value);
    else if (key == "pso.chi") pso.chi = std::stod(value);
    else if (key == "pso.c") pso.c1 = pso.c2 = std::stod(value);
    else if (key == "pso.topology") {
      const auto t = opt::TopologyFromString(value);
      if (!t) return "pso.topology must be gbest or ring";
      pso.topology = *t;
    } else if (key == "pso.variant") {
      const auto v = opt::PsoVariantFromString(value);
      if (!v) return "pso.variant must be constriction or inertia";
      pso.variant = *v;
    } else {
      return "unknown field '" + key + "'";
    }
  } catch (const std::exception&) {
    return "bad value '" + value + "' for " + key;
  }
  return "";
}

template <class F>
Seconds SecondsOf(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = ProcessCpuSeconds();
  f();
  return {std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), ProcessCpuSeconds() - c0};
}
struct OptimizerArgs {
  bool json = false;
  int seeds = 11;
  std::vector<int> dims = {10, 30};
  std::uint64_t overhead_evals = 400000;
  opt::GaOptions ga_options;
  opt::PsoOptions pso_options;
  opt::CmaesOptions cmaes_options;
  std::vector<std::string> settings;
};

// False (with the message printed) for a bad command line.
bool ParseOptimizerArgs(const Args& args, OptimizerArgs* out) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= args.size()) throw std::invalid_argument(a + " needs a value");
      return args[++i];
    };
    try {
      if (a == "--json") {
        out->json = true;
      } else if (a == "--seeds") {
        out->seeds = std::stoi(next());
      } else if (a == "--dims") {
        out->dims = ParseDims(next());
      } else if (a == "--overhead-evals") {
        out->overhead_evals = std::stoull(next());
      } else if (a == "--set") {
        const std::string setting = next();
        const std::string error = ApplySetting(setting, out->ga_options, out->pso_options);
        if (!error.empty()) {
          std::cerr << "flctune-bench optimizers: --set " << setting << ": " << error << "\n";
          return false;
        }
        out->settings.push_back(setting);
      } else {
        std::cerr << "flctune-bench optimizers: unknown argument '" << a
                  << "'; usage: optimizers [--json] [--seeds N] [--dims 10,30] [--overhead-evals N] [--set ga.F=V|pso.F=V]...\n";
        return false;
      }
    } catch (const std::exception& e) {
      std::cerr << "flctune-bench optimizers: bad value for " << a << ": " << e.what() << "\n";
      return false;
    }
  }
  for (const auto& error : {opt::Validate(out->ga_options), opt::Validate(out->pso_options)}) {
    if (error) {
      std::cerr << "flctune-bench optimizers: " << *error << "\n";
      return false;
    }
  }
  if (out->seeds < 1 || out->dims.empty()) {
    std::cerr << "flctune-bench optimizers: --seeds must be >= 1 and --dims non-empty\n";
    return false;
  }
  return true;
}

// The medians over seeds of one test function in one dimension.
struct QualityRow {
  std::uint64_t budget = 0;
  double ga = 0, sga = 0, pso = 0, ppso = 0, cma = 0, ours_cma = 0;
};

// Our method with `options` (seeded with `seed`) on `f`, one thread, within
// `max_evaluations`: the best value found.
template <class Options>
double RunOurs(const TestFunction& f, Options options, unsigned seed, std::uint64_t max_evaluations) {
  opt::StoppingOptions stop;
  stop.max_generations = 1 << 30;
  stop.max_evaluations = max_evaluations;
  opt::Problem problem(f, f.name());
  problem.set_threads(1);
  options.seed = seed;
  return opt::Run(problem, options, stop).best_f;
}

QualityRow RunQualityRow(const TestFunction& f, int n, const OptimizerArgs& args) {
  const unsigned pop = 40;
  const unsigned gen = static_cast<unsigned>(1000 * n / pop - 1);
  std::vector<double> ga, sga, pso, ppso, cma, ours_cma;
  QualityRow row;
  for (int s = 0; s < args.seeds; ++s) {
    const unsigned seed = 1000u + static_cast<unsigned>(s);
    const auto [f_sga, ev_sga] = RunPagmo(f, pagmo::sga(gen, .90, 1., 0.02, 1., 2u, "exponential", "polynomial",
                                                        "tournament", seed),
                                          pop, seed);
    const auto [f_pso, ev_pso] = RunPagmo(f, pagmo::pso(gen, 0.7298, 2.05, 2.05, 0.5, 5u, 2u, 4u, false, seed),
                                          pop, seed);
    const unsigned lambda = 4u + static_cast<unsigned>(3.0 * std::log(static_cast<double>(n)));
    const unsigned cma_gen = static_cast<unsigned>(ev_sga / lambda - 1);
    const auto [f_cma, ev_cma] = RunPagmo(
        f, pagmo::cmaes(cma_gen, -1, -1, -1, -1, 0.5, 1e-6, 1e-6, false, true, seed), lambda, seed);
    (void)ev_cma;
    row.budget = ev_sga;
    ga.push_back(RunOurs(f, args.ga_options, seed, ev_sga));
    pso.push_back(RunOurs(f, args.pso_options, seed, ev_pso));
    ours_cma.push_back(RunOurs(f, args.cmaes_options, seed, ev_sga));
    sga.push_back(f_sga);
    ppso.push_back(f_pso);
    cma.push_back(f_cma);
  }
  row.ga = Median(ga);
  row.sga = Median(sga);
  row.pso = Median(pso);
  row.ppso = Median(ppso);
  row.cma = Median(cma);
  row.ours_cma = Median(ours_cma);
  return row;
}

// Verdict per pair: "better" when our median is lower by more than 1e-12
// relative, "worse" when higher, "tie" otherwise (both at 0, say).
int Verdict(double ours, double theirs) {
  const double tol = 1e-12 * std::max({1.0, std::fabs(ours), std::fabs(theirs)});
  return ours < theirs - tol ? 1 : ours > theirs + tol ? -1 : 0;
}

const char* VerdictWord(int v) { return v > 0 ? "better" : v < 0 ? "WORSE" : "tie"; }

struct Tally {
  int ga_wins = 0, ga_losses = 0, pso_wins = 0, pso_losses = 0, cma_wins = 0, cma_losses = 0, rows = 0;
};

// One row of the quality table (printed, or appended to out["rows"]).
void ReportQualityRow(const TestFunction& f, const QualityRow& r, bool json, Tally* t, nlohmann::json* out) {
  const int vg = Verdict(r.ga, r.sga), vp = Verdict(r.pso, r.ppso), vc = Verdict(r.ours_cma, r.cma);
  t->cma_wins += vc > 0;
  t->cma_losses += vc < 0;
  t->ga_wins += vg > 0;
  t->ga_losses += vg < 0;
  t->pso_wins += vp > 0;
  t->pso_losses += vp < 0;
  ++t->rows;
  if (json) {
    (*out)["rows"].push_back({{"function", f.name()}, {"budget", r.budget}, {"ga", r.ga}, {"pagmo_sga", r.sga},
                              {"pso", r.pso}, {"pagmo_pso", r.ppso}, {"cmaes", r.ours_cma}, {"pagmo_cmaes", r.cma},
                              {"ga_vs_sga", VerdictWord(vg)}, {"pso_vs_pso", VerdictWord(vp)},
                              {"cmaes_vs_cmaes", VerdictWord(vc)}});
  } else {
    std::printf("%-14s %7llu %12.4g %12.4g %12.4g %12.4g %12.4g %12.4g  GA %s, PSO %s, CMA-ES %s\n",
                f.name().c_str(), static_cast<unsigned long long>(r.budget), r.ga, r.sga, r.pso, r.ppso, r.ours_cma,
                r.cma, VerdictWord(vg), VerdictWord(vp), VerdictWord(vc));
  }
  std::fflush(stdout);
}

// Microseconds per evaluation: (wall, CPU).
using PerEval = std::pair<double, double>;

struct Overhead {
  PerEval ga, pso, sga, ppso;
  std::size_t dimension = 0;
};

// Overhead per evaluation with a trivial fitness (one thread).
Overhead MeasureOverhead(const OptimizerArgs& args) {
  Trivial trivial;
  const unsigned pop = 40;
  const unsigned gen = static_cast<unsigned>(args.overhead_evals / pop - 1);
  opt::StoppingOptions stop;
  stop.max_generations = 1 << 30;
  stop.max_evaluations = args.overhead_evals;
  opt::Problem p(trivial, "trivial");
  p.set_threads(1);
  opt::Summary sa, sb;
  const Seconds t_ga = SecondsOf([&] { sa = opt::Run(p, args.ga_options, stop); });
  opt::Problem q(trivial, "trivial");
  q.set_threads(1);
  const Seconds t_pso = SecondsOf([&] { sb = opt::Run(q, args.pso_options, stop); });
  std::uint64_t fe_sga = 0, fe_pso = 0;
  const Seconds t_sga = SecondsOf([&] {
    pagmo::population pp{pagmo::problem{trivial}, pop, 7u};
    pp = pagmo::sga(gen, .90, 1., 0.02, 1., 2u, "exponential", "polynomial", "tournament", 7u).evolve(pp);
    fe_sga = pp.get_problem().get_fevals();
  });
  const Seconds t_ppso = SecondsOf([&] {
    pagmo::population pp{pagmo::problem{trivial}, pop, 7u};
    pp = pagmo::pso(gen, 0.7298, 2.05, 2.05, 0.5, 5u, 2u, 4u, false, 7u).evolve(pp);
    fe_pso = pp.get_problem().get_fevals();
  });
  auto us = [](const Seconds& t, std::uint64_t evals) {
    return std::make_pair(1e6 * t.wall / static_cast<double>(evals), 1e6 * t.cpu / static_cast<double>(evals));
  };
  return {us(t_ga, sa.evaluations), us(t_pso, sb.evaluations), us(t_sga, fe_sga), us(t_ppso, fe_pso), trivial.n};
}

// `out` holds the rows already.
void PrintSummaryJson(const Tally& t, const Overhead& o, std::uint64_t overhead_evals, nlohmann::json out) {
  out["summary"] = {{"ga_better", t.ga_wins}, {"ga_worse", t.ga_losses}, {"pso_better", t.pso_wins},
                    {"pso_worse", t.pso_losses}, {"cmaes_better", t.cma_wins}, {"cmaes_worse", t.cma_losses},
                    {"cmaes_not_worse", t.rows - t.cma_losses}, {"rows", t.rows}};
  out["overhead_us_per_eval"] = {{"ga_cpu", o.ga.second},     {"ga_wall", o.ga.first},
                                 {"pagmo_sga_cpu", o.sga.second}, {"pagmo_sga_wall", o.sga.first},
                                 {"pso_cpu", o.pso.second},   {"pso_wall", o.pso.first},
                                 {"pagmo_pso_cpu", o.ppso.second}, {"pagmo_pso_wall", o.ppso.first},
                                 {"evaluations", overhead_evals}, {"dimension", o.dimension}};
  std::cout << out.dump(2) << "\n";
}

void PrintSummaryText(const Tally& t, const Overhead& o, std::uint64_t overhead_evals) {
  std::printf("\nGA vs pagmo::sga: better on %d of %d, worse on %d; PSO vs pagmo::pso: better on %d of %d, worse on %d\n",
              t.ga_wins, t.rows, t.ga_losses, t.pso_wins, t.rows, t.pso_losses);
  std::printf("CMA-ES vs pagmo::cmaes: better on %d of %d, worse on %d (target: no worse on >= 8 of 10: %s)\n",
              t.cma_wins, t.rows, t.cma_losses, t.rows - t.cma_losses >= 8 * t.rows / 10 ? "met" : "MISSED");
  std::printf("\nOptimizer overhead per evaluation (trivial fitness, n = %zu, 1 thread, %llu evaluations),\n"
              "CPU time (wall time in brackets; wall includes waiting for other jobs on a shared machine):\n",
              o.dimension, static_cast<unsigned long long>(overhead_evals));
  std::printf("  ours GA   %.3f us [%.3f]   pagmo sga %.3f us [%.3f]   CPU ratio ours/pagmo %.2f\n", o.ga.second,
              o.ga.first, o.sga.second, o.sga.first, o.ga.second / o.sga.second);
  std::printf("  ours PSO  %.3f us [%.3f]   pagmo pso %.3f us [%.3f]   CPU ratio ours/pagmo %.2f\n", o.pso.second,
              o.pso.first, o.ppso.second, o.ppso.first, o.pso.second / o.ppso.second);
  std::printf("  target <= 1 us (CPU): GA %s, PSO %s\n", o.ga.second <= 1.0 ? "met" : "MISSED",
              o.pso.second <= 1.0 ? "met" : "MISSED");
}

}  // namespace

int RunOptimizers(const Args& argv) {
  OptimizerArgs args;
  if (!ParseOptimizerArgs(argv, &args)) return 2;

  nlohmann::json out;
  out["suite"] = "optimizers";
  out["seeds"] = args.seeds;
  out["settings"] = args.settings;
  out["rows"] = nlohmann::json::array();
  if (!args.json) {
    std::printf("Median best f over %d seeds at equal evaluation budgets (1000*n evaluations; lower is better)\n",
                args.seeds);
    if (!args.settings.empty()) {
      std::printf("our options overridden:");
      for (const auto& setting : args.settings) std::printf(" %s", setting.c_str());
      std::printf("\n");
    }
    std::printf("%-14s %7s %12s %12s %12s %12s %12s %12s  %s\n", "function", "budget", "ours GA", "pagmo sga",
                "ours PSO", "pagmo pso", "ours CMA-ES", "pagmo cmaes", "verdict");
  }
  Tally tally;
  const TestFunctionKind kinds[] = {TestFunctionKind::kSphere, TestFunctionKind::kRosenbrock,
                                    TestFunctionKind::kRastrigin, TestFunctionKind::kAckley,
                                    TestFunctionKind::kGriewank};
  for (int n : args.dims) {
    for (TestFunctionKind kind : kinds) {
      const TestFunction f = TestFunction::Make(kind, static_cast<std::size_t>(n));
      ReportQualityRow(f, RunQualityRow(f, n, args), args.json, &tally, &out);
    }
  }

  const Overhead overhead = MeasureOverhead(args);
  if (args.json) PrintSummaryJson(tally, overhead, args.overhead_evals, std::move(out));
  else PrintSummaryText(tally, overhead, args.overhead_evals);
  return 0;
}

}  // namespace flctune::bench
