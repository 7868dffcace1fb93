// Shared by the simulator commands (cmd_eval.cpp, cmd_render.cpp,
// cmd_trace.cpp): the options every one of them takes and the loading of
// controller, robot and scenario set. Internal to the CLI.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "flctune/apps/controller_file.hpp"
#include "flctune/apps/sim_setup.hpp"
#include "flctune/sim/episode.hpp"
#include "flctune/sim/robot_config.hpp"
#include "flctune/sim/scenario.hpp"

namespace flctune::cli {

struct SimArgs {
  std::string controller;      // controller TOML or rule-set file (.fll, .fis, .fcl, .json)
  std::string scenarios;       // SET: scenario TOML or shorthand (sim/scenario_set.hpp)
  std::string robot;           // robot TOML (configs/robots); empty: TurtleBot2 defaults
  std::uint64_t seed = 1;      // sensor-noise seed
  bool no_noise = false;
};

// Adds CONTROLLER, --scenarios, --robot, --seed, --no-noise to `cmd`.
void AddSimOptions(CLI::App* cmd, SimArgs* args);

using apps::SimSetup;  // apps/sim_setup.hpp

// apps::LoadSimSetup of the arguments; throws flctune::ParseError /
// std::invalid_argument with file:line messages. An empty scenario set is an error.
SimSetup LoadSimSetup(const SimArgs& args);

// The BatchOptions of `args` (seed, noise, physics, odometry).
sim::BatchOptions BatchOptionsFor(const SimSetup& setup, const SimArgs& args);

// Runs scenario `index` with a trace; throws std::invalid_argument naming
// the valid range for a bad index. `controller` (optional) receives the
// episode's controller, so that its pipeline state can be drawn.
sim::EpisodeResult RunTracedEpisode(const SimSetup& setup, const SimArgs& args, long long index,
                                    std::vector<sim::TraceRow>* trace,
                                    std::unique_ptr<sim::Controller>* controller = nullptr);

}  // namespace flctune::cli
