// flctune-bench multiobjective [--json] [--seeds N] [--generations G] [--set nsga2.FIELD=VALUE]...
//
// Our NSGA-II (optimizers/nsga2.hpp) against pagmo::nsga2 on ZDT1, ZDT2,
// ZDT3 (30 variables) and DTLZ2 (3 objectives, 12 variables), by the
// hypervolume of the final population (pagmo::hypervolume, reference point
// 1.1 in every objective; points not dominating it are dropped).
// Equal budgets: both populations 100, G generations (default 250), so both
// spend 100 + 100 G evaluations (pagmo's fevals checked). Each side runs its
// own defaults (pagmo: cr 0.95, eta_c 10, m 0.01, eta_m 50; ours: the
// documented Nsga2Options); --set overrides one of ours (crossover_rate,
// sbx_eta, sbx_variable_rate, mutation_rate, mutation_eta).
// Median over seeds 1..N (default 11). Target: ours / pagmo >= 0.99 on each.
// Our problem definitions are checked against pagmo's on random points first.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/problems/dtlz.hpp>
#include <pagmo/problems/zdt.hpp>
#include <pagmo/utils/hypervolume.hpp>

#include "bench.hpp"
#include "flctune/base/random.hpp"
#include "flctune/optimizers/multiobjective_functions.hpp"
#include "flctune/optimizers/nsga2.hpp"

