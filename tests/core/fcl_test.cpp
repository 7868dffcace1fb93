// FCL: jFuzzyLogic's dialect (IEC keywords, trian/trape/..., ACCU in the
// RULEBLOCK, RANGE optional, (* *) comments) and fuzzylite's (class names);
// the writer's fuzzylite dialect and its annotations; the IEC 61131-7
// dialect (point lists, singletons) read back to the same engine, and a
// hand-written example in the standard's own style.
#include <gtest/gtest.h>

#include <algorithm>

#include <cstdio>

#include <sstream>

#include <filesystem>

#include "core/format_testing.hpp"
#include "flctune/base/error.hpp"
#include "flctune/core/fcl.hpp"
#include "flctune/core/fll.hpp"
#include "flctune/base/random.hpp"

namespace flctune::core {
namespace {

// jFuzzyLogic's tipper.fcl, as its documentation shows it.
const char* kJflTipper = R"((* Example: A tip calculation FIS (fuzzy inference system) *)
FUNCTION_BLOCK tipper

VAR_INPUT
	service : REAL;
	food : REAL;
END_VAR

VAR_OUTPUT
	tip : REAL;
END_VAR

FUZZIFY service
	TERM poor := (0, 1) (4, 0) ;
	TERM good := (1, 0) (4,1) (6,1) (9,0);
	TERM excellent := (6, 0) (9, 1);
END_FUZZIFY

FUZZIFY food
	TERM rancid := (0, 1) (1, 1) (3,0) ;
	TERM delicious := (7,0) (9,1);
END_FUZZIFY

DEFUZZIFY tip
	TERM cheap := (0,0) (5,1) (10,0);
	TERM average := (10,0) (15,1) (20,0);
	TERM generous := (20,0) (25,1) (30,0);
	METHOD : COG;
	DEFAULT := 0;
END_DEFUZZIFY

RULEBLOCK No1
	AND : MIN;
	ACT : MIN;
	ACCU : MAX;
	RULE 1 : IF service IS poor OR food IS rancid THEN tip IS cheap;
	RULE 2 : IF service IS good THEN tip IS average;
	RULE 3 : IF service IS excellent AND food IS delicious THEN tip IS generous WITH 0.5;
END_RULEBLOCK

END_FUNCTION_BLOCK
)";

TEST(Fcl, ReadsJFuzzyLogicTipper) {
  const Engine e = ReadFcl(kJflTipper, "tipper.fcl");
  EXPECT_EQ(e.name, "tipper");
  ASSERT_EQ(e.inputs.size(), 2u);
  const InputVariable& service = e.inputs[0];
  ASSERT_EQ(service.terms.size(), 3u);
  EXPECT_EQ(service.terms[1].kind, TermKind::kDiscrete);
  EXPECT_EQ(service.terms[1].parameters, (std::vector<double>{1, 0, 4, 1, 6, 1, 9, 0}));
  // No RANGE: the span of the terms.
  EXPECT_EQ(service.minimum, 0.0);
  EXPECT_EQ(service.maximum, 9.0);
  EXPECT_EQ(e.outputs[0].minimum, 0.0);
  EXPECT_EQ(e.outputs[0].maximum, 30.0);
  EXPECT_EQ(e.outputs[0].defuzzifier.kind, DefuzzifierKind::kCentroid);
  EXPECT_EQ(e.outputs[0].default_value, 0.0);
  // ACCU in the RULEBLOCK applies to the outputs its rules conclude on.
  EXPECT_EQ(e.outputs[0].aggregation, SNorm::kMaximum);
  ASSERT_EQ(e.rule_blocks.size(), 1u);
  const RuleBlock& b = e.rule_blocks[0];
  EXPECT_EQ(b.name, "No1");
  EXPECT_EQ(b.conjunction, TNorm::kMinimum);
  // Rule 1 uses OR, which the block leaves implicit: the dual of MIN.
  EXPECT_EQ(b.disjunction, SNorm::kMaximum);
  EXPECT_EQ(b.implication, TNorm::kMinimum);
  ASSERT_EQ(b.rules.size(), 3u);
  EXPECT_EQ(b.rules[0].antecedent.nodes[static_cast<std::size_t>(b.rules[0].antecedent.root)].kind,
            ExpressionNode::Kind::kOr);
  EXPECT_EQ(b.rules[2].weight, 0.5);
}

TEST(Fcl, JFuzzyLogicFunctionTermsInFllOrder) {
  std::string text = kJflTipper;
  const std::string poor = "TERM poor := (0, 1) (4, 0) ;";
  text.replace(text.find(poor), poor.size(),
               "TERM poor := trian 0 2 4; TERM mid := trape 1 2 3 4; TERM g := gauss 5 1.5;\n"
               "\tTERM b := gbell 2 4 6; TERM s := sigm 3 5; TERM one := 0.5;");
  // OR is used by rule 1 but not declared: add it.
  const std::string act = "ACT : MIN;";
  text.replace(text.find(act), act.size(), "ACT : MIN; OR : MAX;");
  const Engine e = ReadFcl(text, "functions.fcl");
  const auto& t = e.inputs[0].terms;
  ASSERT_EQ(t.size(), 8u);
  EXPECT_EQ(t[0].kind, TermKind::kTriangle);
  EXPECT_EQ(t[1].kind, TermKind::kTrapezoid);
  EXPECT_EQ(t[2].kind, TermKind::kGaussian);
  EXPECT_EQ(t[2].parameters, (std::vector<double>{5, 1.5}));  // mean stdev
  EXPECT_EQ(t[3].kind, TermKind::kBell);
  EXPECT_EQ(t[3].parameters, (std::vector<double>{6, 2, 4}));  // gbell a b mean -> center width slope
  EXPECT_EQ(t[4].kind, TermKind::kSigmoid);
  EXPECT_EQ(t[4].parameters, (std::vector<double>{5, 3}));  // sigm gain center -> inflection slope
  EXPECT_EQ(t[5].kind, TermKind::kConstant);
  EXPECT_EQ(t[5].parameters, (std::vector<double>{0.5}));
}

TEST(Fcl, ReadsFuzzyliteDialect) {
  const auto path = testing::ExamplesDir() / "mamdani/AllTerms.fcl";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  const Engine e = ReadFcl(testing::ReadText(path), path.string());
  const auto& t = e.inputs[0].terms;
  ASSERT_EQ(t.size(), 20u);
  EXPECT_EQ(t[0].kind, TermKind::kSigmoid);
  EXPECT_EQ(t[0].parameters, (std::vector<double>{0.5, -20}));
  EXPECT_EQ(t[7].kind, TermKind::kDiscrete);  // (2.000, 0.000) (2.250, 1.000) ...
  EXPECT_EQ(t[7].parameters.size(), 10u);
  EXPECT_EQ(t[12].kind, TermKind::kBell);
  EXPECT_EQ(t[12].parameters, (std::vector<double>{4, 0.25, 3}));
  EXPECT_EQ(e.outputs[0].aggregation, SNorm::kMaximum);
  EXPECT_TRUE(std::isnan(e.outputs[0].default_value));  // DEFAULT := nan
  EXPECT_EQ(e.rule_blocks[0].rules.size(), 20u);
}

TEST(Fcl, DefaultNcLockAndEnabled) {
  std::string text = kJflTipper;
  const std::string def = "DEFAULT := 0;";
  text.replace(text.find(def), def.size(), "DEFAULT := 2.5 | NC; LOCK : RANGE; ENABLED : FALSE;");
  const Engine e = ReadFcl(text, "lock.fcl");
  EXPECT_EQ(e.outputs[0].default_value, 2.5);
  EXPECT_TRUE(e.outputs[0].lock_previous_value);
  EXPECT_TRUE(e.outputs[0].lock_value_in_range);
  EXPECT_FALSE(e.outputs[0].enabled);
  const std::string written = WriteFcl(e);
  EXPECT_NE(written.find("DEFAULT := 2.5 | NC;"), std::string::npos) << written;
  EXPECT_NE(written.find("LOCK : RANGE;"), std::string::npos) << written;
  EXPECT_NE(written.find("ENABLED : FALSE;"), std::string::npos) << written;
}

TEST(Fcl, WritesFuzzyliteDialect) {
  Engine e = ReadFcl(kJflTipper, "tipper.fcl");
  e.inputs[0].terms[0] = Term{"poor", TermKind::kTrapezoid, {0, 0, 2.5, 5}, 0.75};
  e.outputs[0].defuzzifier.resolution = 200;
  const std::string written = WriteFcl(e);
  EXPECT_NE(written.find("FUNCTION_BLOCK tipper"), std::string::npos);
  EXPECT_NE(written.find("TERM poor := Trapezoid 0 0 2.5 5 0.75;"), std::string::npos) << written;
  EXPECT_NE(written.find("TERM good := (1, 0) (4, 1) (6, 1) (9, 0);"), std::string::npos) << written;
  EXPECT_NE(written.find("RANGE := (0 .. 9);"), std::string::npos) << written;
  EXPECT_NE(written.find("METHOD : COG;"), std::string::npos) << written;
  EXPECT_NE(written.find("//flctune defuzzifier: Centroid 200"), std::string::npos) << written;
  EXPECT_NE(written.find("RULE 1 : if service is poor or food is rancid then tip is cheap;"), std::string::npos) << written;
  EXPECT_NE(written.find("RULE 3 : if service is excellent and food is delicious then tip is generous with 0.5;"),
            std::string::npos)
      << written;
  const Engine back = ReadFcl(written, "written.fcl");
  EXPECT_TRUE(testing::DiffEngines(e, back).empty()) << testing::Join(testing::DiffEngines(e, back));
}

TEST(Fcl, CommentsAndSeveralStatementsPerLine) {
  std::string text = kJflTipper;
  const std::string open = "FUZZIFY food";
  text.replace(text.find(open), open.size(), "/* block\ncomment */ FUZZIFY food // trailing\n# hash comment");
  const Engine e = ReadFcl(text, "comments.fcl");
  EXPECT_EQ(e.inputs[1].terms.size(), 2u);
}

TEST(Fcl, ErrorsNameTheLine) {
  std::string text = kJflTipper;
  const std::string rule = "RULE 2 : IF service IS good THEN tip IS average;";
  text.replace(text.find(rule), rule.size(), "RULE 2 : IF service IS good THEN food IS rancid;");
  try {
    ReadFcl(text, "e.fcl");
    ADD_FAILURE();
  } catch (const ParseError& ex) {
    EXPECT_EQ(ex.line(), 37);
    EXPECT_NE(std::string(ex.what()).find("expected an output variable, found input 'food'"), std::string::npos)
        << ex.what();
  }
}

// Inputs over each range and a margin beyond it (point lists extend their end degrees).
std::vector<std::vector<double>> Grid(const Engine& e, int n) {
  Stream stream(StreamKey{61131, Purpose::kGeneric, 7, 0, 0});
  std::vector<std::vector<double>> rows;
  for (int r = 0; r < n; ++r) {
    std::vector<double> row;
    for (const InputVariable& v : e.inputs) {
      const double margin = 0.2 * (v.maximum - v.minimum);
      row.push_back(stream.Uniform(v.minimum - margin, v.maximum + margin));
    }
    rows.push_back(row);
  }
  return rows;
}

TEST(FclIec, ExportReadsBackToTheSameEngine) {
  std::vector<std::pair<std::string, std::filesystem::path>> sources = {
      {"paper_handmade", std::filesystem::path(FLCTUNE_SOURCE_DIR) / "configs/controllers/paper_handmade.fll"}};
  for (const std::string& base : testing::ExampleBases(".fll")) {
    sources.push_back({base, testing::ExamplesDir() / (base + ".fll")});
  }
  int written = 0, refused = 0;
  for (const auto& [label, path] : sources) {
    SCOPED_TRACE(label);
    Engine e;
    try {
      e = ReadFll(testing::ReadText(path), path.string());
    } catch (const ParseError&) {
      continue;  // Function terms
    }
    std::string iec;
    try {
      iec = WriteFcl(e, FclDialect::kIec);
    } catch (const std::invalid_argument& ex) {
      EXPECT_NE(std::string(ex.what()).find("has no IEC 61131-7 form"), std::string::npos) << ex.what();
      ++refused;
      continue;
    }
    ++written;
    // The standard's vocabulary only: no FLL class name outside the //flctune comments.
    std::istringstream lines(iec);
    for (std::string line; std::getline(lines, line);) {
      if (line.find("//flctune") != std::string::npos) continue;
      std::string spaced = line;
      for (char& c : spaced) c = (c == ';' || c == ':' || c == '(' || c == ')' || c == ',') ? ' ' : c;
      std::istringstream words(spaced);
      for (std::string w; words >> w;) {
        for (const char* fll : {"Triangle", "Trapezoid", "Ramp", "Constant", "ENABLED", "LOCK", "nan"}) {
          EXPECT_NE(w, fll) << line;
        }
      }
    }
    const Engine back = ReadFcl(iec, label + ".fcl");
    const auto diff = testing::DiffEngines(e, back);
    EXPECT_TRUE(diff.empty()) << testing::Join(diff) << "\n" << iec;
    EXPECT_EQ(WriteFcl(back, FclDialect::kIec), iec) << "writing is not a fixed point";
    const auto inputs = Grid(e, 200);
    EXPECT_EQ(testing::MaxDifference(testing::EvaluateRows(back, inputs), testing::EvaluateRows(e, inputs)), 0.0);
    // Without our annotations (what another IEC tool sees) the point lists
    // evaluate like the original terms on the ranges (beyond them a point
    // list keeps its end degrees, where a Trapezoid 0 0 2 3 drops to 0).
    std::string plain;
    std::istringstream again(iec);
    for (std::string line; std::getline(again, line);) {
      if (line.find("//flctune term:") == std::string::npos) plain += line + "\n";
    }
    const Engine points = ReadFcl(plain, label + ".plain.fcl");
    std::vector<std::vector<double>> inside = inputs;
    for (auto& row : inside) {
      for (std::size_t i = 0; i < row.size(); ++i) row[i] = std::clamp(row[i], e.inputs[i].minimum, e.inputs[i].maximum);
    }
    EXPECT_LE(testing::MaxDifference(testing::EvaluateRows(points, inside), testing::EvaluateRows(e, inside)), 1e-9);
  }
  EXPECT_GE(written, 5);
  EXPECT_GE(refused, 1);
  std::printf("  IEC export: %d engines written and read back, %d refused\n", written, refused);
}

// The standard's own style (IEC 61131-7 section 5): (* *) comments, point
// lists, singletons with COGS, ACCU, DEFAULT, upper-case keywords.
const char* kIecExample = R"((* IEC 61131-7 style: a two-input speed controller *)
FUNCTION_BLOCK speed_control

VAR_INPUT
    distance : REAL; (* m *)
    heading : REAL;  (* rad *)
END_VAR

VAR_OUTPUT
    speed : REAL;    (* m/s *)
END_VAR

FUZZIFY distance
    TERM near := (0.5, 1) (1.5, 0);
    TERM medium := (0.5, 0) (1.5, 1) (2.5, 0);
    TERM far := (1.5, 0) (2.5, 1);
END_FUZZIFY

FUZZIFY heading
    TERM aligned := (-0.5, 0) (0, 1) (0.5, 0);
    TERM off := (-1, 1) (-0.5, 0) (0.5, 0) (1, 1);
END_FUZZIFY

DEFUZZIFY speed
    TERM stop := 0;
    TERM slow := 0.2;
    TERM fast := 0.6;
    ACCU : MAX;
    METHOD : COGS;
    DEFAULT := 0;
END_DEFUZZIFY

RULEBLOCK No1
    AND : MIN;
    ACT : MIN;
    RULE 1 : IF distance IS near THEN speed IS stop;
    RULE 2 : IF distance IS medium AND heading IS aligned THEN speed IS slow;
    RULE 3 : IF distance IS far AND heading IS aligned THEN speed IS fast;
    RULE 4 : IF heading IS off THEN speed IS slow;
END_RULEBLOCK

END_FUNCTION_BLOCK
)";

