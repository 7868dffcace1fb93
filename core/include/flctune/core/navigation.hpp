// The navigation controller: one fuzzy engine with the paper's schema, run
// as a TFLC (goal tracking) and an OAFLC (obstacle avoidance) fused by a
// weight x (configs/controllers/README.md).
//
//   inputs   goal_distance [m], goal_heading [rad, + = goal to the left],
//            sector_left, sector_center, sector_right [m, min depth of each
//            20 deg sector], obstacle_distance [m, min over the field of view]
//   outputs  tracking_v, tracking_w, avoid_v, avoid_w, fusion (x in [0, 1])
//
// One control step, NavigationController::Evaluate(in, scratch):
//
//   1. sensor policy (NaN = invalid reading, e.g. inside the 0.4 m blind
//      spot or beyond the maximum range), per sector and for
//      obstacle_distance, with a memory in the scratch:
//        valid reading r          -> r; remember (r, age 0)
//        NaN, and the last valid reading was < blind_spot_near_m at most
//          blind_spot_memory_s ago -> min_range_m   (entered the blind spot)
//        NaN otherwise            -> max_range_m   (nothing in range)
//      obstacle_distance := min(its own resolved value, the three sectors)
//      so a sector that went blind also counts as the nearest obstacle
//      (unless obstacle_includes_sectors is off: then its own value alone).
//      Every call advances the memory's clock by control_period_s.
//   2. goal inputs: a non-finite goal_distance is taken as 0 (stop: the
//      tracking block's Zero set), a non-finite goal_heading as 0; a finite
//      heading is wrapped into [-pi, pi].
//   3. the compiled engine evaluates all five outputs at once;
//   4. fusion: x = clamp(fusion, 0, 1) (NaN -> 0: avoidance only);
//        v = x tracking_v + (1 - x) avoid_v,  w = x tracking_w + (1 - x) avoid_w
//      (a NaN tracking or avoid output counts as 0: no rule fired and the
//      FLL default is nan), then v is clamped to [-max_speed_mps,
//      max_speed_mps] and w to [-max_turn_rate_radps, max_turn_rate_radps].
//
// A NavigationController is const after construction and shareable between
// threads; all per-episode state (sensor memory, the engine's scratch) is in
// the caller's NavigationScratch: one per episode, Reset() between episodes.
#pragma once

#include <string>
#include <vector>

#include "flctune/core/compiled.hpp"
#include "flctune/core/engine.hpp"

namespace flctune::core {

// Indices of the schema's variables in an Engine, resolved by name once.
struct NavigationSchema {
  // Input indices.
  int goal_distance = -1, goal_heading = -1;
  int sector_left = -1, sector_center = -1, sector_right = -1;
  int obstacle_distance = -1;
  // Output indices.
  int tracking_v = -1, tracking_w = -1, avoid_v = -1, avoid_w = -1, fusion = -1;

  // The names, in the order above (inputs, then outputs).
  static const std::vector<std::string>& InputNames();
  static const std::vector<std::string>& OutputNames();

