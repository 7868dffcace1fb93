// The paper's fuzzy navigation controller as a sim::Controller.
//
// This is the one place where core's controller meets the simulator, which
// is why it is a module of its own (flctune::control, above core and sim):
// sim knows controllers only as the sim::Controller interface, core knows
// nothing of robots.
//
// Adapter only: core::NavigationController (core/navigation.hpp) does the
// work, including the NaN policy for blind-spot readings. Per control step:
//   NavigationInputs{goal_distance, goal_heading, sector_left/center/right,
//                    obstacle_distance} from the Observation (NaN passed through)
//   -> Evaluate(inputs, scratch) -> Command{v, w} with the TFLC, OAFLC and
//   fusion outputs as trace diagnostics.
// The NavigationController is shared (const, thread-safe); each
// FuzzyController owns its scratch, so make one per episode (the factory).
#pragma once

#include <memory>

#include "flctune/core/navigation.hpp"
#include "flctune/sim/controller.hpp"
#include "flctune/sim/perception.hpp"
#include "flctune/sim/robot.hpp"
#include "flctune/sim/sensor.hpp"

namespace flctune::control {

class FuzzyController : public sim::Controller {
 public:
  // Throws std::invalid_argument for a null controller.
  explicit FuzzyController(std::shared_ptr<const core::NavigationController> nav);
  void Reset() override;
  sim::Command Act(const sim::Observation& observation) override;

 private:
  std::shared_ptr<const core::NavigationController> nav_;
  core::NavigationScratch scratch_;
};

// One FuzzyController per call, sharing `nav`.
sim::ControllerFactory MakeFuzzyControllerFactory(std::shared_ptr<const core::NavigationController> nav);

// NavigationOptions matching a robot and sensor: the sensor's range and
// control period, the robot's speed and turn-rate limits; the blind-spot
// memory keeps the core defaults.
core::NavigationOptions NavigationOptionsFor(const sim::RobotDef& robot, const sim::SensorDef& sensor);
// ... behind a perception stage: with custom sectors, obstacle_distance keeps
// its own window (core::NavigationOptions::obstacle_includes_sectors off).
core::NavigationOptions NavigationOptionsFor(const sim::RobotDef& robot, const sim::SensorDef& sensor,
                                             const sim::PerceptionOptions& perception);

}  // namespace flctune::control
