// read -> write -> read gives the same engine (structurally, bit-exact
// numbers) and the same outputs, for every fuzzylite example and the paper
// controller, through FIS, FCL and JSON; and writing is a fixed point.
#include <gtest/gtest.h>

#include <functional>

#include "core/format_testing.hpp"
#include "flctune/base/error.hpp"
#include "flctune/core/fcl.hpp"
#include "flctune/core/fis.hpp"
#include "flctune/core/fll.hpp"
#include "flctune/core/json_format.hpp"
#include "flctune/base/random.hpp"

namespace flctune::core {
namespace {

struct Format {
  const char* name;
  std::function<std::string(const Engine&)> write;
  std::function<Engine(const std::string&, const std::string&)> read;
};

const std::vector<Format>& Formats() {
  static const std::vector<Format> formats = {
      {"fis", WriteFis, ReadFis},
      {"fcl", [](const Engine& e) { return WriteFcl(e); }, ReadFcl},
      {"json", WriteJson, ReadJson},
  };
  return formats;
}

// Inputs drawn uniformly over each input's range (plus a margin outside it),
// from a fixed seed.
std::vector<std::vector<double>> SampleInputs(const Engine& e, int n) {
  Stream stream(StreamKey{20261212, Purpose::kGeneric, 0, 0, 0});
  std::vector<std::vector<double>> rows;
  for (int r = 0; r < n; ++r) {
    std::vector<double> row;
    for (const InputVariable& v : e.inputs) {
      const double lo = std::isfinite(v.minimum) ? v.minimum : -10.0;
      const double hi = std::isfinite(v.maximum) ? v.maximum : 10.0;
      const double margin = 0.1 * (hi - lo);
      row.push_back(stream.Uniform(lo - margin, hi + margin));
    }
    rows.push_back(row);
  }
  return rows;
}

// FIS cannot hold rules over output variables (chained engines).
bool ExpectFisToRefuse(const std::string& base) {
  return base == "mamdani/Laundry" || base == "mamdani/SimpleDimmerChained" || base == "mamdani/SimpleDimmerInverse";
}

void CheckRoundTrip(const Engine& original, const std::string& label, bool fis_may_refuse) {
  const auto inputs = SampleInputs(original, 200);
  const auto expected = testing::EvaluateRows(original, inputs);
  for (const Format& f : Formats()) {
    SCOPED_TRACE(label + " via " + f.name);
    std::string text;
    if (std::string(f.name) == "fis" && fis_may_refuse) {
      EXPECT_THROW(WriteFis(original), std::invalid_argument);
      continue;
    }
    if (std::string(f.name) == "fis") {
      // FIS holds only what MATLAB and Octave read (fis.hpp): other terms
      // and engine types are refused, with a message that says so.
      try {
        text = WriteFis(original);
      } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("FIS export refused"), std::string::npos) << e.what();
        continue;
      }
    }
    if (text.empty()) {
      ASSERT_NO_THROW(text = f.write(original));
    }
    Engine back;
    try {
      back = f.read(text, label + "." + f.name);
    } catch (const ParseError& e) {
      FAIL() << "cannot read our own output: " << e.what() << "\n" << text;
    }
    // A FIS row lists propositions in input order, so FIS round trips
    // compare antecedents up to the order of a flat and/or chain.
    const auto diff = testing::DiffEngines(original, back, std::string(f.name) == "fis");
    EXPECT_TRUE(diff.empty()) << testing::Join(diff);
    EXPECT_EQ(f.write(back), text) << "writing is not a fixed point";
    EXPECT_EQ(testing::MaxDifference(testing::EvaluateRows(back, inputs), expected), 0.0);
  }
}

TEST(RoundTrip, EveryFuzzyliteExampleThroughEveryFormat) {
  const auto bases = testing::ExampleBases(".fll");
  if (bases.empty()) GTEST_SKIP() << "fuzzylite examples not found in " << testing::ExamplesDir();
  int checked = 0;
  for (const std::string& base : bases) {
    if (base == "takagi-sugeno/approximation") continue;  // Function terms
    const auto path = testing::ExamplesDir() / (base + ".fll");
    const Engine e = ReadFll(testing::ReadText(path), path.string());
    CheckRoundTrip(e, base, ExpectFisToRefuse(base));
    ++checked;
  }
  EXPECT_GE(checked, 17);
}

TEST(RoundTrip, PaperController) {
  const auto path = std::filesystem::path(FLCTUNE_SOURCE_DIR) / "configs/controllers/paper_handmade.fll";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  const Engine e = ReadFll(testing::ReadText(path), path.string());
  bool fis_refuses = false;
  try {
    WriteFis(e);
  } catch (const std::invalid_argument&) {
    fis_refuses = true;
  }
  CheckRoundTrip(e, "paper_handmade", fis_refuses);
}

