// Format dispatch: extensions, missing files, and read -> write -> read
// through every format for the fuzzylite examples.
#include "flctune/core/formats.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "flctune/base/error.hpp"
#include "flctune/core/evaluate.hpp"
#include "flctune/core/fll.hpp"

namespace fs = std::filesystem;
using namespace flctune::core;

TEST(Formats, ExtensionChoosesTheFormat) {
  EXPECT_EQ(FormatFromPath("a/b/tipper.fll"), RuleSetFormat::kFll);
  EXPECT_EQ(FormatFromPath("TIPPER.FIS"), RuleSetFormat::kFis);
  EXPECT_EQ(FormatFromPath("x.fcl"), RuleSetFormat::kFcl);
  EXPECT_EQ(FormatFromPath("x.Json"), RuleSetFormat::kJson);
  EXPECT_THROW(FormatFromPath("x.txt"), flctune::ParseError);
  EXPECT_THROW(FormatFromPath("noextension"), flctune::ParseError);
  try {
    FormatFromPath("rules.xml");
  } catch (const flctune::ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("rules.xml: unknown rule-set extension '.xml'"), std::string::npos);
  }
  EXPECT_EQ(RuleSetFormatFromString("FLL"), RuleSetFormat::kFll);
  EXPECT_FALSE(RuleSetFormatFromString("yaml").has_value());
  EXPECT_STREQ(ToString(RuleSetFormat::kJson), "json");
}

TEST(Formats, MissingFileIsALocatedError) {
  try {
    ReadRuleSetFile("/nonexistent/dir/rules.fll");
    FAIL();
  } catch (const flctune::ParseError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/dir/rules.fll: cannot open: no such file");
  }
  EXPECT_THROW(ReadRuleSetFile(fs::temp_directory_path().string() + "/.fll"), flctune::ParseError);
}

TEST(Formats, ReadsAFileByExtension) {
  const fs::path p = fs::path(FLCTUNE_FIXTURES_DIR) / "core" / "bad_unknown_term.fll";
  try {
    ReadRuleSetFile(p.string());
    FAIL();
  } catch (const flctune::ParseError& e) {
    EXPECT_EQ(e.file(), p.string());
    EXPECT_EQ(e.line(), 6);
  }
}

// Every example through FLL -> X -> FLL must give the same outputs, for X in
// each format (FIS/FCL/JSON writers come from core-formats; an engine a
// format cannot express is skipped when its writer or reader says so).
TEST(Formats, ExamplesSurviveEveryFormat) {
  const fs::path root = FLCTUNE_FUZZYLITE_EXAMPLES;
  if (!fs::is_directory(root)) GTEST_SKIP() << "fuzzylite examples not found at " << root;
  int checked = 0, skipped = 0;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (entry.path().extension() != ".fll") continue;
    std::ifstream in(entry.path());
    std::stringstream text;
    text << in.rdbuf();
    if (text.str().find(" Function ") != std::string::npos) continue;
    const Engine e = ReadFll(text.str(), entry.path().string());
    for (RuleSetFormat f : {RuleSetFormat::kFll, RuleSetFormat::kFis, RuleSetFormat::kFcl, RuleSetFormat::kJson}) {
      Engine back;
      try {
        back = ReadRuleSet(WriteRuleSet(e, f), f, entry.path().stem().string() + "." + ToString(f));
      } catch (const std::exception& ex) {
        ++skipped;
        if (f == RuleSetFormat::kFll || f == RuleSetFormat::kJson) ADD_FAILURE() << entry.path() << " " << ex.what();
        continue;
      }
      ASSERT_EQ(back.inputs.size(), e.inputs.size());
      for (int k = 0; k <= 10; ++k) {
        std::vector<double> x;
        for (const InputVariable& v : e.inputs) x.push_back(v.minimum + (v.maximum - v.minimum) * k / 10.0);
        const auto o1 = Evaluate(e, x), o2 = Evaluate(back, x);
        ASSERT_EQ(o1.size(), o2.size());
        for (std::size_t i = 0; i < o1.size(); ++i) {
          EXPECT_TRUE(std::fabs(o1[i] - o2[i]) <= 1e-9 || (std::isnan(o1[i]) && std::isnan(o2[i])))
              << entry.path() << " via " << ToString(f) << " output " << i << ": " << o1[i] << " vs " << o2[i];
        }
      }
      ++checked;
    }
  }
  std::printf("  %d example/format round trips checked, %d not expressible\n", checked, skipped);
  EXPECT_GE(checked, 40);
}
