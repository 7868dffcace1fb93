// MATLAB .fis reading and writing: MATLAB's own layout, parameter orders,
// hedge codes, rule blocks, fuzzylite's extensions and our annotations.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "core/format_testing.hpp"
#include "flctune/base/error.hpp"
#include "flctune/core/fis.hpp"
#include "flctune/core/fll.hpp"

namespace flctune::core {
namespace {

// As MATLAB's writefis lays out its tipper example (spacing, integer codes,
// '%' comment); parameters in MATLAB order.
const char* kMatlabTipper = R"(% MATLAB-style file
[System]
Name='tipper'
Type='mamdani'
Version=2.0
NumInputs=2
NumOutputs=1
NumRules=3
AndMethod='min'
OrMethod='max'
ImpMethod='min'
AggMethod='max'
DefuzzMethod='centroid'

[Input1]
Name='service'
Range=[0 10]
NumMFs=3
MF1='poor':'gaussmf',[1.5 0]
MF2='good':'gaussmf',[1.5 5]
MF3='excellent':'gaussmf',[1.5 10]

[Input2]
Name='food'
Range=[0 10]
NumMFs=2
MF1='rancid':'trapmf',[0 0 1 3]
MF2='delicious':'trapmf',[7 9 10 10]

[Output1]
Name='tip'
Range=[0 30]
NumMFs=3
MF1='cheap':'trimf',[0 5 10]
MF2='average':'trimf',[10 15 20]
MF3='generous':'trimf',[20 25 30]

[Rules]
1 1, 1 (1) : 2
2 0, 2 (1) : 1
3 2, 3 (0.5) : 2
)";

TEST(Fis, ReadsMatlabTipper) {
  const Engine e = ReadFis(kMatlabTipper, "tipper.fis");
  EXPECT_EQ(e.name, "tipper");
  ASSERT_EQ(e.inputs.size(), 2u);
  const InputVariable& service = e.inputs[0];
  EXPECT_EQ(service.name, "service");
  EXPECT_EQ(service.minimum, 0.0);
  EXPECT_EQ(service.maximum, 10.0);
  ASSERT_EQ(service.terms.size(), 3u);
  // gaussmf [sigma mean] becomes Gaussian mean sigma.
  EXPECT_EQ(service.terms[1].kind, TermKind::kGaussian);
  EXPECT_EQ(service.terms[1].parameters, (std::vector<double>{5, 1.5}));
  EXPECT_EQ(e.inputs[1].terms[1].parameters, (std::vector<double>{7, 9, 10, 10}));
  const OutputVariable& tip = e.outputs[0];
  EXPECT_EQ(tip.aggregation, SNorm::kMaximum);
  EXPECT_EQ(tip.defuzzifier.kind, DefuzzifierKind::kCentroid);
  EXPECT_EQ(tip.defuzzifier.resolution, 100);
  ASSERT_EQ(e.rule_blocks.size(), 1u);
  const RuleBlock& b = e.rule_blocks[0];
  EXPECT_EQ(b.conjunction, TNorm::kMinimum);
  EXPECT_EQ(b.disjunction, SNorm::kMaximum);
  EXPECT_EQ(b.implication, TNorm::kMinimum);
  EXPECT_EQ(b.activation.kind, ActivationKind::kGeneral);
  ASSERT_EQ(b.rules.size(), 3u);
  // "1 1, 1 (1) : 2" = if service is poor or food is rancid then tip is cheap.
  const Antecedent& a0 = b.rules[0].antecedent;
  ASSERT_EQ(a0.nodes[static_cast<std::size_t>(a0.root)].kind, ExpressionNode::Kind::kOr);
  // "2 0, ..." uses only service: a single proposition.
  const Antecedent& a1 = b.rules[1].antecedent;
  ASSERT_EQ(a1.nodes[static_cast<std::size_t>(a1.root)].kind, ExpressionNode::Kind::kProposition);
  EXPECT_EQ(a1.nodes[static_cast<std::size_t>(a1.root)].proposition.term, 1);
  EXPECT_EQ(b.rules[2].weight, 0.5);
  EXPECT_EQ(b.rules[2].consequent[0].term, 2);
}

TEST(Fis, MapsEveryMatlabParameterOrder) {
  const std::string text = R"([System]
Name='orders'
NumInputs=1
NumOutputs=1
NumRules=1
AndMethod='min'
OrMethod='max'
ImpMethod='min'
AggMethod='max'
DefuzzMethod='centroid'
[Input1]
Name='x'
Range=[0 10]
MF1='bell':'gbellmf',[2 4 6]
MF2='sig':'sigmf',[3 5]
MF3='dsig':'dsigmf',[1 2 3 4]
MF4='psig':'psigmf',[5 6 -7 8]
MF5='g2':'gauss2mf',[0.5 1 0.7 2]
MF6='tri_h':'trimf',[0 1 2 0.5]
MF7='pts':'discretemf',[0 0 1 1 2 0]
[Output1]
Name='y'
Range=[0 1]
MF1='a':'trimf',[0 0.5 1]
[Rules]
1, 1 (1) : 1
)";
  const Engine e = ReadFis(text, "orders.fis");
  const auto& t = e.inputs[0].terms;
  EXPECT_EQ(t[0].kind, TermKind::kBell);
  EXPECT_EQ(t[0].parameters, (std::vector<double>{6, 2, 4}));  // center width slope
  EXPECT_EQ(t[1].kind, TermKind::kSigmoid);
  EXPECT_EQ(t[1].parameters, (std::vector<double>{5, 3}));  // inflection slope
  EXPECT_EQ(t[2].kind, TermKind::kSigmoidDifference);
  EXPECT_EQ(t[2].parameters, (std::vector<double>{2, 1, 3, 4}));  // left rising falling right
  EXPECT_EQ(t[3].kind, TermKind::kSigmoidProduct);
  EXPECT_EQ(t[3].parameters, (std::vector<double>{6, 5, -7, 8}));
  EXPECT_EQ(t[4].kind, TermKind::kGaussianProduct);
  EXPECT_EQ(t[4].parameters, (std::vector<double>{1, 0.5, 2, 0.7}));  // meanA sigmaA meanB sigmaB
  EXPECT_EQ(t[5].parameters, (std::vector<double>{0, 1, 2}));
  EXPECT_EQ(t[5].height, 0.5);  // fuzzylite's trailing height
  EXPECT_EQ(t[6].kind, TermKind::kDiscrete);
  EXPECT_EQ(t[6].parameters, (std::vector<double>{0, 0, 1, 1, 2, 0}));
  // MATLAB has no discretemf: the writer refuses it, naming the term.
  try {
    WriteFis(e);
    ADD_FAILURE() << "wrote a discretemf";
  } catch (const std::invalid_argument& ex) {
    EXPECT_NE(std::string(ex.what()).find("input 1 term 'pts': Discrete has no MATLAB/Octave membership function"),
              std::string::npos)
        << ex.what();
  }
  // Written back in MATLAB order, the height in the trailer (MATLAB has none).
  Engine matlab = e;
  matlab.inputs[0].terms.pop_back();
  const std::string written = WriteFis(matlab);
  EXPECT_NE(written.find("MF1='bell':'gbellmf',[2 4 6]"), std::string::npos) << written;
  EXPECT_NE(written.find("MF3='dsig':'dsigmf',[1 2 3 4]"), std::string::npos) << written;
  EXPECT_NE(written.find("MF5='g2':'gauss2mf',[0.5 1 0.7 2]"), std::string::npos) << written;
  EXPECT_NE(written.find("MF6='tri_h':'trimf',[0 1 2]\n"), std::string::npos) << written;
  EXPECT_NE(written.find("\n%flctune input 1 term 6: Triangle 0 1 2 0.5\n"), std::string::npos) << written;
  EXPECT_TRUE(testing::DiffEngines(matlab, ReadFis(written, "orders2.fis")).empty());
}