  // Resolves every index by name. Throws std::invalid_argument naming each
  // missing variable, e.g. "navigation schema: engine 'x' has no input
  // variable 'sector_left' (inputs: a, b)". Extra variables are allowed
  // (they are evaluated with NaN inputs and their outputs ignored).
  static NavigationSchema Resolve(const Engine& engine);
};

struct NavigationOptions {
  // Depth sensor range [m]: readings outside it reach the controller as NaN.
  // Defaults: Asus Xtion near mode, 0.4-3.0 m. 0 < min_range_m < max_range_m.
  double min_range_m = 0.4;
  double max_range_m = 3.0;
  // A NaN sector means "very near" (min_range_m) when its last valid reading
  // was below blind_spot_near_m [m] at most blind_spot_memory_s [s] ago: the
  // obstacle has entered the blind spot. Otherwise NaN means "far"
  // (max_range_m). blind_spot_near_m in [min_range_m, max_range_m];
  // blind_spot_memory_s >= 0 (0: only a NaN at the very next step counts).
  double blind_spot_near_m = 0.8;
  double blind_spot_memory_s = 1.0;
  // Time between two Evaluate calls [s] (the sensor rate, 30 Hz); the
  // memory's clock. > 0.
  double control_period_s = 1.0 / 30.0;
  // Command limits (Kobuki): |v| <= max_speed_mps [m/s], |w| <=
  // max_turn_rate_radps [rad/s] (180 deg/s; the gyro degrades above
  // 110 deg/s = 1.92 rad/s, which the hand-made rule set stays under). > 0.
  double max_speed_mps = 0.70;
  double max_turn_rate_radps = 3.141592653589793;
  // obstacle_distance is the minimum of its own reading and the three
  // sectors (the paper's sensor: the sectors lie inside the field of view
  // that obstacle_distance covers). Off when a perception stage gives
  // obstacle_distance its own window, which may be narrower than sectors
  // that reach beside the robot (sim/perception.hpp). Default true.
  bool obstacle_includes_sectors = true;

  // Every violated rule, e.g. "NavigationOptions::min_range_m = -1; must be
  // > 0"; empty when valid.
  std::vector<std::string> Validate() const;
};

struct NavigationInputs {
  double goal_distance_m = 0.0;
  double goal_heading_rad = 0.0;     // + = goal to the left
  double sector_left_m = 0.0;        // NaN = invalid reading
  double sector_center_m = 0.0;
  double sector_right_m = 0.0;
  double obstacle_distance_m = 0.0;
};

struct NavigationOutputs {
  double tracking_v = 0.0;  // [m/s]   TFLC, as the engine gave it
  double tracking_w = 0.0;  // [rad/s]
  double avoid_v = 0.0;     // [m/s]   OAFLC
  double avoid_w = 0.0;     // [rad/s]
  double fusion = 0.0;      // x in [0, 1] after clamping (1 = tracking only)
  double v_mps = 0.0;       // fused, clamped command
  double w_radps = 0.0;     // fused, clamped command, + = counter-clockwise
};

// Per-episode state of a NavigationController: the engine's scratch and the
// sensor memory. Made by NavigationController::MakeScratch.
class NavigationScratch {
 public:
  // A new episode: forget the sensor memory and the engine's previous values.
  void Reset();

  // Sensor inputs after the NaN policy at the last Evaluate (for logs and
  // tests): left, center, right, obstacle_distance [m].
  double resolved(int k) const { return resolved_[k]; }

 private:
  friend class NavigationController;
  Scratch engine_;
  std::vector<double> inputs_, outputs_;
  // Sensor memory, index 0..3 = left, center, right, obstacle_distance.
  double last_valid_m_[4];
  double age_s_[4];          // time since the last valid reading
  double resolved_[4];
};

class NavigationController {
 public:
  // Compiles `engine` and resolves the schema. Throws std::invalid_argument
  // when the engine is invalid (Engine::Validate), a schema variable is
  // missing (NavigationSchema::Resolve), or `options` is invalid
  // (NavigationOptions::Validate; the message lists every problem).
  explicit NavigationController(const Engine& engine, NavigationOptions options = {});

  NavigationScratch MakeScratch() const;

  // One control step (see the header comment). Never throws, never
  // allocates. Precondition: `scratch` came from this controller's
  // MakeScratch.
  NavigationOutputs Evaluate(const NavigationInputs& in, NavigationScratch& scratch) const;

  const NavigationOptions& options() const { return options_; }
  const NavigationSchema& schema() const { return schema_; }
  const CompiledEngine& engine() const { return compiled_; }

 private:
  double ResolveSensor(double reading, int k, NavigationScratch& s) const;

  CompiledEngine compiled_;
  NavigationSchema schema_;
  NavigationOptions options_;
};

}  // namespace flctune::core
