// The controller node's logic without ROS (flctune_ros_controller is a thin
// adapter over it: ros/nodes/controller_node.cpp). It holds one
// sim::Controller made by apps::MakeControllerFactory from a controller
// file, the same object `flctune eval` runs, and calls its Begin and Act as
// the episode runner does (sim/episode.hpp).
//
// Inputs, each stamped with its message time [s] (sim time under /clock):
//   SetGoal  a goal in the odometry frame: a new episode (Begin at the next step)
//   SetScan  a LaserScan; a malformed one is refused (scan_mapping.hpp)
//   SetOdom  the odometry pose and the measured twist
//   SetPlan  a planner's path in the odometry frame (nav_msgs/Path on
//            `plan`): what a controller with guidance mode "map" follows,
//            since the node has no map to plan on (guidance.hpp). A new
//            goal drops a path that does not end within goal_tolerance_m
//            of it.
// A control step runs (Poll) when a scan not yet used is there and the
// odometry is at least as new as it (so a scan and the odometry stamped
// with it are used together; a scan waits at most one control period for
// newer odometry). One step: the scan resampled onto the sensor's rays
// (ResampleScan), summarised by RangeSensor::Adopt into the sectors, the
// goal in the robot frame (sim::GoalInRobotFrame), then Controller::Act.
//
// Safety, checked at every Poll (the node polls after every message and on
// a timer at rate_hz):
//   no goal                                  state idle, zero velocity
//   scan or odometry older than scan_timeout_s, or never received
//                                            state stale, zero velocity, warn
//   the last scan refused                    state bad_scan, zero velocity
//   odometry within goal_tolerance_m of the goal
//                                            state reached, zero velocity
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "flctune/ros/scan_mapping.hpp"
#include "flctune/sim/controller.hpp"
#include "flctune/sim/scenario.hpp"
#include "flctune/sim/sensor.hpp"

namespace flctune::ros {

struct ControllerNodeOptions {
  double rate_hz = 30.0;           // control rate: the camera's (SensorDef::rate_hz); (0, 1000]
  double goal_tolerance_m = 0.25;  // reached within this [m] (Scenario's default); > 0
  double scan_timeout_s = 0.5;     // older scans or odometry are stale [s]; > 0
};

// "~rate_hz = 0; must be in (0, 1000]" or nullopt.
std::optional<std::string> Validate(const ControllerNodeOptions& options);

enum class NodeState { kIdle, kStale, kBadScan, kDriving, kReached };
const char* ToString(NodeState state);  // "idle", "stale", "bad_scan", "driving", "reached"

// What one Poll publishes: the velocity and the status topic's content.
struct StepOutput {
  double v_mps = 0.0, w_radps = 0.0;
  NodeState state = NodeState::kIdle;
  bool stepped = false;      // the controller ran (false: a safety stop)
  std::string reason;        // why not driving ("scan 0.61 s old", the refusal message)
  double time_s = 0.0;       // since the episode start (the controller's Observation::time_s)
  double goal_distance_m = 0.0, goal_heading_rad = 0.0;
  double sector_left_m = 0.0, sector_center_m = 0.0, sector_right_m = 0.0, obstacle_distance_m = 0.0;
  sim::Command command;      // the controller's, with fusion, carrot and pipeline inputs (NaN if none)
};

class ControllerCore {
 public:
  // Throws std::invalid_argument for invalid options or sensor, or an empty factory.
  ControllerCore(const sim::ControllerFactory& factory, const sim::SensorDef& sensor,
                 const ControllerNodeOptions& options);

  void SetGoal(const sim::Vec2& goal_odom, double stamp_s);
  // False (and the scan dropped, state bad_scan until a good one) when malformed; *error says why.
  bool SetScan(const ScanView& scan, double stamp_s, std::string* error);
  void SetOdom(const sim::Pose2& pose, double v_mps, double w_radps, double stamp_s);
  // False (and the path kept as it was) when a point is not finite; *error
  // says which. An empty path means the planner has none: the controller
  // steers to the goal.
  bool SetPlan(const std::vector<sim::Vec2>& points_odom, std::string* error);

  // The output due at time now_s, or nullopt when nothing is to be published
  // (driving, and no new scan to act on).
  std::optional<StepOutput> Poll(double now_s);

  NodeState state() const { return state_; }
  bool has_goal() const { return has_goal_; }
  double goal_stamp_s() const { return goal_stamp_s_; }

 private:
  StepOutput Stop(NodeState state, std::string reason);
  StepOutput Step(double now_s);

  sim::ControllerFactory factory_;
  std::unique_ptr<sim::Controller> controller_;
  sim::RangeSensor sensor_;
  ControllerNodeOptions options_;
  sim::Scenario episode_;  // what Begin gets: start and goal, no map
  NodeState state_ = NodeState::kIdle;

  bool has_goal_ = false, begun_ = false;
  double goal_stamp_s_ = 0.0, episode_start_s_ = 0.0;
  bool has_scan_ = false, scan_used_ = true, scan_refused_ = false;
  std::string refusal_;
  double scan_stamp_s_ = 0.0;
  std::vector<double> rays_m_;
  bool has_odom_ = false;
  double odom_stamp_s_ = 0.0;
  sim::Pose2 odom_pose_;
  double v_mps_ = 0.0, w_radps_ = 0.0;
  std::vector<sim::Vec2> plan_;
  std::uint64_t plan_version_ = 0;
};

}  // namespace flctune::ros
