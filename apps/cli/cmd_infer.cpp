// `flctune infer RULESET --data FILE.fld [-o OUT.fld]`: evaluate a rule set
// on every row of a dataset, in row order (so lock-previous behaves as in
// fuzzylite), and print an FLD of the inputs followed by the outputs.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "output.hpp"
#include "flctune/base/error.hpp"
#include "flctune/apps/infer.hpp"
#include "flctune/core/fld.hpp"
#include "flctune/core/formats.hpp"

namespace flctune::cli {
namespace {

struct InferArgs {
  std::string ruleset;
  std::string data;
  std::string output;
};

void RunInfer(const InferArgs& a) {
  const core::Engine engine = core::ReadRuleSetFile(a.ruleset);
  const core::Dataset data = core::ReadFld(core::ReadTextFile(a.data), a.data);

  std::vector<int> columns;
  std::string missing;
  for (const core::InputVariable& v : engine.inputs) {
    const int c = data.FindColumn(v.name);
    if (c < 0) missing += (missing.empty() ? "" : ", ") + v.name;
    columns.push_back(c);
  }
  if (!missing.empty()) {
    throw ParseError(a.data, 1, "expected a column for every input of the rule set; missing: " + missing);
  }

  core::Dataset result;
  for (const core::InputVariable& v : engine.inputs) result.names.push_back(v.name);
  for (const core::OutputVariable& v : engine.outputs) result.names.push_back(v.name);
  std::vector<double> inputs;
  inputs.reserve(data.rows.size() * columns.size());
  for (const std::vector<double>& row : data.rows) {
    for (const int c : columns) inputs.push_back(row[static_cast<std::size_t>(c)]);
  }
  const std::vector<double> outputs = apps::InferRows(engine, inputs.data(), data.rows.size());
  const std::size_t n_in = columns.size(), n_out = engine.outputs.size();
  result.rows.reserve(data.rows.size());
  for (std::size_t r = 0; r < data.rows.size(); ++r) {
    std::vector<double> out_row(inputs.begin() + static_cast<std::ptrdiff_t>(r * n_in),
                                inputs.begin() + static_cast<std::ptrdiff_t>((r + 1) * n_in));
    out_row.insert(out_row.end(), outputs.begin() + static_cast<std::ptrdiff_t>(r * n_out),
                   outputs.begin() + static_cast<std::ptrdiff_t>((r + 1) * n_out));
    result.rows.push_back(std::move(out_row));
  }
  WriteOutput(a.output.empty() ? "-" : a.output, core::WriteFld(result));
}

}  // namespace

void AddInferCommand(CLI::App& app) {
  auto args = std::make_shared<InferArgs>();
  CLI::App* sub = app.add_subcommand(
      "infer",
      "Evaluate a rule set on every row of an FLD dataset and print an FLD of its inputs and outputs.\n"
      "Columns are matched to the rule set's inputs by name; extra columns are ignored. Rows are\n"
      "evaluated in order, so an output with lock-previous keeps its last value as in fuzzylite.");
  sub->add_option("ruleset", args->ruleset, "Rule set: .fll, .fis, .fcl or .json (chosen by extension)")->required();
  sub->add_option("--data,-d", args->data, "FLD dataset: a header of variable names, then rows of numbers")
      ->required();
  sub->add_option("-o,--output", args->output, "Write the FLD here (atomically); - or nothing: stdout");
  sub->callback([args] { RunInfer(*args); });
}

}  // namespace flctune::cli
