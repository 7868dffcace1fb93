// The one rule grammar and number reader across FLL, FIS, FCL and JSON
// (issue 16): a term named like a hedge is refused by every format (before,
// FCL read it and exported an FLL that flctune itself rejected), keyword case
// and commas are the only syntax differences, and 1e-400 reads as 0 in every
// format.
#include <gtest/gtest.h>

#include <string>

#include "flctune/base/error.hpp"
#include "flctune/core/fcl.hpp"
#include "flctune/core/fll.hpp"
#include "flctune/core/formats.hpp"
#include "flctune/core/rule.hpp"

namespace flctune::core {
namespace {

// An FCL tipper whose `service` has a term named `very` (a hedge word).
const char* kHedgeNamedTermFcl = R"(FUNCTION_BLOCK tipper
VAR_INPUT
  service : REAL;
END_VAR
VAR_OUTPUT
  tip : REAL;
END_VAR
FUZZIFY service
  RANGE := (0 .. 10);
  TERM poor := Triangle 0 0 5;
  TERM very := Triangle 5 10 10;
END_FUZZIFY
DEFUZZIFY tip
  RANGE := (0 .. 30);
  TERM low := Triangle 0 5 10;
  TERM high := Triangle 20 25 30;
  METHOD : COG;
  ACCU : MAX;
  DEFAULT := 0;
END_DEFUZZIFY
RULEBLOCK rules
  AND : MIN;
  ACT : MIN;
  RULE 1 : IF service IS poor THEN tip IS low;
  RULE 2 : IF service IS very THEN tip IS high;
END_RULEBLOCK
END_FUNCTION_BLOCK
)";

std::string Replaced(std::string s, const std::string& from, const std::string& to) {
  s.replace(s.find(from), from.size(), to);
  return s;
}

// The same tipper with the term called `good`.
Engine GoodTipper() {
  return ReadFcl(Replaced(Replaced(kHedgeNamedTermFcl, "TERM very", "TERM good"), "IS very THEN", "IS good THEN"), "good.fcl");
}

std::string ErrorOf(const std::string& text, RuleSetFormat format) {
  try {
    ReadRuleSet(text, format, "in");
  } catch (const ParseError& e) {
    return e.what();
  }
  return "no error";
}

// FCL -> FLL -> FLL: either the FCL is refused (a term cannot be named like a
// hedge in any format) or every step reads and the FLL comes back to itself.
// Today: the FCL is refused at the rule that names the term, with the reason.
TEST(RuleGrammar, HedgeNamedTermFclToFllToFll) {
  Engine from_fcl;
  try {
    from_fcl = ReadFcl(kHedgeNamedTermFcl, "very.fcl");
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 25) << e.what();
    EXPECT_NE(std::string(e.what()).find("term 'very' of variable 'service' is named like a hedge"), std::string::npos)
        << e.what();
    return;
  }
  const std::string fll = WriteFll(from_fcl);
  const Engine back = ReadFll(fll, "very.fll");  // before issue 16: threw here
  EXPECT_EQ(WriteFll(back), fll);
}

// The same engine in the other formats is refused the same way, and an
// unused hedge-named term is refused by Validate.
TEST(RuleGrammar, HedgeNamedTermIsAnErrorInEveryFormat) {
  const std::string fll =
      "Engine: t\nInputVariable: service\n  range: 0 10\n  term: poor Triangle 0 0 5\n  term: very Triangle 5 10 10\n"
      "OutputVariable: tip\n  range: 0 30\n  default: 0\n  aggregation: Maximum\n  defuzzifier: Centroid 100\n"
      "  term: low Triangle 0 5 10\n  term: high Triangle 20 25 30\nRuleBlock: rules\n  conjunction: Minimum\n"
      "  activation: Minimum\n  rule: if service is very then tip is high\n";
  EXPECT_NE(ErrorOf(fll, RuleSetFormat::kFll).find("is named like a hedge"), std::string::npos) << ErrorOf(fll, RuleSetFormat::kFll);
  const std::string unused = Replaced(kHedgeNamedTermFcl, "  RULE 2 : IF service IS very THEN tip IS high;\n", "");
  EXPECT_NE(ErrorOf(unused, RuleSetFormat::kFcl).find("term 'very' is named like a hedge"), std::string::npos)
      << ErrorOf(unused, RuleSetFormat::kFcl);
  Engine e = GoodTipper();
  e.inputs[0].terms[1].name = "NOT";  // any case: FCL would read it as the hedge
  EXPECT_NE(ErrorOf(WriteRuleSet(e, RuleSetFormat::kJson), RuleSetFormat::kJson).find("named like a hedge"), std::string::npos);
}

