// The paper's fuzzy navigation controller as a sim::Controller.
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

namespace flctune::sim {

class FuzzyController : public Controller {
 public:
  // Throws std::invalid_argument for a null controller.
  explicit FuzzyController(std::shared_ptr<const core::NavigationController> nav);
  void Reset() override;
  Command Act(const Observation& observation) override;

 private:
  std::shared_ptr<const core::NavigationController> nav_;
  core::NavigationScratch scratch_;
};

// One FuzzyController per call, sharing `nav`.
ControllerFactory MakeFuzzyControllerFactory(std::shared_ptr<const core::NavigationController> nav);

// NavigationOptions matching a robot and sensor: the sensor's range and
// control period, the robot's speed and turn-rate limits; the blind-spot
// memory keeps the core defaults.
core::NavigationOptions NavigationOptionsFor(const RobotDef& robot, const SensorDef& sensor);
// ... behind a perception stage: with custom sectors, obstacle_distance keeps
// its own window (core::NavigationOptions::obstacle_includes_sectors off).
core::NavigationOptions NavigationOptionsFor(const RobotDef& robot, const SensorDef& sensor,
                                             const PerceptionOptions& perception);

}  // namespace flctune::sim
