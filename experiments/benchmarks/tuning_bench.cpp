// flctune-bench tuning [--json] [--campaign FILE] [--seeds N] [--first-seed S]
//                      [--evaluations B] [--methods m1,m2,...] [--out DIR]
//
// The real problem: the quick campaign's objective (configs/campaigns/quick.toml:
// its template, training/validation/test rooms, noise and fitness), every
// method at the same budget of B training evaluations (default 1080), seeds
// S..S+N-1 (default 1..5), and the controller each run returns chosen as
// `flctune tune` chooses it: the validation-best incumbent.
//
//   ours:   ga, pso, cmaes, ga+nlopt, pso+nlopt, cmaes+nlopt: a full
//           RunCampaign with --set optimizer.method=M, budget.evaluations=B,
//           budget.generations unlimited (pso: swarm 24 as quick_pso.toml; ga:
//           quick.toml's population 24, elites 2; cmaes: its defaults,
//           lambda = 11 for 12 genes). Run directories go to DIR/<method>-<seed>.
//           "M@key=value;key=value" runs M with extra campaign overrides
//           (e.g. "cmaes@optimizer.cmaes.sigma0=0.5"), reported under that name.
//   pagmo:  pagmo_cmaes, pagmo_sga, pagmo_pso, pagmo_sade through a bench-only
//           adapter of the same NavigationObjective: pagmo evaluates one genome
//           at a time, the adapter keys evaluation k as (generation k / P, index
//           k % P) for population P (24; cmaes 11), so each pagmo generation
//           sees one set of noise draws like ours (common random numbers);
//           the template is one member of the initial population; algorithms
//           run one generation per evolve() (memory on), and after each the
//           champion is validated (cached) exactly as the campaign does.
//           The best validated genome is then compared with the hand-made
//           controller on the test set with the campaign's compare options.
//
// Per method: median and range of the validation cost of the returned
// controller, and the median test success rate. JSON keys:
// <method>_validation_median, <method>_test_success, best_ours_over_best_pagmo
// (best of our validation medians / best of pagmo's; < 1 means ours is better).
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/algorithms/pso.hpp>
#include <pagmo/algorithms/sade.hpp>
#include <pagmo/algorithms/sga.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>

#include "bench.hpp"
#include "flctune/apps/campaign.hpp"
#include "flctune/apps/compare.hpp"

namespace flctune::bench {

namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? std::nan("") : n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::vector<std::string> Split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

struct Outcome {
  double validation = std::nan("");
  double test_success = std::nan("");
  std::uint64_t evaluations = 0;
  double seconds = 0.0;
};

// The adapter: pagmo's one-at-a-time fitness on the campaign objective.
struct PagmoNavigation {
  std::shared_ptr<const apps::NavigationObjective> objective;
  std::shared_ptr<std::uint64_t> evaluated;  // shared by every copy pagmo makes
  std::uint64_t population = 24;
  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    const std::uint64_t k = (*evaluated)++;
    opt::BatchContext context;
    context.generation = k / population;
    context.kind = opt::BatchKind::kPopulation;
    context.index = {k % population};
    return {objective->fitness({x}, context)[0]};
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    const opt::Bounds b = objective->bounds();
    return {b.lower, b.upper};
  }
};