// The same controller in FLL, with the kinds the point lists stand for.
const char* kIecExampleFll = R"(Engine: speed_control
InputVariable: distance
  range: 0 3
  term: near Ramp 1.5 0.5
  term: medium Triangle 0.5 1.5 2.5
  term: far Ramp 1.5 2.5
InputVariable: heading
  range: -1 1
  term: aligned Triangle -0.5 0 0.5
  term: off Discrete -1 1 -0.5 0 0.5 0 1 1
OutputVariable: speed
  range: 0 1
  aggregation: Maximum
  defuzzifier: WeightedAverage
  default: 0
  term: stop Constant 0
  term: slow Constant 0.2
  term: fast Constant 0.6
RuleBlock: No1
  conjunction: Minimum
  implication: Minimum
  rule: if distance is near then speed is stop
  rule: if distance is medium and heading is aligned then speed is slow
  rule: if distance is far and heading is aligned then speed is fast
  rule: if heading is off then speed is slow
)";

TEST(FclIec, HandWrittenStandardExampleReadsCorrectly) {
  const Engine e = ReadFcl(kIecExample, "speed_control.fcl");
  ASSERT_EQ(e.inputs.size(), 2u);
  ASSERT_EQ(e.outputs.size(), 1u);
  EXPECT_EQ(e.inputs[0].terms[0].kind, TermKind::kDiscrete);
  EXPECT_EQ(e.outputs[0].terms[2].kind, TermKind::kConstant);
  EXPECT_EQ(e.outputs[0].defuzzifier.kind, DefuzzifierKind::kWeightedAverage);
  EXPECT_EQ(e.outputs[0].default_value, 0.0);
  ASSERT_EQ(e.rule_blocks.size(), 1u);
  EXPECT_EQ(e.rule_blocks[0].rules.size(), 4u);
  const Engine reference = ReadFll(kIecExampleFll, "speed_control.fll");
  // Over the ranges and beyond them (the standard extends the end degrees).
  std::vector<std::vector<double>> inputs;
  for (double d = -0.5; d <= 3.5; d += 0.05) {
    for (double h = -1.5; h <= 1.5; h += 0.05) inputs.push_back({d, h});
  }
  const auto ours = testing::EvaluateRows(e, inputs);
  EXPECT_LE(testing::MaxDifference(ours, testing::EvaluateRows(reference, inputs)), 1e-12);
  // By hand: distance 1.0 is near 0.5 and medium 0.5; heading 0 is aligned 1, off 0:
  // (0.5 * 0 + 0.5 * 0.2) / (0.5 + 0.5) = 0.1.
  EXPECT_NEAR(testing::EvaluateRows(e, {{1.0, 0.0}})[0][0], 0.1, 1e-15);
  // DEFAULT := NC is the standard's "keep the previous value".
  std::string nc = kIecExample;
  nc.replace(nc.find("DEFAULT := 0;"), 13, "DEFAULT := NC;");
  EXPECT_TRUE(ReadFcl(nc, "nc.fcl").outputs[0].lock_previous_value);
}

}  // namespace
}  // namespace flctune::core
