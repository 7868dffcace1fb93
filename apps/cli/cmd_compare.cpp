// `flctune compare CONTROLLER... --scenarios SET [--md FILE] [--json FILE]
// [--threads N] [--seed N] [--robot FILE]`: run every controller on the same
// episodes (same scenarios, same noise) and compare them with paired
// statistics (apps/compare.hpp). The markdown table goes to stdout, unless
// `--json -` puts the JSON there instead.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "flctune/apps/controller_file.hpp"
#include "output.hpp"
#include "flctune/apps/compare.hpp"
#include "flctune/core/formats.hpp"
#include "flctune/sim/robot_config.hpp"
#include "flctune/sim/scenario_set.hpp"

namespace flctune::cli {
namespace {

struct CompareArgs {
  std::vector<std::string> controllers;
  std::string scenarios;
  std::string md, json, robot;
  int threads = 0;
  std::uint64_t seed = 1;
  bool no_noise = false;
  double alpha = 0.01;
  ProgressArgs progress;
};

void RunCompare(const CompareArgs& a) {
  apps::CompareOptions o;
  if (!a.robot.empty()) {
    const sim::RobotConfig rc = sim::LoadRobotConfig(a.robot);
    o.robot = rc.robot;
    o.sensor = rc.sensor;
    o.world = rc.world;
    o.odometry = rc.odometry;
  }
  o.threads = a.threads;
  o.seed = a.seed;
  o.sensor_noise = !a.no_noise;
  o.alpha = a.alpha;
  if (a.md == "-" && a.json == "-") throw CLI::ValidationError("--md - and --json -: only one of them can go to stdout");
  o.progress = EpisodeProgress(a.progress, "compare");
  std::vector<apps::CompareEntry> entries;
  std::vector<apps::ControllerFile> files;
  std::set<std::string> labels;
  for (const std::string& path : a.controllers) {
    std::string label = std::filesystem::path(path).filename().string();
    if (labels.count(label)) label = path;
    for (int k = 2; labels.count(label); ++k) label = path + "#" + std::to_string(k);
    labels.insert(label);
    files.push_back(apps::LoadControllerFile(path));
    entries.push_back({label, files.back().rules, files.back().pipeline, files.back().dwa});
  }
  sim::LoadOptions lo;
  lo.robot_radius_m = o.robot.radius_m;
  const std::vector<sim::Scenario> scenarios = sim::LoadScenarioSet(a.scenarios, lo);
  if (scenarios.empty()) throw std::runtime_error(a.scenarios + ": empty scenario set");
  for (const apps::ControllerFile& f : files) apps::CheckControllerOnScenarios(f, scenarios, o.robot);
  const apps::Comparison c = apps::Compare(entries, scenarios, a.scenarios, o);
  const std::string md = apps::ComparisonMarkdown(c);
  // The table goes to stdout (so --md - only says so again) unless --json -
  // puts the JSON there.
  if (a.json != "-") WriteOutput("-", md);
  if (!a.md.empty() && a.md != "-") WriteOutput(a.md, md);
  if (!a.json.empty()) WriteOutput(a.json, apps::ComparisonJson(c).dump(1) + "\n");
}

}  // namespace

void AddCompareCommand(CLI::App& app) {
  auto args = std::make_shared<CompareArgs>();
  CLI::App* cmd = app.add_subcommand("compare", "Compare controllers on the same episodes with paired statistics");
  cmd->add_option("controllers", args->controllers, "Controller TOMLs or rule sets (.fll, .fis, .fcl, .json); the first is the reference")
      ->required();
  cmd->add_option("--scenarios", args->scenarios, "Scenario SET (e.g. room:count=100,seed=900) or scenario TOML")
      ->required();
  cmd->add_option("--md", args->md, "Also write the markdown report to FILE");
  cmd->add_option("--json", args->json,
                  "Write the full comparison (per-episode results) as JSON to FILE; - = stdout instead of the table");
  cmd->add_option("--threads", args->threads, "OpenMP threads (0 = OpenMP default)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--seed", args->seed, "Sensor-noise and bootstrap seed (default 1)");
  cmd->add_option("--robot", args->robot, "Robot configuration TOML (configs/robots); default TurtleBot2 + Xtion near mode");
  cmd->add_option("--alpha", args->alpha, "Significance level of the verdicts (default 0.01)");
  cmd->add_flag("--no-noise", args->no_noise, "Noiseless sensor readings");
  AddProgressOptions(cmd, &args->progress);
  cmd->callback([args] { RunCompare(*args); });
}

}  // namespace flctune::cli