// What MATLAB and Octave read: their MF names only (ramps as trapmf with the
// flat part outside the range), Octave's key order, every extension in one
// comment block at the end.
TEST(Fis, PaperControllerExportHasOnlyMatlabNamesAndRoundTrips) {
  const auto path = std::filesystem::path(FLCTUNE_SOURCE_DIR) / "configs/controllers/paper_handmade.fll";
  const Engine e = ReadFll(testing::ReadText(path), path.string());
  const std::string fis = WriteFis(e);
  for (const char* fuzzylite_only : {"rampmf", "#flctune", "# RuleBlock", "Default=", "LockPrevious=", "LockRange=",
                                     "Enabled=", "'hybrid'", "'tsukamoto'"}) {
    EXPECT_EQ(fis.find(fuzzylite_only), std::string::npos) << fuzzylite_only << "\n" << fis;
  }
  EXPECT_NE(fis.find("Type='sugeno'"), std::string::npos);
  EXPECT_NE(fis.find("DefuzzMethod='wtaver'"), std::string::npos);
  // goal_distance [0, 10]: Zero = Ramp 0.3 0 (falling), Far = Ramp 1 2 (rising).
  EXPECT_NE(fis.find("MF1='Zero':'trapmf',[-20 -10 0 0.3]"), std::string::npos) << fis;
  EXPECT_NE(fis.find("MF3='Far':'trapmf',[1 2 20 30]"), std::string::npos) << fis;
  // Every line after the first %flctune line is one (the trailer block).
  const std::size_t trailer = fis.find("\n%flctune ");
  ASSERT_NE(trailer, std::string::npos);
  std::istringstream tail(fis.substr(trailer + 1));
  for (std::string line; std::getline(tail, line);) EXPECT_EQ(line.rfind("%flctune ", 0), 0u) << line;
  // Octave's readfis wants Name, Range, NumMFs, then the MF lines.
  const std::size_t input = fis.find("[Input1]\n");
  EXPECT_EQ(fis.substr(input, 60).find("[Input1]\nName='goal_distance'\nRange=[0 10]\nNumMFs=3\nMF1="), 0u)
      << fis.substr(input, 80);
  const Engine back = ReadFis(fis, "paper.fis");
  EXPECT_TRUE(testing::DiffEngines(e, back, true).empty()) << testing::Join(testing::DiffEngines(e, back, true));
  EXPECT_EQ(back.rule_blocks.size(), e.rule_blocks.size());
  EXPECT_EQ(WriteFis(back), fis);
}

