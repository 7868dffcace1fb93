// A consumer of the installed flctune: runs a controller file on a scenario
// set without noise, as `flctune eval --no-noise` does, and prints one line
// per episode: "INDEX OUTCOME TIME_S" (time with 17 significant digits).
//   consumer CONTROLLER SCENARIOS
#include <cstdio>
#include <exception>

#include "flctune/apps/controller_file.hpp"
#include "flctune/config.hpp"
#include "flctune/sim/episode.hpp"
#include "flctune/sim/scenario_set.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: consumer CONTROLLER SCENARIOS\n");
    return 2;
  }
  try {
    const flctune::sim::RobotConfig robot;  // TurtleBot2 defaults
    const flctune::apps::ControllerFile controller = flctune::apps::LoadControllerFile(argv[1]);
    flctune::sim::LoadOptions load;
    load.robot_radius_m = robot.robot.radius_m;
    const auto scenarios = flctune::sim::LoadScenarioSet(argv[2], load);
    flctune::sim::BatchOptions options;
    options.sensor_noise = false;
    options.world = robot.world;
    options.odometry = robot.odometry;
    const auto results = flctune::sim::RunBatch({flctune::apps::MakeControllerFactory(controller, robot)}, scenarios,
                                                robot.robot, robot.sensor, options);
    std::printf("flctune %s\n", FLCTUNE_VERSION);
    for (std::size_t i = 0; i < results.size(); ++i) {
      std::printf("%zu %s %.17g\n", i, flctune::sim::ToString(results[i].outcome), results[i].time_s);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
  return 0;
}
