// The flctune CLI: one file per command (cmd_<name>.cpp), each adding its
// subcommand to the app. A command's callback throws flctune::ParseError or
// std::runtime_error for bad input; main() prints it and exits non-zero.
#pragma once

#include <CLI/CLI.hpp>

namespace flctune::cli {

// Thrown by a command whose failure was already reported (e.g. by another
// MPI rank): main() exits 1 without printing anything.
struct QuietExit {};

// One declaration per command, e.g. void AddInferCommand(CLI::App& app);

void AddScenariosCommand(CLI::App& app);

void AddEvalCommand(CLI::App& app);
void AddRenderCommand(CLI::App& app);
void AddTraceCommand(CLI::App& app);
void AddInfoCommand(CLI::App& app);
void AddInferCommand(CLI::App& app);
void AddExportCommand(CLI::App& app);
void AddTuneCommand(CLI::App& app);
void AddCompareCommand(CLI::App& app);
void AddStudyCommand(CLI::App& app);

}  // namespace flctune::cli
