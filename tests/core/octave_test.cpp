// Our FIS export in Octave's fuzzy-logic-toolkit (Debian octave and
// octave-fuzzy-logic-toolkit, installed by scripts/install-deps): readfis
// loads the export of the paper controller and of every fuzzylite example
// FIS can hold, and evalfis matches our evaluator (the one `flctune infer`
// runs): within 1e-9 for Sugeno engines (1,000 random inputs for the paper
// controller, 200 for the other Sugeno examples: Octave's interpreted
// evalfis takes ~45 s of CPU for the paper's 1,000), on 100 random inputs
// within 2 x output range / 100 for Mamdani ones, whose
// centroids are both sums over ~100 samples (fuzzylite: `resolution`
// midpoints; evalfis: its default 101 points, the ends included).
// Everything runs in ONE Octave process (its start-up is slow).
// Skipped with a message when octave-cli or the toolkit is absent.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/format_testing.hpp"
#include "flctune/base/random.hpp"
#include "flctune/core/fis.hpp"
#include "flctune/core/fll.hpp"
#include "flctune/core/norms.hpp"

namespace flctune::core {
namespace {

namespace fs = std::filesystem;

struct Case {
  std::string label;
  Engine engine;
  bool sugeno = false;
  bool compare = true;  // false: hedges that Octave defines otherwise (readfis only)
  double tolerance = 1e-9;
  std::vector<std::vector<double>> inputs, expected;
};

std::string Exact(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

bool HaveOctaveToolkit() {
  return std::system("command -v octave-cli > /dev/null 2>&1") == 0 &&
         std::system("octave-cli --no-gui --norc --quiet --eval \"pkg load fuzzy-logic-toolkit\" > /dev/null 2>&1") == 0;
}

TEST(Octave, ReadfisLoadsOurExportsAndEvalfisMatches) {
  if (!HaveOctaveToolkit()) {
    GTEST_SKIP() << "octave-cli with fuzzy-logic-toolkit not found (Debian octave, octave-fuzzy-logic-toolkit; "
                    "scripts/install-deps installs them): FIS export not checked in Octave";
  }
  const fs::path dir = fs::temp_directory_path() / ("flctune_octave_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);

  std::vector<std::pair<std::string, fs::path>> sources = {
      {"paper_handmade", fs::path(FLCTUNE_SOURCE_DIR) / "configs/controllers/paper_handmade.fll"}};
  for (const std::string& base : testing::ExampleBases(".fll")) {
    sources.push_back({base, testing::ExamplesDir() / (base + ".fll")});
  }
  std::vector<Case> cases;
  std::vector<std::string> refused;
  Stream stream(StreamKey{15, Purpose::kGeneric, 0, 0, 0});
  for (const auto& [label, path] : sources) {
    Engine e;
    try {
      e = ReadFll(testing::ReadText(path), path.string());
    } catch (const std::exception&) {
      refused.push_back(label + " (not read: Function term)");
      continue;
    }
    std::string fis;
    try {
      fis = WriteFis(e);
    } catch (const std::invalid_argument& ex) {
      refused.push_back(label + " (" + ex.what() + ")");
      continue;
    }
    Case c;
    c.label = label;
    c.sugeno = fis.find("Type='sugeno'") != std::string::npos;
    double tolerance = 1e-9;
    for (const OutputVariable& o : e.outputs) {
      if (IsIntegral(o.defuzzifier.kind)) tolerance = std::max(tolerance, 2.0 * (o.maximum - o.minimum) / 100.0);
    }
    c.tolerance = tolerance;
    // Octave reads a hedge code's fraction as a power (.05 x^0.5, .2 x^2,
    // .4 x^4, the same as fuzzylite's somewhat / very / very very), but .3 as
    // x^3 where fuzzylite's `extremely` is a contrast curve, .01 and .99 as
    // powers too, and hedges in conclusions otherwise: such engines are only
    // loaded, not compared.
    for (const RuleBlock& b : e.rule_blocks) {
      for (const Rule& r : b.rules) {
        for (const ExpressionNode& n : r.antecedent.nodes) {
          if (n.kind != ExpressionNode::Kind::kProposition) continue;
          for (Hedge h : n.proposition.hedges) {
            if (h == Hedge::kExtremely || h == Hedge::kSeldom || h == Hedge::kAny) c.compare = false;
          }
        }
        for (const Conclusion& k : r.consequent) c.compare = c.compare && k.hedges.empty();
      }
    }
    // MATLAB's name of the algebraic sum, 'probor', is not in Octave's
    // toolkit 0.4.6: readfis loads such a file, evalfis cannot run it.
    if (fis.find("Method='probor'") != std::string::npos) c.compare = false;
    const std::string stem = std::to_string(cases.size());
    { std::ofstream(dir / (stem + ".fis")) << fis; }
    if (!c.compare) std::ofstream(dir / (stem + ".skip")) << "readfis only\n";
    std::ofstream in(dir / (stem + ".in"));
    // Octave's evalfis is interpreted: ~45 s of CPU for the paper's 1,000 rows.
    const int rows = label == "paper_handmade" ? 1000 : c.sugeno ? 200 : 100;
    for (int r = 0; r < rows; ++r) {
      std::vector<double> row;
      for (const InputVariable& v : e.inputs) row.push_back(stream.Uniform(v.minimum, v.maximum));
      for (std::size_t i = 0; i < row.size(); ++i) in << (i ? " " : "") << Exact(row[i]);
      in << "\n";
      c.inputs.push_back(row);
    }
    c.expected = testing::EvaluateRows(e, c.inputs);
    c.engine = std::move(e);
    cases.push_back(std::move(c));
  }
  ASSERT_GE(cases.size(), 8u) << "too few engines exported";

  std::ostringstream script;
  script << "pkg load fuzzy-logic-toolkit\n"
         << "d = '" << dir.string() << "';\n"
         << "for k = 0:" << cases.size() - 1 << "\n"
         << "  f = fullfile(d, sprintf('%d', k));\n"
         << "  try\n"
         << "    fis = readfis([f '.fis']);\n"
         << "    fid = fopen([f '.loaded'], 'w'); fprintf(fid, '%s\\n', fis.type); fclose(fid);\n"
         << "    x = dlmread([f '.in'], ' ');\n"
         << "    if exist([f '.skip'], 'file') == 2, continue; end\n"
         << "    y = evalfis(x, fis);\n"
         << "    fid = fopen([f '.out'], 'w'); fprintf(fid, [repmat('%.17g ', 1, columns(y)) '\\n'], y'); fclose(fid);\n"
         << "  catch err\n"
         << "    fid = fopen([f '.err'], 'w'); fprintf(fid, '%s\\n', err.message); fclose(fid);\n"
         << "  end\n"
         << "end\n";
  { std::ofstream(dir / "check.m") << script.str(); }
  const std::string command = "cd " + dir.string() + " && octave-cli --no-gui --norc --quiet check.m > octave.log 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << testing::ReadText(dir / "octave.log");

  int sugeno = 0, mamdani = 0, loaded = 0;
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const Case& c = cases[k];
    SCOPED_TRACE(c.label);
    const fs::path err = dir / (std::to_string(k) + ".err");
    ASSERT_FALSE(fs::exists(err)) << "Octave: " << testing::ReadText(err) << "\n"
                                  << testing::ReadText(dir / (std::to_string(k) + ".fis"));
    ASSERT_TRUE(fs::exists(dir / (std::to_string(k) + ".loaded"))) << "readfis did not load it";
    ++loaded;
    if (!c.compare) {
      std::printf("  %-40s %-8s loaded by readfis; evalfis not compared (hedges or 'probor' Octave lacks)\n",
                  c.label.c_str(), c.sugeno ? "sugeno" : "mamdani");
      continue;
    }
    std::ifstream out(dir / (std::to_string(k) + ".out"));
    ASSERT_TRUE(out.good()) << "no evalfis output";
    double worst = 0.0;
    int compared = 0, no_rule = 0;
    for (std::size_t r = 0; r < c.inputs.size(); ++r) {
      for (std::size_t o = 0; o < c.engine.outputs.size(); ++o) {
        double theirs = 0.0;
        ASSERT_TRUE(out >> theirs) << "row " << r;
        const double ours = c.expected[r][o];
        const double default_value = c.engine.outputs[o].default_value;
        // No rule fired: we give the output's default, Octave NaN (0 / 0).
        if (std::isnan(theirs) && (std::isnan(ours) || ours == default_value)) {
          ++no_rule;
          continue;
        }
        ++compared;
        worst = std::max(worst, std::fabs(theirs - ours));
        ASSERT_NEAR(theirs, ours, c.tolerance) << "row " << r << ", output " << c.engine.outputs[o].name;
      }
    }
    (c.sugeno ? sugeno : mamdani) += 1;
    std::printf("  %-40s %-8s %5d values, %4d without a rule, max |evalfis - ours| = %.3g (tolerance %.3g)\n",
                c.label.c_str(), c.sugeno ? "sugeno" : "mamdani", compared, no_rule, worst, c.tolerance);
  }
  for (const std::string& r : refused) std::printf("  refused: %s\n", r.c_str());
  std::printf("  readfis loaded %d of %zu exports; evalfis compared on %d Sugeno and %d Mamdani engines\n", loaded,
              cases.size(), sugeno, mamdani);
  // Measured: 11 exports loaded; 6 Sugeno and 2 Mamdani engines compared.
  EXPECT_EQ(loaded, static_cast<int>(cases.size()));
  EXPECT_GE(sugeno, 5);
  EXPECT_GE(mamdani, 2);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace flctune::core
