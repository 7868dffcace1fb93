// `flctune trace CONTROLLER --scenarios SET --index I -o FILE.csv`: runs one
// episode and writes its per-step trace (sim/trace.hpp columns: time, pose,
// command, TFLC and OAFLC outputs, fusion weight, sector readings) — the
// data of the paper's Fig. 11. Same noise as `eval`.
#include <cstdio>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "output.hpp"
#include "flctune/sim/trace.hpp"
#include "sim_cli.hpp"

namespace flctune::cli {
namespace {

struct TraceArgs {
  SimArgs sim;
  long long index = 0;
  std::string out;
};

void RunTrace(const TraceArgs& a) {
  const SimSetup s = LoadSimSetup(a.sim);
  std::vector<sim::TraceRow> trace;
  const sim::EpisodeResult r = RunTracedEpisode(s, a.sim, a.index, &trace);
  std::ostringstream csv;
  sim::WriteTraceCsv(csv, trace);
  WriteOutput(a.out, csv.str());
  std::fprintf(SummaryStream(a.out), "%s -> %s (%zu rows; %s after %.1f s)\n", s.scenarios[static_cast<std::size_t>(a.index)].name.c_str(),
              a.out.c_str(), trace.size(), sim::ToString(r.outcome), r.time_s);
}

}  // namespace

void AddTraceCommand(CLI::App& app) {
  auto args = std::make_shared<TraceArgs>();
  CLI::App* cmd = app.add_subcommand("trace", "Write the per-step trace of one episode as CSV (the data of the paper's Fig. 11).");
  AddSimOptions(cmd, &args->sim);
  cmd->add_option("--index", args->index, "scenario index in the set (0-based)")->required();
  cmd->add_option("-o,--output", args->out, "output FILE.csv (- = stdout)")->required();
  cmd->callback([args] { RunTrace(*args); });
}

}  // namespace flctune::cli
