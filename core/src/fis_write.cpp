// WriteFis: an Engine as MATLAB/Octave FIS text (see fis.hpp), with what
// FIS cannot hold in a '%flctune' trailer block that ReadFis applies.
#include "flctune/core/fis.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "fis_names.hpp"
#include "flctune/base/error.hpp"
#include "formats_common.hpp"

namespace flctune::core {

using namespace formats_detail;
using namespace fis_detail;

namespace {

std::string Code(const std::vector<Hedge>& hedges, int term, const std::string& where) {
  bool negated = false;
  double fraction = 0.0;
  std::size_t i = 0;
  if (!hedges.empty() && hedges[0] == Hedge::kNot) {
    negated = true;
    i = 1;
  }
  std::vector<Hedge> rest(hedges.begin() + static_cast<std::ptrdiff_t>(i), hedges.end());
  if (rest.empty()) {
  } else if (rest.size() == 1 && rest[0] == Hedge::kSeldom) {
    fraction = 0.01;
  } else if (rest.size() == 1 && rest[0] == Hedge::kSomewhat) {
    fraction = 0.05;
  } else if (rest.size() == 1 && rest[0] == Hedge::kVery) {
    fraction = 0.2;
  } else if (rest.size() == 1 && rest[0] == Hedge::kExtremely) {
    fraction = 0.3;
  } else if (rest.size() == 2 && rest[0] == Hedge::kVery && rest[1] == Hedge::kVery) {
    fraction = 0.4;
  } else if (rest.size() == 1 && rest[0] == Hedge::kAny) {
    fraction = 0.99;
  } else {
    throw std::invalid_argument(where + ": this hedge combination has no FIS code");
  }
  const double code = (term >= 0 ? term + 1 : 0) + fraction;
  return (negated ? "-" : "") + FormatNumber(code);
}

void CollectPropositions(const Antecedent& a, int index, std::vector<const Proposition*>& props,
                         std::vector<ExpressionNode::Kind>& ops, int depth) {
  if (index < 0 || static_cast<std::size_t>(index) >= a.nodes.size() || depth > 10000) {
    throw std::invalid_argument("malformed antecedent");
  }
  const ExpressionNode& n = a.nodes[static_cast<std::size_t>(index)];
  if (n.kind == ExpressionNode::Kind::kProposition) {
    props.push_back(&n.proposition);
    return;
  }
  ops.push_back(n.kind);
  CollectPropositions(a, n.left, props, ops, depth + 1);
  CollectPropositions(a, n.right, props, ops, depth + 1);
}

// Whether the antecedent is the left-leaning chain the reader builds, so
// that a round trip gives the same tree (a different shape of the same
// operator evaluates the same, since norms are associative).
std::string RuleRow(const Rule& rule, const Engine& e, const std::string& where) {
  std::vector<const Proposition*> props;
  std::vector<ExpressionNode::Kind> ops;
  CollectPropositions(rule.antecedent, rule.antecedent.root, props, ops, 0);
  for (std::size_t i = 1; i < ops.size(); ++i) {
    if (ops[i] != ops[0]) {
      throw std::invalid_argument(where + ": FIS cannot mix 'and' and 'or' in one rule");
    }
  }
  std::vector<std::string> in(e.inputs.size(), "0");
  for (const Proposition* p : props) {
    if (p->variable.role != VariableRef::Role::kInput) {
      throw std::invalid_argument(where + ": FIS antecedents can only use input variables");
    }
    const auto i = static_cast<std::size_t>(p->variable.index);
    if (i >= in.size()) throw std::invalid_argument(where + ": variable index out of range");
    if (in[i] != "0") throw std::invalid_argument(where + ": FIS can use each input at most once per rule");
    in[i] = Code(p->hedges, p->term, where);
  }
  std::vector<std::string> out(e.outputs.size(), "0");
  for (const Conclusion& c : rule.consequent) {
    const auto i = static_cast<std::size_t>(c.output);
    if (c.output < 0 || i >= out.size()) throw std::invalid_argument(where + ": output index out of range");
    if (out[i] != "0") throw std::invalid_argument(where + ": FIS can conclude each output at most once per rule");
    out[i] = Code(c.hedges, c.term, where);
  }
  std::string row;
  for (std::size_t i = 0; i < in.size(); ++i) row += (i ? " " : "") + in[i];
  row += ", ";
  for (std::size_t i = 0; i < out.size(); ++i) row += (i ? " " : "") + out[i];
  row += " (" + FormatNumber(rule.weight) + ") : ";
  row += (!ops.empty() && ops[0] == ExpressionNode::Kind::kOr) ? "2" : "1";
  return row;
}

// The MATLAB/Octave membership function of a term, in FIS parameter order,
// or nullopt when neither has one. Ramps become trapezoids whose flat top
// runs past the variable's range (exact over the range and one range-width
// beyond it); linsmf/linzmf would be exact everywhere, but Octave's
// fuzzy-logic-toolkit (0.4.6) and MATLAB before R2022b do not have them.
struct MatlabTerm {
  std::string type;
  std::vector<double> parameters;
};

std::optional<MatlabTerm> ToMatlab(const Term& t, double lo, double hi) {
  const FisType* type = FindFisType(t.kind);
  const std::vector<double>& v = t.parameters;
  switch (t.kind) {
    case TermKind::kRamp: {
      if (v.size() != 2 || !(v[0] != v[1])) return std::nullopt;  // a step: no trapmf without a 0/0
      double w = hi - lo;
      if (!std::isfinite(w) || w <= 0.0) w = 1.0;
      if (v[0] < v[1]) {
        const double top = std::max(std::isfinite(hi) ? hi : v[1], v[1]) + w;
        return MatlabTerm{"trapmf", {v[0], v[1], top, top + w}};
      }
      const double top = std::min(std::isfinite(lo) ? lo : v[1], v[1]) - w;
      return MatlabTerm{"trapmf", {top - w, top, v[1], v[0]}};
    }
    case TermKind::kTriangle: case TermKind::kTrapezoid: case TermKind::kGaussian:
    case TermKind::kGaussianProduct: case TermKind::kBell: case TermKind::kSigmoid:
    case TermKind::kSigmoidDifference: case TermKind::kSigmoidProduct: case TermKind::kSShape:
    case TermKind::kZShape: case TermKind::kPiShape: case TermKind::kConstant: case TermKind::kLinear: {
      std::vector<double> fis = v;
      if (!type->order.empty() && v.size() >= type->order.size()) {
        for (std::size_t k = 0; k < type->order.size(); ++k) fis[static_cast<std::size_t>(type->order[k])] = v[k];
      }
      return MatlabTerm{type->name, fis};
    }
    default:
      return std::nullopt;  // Rectangle, Cosine, Spike, Concave, Binary, Discrete: fuzzylite's own
  }
}

// MF lines in MATLAB/Octave form; what they cannot say (the original ramp,
// a height) goes to `trailer` as "<scope> term <i>: <FLL term>".
std::string Terms(const std::vector<Term>& terms, double lo, double hi, const std::string& scope,
                  std::vector<std::string>& trailer) {
  std::string out;
  for (std::size_t i = 0; i < terms.size(); ++i) {
    const Term& t = terms[i];
    const std::optional<MatlabTerm> m = ToMatlab(t, lo, hi);
    if (!m) {
      throw std::invalid_argument(scope + " term '" + t.name + "': " + TermKindName(t.kind) +
                                  " has no MATLAB/Octave membership function (FIS export refused; use FLL, FCL or JSON)");
    }
    if (t.kind == TermKind::kRamp || t.height != 1.0) {
      std::string fll = TermKindName(t.kind);
      for (double x : TermValuesWithHeight(t)) fll += " " + FormatNumber(x);
      trailer.push_back(scope + " term " + std::to_string(i + 1) + ": " + fll);
    }
    out += "MF" + std::to_string(i + 1) + "='" + t.name + "':'" + m->type + "',[";
    for (std::size_t k = 0; k < m->parameters.size(); ++k) out += (k ? " " : "") + FormatNumber(m->parameters[k]);
    out += "]\n";
  }
  return out;
}

std::string Annotate(const std::string& scope, const std::string& key, const std::string& value) {
  return scope + " " + key + ": " + value;
}

std::string OneLine(const std::string& s) {
  std::string out;
  for (char c : s) out += (c == '\n' || c == '\r') ? ' ' : c;
  return out;
}

}  // namespace

std::string WriteFis(const Engine& engine) {
  // The [System] norms: the first block's (as fuzzylite), or the MATLAB
  // defaults; anything that differs goes to the trailer per block or output.
  std::optional<TNorm> conj, imp;
  std::optional<SNorm> disj, agg;
  bool found_conj = false, found_disj = false, found_imp = false, found_agg = false;
  for (const RuleBlock& b : engine.rule_blocks) {
    if (!found_conj && b.conjunction) conj = b.conjunction, found_conj = true;
    if (!found_disj && b.disjunction) disj = b.disjunction, found_disj = true;
    if (!found_imp && b.implication) imp = b.implication, found_imp = true;
  }
  DefuzzifierKind defuzz = DefuzzifierKind::kNone;
  bool any_integral = false, any_weighted = false, weighted_all_tsk = true;
  for (const OutputVariable& o : engine.outputs) {
    if (!found_agg && o.aggregation) agg = o.aggregation, found_agg = true;
    if (defuzz == DefuzzifierKind::kNone) defuzz = o.defuzzifier.kind;
    if (IsIntegral(o.defuzzifier.kind)) any_integral = true;
    if (o.defuzzifier.kind == DefuzzifierKind::kWeightedAverage || o.defuzzifier.kind == DefuzzifierKind::kWeightedSum) {
      any_weighted = true;
      for (const Term& t : o.terms) {
        weighted_all_tsk = weighted_all_tsk && (t.kind == TermKind::kConstant || t.kind == TermKind::kLinear);
      }
    }
  }
  if (any_weighted && (any_integral || !weighted_all_tsk)) {
    throw std::invalid_argument(std::string("a ") + (any_integral ? "hybrid" : "Tsukamoto") +
                                " engine: MATLAB and Octave FIS types are only 'mamdani' and 'sugeno' (FIS export "
                                "refused; use FLL, FCL or JSON)");
  }
  const std::string type = any_weighted ? "sugeno" : "mamdani";
  // MATLAB's Sugeno FIS fixes implication 'prod' and aggregation 'sum', and
  // Octave's combines the rules concluding one constant with AggMethod: only
  // 'sum' gives the weighted average of every rule, as fuzzylite computes it
  // (a weighted defuzzifier ignores the aggregation), so a Sugeno FIS always
  // says 'sum'; the outputs' own aggregation goes to the trailer.
  if (!found_conj) conj = TNorm::kMinimum;
  if (!found_disj) disj = SNorm::kMaximum;
  if (!found_imp) imp = any_weighted ? TNorm::kAlgebraicProduct : TNorm::kMinimum;
  if (!found_agg) agg = SNorm::kMaximum;
  if (any_weighted) agg = SNorm::kUnboundedSum;
  std::vector<std::string> trailer;  // "<scope> <key>: <value>", written as '%flctune' comments at the end

  std::ostringstream fis;
  fis << "% Written by flctune for MATLAB and Octave's fuzzy-logic-toolkit. The '%flctune' comments at the end\n"
         "% keep what FIS cannot express (fuzzylite's ramps, heights, per-block norms...) for flctune's reader.\n";
  fis << "[System]\n";
  fis << "Name='" << engine.name << "'\n";
  if (!engine.description.empty()) trailer.push_back(Annotate("engine", "description", OneLine(engine.description)));
  fis << "Type='" << type << "'\n";
  fis << "Version=2.0\n";
  fis << "NumInputs=" << engine.inputs.size() << "\n";
  fis << "NumOutputs=" << engine.outputs.size() << "\n";
  std::size_t n_rules = 0;
  for (const RuleBlock& b : engine.rule_blocks) n_rules += b.rules.size();
  fis << "NumRules=" << n_rules << "\n";
  fis << "AndMethod='" << FisNameOf(kFisTNorms, static_cast<int>(*conj)) << "'\n";
  fis << "OrMethod='" << FisNameOf(kFisSNorms, static_cast<int>(*disj)) << "'\n";
  fis << "ImpMethod='" << FisNameOf(kFisTNorms, static_cast<int>(*imp)) << "'\n";
  fis << "AggMethod='" << FisNameOf(kFisSNorms, static_cast<int>(*agg)) << "'\n";
  const std::string defuzz_name =
      defuzz == DefuzzifierKind::kNone ? std::string("centroid") : FisNameOf(kFisDefuzzifiers, static_cast<int>(defuzz));
  fis << "DefuzzMethod='" << defuzz_name << "'\n\n";
  const DefuzzifierKind read_back_defuzz = defuzz == DefuzzifierKind::kNone ? DefuzzifierKind::kCentroid : defuzz;

  for (std::size_t i = 0; i < engine.inputs.size(); ++i) {
    const InputVariable& v = engine.inputs[i];
    const std::string scope = "input " + std::to_string(i + 1);
    fis << "[Input" << i + 1 << "]\n";
    fis << "Name='" << v.name << "'\n";
    if (!v.description.empty()) trailer.push_back(Annotate(scope, "description", OneLine(v.description)));
    if (!v.enabled) trailer.push_back(Annotate(scope, "enabled", "false"));
    if (v.lock_value_in_range) trailer.push_back(Annotate(scope, "lock-range", "true"));
    fis << "Range=[" << FormatNumber(v.minimum) << " " << FormatNumber(v.maximum) << "]\n";
    fis << "NumMFs=" << v.terms.size() << "\n" << Terms(v.terms, v.minimum, v.maximum, scope, trailer) << "\n";
  }
  for (std::size_t i = 0; i < engine.outputs.size(); ++i) {
    const OutputVariable& v = engine.outputs[i];
    const std::string scope = "output " + std::to_string(i + 1);
    fis << "[Output" << i + 1 << "]\n";
    fis << "Name='" << v.name << "'\n";
    if (!v.description.empty()) trailer.push_back(Annotate(scope, "description", OneLine(v.description)));
    if (!v.enabled) trailer.push_back(Annotate(scope, "enabled", "false"));
    fis << "Range=[" << FormatNumber(v.minimum) << " " << FormatNumber(v.maximum) << "]\n";
    if (!std::isnan(v.default_value)) trailer.push_back(Annotate(scope, "default", FormatNumber(v.default_value)));
    if (v.lock_previous_value) trailer.push_back(Annotate(scope, "lock-previous", "true"));
    if (v.lock_value_in_range) trailer.push_back(Annotate(scope, "lock-range", "true"));
    if (v.aggregation != agg) {
      trailer.push_back(Annotate(scope, "aggregation", v.aggregation ? SNormName(*v.aggregation) : "none"));
    }
    // What the reader would infer for this output; annotate when different.
    Defuzzifier plain;
    plain.kind = read_back_defuzz;
    bool all_tsk = !v.terms.empty();
    for (const Term& t : v.terms) all_tsk = all_tsk && (t.kind == TermKind::kConstant || t.kind == TermKind::kLinear);
    if (all_tsk && IsIntegral(plain.kind)) plain.kind = DefuzzifierKind::kWeightedAverage;
    const Defuzzifier& d = v.defuzzifier;
    const bool same = d.kind == plain.kind && (!IsIntegral(d.kind) || d.resolution == plain.resolution) &&
                      (IsIntegral(d.kind) || d.kind == DefuzzifierKind::kNone || d.type == plain.type);
    if (!same) trailer.push_back(Annotate(scope, "defuzzifier", FormatDefuzzifier(d)));
    fis << "NumMFs=" << v.terms.size() << "\n" << Terms(v.terms, v.minimum, v.maximum, scope, trailer) << "\n";
  }
  fis << "[Rules]\n";
  std::size_t row = 0;
  for (std::size_t b = 0; b < engine.rule_blocks.size(); ++b) {
    const RuleBlock& block = engine.rule_blocks[b];
    const std::string scope = "block " + std::to_string(b + 1);
    // Block boundaries whenever the block is not the sole, unnamed one, so
    // names and boundaries survive (MATLAB and Octave merge the blocks).
    if (engine.rule_blocks.size() > 1 || !block.name.empty()) {
      trailer.push_back(Annotate(scope, "first-rule", std::to_string(row + 1)));
      trailer.push_back(Annotate(scope, "name", block.name));
    }
    if (!block.description.empty()) trailer.push_back(Annotate(scope, "description", OneLine(block.description)));
    if (!block.enabled) trailer.push_back(Annotate(scope, "enabled", "false"));
    if (block.conjunction != conj) {
      trailer.push_back(Annotate(scope, "conjunction", block.conjunction ? TNormName(*block.conjunction) : "none"));
    }
    if (block.disjunction != disj) {
      trailer.push_back(Annotate(scope, "disjunction", block.disjunction ? SNormName(*block.disjunction) : "none"));
    }
    if (block.implication != imp) {
      trailer.push_back(Annotate(scope, "implication", block.implication ? TNormName(*block.implication) : "none"));
    }
    if (block.activation.kind != ActivationKind::kGeneral) {
      trailer.push_back(Annotate(scope, "activation", FormatActivation(block.activation)));
    }
    for (std::size_t r = 0; r < block.rules.size(); ++r) {
      const std::string where = "rule block " + std::to_string(b + 1) + " '" + block.name + "', rule " + std::to_string(r + 1);
      ++row;
      if (!block.rules[r].enabled) trailer.push_back(Annotate("rule " + std::to_string(row), "enabled", "false"));
      fis << RuleRow(block.rules[r], engine, where) << "\n";
    }
  }
  if (!trailer.empty()) {
    fis << "\n";
    for (const std::string& t : trailer) fis << kTrailer << " " << t << "\n";
  }
  return fis.str();
}

}  // namespace flctune::core
