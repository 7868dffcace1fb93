// Conformance with fuzzylite 6: every example the Debian package ships with
// an .fld of expected outputs is read from its .fll, evaluated row by row
// (in order, so lock-previous behaves as in fuzzylite) and compared with the
// .fld within 1e-6 absolute (NaN == NaN).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "flctune/core/evaluate.hpp"
#include "flctune/core/fld.hpp"
#include "flctune/core/fll.hpp"
#include "flctune/core/formats.hpp"

namespace fs = std::filesystem;
using namespace flctune::core;

namespace {

std::vector<fs::path> ExamplesWithFld() {
  std::vector<fs::path> out;
  const fs::path root = FLCTUNE_FUZZYLITE_EXAMPLES;
  if (!fs::is_directory(root)) return out;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (entry.is_regular_file() && entry.path().extension() == ".fld") out.push_back(entry.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Largest |ours - expected| over every output of every row; +inf when a
// NaN/inf disagrees.
double MaxError(const Engine& engine, const Dataset& data) {
  std::vector<int> in_col, out_col;
  for (const InputVariable& v : engine.inputs) in_col.push_back(data.FindColumn(v.name));
  for (const OutputVariable& v : engine.outputs) out_col.push_back(data.FindColumn(v.name));
  EvaluationState state;
  double worst = 0.0;
  for (const std::vector<double>& row : data.rows) {
    std::vector<double> inputs;
    for (int c : in_col) inputs.push_back(c >= 0 ? row[c] : std::nan(""));
    const std::vector<double> outputs = Evaluate(engine, inputs, &state);
    for (std::size_t o = 0; o < outputs.size(); ++o) {
      if (out_col[o] < 0) continue;
      const double expected = row[out_col[o]], got = outputs[o];
      if (std::isnan(expected) || std::isnan(got) || std::isinf(expected) || std::isinf(got)) {
        const bool same = (std::isnan(expected) && std::isnan(got)) || expected == got;
        if (!same) worst = INFINITY;
        continue;
      }
      worst = std::max(worst, std::fabs(expected - got));
    }
  }
  return worst;
}

}  // namespace

TEST(Conformance, FllExamplesReproduceTheirFld) {
  const std::vector<fs::path> examples = ExamplesWithFld();
  if (examples.empty()) GTEST_SKIP() << "fuzzylite examples not found at " << FLCTUNE_FUZZYLITE_EXAMPLES;
  int passing = 0, unsupported = 0;
  for (const fs::path& fld : examples) {
    fs::path fll = fld;
    fll.replace_extension(".fll");
    const std::string name = fs::relative(fld, FLCTUNE_FUZZYLITE_EXAMPLES).replace_extension("").string();
    if (!fs::exists(fll)) {
      ADD_FAILURE() << name << ": no .fll beside the .fld";
      continue;
    }
    const std::string fll_text = ReadTextFile(fll);
    if (fll_text.find(" Function ") != std::string::npos) {
      // fuzzylite's Function term (a formula) is outside the scope.
      std::printf("  %-45s unsupported (Function term)\n", name.c_str());
      ++unsupported;
      continue;
    }
    Engine engine;
    try {
      engine = ReadFll(fll_text, fll.string());
    } catch (const std::exception& e) {
      ADD_FAILURE() << name << ": " << e.what();
      continue;
    }
    const std::vector<std::string> problems = engine.Validate();
    EXPECT_TRUE(problems.empty()) << name << ": " << (problems.empty() ? "" : problems.front());
    const Dataset data = ReadFld(ReadTextFile(fld), fld.string());
    const double error = MaxError(engine, data);
    const bool ok = error <= 1e-6;
    passing += ok;
    std::printf("  %-45s rows %5zu  max error %.3g %s\n", name.c_str(), data.rows.size(), error, ok ? "ok" : "FAIL");
    EXPECT_LE(error, 1e-6) << name;
  }
  std::printf("  conformance: %d of %zu examples within 1e-6 (%d unsupported)\n", passing,
              examples.size(), unsupported);
  // Debian's fuzzylite 6 ships 18 examples with an .fld (upstream's MATLAB
  // examples are not packaged); one uses the unsupported Function term.
  EXPECT_EQ(passing + unsupported, static_cast<int>(examples.size()));
  EXPECT_LE(unsupported, 1);
}
