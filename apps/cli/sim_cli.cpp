#include "sim_cli.hpp"

#include <stdexcept>

#include "flctune/core/formats.hpp"
#include "flctune/sim/scenario_set.hpp"

namespace flctune::cli {

void AddSimOptions(CLI::App* cmd, SimArgs* a) {
  cmd->add_option("CONTROLLER", a->controller,
                  "controller TOML (configs/controllers/*.toml: rule set + perception + guidance) or a bare rule set "
                  "(.fll, .fis, .fcl, .json: camera only, goal guidance)")
      ->required();
  cmd->add_option("--scenarios", a->scenarios,
                  "scenario set: a TOML file (configs/scenarios) or a shorthand such as room:count=20,seed=1 "
                  "or barn:PATH")
      ->required();
  cmd->add_option("--robot", a->robot, "robot TOML (configs/robots/*.toml); default: TurtleBot2, Xtion near mode");
  cmd->add_option("--seed", a->seed, "sensor-noise seed (episode i uses noise key i)")->capture_default_str();
  cmd->add_flag("--no-noise", a->no_noise, "noiseless depth readings");
}

SimSetup LoadSimSetup(const SimArgs& a) {
  SimSetup s;
  if (!a.robot.empty()) s.config = sim::LoadRobotConfig(a.robot);
  s.controller = apps::LoadControllerFile(a.controller);
  s.factory = apps::MakeControllerFactory(s.controller, s.config);
  sim::LoadOptions lo;
  lo.robot_radius_m = s.config.robot.radius_m;
  s.scenarios = sim::LoadScenarioSet(a.scenarios, lo);
  if (s.scenarios.empty()) throw std::invalid_argument(a.scenarios + ": the scenario set is empty");
  apps::CheckControllerOnScenarios(s.controller, s.scenarios, s.config.robot);
  return s;
}

sim::BatchOptions BatchOptionsFor(const SimSetup& s, const SimArgs& a) {
  sim::BatchOptions b;
  b.noise_seed = a.seed;
  b.sensor_noise = !a.no_noise;
  b.world = s.config.world;
  b.odometry = s.config.odometry;
  return b;
}

sim::EpisodeResult RunTracedEpisode(const SimSetup& s, const SimArgs& a, long long index,
                                    std::vector<sim::TraceRow>* trace, std::unique_ptr<sim::Controller>* keep) {
  const long long n = static_cast<long long>(s.scenarios.size());
  if (index < 0 || index >= n) {
    throw std::invalid_argument("--index " + std::to_string(index) + " is out of range: the set '" + a.scenarios +
                                "' has " + std::to_string(n) + " scenarios (0.." + std::to_string(n - 1) + ")");
  }
  std::unique_ptr<sim::Controller> controller = s.factory();
  sim::EpisodeOptions eo;
  eo.noise_seed = a.seed;
  eo.noise_key = static_cast<std::uint64_t>(index);  // the same noise as `flctune eval`
  eo.sensor_noise = !a.no_noise;
  eo.world = s.config.world;
  eo.odometry = s.config.odometry;
  eo.trace = trace;
  trace->reserve(static_cast<std::size_t>(s.scenarios[static_cast<std::size_t>(index)].timeout_s * s.config.sensor.rate_hz) + 2);
  const sim::EpisodeResult r =
      sim::RunEpisode(s.scenarios[static_cast<std::size_t>(index)], s.config.robot, s.config.sensor, *controller, eo);
  if (keep) *keep = std::move(controller);
  return r;
}

}  // namespace flctune::cli
