// FLL reader and writer (fuzzylite 6 dialect).
#include "flctune/core/fll.hpp"

#include <cctype>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "flctune/base/error.hpp"
#include "flctune/core/membership.hpp"
#include "flctune/core/norms.hpp"
#include "flctune/core/numbers.hpp"
#include "flctune/core/rule.hpp"

namespace flctune::core {
namespace {

std::string Trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return std::string(s.substr(b, e - b));
}

std::vector<std::string> Words(std::string_view s) {
  std::vector<std::string> out;
  std::istringstream in{std::string(s)};
  std::string w;
  while (in >> w) out.push_back(w);
  return out;
}

// A token made safe for an error message.
std::string Show(std::string_view token) {
  if (token.empty()) return "nothing";
  std::string out = "'";
  for (char c : token.substr(0, 40)) {
    if (std::isprint(static_cast<unsigned char>(c))) {
      out += c;
    } else {
      static const char* kHex = "0123456789abcdef";
      out += "\\x";
      out += kHex[(static_cast<unsigned char>(c) >> 4) & 0xF];
      out += kHex[static_cast<unsigned char>(c) & 0xF];
    }
  }
  if (token.size() > 40) out += "...";
  return out + "'";
}

template <typename E, std::size_t N>
std::string Choices(const names_detail::Entry<E> (&table)[N]) {
  std::string out;
  for (std::size_t i = 0; i < N; ++i) out += (i ? ", " : "") + std::string(table[i].name);
  return out;
}

class Reader {
 public:
  Reader(const std::string& source) : source_(source) {}

  Engine Read(const std::string& text) {
    std::size_t start = 0;
    int line_number = 0;
    while (start <= text.size()) {
      std::size_t end = text.find('\n', start);
      if (end == std::string::npos) end = text.size();
      ++line_number;
      line_ = line_number;
      std::string_view raw(text.data() + start, end - start);
      const std::size_t hash = raw.find('#');
      if (hash != std::string_view::npos) raw = raw.substr(0, hash);
      const std::string line = Trim(raw);
      if (!line.empty()) ProcessLine(line);
      if (end == text.size()) break;
      start = end + 1;
    }
    for (const PendingRule& p : rules_) {
      line_ = p.line;
      try {
        Rule rule = ParseRule(engine_, p.text);
        engine_.rule_blocks[p.block].rules.push_back(std::move(rule));
      } catch (const std::invalid_argument& e) {
        Fail(std::string("rule: ") + e.what());
      }
    }
    return engine_;
  }

 private:
  enum class Section { kNone, kEngine, kInput, kOutput, kRuleBlock };
  struct PendingRule {
    int block;
    int line;
    std::string text;
  };

  [[noreturn]] void Fail(const std::string& message) const { throw ParseError(source_, line_, message); }

  double Number(const std::string& token, const char* what) const {
    const std::optional<double> v = ParseNumber(token);
    if (!v) Fail(std::string("expected ") + what + ", found " + Show(token));
    return *v;
  }

  bool Bool(const std::string& key, const std::string& value) const {
    if (value == "true") return true;
    if (value == "false") return false;
    Fail("expected true or false for '" + key + "', found " + Show(value));
  }

  std::optional<TNorm> ReadTNorm(const std::string& key, const std::string& value) const {
    if (value == "none" || value.empty()) return std::nullopt;
    const std::optional<TNorm> n = TNormFromString(value);
    if (!n) Fail("expected a T-norm for '" + key + "' (" + Choices(names_detail::kTNorms) + " or none), found " + Show(value));
    return n;
  }

  std::optional<SNorm> ReadSNorm(const std::string& key, const std::string& value) const {
    if (value == "none" || value.empty()) return std::nullopt;
    const std::optional<SNorm> n = SNormFromString(value);
    if (!n) Fail("expected an S-norm for '" + key + "' (" + Choices(names_detail::kSNorms) + " or none), found " + Show(value));
    return n;
  }

  std::string Name(const std::string& value, const char* what) const {
    const std::vector<std::string> w = Words(value);
    if (w.size() > 1) Fail(std::string("expected one word as the ") + what + " name, found " + Show(value));
    return w.empty() ? std::string() : w[0];
  }

