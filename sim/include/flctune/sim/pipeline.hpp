// The navigation pipeline around a local controller (the paper's fuzzy
// controller, or the DWA baseline): perception, guidance, then the local
// controller, as ROS's move_base puts a costmap and a global planner around
// a local planner.
//
//   Observation (sensor frame, odometry pose)
//     -> perception (perception.hpp)   sector inputs from an obstacle memory
//     -> guidance   (guidance.hpp)     goal inputs from a path's carrot
//     -> local controller              Command
//
// PipelineController wraps any Controller: it rewrites the sector and goal
// fields of the Observation and hands it on; the local controller never
// knows. With PipelineOptions{} (no memory, the sensor's sectors, goal
// guidance) the wrapper is the identity and the local controller sees the
// observation unchanged, bit for bit.
//
// The Command it returns is the local controller's, plus the pipeline's
// diagnostics (carrot, the inputs after perception and guidance) for traces.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "flctune/sim/controller.hpp"
#include "flctune/sim/guidance.hpp"
#include "flctune/sim/perception.hpp"
#include "flctune/sim/sensor.hpp"

namespace flctune::sim {

struct PipelineOptions {
  PerceptionOptions perception;
  GuidanceOptions guidance;

  bool identity() const { return perception.identity() && guidance.mode == GuidanceMode::kGoal; }
};

// The first problem of either stage ("PerceptionOptions::memory_s = -1; ...") or nullopt.
std::optional<std::string> Validate(const PipelineOptions& options);

class PipelineController : public Controller {
 public:
  // Throws std::invalid_argument for a null local controller, or invalid
  // options or sensor.
  PipelineController(std::unique_ptr<Controller> local, const PipelineOptions& options, const SensorDef& sensor);

  void Begin(const EpisodeInfo& info) override;
  void Reset() override;
  Command Act(const Observation& observation) override;

  // The stages, for renders, traces and tests.
  const ObstacleMemory& memory() const { return memory_; }
  const Guidance& guidance() const { return guidance_; }

 private:
  std::unique_ptr<Controller> local_;
  PipelineOptions options_;
  ObstacleMemory memory_;
  Guidance guidance_;
};

// A factory that wraps each controller of `local` in a PipelineController
// (or returns `local` itself when options.identity()).
ControllerFactory MakePipelineFactory(ControllerFactory local, const PipelineOptions& options, const SensorDef& sensor);

}  // namespace flctune::sim
