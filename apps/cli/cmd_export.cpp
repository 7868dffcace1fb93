// `flctune export RULESET --format fll|fis|fcl|json [--dialect fuzzylite|iec]
// [-o FILE|-]`: convert a rule set between formats (any of the four in, any
// of the four out). FCL is written in fuzzylite's dialect or, with
// --dialect iec, in IEC 61131-7's point lists (core/fcl.hpp).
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
#include "flctune/core/error.hpp"
#include "flctune/core/fcl.hpp"
#include "flctune/core/formats.hpp"

namespace flctune::cli {
namespace {

struct ExportArgs {
  std::string ruleset;
  std::string format;
  std::string output;
  std::string dialect = "fuzzylite";
};

void RunExport(const ExportArgs& a) {
  const std::optional<core::RuleSetFormat> format = core::RuleSetFormatFromString(a.format);
  if (!format) throw CLI::ValidationError("--format", "expected fll, fis, fcl or json, found '" + a.format + "'");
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
      "export", "Convert a rule set to FLL (fuzzylite), FIS (MATLAB), FCL (IEC 61131-7) or JSON (flctune).");
  sub->add_option("ruleset", args->ruleset, "Rule set: .fll, .fis, .fcl or .json (chosen by extension)")->required();
  sub->add_option("--format,-f", args->format, "Output format: fll, fis, fcl or json")->required();
  sub->add_option("--dialect", args->dialect,
                  "FCL dialect: fuzzylite (every term kind, round-trips) or iec (IEC 61131-7 point lists and "
                  "singletons, for jFuzzyLogic and other IEC tools)")
      ->check(CLI::IsMember({"fuzzylite", "iec"}))
      ->capture_default_str();
  sub->add_option("-o,--output", args->output, "Write here (atomically); - or nothing: stdout");
  sub->callback([args] { RunExport(*args); });
}

}  // namespace flctune::cli
