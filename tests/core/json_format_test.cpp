// The JSON rule-set schema (docs/ruleset-json.md): keys, defaults, the
// NaN/inf strings, exact doubles, rule forms, located errors.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>

#include "core/format_testing.hpp"
#include "flctune/base/error.hpp"
#include "flctune/core/json_format.hpp"

namespace flctune::core {
namespace {

const char* kMinimal = R"({
  "inputs": [{"name": "x", "range": [0, 1],
              "terms": [{"name": "lo", "type": "Ramp", "parameters": [1, 0]},
                        {"name": "hi", "type": "Ramp", "parameters": [0, 1]}]}],
  "outputs": [{"name": "y", "range": [0, 1],
               "defuzzifier": {"type": "WeightedAverage"},
               "terms": [{"name": "a", "type": "Constant", "parameters": [0.25]},
                         {"name": "b", "type": "Constant", "parameters": [0.75]}]}],
  "rule_blocks": [{"rules": ["if x is lo then y is a", "if x is hi then y is b"]}]
}
)";

TEST(Json, DefaultsOfTheSchema) {
  const Engine e = ReadJson(kMinimal, "minimal.json");
  EXPECT_EQ(e.name, "");
  EXPECT_TRUE(e.inputs[0].enabled);
  EXPECT_FALSE(e.inputs[0].lock_value_in_range);
  const OutputVariable& y = e.outputs[0];
  EXPECT_FALSE(y.aggregation.has_value());
  EXPECT_EQ(y.defuzzifier.kind, DefuzzifierKind::kWeightedAverage);
  EXPECT_EQ(y.defuzzifier.type, WeightedType::kAutomatic);
  EXPECT_TRUE(std::isnan(y.default_value));
  EXPECT_FALSE(y.lock_previous_value);
  EXPECT_EQ(y.terms[0].height, 1.0);
  const RuleBlock& b = e.rule_blocks[0];
  EXPECT_EQ(b.name, "");
  EXPECT_TRUE(b.enabled);
  EXPECT_FALSE(b.conjunction.has_value());
  EXPECT_FALSE(b.disjunction.has_value());
  EXPECT_FALSE(b.implication.has_value());
  EXPECT_EQ(b.activation.kind, ActivationKind::kGeneral);
  ASSERT_EQ(b.rules.size(), 2u);
  EXPECT_TRUE(b.rules[1].enabled);
  // And it evaluates: x = 0.25 -> 0.75*0.25 + 0.25*0.75 over 1.
  EXPECT_DOUBLE_EQ(Evaluate(e, {0.25})[0], (0.75 * 0.25 + 0.25 * 0.75) / 1.0);
}

TEST(Json, WriterOutputIsValidJsonWithTheDocumentedKeys) {
  const Engine e = ReadJson(kMinimal, "minimal.json");
  const nlohmann::json j = nlohmann::json::parse(WriteJson(e));
  EXPECT_EQ(j.at("format"), "flctune-ruleset");
  EXPECT_EQ(j.at("version"), 1);
  EXPECT_EQ(j.at("inputs").at(0).at("range"), nlohmann::json::array({0, 1}));
  EXPECT_EQ(j.at("outputs").at(0).at("default"), "nan");
  EXPECT_EQ(j.at("outputs").at(0).at("aggregation"), nullptr);
  EXPECT_EQ(j.at("outputs").at(0).at("defuzzifier").at("weighted_type"), "Automatic");
  EXPECT_EQ(j.at("rule_blocks").at(0).at("rules").at(1), "if x is hi then y is b");
  EXPECT_EQ(j.at("rule_blocks").at(0).at("activation").at("type"), "General");
}

TEST(Json, NanAndInfinityAreStrings) {
  std::string text = kMinimal;
  const std::string ramp = R"({"name": "hi", "type": "Ramp", "parameters": [0, 1]})";
  text.replace(text.find(ramp), ramp.size(), R"({"name": "hi", "type": "Binary", "parameters": [0.5, "inf"]})");
  const std::string range = R"("name": "y", "range": [0, 1],)";
  text.replace(text.find(range), range.size(), R"("name": "y", "range": [0, 1], "default": "-inf",)");
  const Engine e = ReadJson(text, "inf.json");
  EXPECT_EQ(e.inputs[0].terms[1].parameters[1], std::numeric_limits<double>::infinity());
  EXPECT_EQ(e.outputs[0].default_value, -std::numeric_limits<double>::infinity());
  const std::string written = WriteJson(e);
  EXPECT_NE(written.find(R"("parameters": [0.5, "inf"])"), std::string::npos) << written;
  EXPECT_NE(written.find(R"("default": "-inf")"), std::string::npos) << written;
  // Other strings are not numbers.
  std::string bad = kMinimal;
  const std::string p = R"("parameters": [1, 0])";
  bad.replace(bad.find(p), p.size(), R"("parameters": ["Infinity", 0])");
  try {
    ReadJson(bad, "bad.json");
    ADD_FAILURE();
  } catch (const ParseError& ex) {
    EXPECT_EQ(ex.line(), 3);
    EXPECT_NE(std::string(ex.what()).find("the string 'Infinity'"), std::string::npos) << ex.what();
  }
}