  Term ReadTerm(const std::string& value) const {
    const std::vector<std::string> w = Words(value);
    if (w.empty()) Fail("expected 'term: <name> <kind> <parameters>', found nothing");
    if (w.size() < 2) Fail("expected a term kind after term name '" + w[0] + "', found end of line");
    Term t;
    t.name = w[0];
    if (w[1] == "Function") Fail("term '" + w[0] + "': the Function term kind is not supported");
    const std::optional<TermKind> kind = TermKindFromString(w[1]);
    if (!kind) Fail("expected a term kind (" + Choices(names_detail::kTermKinds) + "), found " + Show(w[1]));
    t.kind = *kind;
    std::vector<double> values;
    for (std::size_t i = 2; i < w.size(); ++i) values.push_back(Number(w[i], "a number"));
    const int n = static_cast<int>(values.size());
    const std::string kind_name = ToString(t.kind);
    if (t.kind == TermKind::kDiscrete) {
      if (n % 2 == 1) {
        t.height = values.back();
        values.pop_back();
      }
      if (values.size() < 2) {
        Fail("term '" + t.name + "': Discrete takes x y pairs (and an optional height), found " +
             std::to_string(n) + " numbers");
      }
    } else if (t.kind == TermKind::kLinear) {
      // coefficients only; their count is checked against the inputs by Validate.
    } else if (t.kind == TermKind::kConstant) {
      if (n != 1) Fail("term '" + t.name + "': Constant takes 1 value, found " + std::to_string(n));
    } else {
      const int k = ExpectedParameterCount(t.kind);
      if (n == k + 1) {
        t.height = values.back();
        values.pop_back();
      } else if (n != k) {
        Fail("term '" + t.name + "': " + kind_name + " takes " + std::to_string(k) + " parameters (" +
             std::to_string(k + 1) + " with height), found " + std::to_string(n));
      }
    }
    t.parameters = std::move(values);
    return t;
  }

  Defuzzifier ReadDefuzzifier(const std::string& value) const {
    const std::vector<std::string> w = Words(value);
    Defuzzifier d;
    if (w.empty() || w[0] == "none") return d;
    const std::optional<DefuzzifierKind> kind = DefuzzifierKindFromString(w[0]);
    if (!kind) Fail("expected a defuzzifier (" + Choices(names_detail::kDefuzzifiers) + "), found " + Show(w[0]));
    d.kind = *kind;
    if (IsIntegral(d.kind)) {
      if (w.size() > 2) Fail("expected '" + w[0] + " [resolution]', found " + Show(value));
      if (w.size() == 2) {
        const double r = Number(w[1], "a resolution (integer)");
        if (!(r >= 1.0 && r <= 1e7 && std::floor(r) == r)) {
          Fail("expected a resolution (integer in [1, 10000000]), found " + Show(w[1]));
        }
        d.resolution = static_cast<int>(r);
      }
    } else if (IsWeighted(d.kind)) {
      if (w.size() > 2) Fail("expected '" + w[0] + " [type]', found " + Show(value));
      if (w.size() == 2) {
        const std::optional<WeightedType> type = WeightedTypeFromString(w[1]);
        if (!type) Fail("expected a weighted type (" + Choices(names_detail::kWeightedTypes) + "), found " + Show(w[1]));
        d.type = *type;
      }
    }
    return d;
  }

  int Count(const std::string& token) const {
    const double c = Number(token, "a number of rules");
    if (!(c >= 0 && c <= 1e9 && std::floor(c) == c)) Fail("expected a number of rules (integer >= 0), found " + Show(token));
    return static_cast<int>(c);
  }

  Activation ReadActivation(const std::string& value) const {
    const std::vector<std::string> w = Words(value);
    Activation a;
    if (w.empty() || w[0] == "none") return a;
    const std::optional<ActivationKind> kind = ActivationKindFromString(w[0]);
    if (!kind) Fail("expected an activation (" + Choices(names_detail::kActivations) + "), found " + Show(w[0]));
    a.kind = *kind;
    std::size_t max_args = 0;
    switch (a.kind) {
      case ActivationKind::kFirst:
      case ActivationKind::kLast:
        max_args = 2;
        if (w.size() > 1) a.count = Count(w[1]);
        if (w.size() > 2) a.threshold = Number(w[2], "a threshold");
        break;
      case ActivationKind::kHighest:
      case ActivationKind::kLowest:
        max_args = 1;
        if (w.size() > 1) a.count = Count(w[1]);
        break;
      case ActivationKind::kThreshold:
        max_args = 2;
        if (w.size() == 2) Fail("expected 'Threshold <comparison> <value>', found " + Show(value));
        if (w.size() > 2) {
          const std::optional<Comparison> c = ComparisonFromString(w[1]);
          if (!c) Fail("expected a comparison (" + Choices(names_detail::kComparisons) + "), found " + Show(w[1]));
          a.comparison = *c;
          a.threshold = Number(w[2], "a threshold");
        }
        break;
      default:
        break;
    }
    if (w.size() > max_args + 1) Fail("too many parameters for activation " + w[0] + ": " + Show(value));
    return a;
  }

