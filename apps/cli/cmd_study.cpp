// `flctune study STUDY.toml --out DIR [--resume] [--force] [--seeds 1,2] [--threads N]`:
// campaigns x seeds, then every tuned controller against its hand-made
// template and the reference controllers on held-out families
// (apps/study.hpp; reference: configs/studies/README.md).
//
// The study file is checked completely (campaigns, controllers, families,
// overlaps) before anything is written. SIGINT / SIGTERM stop after the
// current generation or family and exit 130 / 143; `--resume` continues, and
// a finished campaign or family is reused, so the files equal those of an
// uninterrupted run.
#include <cstdio>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "commands.hpp"
#include "flctune/apps/study.hpp"
#include "output.hpp"
#include "stop_signal.hpp"

namespace flctune::cli {
namespace {

struct StudyArgs {
  std::string study;
  std::string out;
  bool resume = false;
  bool force = false;
  int threads = -1;
  std::vector<std::uint64_t> seeds;
  ProgressArgs progress;
};

void RunStudyCommand(const StudyArgs& a) {
  apps::StudyConfig config = apps::LoadStudy(a.study);
  if (a.threads >= 0) config.threads = a.threads;
  if (!a.seeds.empty()) {
    std::set<std::uint64_t> unique(a.seeds.begin(), a.seeds.end());
    if (unique.size() != a.seeds.size()) throw CLI::ValidationError("--seeds: a seed appears twice");
    config.seeds = a.seeds;
  }
  apps::StudyOptions o;
  o.out_dir = a.out.empty() ? "runs/study-" + config.name : a.out;
  o.resume = a.resume;
  o.force = a.force;
  o.stop = &StopRequested();
  if (ResolveProgress(a.progress) != ProgressMode::kNone) {
    o.status = [](const std::string& line) {
      std::fprintf(stderr, "study: %s\n", line.c_str());
      std::fflush(stderr);
    };
  }
  InstallStopHandlers("\nflctune: stopping after this step (resumable); press Ctrl-C again to abort\n");
  apps::StudyResult r;
  try {
    r = apps::RunStudy(config, o);
  } catch (...) {
    RestoreDefaultHandlers();
    throw;
  }
  RestoreDefaultHandlers();
  if (r.status == apps::StudyStatus::kInterrupted) {
    const int signal = StopSignalNumber();
    std::fprintf(stderr, "flctune: study stopped; continue with: flctune study %s --out %s --resume\n", a.study.c_str(),
                 o.out_dir.c_str());
    throw Interrupted{signal != 0 ? signal : 2};
  }
  std::printf("%s\nstudy directory: %s (study.md, study.json, *.svg)\n", r.markdown.c_str(), o.out_dir.c_str());
}

}  // namespace

void AddStudyCommand(CLI::App& app) {
  auto args = std::make_shared<StudyArgs>();
  CLI::App* cmd = app.add_subcommand(
      "study", "Tune campaigns for several seeds and test them against hand-made and reference controllers on held-out "
               "families (configs/studies/README.md)");
  cmd->add_option("study", args->study, "Study TOML file")->required();
  cmd->add_option("--out", args->out, "Study directory (default runs/study-<name>)");
  cmd->add_flag("--resume", args->resume, "Continue the study directory (finished campaigns and families are reused)");
  cmd->add_flag("--force", args->force, "Replace an existing study directory");
  cmd->add_option("--seeds", args->seeds,
                  "Campaign seeds instead of the file's `seeds`, e.g. --seeds 1,2 (part of what --resume checks)")
      ->delimiter(',');
  cmd->add_option("--threads", args->threads, "OpenMP threads (0 = OpenMP default); results do not depend on it")
      ->check(CLI::NonNegativeNumber);
  AddProgressOptions(cmd, &args->progress);
  cmd->callback([args] { RunStudyCommand(*args); });
}

}  // namespace flctune::cli