TEST(Json, DoublesRoundTripBitForBit) {
  Engine e = ReadJson(kMinimal, "minimal.json");
  const std::vector<double> awkward = {0.1 + 0.2, 1.0 / 3.0, 5e-324, 1.7976931348623157e308, -0.0, 123456789.123456789};
  e.outputs[0].terms[0].parameters = {awkward[0]};
  e.inputs[0].terms[0].parameters = {awkward[1], awkward[2]};
  e.inputs[0].terms[1].parameters = {awkward[3], awkward[5]};
  e.outputs[0].terms[1].parameters = {awkward[4]};
  const Engine back = ReadJson(WriteJson(e), "exact.json");
  EXPECT_EQ(back.outputs[0].terms[0].parameters[0], awkward[0]);
  EXPECT_EQ(back.inputs[0].terms[0].parameters[0], awkward[1]);
  EXPECT_EQ(back.inputs[0].terms[0].parameters[1], awkward[2]);
  EXPECT_EQ(back.inputs[0].terms[1].parameters[0], awkward[3]);
  EXPECT_EQ(back.inputs[0].terms[1].parameters[1], awkward[5]);
  EXPECT_TRUE(std::signbit(back.outputs[0].terms[1].parameters[0]));
}

TEST(Json, RulesAsTextOrObjects) {
  std::string text = kMinimal;
  const std::string rules = R"(["if x is lo then y is a", "if x is hi then y is b"])";
  text.replace(text.find(rules), rules.size(),
               R"(["if x is very lo then y is a with 0.5", {"rule": "if x is hi then y is b", "enabled": false}])");
  const Engine e = ReadJson(text, "rules.json");
  const auto& r = e.rule_blocks[0].rules;
  EXPECT_EQ(r[0].weight, 0.5);
  EXPECT_EQ(r[0].antecedent.nodes[static_cast<std::size_t>(r[0].antecedent.root)].proposition.hedges,
            (std::vector<Hedge>{Hedge::kVery}));
  EXPECT_FALSE(r[1].enabled);
  const std::string written = WriteJson(e);
  EXPECT_NE(written.find(R"({"rule": "if x is hi then y is b", "enabled": false})"), std::string::npos) << written;
}

TEST(Json, ActivationAndDefuzzifierObjects) {
  std::string text = kMinimal;
  const std::string block = R"({"rules": [)";
  text.replace(text.find(block), block.size(),
               R"({"name": "b", "activation": {"type": "Threshold", "comparison": ">", "threshold": 0.25}, "rules": [)");
  const Engine e = ReadJson(text, "act.json");
  EXPECT_EQ(e.rule_blocks[0].activation.kind, ActivationKind::kThreshold);
  EXPECT_EQ(e.rule_blocks[0].activation.comparison, Comparison::kGreater);
  EXPECT_EQ(e.rule_blocks[0].activation.threshold, 0.25);
  EXPECT_TRUE(testing::DiffEngines(e, ReadJson(WriteJson(e), "again.json")).empty());
  // A resolution on a weighted defuzzifier is a mistake, not ignored.
  std::string bad = kMinimal;
  const std::string d = R"({"type": "WeightedAverage"})";
  bad.replace(bad.find(d), d.size(), R"({"type": "WeightedAverage", "resolution": 200})");
  try {
    ReadJson(bad, "bad.json");
    ADD_FAILURE();
  } catch (const ParseError& ex) {
    EXPECT_EQ(ex.line(), 6);
    EXPECT_NE(std::string(ex.what()).find("takes no resolution"), std::string::npos) << ex.what();
  }
}

TEST(Json, ErrorsCarryTheLineOfTheValue) {
  std::string text = kMinimal;
  const std::string hi = R"({"name": "b", "type": "Constant", "parameters": [0.75]})";
  text.replace(text.find(hi), hi.size(), R"({"name": "b", "type": "Constant", "parameters": [0.75, 1]})");
  try {
    ReadJson(text, "arity.json");
    ADD_FAILURE();
  } catch (const ParseError& ex) {
    EXPECT_EQ(ex.line(), 8);
    EXPECT_NE(std::string(ex.what()).find("Constant takes 1 parameter, found 2"), std::string::npos) << ex.what();
    EXPECT_NE(std::string(ex.what()).find("/outputs/0/terms/1/parameters"), std::string::npos) << ex.what();
  }
  // Syntax error: nlohmann's byte position becomes a line.
  std::string broken = kMinimal;
  broken.replace(broken.find("\"outputs\""), 9, "outputs");
  try {
    ReadJson(broken, "syntax.json");
    ADD_FAILURE();
  } catch (const ParseError& ex) {
    EXPECT_EQ(ex.line(), 5);
    EXPECT_NE(std::string(ex.what()).find("malformed JSON"), std::string::npos) << ex.what();
  }
}

TEST(Json, WrongFormatOrVersionIsRefused) {
  for (const char* head : {R"({"format": "fuzzylite", )", R"({"version": 2, )"}) {
    std::string text = kMinimal;
    text.replace(0, 1, head);
    EXPECT_THROW(ReadJson(text, "v.json"), ParseError) << head;
  }
}

// The example in the schema document is a valid rule set.
TEST(Json, TheDocumentedExampleReads) {
  const std::string doc = testing::ReadText(std::filesystem::path(FLCTUNE_SOURCE_DIR) / "docs/ruleset-json.md");
  const std::size_t begin = doc.find("```json\n");
  ASSERT_NE(begin, std::string::npos);
  const std::size_t end = doc.find("```", begin + 8);
  const Engine e = ReadJson(doc.substr(begin + 8, end - begin - 8), "docs/ruleset-json.md");
  EXPECT_EQ(e.name, "tipper");
  EXPECT_EQ(e.outputs[0].defuzzifier.resolution, 200);
  EXPECT_EQ(e.outputs[0].terms[2].height, 0.9);
  EXPECT_FALSE(e.rule_blocks[0].rules[2].enabled);
}

}  // namespace
}  // namespace flctune::core
