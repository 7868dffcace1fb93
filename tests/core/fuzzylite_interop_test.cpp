// Conformance with fuzzylite's own examples read from .fis and .fcl, and
// interop with the `fuzzylite` program (our FLL and FIS exports load in it
// and give our outputs).
//
// FIS and FCL cannot carry an integral defuzzifier's resolution; the shipped
// examples were evaluated (their .fld) with the .fll's resolution (200 or 500
// for 7 Mamdani examples), so those differ by up to 0.3 when read with the
// default 100 — fuzzylite itself gets the same differences from these files.
// The test therefore checks two things: (1) read as is, the examples that do
// not depend on resolution match within 1e-6; (2) with the resolution taken
// from the sibling .fll (the one thing the format lacks), every readable
// example matches.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>

#include <unistd.h>

#include "core/format_testing.hpp"
#include "flctune/base/error.hpp"
#include "flctune/core/fcl.hpp"
#include "flctune/core/fis.hpp"
#include "flctune/core/fll.hpp"
#include "flctune/base/random.hpp"

namespace flctune::core {
namespace {

using testing::ExampleBases;
using testing::ExamplesDir;

constexpr double kTolerance = 1e-6;

struct Outcome {
  bool read = false;
  std::string error;
  double plain = INFINITY;          // max |ours - fld| as read
  double with_resolution = INFINITY;  // after copying resolutions from the .fll
};

Outcome Conformance(const std::string& base, const std::string& ext) {
  Outcome o;
  const auto path = ExamplesDir() / (base + ext);
  Engine e;
  try {
    e = ext == ".fis" ? ReadFis(testing::ReadText(path), path.string()) : ReadFcl(testing::ReadText(path), path.string());
  } catch (const ParseError& err) {
    o.error = err.what();
    return o;
  }
  o.read = true;
  const testing::Table table = testing::ReadTable(ExamplesDir() / (base + ".fld"), e.inputs.size());
  o.plain = testing::MaxDifference(testing::EvaluateRows(e, table.inputs), table.outputs);
  const Engine fll = ReadFll(testing::ReadText(ExamplesDir() / (base + ".fll")), base + ".fll");
  for (std::size_t i = 0; i < e.outputs.size() && i < fll.outputs.size(); ++i) {
    e.outputs[i].defuzzifier.resolution = fll.outputs[i].defuzzifier.resolution;
  }
  o.with_resolution = testing::MaxDifference(testing::EvaluateRows(e, table.inputs), table.outputs);
  return o;
}

// Why the examples that cannot match fail (anything else failing is a bug).
const std::map<std::string, std::string>& KnownFailures() {
  static const std::map<std::string, std::string> known = {
      {"takagi-sugeno/approximation.fis", "Function terms are not supported"},
      {"takagi-sugeno/approximation.fcl", "Function terms are not supported"},
      {"mamdani/Laundry.fis", "FIS cannot express rules on output variables (chained)"},
      {"mamdani/SimpleDimmerChained.fis", "FIS cannot express rules on output variables (chained)"},
      {"mamdani/SimpleDimmerInverse.fis", "FIS cannot express rules on output variables (chained)"},
  };
  return known;
}

TEST(FuzzyliteConformance, ExamplesFromFisAndFclMatchTheirFld) {
  const auto bases = ExampleBases(".fld");
  if (bases.empty()) GTEST_SKIP() << "fuzzylite examples not found in " << ExamplesDir();
  int files = 0, pass_plain = 0, pass_resolution = 0;
  std::set<std::string> examples_passing;
  for (const std::string& base : bases) {
    for (const char* ext : {".fis", ".fcl"}) {
      if (!std::filesystem::exists(ExamplesDir() / (base + ext))) continue;
      ++files;
      const std::string key = base + ext;
      const Outcome o = Conformance(base, ext);
      const bool known = KnownFailures().count(key) > 0;
      if (o.plain <= kTolerance) ++pass_plain;
      if (o.with_resolution <= kTolerance) {
        ++pass_resolution;
        examples_passing.insert(base);
      }
      std::printf("  %-45s read=%d plain=%.3g with-fll-resolution=%.3g %s\n", key.c_str(), o.read, o.plain,
                  o.with_resolution, o.read ? "" : o.error.c_str());
      if (known) {
        EXPECT_GT(o.with_resolution, kTolerance) << key << " was expected to fail (" << KnownFailures().at(key)
                                                 << ") but now passes: update the list";
      } else {
        EXPECT_TRUE(o.read) << key << ": " << o.error;
        EXPECT_LE(o.with_resolution, kTolerance) << key;
      }
    }
  }
  std::printf("  %d files: %d match as read, %d with the .fll resolution; %zu of %zu examples match from .fis or .fcl\n",
              files, pass_plain, pass_resolution, examples_passing.size(), bases.size());
  // All but approximation (Function terms) match from at least one of the two.
  EXPECT_GE(examples_passing.size() + 1, bases.size());
  // As read, the examples whose .fll uses the default resolution match.
  EXPECT_GE(pass_plain, 18);
}

// ---- interop with the fuzzylite program ---------------------------------------

const char* kFuzzylite = "/usr/bin/fuzzylite";

std::filesystem::path TempDir() {
  auto dir = std::filesystem::temp_directory_path() / ("flctune_interop_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

// Runs fuzzylite on `engine_file` over `inputs`, returns its output rows.
bool RunFuzzylite(const std::filesystem::path& engine_file, const char* format, const Engine& e,
                  const std::vector<std::vector<double>>& inputs, std::vector<std::vector<double>>& outputs) {
  const auto dir = engine_file.parent_path();
  const auto in_fld = dir / "inputs.fld";
  const auto out_fld = dir / "outputs.fld";
  {
    std::ofstream f(in_fld);
    for (std::size_t i = 0; i < e.inputs.size(); ++i) f << (i ? " " : "") << e.inputs[i].name;
    f << "\n";
    f.precision(17);
    for (const auto& row : inputs) {
      for (std::size_t i = 0; i < row.size(); ++i) f << (i ? " " : "") << row[i];
      f << "\n";
    }
  }
  std::filesystem::remove(out_fld);
  const std::string command = std::string(kFuzzylite) + " -i '" + engine_file.string() + "' -if " + format + " -o '" +
                              out_fld.string() + "' -of fld -d '" + in_fld.string() +
                              "' -decimals 12 -dinputs false > /dev/null 2>&1";
  if (std::system(command.c_str()) != 0) return false;
  const testing::Table t = testing::ReadTable(out_fld, 0);
  outputs = t.outputs;
  return outputs.size() == inputs.size();
}

TEST(FuzzyliteInterop, OurFllAndFisExportsReproduceOurOutputsInFuzzylite) {
  if (!std::filesystem::exists(kFuzzylite)) GTEST_SKIP() << "the fuzzylite program is not installed";
  const auto bases = ExampleBases(".fld");
  if (bases.empty()) GTEST_SKIP() << "fuzzylite examples not found";
  const auto dir = TempDir();
  int fll_ok = 0, fcl_ok = 0, fis_ok = 0, fis_tried = 0, fis_complete = 0;
  for (const std::string& base : bases) {
    if (base == "takagi-sugeno/approximation") continue;  // Function terms
    const Engine e = ReadFll(testing::ReadText(ExamplesDir() / (base + ".fll")), base + ".fll");
    const testing::Table table = testing::ReadTable(ExamplesDir() / (base + ".fld"), e.inputs.size(), 128);
    const auto ours = testing::EvaluateRows(e, table.inputs);
    std::vector<std::vector<double>> theirs;

    const auto fll_path = dir / "engine.fll";
    std::ofstream(fll_path) << WriteFll(e);
    ASSERT_TRUE(RunFuzzylite(fll_path, "fll", e, table.inputs, theirs)) << base << ": fuzzylite rejected our FLL";
    const double fll_diff = testing::MaxDifference(ours, theirs);
    EXPECT_LE(fll_diff, kTolerance) << base << " (FLL)";
    if (fll_diff <= kTolerance) ++fll_ok;

    // FCL likewise (our '//flctune' annotations are comments to fuzzylite).
    {
      std::string plain_fcl;
      std::istringstream fcl_lines(WriteFcl(e));
      for (std::string line; std::getline(fcl_lines, line);) {
        if (line.find("//flctune") == std::string::npos) plain_fcl += line + "\n";
      }
      const auto fcl_path = dir / "engine.fcl";
      std::ofstream(fcl_path) << plain_fcl;
      ASSERT_TRUE(RunFuzzylite(fcl_path, "fcl", e, table.inputs, theirs)) << base << ": fuzzylite rejected our FCL";
      const auto ours_fcl = testing::EvaluateRows(ReadFcl(plain_fcl, base + ".fcl"), table.inputs);
      const double fcl_diff = testing::MaxDifference(ours_fcl, theirs);
      EXPECT_LE(fcl_diff, kTolerance) << base << " (FCL)";
      if (fcl_diff <= kTolerance) ++fcl_ok;
    }
    // FIS: fuzzylite skips our '#flctune' annotations as comments, so it
    // reads the plain FIS; check that it reads it as we read the same plain
    // text. Hybrid engines are left out: there we deliberately give
    // Constant-term outputs WeightedAverage (fis.hpp), fuzzylite does not.
    std::string fis;
    try {
      fis = WriteFis(e);
    } catch (const std::invalid_argument&) {
      continue;  // chained rules: not expressible in FIS
    }
    if (fis.find("Type='hybrid'") != std::string::npos) continue;
    std::string plain;
    std::istringstream lines(fis);
    for (std::string line; std::getline(lines, line);) {
      if (line.rfind("#flctune", 0) != 0 && line.rfind("%flctune", 0) != 0) plain += line + "\n";
    }
    ++fis_tried;
    const auto fis_path = dir / "engine.fis";
    std::ofstream(fis_path) << plain;
    ASSERT_TRUE(RunFuzzylite(fis_path, "fis", e, table.inputs, theirs)) << base << ": fuzzylite rejected our FIS";
    const auto ours_plain = testing::EvaluateRows(ReadFis(plain, base + ".fis"), table.inputs);
    const double fis_diff = testing::MaxDifference(ours_plain, theirs);
    EXPECT_LE(fis_diff, kTolerance) << base << " (FIS)";
    if (fis_diff <= kTolerance) ++fis_ok;
    if (testing::MaxDifference(ours_plain, ours) <= kTolerance) ++fis_complete;
  }
  std::printf("  fuzzylite reproduces our outputs: FLL %d examples; FCL %d; FIS %d of %d exports (%d of them also"
              " without the annotations equal to the original engine)\n", fll_ok, fcl_ok, fis_ok, fis_tried, fis_complete);
  EXPECT_GE(fll_ok, 17);
  EXPECT_GE(fcl_ok, 17);
  EXPECT_GE(fis_tried, 5);
  std::filesystem::remove_all(dir);
}

TEST(FuzzyliteInterop, PaperControllerExportsLoadInFuzzyliteAndAgree) {
  if (!std::filesystem::exists(kFuzzylite)) GTEST_SKIP() << "the fuzzylite program is not installed";
  const auto path = std::filesystem::path(FLCTUNE_SOURCE_DIR) / "configs/controllers/paper_handmade.fll";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  const Engine e = ReadFll(testing::ReadText(path), path.string());
  // Inputs over each range and a little beyond, from a fixed seed.
  Stream stream(StreamKey{42, Purpose::kGeneric, 0, 0, 0});
  std::vector<std::vector<double>> inputs(256);
  for (auto& row : inputs) {
    for (const InputVariable& v : e.inputs) row.push_back(stream.Uniform(v.minimum - 0.1, v.maximum + 0.1));
  }
  const auto ours = testing::EvaluateRows(e, inputs);
  const auto dir = TempDir();
  const std::vector<std::pair<const char*, std::string>> exports = {
      {"fll", WriteFll(e)}, {"fis", WriteFis(e)}, {"fcl", WriteFcl(e)}};
  for (const auto& [format, text] : exports) {
    const auto file = dir / (std::string("paper.") + format);
    std::ofstream(file) << text;
    std::vector<std::vector<double>> theirs;
    ASSERT_TRUE(RunFuzzylite(file, format, e, inputs, theirs)) << format;
    EXPECT_LE(testing::MaxDifference(ours, theirs), kTolerance) << format;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace flctune::core
