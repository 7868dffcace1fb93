// CLI conventions shared by every command (internal to the CLI):
//
//   exit codes   0 success; 1 runtime error (bad file, failed run; the
//                message is "file:line: message"); 2 usage error (CLI11's
//                parse errors: unknown option, missing argument, bad value);
//                130 stopped by SIGINT, 143 stopped by SIGTERM (128 + the
//                signal, the shell's convention): `tune` finished the
//                generation and wrote a resumable checkpoint.
//   outputs      every -o/--output/--json/--md FILE takes `-` for stdout;
//                files are written atomically (base/atomic_file.hpp). When a
//                result goes to stdout, the human-readable table or summary
//                that would share it moves to stderr (eval, render, trace) or
//                is left out (compare, info, scenarios with `--json -`).
//   progress     --progress=auto|plain|none and --quiet (= none) on the long
//                commands (tune, eval, compare). auto: a live line redrawn
//                with "\r\033[K" when stderr is a terminal and TERM is not
//                "dumb", else plain; plain: one line per generation (tune)
//                or per tenth of the episodes (eval, compare), no escape
//                codes, which is what a Slurm log needs; none: nothing.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdio>
#include <functional>
#include <string>

namespace flctune::cli {

inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

// Thrown by a command stopped by a signal after a clean stop (checkpoint
// written, message printed): main() exits 128 + signal.
struct Interrupted {
  int signal = 0;
};

// Writes `text` to `path`, or to stdout when path is "-".
void WriteOutput(const std::string& path, const std::string& text);

// Where a command's own summary line goes: stderr when its result is on
// stdout (output "-"), else stdout.
std::FILE* SummaryStream(const std::string& output);

enum class ProgressMode { kAuto, kPlain, kNone };

struct ProgressArgs {
  std::string mode = "auto";  // auto | plain | none
  bool quiet = false;         // same as none
};

// Adds --progress and --quiet to `cmd`.
void AddProgressOptions(CLI::App* cmd, ProgressArgs* args);

// auto resolved: kPlain or kNone, or kAuto meaning "live line on a terminal".
ProgressMode ResolveProgress(const ProgressArgs& args);

// Progress of a batch of episodes for sim::BatchOptions::progress /
// apps::CompareOptions::progress; empty function for kNone.
std::function<void(std::size_t, std::size_t)> EpisodeProgress(const ProgressArgs& args, const std::string& what);

}  // namespace flctune::cli
