// The faults a cluster job meets, on the tiny campaign (tests/fixtures/apps/
// tiny.toml) run as a child process (apps/src/run_directory.cpp, and the
// run-directory steps of apps/src/campaign.cpp):
//   - every prefix of a real checkpoint, and a bit flip in every byte of it,
//     is refused with "checkpoint.json...: message" (ParseError), never
//     resumed; a truncated checkpoint makes `tune --resume` exit 1 so;
//   - disk full (ENOSPC, an LD_PRELOAD shim) during a checkpoint or best-file
//     write: exit 1 with the message, the previous checkpoint intact, and
//     --resume gives the bytes of an uninterrupted run;
//   - an unwritable output parent is refused before any work;
//   - a second process on a run directory in use is refused, naming the pid;
//   - SIGTERM/SIGINT while the outputs are written: exit 143/130, no
//     temporary left, --resume gives the bytes of an uninterrupted run.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/cli.hpp"
#include "flctune/apps/run_directory.hpp"
#include "flctune/base/error.hpp"

namespace fs = std::filesystem;
using namespace flctune;

namespace {

const std::string kTiny = std::string(FLCTUNE_FIXTURES_DIR) + "/apps/tiny.toml";
// The test set is larger than tiny.toml's so that the final comparison
// lasts long enough (about a second) to be interrupted in.
const std::vector<std::string> kSettings = {
    "--threads", "1", "--set", "budget.generations=4", "--set",
    "scenarios.test=room:count=40,seed=13,obstacle_count=6,width_m=5,height_m=5,min_start_goal_distance_m=3,timeout_s=15"};

using test::Slurp;
using test::Wait;
using test::WaitForText;

fs::path Root() { return test::TempRoot("flctune_run_directory_test"); }

std::vector<std::string> TuneArgs(const fs::path& out, std::vector<std::string> extra = {}) {
  std::vector<std::string> args = {"tune", kTiny, "--out", out.string(), "--progress=plain"};
  args.insert(args.end(), kSettings.begin(), kSettings.end());
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

int Tune(const fs::path& out, std::vector<std::string> extra = {}, const std::vector<std::string>& env = {}) {
  return test::RunCli(TuneArgs(out, std::move(extra)), out.string() + ".log", env);
}

std::string Err(const fs::path& out) { return Slurp(out.string() + ".log.err"); }

const fs::path& Reference() {
  static const fs::path dir = [] {
    const fs::path d = Root() / "reference";
    EXPECT_EQ(Tune(d), 0) << Err(d);
    return d;
  }();
  return dir;
}

// Files named NAME.tmp.PID (a write cut short) in `dir`.
std::vector<std::string> Temporaries(const fs::path& dir) {
  std::vector<std::string> found;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp.") != std::string::npos) found.push_back(e.path().string());
  }
  return found;
}

std::vector<std::string> Shim(const std::string& match, int after) {
  return {std::string("LD_PRELOAD=") + FLCTUNE_ENOSPC_SHIM, "FLCTUNE_ENOSPC_MATCH=" + match,
          "FLCTUNE_ENOSPC_AFTER=" + std::to_string(after),
          "ASAN_OPTIONS=verify_asan_link_order=0:detect_leaks=0"};  // the sanitizer preset: a preload before libasan
}

// Refused with a ParseError located in `path`.
void ExpectRefused(const std::string& text, const std::string& path, const std::string& what) {
  try {
    apps::ParseCampaignCheckpoint(text, path);
    ADD_FAILURE() << what << ": accepted";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.file(), path) << what;
    EXPECT_EQ(std::string(e.what()).rfind(path, 0), 0u) << what << ": " << e.what();
  }
}

}  // namespace

TEST(CampaignCheckpoint, EveryPrefixIsRefusedWithTheFileName) {
  const std::string path = (Reference() / "checkpoint.json").string();
  const std::string text = Slurp(path);
  ASSERT_GT(text.size(), 100u);
  EXPECT_NO_THROW(apps::ParseCampaignCheckpoint(text, path));
  // The last byte is the newline after the object: without it the file is whole.
  for (std::size_t n = 0; n + 1 < text.size(); ++n) ExpectRefused(text.substr(0, n), path, "prefix " + std::to_string(n));
}

