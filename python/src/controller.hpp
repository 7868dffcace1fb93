// The Python module's objects (module.cpp binds them): thin holders of the
// apps/core/sim values the CLI uses, so that Python and the CLI run the
// same functions.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "flctune/apps/controller_file.hpp"
#include "flctune/core/navigation.hpp"
#include "flctune/sim/robot_config.hpp"
#include "flctune/sim/scenario.hpp"

namespace flctune::python {

// flctune.Controller: a rule set or controller file (or a decoded genome)
// with the robot it drives. command() keeps the NavigationController's
// per-episode memory between calls (reset() forgets it).
struct Controller {
  apps::ControllerFile file;
  sim::RobotConfig robot;
  std::string robot_path;  // "" = TurtleBot2 defaults
  std::shared_ptr<const core::NavigationController> navigation;  // null: no navigation schema
  std::string navigation_error;                                  // why null
  std::unique_ptr<core::NavigationScratch> scratch;

  Controller(apps::ControllerFile f, sim::RobotConfig r, std::string rp);
};

// flctune.Scenarios: a scenario set as loaded for a robot.
struct Scenarios {
  std::string spec;
  std::string robot_path;
  std::vector<sim::Scenario> scenarios;
};

}  // namespace flctune::python