Outcome RunPagmo(const std::string& method, const apps::CampaignConfig& c, const apps::CampaignInputs& in,
                 std::uint64_t budget) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto objective = std::make_shared<const apps::NavigationObjective>(apps::MakeObjective(c, in));
  const unsigned seed = static_cast<unsigned>(c.seed);
  const std::size_t n = in.codec.dimension();
  const unsigned size = method == "pagmo_cmaes" ? 4u + static_cast<unsigned>(3.0 * std::log(static_cast<double>(n))) : 24u;
  auto evaluated = std::make_shared<std::uint64_t>(0);
  pagmo::problem prob{PagmoNavigation{objective, evaluated, size}};
  pagmo::population pop{prob, size - 1, seed};
  pop.push_back(in.codec.template_genome());  // as seed_with_template

  const std::uint64_t validation_seed = apps::NoiseSeed(c.seed, apps::NoisePurpose::kValidation);
  std::vector<double> best_genome = in.codec.template_genome();
  double best_validation = objective->AggregatedCosts({best_genome}, in.validation, validation_seed)[0];
  std::vector<double> last;
  double last_cost = 0.0;
  auto validate = [&] {
    const std::vector<double> x = pop.champion_x();
    if (x != last) {
      last = x;
      last_cost = objective->AggregatedCosts({x}, in.validation, validation_seed)[0];
    }
    if (last_cost < best_validation) {
      best_validation = last_cost;
      best_genome = x;
    }
  };
  validate();
  pagmo::algorithm algo;
  if (method == "pagmo_cmaes") {
    algo = pagmo::algorithm{pagmo::cmaes(1, -1, -1, -1, -1, 0.5, 1e-6, 1e-6, true, true, seed)};
  } else if (method == "pagmo_sga") {
    algo = pagmo::algorithm{pagmo::sga(1, .90, 1., 0.02, 1., 2u, "exponential", "polynomial", "tournament", seed)};
  } else if (method == "pagmo_pso") {
    algo = pagmo::algorithm{pagmo::pso(1, 0.7298, 2.05, 2.05, 0.5, 5u, 2u, 4u, true, seed)};
  } else {
    algo = pagmo::algorithm{pagmo::sade(1, 2u, 1u, 1e-6, 1e-6, true, seed)};
  }
  while (*evaluated + size <= budget) {
    const std::uint64_t before = *evaluated;
    pop = algo.evolve(pop);
    if (*evaluated == before) break;  // pagmo's own ftol/xtol stop
    validate();
  }
  Outcome o;
  o.validation = best_validation;
  o.evaluations = *evaluated;
  apps::CompareOptions co;
  co.robot = c.robot;
  co.sensor = c.sensor;
  co.world = c.world;
  co.odometry = c.odometry;
  co.sensor_noise = c.fitness.sensor_noise;
  co.seed = apps::NoiseSeed(c.seed, apps::NoisePurpose::kTest);
  co.threads = c.threads;
  co.weights = c.fitness.weights;
  const apps::Comparison cmp =
      apps::Compare({{"hand-made", in.template_engine, in.template_pipeline},
                     {"tuned", in.codec.Decode(best_genome), in.codec.DecodePipeline(best_genome)}},
                    in.test, c.test.spec, co);
  o.test_success = cmp.rows.at(1).success.estimate;
  o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return o;
}

Outcome RunOurs(const std::string& method, const std::vector<std::string>& extras, const std::string& campaign,
                std::uint64_t seed, std::uint64_t budget, const apps::CampaignInputs& in, const std::string& out_dir) {
  const auto t0 = std::chrono::steady_clock::now();
  apps::CampaignOverrides ov;
  ov.has_seed = true;
  ov.seed = seed;
  ov.set = {"optimizer.method=\"" + method + "\"", "budget.evaluations=" + std::to_string(budget),
            "budget.generations=100000", "report.trajectories=0"};
  if (method.rfind("pso", 0) == 0) ov.set.push_back("optimizer.pso.swarm_size=24");
  for (const std::string& extra : extras) ov.set.push_back(extra);
  const apps::CampaignConfig c = apps::LoadCampaign(campaign, ov);
  apps::TuneOptions options;
  options.out_dir = out_dir;
  options.force = true;
  const apps::TuneResult r = apps::RunCampaign(c, in, options);
  Outcome o;
  o.validation = r.best_validation_cost;
  o.test_success = r.comparison.rows.at(1).success.estimate;
  o.evaluations = r.evaluations;
  o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return o;
}

}  // namespace

