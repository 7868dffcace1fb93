// The DWA baseline: the dynamic window approach of ROS's dwa_local_planner
// (base_local_planner's SimpleTrajectoryGenerator + ScoredSamplingPlanner),
// as a local controller of the navigation pipeline (pipeline.hpp), so that
// the fuzzy controller can be compared with what ROS users run today.
//
// One control step (DwaController::ActWith):
//   1. goal    within xy_goal_tolerance_m of the final goal: stop.
//   2. costmap a robot-centred grid (costmap_resolution_m) of the obstacle
//              memory's points (perception.hpp), inflated as costmap_2d's
//              inflation layer does, by distance d from the nearest obstacle
//              cell (centre to centre):
//                d = 0                       254 LETHAL
//                d <= radius + padding       253 INSCRIBED
//                d <= inflation_radius_m     252 exp(-cost_scaling_factor (d - radius - padding))
//                beyond                      0
//   3. window  the velocities reachable in sim_period_s from the measured
//              (v, w): v in [max(0, v - acc_v dt), min(max_v, v + acc_v dt)],
//              w in [max(-max_w, w - acc_w dt), min(max_w, w + acc_w dt)],
//              with the robot's own limits (RobotDef: max_v_mps, max_w_radps,
//              max_accel_mps2, max_alpha_radps2). vx_samples x vth_samples
//              evenly spaced velocities, ends included (a zero is inserted
//              where a range crosses it, as ROS's VelocityIterator does).
//              A sample slower than min_trans_vel_mps that also turns slower
//              than min_rot_vel_radps is skipped (ROS's rule).
//   4. arcs    every sample held for sim_time_s: an exact circular arc
//              (a straight line for w = 0), checked at points no farther
//              apart than sim_granularity_m and angular_sim_granularity_rad,
//              the start and the end included.
//   5. score   a trajectory with a point on a LETHAL or INSCRIBED cell, or
//              outside the costmap, is rejected. Otherwise (all in metres):
//                cost = path_distance_bias * (path_dist(end) + path_dist(front))
//                     + goal_distance_bias * (goal_dist(end) + goal_dist(front))
//                     + occdist_scale * max cell cost along the trajectory
//              path_dist: distance to the local path (the guidance path from
//              its point nearest the robot to the last point within
//              local_costmap_m / 2 of the robot; the straight line to the
//              goal when there is no path); goal_dist: distance to the local
//              goal (that last point); front: the point forward_point_distance_m
//              ahead of the end along its heading (ROS's alignment and
//              goal-front critics; the path-alignment term is dropped once the
//              robot is within forward_point_distance_m of the goal, as ROS
//              does). ROS measures cells and multiplies by the resolution:
//              the same as metres.
//   6. command the cheapest trajectory's (v, w); ties go to the earlier sample.
//              No valid trajectory: stop; after rotate_after_s without one,
//              turn in place towards the carrot at rotate_vel_radps (move_base's
//              rotate recovery) until a trajectory is valid again.
//
// Differences from ROS, and why: path and goal distances are Euclidean, not
// the wavefront distances through free cells of ROS's MapGrid (the same in
// the open; the guidance path already goes around what the planner knows).
// There is no oscillation critic and no y velocity (a differential drive).
//
// Cost per step: O(obstacle cells x inflation stencil + samples x points);
// no allocation after construction.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "flctune/sim/pipeline.hpp"
#include "flctune/sim/robot.hpp"

