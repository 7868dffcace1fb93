// The campaign file: one TOML that says what to tune, on what, with what.
//
// Full key reference (types, defaults, meaning): configs/campaigns/README.md.
// Layout (every table and key optional unless marked *):
//
//   name = "quick"                     # default: the file's stem
//   description = "..."
//   template = "../controllers/paper_handmade.fll"   # * a rule set (.fll/.fis/.fcl/.json) or a controller
//                                      #   TOML (controller_file.hpp), relative to this file
//   seed = 1                           # campaign seed: optimizer draws, training noise
//   robot_config = "../robots/turtlebot2.toml"   # optional, before [robot]/[sensor]/[world]/[odometry]
//   threads = 0                        # OpenMP threads, 0 = OpenMP default
//   validate_every = 1                 # validate the incumbent every K generations
//   [scenarios]   train* validation* test*  (SET strings or scenario TOML paths),
//                 robot_radius_m, resolution_m (inflation / grid for shortest paths)
//   [tunable]     use_default_spec = true; [[tunable.breakpoints]] ...; [[tunable.constants]] ...;
//                 [[tunable.pipeline]] name, lower, upper (controller_codec.hpp)
//   [robot], [sensor], [world], [odometry]: a robot file's tables, same keys
//                 (sim/robot_config.hpp field tables; configs/robots/README.md)
//   [fitness]     aggregate = "mean" | "cvar", cvar_alpha, sensor_noise, [fitness.weights],
//                 objectives = ["failure_rate", "mean_time_s", ...] (method "nsga2" only)
//   [optimizer]   method = "ga" | "pso" | "cmaes" | "ga+nlopt" | "pso+nlopt" | "cmaes+nlopt" | "nsga2", refine_every,
//                 refine_at_end, seed_with_template, [optimizer.ga], [optimizer.pso], [optimizer.cmaes],
//                 [optimizer.nsga2], [optimizer.nlopt]
//   [budget]      generations, evaluations, wall_time_s, stagnation_generations, stagnation_tolerance
//   [report]      trajectories = 3
//   [islands]     migration_interval, migrants, topology = "ring" | "fully_connected"
//                 (used by `mpirun -np N flctune tune ... --islands`, islands.hpp)
//
// Two steps, both before a run writes anything:
//   LoadCampaign    TOML syntax, unknown keys (a typo gets "did you mean
//                   'x'?"), types, ranges (every options struct's
//                   Validate()), the template file exists, and the budget (an
//                   evaluation budget that cannot hold the initial population
//                   plus the reserved end refinement is impossible).
//   PrepareCampaign reads the template (checked against the navigation
//                   schema), builds the codec (the tunable spec against the
//                   template), loads each scenario set (empty sets rejected)
//                   and rejects a test set sharing scenarios with the
//                   training or validation set (the test must use scenarios
//                   the tuning never saw).
// Every error is a flctune::ParseError whose what() is
// "campaign.toml:LINE: key: message".
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "flctune/apps/controller_codec.hpp"
#include "flctune/apps/cost.hpp"
#include "flctune/apps/episode_metrics.hpp"
#include "flctune/core/codec.hpp"
#include "flctune/core/engine.hpp"
#include "flctune/optimizers/islands.hpp"
#include "flctune/optimizers/memetic.hpp"
#include "flctune/sim/odometry.hpp"
#include "flctune/sim/robot.hpp"
#include "flctune/sim/scenario.hpp"
#include "flctune/sim/sensor.hpp"
#include "flctune/sim/world.hpp"

namespace flctune::apps {

// A scenario set and where in the campaign file it was named.
struct ScenarioSetRef {
  std::string spec;  // as given (SET shorthand or a TOML path)
  std::string resolved;  // what was passed to sim::LoadScenarioSet (paths made absolute)
  int line = 0;
};

struct CampaignConfig {
  std::string file;          // the campaign TOML as given (messages)
  std::string name;          // default: the file stem
  std::string description;
  std::string template_path;  // absolute: a rule set or a controller TOML
  int template_line = 1;      // its line, for messages
  std::uint64_t seed = 1;
  int threads = 0;            // >= 0; 0 = OpenMP default
  int validate_every = 1;     // >= 1

