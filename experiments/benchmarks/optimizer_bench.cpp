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
}  // namespace

int RunOptimizers(const Args& args) {
  bool json = false;
  int seeds = 11;
  std::vector<int> dims = {10, 30};
  std::uint64_t overhead_evals = 400000;
  opt::GaOptions ga_options;
  opt::PsoOptions pso_options;
  opt::CmaesOptions cmaes_options;
  std::vector<std::string> settings;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= args.size()) throw std::invalid_argument(a + " needs a value");
      return args[++i];
    };
    try {
      if (a == "--json") {
        json = true;
      } else if (a == "--seeds") {
        seeds = std::stoi(next());
      } else if (a == "--dims") {
        dims = ParseDims(next());
      } else if (a == "--overhead-evals") {
        overhead_evals = std::stoull(next());
      } else if (a == "--set") {
        const std::string setting = next();
        const std::string error = ApplySetting(setting, ga_options, pso_options);
        if (!error.empty()) {
          std::cerr << "flctune-bench optimizers: --set " << setting << ": " << error << "\n";
          return 2;
        }
        settings.push_back(setting);
      } else {
        std::cerr << "flctune-bench optimizers: unknown argument '" << a
                  << "'; usage: optimizers [--json] [--seeds N] [--dims 10,30] [--overhead-evals N] [--set ga.F=V|pso.F=V]...\n";
        return 2;
      }
    } catch (const std::exception& e) {
      std::cerr << "flctune-bench optimizers: bad value for " << a << ": " << e.what() << "\n";
      return 2;
    }
  }
  for (const auto& error : {opt::Validate(ga_options), opt::Validate(pso_options)}) {
    if (error) {
      std::cerr << "flctune-bench optimizers: " << *error << "\n";
      return 2;
    }
  }
  if (seeds < 1 || dims.empty()) {
    std::cerr << "flctune-bench optimizers: --seeds must be >= 1 and --dims non-empty\n";
    return 2;
  }

  nlohmann::json out;
  out["suite"] = "optimizers";
  out["seeds"] = seeds;
  out["settings"] = settings;
  out["rows"] = nlohmann::json::array();
  if (!json) {
    std::printf("Median best f over %d seeds at equal evaluation budgets (1000*n evaluations; lower is better)\n", seeds);
    if (!settings.empty()) {
      std::printf("our options overridden:");
      for (const auto& setting : settings) std::printf(" %s", setting.c_str());
      std::printf("\n");
    }
    std::printf("%-14s %7s %12s %12s %12s %12s %12s %12s  %s\n", "function", "budget", "ours GA", "pagmo sga",
                "ours PSO", "pagmo pso", "ours CMA-ES", "pagmo cmaes", "verdict");
  }
  int ga_wins = 0, ga_losses = 0, pso_wins = 0, pso_losses = 0, cma_wins = 0, cma_losses = 0, rows = 0;
  const TestFunctionKind kinds[] = {TestFunctionKind::kSphere, TestFunctionKind::kRosenbrock,
                                    TestFunctionKind::kRastrigin, TestFunctionKind::kAckley,
                                    TestFunctionKind::kGriewank};
  for (int n : dims) {
    for (TestFunctionKind kind : kinds) {
      const TestFunction f = TestFunction::Make(kind, static_cast<std::size_t>(n));
      const unsigned pop = 40;
      const unsigned gen = static_cast<unsigned>(1000 * n / pop - 1);
      std::vector<double> ga, sga, pso, ppso, cma, ours_cma;
      std::uint64_t budget = 0;
      for (int s = 0; s < seeds; ++s) {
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
        budget = ev_sga;
        opt::StoppingOptions stop;
        stop.max_generations = 1 << 30;
        stop.max_evaluations = ev_sga;
        opt::Problem p1(f, f.name());
        p1.set_threads(1);
        opt::GaOptions go = ga_options;
        go.seed = seed;
        const opt::Summary a = opt::Run(p1, go, stop);
        opt::Problem p2(f, f.name());
        p2.set_threads(1);
        opt::PsoOptions po = pso_options;
        po.seed = seed;
        stop.max_evaluations = ev_pso;
        const opt::Summary b = opt::Run(p2, po, stop);
        opt::Problem p3(f, f.name());
        p3.set_threads(1);
        opt::CmaesOptions co = cmaes_options;
        co.seed = seed;
        stop.max_evaluations = ev_sga;
        const opt::Summary c = opt::Run(p3, co, stop);
        ours_cma.push_back(c.best_f);
        ga.push_back(a.best_f);
        sga.push_back(f_sga);
        pso.push_back(b.best_f);
        ppso.push_back(f_pso);
        cma.push_back(f_cma);
      }
      const double m_ga = Median(ga), m_sga = Median(sga), m_pso = Median(pso), m_ppso = Median(ppso),
                   m_cma = Median(cma), m_ours_cma = Median(ours_cma);
      // Verdict per pair: "better" when our median is lower by more than 1e-12
      // relative, "worse" when higher, "tie" otherwise (both at 0, say).
      auto verdict = [](double ours, double theirs) {
        const double tol = 1e-12 * std::max({1.0, std::fabs(ours), std::fabs(theirs)});
        return ours < theirs - tol ? 1 : ours > theirs + tol ? -1 : 0;
      };
      const int vg = verdict(m_ga, m_sga), vp = verdict(m_pso, m_ppso), vc = verdict(m_ours_cma, m_cma);
      cma_wins += vc > 0;
      cma_losses += vc < 0;
      ga_wins += vg > 0;
      ga_losses += vg < 0;
      pso_wins += vp > 0;
      pso_losses += vp < 0;
      ++rows;
      auto word = [](int v) { return v > 0 ? "better" : v < 0 ? "WORSE" : "tie"; };
      if (json) {
        out["rows"].push_back({{"function", f.name()}, {"budget", budget}, {"ga", m_ga}, {"pagmo_sga", m_sga},
                               {"pso", m_pso}, {"pagmo_pso", m_ppso}, {"cmaes", m_ours_cma}, {"pagmo_cmaes", m_cma},
                               {"ga_vs_sga", word(vg)}, {"pso_vs_pso", word(vp)}, {"cmaes_vs_cmaes", word(vc)}});
      } else {
        std::printf("%-14s %7llu %12.4g %12.4g %12.4g %12.4g %12.4g %12.4g  GA %s, PSO %s, CMA-ES %s\n",
                    f.name().c_str(), static_cast<unsigned long long>(budget), m_ga, m_sga, m_pso, m_ppso, m_ours_cma,
                    m_cma, word(vg), word(vp), word(vc));
      }
      std::fflush(stdout);
    }
  }

  // Overhead per evaluation with a trivial fitness (one thread).
  Trivial trivial;
  const unsigned pop = 40;
  const unsigned gen = static_cast<unsigned>(overhead_evals / pop - 1);
  opt::StoppingOptions stop;
  stop.max_generations = 1 << 30;
  stop.max_evaluations = overhead_evals;
  opt::Problem p(trivial, "trivial");
  p.set_threads(1);
  opt::Summary sa, sb;
  const Seconds t_ga = SecondsOf([&] { sa = opt::Run(p, ga_options, stop); });
  opt::Problem q(trivial, "trivial");
  q.set_threads(1);
  const Seconds t_pso = SecondsOf([&] { sb = opt::Run(q, pso_options, stop); });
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
  const auto u_ga = us(t_ga, sa.evaluations), u_pso = us(t_pso, sb.evaluations), u_sga = us(t_sga, fe_sga),
             u_ppso = us(t_ppso, fe_pso);
  if (json) {
    out["summary"] = {{"ga_better", ga_wins}, {"ga_worse", ga_losses}, {"pso_better", pso_wins},
                      {"pso_worse", pso_losses}, {"cmaes_better", cma_wins}, {"cmaes_worse", cma_losses},
                      {"cmaes_not_worse", rows - cma_losses}, {"rows", rows}};
    out["overhead_us_per_eval"] = {{"ga_cpu", u_ga.second},     {"ga_wall", u_ga.first},
                                   {"pagmo_sga_cpu", u_sga.second}, {"pagmo_sga_wall", u_sga.first},
                                   {"pso_cpu", u_pso.second},   {"pso_wall", u_pso.first},
                                   {"pagmo_pso_cpu", u_ppso.second}, {"pagmo_pso_wall", u_ppso.first},
                                   {"evaluations", overhead_evals}, {"dimension", trivial.n}};
    std::cout << out.dump(2) << "\n";
  } else {
    std::printf("\nGA vs pagmo::sga: better on %d of %d, worse on %d; PSO vs pagmo::pso: better on %d of %d, worse on %d\n",
                ga_wins, rows, ga_losses, pso_wins, rows, pso_losses);
    std::printf("CMA-ES vs pagmo::cmaes: better on %d of %d, worse on %d (target: no worse on >= 8 of 10: %s)\n",
                cma_wins, rows, cma_losses, rows - cma_losses >= 8 * rows / 10 ? "met" : "MISSED");
    std::printf("\nOptimizer overhead per evaluation (trivial fitness, n = %zu, 1 thread, %llu evaluations),\n"
                "CPU time (wall time in brackets; wall includes waiting for other jobs on a shared machine):\n",
                trivial.n, static_cast<unsigned long long>(overhead_evals));
    std::printf("  ours GA   %.3f us [%.3f]   pagmo sga %.3f us [%.3f]   CPU ratio ours/pagmo %.2f\n", u_ga.second,
                u_ga.first, u_sga.second, u_sga.first, u_ga.second / u_sga.second);
    std::printf("  ours PSO  %.3f us [%.3f]   pagmo pso %.3f us [%.3f]   CPU ratio ours/pagmo %.2f\n", u_pso.second,
                u_pso.first, u_ppso.second, u_ppso.first, u_pso.second / u_ppso.second);
    std::printf("  target <= 1 us (CPU): GA %s, PSO %s\n", u_ga.second <= 1.0 ? "met" : "MISSED",
                u_pso.second <= 1.0 ? "met" : "MISSED");
  }
  return 0;
}

}  // namespace flctune::bench
