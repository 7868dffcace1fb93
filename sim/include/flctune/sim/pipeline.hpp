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
// knows. A local controller that plans on the stages themselves (the DWA
// baseline, dwa.hpp: a costmap of the memory's points, the guidance path)
// derives from PipelineAwareController and gets them through a PipelineView. With PipelineOptions{} (no memory, the sensor's sectors, goal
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

// The stages after this step's updates; valid during the call only.
struct PipelineView {
  const ObstacleMemory* memory = nullptr;  // null without a pipeline
  const Guidance* guidance = nullptr;      // its path() is in the odometry frame
  GuidanceOutput guidance_output;
};

// A local controller that reads the stages. Outside a pipeline, Act(o)
// calls ActWith(o, PipelineView{}): no memory, no path.
class PipelineAwareController : public Controller {
 public:
  virtual Command ActWith(const Observation& observation, const PipelineView& view) = 0;
  Command Act(const Observation& observation) override { return ActWith(observation, PipelineView{}); }
};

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
  PipelineAwareController* aware_ = nullptr;  // local_, when it reads the stages
  PipelineOptions options_;
  ObstacleMemory memory_;
  Guidance guidance_;
};

// A factory that wraps each controller of `local` in a PipelineController
// (or returns `local` itself when options.identity()).
ControllerFactory MakePipelineFactory(ControllerFactory local, const PipelineOptions& options, const SensorDef& sensor);

}  // namespace flctune::sim
