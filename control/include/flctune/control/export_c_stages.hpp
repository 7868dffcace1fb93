// The navigation pipeline's stages (sim/pipeline.hpp) as C99, for the C export
// of a controller (`flctune export --format c`; core/export_c.hpp splices
// the text into NAME.h / NAME.c).
//
//   perception  the obstacle memory and the custom sectors of
//               ObstacleMemory::Update (sim/perception.hpp), operation for
//               operation: the same doubles, bit for bit. Its point pool
//               and cell hash are arrays in NAME_state (capacity from
//               PerceptionOptions::capacity): no allocation.
//   guidance    the path following of Guidance::Update (sim/guidance.hpp): the
//               carrot lookahead_m along the path, the goal distance as the
//               remaining path length, the goal fallback without a path.
//               The C code does not plan. The path comes with the
//               observation, as on the robot (the ROS node's `plan` topic):
//               from a global planner, or, to reproduce a simulated
//               episode, Guidance::path() after each step. So "map" and
//               "online" export the same code; what differs is who plans.
//               A path that does not end at the goal is extended to it, as
//               Guidance does with an outside path. Paths of more than
//               kCPlanCapacity points count as no path (and set
//               NAME_state.plan_too_long).
// Identity stages (PipelineOptions::identity parts) export nothing: the
// observation and state are then exactly core's.
#pragma once

#include <string>

#include "flctune/core/export_c.hpp"
#include "flctune/sim/pipeline.hpp"
#include "flctune/sim/sensor.hpp"

namespace flctune::control {

// Points of the path NAME_state holds (NAME_PLAN_CAPACITY in the header).
inline constexpr int kCPlanCapacity = 4096;

// The stages of `options` for the C functions prefixed `name` (a C
// identifier, as core::ExportC checks). Throws std::invalid_argument for
// invalid options or sensor.
core::CStageCode PipelineCStages(const sim::PipelineOptions& options, const sim::SensorDef& sensor,
                                 const std::string& name);

}  // namespace flctune::control