TEST(CampaignCheckpoint, ABitFlippedInAnyByteIsRefused) {
  const std::string path = (Reference() / "checkpoint.json").string();
  const std::string text = Slurp(path);
  for (std::size_t i = 0; i < text.size(); ++i) {
    std::string flipped = text;
    flipped[i] = static_cast<char>(flipped[i] ^ (1 << (i * 7 % 8)));  // a different bit from byte to byte
    ExpectRefused(flipped, path, "byte " + std::to_string(i));
  }
}

TEST(CampaignCheckpoint, AChangedDigitIsCaughtByTheChecksum) {
  const std::string path = (Reference() / "checkpoint.json").string();
  std::string text = Slurp(path);
  const std::size_t at = text.find("\"evaluations\": ") + 15;
  text[at] = text[at] == '9' ? '8' : static_cast<char>(text[at] + 1);
  try {
    apps::ParseCampaignCheckpoint(text, path);
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("checksum mismatch"), std::string::npos) << e.what();
  }
}

TEST(CampaignCheckpoint, ResumeFromATruncatedCheckpointExitsOne) {
  const fs::path d = Root() / "truncated";
  fs::create_directories(d);
  fs::copy(Reference(), d, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  const std::string text = Slurp(d / "checkpoint.json");
  std::ofstream(d / "checkpoint.json", std::ios::binary | std::ios::trunc) << text.substr(0, text.size() / 2);
  EXPECT_EQ(Tune(d, {"--resume"}), 1);
  EXPECT_NE(Err(d).find((d / "checkpoint.json").string() + ":"), std::string::npos) << Err(d);
}

TEST(DiskFull, DuringACheckpointWriteStopsAndResumesToTheSameBytes) {
  const fs::path d = Root() / "enospc_checkpoint";
  // Two checkpoints are written, the third write fails.
  ASSERT_EQ(Tune(d, {}, Shim("checkpoint.json.tmp", 2)), 1) << Err(d);
  EXPECT_NE(Err(d).find("flctune: " + (d / "checkpoint.json").string() + ": write failed (No space left on device)"),
            std::string::npos)
      << Err(d);
  EXPECT_EQ(Err(d).find("optimizer failed"), std::string::npos) << Err(d);
  const nlohmann::json cp = apps::ReadCampaignCheckpoint((d / "checkpoint.json").string());  // intact
  EXPECT_FALSE(cp.at("campaign").at("finished").get<bool>());
  // Two generations: the first in history.jsonl, the newest in the
  // checkpoint; so for the optimizer's own records.
  EXPECT_EQ(cp.at("campaign").at("history").at("log").get<int>(), 1);
  EXPECT_EQ(cp.at("campaign").at("log").size(), 1u);
  EXPECT_EQ(cp.at("campaign").at("history").at("generations").get<int>(), 1);
  EXPECT_EQ(cp.at("optimizer").at("history_from").get<int>(), 1);
  EXPECT_EQ(cp.at("optimizer").at("history").at("generation").size(), 1u);
  EXPECT_TRUE(Temporaries(d).empty());
  ASSERT_EQ(Tune(d, {"--resume"}), 0) << Err(d);
  test::ExpectSameOutputs(Reference(), d);
}

TEST(DiskFull, DuringAHistoryAppendStopsAndResumesToTheSameBytes) {
  const fs::path d = Root() / "enospc_history";
  // The first append (generation 0's records) succeeds, the second fails
  // after the file may have grown: the resume cuts it back to the mark.
  ASSERT_EQ(Tune(d, {}, Shim("history.jsonl", 1)), 1) << Err(d);
  EXPECT_NE(Err(d).find("flctune: " + (d / "history.jsonl").string() + ": write failed (No space left on device)"),
            std::string::npos)
      << Err(d);
  const nlohmann::json cp = apps::ReadCampaignCheckpoint((d / "checkpoint.json").string());  // intact
  EXPECT_FALSE(cp.at("campaign").at("finished").get<bool>());
  ASSERT_EQ(Tune(d, {"--resume"}), 0) << Err(d);
  test::ExpectSameOutputs(Reference(), d);
}

TEST(RunHistory, ACutOrChangedHistoryIsRefusedAndALongerOneIsCutBack) {
  const fs::path d = Root() / "history";
  // An unfinished run of two generations (stopped by a full disk at the
  // third checkpoint), so that the resume needs history.jsonl.
  // Its last append went through before the checkpoint write failed, so the
  // file is longer than the prefix the intact checkpoint names.
  ASSERT_EQ(Tune(d, {}, Shim("checkpoint.json.tmp", 3)), 1) << Err(d);
  const nlohmann::json cp = apps::ReadCampaignCheckpoint((d / "checkpoint.json").string());
  const std::size_t mark = cp.at("campaign").at("history").at("bytes").get<std::size_t>();
  const std::string file_text = Slurp(d / "history.jsonl");
  ASSERT_GT(file_text.size(), mark);
  const std::string history = file_text.substr(0, mark);
  ASSERT_FALSE(history.empty());
  const auto resume_with = [&](const std::string& text) {
    const fs::path r = Root() / "history_resumed";
    fs::remove_all(r);
    fs::copy(d, r, fs::copy_options::recursive);
    std::ofstream(r / "history.jsonl", std::ios::binary | std::ios::trunc) << text;
    const int code = Tune(r, {"--resume"});
    return std::make_pair(code, Err(r));
  };
  const std::string file = (Root() / "history_resumed" / "history.jsonl").string();
  // Cut by one byte, or emptied: refused, naming the file.
  for (const std::string& cut : {history.substr(0, history.size() - 1), std::string()}) {
    const auto [code, err] = resume_with(cut);
    EXPECT_EQ(code, 1) << err;
    EXPECT_NE(err.find(file + ": does not begin with the"), std::string::npos) << err;
  }
  // One digit changed: the mark's hash catches it.
  std::string changed = history;
  const std::size_t digit = changed.find_first_of("123456789", changed.find("\"log\""));
  ASSERT_NE(digit, std::string::npos);
  changed[digit] = changed[digit] == '9' ? '8' : static_cast<char>(changed[digit] + 1);
  {
    const auto [code, err] = resume_with(changed);
    EXPECT_EQ(code, 1) << err;
    EXPECT_NE(err.find(file + ": checksum mismatch"), std::string::npos) << err;
  }
  // What follows the mark (the failed generation's records, or anything) is
  // dropped: the resume ends with the reference's bytes.
  for (const std::string& longer : {file_text, history + "[\"log\",99,1,\"0x1p+0\"]\n"}) {
    const auto [code, err] = resume_with(longer);
    ASSERT_EQ(code, 0) << err;
    test::ExpectSameOutputs(Reference(), Root() / "history_resumed");
  }
}

TEST(DiskFull, DuringABestFileWriteStopsAndResumesToTheSameBytes) {
  const fs::path d = Root() / "enospc_best";
  ASSERT_EQ(Tune(d, {}, Shim("best.fcl.tmp", 0)), 1) << Err(d);
  EXPECT_NE(Err(d).find("best.fcl: write failed (No space left on device)"), std::string::npos) << Err(d);
  EXPECT_TRUE(apps::ReadCampaignCheckpoint((d / "checkpoint.json").string()).at("campaign").at("finished").get<bool>());
  EXPECT_TRUE(Temporaries(d).empty());
  EXPECT_FALSE(fs::exists(d / "best.fcl"));
  ASSERT_EQ(Tune(d, {"--resume"}), 0) << Err(d);
  test::ExpectSameOutputs(Reference(), d);
}

TEST(OutputParent, UnwritableIsRefusedBeforeAnyWork) {
  // As root a mode-0555 folder stays writable, so root gets a parent no one
  // can create entries in instead (/proc).
  fs::path parent = Root() / "read_only";
  fs::create_directories(parent);
  fs::permissions(parent, fs::perms::owner_read | fs::perms::owner_exec);
  if (::geteuid() == 0) parent = "/proc";
  const fs::path d = parent / "run";
  EXPECT_EQ(test::RunCli(TuneArgs(d), Root() / "read_only_run.log"), 1);
  const std::string log = Slurp(Root() / "read_only_run.log.err");
  EXPECT_NE(log.find(d.string() + ": cannot create the run directory"), std::string::npos) << log;
  EXPECT_EQ(log.find("generation"), std::string::npos) << "work started: " << log;
  EXPECT_FALSE(fs::exists(d));
}

TEST(OutputParent, AFileInPlaceOfTheParentIsRefused) {
  const fs::path file = Root() / "a_file";
  std::ofstream(file) << "x";
  const fs::path d = file / "run";
  EXPECT_EQ(test::RunCli(TuneArgs(d), Root() / "a_file_run.log"), 1);
  const std::string log = Slurp(Root() / "a_file_run.log.err");
  EXPECT_NE(log.find("is not a directory"), std::string::npos) << log;
}

TEST(RunDirectoryLock, ASecondRunOnADirectoryInUseIsRefusedWithThePid) {
  const fs::path d = Root() / "locked";
  const pid_t first = test::SpawnCli(TuneArgs(d, {"--set", "budget.generations=400"}), d.string() + ".log");
  ASSERT_TRUE(WaitForText(d.string() + ".log.err", "generation 1/", first)) << Err(d);
  EXPECT_EQ(apps::RunDirectoryLock::Holder(d.string()), static_cast<long>(first));
  const fs::path second = Root() / "locked_second";
  for (const std::string& mode : {std::string("--resume"), std::string("--force")}) {
    std::vector<std::string> args = TuneArgs(d, {"--set", "budget.generations=400", mode});
    EXPECT_EQ(test::RunCli(args, second), 1) << mode;
    const std::string log = Slurp(second.string() + ".err");
    EXPECT_NE(log.find(d.string() + ": in use by process " + std::to_string(first)), std::string::npos) << log;
  }
  ::kill(first, SIGKILL);
  Wait(first);
  // The kernel dropped the lock with the process: the run resumes.
  EXPECT_EQ(apps::RunDirectoryLock::Holder(d.string()), 0);
  apps::RunDirectoryLock lock;
  EXPECT_NO_THROW(lock.Acquire(d.string()));
}

// SIGTERM / SIGINT once the outputs are being written: the stop is honoured
// between the outputs (exit 128 + signal), nothing is left half-written, and
// --resume (the checkpoint says finished) writes the outputs of the uninterrupted run.
void InterruptDuringOutputs(int signal, const std::string& status, const std::string& name) {
  const fs::path d = Root() / name;
  const pid_t pid = test::SpawnCli(TuneArgs(d), d.string() + ".log");
  ASSERT_TRUE(WaitForText(d.string() + ".log.err", status, pid)) << Err(d);
  ::kill(pid, signal);
  ASSERT_EQ(Wait(pid), 128 + signal) << Err(d);
  EXPECT_TRUE(Temporaries(d).empty());
  EXPECT_TRUE(apps::ReadCampaignCheckpoint((d / "checkpoint.json").string()).at("campaign").at("finished").get<bool>());
  ASSERT_EQ(Tune(d, {"--resume"}), 0) << Err(d);
  test::ExpectSameOutputs(Reference(), d);
}

TEST(Signals, SigtermDuringTheFinalComparisonIsResumable) {
  InterruptDuringOutputs(SIGTERM, "comparing hand-made vs tuned", "sigterm_compare");
}

TEST(Signals, SigintWhileTheRuleSetIsWrittenIsResumable) {
  InterruptDuringOutputs(SIGINT, "writing the tuned rule set", "sigint_best");
}