TEST(Fis, RefusesEnginesMatlabCannotHold) {
  for (const char* example : {"hybrid/tipper", "tsukamoto/tsukamoto", "mamdani/AllTerms"}) {
    const auto path = testing::ExamplesDir() / (std::string(example) + ".fll");
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
    EXPECT_THROW(WriteFis(ReadFll(testing::ReadText(path), path.string())), std::invalid_argument) << example;
  }
}

// Hedge codes as fuzzylite's FisImporter: .01 seldom, .05 somewhat, .2 very,
// .3 extremely, .4 very very, .99 any; negative = not.
TEST(Fis, HedgeCodes) {
  std::string text = kMatlabTipper;
  const std::string rules = "[Rules]\n1 1, 1 (1) : 2\n2 0, 2 (1) : 1\n3 2, 3 (0.5) : 2\n";
  text.replace(text.find(rules), rules.size(),
               "[Rules]\n2.2 -1.3, 1 (1) : 1\n1.05 0.99, -2.01 (1) : 1\n3.4 0, 3 (1) : 1\n");
  const Engine e = ReadFis(text, "hedges.fis");
  const auto& r = e.rule_blocks[0].rules;
  auto prop = [](const Rule& rule, int leaf) -> const Proposition& {
    int seen = 0;
    for (const auto& n : rule.antecedent.nodes) {
      if (n.kind == ExpressionNode::Kind::kProposition && seen++ == leaf) return n.proposition;
    }
    throw std::logic_error("no leaf");
  };
  EXPECT_EQ(prop(r[0], 0).hedges, (std::vector<Hedge>{Hedge::kVery}));
  EXPECT_EQ(prop(r[0], 0).term, 1);
  EXPECT_EQ(prop(r[0], 1).hedges, (std::vector<Hedge>{Hedge::kNot, Hedge::kExtremely}));
  EXPECT_EQ(prop(r[0], 1).term, 0);
  EXPECT_EQ(prop(r[1], 0).hedges, (std::vector<Hedge>{Hedge::kSomewhat}));
  EXPECT_EQ(prop(r[1], 1).hedges, (std::vector<Hedge>{Hedge::kAny}));
  EXPECT_EQ(prop(r[1], 1).term, -1);
  EXPECT_EQ(r[1].consequent[0].hedges, (std::vector<Hedge>{Hedge::kNot, Hedge::kSeldom}));
  EXPECT_EQ(r[1].consequent[0].term, 1);
  EXPECT_EQ(prop(r[2], 0).hedges, (std::vector<Hedge>{Hedge::kVery, Hedge::kVery}));
  // And back to the same codes.
  const std::string written = WriteFis(e);
  EXPECT_NE(written.find("2.2 -1.3, 1 (1) : 1"), std::string::npos) << written;
  EXPECT_NE(written.find("1.05 0.99, -2.01 (1) : 1"), std::string::npos) << written;
  EXPECT_NE(written.find("3.4 0, 3 (1) : 1"), std::string::npos) << written;
}