namespace flctune::bench {
namespace {

using opt::MultiObjectiveFunctionDef;
using opt::MultiObjectiveKind;

pagmo::problem PagmoProblemOf(const MultiObjectiveFunctionDef& def) {
  switch (def.kind) {
    case MultiObjectiveKind::kZdt1: return pagmo::problem{pagmo::zdt(1u, 30u)};
    case MultiObjectiveKind::kZdt2: return pagmo::problem{pagmo::zdt(2u, 30u)};
    case MultiObjectiveKind::kZdt3: return pagmo::problem{pagmo::zdt(3u, 30u)};
    default: return pagmo::problem{pagmo::dtlz(2u, def.dimension, 3u)};
  }
}

double Hypervolume(const std::vector<std::vector<double>>& points, int objectives) {
  std::vector<pagmo::vector_double> kept;
  for (const auto& p : points) {
    bool inside = true;
    for (double v : p) inside = inside && std::isfinite(v) && v < 1.1;
    if (inside) kept.push_back(p);
  }
  if (kept.empty()) return 0.0;
  return pagmo::hypervolume(kept, true).compute(pagmo::vector_double(static_cast<std::size_t>(objectives), 1.1));
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Largest relative difference between our objectives and pagmo's on 100 random points.
double DefinitionMismatch(const MultiObjectiveFunctionDef& def, const pagmo::problem& prob) {
  double worst = 0.0;
  for (std::uint64_t i = 0; i < 100; ++i) {
    Stream s({5, Purpose::kGeneric, static_cast<std::uint64_t>(def.kind), i, 0});
    opt::Genome x(def.dimension);
    for (double& v : x) v = s.Uniform();
    const std::vector<double> ours = def.evaluate(x);
    const pagmo::vector_double theirs = prob.fitness(x);
    for (std::size_t j = 0; j < ours.size(); ++j) {
      worst = std::max(worst, std::fabs(ours[j] - theirs[j]) / std::max(1.0, std::fabs(theirs[j])));
    }
  }
  return worst;
}

struct Run {
  double hypervolume = 0.0;
  unsigned long long evaluations = 0;
};

Run RunOurs(const MultiObjectiveFunctionDef& def, opt::Nsga2Options o, unsigned generations, std::uint64_t seed) {
  o.objectives = def.objectives;
  o.population_size = 100;
  o.seed = seed;
  opt::Nsga2State state = opt::Nsga2State::Start(def.box, o);
  opt::StoppingOptions stop;
  stop.max_generations = static_cast<int>(generations);
  const opt::Summary s = opt::RunNsga2(
      [&](const opt::Batch& batch, const opt::BatchContext&) {
        opt::MultiObjectiveResult r;
        for (const opt::Genome& x : batch) {
          for (double v : def.evaluate(x)) r.objectives.push_back(v);
        }
        return r;
      },
      state, stop);
  return {Hypervolume(state.objectives(), def.objectives), s.evaluations};
}

Run RunPagmo(const MultiObjectiveFunctionDef& def, unsigned generations, std::uint64_t seed) {
  pagmo::population pop{PagmoProblemOf(def), 100u, static_cast<unsigned>(seed)};
  pop = pagmo::nsga2(generations, 0.95, 10., 0.01, 50., static_cast<unsigned>(seed)).evolve(pop);
  std::vector<std::vector<double>> f(pop.get_f().begin(), pop.get_f().end());
  return {Hypervolume(f, def.objectives), pop.get_problem().get_fevals()};
}

bool ApplySetting(const std::string& setting, opt::Nsga2Options& o) {
  const auto eq = setting.find('=');
  if (setting.rfind("nsga2.", 0) != 0 || eq == std::string::npos) return false;
  const std::string field = setting.substr(6, eq - 6);
  double value = 0.0;
  try {
    value = std::stod(setting.substr(eq + 1));
  } catch (const std::exception&) {
    return false;
  }
  if (field == "crossover_rate") o.crossover_rate = value;
  else if (field == "sbx_eta") o.sbx_eta = value;
  else if (field == "sbx_variable_rate") o.sbx_variable_rate = value;
  else if (field == "mutation_rate") o.mutation_rate = value;
  else if (field == "mutation_eta") o.mutation_eta = value;
  else return false;
  return true;
}

}  // namespace

int RunMultiobjective(const Args& args) {
  bool json = false;
  int seeds = 11;
  unsigned generations = 250;
  opt::Nsga2Options options;
  std::vector<std::string> settings;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--json") {
      json = true;
    } else if (a == "--seeds" && i + 1 < args.size()) {
      seeds = std::stoi(args[++i]);
    } else if (a == "--generations" && i + 1 < args.size()) {
      generations = static_cast<unsigned>(std::stoul(args[++i]));
    } else if (a == "--set" && i + 1 < args.size() && ApplySetting(args[i + 1], options)) {
      settings.push_back(args[++i]);
    } else {
      std::cerr << "flctune-bench multiobjective: unknown or incomplete argument '" << a
                << "' (--json, --seeds N, --generations G, --set nsga2.FIELD=VALUE)\n";
      return 2;
    }
  }
  if (auto error = opt::Validate(options)) {
    std::cerr << "flctune-bench multiobjective: " << *error << "\n";
    return 2;
  }
  if (seeds < 1 || generations < 1) {
    std::cerr << "flctune-bench multiobjective: --seeds and --generations must be >= 1\n";
    return 2;
  }
  nlohmann::json out;
  out["suite"] = "multiobjective";
  out["seeds"] = seeds;
  out["generations"] = generations;
  out["settings"] = settings;
  out["rows"] = nlohmann::json::array();
  if (!json) {
    std::printf("Median hypervolume over %d seeds (population 100, %u generations, reference 1.1; higher is better)\n",
                seeds, generations);
    std::printf("%-8s %8s %12s %12s %12s %10s %9s  %s\n", "problem", "evals", "ours", "pagmo", "ours/pagmo",
                "ours min", "pagmo min", "verdict");
  }
  int met = 0;
  for (MultiObjectiveKind kind :
       {MultiObjectiveKind::kZdt1, MultiObjectiveKind::kZdt2, MultiObjectiveKind::kZdt3, MultiObjectiveKind::kDtlz2}) {
    const MultiObjectiveFunctionDef def = MultiObjectiveFunctionDef::Make(kind);
    const double mismatch = DefinitionMismatch(def, PagmoProblemOf(def));
    if (mismatch > 1e-12) {
      std::cerr << "flctune-bench multiobjective: our " << opt::ToString(kind) << " differs from pagmo's by "
                << mismatch << "\n";
      return 1;
    }
    std::vector<double> ours, theirs;
    unsigned long long our_evals = 0, their_evals = 0;
    for (int seed = 1; seed <= seeds; ++seed) {
      const Run a = RunOurs(def, options, generations, static_cast<std::uint64_t>(seed));
      const Run b = RunPagmo(def, generations, static_cast<std::uint64_t>(seed));
      ours.push_back(a.hypervolume);
      theirs.push_back(b.hypervolume);
      our_evals = a.evaluations;
      their_evals = b.evaluations;
    }
    const double m_ours = Median(ours), m_theirs = Median(theirs);
    const double ratio = m_ours / m_theirs;
    const bool ok = ratio >= 0.99;
    met += ok;
    const double min_ours = *std::min_element(ours.begin(), ours.end());
    const double min_theirs = *std::min_element(theirs.begin(), theirs.end());
    out["rows"].push_back({{"problem", opt::ToString(kind)}, {"evaluations_ours", our_evals},
                           {"evaluations_pagmo", their_evals}, {"hypervolume_ours", ours},
                           {"hypervolume_pagmo", theirs}, {"median_ours", m_ours}, {"median_pagmo", m_theirs},
                           {"ours_over_pagmo", ratio}, {"within_1_percent_or_better", ok}});
    if (!json) {
      std::printf("%-8s %8llu %12.6f %12.6f %12.5f %10.6f %9.6f  %s\n", opt::ToString(kind).c_str(), our_evals, m_ours,
                  m_theirs, ratio, min_ours, min_theirs, ok ? "met" : "MISSED");
    }
    if (our_evals != their_evals) {
      std::cerr << "flctune-bench multiobjective: budgets differ (" << our_evals << " vs " << their_evals << ")\n";
      return 1;
    }
  }
  out["met"] = met;
  if (json) {
    std::cout << out.dump(2) << "\n";
  } else {
    std::printf("\nours within 1%% of pagmo's nsga2 or better on %d of 4 problems\n", met);
  }
  return 0;
}

}  // namespace flctune::bench