  void ProcessLine(const std::string& line) {
    const std::size_t colon = line.find(':');
    if (colon == std::string::npos) Fail("expected 'key: value', found " + Show(line));
    const std::string key = Trim(std::string_view(line).substr(0, colon));
    const std::string value = Trim(std::string_view(line).substr(colon + 1));

    if (key == "Engine") {
      if (seen_engine_) Fail("expected one Engine per file, found a second 'Engine:'");
      seen_engine_ = true;
      engine_.name = Trim(value);
      section_ = Section::kEngine;
      return;
    }
    if (key == "InputVariable") {
      engine_.inputs.emplace_back();
      engine_.inputs.back().name = Name(value, "variable");
      section_ = Section::kInput;
      return;
    }
    if (key == "OutputVariable") {
      engine_.outputs.emplace_back();
      engine_.outputs.back().name = Name(value, "variable");
      section_ = Section::kOutput;
      return;
    }
    if (key == "RuleBlock") {
      engine_.rule_blocks.emplace_back();
      engine_.rule_blocks.back().name = Name(value, "rule block");
      section_ = Section::kRuleBlock;
      return;
    }
    if (key == "description") {
      switch (section_) {
        case Section::kNone:
        case Section::kEngine: engine_.description = value; return;
        case Section::kInput: engine_.inputs.back().description = value; return;
        case Section::kOutput: engine_.outputs.back().description = value; return;
        case Section::kRuleBlock: engine_.rule_blocks.back().description = value; return;
      }
    }
    switch (section_) {
      case Section::kInput:
        if (VariableKey(key, value, &engine_.inputs.back())) return;
        break;
      case Section::kOutput:
        if (VariableKey(key, value, &engine_.outputs.back()) || OutputKey(key, value, &engine_.outputs.back())) return;
        break;
      case Section::kRuleBlock:
        if (RuleBlockKey(key, value)) return;
        break;
      default:
        Fail("expected 'Engine:', 'InputVariable:', 'OutputVariable:' or 'RuleBlock:', found " + Show(key + ":"));
    }
    const char* where = section_ == Section::kInput ? "InputVariable" : section_ == Section::kOutput ? "OutputVariable" : "RuleBlock";
    Fail("unknown key " + Show(key) + " in " + where);
  }

  template <typename Variable>
  bool VariableKey(const std::string& key, const std::string& value, Variable* v) {
    if (key == "enabled") {
      v->enabled = Bool(key, value);
    } else if (key == "range") {
      const std::vector<std::string> w = Words(value);
      if (w.size() != 2) Fail("expected 'range: <minimum> <maximum>', found " + Show(value));
      v->minimum = Number(w[0], "a number (range minimum)");
      v->maximum = Number(w[1], "a number (range maximum)");
    } else if (key == "lock-range") {
      v->lock_value_in_range = Bool(key, value);
    } else if (key == "term") {
      v->terms.push_back(ReadTerm(value));
    } else {
      return false;
    }
    return true;
  }

  bool OutputKey(const std::string& key, const std::string& value, OutputVariable* v) {
    if (key == "aggregation" || key == "accumulation") {
      v->aggregation = ReadSNorm(key, value);
    } else if (key == "defuzzifier") {
      v->defuzzifier = ReadDefuzzifier(value);
    } else if (key == "default") {
      v->default_value = Number(value, "a number (default value)");
    } else if (key == "lock-previous" || key == "lock-valid") {
      v->lock_previous_value = Bool(key, value);
    } else {
      return false;
    }
    return true;
  }

  bool RuleBlockKey(const std::string& key, const std::string& value) {
    RuleBlock& b = engine_.rule_blocks.back();
    if (key == "enabled") {
      b.enabled = Bool(key, value);
    } else if (key == "conjunction") {
      b.conjunction = ReadTNorm(key, value);
    } else if (key == "disjunction") {
      b.disjunction = ReadSNorm(key, value);
    } else if (key == "implication" || (key == "activation" && TNormFromString(value))) {
      // fuzzylite 5 called the implication "activation".
      b.implication = ReadTNorm(key, value);
    } else if (key == "activation") {
      b.activation = ReadActivation(value);
    } else if (key == "rule") {
      rules_.push_back({static_cast<int>(engine_.rule_blocks.size()) - 1, line_, value});
    } else {
      return false;
    }
    return true;
  }

