// Engine lookups and the all-at-once configuration check.
#include "flctune/core/engine.hpp"

#include <cmath>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "flctune/core/membership.hpp"
#include "flctune/core/norms.hpp"
#include "flctune/core/rule.hpp"

namespace flctune::core {
namespace {

std::string Num(double v) {
  std::ostringstream out;
  out.precision(17);
  out << v;
  return out.str();
}

// Parameters that must be non-decreasing for the term to mean what its name
// says (a Triangle with b < a has no sensible shape). Returns the count of
// leading parameters that must be ordered (0: no order constraint).
int OrderedPrefix(TermKind kind) {
  switch (kind) {
    case TermKind::kTriangle: return 3;
    case TermKind::kTrapezoid: return 4;
    case TermKind::kRectangle: return 2;
    case TermKind::kPiShape: return 4;
    default: return 0;
  }
}

void ValidateTerm(const Term& term, const std::string& where, int input_count,
                  std::vector<std::string>* errors) {
  const std::string at = where + " term '" + term.name + "' (" + ToString(term.kind) + ")";
  const int n = static_cast<int>(term.parameters.size());
  const int expected = ExpectedParameterCount(term.kind);
  if (term.name.empty()) errors->push_back(where + ": a term has an empty name");
  if (IsHedgeName(term.name)) {
    errors->push_back(where + ": term '" + term.name + "' is named like a hedge; rename it (rule.hpp)");
  }
  if (expected >= 0 && n != expected) {
    errors->push_back(at + ": takes " + std::to_string(expected) + " parameters, has " + std::to_string(n));
    return;
  }
  if (term.kind == TermKind::kDiscrete) {
    if (n < 2 || n % 2 != 0) {
      errors->push_back(at + ": takes an even number (>= 2) of x y values, has " + std::to_string(n));
      return;
    }
    for (int i = 2; i < n; i += 2) {
      if (term.parameters[i] < term.parameters[i - 2]) {
        errors->push_back(at + ": x values must be ascending, x" + std::to_string(i / 2 + 1) + " = " +
                          Num(term.parameters[i]) + " < " + Num(term.parameters[i - 2]));
        break;
      }
    }
  }
  if (term.kind == TermKind::kLinear && n != input_count && n != input_count + 1) {
    errors->push_back(at + ": takes one coefficient per input (" + std::to_string(input_count) +
                      ") plus an optional constant, has " + std::to_string(n));
  }
  for (int i = 0; i < n; ++i) {
    if (std::isnan(term.parameters[i])) {
      errors->push_back(at + ": parameter " + std::to_string(i + 1) + " is NaN");
    }
  }
  if (std::isnan(term.height)) errors->push_back(at + ": height is NaN");
  const int ordered = OrderedPrefix(term.kind);
  for (int i = 1; i < ordered && i < n; ++i) {
    if (term.parameters[i] < term.parameters[i - 1]) {
      errors->push_back(at + ": parameters must be non-decreasing, parameter " + std::to_string(i + 1) +
                        " = " + Num(term.parameters[i]) + " < parameter " + std::to_string(i) + " = " +
                        Num(term.parameters[i - 1]));
      break;
    }
  }
}

template <typename Variable>
void ValidateVariable(const Variable& v, const std::string& role, int input_count,
                      std::vector<std::string>* errors) {
  const std::string where = role + " '" + v.name + "'";
  if (v.name.empty()) errors->push_back(role + " with an empty name");
  if (std::isnan(v.minimum) || std::isnan(v.maximum) || v.minimum > v.maximum) {
    errors->push_back(where + ": range [" + Num(v.minimum) + ", " + Num(v.maximum) +
                      "] must have minimum <= maximum");
  }
  std::set<std::string> names;
  for (const Term& t : v.terms) {
    if (!names.insert(t.name).second) errors->push_back(where + ": duplicate term name '" + t.name + "'");
    ValidateTerm(t, where, input_count, errors);
  }
}

// Which connectives an antecedent uses; false when its tree is malformed.
struct Connectives {
  bool uses_and = false;
  bool uses_or = false;
};

}  // namespace

int Engine::FindInput(const std::string& variable_name) const {
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    if (inputs[i].name == variable_name) return static_cast<int>(i);
  }
  return -1;
}

int Engine::FindOutput(const std::string& variable_name) const {
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    if (outputs[i].name == variable_name) return static_cast<int>(i);
  }
  return -1;
}