TEST(Fis, RuleBlockCommentsSplitBlocksAndConstantOutputsGetWeightedAverage) {
  const auto path = testing::ExamplesDir() / "hybrid/ObstacleAvoidance.fis";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  const Engine e = ReadFis(testing::ReadText(path), path.string());
  ASSERT_EQ(e.rule_blocks.size(), 2u);
  EXPECT_EQ(e.rule_blocks[0].name, "mamdani");
  EXPECT_EQ(e.rule_blocks[1].name, "takagiSugeno");
  EXPECT_EQ(e.rule_blocks[0].rules.size(), 2u);
  EXPECT_EQ(e.rule_blocks[1].rules.size(), 2u);
  EXPECT_EQ(e.outputs[0].defuzzifier.kind, DefuzzifierKind::kCentroid);
  // DefuzzMethod='centroid', but tsSteer has only Constant terms.
  EXPECT_EQ(e.outputs[1].defuzzifier.kind, DefuzzifierKind::kWeightedAverage);
  EXPECT_EQ(e.outputs[1].defuzzifier.type, WeightedType::kAutomatic);
}

TEST(Fis, FuzzyliteOutputKeys) {
  std::string text = kMatlabTipper;
  const std::string name = "Name='tip'\n";
  text.replace(text.find(name), name.size(), "Name='tip'\nDefault=7.5\nLockPrevious=1\nLockRange=1\nEnabled=0\n");
  const Engine e = ReadFis(text, "keys.fis");
  EXPECT_EQ(e.outputs[0].default_value, 7.5);
  EXPECT_TRUE(e.outputs[0].lock_previous_value);
  EXPECT_TRUE(e.outputs[0].lock_value_in_range);
  EXPECT_FALSE(e.outputs[0].enabled);
  // Written in the trailer, where MATLAB's and Octave's readers skip them.
  const std::string written = WriteFis(e);
  for (const char* key : {"%flctune output 1 default: 7.5\n", "%flctune output 1 lock-previous: true\n",
                          "%flctune output 1 lock-range: true\n", "%flctune output 1 enabled: false\n"}) {
    EXPECT_NE(written.find(key), std::string::npos) << key << written;
  }
  EXPECT_EQ(written.find("Default="), std::string::npos) << written;
  EXPECT_TRUE(testing::DiffEngines(e, ReadFis(written, "keys2.fis")).empty());
}

