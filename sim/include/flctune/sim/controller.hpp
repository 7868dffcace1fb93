// The controller interface of the simulator: Observation -> Command.
//
// The episode runner (episode.hpp) builds an Observation at every control
// step (30 Hz), asks the controller for a Command, and hands the command to
// the drive model, which clamps and smooths it (robot.hpp). A controller
// never sees the world, only what the robot's sensors give.
//
//   class MyController : public sim::Controller {
//     sim::Command Act(const sim::Observation& o) override { return {0.3, 0.5 * o.goal_heading_rad}; }
//   };
//
// A Controller may keep state between steps (Begin() is called at the start
// of each episode) and is used by one thread at a time; the batch runner
// makes one per episode through a ControllerFactory. The fuzzy controller of
// the paper is control/fuzzy_controller.hpp (module control: sim does not
// know core).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>

#include "flctune/sim/sensor.hpp"

namespace flctune::sim {

struct Observation {
  double time_s = 0.0;             // since the episode start
  double goal_distance_m = 0.0;    // base centre to goal, >= 0
  double goal_heading_rad = 0.0;   // goal direction in the robot frame, (-pi, pi], + = goal to the left
  // Depth readings [m] from the sensor origin, NaN when invalid (sensor.hpp).
  std::array<double, kSubsectors> subsector_m{};  // index 0 = rightmost
  double sector_left_m = 0.0;
  double sector_center_m = 0.0;
  double sector_right_m = 0.0;
  double obstacle_distance_m = 0.0;  // min over the field of view
  double v_mps = 0.0;              // measured (actual) forward speed
  double w_radps = 0.0;            // measured (actual) yaw rate, + = left
  // The pose estimate in the odometry frame (odometry.hpp; the true pose
  // unless the robot's odometry drifts) and the goal in that frame. The
  // goal distance and heading above are computed from these two.
  Pose2 odom_pose;
  Vec2 goal_odom;
  // The reading's rays (sensor.hpp): range [m] from the sensor origin, NaN
  // when invalid, rightmost first; num_rays of them. Valid during Act only.
  const double* ray_m = nullptr;
  int num_rays = 0;
  // A path planned outside flctune (a global planner's nav_msgs/Path, the
  // ROS node's `plan` topic), in the odometry frame, from near the robot to
  // the goal; num_plan_points of them, valid during Act only. Guidance mode
  // "map" follows it when the episode has no map (guidance.hpp). The
  // episode runner never sets one. plan_version changes whenever the path
  // does (0: no path was ever given).
  const Vec2* plan_m = nullptr;
  int num_plan_points = 0;
  std::uint64_t plan_version = 0;
};

// What a controller may know of an episode before its first step. The
// scenario is there for the stages that are allowed a prior map (guidance
// mode "map", pipeline.hpp); a controller that must not use a map ignores it.
struct EpisodeInfo {
  const Scenario* scenario = nullptr;  // never null when called by the episode runner
  Pose2 start;                         // the odometry frame's origin pose (= the true start)
  Vec2 goal_odom;                      // the goal in the odometry frame
};

struct Command {
  double v_mps = 0.0;    // requested forward speed; clamped by the drive model
  double w_radps = 0.0;  // requested yaw rate, + = left; clamped by the drive model
  // Diagnostics for traces (the paper's Fig. 11) and renders; NaN when the
  // controller has no such stage. Never used to drive the robot.
  double tracking_v_mps = std::numeric_limits<double>::quiet_NaN();
  double tracking_w_radps = std::numeric_limits<double>::quiet_NaN();
  double avoid_v_mps = std::numeric_limits<double>::quiet_NaN();
  double avoid_w_radps = std::numeric_limits<double>::quiet_NaN();
  double fusion = std::numeric_limits<double>::quiet_NaN();  // x in [0, 1]: weight of tracking
  // The navigation pipeline's stages (pipeline.hpp): the carrot the local
  // controller steers to (odometry frame), and the inputs the local
  // controller saw after perception (sectors from memory) and guidance.
  double carrot_x_m = std::numeric_limits<double>::quiet_NaN();
  double carrot_y_m = std::numeric_limits<double>::quiet_NaN();
  double input_goal_distance_m = std::numeric_limits<double>::quiet_NaN();
  double input_goal_heading_rad = std::numeric_limits<double>::quiet_NaN();
  double input_sector_left_m = std::numeric_limits<double>::quiet_NaN();
  double input_sector_center_m = std::numeric_limits<double>::quiet_NaN();
  double input_sector_right_m = std::numeric_limits<double>::quiet_NaN();
  double input_obstacle_distance_m = std::numeric_limits<double>::quiet_NaN();
};

class Controller {
 public:
  virtual ~Controller() = default;
  // Called by the episode runner before the first step of every episode;
  // the default forgets the previous episode through Reset(). Must not throw.
  virtual void Begin(const EpisodeInfo& info) {
    (void)info;
    Reset();
  }
  // Forgets all per-episode state. Must not throw.
  virtual void Reset() {}
  // One control step. Must not throw and should not allocate.
  virtual Command Act(const Observation& observation) = 0;
};

// Makes a fresh controller for one episode; called concurrently by the batch
// runner's threads, so it must be thread-safe (it usually copies a const
// compiled controller and allocates its scratch).
using ControllerFactory = std::function<std::unique_ptr<Controller>()>;

// A controller from a plain function (tests, baselines). The function must
// be safe to call from the thread that runs the episode.
class FunctionController : public Controller {
 public:
  explicit FunctionController(std::function<Command(const Observation&)> f) : f_(std::move(f)) {}
  Command Act(const Observation& observation) override { return f_(observation); }

 private:
  std::function<Command(const Observation&)> f_;
};

// A simple proportional goal seeker with a stop-and-turn rule for close
// readings: a baseline, and the test controller of the simulator tests.
//   w = clamp(k_w * heading); v = v_max * max(0, cos heading) * min(1, d / slow_m)
//   if the centre sector reads below stop_m: v = 0, turn away from the nearer side.
struct GoalSeekerOptions {
  double v_max_mps = 0.5;   // > 0
  double k_w = 1.5;         // 1/s; >= 0
  double slow_m = 0.5;      // distance below which v ramps down; > 0
  double stop_m = 0.0;      // 0 disables obstacle stopping
};
class GoalSeeker : public Controller {
 public:
  explicit GoalSeeker(const GoalSeekerOptions& o = GoalSeekerOptions{}) : o_(o) {}
  Command Act(const Observation& observation) override;

 private:
  GoalSeekerOptions o_;
};

}  // namespace flctune::sim