std::vector<std::string> Engine::Validate() const {
  std::vector<std::string> errors;
  const int input_count = static_cast<int>(inputs.size());
  std::set<std::string> variable_names;
  for (const InputVariable& v : inputs) {
    if (!variable_names.insert(v.name).second) errors.push_back("duplicate variable name '" + v.name + "'");
    ValidateVariable(v, "input", input_count, &errors);
  }
  for (const OutputVariable& v : outputs) {
    if (!variable_names.insert(v.name).second) errors.push_back("duplicate variable name '" + v.name + "'");
    ValidateVariable(v, "output", input_count, &errors);
    const std::string where = "output '" + v.name + "'";
    if (!v.enabled) continue;
    const DefuzzifierKind kind = v.defuzzifier.kind;
    if (kind == DefuzzifierKind::kNone) {
      errors.push_back(where + ": needs a defuzzifier");
    } else if (IsIntegral(kind)) {
      if (v.defuzzifier.resolution <= 0) {
        errors.push_back(where + ": defuzzifier resolution = " + std::to_string(v.defuzzifier.resolution) +
                         "; must be > 0");
      }
      if (!v.aggregation) errors.push_back(where + ": integral defuzzifier " + ToString(kind) + " needs an aggregation S-norm");
      if (!std::isfinite(v.minimum) || !std::isfinite(v.maximum)) {
        errors.push_back(where + ": integral defuzzifier " + std::string(ToString(kind)) + " needs a finite range");
      }
      for (const Term& t : v.terms) {
        if (IsTakagiSugenoTerm(t.kind)) {
          errors.push_back(where + " term '" + t.name + "': " + ToString(t.kind) +
                           " needs a weighted defuzzifier, not " + ToString(kind));
        }
      }
    }
  }

  for (std::size_t b = 0; b < rule_blocks.size(); ++b) {
    const RuleBlock& block = rule_blocks[b];
    const std::string where = "rule block " + std::to_string(b + 1) + (block.name.empty() ? "" : " '" + block.name + "'");
    if (block.activation.count < 1 &&
        (block.activation.kind == ActivationKind::kFirst || block.activation.kind == ActivationKind::kLast ||
         block.activation.kind == ActivationKind::kHighest || block.activation.kind == ActivationKind::kLowest)) {
      errors.push_back(where + ": activation count = " + std::to_string(block.activation.count) + "; must be >= 1");
    }
    if (std::isnan(block.activation.threshold)) errors.push_back(where + ": activation threshold is NaN");
    for (std::size_t r = 0; r < block.rules.size(); ++r) {
      const Rule& rule = block.rules[r];
      const std::string rwhere = where + " rule " + std::to_string(r + 1);
      if (!(rule.weight >= 0.0 && rule.weight <= 1.0)) {
        errors.push_back(rwhere + ": weight = " + Num(rule.weight) + "; must be in [0, 1]");
      }
      const std::vector<ExpressionNode>& nodes = rule.antecedent.nodes;
      const int node_count = static_cast<int>(nodes.size());
      Connectives used;
      if (rule.antecedent.root < 0 || rule.antecedent.root >= node_count) {
        errors.push_back(rwhere + ": antecedent has no root expression");
      } else {
        // Walk the tree iteratively, bounding the steps so a cyclic tree
        // (only possible in hand-built engines) cannot hang the check.
        std::vector<int> stack{rule.antecedent.root};
        int steps = 0;
        while (!stack.empty()) {
          const int i = stack.back();
          stack.pop_back();
          if (i < 0 || i >= node_count || ++steps > node_count) {
            errors.push_back(rwhere + ": antecedent node reference out of range or cyclic");
            break;
          }
          const ExpressionNode& node = nodes[i];
          if (node.kind == ExpressionNode::Kind::kProposition) {
            const Proposition& p = node.proposition;
            const bool any = !p.hedges.empty() && p.hedges.back() == Hedge::kAny;
            int term_count = -1;
            if (p.variable.role == VariableRef::Role::kInput) {
              if (p.variable.index >= 0 && p.variable.index < input_count)
                term_count = static_cast<int>(inputs[p.variable.index].terms.size());
            } else if (p.variable.index >= 0 && p.variable.index < static_cast<int>(outputs.size())) {
              term_count = static_cast<int>(outputs[p.variable.index].terms.size());
            }
            if (term_count < 0) {
              errors.push_back(rwhere + ": proposition refers to variable index " +
                               std::to_string(p.variable.index) + ", which does not exist");
            } else if (!any && (p.term < 0 || p.term >= term_count)) {
              errors.push_back(rwhere + ": proposition refers to term index " + std::to_string(p.term) +
                               ", which does not exist");
            }
          } else {
            (node.kind == ExpressionNode::Kind::kAnd ? used.uses_and : used.uses_or) = true;
            stack.push_back(node.left);
            stack.push_back(node.right);
          }
        }
      }
      if (used.uses_and && !block.conjunction) errors.push_back(rwhere + ": uses 'and' but the block has no conjunction");
      if (used.uses_or && !block.disjunction) errors.push_back(rwhere + ": uses 'or' but the block has no disjunction");
      if (rule.consequent.empty()) errors.push_back(rwhere + ": has no conclusion");
      for (const Conclusion& c : rule.consequent) {
        if (c.output < 0 || c.output >= static_cast<int>(outputs.size())) {
          errors.push_back(rwhere + ": conclusion refers to output index " + std::to_string(c.output) +
                           ", which does not exist");
          continue;
        }
        const OutputVariable& out = outputs[c.output];
        if (c.term < 0 || c.term >= static_cast<int>(out.terms.size())) {
          errors.push_back(rwhere + ": conclusion refers to term index " + std::to_string(c.term) + " of output '" +
                           out.name + "', which does not exist");
          continue;
        }
        if (out.enabled && IsIntegral(out.defuzzifier.kind) && !block.implication) {
          errors.push_back(rwhere + ": concludes on output '" + out.name +
                           "' (integral defuzzifier) but the block has no implication T-norm");
        }
      }
    }
  }
  return errors;
}

}  // namespace flctune::core
