// `flctune eval CONTROLLER --scenarios SET [--json FILE] [--threads N] [--robot FILE]`:
// runs the controller on every scenario of the set (OpenMP over episodes;
// results identical for any thread count) and prints a table of aggregates
// (sim/metrics.hpp: rates over all episodes; mean time and path ratio over
// successful ones; BARN score over all). --json writes the aggregates and
// every episode (`-`: stdout, instead of the table). Progress on stderr:
// --progress=auto|plain|none, --quiet (output.hpp).

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "output.hpp"
#include "sim_cli.hpp"

namespace flctune::cli {
namespace {

struct EvalArgs {
  SimArgs sim;
  std::string json;
  int threads = 0;
  ProgressArgs progress;
};

void RunEval(const EvalArgs& a) {
  const SimSetup s = LoadSimSetup(a.sim);
  sim::BatchOptions b = BatchOptionsFor(s, a.sim);
  b.threads = a.threads;
  b.progress = EpisodeProgress(a.progress, "eval");
  const auto results =
      sim::RunBatch({s.factory}, s.scenarios, s.config.robot, s.config.sensor, b);
  const sim::Aggregate g = sim::Summarize(results);

  if (a.json != "-") {  // --json -: the JSON alone on stdout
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
  }

  if (!a.json.empty()) {
    const nlohmann::json j = apps::EvaluationJson(s, a.sim.controller, a.sim.scenarios, a.sim.seed, !a.sim.no_noise, results);
    WriteOutput(a.json, j.dump(2) + "\n");
  }
}

}  // namespace

void AddEvalCommand(CLI::App& app) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand("eval", "Run a controller on a scenario set and print success, collision, timeout, time, path ratio and BARN score.");
  AddSimOptions(cmd, &args->sim);
  cmd->add_option("--json", args->json,
                  "write aggregates and every episode to FILE (atomically); - = stdout instead of the table");
  cmd->add_option("--threads", args->threads, "OpenMP threads (0: OpenMP default); results do not depend on it")
      ->check(CLI::Range(0, 1024));
  AddProgressOptions(cmd, &args->progress);
  cmd->callback([args] { RunEval(*args); });
}

}  // namespace flctune::cli