int RunTuning(const Args& args) {
  bool json = false;
  std::string campaign = "configs/campaigns/quick.toml";
  int seeds = 5;
  std::uint64_t first_seed = 1;
  std::uint64_t budget = 1080;
  std::string out = "runs/bench-tuning";
  std::vector<std::string> methods = {"ga",          "pso",       "cmaes",     "ga+nlopt",  "pso+nlopt",
                                      "cmaes+nlopt", "pagmo_cmaes", "pagmo_sga", "pagmo_pso", "pagmo_sade"};
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= args.size()) throw std::invalid_argument(a + " needs a value");
      return args[++i];
    };
    try {
      if (a == "--json") json = true;
      else if (a == "--campaign") campaign = next();
      else if (a == "--seeds") seeds = std::stoi(next());
      else if (a == "--first-seed") first_seed = std::stoull(next());
      else if (a == "--evaluations") budget = std::stoull(next());
      else if (a == "--methods") methods = Split(next());
      else if (a == "--out") out = next();
      else {
        std::cerr << "flctune-bench tuning: unknown argument '" << a
                  << "'; usage: tuning [--json] [--campaign F] [--seeds N] [--first-seed S] [--evaluations B] "
                     "[--methods a,b] [--out DIR]\n";
        return 2;
      }
    } catch (const std::exception& e) {
      std::cerr << "flctune-bench tuning: bad value for " << a << ": " << e.what() << "\n";
      return 2;
    }
  }
  for (const std::string& m : methods) {
    if (m.rfind("pagmo_", 0) == 0 ? (m != "pagmo_cmaes" && m != "pagmo_sga" && m != "pagmo_pso" && m != "pagmo_sade")
                                  : !opt::MethodFromString(m.substr(0, m.find('@')))) {
      std::cerr << "flctune-bench tuning: unknown method '" << m << "'\n";
      return 2;
    }
  }
  // The inputs depend on the scenario sets only, the same for every method and seed.
  const apps::CampaignConfig base = apps::LoadCampaign(campaign);
  const apps::CampaignInputs inputs = apps::PrepareCampaign(base);

  nlohmann::json result;
  result["suite"] = "tuning";
  result["campaign"] = campaign;
  result["evaluations"] = budget;
  result["seeds"] = seeds;
  result["first_seed"] = first_seed;
  result["methods"] = nlohmann::json::object();
  if (!json) {
    std::printf("Validation cost of the returned controller (lower is better) and its test success, %d seeds, %llu "
                "training evaluations, %s\n",
                seeds, static_cast<unsigned long long>(budget), campaign.c_str());
    std::printf("%-12s %10s %18s %12s %10s\n", "method", "val median", "val range", "test succ.", "s/run");
  }
  double best_ours = std::numeric_limits<double>::infinity(), best_pagmo = best_ours;
  std::string best_ours_name, best_pagmo_name;
  for (const std::string& m : methods) {
    std::vector<double> validation, success, seconds;
    nlohmann::json runs = nlohmann::json::array();
    for (int k = 0; k < seeds; ++k) {
      const std::uint64_t seed = first_seed + static_cast<std::uint64_t>(k);
      Outcome o;
      if (m.rfind("pagmo_", 0) == 0) {
        apps::CampaignOverrides ov;
        ov.has_seed = true;
        ov.seed = seed;
        o = RunPagmo(m, apps::LoadCampaign(campaign, ov), inputs, budget);
      } else {
        std::string dir_name = m;
        for (char& ch : dir_name) {
          if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '.' && ch != '-') ch = '_';
        }
        std::vector<std::string> extras;
        if (m.find('@') != std::string::npos) {
          std::stringstream in(m.substr(m.find('@') + 1));
          for (std::string item; std::getline(in, item, ';');) extras.push_back(item);
        }
        o = RunOurs(m.substr(0, m.find('@')), extras, campaign, seed, budget, inputs,
                    (std::filesystem::path(out) / (dir_name + "-" + std::to_string(seed))).string());
      }
      validation.push_back(o.validation);
      success.push_back(o.test_success);
      seconds.push_back(o.seconds);
      runs.push_back({{"seed", seed}, {"validation", o.validation}, {"test_success", o.test_success},
                      {"evaluations", o.evaluations}, {"seconds", o.seconds}});
      // Progress on stderr (also with --json): a long suite can be read while it runs.
      std::fprintf(stderr, "  %s seed %llu: validation %.4f, test success %.3f, %llu evaluations, %.1f s\n", m.c_str(),
                   static_cast<unsigned long long>(seed), o.validation, o.test_success,
                   static_cast<unsigned long long>(o.evaluations), o.seconds);
    }
    const double med = Median(validation);
    const auto [lo, hi] = std::minmax_element(validation.begin(), validation.end());
    const bool pagmo = m.rfind("pagmo_", 0) == 0;
    if (pagmo && med < best_pagmo) best_pagmo = med, best_pagmo_name = m;
    if (!pagmo && med < best_ours) best_ours = med, best_ours_name = m;
    result["methods"][m] = {{"runs", runs}, {"validation_median", med}, {"validation_min", *lo},
                            {"validation_max", *hi}, {"test_success_median", Median(success)},
                            {"seconds_median", Median(seconds)}};
    result[m + "_validation_median"] = med;
    result[m + "_test_success"] = Median(success);
    if (!json) {
      std::printf("%-12s %10.4f    [%6.4f, %6.4f] %12.3f %10.1f\n", m.c_str(), med, *lo, *hi, Median(success),
                  Median(seconds));
      std::fflush(stdout);
    }
  }
  if (std::isfinite(best_ours) && std::isfinite(best_pagmo)) {
    result["best_ours"] = best_ours_name;
    result["best_pagmo"] = best_pagmo_name;
    result["best_ours_over_best_pagmo"] = best_ours / best_pagmo;
  }
  if (json) {
    std::cout << result.dump(2) << "\n";
  } else if (result.contains("best_ours_over_best_pagmo")) {
    std::printf("\nbest ours (%s) / best pagmo (%s), validation medians: %.4f (target <= 1.0: %s)\n",
                best_ours_name.c_str(), best_pagmo_name.c_str(), result["best_ours_over_best_pagmo"].get<double>(),
                result["best_ours_over_best_pagmo"].get<double>() <= 1.0 ? "met" : "MISSED");
  }
  return 0;
}

}  // namespace flctune::bench
