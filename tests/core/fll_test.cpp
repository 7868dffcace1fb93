// FLL: reading fuzzylite's dialect, exact write/read round trips, and a
// corpus of malformed files that must each give a located error.
#include "flctune/core/fll.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "flctune/base/random.hpp"
#include "flctune/base/error.hpp"
#include "flctune/core/evaluate.hpp"
#include "flctune/core/formats.hpp"

namespace fs = std::filesystem;
using namespace flctune::core;

namespace {

const char* kSmall = R"(# leading comment
Engine: small
description: two inputs, hybrid
InputVariable: a   # trailing comment
  description: first
  enabled: true
  range: -1 1
  lock-range: true
  term: n Triangle -1 -1 0 0.5
  term: p Discrete 0 0 0.5 1 1 1 0.75
InputVariable: b
  range: 0 10
  term: all Gaussian 5 2
OutputVariable: y
  range: 0 1
  lock-range: false
  accumulation: Maximum
  defuzzifier: Bisector 321
  default: 0.125
  lock-valid: true
  term: lo Ramp 1 0
  term: hi Ramp 0 1
OutputVariable: z
  range: 0 1
  aggregation: none
  defuzzifier: WeightedSum TakagiSugeno
  term: line Linear 0.5 -0.25 0.1
RuleBlock: first
  enabled: true
  conjunction: Minimum
  disjunction: Maximum
  implication: AlgebraicProduct
  activation: Highest 2
  rule: if a is n and b is all then y is lo
  rule: if a is p or b is very all then y is hi and z is line with 0.5
)";

}  // namespace

TEST(Fll, ReadsEveryProperty) {
  const Engine e = ReadFll(kSmall, "small.fll");
  EXPECT_EQ(e.name, "small");
  EXPECT_EQ(e.description, "two inputs, hybrid");
  ASSERT_EQ(e.inputs.size(), 2u);
  const InputVariable& a = e.inputs[0];
  EXPECT_EQ(a.description, "first");
  EXPECT_EQ(a.minimum, -1.0);
  EXPECT_TRUE(a.lock_value_in_range);
  ASSERT_EQ(a.terms.size(), 2u);
  EXPECT_EQ(a.terms[0].height, 0.5);  // trailing extra number
  EXPECT_EQ(a.terms[0].parameters, (std::vector<double>{-1, -1, 0}));
  EXPECT_EQ(a.terms[1].kind, TermKind::kDiscrete);
  EXPECT_EQ(a.terms[1].height, 0.75);  // odd count: last is the height
  EXPECT_EQ(a.terms[1].parameters.size(), 6u);
  const OutputVariable& y = e.outputs[0];
  EXPECT_EQ(y.aggregation, SNorm::kMaximum);  // fuzzylite 5 "accumulation"
  EXPECT_EQ(y.defuzzifier.kind, DefuzzifierKind::kBisector);
  EXPECT_EQ(y.defuzzifier.resolution, 321);
  EXPECT_EQ(y.default_value, 0.125);
  EXPECT_TRUE(y.lock_previous_value);  // fuzzylite 5 "lock-valid"
  const OutputVariable& z = e.outputs[1];
  EXPECT_FALSE(z.aggregation.has_value());
  EXPECT_EQ(z.defuzzifier.kind, DefuzzifierKind::kWeightedSum);
  EXPECT_EQ(z.defuzzifier.type, WeightedType::kTakagiSugeno);
  EXPECT_EQ(z.terms[0].parameters.size(), 3u);
  const RuleBlock& b = e.rule_blocks[0];
  EXPECT_EQ(b.conjunction, TNorm::kMinimum);
  EXPECT_EQ(b.implication, TNorm::kAlgebraicProduct);
  EXPECT_EQ(b.activation.kind, ActivationKind::kHighest);
  EXPECT_EQ(b.activation.count, 2);
  ASSERT_EQ(b.rules.size(), 2u);
  EXPECT_EQ(b.rules[1].weight, 0.5);
  EXPECT_EQ(b.rules[1].consequent.size(), 2u);
  EXPECT_TRUE(e.Validate().empty());
}

TEST(Fll, DefaultsWhenPropertiesAreOmitted) {
  const Engine e = ReadFll("Engine: d\nInputVariable: a\nOutputVariable: y\nRuleBlock: \n", "d.fll");
  EXPECT_TRUE(e.inputs[0].enabled);
  EXPECT_EQ(e.inputs[0].minimum, 0.0);
  EXPECT_EQ(e.inputs[0].maximum, 1.0);
  EXPECT_TRUE(std::isnan(e.outputs[0].default_value));
  EXPECT_EQ(e.outputs[0].defuzzifier.kind, DefuzzifierKind::kNone);
  EXPECT_EQ(e.rule_blocks[0].activation.kind, ActivationKind::kGeneral);
  EXPECT_FALSE(e.rule_blocks[0].conjunction.has_value());
}

