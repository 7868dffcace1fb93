// `flctune eval CONTROLLER --scenarios SET [--json FILE] [--threads N] [--robot FILE]`:
// runs the controller on every scenario of the set (OpenMP over episodes;
// results identical for any thread count) and prints a table of aggregates
// (sim/metrics.hpp: rates over all episodes; mean time and path ratio over
// successful ones; BARN score over all). --json writes the aggregates and
// every episode. A progress line goes to stderr on a terminal only.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "flctune/base/atomic_file.hpp"
#include "sim_cli.hpp"

namespace flctune::cli {
namespace {

struct EvalArgs {
  SimArgs sim;
  std::string json;
  int threads = 0;
  bool quiet = false;
};

nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

void RunEval(const EvalArgs& a) {
  const SimSetup s = LoadSimSetup(a.sim);
  sim::BatchOptions b = BatchOptionsFor(s, a.sim);
  b.threads = a.threads;
  const bool tty = ::isatty(STDERR_FILENO) != 0 && !a.quiet;
  if (tty) {
    b.progress = [](std::size_t done, std::size_t total) {
      std::fprintf(stderr, "\r  episodes %zu / %zu", done, total);
      if (done == total) std::fprintf(stderr, "\r\033[K");
      std::fflush(stderr);
    };
  }
  const auto results =
      sim::RunBatch({s.factory}, s.scenarios, s.config.robot, s.config.sensor, b);
  const sim::Aggregate g = sim::Summarize(results);

  std::printf("controller  %s\nscenarios   %s (%zu)\nrobot       %s\n", a.sim.controller.c_str(), a.sim.scenarios.c_str(),
              s.scenarios.size(), s.config.name.c_str());
  std::printf("%-18s %10s\n", "metric", "value");
  std::printf("%-18s %10zu\n", "episodes", g.episodes);
  std::printf("%-18s %10.3f\n", "success_rate", g.success_rate);
  std::printf("%-18s %10.3f\n", "collision_rate", g.collision_rate);
  std::printf("%-18s %10.3f\n", "timeout_rate", g.timeout_rate);
  std::printf("%-18s %10.2f\n", "mean_time_s", g.mean_time_s);
  std::printf("%-18s %10.3f\n", "mean_path_ratio", g.mean_path_ratio);
  std::printf("%-18s %10.3f\n", "mean_barn_score", g.mean_barn_score);
  std::printf("%-18s %10.3f\n", "mean_min_clear_m", g.mean_min_clearance_m);
  std::printf("%-18s %10.3f\n", "mean_abs_dw_dt", g.mean_abs_dw_dt_radps2);

  if (!a.json.empty()) {
    nlohmann::json j;
    j["controller"] = a.sim.controller;
    j["scenarios"] = a.sim.scenarios;
    j["robot"] = s.config.name;
    j["seed"] = a.sim.seed;
    j["sensor_noise"] = !a.sim.no_noise;
    j["aggregates"] = {{"episodes", g.episodes},
                       {"success_rate", Number(g.success_rate)},
                       {"collision_rate", Number(g.collision_rate)},
                       {"timeout_rate", Number(g.timeout_rate)},
                       {"mean_time", Number(g.mean_time_s)},
                       {"mean_path_ratio", Number(g.mean_path_ratio)},
                       {"mean_barn_score", Number(g.mean_barn_score)},
                       {"mean_min_clearance_m", Number(g.mean_min_clearance_m)},
                       {"mean_abs_dw_dt_radps2", Number(g.mean_abs_dw_dt_radps2)}};
    nlohmann::json eps = nlohmann::json::array();
    for (std::size_t i = 0; i < results.size(); ++i) {
      const sim::EpisodeResult& r = results[i];
      eps.push_back({{"index", i},
                     {"name", s.scenarios[i].name},
                     {"outcome", sim::ToString(r.outcome)},
                     {"time_s", Number(r.time_s)},
                     {"path_length_m", Number(r.path_length_m)},
                     {"path_ratio", Number(r.path_ratio)},
                     {"shortest_path_m", Number(s.scenarios[i].shortest_path_m)},
                     {"min_clearance_m", Number(r.min_clearance_m)},
                     {"mean_abs_dw_dt_radps2", Number(r.mean_abs_dw_dt_radps2)},
                     {"barn_score", Number(r.barn_score)},
                     {"final_goal_distance_m", Number(r.final_goal_distance_m)}});
    }
    j["episodes"] = eps;
    WriteFileAtomic(a.json, j.dump(2) + "\n");
  }
}

}  // namespace

void AddEvalCommand(CLI::App& app) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand("eval", "Run a controller on a scenario set and print success, collision, timeout, time, path ratio and BARN score.");
  AddSimOptions(cmd, &args->sim);
  cmd->add_option("--json", args->json, "write aggregates and every episode to FILE (atomically)");
  cmd->add_option("--threads", args->threads, "OpenMP threads (0: OpenMP default); results do not depend on it")
      ->check(CLI::Range(0, 1024));
  cmd->add_flag("--quiet", args->quiet, "no progress line");
  cmd->callback([args] { RunEval(*args); });
}

}  // namespace flctune::cli
