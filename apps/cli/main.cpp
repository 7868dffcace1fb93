// flctune: tune fuzzy logic controllers for mobile-robot navigation.
#include <exception>
#include <iostream>

#include "commands.hpp"
#include "flctune/config.hpp"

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
  flctune::cli::AddEvalCommand(app);
  flctune::cli::AddRenderCommand(app);
  flctune::cli::AddTraceCommand(app);
  flctune::cli::AddScenariosCommand(app);
  flctune::cli::AddInfoCommand(app);
  flctune::cli::AddInferCommand(app);
  flctune::cli::AddExportCommand(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const flctune::cli::QuietExit&) {
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "flctune: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
