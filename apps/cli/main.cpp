// flctune: tune fuzzy logic controllers for mobile-robot navigation.
#include <exception>
#include <iostream>

#include "commands.hpp"
#include "flctune/config.hpp"
#include "output.hpp"

int main(int argc, char** argv) {
  CLI::App app{"flctune " FLCTUNE_VERSION
               ": tune fuzzy logic controllers (membership functions of a rule set) for mobile-robot navigation",
               "flctune"};
  app.set_version_flag("--version", "flctune " FLCTUNE_VERSION);
  app.require_subcommand(1);
  app.fallthrough(false);

  // One line per command (commands.hpp), in the order of a user's work:
  // tune and compare controllers, run them on scenarios, handle rule sets.
  flctune::cli::AddTuneCommand(app);
  flctune::cli::AddCompareCommand(app);
  flctune::cli::AddStudyCommand(app);
  flctune::cli::AddEvalCommand(app);
  flctune::cli::AddRenderCommand(app);
  flctune::cli::AddTraceCommand(app);
  flctune::cli::AddScenariosCommand(app);
  flctune::cli::AddInfoCommand(app);
  flctune::cli::AddInferCommand(app);
  flctune::cli::AddExportCommand(app);

  // Exit codes (output.hpp, README "The CLI"): 2 usage, 1 runtime error,
  // 128 + signal after a clean stop.
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" with code 0; every other CLI11 code
    // (106 for a bad value, 109 for an extra argument, ...) is a usage error.
    const int code = app.exit(e);
    return code == 0 ? 0 : flctune::cli::kExitUsage;
  } catch (const flctune::cli::Interrupted& i) {
    return 128 + i.signal;
  } catch (const flctune::cli::QuietExit&) {
    return flctune::cli::kExitFailure;
  } catch (const std::exception& e) {
    std::cerr << "flctune: " << e.what() << "\n";
    return flctune::cli::kExitFailure;
  }
  return 0;
}
