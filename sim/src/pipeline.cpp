#include "flctune/sim/pipeline.hpp"

#include <stdexcept>

namespace flctune::sim {

std::optional<std::string> Validate(const PipelineOptions& o) {
  if (auto e = Validate(o.perception)) return e;
  return Validate(o.guidance);
}

PipelineController::PipelineController(std::unique_ptr<Controller> local, const PipelineOptions& options,
                                       const SensorDef& sensor)
    : local_(std::move(local)),
      options_(options),
      memory_(options.perception, sensor),
      guidance_(options.guidance, sensor) {
  if (!local_) throw std::invalid_argument("PipelineController: null local controller");
  aware_ = dynamic_cast<PipelineAwareController*>(local_.get());
}

void PipelineController::Begin(const EpisodeInfo& info) {
  memory_.Reset();
  guidance_.Begin(info);
  local_->Begin(info);
}

void PipelineController::Reset() {
  memory_.Reset();
  local_->Reset();
}

Command PipelineController::Act(const Observation& o) {
  Observation local = o;
  const SectorInputs s = memory_.Update(o);
  local.sector_left_m = s.left_m;
  local.sector_center_m = s.center_m;
  local.sector_right_m = s.right_m;
  local.obstacle_distance_m = s.obstacle_m;
  const GuidanceOutput g = guidance_.Update(o);
  local.goal_distance_m = g.goal_distance_m;
  local.goal_heading_rad = g.goal_heading_rad;

  Command c = aware_ ? aware_->ActWith(local, PipelineView{&memory_, &guidance_, g}) : local_->Act(local);
  if (g.has_carrot) {
    c.carrot_x_m = g.carrot.x_m;
    c.carrot_y_m = g.carrot.y_m;
  }
  c.input_goal_distance_m = local.goal_distance_m;
  c.input_goal_heading_rad = local.goal_heading_rad;
  c.input_sector_left_m = local.sector_left_m;
  c.input_sector_center_m = local.sector_center_m;
  c.input_sector_right_m = local.sector_right_m;
  c.input_obstacle_distance_m = local.obstacle_distance_m;
  return c;
}

ControllerFactory MakePipelineFactory(ControllerFactory local, const PipelineOptions& options, const SensorDef& sensor) {
  if (!local) throw std::invalid_argument("MakePipelineFactory: empty local factory");
  if (auto e = Validate(options)) throw std::invalid_argument(*e);
  if (auto e = Validate(sensor)) throw std::invalid_argument(*e);
  if (options.identity()) return local;
  return [local, options, sensor]() -> std::unique_ptr<Controller> {
    return std::make_unique<PipelineController>(local(), options, sensor);
  };
}

}  // namespace flctune::sim
