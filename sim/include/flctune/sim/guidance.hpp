// Guidance stage of the navigation pipeline: what the tracking controller
// steers to.
//
// Modes
//   goal    the final goal itself (the paper's controller): the goal inputs
//           pass through unchanged.
//   map     a global path on the scenario's static map (a map_server map, or
//           the generator's walls and boxes), planned on a costmap
//           (planner.hpp) inflated by the robot radius plus margin_m. The
//           map and the path from the scenario's start are built once per
//           scenario and planner settings and shared by every genome and
//           thread (PriorMapCache). What the sensor sees is added to an
//           observed layer on top (observe_in_map_mode), so the robot
//           replans around people and unmapped clutter.
//           Without a map (a robot: the ROS node's episode has no scenario
//           map, Scenario::map_known is false) it follows a path planned
//           outside, given with the observations (Observation::plan_m, a
//           planner's nav_msgs/Path), and does not plan itself: replanning
//           is that planner's job. A path that does not end at the goal is
//           extended to it. Until the first path, and while the given path
//           is empty, the goal fallback below.
//   online  no prior map (the BARN rules): the observed layer alone, over a
//           grid spanning start and goal plus online_margin_m. Unknown
//           cells are free, so the first plan is the straight line; dead
//           ends and clusters become walls the planner routes around once
//           they have been seen.
//
// The tracking controller's inputs, in map and online mode:
//   goal_heading  = bearing of the CARROT, the point lookahead_m further
//                   along the path than the path point nearest the robot;
//   goal_distance = the path length from that nearest point to the goal
//                   (so the robot still slows down and stops at the goal).
//
// Observed layer: every update_period_s, each valid ray's end cell gets two
// hits and each cell it passes through loses one (a NaN ray clears from
// clear_nan_beyond_m to the maximum range, the perception stage's rule); a
// cell with two or more hits is an obstacle (stamps in planner.hpp). So
// noise needs two readings to make an obstacle, and a cell seen free again
// is cleared.
//
// Replanning, at most once per min_replan_interval_s: when there is no path
// yet; when the robot is farther than replan_distance_m from the path; when
// an obstacle appears on the path within the next replan_lookahead_m; or
// when the robot has made less than 0.2 m of progress along the path in
// stuck_s (blocked). When no path exists the tracking inputs fall back to
// the goal (mode goal) until the next plan.
//
// Cost per control step: O(rays * cells per ray) every update_period_s, a
// path search on replanning only; no allocation after Begin() (an outside
// path is copied when a new one arrives).
#pragma once

#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "flctune/sim/controller.hpp"
#include "flctune/sim/planner.hpp"
#include "flctune/sim/sensor.hpp"

namespace flctune::sim {

enum class GuidanceMode { kGoal, kMap, kOnline };
const char* ToString(GuidanceMode mode);
// "goal", "map", "online"; throws std::invalid_argument naming the choices.
GuidanceMode GuidanceModeFromString(const std::string& name);

struct GuidanceOptions {
  GuidanceMode mode = GuidanceMode::kGoal;
  double lookahead_m = 1.0;             // carrot distance along the path [m]; (0, 10]
  PlannerOptions planner;               // grid, inflation and costs; robot_radius_m is the robot's
  bool observe_in_map_mode = true;      // map mode: plan around what the sensor sees too
  double update_period_s = 0.1;         // observed-layer update period [s]; [0, 10] (0: every step)
  double replan_distance_m = 0.6;       // [m]; > 0
  double replan_lookahead_m = 3.0;      // path checked for new obstacles [m]; >= 0
  double min_replan_interval_s = 0.5;   // [s]; [0, 60]
  double stuck_s = 4.0;                 // [s]; > 0
  double online_margin_m = 4.0;         // online grid: start/goal box grown by this [m]; [0.5, 100]
  double clear_nan_beyond_m = 0.8;      // [m]; >= 0 (see the header comment)
};

// "GuidanceOptions::lookahead_m = 0; must be in (0, 10]" or nullopt.
std::optional<std::string> Validate(const GuidanceOptions& options);

// A scenario's static map as the planner sees it, and the path from the
// scenario's start. Immutable once built.
struct PriorMap {
  CostLayer layer;
  PlanResult initial;  // from scenario.start to scenario.goal
};

// Lazily built prior maps of one scenario, one per planner setting; shared
// by copies of the scenario (Scenario::prior_maps) and safe to use from any
// thread. Deterministic: a map is a pure function of (scenario, options).
class PriorMapCache {
 public:
  std::shared_ptr<const PriorMap> Get(const Scenario& scenario, const PlannerOptions& options);

 private:
  struct Entry {
    PlannerOptions options;
    std::once_flag once;
    std::shared_ptr<const PriorMap> map;
  };
  std::mutex mu_;
  std::vector<std::shared_ptr<Entry>> entries_;
};

// Gives every scenario an empty cache (LoadScenarioSet does this).
void AttachPriorMapCaches(std::vector<Scenario>& scenarios);

// Why `options` cannot guide on `scenario`, or nullopt: map mode on a
// scenario whose map is unknown (Scenario::map_known), or a start or goal
// inside a static obstacle or closer to one than the robot radius.
std::optional<std::string> CheckGuidance(const Scenario& scenario, const GuidanceOptions& options);

// The tracking inputs of one step.
struct GuidanceOutput {
  double goal_distance_m = 0.0, goal_heading_rad = 0.0;
  Vec2 carrot;            // odometry frame
  bool has_carrot = false;
};

class Guidance {
 public:
  // Throws std::invalid_argument for invalid options or sensor.
  Guidance(const GuidanceOptions& options, const SensorDef& sensor);

  // A new episode. Map mode takes the prior map from info.scenario (its
  // cache when it has one, else built here).
  void Begin(const EpisodeInfo& info);
  GuidanceOutput Update(const Observation& o);

  // The current path (odometry frame), the first path of the episode, and
  // how many times the episode planned or took an outside path (for
  // renders, traces and tests).
  const std::vector<Vec2>& path() const { return path_.points; }
  const std::vector<Vec2>& first_path() const { return first_path_; }
  int plans() const { return plans_; }
  const CostLayer* observed() const { return observed_.width() > 0 ? &observed_ : nullptr; }
  const GuidanceOptions& options() const { return options_; }

 private:
  void Observe(const Observation& o);
  void Replan(Vec2 from, double t);
  void AdoptOutsidePlan(const Observation& o);
  void SetRemaining();  // remaining_ from path_.points
  void ResetCell(int ix, int iy, int delta);

  GuidanceOptions options_;
  SensorDef sensor_;
  std::vector<double> ray_cos_, ray_sin_;
  std::shared_ptr<const PriorMap> prior_;
  CostLayer observed_;
  std::vector<std::uint8_t> hits_;
  Planner planner_;
  PlanResult path_;
  std::vector<double> remaining_;  // path length from point k to the goal
  std::vector<Vec2> first_path_;
  Vec2 goal_;
  std::size_t progress_ = 0;       // index of the nearest path point
  double last_plan_s_ = -1e300, last_update_s_ = -1e300;
  double best_remaining_m_ = 0.0, best_remaining_s_ = 0.0;
  bool new_obstacle_ = false;
  int plans_ = 0;
  bool outside_plan_ = false;           // map mode without a map: the path comes from Observation::plan_m
  std::uint64_t plan_version_ = 0;      // the outside path followed
};

}  // namespace flctune::sim