// FCL's syntax (keywords and hedges in any case, commas between
// conclusions) and FLL's are one grammar: FCL -> FLL -> FLL gives the same
// rules and the same bytes.
TEST(RuleGrammar, FclToFllToFllKeepsRules) {
  const char* fcl = R"(FUNCTION_BLOCK t
VAR_INPUT
  a : REAL;
  b : REAL;
END_VAR
VAR_OUTPUT
  y : REAL;
  z : REAL;
END_VAR
FUZZIFY a
  RANGE := (0 .. 1);
  TERM low := Triangle 0 0 1;
  TERM high := Triangle 0 1 1;
END_FUZZIFY
FUZZIFY b
  RANGE := (0 .. 1);
  TERM low := Triangle 0 0 1;
  TERM high := Triangle 0 1 1;
END_FUZZIFY
DEFUZZIFY y
  RANGE := (0 .. 1);
  TERM small := Triangle 0 0 1;
  TERM big := Triangle 0 1 1;
  METHOD : COG;
  ACCU : MAX;
  DEFAULT := 0;
END_DEFUZZIFY
DEFUZZIFY z
  RANGE := (0 .. 1);
  TERM small := Triangle 0 0 1;
  TERM big := Triangle 0 1 1;
  METHOD : COG;
  ACCU : MAX;
  DEFAULT := 0;
END_DEFUZZIFY
RULEBLOCK rules
  AND : MIN;
  OR : MAX;
  ACT : MIN;
  RULE 1 : IF (a IS low OR b IS Very high) AND a IS NOT low THEN y IS big, z IS somewhat small WITH 0.5;
  RULE 2 : if a is any then y is small;
END_RULEBLOCK
END_FUNCTION_BLOCK
)";
  const Engine e = ReadFcl(fcl, "t.fcl");
  ASSERT_EQ(e.rule_blocks.at(0).rules.size(), 2u);
  EXPECT_EQ(FormatRule(e, e.rule_blocks[0].rules[0]),
            "if (a is low or b is very high) and a is not low then y is big and z is somewhat small with 0.5");
  const std::string fll = WriteFll(e);
  const Engine back = ReadFll(fll, "t.fll");
  EXPECT_EQ(WriteFll(back), fll);
  EXPECT_EQ(FormatRule(back, back.rule_blocks[0].rules[0]), FormatRule(e, e.rule_blocks[0].rules[0]));
  // FLL keeps fuzzylite's case-sensitive keywords.
  EXPECT_THROW(ParseRule(back, "IF a IS low THEN y IS big"), std::invalid_argument);
  EXPECT_NO_THROW(ParseRule(back, "IF a IS low THEN y IS big", RuleSyntax::Fcl()));
  // One nesting limit and one weight rule in every syntax.
  const std::string deep = "if " + std::string(101, '(') + "a is low" + std::string(101, ')') + " then y is big";
  for (const RuleSyntax& s : {RuleSyntax::Fll(), RuleSyntax::Fcl(), RuleSyntax::Json()}) {
    try {
      ParseRule(back, deep, s);
      ADD_FAILURE() << "nesting accepted";
    } catch (const std::invalid_argument& x) {
      EXPECT_NE(std::string(x.what()).find("nested deeper than 100"), std::string::npos) << x.what();
    }
    EXPECT_THROW(ParseRule(back, "if a is low then y is big with 2", s), std::invalid_argument);
  }
}

// 1e-400 underflows to 0 in every format (before: FLL read it and FCL
// refused it); 1e400 is refused in every format.
TEST(RuleGrammar, TinyNumberReadsAsZeroInEveryFormat) {
  Engine e = GoodTipper();
  e.inputs[0].terms[0].parameters = {0.0, 0.125, 5.0};
  for (RuleSetFormat f : {RuleSetFormat::kFll, RuleSetFormat::kFis, RuleSetFormat::kFcl, RuleSetFormat::kJson}) {
    std::string text = WriteRuleSet(e, f);
    const std::size_t at = text.find("0.125");
    ASSERT_NE(at, std::string::npos) << ToString(f);
    std::string tiny = text, huge = text;
    tiny.replace(at, 5, "1e-400");
    const Engine back = ReadRuleSet(tiny, f, "tiny");
    EXPECT_EQ(back.inputs[0].terms[0].parameters[1], 0.0) << ToString(f);
    huge.replace(at, 5, "1e400");
    EXPECT_THROW(ReadRuleSet(huge, f, "huge"), ParseError) << ToString(f);
  }
}

}  // namespace
}  // namespace flctune::core
