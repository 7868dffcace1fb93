// SVG pictures of an episode: obstacles, start, goal, the trajectory coloured
// by the fusion weight x (blue: tracking, x = 1; red: avoidance, x = 0; grey
// when the controller reports no fusion), and a few sensor fans (the three
// 20-degree sectors drawn to their readings; pale to max range when NaN).
// Moving obstacles are drawn at t = 0 with their waypoint path dashed.
// World y points up; the picture is flipped so it does too.
#pragma once

#include <string>
#include <vector>

#include "flctune/sim/episode.hpp"
#include "flctune/sim/robot.hpp"
#include "flctune/sim/scenario.hpp"
#include "flctune/sim/sensor.hpp"

namespace flctune::sim {

struct SvgOptions {
  double pixels_per_m = 60.0;  // scale; (0, 1000]
  int fans = 6;                // sensor fans along the trajectory; [0, 100]
  std::string title;           // drawn top-left when not empty
  // Navigation-pipeline overlays (pipeline.hpp), each drawn when not empty:
  // the obstacle memory at the end (purple dots), the episode's first global
  // path (grey, dashed) and its last (green), and the carrot of every 15th
  // trace row (orange dots; rows with a finite carrot_x_m).
  std::vector<Vec2> memory_points;
  std::vector<Vec2> first_path, path;
};

// A complete SVG document. `trace` may be empty (the scenario alone).
// Throws std::invalid_argument for invalid options.
std::string RenderSvg(const Scenario& scenario, const std::vector<TraceRow>& trace, const RobotDef& robot,
                      const SensorDef& sensor, const SvgOptions& options = SvgOptions{});

}  // namespace flctune::sim
