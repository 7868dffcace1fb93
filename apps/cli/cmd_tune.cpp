// `flctune tune CAMPAIGN.toml [--out DIR] [--seed N] [--threads N] [--resume]
// [--force] [--set key=value]... [--islands | --master-worker]`: run a tuning
// campaign (apps/campaign.hpp).
//
// Under MPI (`mpirun -np N flctune tune ... --islands` or `--master-worker`)
// every rank runs this command; rank 0 prints and writes the run directory.
// An MPI launch of N > 1 ranks without either flag is refused (N copies of a
// single-process run would write one directory at once). An error every
// rank meets at the start (apps::StartError) ends all ranks normally; an
// error on one rank during the run ends the job (MPI_Abort).
//
// Everything is checked before anything is written (campaign_config.hpp);
// a bad campaign exits 1 with "file:line: key: message". Ctrl-C (SIGINT) or
// SIGTERM (what Slurm sends before it kills a job) finishes the current
// generation, writes the checkpoint and exits 130 or 143 (output.hpp), so a
// job script can tell "preempted, resume me" from a failure (1)
// (under mpirun, Ctrl-C ends the whole job instead: mpirun follows the
// forwarded SIGINT with SIGTERM and SIGKILL; the last completed generation's
// checkpoint resumes it);
// `--resume` continues to the same result. Progress (--progress, --quiet):
// a live line on a terminal, one line per generation otherwise.
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "output.hpp"
#include "flctune/apps/campaign.hpp"
#include "flctune/apps/campaign_config.hpp"
#include "flctune/optimizers/communicator.hpp"

