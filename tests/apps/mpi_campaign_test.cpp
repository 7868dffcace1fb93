// `mpirun -np N flctune tune ... --islands | --master-worker` end to end on
// the tiny campaign (tests/fixtures/apps/tiny.toml), with Open MPI over
// shared memory on this machine:
//   - two 2-rank island runs give the same bytes, and migration happened
//     (migrations.csv, summary.json);
//   - one island under mpirun is the single-process run, byte for byte;
//   - master–worker with 2 ranks gives the single-process best genome (and
//     every other deterministic output);
//   - a 2-rank island run killed (SIGKILL to mpirun and both ranks) resumes to the
//     bytes of the uninterrupted run;
//   - resuming with another rank count or mode is refused with the command
//     that works; an MPI launch without --islands/--master-worker is refused.
// Skipped when the build has no MPI or mpirun is not on PATH.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/cli.hpp"
#include "flctune/config.hpp"
#include "flctune/optimizers/checkpoint.hpp"

namespace fs = std::filesystem;
using namespace flctune;

namespace {

const std::string kTiny = std::string(FLCTUNE_FIXTURES_DIR) + "/apps/tiny.toml";
// Long enough that a kill lands mid-run (each generation is milliseconds).
const std::vector<std::string> kBudget = {"--threads", "1", "--set", "budget.generations=24", "--set",
                                          "islands.migration_interval=3"};

using test::ExpectSameOutputs;
using test::Slurp;
using test::Wait;

fs::path TempRoot() { return test::TempRoot("flctune_mpi_test"); }

bool HaveMpirun() { return FLCTUNE_HAVE_MPI && std::system("command -v mpirun > /dev/null 2>&1") == 0; }

// Starts `mpirun -np ranks flctune args...` (ranks = 0: flctune alone) in a
// process group of its own (so the whole job can be killed at once).
pid_t Spawn(int ranks, const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> argv;
  if (ranks > 0) {
    // --oversubscribe: more ranks than cores is fine in a test;
    // --allow-run-as-root: CI containers run as root.
    argv = {"mpirun", "--oversubscribe", "--allow-run-as-root", "-np", std::to_string(ranks)};
  }
  argv.push_back(FLCTUNE_CLI);
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<std::string> env;
  if (ranks > 0) {
    // Under the sanitizer build: Open MPI's plugins, unloaded by
    // MPI_Finalize, leave allocations LeakSanitizer cannot even attribute
    // (<unknown module>); leak checks are off for MPI ranks only, address
    // and undefined-behaviour checks stay on.
    const char* asan = std::getenv("ASAN_OPTIONS");
    env.push_back(std::string("ASAN_OPTIONS=") + (asan && *asan ? std::string(asan) + ":" : "") + "detect_leaks=0");
  }
  return test::Spawn(argv, log, env);
}

int Tune(int ranks, const fs::path& out, std::vector<std::string> extra) {
  std::vector<std::string> args = {"tune", kTiny, "--out", out.string()};
  args.insert(args.end(), kBudget.begin(), kBudget.end());
  args.insert(args.end(), extra.begin(), extra.end());
  return Wait(Spawn(ranks, args, out.string() + ".log"));
}

// The single-process reference run and the 2-island reference run.
const fs::path& SingleReference() {
  static const fs::path d = [] {
    const fs::path p = TempRoot() / "single";
    EXPECT_EQ(Tune(0, p, {}), 0) << Slurp(p.string() + ".log.err");
    return p;
  }();
  return d;
}
const fs::path& IslandsReference() {
  static const fs::path d = [] {
    const fs::path p = TempRoot() / "islands";
    EXPECT_EQ(Tune(2, p, {"--islands"}), 0) << Slurp(p.string() + ".log.err");
    return p;
  }();
  return d;
}

// The processes whose parent is `parent` (from /proc/<pid>/stat).
std::vector<pid_t> ChildrenOf(pid_t parent) {
  std::vector<pid_t> out;
  for (const auto& entry : fs::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::istringstream stat(Slurp(entry.path() / "stat"));
    std::string pid, comm, state;
    long ppid = 0;
    // pid (comm) state ppid ...; comm has no spaces for the processes we look for
    if (stat >> pid >> comm >> state >> ppid && ppid == parent) out.push_back(static_cast<pid_t>(std::stol(pid)));
  }
  return out;
}

#define SKIP_WITHOUT_MPI()                                                      \
  if (!HaveMpirun()) GTEST_SKIP() << "no MPI in this build or no mpirun on PATH"

}  // namespace

