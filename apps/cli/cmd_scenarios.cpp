// `flctune scenarios SET [--json] [--radius R] [--resolution M]`: list and
// describe the scenarios of a set (sim/scenario_set.hpp): name, source,
// obstacle count, moving count, start, goal, shortest path.
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.hpp"
#include "flctune/sim/scenario_set.hpp"

namespace flctune::cli {
namespace {

struct ScenariosArgs {
  std::string set;
  bool json = false;
  bool with_obstacles = false;
  double radius_m = 0.178;
  double resolution_m = 0.05;
};

int MovingCount(const sim::Scenario& sc) {
  int n = 0;
  for (const sim::Obstacle& o : sc.obstacles) n += o.moving() ? 1 : 0;
  return n;
}

nlohmann::json ObstaclesJson(const sim::Scenario& sc) {
  nlohmann::json arr = nlohmann::json::array();
  for (const sim::Obstacle& o : sc.obstacles) {
    nlohmann::json j;
    switch (o.shape) {
      case sim::Obstacle::Shape::kBox:
        j = {{"shape", "box"}, {"pose", {o.pose.x_m, o.pose.y_m, o.pose.yaw_rad}},
             {"size_m", {2.0 * o.half_width_m, 2.0 * o.half_height_m}}};
        break;
      case sim::Obstacle::Shape::kCircle:
        j = {{"shape", "circle"}, {"pose", {o.pose.x_m, o.pose.y_m}}, {"radius_m", o.radius_m}};
        break;
      case sim::Obstacle::Shape::kSegment:
        j = {{"shape", "segment"}, {"a", {o.a.x_m, o.a.y_m}}, {"b", {o.b.x_m, o.b.y_m}}};
        break;
    }
    if (o.moving()) {
      nlohmann::json w = nlohmann::json::array();
      for (const sim::Vec2& p : o.waypoints) w.push_back({p.x_m, p.y_m});
      j["waypoints"] = w;
      j["speed_mps"] = o.speed_mps;
      j["loop"] = o.loop;
    }
    arr.push_back(j);
  }
  return arr;
}

void RunScenarios(const ScenariosArgs& a) {
  sim::LoadOptions lo;
  lo.robot_radius_m = a.radius_m;
  lo.resolution_m = a.resolution_m;
  const std::vector<sim::Scenario> set = sim::LoadScenarioSet(a.set, lo);
  if (a.json) {
    nlohmann::json out;
    out["set"] = a.set;
    out["robot_radius_m"] = a.radius_m;
    out["resolution_m"] = a.resolution_m;
    out["count"] = set.size();
    nlohmann::json list = nlohmann::json::array();
    for (std::size_t i = 0; i < set.size(); ++i) {
      const sim::Scenario& sc = set[i];
      list.push_back({{"index", i},
                      {"name", sc.name},
                      {"source", sc.source},
                      {"obstacles", sc.obstacles.size()},
                      {"moving", MovingCount(sc)},
                      {"start", {sc.start.x_m, sc.start.y_m, sc.start.yaw_rad}},
                      {"goal", {sc.goal.x_m, sc.goal.y_m}},
                      {"goal_tolerance_m", sc.goal_tolerance_m},
                      {"timeout_s", sc.timeout_s},
                      {"min_corner", {sc.min_corner.x_m, sc.min_corner.y_m}},
                      {"max_corner", {sc.max_corner.x_m, sc.max_corner.y_m}},
                      {"shortest_path_m", sc.shortest_path_m}});
      if (a.with_obstacles) list.back()["obstacle_list"] = ObstaclesJson(sc);
    }
    out["scenarios"] = list;
    std::cout << out.dump(2) << "\n";
    return;
  }
  std::printf("%zu scenario(s) in %s (robot radius %.3f m, grid %.3f m)\n", set.size(), a.set.c_str(), a.radius_m,
              a.resolution_m);
  std::printf("%5s  %-28s %9s %6s  %-24s %-16s %9s  %s\n", "index", "name", "obstacles", "moving", "start (x, y, yaw)",
              "goal (x, y)", "path_m", "source");
  for (std::size_t i = 0; i < set.size(); ++i) {
    const sim::Scenario& sc = set[i];
    char start[64], goal[48];
    std::snprintf(start, sizeof start, "(%.2f, %.2f, %.2f)", sc.start.x_m, sc.start.y_m, sc.start.yaw_rad);
    std::snprintf(goal, sizeof goal, "(%.2f, %.2f)", sc.goal.x_m, sc.goal.y_m);
    std::printf("%5zu  %-28s %9zu %6d  %-24s %-16s %9.3f  %s\n", i, sc.name.c_str(), sc.obstacles.size(),
                MovingCount(sc), start, goal, sc.shortest_path_m, sc.source.c_str());
  }
}

}  // namespace

void AddScenariosCommand(CLI::App& app) {
  auto args = std::make_shared<ScenariosArgs>();
  CLI::App* cmd = app.add_subcommand(
      "scenarios",
      "List and describe a scenario set: name, source, obstacle and moving counts, start, goal, shortest path.\n"
      "SET: a set TOML (configs/scenarios/*.toml) or a shorthand: room:count=N,seed=S[,key=value...], "
      "corridor:..., dynamic:..., barn:PATH[,first=N,count=K], sdf:PATH,start_x=..,start_y=..,goal_x=..,goal_y=.., "
      "map:PATH.yaml,start_x=..,... (one scenario) or map:PATH.yaml,count=N,seed=S[,min_path_m=..,max_path_m=..,"
      "clearance_m=..] (N sampled start/goal pairs)");
  cmd->add_option("set", args->set, "scenario set: TOML file or shorthand")->required();
  cmd->add_flag("--json", args->json, "print JSON instead of a table");
  cmd->add_flag("--obstacles", args->with_obstacles, "with --json: also list every obstacle (same keys as [[scenario.obstacle]])");
  cmd->add_option("--radius", args->radius_m, "robot radius for the inflated grid, m")->capture_default_str();
  cmd->add_option("--resolution", args->resolution_m, "occupancy grid cell size, m")->capture_default_str();
  cmd->callback([args] { RunScenarios(*args); });
}

}  // namespace flctune::cli
