// A clean stop on SIGINT / SIGTERM for the long commands (internal to the
// CLI): the first signal sets a flag the run polls between steps (and prints
// `message`); a second one kills the process the default way.
#pragma once

#include <atomic>

namespace flctune::cli {

// Installs the handlers and clears the flag. `message` must outlive them
// (a string literal).
void InstallStopHandlers(const char* message);
// Restores the default handlers.
void RestoreDefaultHandlers();
// The flag to poll (true after the first signal).
const std::atomic<bool>& StopRequested();
// The first signal received (SIGINT or SIGTERM), 0 before any.
int StopSignalNumber();

}  // namespace flctune::cli