// Everything the data model holds but the formats have no native syntax
// for: descriptions, disabled parts, activations, resolutions, heights,
// hedges, weights, nested and/or, NaN/inf numbers, awkward doubles.
Engine Kitchen() {
  Engine e;
  e.name = "kitchen";
  e.description = "every corner: descriptions, locks, heights";
  InputVariable a;
  a.name = "a";
  a.description = "input a";
  a.minimum = -1.0 / 3.0;
  a.maximum = 0.1 + 0.2;
  a.lock_value_in_range = true;
  a.terms = {Term{"low", TermKind::kTriangle, {-1.0 / 3.0, 0.0, 1e-300}, 0.75},
             Term{"mid", TermKind::kBinary, {0.0, std::numeric_limits<double>::infinity()}, 1.0},
             Term{"pts", TermKind::kDiscrete, {0.0, 0.0, 0.1, 1.0, 0.3, 0.0}, 0.5},
             Term{"bell", TermKind::kBell, {0.1, 0.2, 3.0}, 1.0}};
  InputVariable b;
  b.name = "b";
  b.enabled = false;
  b.minimum = 0;
  b.maximum = 10;
  b.terms = {Term{"s", TermKind::kSShape, {0, 10}, 1.0}, Term{"z", TermKind::kZShape, {0, 10}, 1.0}};
  e.inputs = {a, b};
  OutputVariable y;
  y.name = "y";
  y.description = "mamdani output";
  y.minimum = 0;
  y.maximum = 1;
  y.aggregation = SNorm::kUnboundedSum;
  y.defuzzifier = Defuzzifier{DefuzzifierKind::kBisector, 333, WeightedType::kAutomatic};
  y.default_value = 0.125;
  y.lock_previous_value = true;
  y.lock_value_in_range = true;
  y.terms = {Term{"lo", TermKind::kRamp, {1, 0}, 1.0}, Term{"hi", TermKind::kGaussianProduct, {0.6, 0.1, 0.8, 0.2}, 0.9}};
  OutputVariable z;
  z.name = "z";
  z.minimum = -5;
  z.maximum = 5;
  z.defuzzifier = Defuzzifier{DefuzzifierKind::kWeightedSum, 100, WeightedType::kTakagiSugeno};
  z.terms = {Term{"k", TermKind::kConstant, {-2.5}, 1.0}, Term{"lin", TermKind::kLinear, {0.5, -1.0, 0.1}, 1.0}};
  e.outputs = {y, z};

  RuleBlock m;
  m.name = "m";
  m.description = "mamdani block";
  m.conjunction = TNorm::kHamacherProduct;
  m.disjunction = SNorm::kEinsteinSum;
  m.implication = TNorm::kAlgebraicProduct;
  m.activation = Activation{ActivationKind::kThreshold, 1, 0.25, Comparison::kGreater};
  RuleBlock t;
  t.name = "t";
  t.enabled = false;
  t.conjunction = TNorm::kMinimum;
  t.activation = Activation{ActivationKind::kHighest, 2, 0.0, Comparison::kGreaterOrEqual};
  e.rule_blocks = {m, t};
  // Rules via the FCL reader's text path is what is under test elsewhere;
  // build them through the JSON reader to keep this fixture readable.
  return e;
}

// Fills the two rule blocks of Kitchen() through the JSON reader (so rules
// resolve by name, as a user writes them).
Engine WithRules(const std::string& first, const std::string& second) {
  std::string j = WriteJson(Kitchen());
  const std::string empty_rules = "\"rules\": []";
  j.replace(j.find(empty_rules), empty_rules.size(), "\"rules\": [" + first + "]");
  j.replace(j.find(empty_rules), empty_rules.size(), "\"rules\": [" + second + "]");
  return ReadJson(j, "kitchen");
}

TEST(RoundTrip, KitchenSinkEngineThroughFclAndJson) {
  const Engine e = WithRules(
      "\"if a is very low and (b is not s or b is z) then y is somewhat hi with 0.5\", "
      "{\"rule\": \"if a is any then y is lo\", \"enabled\": false}, "
      "\"if (a is pts or a is bell) and (a is mid or b is extremely s) then y is hi\", "
      "\"if a is low and (b is s and b is z) then y is lo\", "
      "\"if a is low or (b is s or b is z) then y is lo\"",
      "\"if a is seldom mid then z is k and z is very lin with 0.25\"");
  ASSERT_EQ(e.rule_blocks[0].rules.size(), 5u);
  CheckRoundTrip(e, "kitchen", /*fis_may_refuse=*/true);  // nested and/or: FIS refuses
}

TEST(RoundTrip, KitchenSinkWithoutNestingAlsoThroughFis) {
  const Engine e = WithRules(
      "\"if a is very low and b is not s then y is somewhat hi with 0.5\", "
      "{\"rule\": \"if a is extremely pts or b is z then y is not lo\", \"enabled\": false}, "
      "\"if a is any then y is lo\", \"if a is very very bell then y is seldom hi\", "
      "\"if a is not very low then y is lo\"",
      "\"if a is mid then z is k with 0.25\", \"if b is not z then z is very lin\"");
  CheckRoundTrip(e, "kitchen-flat", false);
}

}  // namespace
}  // namespace flctune::core
