// Scenario sets: what `--scenarios SET` names on the command line.
//
// A SET is either
//   (a) a shorthand  KIND:key=value,key=value,...
//         room:count=20,seed=1,obstacle_count=30     (generators.hpp; any RoomOptions key)
//         corridor:count=5,seed=2,segments=4         (CorridorOptions keys)
//         dynamic:count=5,seed=3,moving_count=6      (DynamicOptions keys, RoomOptions keys for the room)
//         barn:PATH[,first=N][,count=K]              (a world file, or a folder of world_N.world)
//         sdf:PATH,start_x=..,start_y=..[,start_yaw=..],goal_x=..,goal_y=..
//         map:PATH.yaml,start_x=..,start_y=..[,start_yaw=..],goal_x=..,goal_y=..
//         map:PATH.yaml,count=N,seed=S[,first=..][,min_path_m=..][,max_path_m=..][,clearance_m=..]
//             [,timeout_s=..][,goal_tolerance_m=..][,max_attempts=..][,unknown_is_occupied=..]
//       map: with a start and a goal is one scenario; without them it samples
//       `count` start/goal pairs on the map (map_sampling.hpp): start and goal
//       clearance_m = 0.3 m beyond the robot radius from the obstacles and
//       the map's edge, shortest path in [min_path_m = 3, max_path_m = unlimited] m, start yaw
//       uniform, timeout_s = max(60, 4 * shortest path / 0.3 m/s) unless given,
//       max_attempts = 100 draws per scenario, names "map/STEM:seed=S/i"
//       (i = first .. first + count - 1; scenario i does not depend on count).
//       The map is imported once for all of them. Mixing start/goal with the
//       sampling keys is an error.
//       Relative paths resolve against LoadOptions::base_dir (empty: the
//       current directory). count defaults to 10 and seed to 1.
//   (b) a set TOML file (configs/scenarios/*.toml). Arrays of tables, loaded
//       in file order; relative paths resolve against the TOML's folder:
//         description = "text"                      # optional
//         [[room]]      count = 20  seed = 1  <RoomOptions keys>
//         [[corridor]]  count = 5   seed = 2  <CorridorOptions keys>
//         [[dynamic]]   count = 5   seed = 3  <DynamicOptions and RoomOptions keys>
//         [[barn]]      path = "../../../shared/data/barn"  first = 0  count = 50
//         [[sdf]]       path = "world.sdf"  start = [x, y, yaw]  goal = [x, y]
//                       goal_tolerance_m, timeout_s, margin_m = 1.0, ignore_above_m = 1.0,
//                       use_state_poses = false, name
//         [[map]]       path = "map.yaml"   start = [x, y, yaw]  goal = [x, y]
//                       goal_tolerance_m, timeout_s, unknown_is_occupied = true, name
//         [[map]]       path = "map.yaml"   count = 20  seed = 1     # sampled: no start/goal
//                       first = 0, clearance_m = 0.3, min_path_m = 3.0, max_path_m (unlimited),
//                       timeout_s (from the path), goal_tolerance_m = 0.25, max_attempts = 100,
//                       unknown_is_occupied = true, name (prefix of "NAME:seed=S/i")
//         [[scenario]]  name, start = [x, y, yaw], goal = [x, y],
//                       min_corner = [x, y], max_corner = [x, y] (default: bounds + 1 m),
//                       goal_tolerance_m = 0.25, timeout_s = 60
//           [[scenario.obstacle]]
//             shape = "box" | "circle" | "segment"
//             pose = [x, y] or [x, y, yaw]      # box, circle: centre (yaw of a box)
//             size_m = [w, h]                   # box: full sizes
//             radius_m = r                      # circle
//             a = [x, y]  b = [x, y]            # segment end points
//             waypoints = [[x, y], ...]  speed_mps = 0.5  loop = false   # moving (optional)
//       start_yaw (and the third value of start) defaults to 0.
//
// Every scenario of the set is checked on the inflated occupancy grid
// (grid.hpp) and gets shortest_path_m; a blocked or unreachable goal is an
// error naming the scenario.
//
// Errors: flctune::ParseError, what() = "file:line: message" for TOML (unknown
// key with its line and a suggestion, wrong type, count = 0, empty set,
// unknown table such as [[rooom]], bad importer input, unreachable goal, a
// sampled map with no free space for the robot or whose attempts run out), and
// "SPEC: message" for a shorthand (the spec string in place of the file).
// Generator options that fail Validate() are reported with the same location.
#pragma once

#include <string>
#include <vector>

#include "flctune/sim/scenario.hpp"

namespace flctune::sim {

struct LoadOptions {
  double robot_radius_m = 0.178;  // inflation for reachability and the shortest path; [0, 5]
  double resolution_m = 0.05;     // occupancy-grid cell; (0, 1]
  std::string base_dir;           // resolves relative paths of a shorthand; "" = current directory
};

// Loads a set (shorthand or TOML path, see above). Throws flctune::ParseError.
std::vector<Scenario> LoadScenarioSet(const std::string& spec_or_path, const LoadOptions& options = {});

// Parses set TOML text; `file` names it in messages and anchors relative paths.
std::vector<Scenario> ParseScenarioSetToml(const std::string& text, const std::string& file,
                                           const LoadOptions& options = {});

}  // namespace flctune::sim
