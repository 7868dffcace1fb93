#include "output.hpp"

#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <iostream>
#include <memory>
#include <stdexcept>

#include "flctune/base/atomic_file.hpp"

namespace flctune::cli {

void WriteOutput(const std::string& path, const std::string& text) {
  if (path == "-") {
    std::fwrite(text.data(), 1, text.size(), stdout);
    if (std::fflush(stdout) != 0) throw std::runtime_error("stdout: write failed");
    return;
  }
  WriteFileAtomic(path, text);
}

std::FILE* SummaryStream(const std::string& output) { return output == "-" ? stderr : stdout; }

void AddProgressOptions(CLI::App* cmd, ProgressArgs* args) {
  cmd->add_option("--progress", args->mode,
                  "progress on stderr: auto (a live line on a terminal, else plain), plain (one line per "
                  "generation or per tenth of the episodes, no escape codes), none")
      ->check(CLI::IsMember({"auto", "plain", "none"}))
      ->capture_default_str();
  cmd->add_flag("--quiet,-q", args->quiet, "no progress output (same as --progress=none)");
}

ProgressMode ResolveProgress(const ProgressArgs& args) {
  if (args.quiet || args.mode == "none") return ProgressMode::kNone;
  if (args.mode == "plain") return ProgressMode::kPlain;
  const char* term = std::getenv("TERM");
  const bool dumb = term == nullptr || std::strcmp(term, "dumb") == 0;
  return ::isatty(STDERR_FILENO) == 1 && !dumb ? ProgressMode::kAuto : ProgressMode::kPlain;
}

std::function<void(std::size_t, std::size_t)> EpisodeProgress(const ProgressArgs& args, const std::string& what) {
  switch (ResolveProgress(args)) {
    case ProgressMode::kNone:
      return {};
    case ProgressMode::kAuto:
      return [what](std::size_t done, std::size_t total) {
        std::fprintf(stderr, "\r\033[K%s: episodes %zu / %zu", what.c_str(), done, total);
        if (done == total) std::fprintf(stderr, "\r\033[K");
        std::fflush(stderr);
      };
    case ProgressMode::kPlain:
      break;
  }
  // Plain: the callback may run on several threads at once (OpenMP), and
  // `done` grows by one per call; print at each tenth and at the end.
  return [what](std::size_t done, std::size_t total) {
    const std::size_t step = total >= 10 ? total / 10 : 1;
    if (done % step == 0 || done == total) {
      std::fprintf(stderr, "%s: episodes %zu / %zu\n", what.c_str(), done, total);
      std::fflush(stderr);
    }
  };
}

}  // namespace flctune::cli
