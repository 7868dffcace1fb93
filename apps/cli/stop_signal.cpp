#include "stop_signal.hpp"

#include <unistd.h>

#include <csignal>
#include <cstring>

namespace flctune::cli {
namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
const char* g_message = "";

extern "C" void OnStop(int signal) {
  // Async-signal-safe: atomic stores, write(2), signal(2).
  int none = 0;
  g_signal.compare_exchange_strong(none, signal);
  g_stop.store(true);
  const ssize_t ignored = ::write(STDERR_FILENO, g_message, std::strlen(g_message));
  (void)ignored;
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

}  // namespace

void InstallStopHandlers(const char* message) {
  g_message = message;
  g_stop.store(false);
  g_signal.store(0);
  std::signal(SIGINT, OnStop);
  std::signal(SIGTERM, OnStop);
}

void RestoreDefaultHandlers() {
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

const std::atomic<bool>& StopRequested() { return g_stop; }
int StopSignalNumber() { return g_signal.load(); }

}  // namespace flctune::cli
