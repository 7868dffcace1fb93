// A scenario: the world an episode runs in, as plain data.
//
// Scenarios come from seeded generators (room, corridor, dynamic), importers
// (Gazebo SDF, ROS map_server maps) or explicit TOML lists (scenario_set.hpp).
// Coordinates are world metres, x right, y up, yaw counter-clockwise from +x.
// A Scenario knows nothing of controllers or genomes; it is copied into a
// Box2D world by the episode runner.
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace flctune::sim {

class PriorMapCache;  // guidance.hpp
class StaticScene;    // static_scene.hpp

struct Vec2 {
  double x_m = 0.0;
  double y_m = 0.0;
};

struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

// One obstacle. Static unless `waypoints` has two or more points.
struct Obstacle {
  enum class Shape { kBox, kCircle, kSegment };
  Shape shape = Shape::kBox;
  Pose2 pose;                 // centre and orientation (kBox, kCircle); unused for kSegment
  double half_width_m = 0.1;  // kBox: half extent along the box's local x
  double half_height_m = 0.1; // kBox: half extent along the box's local y
  double radius_m = 0.1;      // kCircle
  Vec2 a, b;                  // kSegment: end points (a wall of zero thickness)

  // Moving obstacles (kinematic bodies): the centre moves through the
  // waypoints at `speed_mps` (0.2-1.0 m/s in the generators), then either
  // loops back to the first (`loop`) or reverses (ping-pong).
  std::vector<Vec2> waypoints;
  double speed_mps = 0.0;
  bool loop = false;

  bool moving() const { return waypoints.size() >= 2 && speed_mps > 0.0; }
};

struct Scenario {
  std::string name;     // e.g. "room:seed=7/3", "barn/world_12"
  std::string source;   // where it came from (generator spec or file), for reports
  Pose2 start;
  Vec2 goal;
  std::vector<Obstacle> obstacles;
  // Axis-aligned extent of the world (for rendering and grids); obstacles
  // and walls lie inside.
  Vec2 min_corner, max_corner;

  double goal_tolerance_m = 0.25;  // success: robot centre within this of the goal
  double timeout_s = 60.0;         // episode time limit
  // Length of the shortest collision-free path from start to goal for the
  // robot's inflated radius on an occupancy grid (static obstacles); used for
  // the path ratio and the optimal time. Negative when not computed.
  double shortest_path_m = -1.0;

  // Whether a robot may be given this world's static obstacles as a map
  // (guidance mode "map", guidance.hpp). False for the BARN worlds, whose
  // challenge rules give no map.
  bool map_known = true;
  // Planning maps of the static obstacles, built on first use and shared by
  // every copy of this scenario (and so by every genome and thread); null:
  // each episode builds its own. Derived data: never part of the scenario's
  // identity.
  std::shared_ptr<PriorMapCache> prior_maps;

  // Optional cache: the static obstacles prepared for ray casts, distances
  // and region queries (a uniform grid on large maps), shared read-only by
  // every copy of this scenario, every episode and every thread.
  // LoadScenarioSet fills it for large scenes (ShareStaticScenes,
  // static_scene.hpp), once per distinct map. A World uses it only when its
  // fingerprint matches `obstacles`, so editing the obstacles afterwards is
  // safe (the World then builds its own); null: each World builds its own.
  std::shared_ptr<const StaticScene> static_scene;
};

}  // namespace flctune::sim