  ScenarioSetRef train, validation, test;
  double robot_radius_m = 0.178;  // scenario inflation (sim::LoadOptions); default = robot.radius_m
  double grid_resolution_m = 0.05;

  bool use_default_spec = true;   // start from core::DefaultNavigationSpec()
  core::TunableSpec spec;         // the resolved spec (default groups + listed ones)
  // Pipeline genes after the rule set's ([[tunable.pipeline]]), and their lines.
  std::vector<PipelineGene> pipeline_genes;
  std::vector<int> pipeline_gene_lines;

  // Optional robot file (sim/robot_config.hpp), applied before [robot],
  // [sensor] and [world]; absolute; empty = none.
  std::string robot_config_path;
  sim::RobotDef robot;
  // The [sensor] preset the sensor started from: "near", "far", "lidar360",
  // or "" when a robot_config without a preset gave the sensor.
  std::string sensor_preset = "near";
  sim::SensorDef sensor;
  sim::WorldDef world;
  sim::OdometryDef odometry;  // [odometry]; default: the controller gets the true pose

  FitnessOptions fitness;

  // method, ga, pso, nlopt, refine_every, refine_at_end, stopping (the budget).
  // ga.seed and pso.seed are the campaign seed.
  opt::MemeticOptions optimizer;
  bool seed_with_template = true;  // the template's genome is one individual of the initial population

  int report_trajectories = 3;     // test scenarios drawn in report.md; [0, 20]

  // Migration of the island model (`tune --islands`, one island per MPI
  // rank); unused by a single-process or master–worker run.
  opt::IslandOptions islands;
};

// Command-line overrides applied on top of the file: "key.path=value" with a
// TOML value ("optimizer.method=pso+nlopt", "budget.generations=5"); a value
// that is not TOML is taken as a string. Errors name "--set key=value".
struct CampaignOverrides {
  std::vector<std::string> set;
  bool has_seed = false;
  std::uint64_t seed = 0;
  bool has_threads = false;
  int threads = 0;
};

// Reads and checks a campaign (see the header comment). Throws
// flctune::ParseError "file:line: key: message" for any problem; never
// returns a config a run could fail on before its first episode.
CampaignConfig LoadCampaign(const std::string& path, const CampaignOverrides& overrides = {});
// As LoadCampaign, from text; `file` names it and anchors relative paths.
CampaignConfig ParseCampaign(const std::string& text, const std::string& file,
                             const CampaignOverrides& overrides = {});

// What PrepareCampaign loads: the inputs of a run, ready to use.
struct CampaignInputs {
  core::Engine template_engine;
  sim::PipelineOptions template_pipeline;  // the template controller's pipeline (none for a bare rule set)
  ControllerCodec codec;                   // rule-set genes, then pipeline genes
  std::vector<sim::Scenario> train, validation, test;
};

// Throws flctune::ParseError "file:line: key: message" (the line of the key
// that named the failing input).
CampaignInputs PrepareCampaign(const CampaignConfig& config);

// The campaign with every default filled in, as TOML that ParseCampaign reads
// back to the same config (paths absolute, numbers exact). With
// include_threads = false the `threads` line is left out (a fingerprint that
// does not depend on the machine: resuming with another thread count is fine).
std::string WriteResolvedCampaign(const CampaignConfig& config, bool include_threads = true);
// The reference docs of the campaign's field tables ([optimizer.ga] ...
// [optimizer.nlopt], [budget], [islands], [fitness.weights]) with a
// campaign's defaults; configs/campaigns/README.md holds it (a test keeps it
// equal).
std::string CampaignTablesReference();

// The initial population/swarm size of the configured method.
int InitialBatchSize(const CampaignConfig& config);

}  // namespace flctune::apps
