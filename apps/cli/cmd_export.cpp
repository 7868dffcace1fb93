// `flctune export RULESET --format fll|fis|fcl|json [--dialect fuzzylite|iec]
// [-o FILE|-]`: convert a rule set between formats (any of the four in, any
// of the four out). FCL is written in fuzzylite's dialect or, with
// --dialect iec, in IEC 61131-7's point lists (core/fcl.hpp).
// `--format c -o DIR [--name NAME] [--robot FILE]` writes DIR/NAME.h and
// DIR/NAME.c, standalone C99 of a rule set or controller (apps/export_c.hpp).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "output.hpp"
#include "flctune/apps/controller_file.hpp"
#include "flctune/apps/export_c.hpp"
#include "flctune/apps/sim_setup.hpp"
#include "flctune/base/error.hpp"
#include "flctune/core/fcl.hpp"
#include "flctune/core/formats.hpp"

namespace flctune::cli {
namespace {

struct ExportArgs {
  std::string ruleset;
  std::string format;
  std::string output;
  std::string dialect = "fuzzylite";
  std::string name;   // --format c
  std::string robot;  // --format c
};

void RunExportC(const ExportArgs& a) {
  if (a.output.empty() || a.output == "-") throw CLI::ValidationError("-o", "--format c needs -o DIR (it writes two files)");
  const apps::ControllerFile controller = apps::LoadControllerFile(a.ruleset);
  const std::string name = a.name.empty() ? apps::DefaultCName(a.ruleset) : a.name;
  const apps::CExportResult r = apps::WriteCExport(controller, apps::LoadRobotOrDefault(a.robot), a.output, name);
  std::fprintf(stderr, "wrote %s and %s (%s)\n", r.files[0].c_str(), r.files[1].c_str(),
               r.has_command ? "infer and command" : "infer only: the rule set lacks the navigation schema");
}

void RunExport(const ExportArgs& a) {
  if (a.format == "c") return RunExportC(a);
  const std::optional<core::RuleSetFormat> format = core::RuleSetFormatFromString(a.format);
  if (!format) throw CLI::ValidationError("--format", "expected fll, fis, fcl, json or c, found '" + a.format + "'");
  if (a.dialect == "iec" && *format != core::RuleSetFormat::kFcl) {
    throw CLI::ValidationError("--dialect", "iec applies to --format fcl only");
  }
  const core::Engine engine = core::ReadRuleSetFile(a.ruleset);
  const std::string text = a.dialect == "iec" ? core::WriteFcl(engine, core::FclDialect::kIec)
                                              : core::WriteRuleSet(engine, *format);
  WriteOutput(a.output.empty() ? "-" : a.output, text);
}

}  // namespace

void AddExportCommand(CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* sub = app.add_subcommand(
      "export", "Convert a rule set to FLL (fuzzylite), FIS (MATLAB), FCL (IEC 61131-7) or JSON (flctune), "
                "or a controller to standalone C99 (--format c -o DIR).");
  sub->add_option("ruleset", args->ruleset, "Rule set: .fll, .fis, .fcl or .json (chosen by extension); with --format c also a controller TOML")
      ->required();
  sub->add_option("--format,-f", args->format,
                  "Output format: fll, fis, fcl, json, or c (NAME.h + NAME.c in the directory -o: NAME_infer, "
                  "NAME_command; no allocation, only <math.h>)")
      ->required();
  sub->add_option("--name", args->name, "--format c: the C prefix NAME (default: the file's stem)");
  sub->add_option("--robot", args->robot, "--format c: robot TOML for NAME_command's limits and sensor range (default TurtleBot2)");
  sub->add_option("--dialect", args->dialect,
                  "FCL dialect: fuzzylite (every term kind, round-trips) or iec (IEC 61131-7 point lists and "
                  "singletons, for jFuzzyLogic and other IEC tools)")
      ->check(CLI::IsMember({"fuzzylite", "iec"}))
      ->capture_default_str();
  sub->add_option("-o,--output", args->output, "Write here (atomically); - or nothing: stdout; --format c: a directory");
  sub->callback([args] { RunExport(*args); });
}

}  // namespace flctune::cli
