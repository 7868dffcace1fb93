// Gazebo SDF worlds -> static obstacles; the BARN benchmark worlds.
//
// What is read
//   Only the <world><model> entries (recursively their nested <model>s);
//   the <world><state> section, which repeats poses of a saved simulation,
//   is ignored unless SdfImportOptions::use_state_poses (see there). For every <link><collision><geometry>:
//     world_T_geometry = world_T_model * model_T_link * link_T_collision
//   where each T comes from a <pose>x y z roll pitch yaw</pose> (default
//   identity; rotation R = Rz(yaw) Ry(pitch) Rx(roll), as SDF defines it).
//   SDF 1.7+ <pose> attributes: degrees="true" (angles in degrees) is
//   honoured; relative_to may name only the element's default frame (the
//   parent model for a link or nested model, "world" for a world's model,
//   the link for a collision); any other frame, and a rotation_format other
//   than euler_rpy, is a ParseError "file:line" (frame graphs are not resolved).
//   Geometry -> Obstacle (2-D footprint on the ground plane):
//     <box><size>sx sy sz</size>   -> kBox: the rectangle bounding the
//                                      projected box, aligned with its yaw
//                                      (exact when roll = pitch = 0)
//     <cylinder><radius>r</radius> -> kCircle (upright within 5 deg); a tilted
//                                      cylinder becomes the box bounding it
//     <sphere><radius>r</radius>   -> kCircle
//     <plane>                      -> skipped silently (the ground)
//     <mesh>, model:// <include>, other geometry -> skipped, with a warning
//   Geometry entirely above `ignore_above_m` (the robot drives under it) or
//   below the ground is skipped with a warning. Footprints that are exactly
//   equal (stacked boards of a shelf) are kept once. Models are taken at their
//   pose whether <static> or not (a world file is a scene at rest).
//
// BARN (Perille et al., SSRR 2020; data in ../shared/data/barn, README there)
//   A world is a 30 x 30-cell field of r = 0.075 m cylinders on a 0.15 m grid,
//   bordered by cylinder walls on the left (x = -4.425), right (x = -0.075)
//   and bottom (y = 0.075) rows; the top (y ~ 9.5) is open. The protocol used
//   here is the challenge runner's:
//     start (-2.25, 3.0), yaw +pi/2; goal 10 m straight ahead (-2.25, 13.0)
//     success: centre within 1.0 m of the goal; timeout 100 s
//   Nothing is added around the field: the scenario extent (used by the
//   occupancy grid, i.e. for reachability and the shortest path) is
//   x in [-5.0, 0.5], y in [-0.5, 14.5]; the space outside the side walls is
//   reachable only over the open top, as in Gazebo.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "flctune/sim/scenario.hpp"

namespace flctune::sim {

struct SdfImportOptions {
  // Collision geometry whose lowest point is higher than this is skipped: a
  // TurtleBot2 with its depth camera is ~0.5 m tall, so a shelf top at 1.2 m
  // is no obstacle. > 0, metres.
  double ignore_above_m = 1.0;
  // Take model and link poses from <world><state> where it names them
  // (state poses are world poses), as Gazebo does when it loads a saved
  // world. Default false: only <world><model> poses are read, and <state> is
  // ignored entirely. Why the option exists: in the TurtleBot2
  // turtlebot_corridor.world the <model> poses are the insertion poses (8
  // parallel walls) and only the <state> poses form the corridor Gazebo shows;
  // in the BARN worlds both agree. Obstacles are never duplicated either way.
  bool use_state_poses = false;
};

std::optional<std::string> Validate(const SdfImportOptions& options);

struct SdfWorld {
  std::string world_name;               // <world name='...'>
  std::vector<Obstacle> obstacles;      // static footprints, in file order
  std::vector<std::string> warnings;    // "file:line: model 'm' collision 'c': <mesh> skipped (...)"
  Vec2 min_corner, max_corner;          // bounds of the obstacles (0 when there are none)
};

// Reads an SDF world from a string; `file` names it in messages.
// Throws flctune::ParseError "file:line: message" for malformed XML (unclosed
// or mismatched tags), a missing <world>, a <pose> that is not 6 finite
// numbers, a box <size> missing or not 3 positive finite numbers, a
// cylinder/sphere <radius> missing, non-positive or not finite.
SdfWorld ParseSdfWorld(const std::string& text, const std::string& file, const SdfImportOptions& options = {});

// Reads the file at `path`. Throws ParseError(path, 0, ...) when it cannot be read.
SdfWorld ImportSdfWorld(const std::string& path, const SdfImportOptions& options = {});

// A scenario from an SDF world with the given start and goal; extent = bounds
// of obstacles, start and goal, grown by `margin_m`. shortest_path_m is not
// computed here (see grid.hpp / LoadScenarioSet).
Scenario SdfScenario(const std::string& path, const Pose2& start, const Vec2& goal, double margin_m = 1.0,
                     const SdfImportOptions& options = {});

// BARN protocol constants (see above).
struct BarnProtocol {
  Pose2 start{-2.25, 3.0, 1.5707963267948966};
  Vec2 goal{-2.25, 13.0};
  double goal_tolerance_m = 1.0;
  double timeout_s = 100.0;
  Vec2 min_corner{-5.0, -0.5};
  Vec2 max_corner{0.5, 14.5};
};

// One BARN world as a scenario named "barn/world_N" (N from the file name).
// Throws ParseError like ImportSdfWorld.
Scenario BarnScenario(const std::string& world_path, const BarnProtocol& protocol = {});

// The world_N.world files of a folder sorted by N (numerically); files not
// matching world_<digits>.world are ignored. Throws ParseError(folder, 0, ...)
// when the folder cannot be read or holds no such file.
std::vector<std::string> BarnWorldFiles(const std::string& folder);

}  // namespace flctune::sim
