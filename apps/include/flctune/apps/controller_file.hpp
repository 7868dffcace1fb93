// Controller files: a rule set plus the navigation pipeline around it.
//
// A controller is what `eval`, `compare`, `render`, `trace` and a campaign's
// `template` take. It is either
//   (a) a bare rule set (.fll, .fis, .fcl, .json): the paper's controller,
//       camera only (no memory, the sensor's sectors) and goal guidance; or
//   (b) a controller TOML (configs/controllers/*.toml; every key but `rules`
//       optional, defaults as in sim/pipeline.hpp):
//
//   description = "hand-made rules + memory + map guidance"
//   rules = "paper_handmade.fll"   # * the rule set, relative to this file
//   [perception]                   # sim/perception.hpp
//   memory_s = 3.0                 # s; 0 = no memory
//   memory_range_m = 4.0
//   memory_cell_m = 0.05
//   clear_margin_m = 0.15
//   clear_width_m = 0.05
//   clear_nan_beyond_m = 0.8
//   capacity = 4096
//   sectors = "sensor" | "custom"  # custom: the three angles below (deg)
//   center_deg = 10.0              # centre sector [-c, c]
//   outer_deg = 90.0               # left [c, o], right [-o, -c]
//   obstacle_deg = 90.0            # obstacle_distance over [-h, h]
//   [guidance]                     # sim/guidance.hpp, sim/planner.hpp
//   mode = "goal" | "map" | "online"
//   lookahead_m = 1.0
//   observe_in_map_mode = true
//   update_period_s = 0.1
//   replan_distance_m = 0.6
//   replan_lookahead_m = 3.0
//   min_replan_interval_s = 0.5
//   stuck_s = 4.0
//   online_margin_m = 4.0
//   clear_nan_beyond_m = 0.8
//   resolution_m = 0.1             # planner grid
//   margin_m = 0.1                 # inflation beyond the robot radius
//   cost_radius_m = 0.6
//   cost_weight = 3.0
//   heuristic_weight = 1.0
//   escape_m = 0.3
//
// (c) the DWA baseline (sim/dwa.hpp): a [dwa] table instead of `rules`
//     (every key of sim::DwaOptions, e.g. sim_time_s = 1.7, vx_samples = 3,
//     path_distance_bias = 32.0; configs/controllers/dwa.toml lists them
//     all), with the same [perception] (memory_s > 0: the costmap is built
//     from the memory) and [guidance] tables.
//
// The planner's robot radius is always the robot's (RobotDef::radius_m), not
// a key. Unknown keys, wrong types and values the options' Validate()
// rejects are flctune::ParseError "file:line: key: message"; so is a
// missing or unreadable rule set (at the `rules` line).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "flctune/core/engine.hpp"
#include "flctune/core/navigation.hpp"
#include "flctune/sim/controller.hpp"
#include "flctune/sim/dwa.hpp"
#include "flctune/sim/pipeline.hpp"
#include "flctune/sim/robot_config.hpp"
#include "flctune/sim/scenario.hpp"

namespace flctune::apps {

struct ControllerFile {
  std::string path;         // the file as given
  std::string rules_path;   // the rule set (for a bare rule set: `path`; empty for a DWA)
  std::string description;
  core::Engine rules;       // empty for a DWA
  std::optional<sim::DwaOptions> dwa;  // set: the DWA baseline instead of rules
  sim::PipelineOptions pipeline;
  int mode_line = 0;        // line of [guidance] mode, for messages (0: none)
  int dwa_line = 0;         // line of [dwa] (0: none)

  bool is_toml() const { return rules_path != path; }
  bool is_dwa() const { return dwa.has_value(); }
};

// True when `path` names a controller TOML (by its extension).
bool IsControllerToml(const std::string& path);

// Reads a controller TOML or a bare rule set. Throws flctune::ParseError.
ControllerFile LoadControllerFile(const std::string& path);
// A controller TOML from text; `file` names it and anchors `rules`.
ControllerFile ParseControllerToml(const std::string& text, const std::string& file);

// The controller as TOML with every key written (exact numbers), naming its
// rule set as `rules_ref` (written as given: a path relative to where the
// TOML will be), or, with `dwa`, the DWA's [dwa] table instead of `rules`.
// ParseControllerToml reads it back to the same options.
std::string WriteControllerToml(const std::string& description, const std::string& rules_ref,
                                const sim::PipelineOptions& pipeline,
                                const std::optional<sim::DwaOptions>& dwa = std::nullopt);

// The pipeline for a robot: the planner's radius is the robot's.
sim::PipelineOptions PipelineForRobot(sim::PipelineOptions pipeline, const sim::RobotDef& robot);

// The compiled rule set with NavigationOptions from robot, sensor and the
// pipeline's perception (the local controller of MakeControllerFactory).
// Throws std::invalid_argument "PATH: ..." when the rule set lacks the
// navigation schema (or the controller is a DWA: it has no rule set).
std::shared_ptr<const core::NavigationController> MakeNavigationController(const ControllerFile& controller,
                                                                          const sim::RobotConfig& robot);

// One sim::Controller per call: the DWA, or the compiled rule set (NavigationOptions
// from robot and sensor) inside the pipeline. Throws std::invalid_argument
// "PATH: ..." when the rule set lacks the navigation schema.
sim::ControllerFactory MakeControllerFactory(const ControllerFile& controller, const sim::RobotConfig& robot);
// The same from parts (a decoded genome: engine and pipeline).
sim::ControllerFactory MakeControllerFactory(std::shared_ptr<const core::NavigationController> rules,
                                             const sim::PipelineOptions& pipeline, const sim::RobotDef& robot,
                                             const sim::SensorDef& sensor);

// DWA controllers in the pipeline (the planner's radius the robot's).
// Throws std::invalid_argument for invalid options.
sim::ControllerFactory MakeDwaControllerFactory(const sim::DwaOptions& dwa, const sim::PipelineOptions& pipeline,
                                                const sim::RobotDef& robot, const sim::SensorDef& sensor);

// Refuses a controller whose guidance cannot run on every scenario (map mode
// on a world without a map, a start or goal inside an obstacle):
// flctune::ParseError "CONTROLLER:LINE: guidance.mode: ..." naming the
// first such scenario.
void CheckControllerOnScenarios(const ControllerFile& controller, const std::vector<sim::Scenario>& scenarios,
                                const sim::RobotDef& robot);

}  // namespace flctune::apps
