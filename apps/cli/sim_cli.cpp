#include "sim_cli.hpp"

#include <stdexcept>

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

SimSetup LoadSimSetup(const SimArgs& a) { return apps::LoadSimSetup(a.controller, a.scenarios, a.robot); }

sim::BatchOptions BatchOptionsFor(const SimSetup& s, const SimArgs& a) {
  return apps::BatchOptionsFor(s, a.seed, !a.no_noise);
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