namespace flctune::sim {

// Defaults: dwa_local_planner's documented defaults (ROS wiki,
// DWAPlanner.cfg) unless said otherwise; the velocity and acceleration
// limits are the robot's (RobotDef), not keys.
struct DwaOptions {
  double sim_time_s = 1.7;                  // arc duration [s]; (0, 10]
  // The dynamic window's period [s]; (0, 2]. ROS: 1 / controller_frequency.
  // 0.2 (move_base at 5 Hz), not ROS's 0.05: with the Kobuki's 1 m/s^2 and
  // 2 rad/s^2 a 0.05 s window never reaches min_trans_vel or min_rot_vel
  // from rest, and the planner could not start.
  double sim_period_s = 0.2;
  double sim_granularity_m = 0.025;         // point spacing along an arc [m]; (0, 1]
  double angular_sim_granularity_rad = 0.1; // ... in heading [rad]; (0, 1]
  int vx_samples = 3;                       // [1, 100]
  int vth_samples = 20;                     // [1, 200]
  double min_trans_vel_mps = 0.1;           // [0, 2]
  double min_rot_vel_radps = 0.4;           // [0, 10]
  double path_distance_bias = 32.0;         // [0, 1000]
  double goal_distance_bias = 24.0;         // [0, 1000]
  double occdist_scale = 0.01;              // [0, 100]
  double forward_point_distance_m = 0.325;  // [0, 5]; 0: no alignment / goal-front terms
  double xy_goal_tolerance_m = 0.10;        // [0, 5]
  // Added to the robot radius for the inscribed (collision) test [m]; [0, 1].
  // costmap_2d's footprint_padding default.
  double footprint_padding_m = 0.01;
  // Local costmap (costmap_2d): cell side, inflation (inflation layer
  // defaults) and extent (the TurtleBot's 4 m x 4 m rolling window).
  double costmap_resolution_m = 0.05;       // [0.01, 0.5]
  double inflation_radius_m = 0.55;         // [0, 3]
  double cost_scaling_factor = 10.0;        // [0, 100]
  double local_costmap_m = 4.0;             // [0.5, 20]
  // Recovery (not part of the DWA; move_base's rotate recovery, shortened:
  // move_base waits controller_patience = 15 s).
  double rotate_after_s = 1.0;              // [0, 60]
  double rotate_vel_radps = 1.0;            // (0, 10]
};

// "DwaOptions::sim_time_s = 0; must be in (0, 10]" or nullopt.
std::optional<std::string> Validate(const DwaOptions& options);

// One velocity sample.
struct DwaVelocity {
  double v_mps = 0.0, w_radps = 0.0;
};

// The samples of the dynamic window around the measured (v, w), in the
// order they are scored (v outer, w inner), the minimum-velocity rule applied.
std::vector<DwaVelocity> DynamicWindowSamples(const DwaOptions& options, const RobotDef& robot, double v_mps,
                                              double w_radps);
// As above, into `out` (reuses its capacity).
void DynamicWindowSamplesInto(const DwaOptions& options, const RobotDef& robot, double v_mps, double w_radps,
                              std::vector<DwaVelocity>* out);

// The pose after holding (v, w) for t seconds from `start` (exact arc).
Pose2 ArcPose(const Pose2& start, double v_mps, double w_radps, double t_s);
// The number of intervals an arc is checked in (>= 1): the point spacing
// is at most sim_granularity_m and angular_sim_granularity_rad.
int ArcSteps(const DwaOptions& options, double v_mps, double w_radps);

// The inflation cost of a cell at distance d_m from the nearest obstacle
// cell (254 lethal, 253 inscribed, decaying to 0 at inflation_radius_m).
std::uint8_t InflationCost(const DwaOptions& options, double robot_radius_m, double d_m);
constexpr std::uint8_t kDwaLethal = 254;
constexpr std::uint8_t kDwaInscribed = 253;

// The robot-centred local costmap of step 2.
class DwaCostmap {
 public:
  DwaCostmap(const DwaOptions& options, double robot_radius_m, double reach_m);
  // Recentres on `centre` and rebuilds from the points (odometry frame).
  void Build(Vec2 centre, const std::vector<Vec2>& points);
  // The cost at a point; nullopt outside the grid.
  std::optional<std::uint8_t> Cost(double x_m, double y_m) const;

 private:
  struct Stamp {
    int dx, dy;
    std::uint8_t cost;
  };
  double res_ = 0.05;
  int inner_ = 0;            // cells from the centre cell where Cost() answers
  int half_ = 0, size_ = 0;  // cells from the centre cell to the edge; side
  long cx0_ = 0, cy0_ = 0;   // the centre cell (global cell indices)
  std::vector<Stamp> stencil_;
  std::vector<std::uint8_t> cost_, obstacle_;
};

// The terms of one scored trajectory (for tests and traces).
struct DwaScore {
  bool valid = false;
  double path_m = 0.0, goal_m = 0.0, obstacle_cost = 0.0, total = 0.0;
};

// The local path and goal of step 5.
struct DwaLocalPlan {
  // The local path: from the path point nearest the robot (a projection on
  // the polyline) along the path to where it leaves the local window (or its
  // end); at least one point. The last point is the local goal.
  std::vector<Vec2> points;
  Vec2 front_goal;            // the goal of the forward point
  bool use_front_path = true; // false within forward_point_distance_m of the goal

  Vec2 local_goal() const { return points.back(); }
};

// The local plan of a robot at `robot` on `path` (odometry frame; fewer than
// two points: the straight line to `goal`), into `plan` (reuses its capacity).
void MakeLocalPlan(const DwaOptions& options, const std::vector<Vec2>& path, Vec2 robot, Vec2 goal,
                   DwaLocalPlan* plan);

// Scores one trajectory (step 5) on `costmap` and `plan`.
DwaScore ScoreTrajectory(const DwaOptions& options, const DwaCostmap& costmap, const DwaLocalPlan& plan,
                         const Pose2& start, DwaVelocity sample);

// The distance from `p` to the plan's local path / local goal [m].
double PathDistance(const DwaLocalPlan& plan, Vec2 p);
double GoalDistance(const DwaLocalPlan& plan, Vec2 p);

class DwaController : public PipelineAwareController {
 public:
  // Throws std::invalid_argument for invalid options or robot.
  DwaController(const DwaOptions& options, const RobotDef& robot);

  void Reset() override;
  Command ActWith(const Observation& o, const PipelineView& view) override;

  const DwaOptions& options() const { return options_; }

 private:
  DwaOptions options_;
  RobotDef robot_;
  DwaCostmap costmap_;
  std::vector<Vec2> points_;
  std::vector<DwaVelocity> samples_;
  DwaLocalPlan plan_;
  double invalid_since_s_ = -1.0;  // < 0: the last step had a valid trajectory
};

// DWA controllers inside the navigation pipeline (always wrapped, even with
// PipelineOptions{}: the DWA needs the memory). Throws std::invalid_argument
// for invalid options.
ControllerFactory MakeDwaFactory(const DwaOptions& options, const PipelineOptions& pipeline, const RobotDef& robot,
                                 const SensorDef& sensor);

}  // namespace flctune::sim
