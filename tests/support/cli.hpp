// The one set of helpers of the tests that run the flctune CLI as a child
// process (tests/apps: campaign, MPI, run-directory, study, controller-file
// and generalisation tests): a temporary root, spawning and waiting,
// polling a child's output, comparing run directories.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace flctune::test {

namespace fs = std::filesystem;

// A fresh folder for this test process: <tmp>/<prefix>_<pid>.
inline fs::path TempRoot(const std::string& prefix) {
  static const fs::path root = [&] {
    fs::path p = fs::temp_directory_path() / (prefix + "_" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
  }();
  return root;
}

inline std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Starts argv[0] (looked up on PATH) with stdout/stderr in <log>.out and
// <log>.err, in a process group of its own (so a terminal's signals do not
// reach it; note Open MPI gives each rank a group of its own too). `env`
// entries "NAME=value" are set in the child only.
inline pid_t Spawn(std::vector<std::string> argv, const fs::path& log, const std::vector<std::string>& env = {}) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setpgid(0, 0);
    for (const std::string& e : env) {
      const auto eq = e.find('=');
      ::setenv(e.substr(0, eq).c_str(), e.substr(eq + 1).c_str(), 1);
    }
    const std::string out = log.string() + ".out", err = log.string() + ".err";
    if (!std::freopen(out.c_str(), "w", stdout) || !std::freopen(err.c_str(), "w", stderr)) _exit(127);
    std::vector<char*> c;
    for (std::string& a : argv) c.push_back(a.data());
    c.push_back(nullptr);
    ::execvp(c[0], c.data());
    _exit(127);
  }
  ::setpgid(pid, pid);
  return pid;
}

// The exit code, or 128 + the signal that ended the child.
inline int Wait(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

// Spawn of the flctune binary under test (FLCTUNE_CLI) with `args`.
inline pid_t SpawnCli(std::vector<std::string> args, const fs::path& log, const std::vector<std::string>& env = {}) {
  args.insert(args.begin(), FLCTUNE_CLI);
  return Spawn(std::move(args), log, env);
}

// Runs `flctune args...` to its end (SpawnCli, Wait): its exit code.
inline int RunCli(std::vector<std::string> args, const fs::path& log, const std::vector<std::string>& env = {}) {
  return Wait(SpawnCli(std::move(args), log, env));
}

// Polls `ready` every 2 ms for at most `seconds`: true once it holds. When
// `child` ends first (it is then reaped), the answer is ready() then.
inline bool WaitUntil(const std::function<bool()>& ready, pid_t child, double seconds = 60.0) {
  for (int i = 0; i < static_cast<int>(seconds * 500.0); ++i) {
    if (ready()) return true;
    int status = 0;
    if (::waitpid(child, &status, WNOHANG) == child) return ready();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

// WaitUntil `file` exists.
inline bool WaitForFile(const fs::path& file, pid_t child) {
  return WaitUntil([&] { return fs::exists(file); }, child);
}

// WaitUntil `file` holds `text`.
inline bool WaitForText(const fs::path& file, const std::string& text, pid_t child, double seconds = 120.0) {
  return WaitUntil([&] { return Slurp(file).find(text) != std::string::npos; }, child, seconds);
}

// The outputs of a run directory that are functions of the campaign alone.
inline const std::vector<std::string>& DeterministicFiles() {
  static const std::vector<std::string> files = {"best_genome.json", "best.fll",        "best.fis",     "best.fcl",
                                                 "best.json",        "comparison.json", "comparison.md"};
  return files;
}

// Every deterministic file (and `more`) has the same bytes in a and b.
inline void ExpectSameOutputs(const fs::path& a, const fs::path& b, const std::vector<std::string>& more = {}) {
  std::vector<std::string> files = DeterministicFiles();
  files.insert(files.end(), more.begin(), more.end());
  for (const std::string& f : files) {
    ASSERT_TRUE(fs::exists(a / f)) << a / f;
    ASSERT_TRUE(fs::exists(b / f)) << b / f;
    EXPECT_EQ(Slurp(a / f), Slurp(b / f)) << f << " differs between " << a << " and " << b;
  }
}

}  // namespace flctune::test
