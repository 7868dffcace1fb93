// A controller, a robot and a scenario set, loaded and checked together:
// what `flctune eval`, `render` and `trace` run, and what the Python module's
// evaluate() runs (python/). One definition, so the CLI and the bindings
// cannot disagree.
//
//   LoadSimSetup(controller, scenarios, robot)   files -> SimSetup
//   BatchOptionsFor(setup, seed, sensor_noise)   the episodes' options
//   EvaluationJson(...)                          `flctune eval --json`'s document
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "flctune/apps/controller_file.hpp"
#include "flctune/sim/episode.hpp"
#include "flctune/sim/robot_config.hpp"
#include "flctune/sim/scenario.hpp"

namespace flctune::apps {

struct SimSetup {
  sim::RobotConfig config;
  ControllerFile controller;        // rule set + pipeline (controller_file.hpp)
  sim::ControllerFactory factory;   // the controller of one episode
  std::vector<sim::Scenario> scenarios;
};

// The robot TOML at `robot_path` (configs/robots), or the TurtleBot2
// defaults when it is empty. Throws flctune::ParseError.
sim::RobotConfig LoadRobotOrDefault(const std::string& robot_path);

// A scenario set (TOML file or shorthand, sim/scenario_set.hpp) for a robot
// (its radius inflates the reachability check). Throws flctune::ParseError /
// std::invalid_argument; an empty set is an error ("SPEC: the scenario set
// is empty").
std::vector<sim::Scenario> LoadScenariosFor(const std::string& spec, const sim::RobotConfig& config);

// Builds the factory and checks the controller on every scenario
// (CheckControllerOnScenarios). Throws as the parts do.
SimSetup MakeSimSetup(sim::RobotConfig config, ControllerFile controller, std::vector<sim::Scenario> scenarios);

// Loads everything (the three above); throws flctune::ParseError /
// std::invalid_argument with file:line messages.
SimSetup LoadSimSetup(const std::string& controller_path, const std::string& scenarios_spec,
                      const std::string& robot_path);

// The BatchOptions of a run: noise seed and on/off, physics and odometry of
// the robot. threads = 0 (OpenMP default), no progress.
sim::BatchOptions BatchOptionsFor(const SimSetup& setup, std::uint64_t seed, bool sensor_noise);

// `flctune eval --json`: {"controller", "scenarios", "robot", "seed",
// "sensor_noise", "aggregates": {...}, "episodes": [{...}, ...]}; non-finite
// numbers are null. `controller_name` and `scenarios_name` are written as
// given (the command line's arguments).
nlohmann::json EvaluationJson(const SimSetup& setup, const std::string& controller_name,
                              const std::string& scenarios_name, std::uint64_t seed, bool sensor_noise,
                              const std::vector<sim::EpisodeResult>& results);

}  // namespace flctune::apps
