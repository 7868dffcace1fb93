// Rule text: parsing against an engine, precedence, hedges, errors, printing.
#include "flctune/core/rule.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

using namespace flctune::core;

namespace {

Engine TwoInOneOut() {
  Engine e;
  for (const char* name : {"a", "b", "c"}) {
    InputVariable v;
    v.name = name;
    v.terms.push_back({"low", TermKind::kRamp, {1, 0}, 1.0});
    v.terms.push_back({"high", TermKind::kRamp, {0, 1}, 1.0});
    e.inputs.push_back(v);
  }
  OutputVariable o;
  o.name = "y";
  o.terms.push_back({"small", TermKind::kConstant, {0}, 1.0});
  o.terms.push_back({"big", TermKind::kConstant, {1}, 1.0});
  e.outputs.push_back(o);
  OutputVariable z = o;
  z.name = "z";
  e.outputs.push_back(z);
  return e;
}

std::string Message(const Engine& e, const std::string& text) {
  try {
    ParseRule(e, text);
  } catch (const std::invalid_argument& ex) {
    return ex.what();
  }
  return "(no error)";
}

}  // namespace

TEST(Rule, ParsesASimpleRule) {
  const Engine e = TwoInOneOut();
  const Rule r = ParseRule(e, "if a is low then y is big");
  ASSERT_EQ(r.antecedent.nodes.size(), 1u);
  const Proposition& p = r.antecedent.nodes[r.antecedent.root].proposition;
  EXPECT_EQ(p.variable.role, VariableRef::Role::kInput);
  EXPECT_EQ(p.variable.index, 0);
  EXPECT_EQ(p.term, 0);
  ASSERT_EQ(r.consequent.size(), 1u);
  EXPECT_EQ(r.consequent[0].output, 0);
  EXPECT_EQ(r.consequent[0].term, 1);
  EXPECT_EQ(r.weight, 1.0);
}

TEST(Rule, AndBindsTighterThanOr) {
  const Engine e = TwoInOneOut();
  const Rule r = ParseRule(e, "if a is low or b is low and c is high then y is big");
  const ExpressionNode& root = r.antecedent.nodes[r.antecedent.root];
  ASSERT_EQ(root.kind, ExpressionNode::Kind::kOr);
  EXPECT_EQ(r.antecedent.nodes[root.left].kind, ExpressionNode::Kind::kProposition);
  EXPECT_EQ(r.antecedent.nodes[root.right].kind, ExpressionNode::Kind::kAnd);
}

TEST(Rule, ParenthesesOverridePrecedence) {
  const Engine e = TwoInOneOut();
  const Rule r = ParseRule(e, "if (a is low or b is low) and c is high then y is big");
  EXPECT_EQ(r.antecedent.nodes[r.antecedent.root].kind, ExpressionNode::Kind::kAnd);
  // Parentheses need no surrounding spaces.
  const Rule tight = ParseRule(e, "if (a is low or(b is low))and c is high then y is big");
  EXPECT_EQ(tight.antecedent.nodes[tight.antecedent.root].kind, ExpressionNode::Kind::kAnd);
}

TEST(Rule, HedgesAnyWeightAndSeveralConclusions) {
  const Engine e = TwoInOneOut();
  const Rule r = ParseRule(e, "if a is not very low and b is any then y is somewhat big and z is small with 0.25");
  const ExpressionNode& root = r.antecedent.nodes[r.antecedent.root];
  const Proposition& first = r.antecedent.nodes[root.left].proposition;
  ASSERT_EQ(first.hedges.size(), 2u);
  EXPECT_EQ(first.hedges[0], Hedge::kNot);
  EXPECT_EQ(first.hedges[1], Hedge::kVery);
  const Proposition& any = r.antecedent.nodes[root.right].proposition;
  ASSERT_EQ(any.hedges.size(), 1u);
  EXPECT_EQ(any.hedges[0], Hedge::kAny);
  EXPECT_EQ(any.term, -1);
  ASSERT_EQ(r.consequent.size(), 2u);
  EXPECT_EQ(r.consequent[0].hedges, std::vector<Hedge>{Hedge::kSomewhat});
  EXPECT_EQ(r.consequent[1].output, 1);
  EXPECT_EQ(r.weight, 0.25);
}

TEST(Rule, OutputsMayAppearInTheAntecedent) {
  const Engine e = TwoInOneOut();
  const Rule r = ParseRule(e, "if y is big then z is small");
  const Proposition& p = r.antecedent.nodes[r.antecedent.root].proposition;
  EXPECT_EQ(p.variable.role, VariableRef::Role::kOutput);
  EXPECT_EQ(p.variable.index, 0);
}

TEST(Rule, ErrorsNameTheOffendingToken) {
  const Engine e = TwoInOneOut();
  EXPECT_NE(Message(e, "if q is low then y is big").find("unknown variable 'q'"), std::string::npos);
  EXPECT_NE(Message(e, "if a is medium then y is big").find("unknown term 'medium' of variable 'a'"), std::string::npos);
  EXPECT_NE(Message(e, "if a is low then y is big").find("(no error)"), std::string::npos);
  EXPECT_NE(Message(e, "if a is low y is big").find("expected 'then', found 'y'"), std::string::npos);
  EXPECT_NE(Message(e, "a is low then y is big").find("expected 'if', found 'a'"), std::string::npos);
  EXPECT_NE(Message(e, "if a is low then a is low").find("found input 'a'"), std::string::npos);
  EXPECT_NE(Message(e, "if a is low then y is big with heavy").find("found 'heavy'"), std::string::npos);
  EXPECT_NE(Message(e, "if a is low then y is big with 0.5 extra").find("expected end of rule, found 'extra'"),
            std::string::npos);
  EXPECT_NE(Message(e, "if (a is low then y is big").find("expected ')'"), std::string::npos);
  EXPECT_NE(Message(e, "if a is low then").find("end of rule"), std::string::npos);
  EXPECT_NE(Message(e, "").find("expected 'if', found end of rule"), std::string::npos);
  EXPECT_NE(Message(e, "if a is low then y is any").find("'any'"), std::string::npos);
}

TEST(Rule, DeepNestingIsRejectedNotACrash) {
  const Engine e = TwoInOneOut();
  const std::string text = "if " + std::string(5000, '(') + "a is low" + std::string(5000, ')') + " then y is big";
  EXPECT_NE(Message(e, text).find("nested"), std::string::npos);
}

TEST(Rule, FormatRoundTrips) {
  const Engine e = TwoInOneOut();
  for (const std::string text : {
           "if a is low then y is big",
           "if a is low or b is low and c is high then y is big",
           "if (a is low or b is low) and c is high then y is big",
           "if a is low and (b is low and c is high) then y is big",
           "if a is not very low and b is any then y is somewhat big and z is small with 0.25",
           "if y is big then z is small with 0.1",
       }) {
    const Rule r = ParseRule(e, text);
    EXPECT_EQ(FormatRule(e, r), text);
    const Rule again = ParseRule(e, FormatRule(e, r));
    EXPECT_EQ(FormatRule(e, again), text);
  }
}