  std::string source_;
  int line_ = 0;
  Engine engine_;
  Section section_ = Section::kNone;
  bool seen_engine_ = false;
  std::vector<PendingRule> rules_;
};

const char* Bool(bool b) { return b ? "true" : "false"; }

std::string TermLine(const Term& t) {
  std::string out = "  term: " + t.name + " " + ToString(t.kind);
  for (double p : t.parameters) out += " " + FormatNumber(p);
  if (t.height != 1.0 && t.kind != TermKind::kConstant && t.kind != TermKind::kLinear) {
    out += " " + FormatNumber(t.height);
  }
  return out + "\n";
}

std::string DefuzzifierText(const Defuzzifier& d) {
  if (d.kind == DefuzzifierKind::kNone) return "none";
  std::string out = ToString(d.kind);
  if (IsIntegral(d.kind)) out += " " + std::to_string(d.resolution);
  if (IsWeighted(d.kind)) out += std::string(" ") + ToString(d.type);
  return out;
}

std::string ActivationText(const Activation& a) {
  std::string out = ToString(a.kind);
  switch (a.kind) {
    case ActivationKind::kFirst:
    case ActivationKind::kLast:
      out += " " + std::to_string(a.count) + " " + FormatNumber(a.threshold);
      break;
    case ActivationKind::kHighest:
    case ActivationKind::kLowest:
      out += " " + std::to_string(a.count);
      break;
    case ActivationKind::kThreshold:
      out += std::string(" ") + ToString(a.comparison) + " " + FormatNumber(a.threshold);
      break;
    default:
      break;
  }
  return out;
}

template <typename Variable>
void WriteVariableCommon(const Variable& v, std::string* out) {
  if (!v.description.empty()) *out += "  description: " + v.description + "\n";
  *out += std::string("  enabled: ") + Bool(v.enabled) + "\n";
  *out += "  range: " + FormatNumber(v.minimum) + " " + FormatNumber(v.maximum) + "\n";
  *out += std::string("  lock-range: ") + Bool(v.lock_value_in_range) + "\n";
}

}  // namespace

Engine ReadFll(const std::string& text, const std::string& source_name) {
  Reader reader(source_name);
  return reader.Read(text);
}

std::string WriteFll(const Engine& engine) {
  std::string out = "Engine: " + engine.name + "\n";
  if (!engine.description.empty()) out += "description: " + engine.description + "\n";
  for (const InputVariable& v : engine.inputs) {
    out += "InputVariable: " + v.name + "\n";
    WriteVariableCommon(v, &out);
    for (const Term& t : v.terms) out += TermLine(t);
  }
  for (const OutputVariable& v : engine.outputs) {
    out += "OutputVariable: " + v.name + "\n";
    WriteVariableCommon(v, &out);
    out += std::string("  aggregation: ") + (v.aggregation ? ToString(*v.aggregation) : "none") + "\n";
    out += "  defuzzifier: " + DefuzzifierText(v.defuzzifier) + "\n";
    out += "  default: " + FormatNumber(v.default_value) + "\n";
    out += std::string("  lock-previous: ") + Bool(v.lock_previous_value) + "\n";
    for (const Term& t : v.terms) out += TermLine(t);
  }
  for (const RuleBlock& b : engine.rule_blocks) {
    out += "RuleBlock: " + b.name + "\n";
    if (!b.description.empty()) out += "  description: " + b.description + "\n";
    out += std::string("  enabled: ") + Bool(b.enabled) + "\n";
    out += std::string("  conjunction: ") + (b.conjunction ? ToString(*b.conjunction) : "none") + "\n";
    out += std::string("  disjunction: ") + (b.disjunction ? ToString(*b.disjunction) : "none") + "\n";
    out += std::string("  implication: ") + (b.implication ? ToString(*b.implication) : "none") + "\n";
    out += "  activation: " + ActivationText(b.activation) + "\n";
    for (const Rule& r : b.rules) out += "  rule: " + FormatRule(engine, r) + "\n";
  }
  return out;
}

}  // namespace flctune::core