TEST(Fis, AnnotationsCarryWhatFisCannot) {
  Engine e = ReadFis(kMatlabTipper, "tipper.fis");
  e.outputs[0].defuzzifier.resolution = 500;
  e.rule_blocks[0].activation = Activation{ActivationKind::kFirst, 2, 0.1, Comparison::kGreaterOrEqual};
  e.rule_blocks[0].rules[1].enabled = false;
  e.inputs[0].lock_value_in_range = true;
  e.description = "annotated";
  const std::string written = WriteFis(e);
  EXPECT_NE(written.find("%flctune output 1 defuzzifier: Centroid 500"), std::string::npos) << written;
  EXPECT_NE(written.find("%flctune block 1 activation: First 2 0.1"), std::string::npos) << written;
  EXPECT_NE(written.find("%flctune rule 2 enabled: false"), std::string::npos) << written;
  EXPECT_NE(written.find("%flctune input 1 lock-range: true"), std::string::npos) << written;
  EXPECT_NE(written.find("%flctune engine description: annotated"), std::string::npos) << written;
  const Engine back = ReadFis(written, "annotated.fis");
  EXPECT_TRUE(testing::DiffEngines(e, back).empty()) << testing::Join(testing::DiffEngines(e, back));
  // Without annotations the file is plain FIS (what fuzzylite and MATLAB read).
  const Engine plain = ReadFis(kMatlabTipper, "tipper.fis");
  EXPECT_EQ(WriteFis(plain).find("\n%flctune "), std::string::npos) << WriteFis(plain);
  // The inline annotations of older flctune files still read.
  std::string old_style = kMatlabTipper;
  const std::string range = "Range=[0 10]\n";
  old_style.replace(old_style.find(range), range.size(), range + "#flctune lock-range: true\n");
  EXPECT_TRUE(ReadFis(old_style, "old.fis").inputs[0].lock_value_in_range);
}

TEST(Fis, RefusesRulesFisCannotExpress) {
  Engine e = ReadFis(kMatlabTipper, "tipper.fis");
  // (service is poor or food is rancid) and service is good: mixed connectors.
  Rule& r = e.rule_blocks[0].rules[0];
  ExpressionNode extra;
  extra.kind = ExpressionNode::Kind::kProposition;
  extra.proposition.variable = {VariableRef::Role::kInput, 1};
  extra.proposition.term = 1;
  r.antecedent.nodes.push_back(extra);
  ExpressionNode join;
  join.kind = ExpressionNode::Kind::kAnd;
  join.left = r.antecedent.root;
  join.right = static_cast<int>(r.antecedent.nodes.size()) - 1;
  r.antecedent.nodes.push_back(join);
  r.antecedent.root = static_cast<int>(r.antecedent.nodes.size()) - 1;
  try {
    WriteFis(e);
    ADD_FAILURE() << "wrote a mixed rule";
  } catch (const std::invalid_argument& ex) {
    EXPECT_NE(std::string(ex.what()).find("rule 1"), std::string::npos) << ex.what();
    EXPECT_NE(std::string(ex.what()).find("cannot mix 'and' and 'or'"), std::string::npos) << ex.what();
  }
}

TEST(Fis, NumbersAreWrittenExactly) {
  Engine e = ReadFis(kMatlabTipper, "tipper.fis");
  e.inputs[0].terms[0].parameters = {0.1 + 0.2, 1.0 / 3.0};
  e.inputs[0].maximum = 1e-5 + 10;
  const Engine back = ReadFis(WriteFis(e), "exact.fis");
  EXPECT_EQ(back.inputs[0].terms[0].parameters[0], 0.1 + 0.2);
  EXPECT_EQ(back.inputs[0].terms[0].parameters[1], 1.0 / 3.0);
  EXPECT_EQ(back.inputs[0].maximum, 1e-5 + 10);
}

TEST(Fis, UnsupportedFunctionTermIsAClearError) {
  std::string text = kMatlabTipper;
  const std::string mf = "MF1='cheap':'trimf',[0 5 10]";
  text.replace(text.find(mf), mf.size(), "MF1='cheap':'function',[x*x]");
  try {
    ReadFis(text, "f.fis");
    ADD_FAILURE();
  } catch (const ParseError& ex) {
    EXPECT_EQ(ex.line(), 34);
    EXPECT_NE(std::string(ex.what()).find("'function'"), std::string::npos);
  }
}

}  // namespace
}  // namespace flctune::core