TEST(Fll, RulesMayReferToVariablesDeclaredLater) {
  const Engine e = ReadFll(
      "Engine: late\nRuleBlock: b\n  rule: if a is x then y is c\nInputVariable: a\n  term: x Ramp 0 1\n"
      "OutputVariable: y\n  defuzzifier: WeightedAverage\n  term: c Constant 1\n",
      "late.fll");
  ASSERT_EQ(e.rule_blocks[0].rules.size(), 1u);
}

TEST(Fll, WriteThenReadIsExact) {
  flctune::Stream stream({7, flctune::Purpose::kGeneric, 0, 0, 0});
  Engine e = ReadFll(kSmall, "small.fll");
  // Awkward doubles must survive: shortest round-trip text.
  e.inputs[1].terms[0].parameters = {stream.Uniform(0, 10), stream.Uniform(0.1, 3) * 1e-7};
  e.outputs[0].default_value = -std::numeric_limits<double>::infinity();
  e.outputs[0].terms[0].parameters = {1.0 / 3.0, 0.1 + 0.2};
  const std::string text = WriteFll(e);
  const Engine back = ReadFll(text, "back.fll");
  EXPECT_EQ(WriteFll(back), text);
  EXPECT_EQ(back.inputs[1].terms[0].parameters, e.inputs[1].terms[0].parameters);
  EXPECT_EQ(back.outputs[0].terms[0].parameters, e.outputs[0].terms[0].parameters);
  EXPECT_EQ(back.outputs[0].default_value, e.outputs[0].default_value);
  EXPECT_EQ(back.inputs[0].terms[1].height, 0.75);
  for (int i = 0; i < 50; ++i) {
    const std::vector<double> x = {stream.Uniform(-1.2, 1.2), stream.Uniform(-1, 11)};
    const auto o1 = Evaluate(e, x), o2 = Evaluate(back, x);
    for (std::size_t k = 0; k < o1.size(); ++k) {
      EXPECT_TRUE(o1[k] == o2[k] || (std::isnan(o1[k]) && std::isnan(o2[k])));
    }
  }
}

TEST(Fll, EveryFuzzyliteExampleRoundTrips) {
  const fs::path root = FLCTUNE_FUZZYLITE_EXAMPLES;
  if (!fs::is_directory(root)) GTEST_SKIP() << "fuzzylite examples not found at " << root;
  int count = 0;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (entry.path().extension() != ".fll") continue;
    const std::string text = ReadTextFile(entry.path());
    if (text.find(" Function ") != std::string::npos) continue;  // unsupported term kind
    const Engine e = ReadFll(text, entry.path().string());
    const std::string written = WriteFll(e);
    EXPECT_EQ(WriteFll(ReadFll(written, "written.fll")), written) << entry.path();
    ++count;
  }
  EXPECT_GE(count, 20);
}

TEST(Fll, FunctionTermsAreRejectedClearly) {
  try {
    ReadFll("Engine: f\nInputVariable: a\n  term: f Function sin(a)\n", "f.fll");
    FAIL() << "no error";
  } catch (const flctune::ParseError& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_NE(std::string(e.what()).find("Function term kind is not supported"), std::string::npos);
  }
}