TEST(MpiCampaign, TwoIslandRunsAreIdenticalAndMigrationHappened) {
  SKIP_WITHOUT_MPI();
  const fs::path& a = IslandsReference();
  const fs::path b = TempRoot() / "islands_again";
  ASSERT_EQ(Tune(2, b, {"--islands"}), 0) << Slurp(b.string() + ".log.err");
  ExpectSameOutputs(a, b, {"migrations.csv", "islands.csv"});

  // migrations.csv: a row per island after generations 3, 6, ..., 24, each
  // receiving 2 genomes from the other island (ring of 2).
  std::istringstream rows(Slurp(a / "migrations.csv"));
  std::string line;
  std::getline(rows, line);
  EXPECT_EQ(line, "generation,island,sources,received,accepted,best_received");
  int count = 0, accepted = 0;
  while (std::getline(rows, line)) {
    int generation = 0, island = 0, received = 0, got = 0;
    char sources[32] = {0};
    ASSERT_EQ(std::sscanf(line.c_str(), "%d,%d,%31[^,],%d,%d", &generation, &island, sources, &received, &got), 5) << line;
    EXPECT_EQ(generation % 3, 0) << line;
    EXPECT_EQ(std::string(sources), island == 0 ? "1 1" : "0 0") << line;
    EXPECT_EQ(received, 2);
    accepted += got;
    ++count;
  }
  EXPECT_EQ(count, 2 * 8);
  EXPECT_GT(accepted, 0) << "no migrant was accepted: migration had no effect";
  const nlohmann::json summary = nlohmann::json::parse(Slurp(a / "summary.json"));
  EXPECT_EQ(summary["parallel"]["mode"], "islands");
  EXPECT_EQ(summary["parallel"]["islands"], 2);
  EXPECT_EQ(summary["parallel"]["accepted_migrants"], accepted);
  EXPECT_TRUE(fs::exists(a / "islands" / "island-1-0.json"));
  EXPECT_NE(Slurp(a.string() + ".log.out").find("2 islands"), std::string::npos);
}

TEST(MpiCampaign, OneIslandIsTheSingleProcessRun) {
  SKIP_WITHOUT_MPI();
  const fs::path d = TempRoot() / "one_island";
  ASSERT_EQ(Tune(1, d, {"--islands"}), 0) << Slurp(d.string() + ".log.err");
  ExpectSameOutputs(SingleReference(), d);
}

TEST(MpiCampaign, MasterWorkerGivesTheSingleProcessBestGenome) {
  SKIP_WITHOUT_MPI();
  const fs::path d = TempRoot() / "master_worker";
  ASSERT_EQ(Tune(2, d, {"--master-worker"}), 0) << Slurp(d.string() + ".log.err");
  ExpectSameOutputs(SingleReference(), d);
  // Interchangeable with the single process: it resumes a finished run to the same bytes.
  ASSERT_EQ(Tune(0, d, {"--resume"}), 0) << Slurp(d.string() + ".log.err");
  ExpectSameOutputs(SingleReference(), d);
}

TEST(MpiCampaign, KilledTwoRankRunResumesToTheSameResult) {
  SKIP_WITHOUT_MPI();
  const fs::path d = TempRoot() / "killed";
  std::vector<std::string> args = {"tune", kTiny, "--out", d.string(), "--islands"};
  args.insert(args.end(), kBudget.begin(), kBudget.end());
  const pid_t job = Spawn(2, args, d.string() + ".log");
  // Kill the whole job (mpirun and both ranks) once a few generations are on disk.
  int generation = -1;
  for (int i = 0; i < 30000 && generation < 4; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    try {
      if (fs::exists(d / "checkpoint.json")) {
        generation = flctune::opt::ReadCheckpoint((d / "checkpoint.json").string())["generation"].get<int>();
      }
    } catch (const std::exception&) {
      // never torn (atomic rename), but the directory may be mid-creation
    }
    int status = 0;
    if (::waitpid(job, &status, WNOHANG) == job) break;
  }
  // Open MPI puts each rank in a process group of its own, so kill the
  // ranks (mpirun's children) and mpirun itself, and wait until the ranks
  // are gone: a surviving rank would keep writing the run directory.
  const std::vector<pid_t> ranks = ChildrenOf(job);
  EXPECT_EQ(ranks.size(), 2u) << "expected mpirun to start the 2 ranks as its children";
  for (pid_t r : ranks) ::kill(r, SIGKILL);
  ::kill(job, SIGKILL);
  Wait(job);
  for (pid_t r : ranks) {
    for (int i = 0; i < 5000 && ::kill(r, 0) == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const int at_kill = flctune::opt::ReadCheckpoint((d / "checkpoint.json").string())["generation"].get<int>();
  EXPECT_LT(at_kill, 24) << "the run finished before the kill; the test proves less";
  ASSERT_EQ(Tune(2, d, {"--islands", "--resume"}), 0) << Slurp(d.string() + ".log.err");
  ExpectSameOutputs(IslandsReference(), d, {"migrations.csv", "islands.csv"});
}

TEST(MpiCampaign, ResumeNeedsTheSameRanksAndMode) {
  SKIP_WITHOUT_MPI();
  const fs::path& d = IslandsReference();
  EXPECT_EQ(Tune(3, d, {"--islands", "--resume"}), 1);
  const std::string err = Slurp(d.string() + ".log.err");
  EXPECT_NE(err.find("2 islands"), std::string::npos) << err;
  EXPECT_NE(err.find("mpirun -np 2"), std::string::npos) << err;
  EXPECT_EQ(Tune(0, d, {"--resume"}), 1);
  EXPECT_NE(Slurp(d.string() + ".log.err").find("island run of 2 islands"), std::string::npos);
  // The refused resumes left the run as it was.
  ExpectSameOutputs(IslandsReference(), d);
}

TEST(MpiCampaign, SeveralRanksWithoutAModeAreRefused) {
  SKIP_WITHOUT_MPI();
  const fs::path d = TempRoot() / "no_mode";
  EXPECT_NE(Tune(2, d, {}), 0);
  EXPECT_NE(Slurp(d.string() + ".log.err").find("--islands"), std::string::npos);
  EXPECT_FALSE(fs::exists(d));
}
