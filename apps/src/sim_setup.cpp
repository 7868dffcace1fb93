#include "flctune/apps/sim_setup.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "flctune/sim/metrics.hpp"
#include "flctune/sim/scenario_set.hpp"

namespace flctune::apps {
namespace {

nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

sim::RobotConfig LoadRobotOrDefault(const std::string& robot_path) {
  return robot_path.empty() ? sim::RobotConfig{} : sim::LoadRobotConfig(robot_path);
}

std::vector<sim::Scenario> LoadScenariosFor(const std::string& spec, const sim::RobotConfig& config) {
  sim::LoadOptions lo;
  lo.robot_radius_m = config.robot.radius_m;
  std::vector<sim::Scenario> scenarios = sim::LoadScenarioSet(spec, lo);
  if (scenarios.empty()) throw std::invalid_argument(spec + ": the scenario set is empty");
  return scenarios;
}

SimSetup MakeSimSetup(sim::RobotConfig config, ControllerFile controller, std::vector<sim::Scenario> scenarios) {
  SimSetup s;
  s.config = std::move(config);
  s.controller = std::move(controller);
  s.factory = MakeControllerFactory(s.controller, s.config);
  s.scenarios = std::move(scenarios);
  CheckControllerOnScenarios(s.controller, s.scenarios, s.config.robot);
  return s;
}

SimSetup LoadSimSetup(const std::string& controller_path, const std::string& scenarios_spec,
                      const std::string& robot_path) {
  // The controller is read and compiled before the scenarios, so that its errors come first.
  SimSetup s;
  s.config = LoadRobotOrDefault(robot_path);
  s.controller = LoadControllerFile(controller_path);
  s.factory = MakeControllerFactory(s.controller, s.config);
  s.scenarios = LoadScenariosFor(scenarios_spec, s.config);
  CheckControllerOnScenarios(s.controller, s.scenarios, s.config.robot);
  return s;
}

sim::BatchOptions BatchOptionsFor(const SimSetup& s, std::uint64_t seed, bool sensor_noise) {
  sim::BatchOptions b;
  b.noise_seed = seed;
  b.sensor_noise = sensor_noise;
  b.world = s.config.world;
  b.odometry = s.config.odometry;
  return b;
}

nlohmann::json EvaluationJson(const SimSetup& s, const std::string& controller_name,
                              const std::string& scenarios_name, std::uint64_t seed, bool sensor_noise,
                              const std::vector<sim::EpisodeResult>& results) {
  const sim::Aggregate g = sim::Summarize(results);
  nlohmann::json j;
  j["controller"] = controller_name;
  j["scenarios"] = scenarios_name;
  j["robot"] = s.config.name;
  j["seed"] = seed;
  j["sensor_noise"] = sensor_noise;
  j["aggregates"] = {{"episodes", g.episodes},
                     {"success_rate", Number(g.success_rate)},
                     {"collision_rate", Number(g.collision_rate)},
                     {"timeout_rate", Number(g.timeout_rate)},
                     {"mean_time", Number(g.mean_time_s)},
                     {"mean_path_ratio", Number(g.mean_path_ratio)},
                     {"mean_barn_score", Number(g.mean_barn_score)},
                     {"mean_min_clearance_m", Number(g.mean_min_clearance_m)},
                     {"mean_abs_dw_dt_radps2", Number(g.mean_abs_dw_dt_radps2)}};
  nlohmann::json eps = nlohmann::json::array();
  for (std::size_t i = 0; i < results.size(); ++i) {
    const sim::EpisodeResult& r = results[i];
    eps.push_back({{"index", i},
                   {"name", s.scenarios[i].name},
                   {"outcome", sim::ToString(r.outcome)},
                   {"time_s", Number(r.time_s)},
                   {"path_length_m", Number(r.path_length_m)},
                   {"path_ratio", Number(r.path_ratio)},
                   {"shortest_path_m", Number(s.scenarios[i].shortest_path_m)},
                   {"min_clearance_m", Number(r.min_clearance_m)},
                   {"mean_abs_dw_dt_radps2", Number(r.mean_abs_dw_dt_radps2)},
                   {"barn_score", Number(r.barn_score)},
                   {"final_goal_distance_m", Number(r.final_goal_distance_m)}});
  }
  j["episodes"] = eps;
  return j;
}

}  // namespace flctune::apps