// Malformed files: each must throw ParseError at the right line with a
// message that says what was expected, never crash or hang.
TEST(Fll, MalformedInputGivesLocatedErrors) {
  struct Case {
    const char* text;
    int line;
    const char* message;
  };
  const Case cases[] = {
      {"Engine: x\nInputVariable: a\n  term: t Trianglee 0 1 2\n", 3, "expected a term kind"},
      {"Engine: x\nInputVariable: a\n  term: t Triangle 0 1\n", 3, "takes 3 parameters"},
      {"Engine: x\nInputVariable: a\n  term: t Triangle 0 1 2 3 4\n", 3, "takes 3 parameters"},
      {"Engine: x\nInputVariable: a\n  term: t Triangle 0 x 2\n", 3, "expected a number, found 'x'"},
      {"Engine: x\nInputVariable: a\n  term: t Triangle 0 1e400 2\n", 3, "found '1e400'"},
      {"Engine: x\nInputVariable: a\n  term: t\n", 3, "expected a term kind"},
      {"Engine: x\nInputVariable: a\n  range: 0\n", 3, "expected 'range: <minimum> <maximum>'"},
      {"Engine: x\nInputVariable: a\n  enabled: yes\n", 3, "expected true or false"},
      {"Engine: x\nInputVariable: a\n  colour: red\n", 3, "unknown key 'colour'"},
      {"Engine: x\nInputVariable: a\n  no colon here\n", 3, "expected 'key: value'"},
      {"Engine: x\nOutputVariable: y\n  defuzzifier: Centroidd 100\n", 3, "expected a defuzzifier"},
      {"Engine: x\nOutputVariable: y\n  defuzzifier: Centroid 0\n", 3, "expected a resolution"},
      {"Engine: x\nOutputVariable: y\n  defuzzifier: Centroid 2.5\n", 3, "expected a resolution"},
      {"Engine: x\nOutputVariable: y\n  aggregation: Maximal\n", 3, "expected an S-norm"},
      {"Engine: x\nRuleBlock: b\n  conjunction: Max\n", 3, "expected a T-norm"},
      {"Engine: x\nRuleBlock: b\n  activation: Highest many\n", 3, "expected a number of rules"},
      {"Engine: x\nRuleBlock: b\n  activation: Threshold >=\n", 3, "Threshold <comparison> <value>"},
      {"Engine: x\nInputVariable: a\n  term: t Ramp 0 1\nRuleBlock: b\n  rule: if a is t then q is t\n", 5,
       "unknown output variable 'q'"},
      {"Engine: x\nInputVariable: a\n  term: t Ramp 0 1\nRuleBlock: b\n  rule: if a is\n", 5, "rule:"},
      {"Engine: x\nEngine: y\n", 2, "one Engine per file"},
      {"term: t Ramp 0 1\n", 1, "expected 'Engine:'"},
      {"Engine: x\nInputVariable: a b\n", 2, "one word"},
      {"Engine: x\nInputVariable: a\n  term: t Discrete 1\n", 3, "Discrete takes x y pairs"},
      {"Engine: x\nInputVariable: a\n  term: t Constant\n", 3, "Constant takes 1 value"},
      {"\x01\x02\xff:\x7f\n", 1, "expected 'Engine:'"},
  };
  for (const Case& c : cases) {
    try {
      ReadFll(c.text, "bad.fll");
      ADD_FAILURE() << "no error for: " << c.text;
    } catch (const flctune::ParseError& e) {
      EXPECT_EQ(e.line(), c.line) << c.text;
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind("bad.fll:" + std::to_string(c.line) + ": ", 0), 0u) << e.what();
    }
  }
}

TEST(Fll, SemanticProblemsParseButFailValidation) {
  const Engine e = ReadFll(
      "Engine: x\nInputVariable: a\n  range: 1 0\n  term: t Triangle 0 nan 2\n  term: u Triangle 2 1 0\n"
      "OutputVariable: y\n  term: c Constant 1\nRuleBlock: b\n  rule: if a is t and a is u then y is c\n",
      "sem.fll");
  const std::vector<std::string> problems = e.Validate();
  auto has = [&](const std::string& s) {
    for (const std::string& p : problems) {
      if (p.find(s) != std::string::npos) return true;
    }
    return false;
  };
  EXPECT_TRUE(has("range [1, 0]"));
  EXPECT_TRUE(has("parameter 2 is NaN"));
  EXPECT_TRUE(has("non-decreasing"));
  EXPECT_TRUE(has("needs a defuzzifier"));
  EXPECT_TRUE(has("no conjunction"));
  EXPECT_GE(problems.size(), 5u);  // all at once
}

TEST(Fll, FixtureWithUnknownTermIsReportedAtItsLine) {
  const fs::path p = fs::path(FLCTUNE_FIXTURES_DIR) / "core" / "bad_unknown_term.fll";
  try {
    ReadFll(ReadTextFile(p), p.string());
    FAIL();
  } catch (const flctune::ParseError& e) {
    EXPECT_EQ(e.line(), 6);
  }
}

// No input may crash or hang the reader: truncations and random byte edits
// of a real file either parse or throw ParseError; what parses and
// validates also evaluates.
TEST(Fll, TruncationsAndRandomEditsAreAnErrorOrAnEngine) {
  const std::string base = kSmall;
  flctune::Stream stream({3, flctune::Purpose::kGeneric, 0, 0, 0});
  int errors = 0, engines = 0;
  auto attempt = [&](const std::string& text) {
    try {
      const Engine e = ReadFll(text, "mutant.fll");
      ++engines;
      if (e.Validate().empty()) {
        std::vector<double> x(e.inputs.size(), 0.25);
        (void)Evaluate(e, x);
      }
    } catch (const flctune::ParseError&) {
      ++errors;
    }
  };
  for (std::size_t cut = 0; cut < base.size(); cut += 7) attempt(base.substr(0, cut));
  const char kAlphabet[] = " \n\t:#()-.0123456789eEnaifxyzTriangleRamp\x01\xff";
  for (int i = 0; i < 400; ++i) {
    std::string text = base;
    const int edits = 1 + static_cast<int>(stream.NextU32() % 4);
    for (int k = 0; k < edits; ++k) {
      const std::size_t at = stream.NextU32() % text.size();
      text[at] = kAlphabet[stream.NextU32() % (sizeof(kAlphabet) - 1)];
    }
    attempt(text);
  }
  EXPECT_GT(errors, 0);
  EXPECT_GT(engines, 0);
}