namespace flctune::cli {
namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_stop_signal{0};  // the first stop signal received

// False on MPI ranks other than 0: one rank says it, all of them stop.
bool g_announce_stop = true;

extern "C" void OnStopSignal(int signal) {
  // Async-signal-safe: an atomic store and write(2). A second signal kills
  // the process the default way.
  int none = 0;
  g_stop_signal.compare_exchange_strong(none, signal);
  g_stop.store(true);
  static const char kMessage[] = "\nflctune: stopping after this generation (checkpoint follows); press Ctrl-C again to abort\n";
  if (g_announce_stop) {
    const ssize_t ignored = ::write(STDERR_FILENO, kMessage, sizeof kMessage - 1);
    (void)ignored;
  }
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

std::string Duration(double s) {
  if (!std::isfinite(s)) return "--";
  char buf[32];
  const long t = static_cast<long>(s + 0.5);
  if (t >= 3600) {
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  }
  return buf;
}

struct TuneArgs {
  std::string campaign;
  std::string out;
  std::uint64_t seed = 0;
  int threads = -1;
  bool resume = false;
  bool force = false;
  bool islands = false;
  bool master_worker = false;
  std::vector<std::string> set;
  ProgressArgs progress;
};

// 130 after SIGINT, 143 after SIGTERM.
Interrupted StopCode() {
  const int s = g_stop_signal.load();
  return Interrupted{s != 0 ? s : SIGINT};
}

void PrintResult(const TuneArgs& a, const apps::TuneResult& r) {
  if (r.status == apps::TuneStatus::kInterrupted) {
    const Interrupted stop = StopCode();
    std::fprintf(stderr, "flctune: stopped by %s after generation %d; checkpoint written to %s/checkpoint.json; "
                 "continue with: flctune tune %s --out %s --resume%s\n",
                 stop.signal == SIGTERM ? "SIGTERM" : "SIGINT", r.generations, r.run_dir.c_str(), a.campaign.c_str(),
                 r.run_dir.c_str(), a.islands ? " --islands (same number of ranks)" : "");
    std::fflush(stderr);
    throw stop;
  }
  std::printf("run directory: %s\n", r.run_dir.c_str());
  if (!r.front_summary.empty()) {
    std::printf("%d generations, %llu training evaluations, %.1f s\n%s", r.generations,
                static_cast<unsigned long long>(r.evaluations), r.total_s, r.front_summary.c_str());
    return;
  }
  if (r.islands > 1) std::printf("%d islands, %llu migrants accepted (migrations.csv)\n", r.islands,
                                 static_cast<unsigned long long>(r.migrations));
  std::printf("%d generations, %llu training evaluations, %.1f s; validation cost: hand-made %.4f, tuned %.4f (generation %d)\n\n",
              r.generations, static_cast<unsigned long long>(r.evaluations), r.total_s, r.template_validation_cost,
              r.best_validation_cost, r.best_generation);
  std::printf("%s", apps::ComparisonMarkdown(r.comparison).c_str());
}

void RunTune(const TuneArgs& a, const CLI::App& cmd) {
  const bool mpi = a.islands || a.master_worker;
  if (!mpi && opt::LaunchedWithSeveralRanks()) {
    throw std::runtime_error(
        "tune: started by an MPI launcher with several ranks, but neither --islands nor --master-worker was given "
        "(each rank would run the same single-process campaign into one directory)");
  }
  apps::CampaignOverrides ov;
  ov.set = a.set;
  if (cmd.count("--seed")) ov.has_seed = true, ov.seed = a.seed;
  if (a.threads >= 0) ov.has_threads = true, ov.threads = a.threads;
  // Validation first: nothing is written for a bad campaign (every rank
  // reads the same file, so every rank stops here alike).
  const apps::CampaignConfig config = apps::LoadCampaign(a.campaign, ov);
  const apps::CampaignInputs inputs = apps::PrepareCampaign(config);

  std::unique_ptr<opt::MpiSession> session;
  std::unique_ptr<opt::Communicator> comm;
  if (mpi) {
    session = std::make_unique<opt::MpiSession>();
    comm = session->World();
  }
  const bool rank0 = !comm || comm->rank() == 0;
  g_announce_stop = rank0;

  apps::TuneOptions to;
  to.out_dir = a.out.empty() ? "runs/" + config.name : a.out;
  to.resume = a.resume;
  to.force = a.force;
  to.stop = &g_stop;
  to.comm = comm.get();
  to.parallelism = a.islands ? apps::Parallelism::kIslands
                             : a.master_worker ? apps::Parallelism::kMasterWorker : apps::Parallelism::kSingle;
  const ProgressMode mode = rank0 ? ResolveProgress(a.progress) : ProgressMode::kNone;
  const bool tty = mode == ProgressMode::kAuto;
  if (tty) {
    to.progress = [](const apps::TuneProgress& p) {
      std::fprintf(stderr, "\r\033[Kgeneration %d/%d  best %.4f  validation best %.4f  %.1f eval/s  ETA %s", p.generation,
                   p.max_generations, p.best, p.validation_best, p.evaluations_per_s, Duration(p.eta_s).c_str());
      std::fflush(stderr);
    };
    to.status = [](const std::string& s) {
      std::fprintf(stderr, "\r\033[K%s...", s.c_str());
      std::fflush(stderr);
    };
  } else if (mode == ProgressMode::kPlain) {
    to.progress = [](const apps::TuneProgress& p) {
      std::fprintf(stderr, "generation %d/%d  best %.4f  validation best %.4f  %.1f eval/s  ETA %s\n", p.generation,
                   p.max_generations, p.best, p.validation_best, p.evaluations_per_s, Duration(p.eta_s).c_str());
      std::fflush(stderr);
    };
    to.status = [](const std::string& s) {
      std::fprintf(stderr, "%s...\n", s.c_str());
      std::fflush(stderr);
    };
  }
  g_stop.store(false);
  g_stop_signal.store(0);
  std::signal(SIGINT, OnStopSignal);
  std::signal(SIGTERM, OnStopSignal);
  apps::TuneResult r;
  try {
    r = apps::RunCampaign(config, inputs, to);
  } catch (const apps::StartError& e) {
    // Every rank is here: the failing rank says why, then all leave
    // normally. The barrier keeps the others from exiting first: mpirun
    // kills the job at the first non-zero exit, which could cut the message.
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    if (e.what()[0] != '\0') {
      std::fprintf(stderr, "flctune: %s\n", e.what());
      std::fflush(stderr);
    }
    if (comm) comm->Barrier();
    throw QuietExit{};
  } catch (const std::exception& e) {
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    if (tty) std::fprintf(stderr, "\n");
    if (comm && comm->size() > 1) {
      // The other ranks may wait in a collective for this one: end the job.
      std::fprintf(stderr, "flctune (rank %d of %d): error: %s\n", comm->rank(), comm->size(), e.what());
      std::fflush(stderr);
      comm->Abort(1);
    }
    throw;
  }
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  if (tty) std::fprintf(stderr, "\r\033[K");
  if (!comm) {
    PrintResult(a, r);
    return;
  }
  // Rank 0 reports (an interruption is reported as an error) before any rank
  // exits: mpirun ends the job at the first non-zero exit, which could cut
  // rank 0's message short.
  std::string error;
  if (r.writer) {
    try {
      PrintResult(a, r);
    } catch (const Interrupted&) {
      // reported by PrintResult; every rank exits 128 + signal below
    } catch (const std::exception& e) {
      error = e.what();
      std::fprintf(stderr, "flctune: %s\n", e.what());
    }
    std::fflush(stdout);
    std::fflush(stderr);
  }
  comm->Barrier();
  if (!error.empty()) throw QuietExit{};
  if (r.status == apps::TuneStatus::kInterrupted) throw StopCode();
}

}  // namespace

void AddTuneCommand(CLI::App& app) {
  auto args = std::make_shared<TuneArgs>();
  CLI::App* cmd = app.add_subcommand("tune", "Tune a controller's membership functions (a campaign TOML, see configs/campaigns/README.md)");
  cmd->add_option("campaign", args->campaign, "Campaign TOML file")->required();
  cmd->add_option("--out", args->out, "Run directory (default runs/<campaign name>)");
  cmd->add_option("--seed", args->seed, "Override the campaign seed");
  cmd->add_option("--threads", args->threads, "OpenMP threads (0 = OpenMP default); results do not depend on it")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--resume", args->resume, "Continue the run directory's checkpoint to the same result");
  cmd->add_flag("--force", args->force, "Replace an existing run directory");
  cmd->add_option("--set", args->set, "Override a campaign key, e.g. --set optimizer.method=pso+nlopt (repeatable)");
  CLI::Option* islands = cmd->add_flag("--islands", args->islands,
                "Island model over MPI: one island per rank, migration as in the [islands] table "
                "(mpirun -np N flctune tune ... --islands)");
  cmd->add_flag("--master-worker", args->master_worker,
                "One population, its evaluations spread over the MPI ranks: the single-process result, faster")
      ->excludes(islands);
  AddProgressOptions(cmd, &args->progress);
  cmd->callback([args, cmd] { RunTune(*args, *cmd); });
}

}  // namespace flctune::cli
