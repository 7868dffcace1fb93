// The fuzzy engine as plain data, in fuzzylite's vocabulary.
//
// An Engine is a copyable value: input and output variables with their terms
// (membership functions), and rule blocks whose rules refer to variables and
// terms by index. Nothing here evaluates; see evaluate.hpp (the reference
// evaluator) and compiled.hpp (the flat evaluator for hot loops).
//
//   Engine
//   ├── inputs:      InputVariable  {name, [minimum, maximum], terms}
//   ├── outputs:     OutputVariable {name, [minimum, maximum], terms,
//   │                                aggregation, defuzzifier, default_value}
//   └── rule_blocks: RuleBlock {conjunction, disjunction, implication,
//                               activation, rules}
//        Rule: if <antecedent> then <output is [hedges] term>, ... [with w]
//
// Rule text grammar (fuzzylite's FLL, see rule.hpp for parsing/printing):
//   rule        := "if" antecedent "then" conclusion ("and" conclusion)* ["with" weight]
//   antecedent  := proposition | antecedent ("and" | "or") antecedent | "(" antecedent ")"
//   proposition := variable "is" hedge* term | variable "is" "any"
//   conclusion  := output "is" hedge* term
//   hedge       := "not" | "very" | "somewhat" | "extremely" | "seldom" | "any"
//   "and" binds tighter than "or" (as in fuzzylite's shunting-yard parser).
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace flctune::core {

// Membership-function families of fuzzylite 6 (all but Function).
// Parameter layout of Term::parameters, in FLL order:
//   kTriangle          a b c                (vertices; b is the peak)
//   kTrapezoid         a b c d
//   kRectangle         start end
//   kRamp              start end            (rising when start < end)
//   kGaussian          mean sigma
//   kGaussianProduct   meanA sigmaA meanB sigmaB
//   kBell              center width slope
//   kSigmoid           inflection slope
//   kSigmoidDifference left rising falling right
//   kSigmoidProduct    left rising falling right
//   kSShape            start end
//   kZShape            start end
//   kPiShape           bottomLeft topLeft topRight bottomRight
//   kCosine            center width
//   kSpike             center width
//   kConcave           inflection end
//   kBinary            start direction      (direction: +inf or -inf)
//   kDiscrete          x1 y1 x2 y2 ...      (pairs, x ascending)
//   kConstant          value                (TSK consequent)
//   kLinear            c1 ... cn k          (TSK consequent: one coefficient per
//                                            input variable, then a constant)
// `height` scales every membership value (fuzzylite's optional last number).
enum class TermKind : std::uint8_t {
  kTriangle, kTrapezoid, kRectangle, kRamp, kGaussian, kGaussianProduct, kBell,
  kSigmoid, kSigmoidDifference, kSigmoidProduct, kSShape, kZShape, kPiShape,
  kCosine, kSpike, kConcave, kBinary, kDiscrete, kConstant, kLinear,
};

struct Term {
  std::string name;
  TermKind kind = TermKind::kTriangle;
  std::vector<double> parameters;
  double height = 1.0;
};

// Conjunction, implication (fuzzylite's 7 T-norms).
enum class TNorm : std::uint8_t {
  kMinimum, kAlgebraicProduct, kBoundedDifference, kDrasticProduct,
  kEinsteinProduct, kHamacherProduct, kNilpotentMinimum,
};

// Disjunction, aggregation (fuzzylite's 9 S-norms).
enum class SNorm : std::uint8_t {
  kMaximum, kAlgebraicSum, kBoundedSum, kDrasticSum, kEinsteinSum,
  kHamacherSum, kNilpotentMaximum, kNormalizedSum, kUnboundedSum,
};

enum class Hedge : std::uint8_t { kNot, kVery, kSomewhat, kExtremely, kSeldom, kAny };

enum class DefuzzifierKind : std::uint8_t {
  kNone,               // no defuzzifier configured (invalid for an enabled output)
  kCentroid, kBisector, kMeanOfMaximum, kSmallestOfMaximum, kLargestOfMaximum,  // integral
  kWeightedAverage, kWeightedSum,  // weighted (Takagi-Sugeno, Tsukamoto)
};

// For the weighted defuzzifiers: how a term's value is obtained.
//   kAutomatic: from the term kind (Constant/Linear: TSK; monotonic: Tsukamoto).
enum class WeightedType : std::uint8_t { kAutomatic, kTakagiSugeno, kTsukamoto };

struct Defuzzifier {
  DefuzzifierKind kind = DefuzzifierKind::kNone;
  int resolution = 100;  // integral defuzzifiers: samples over [minimum, maximum]; > 0
  WeightedType type = WeightedType::kAutomatic;
};

// Which rules of a block fire (fuzzylite's Activation methods).
enum class ActivationKind : std::uint8_t {
  kGeneral,       // every rule with activation degree > 0
  kFirst,         // the first `count` rules (in order) with degree >= threshold
  kLast,          // the last `count` rules with degree >= threshold
  kThreshold,     // rules whose degree compares true against `threshold` with `comparison`
  kHighest,       // the `count` rules of highest degree
  kLowest,        // the `count` rules of lowest non-zero degree
  kProportional,  // every rule, degrees normalised to sum to one
};
enum class Comparison : std::uint8_t { kLess, kLessOrEqual, kEqual, kNotEqual, kGreaterOrEqual, kGreater };

struct Activation {
  ActivationKind kind = ActivationKind::kGeneral;
  int count = 1;                                  // kFirst, kLast, kHighest, kLowest
  double threshold = 0.0;                         // kFirst, kLast, kThreshold
  Comparison comparison = Comparison::kGreaterOrEqual;  // kThreshold
};

struct InputVariable {
  std::string name;
  std::string description;
  bool enabled = true;
  double minimum = 0.0;
  double maximum = 1.0;
  bool lock_value_in_range = false;  // clamp the input value to [minimum, maximum]
  std::vector<Term> terms;
};

struct OutputVariable {
  std::string name;
  std::string description;
  bool enabled = true;
  double minimum = 0.0;
  double maximum = 1.0;
  bool lock_value_in_range = false;   // clamp the defuzzified value to [minimum, maximum]
  std::optional<SNorm> aggregation;   // none: terms are accumulated with no S-norm (TSK)
  Defuzzifier defuzzifier;
  // Value when no rule fires (NaN: "nan" in FLL, fuzzylite's default).
  double default_value = std::numeric_limits<double>::quiet_NaN();
  bool lock_previous_value = false;   // when no rule fires, keep the previous output value
  std::vector<Term> terms;
};

// Refers to a variable of the engine by position.
struct VariableRef {
  enum class Role : std::uint8_t { kInput, kOutput };
  Role role = Role::kInput;
  int index = -1;
};

// "variable is hedge* term"; with a trailing hedge `any`, term is -1.
struct Proposition {
  VariableRef variable;
  std::vector<Hedge> hedges;  // in text order: "not very A" = {kNot, kVery}
  int term = -1;
};

// A node of an antecedent's expression tree; children by index into
// Antecedent::nodes (no pointers, so an Engine copies as a value).
struct ExpressionNode {
  enum class Kind : std::uint8_t { kProposition, kAnd, kOr };
  Kind kind = Kind::kProposition;
  Proposition proposition;  // kProposition
  int left = -1;            // kAnd, kOr
  int right = -1;
};

struct Antecedent {
  std::vector<ExpressionNode> nodes;
  int root = -1;
};

// "output is hedge* term" in a rule's consequent.
struct Conclusion {
  int output = -1;            // index into Engine::outputs
  std::vector<Hedge> hedges;
  int term = -1;              // index into that output's terms
};

struct Rule {
  Antecedent antecedent;
  std::vector<Conclusion> consequent;
  double weight = 1.0;        // "with w", in [0, 1]
  bool enabled = true;
};

struct RuleBlock {
  std::string name;
  std::string description;
  bool enabled = true;
  std::optional<TNorm> conjunction;   // "and"; none when no rule uses it
  std::optional<SNorm> disjunction;   // "or"
  std::optional<TNorm> implication;   // Mamdani/Larsen: how a degree shapes a term
  Activation activation;
  std::vector<Rule> rules;
};

struct Engine {
  std::string name;
  std::string description;
  std::vector<InputVariable> inputs;
  std::vector<OutputVariable> outputs;
  std::vector<RuleBlock> rule_blocks;

  // Index of the variable with that name, or -1.
  int FindInput(const std::string& variable_name) const;
  int FindOutput(const std::string& variable_name) const;

  // Every configuration problem at once (empty when the engine can be
  // evaluated): ranges, term parameters (count, NaN, order), references out
  // of range, missing norms or defuzzifiers, duplicate names. Each message
  // names the variable, term, block or rule.
  std::vector<std::string> Validate() const;
};

}  // namespace flctune::core
