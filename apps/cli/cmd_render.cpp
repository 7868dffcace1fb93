// `flctune render CONTROLLER --scenarios SET --index I -o FILE.svg`: runs one
// episode and draws it (sim/svg.hpp): obstacles, start, goal, the trajectory
// coloured by the fusion weight, a few sensor fans, and the controller's
// navigation pipeline (remembered points at the end, the first and last
// global path, carrots). Same noise as `eval`.
#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "flctune/base/atomic_file.hpp"
#include "flctune/sim/pipeline.hpp"
#include "flctune/sim/svg.hpp"
#include "sim_cli.hpp"

namespace flctune::cli {
namespace {

struct RenderArgs {
  SimArgs sim;
  long long index = 0;
  std::string out;
  int fans = 6;
  double scale = 60.0;
};

void RunRender(const RenderArgs& a) {
  const SimSetup s = LoadSimSetup(a.sim);
  std::vector<sim::TraceRow> trace;
  std::unique_ptr<sim::Controller> controller;
  const sim::EpisodeResult r = RunTracedEpisode(s, a.sim, a.index, &trace, &controller);
  const sim::Scenario& sc = s.scenarios[static_cast<std::size_t>(a.index)];
  sim::SvgOptions o;
  o.fans = a.fans;
  o.pixels_per_m = a.scale;
  if (const auto* p = dynamic_cast<const sim::PipelineController*>(controller.get())) {
    o.memory_points = p->memory().Points();
    o.first_path = p->guidance().first_path();
    o.path = p->guidance().path();
  }
  char title[256];
  std::snprintf(title, sizeof title, "%s: %s after %.1f s", sc.name.c_str(), sim::ToString(r.outcome), r.time_s);
  o.title = title;
  WriteFileAtomic(a.out, sim::RenderSvg(sc, trace, s.config.robot, s.config.sensor, o));
  std::printf("%s -> %s (%s, %.1f s, path %.2f m)\n", sc.name.c_str(), a.out.c_str(), sim::ToString(r.outcome), r.time_s,
              r.path_length_m);
}

}  // namespace

void AddRenderCommand(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand("render", "Draw one episode as SVG: obstacles, start, goal, trajectory coloured by fusion weight, sensor fans.");
  AddSimOptions(cmd, &args->sim);
  cmd->add_option("--index", args->index, "scenario index in the set (0-based)")->required();
  cmd->add_option("-o,--output", args->out, "output FILE.svg")->required();
  cmd->add_option("--fans", args->fans, "sensor fans drawn along the trajectory")->check(CLI::Range(0, 100))->capture_default_str();
  cmd->add_option("--scale", args->scale, "pixels per metre")->check(CLI::Range(1.0, 1000.0))->capture_default_str();
  cmd->callback([args] { RunRender(*args); });
}

}  // namespace flctune::cli
