#include "flctune/control/fuzzy_controller.hpp"

#include <algorithm>
#include <stdexcept>

namespace flctune::control {

FuzzyController::FuzzyController(std::shared_ptr<const core::NavigationController> nav) : nav_(std::move(nav)) {
  if (!nav_) throw std::invalid_argument("FuzzyController: null NavigationController");
  scratch_ = nav_->MakeScratch();
}

void FuzzyController::Reset() { scratch_.Reset(); }

sim::Command FuzzyController::Act(const sim::Observation& o) {
  core::NavigationInputs in;
  in.goal_distance_m = o.goal_distance_m;
  in.goal_heading_rad = o.goal_heading_rad;
  in.sector_left_m = o.sector_left_m;
  in.sector_center_m = o.sector_center_m;
  in.sector_right_m = o.sector_right_m;
  in.obstacle_distance_m = o.obstacle_distance_m;
  const core::NavigationOutputs out = nav_->Evaluate(in, scratch_);
  sim::Command c;
  c.v_mps = out.v_mps;
  c.w_radps = out.w_radps;
  c.tracking_v_mps = out.tracking_v;
  c.tracking_w_radps = out.tracking_w;
  c.avoid_v_mps = out.avoid_v;
  c.avoid_w_radps = out.avoid_w;
  c.fusion = out.fusion;
  return c;
}

sim::ControllerFactory MakeFuzzyControllerFactory(std::shared_ptr<const core::NavigationController> nav) {
  if (!nav) throw std::invalid_argument("MakeFuzzyControllerFactory: null NavigationController");
  return [nav]() -> std::unique_ptr<sim::Controller> { return std::make_unique<FuzzyController>(nav); };
}

core::NavigationOptions NavigationOptionsFor(const sim::RobotDef& robot, const sim::SensorDef& sensor) {
  core::NavigationOptions o;
  o.min_range_m = std::max(sensor.min_range_m, 1e-3);
  o.max_range_m = sensor.max_range_m;
  o.blind_spot_near_m = std::min(std::max(o.blind_spot_near_m, o.min_range_m), o.max_range_m);
  o.control_period_s = 1.0 / sensor.rate_hz;
  o.max_speed_mps = robot.max_v_mps;
  o.max_turn_rate_radps = robot.max_w_radps;
  return o;
}

}  // namespace flctune::control

namespace flctune::control {

core::NavigationOptions NavigationOptionsFor(const sim::RobotDef& robot, const sim::SensorDef& sensor,
                                             const sim::PerceptionOptions& perception) {
  core::NavigationOptions o = NavigationOptionsFor(robot, sensor);
  o.obstacle_includes_sectors = !perception.custom_sectors;
  return o;
}

}  // namespace flctune::control
