#include "formats_common.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <system_error>

#include "flctune/core/error.hpp"
#include "flctune/core/formats.hpp"
#include "flctune/core/norms.hpp"

namespace flctune::core::formats_detail {

// ---- text -----------------------------------------------------------------

std::string Trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return std::string(s.substr(b, e - b));
}

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string Upper(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

bool IEquals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) {
      return false;
    }
  }
  return true;
}

std::vector<std::string> SplitWords(std::string_view s) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    std::size_t b = i;
    while (i < s.size() && !std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    if (i > b) out.emplace_back(s.substr(b, i - b));
  }
  return out;
}

std::string Quote(std::string_view s) {
  if (s.empty()) return "end of line";
  constexpr std::size_t kMax = 40;
  std::string out = "'";
  for (std::size_t i = 0; i < s.size() && i < kMax; ++i) {
    unsigned char c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      static const char* kHex = "0123456789abcdef";
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  if (s.size() > kMax) out += "...";
  return out + "'";
}

static bool IsNameChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.';
}

std::string ValidName(std::string_view s) {
  std::string out;
  for (char c : s) {
    if (IsNameChar(c)) out += c;
  }
  return out.empty() ? std::string("unnamed") : out;
}

bool IsValidName(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (!IsNameChar(c)) return false;
  }
  return true;
}

// ---- numbers --------------------------------------------------------------

double ParseNumber(std::string_view s) {
  std::string_view body = s;
  bool negative = false;
  if (!body.empty() && (body[0] == '+' || body[0] == '-')) {
    negative = body[0] == '-';
    body.remove_prefix(1);
  }
  if (IEquals(body, "nan")) return std::numeric_limits<double>::quiet_NaN();
  if (IEquals(body, "inf") || IEquals(body, "infinity")) {
    return negative ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
  }
  // Only plain decimal/exponent digits: from_chars would also take "nan(...)"
  // or hex-looking text in some modes, and a second sign must not pass.
  bool digits = false;
  for (char c : body) {
    if (std::isdigit(static_cast<unsigned char>(c))) {
      digits = true;
    } else if (c != '.' && c != 'e' && c != 'E' && c != '+' && c != '-') {
      throw std::invalid_argument("expected a number, found " + Quote(s));
    }
  }
  if (!digits || body.empty() || body[0] == '+' || body[0] == '-') {
    throw std::invalid_argument("expected a number, found " + Quote(s));
  }
  double value = 0.0;
  auto result = std::from_chars(body.data(), body.data() + body.size(), value, std::chars_format::general);
  if (result.ec == std::errc::result_out_of_range) {
    throw std::invalid_argument("number " + Quote(s) + " does not fit a double (range about 1e-308 to 1e308)");
  }
  if (result.ec != std::errc() || result.ptr != body.data() + body.size()) {
    throw std::invalid_argument("expected a number, found " + Quote(s));
  }
  return negative ? -value : value;
}

std::string FormatNumber(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buffer[64];
  auto result = std::to_chars(buffer, buffer + sizeof(buffer), x);
  return std::string(buffer, result.ptr);
}

// ---- names ----------------------------------------------------------------
// The spellings are core-engine's tables in norms.hpp (one source for FLL,
// FIS annotations, FCL class names and JSON).

std::string TermKindName(TermKind k) { return ToString(k); }
std::optional<TermKind> TermKindFromName(std::string_view n) { return TermKindFromString(n); }
std::string TNormName(TNorm n) { return ToString(n); }
std::optional<TNorm> TNormFromName(std::string_view n) { return TNormFromString(n); }
std::string SNormName(SNorm n) { return ToString(n); }
std::optional<SNorm> SNormFromName(std::string_view n) { return SNormFromString(n); }
std::string DefuzzifierName(DefuzzifierKind k) { return ToString(k); }
std::optional<DefuzzifierKind> DefuzzifierFromName(std::string_view n) { return DefuzzifierKindFromString(n); }
std::string WeightedTypeName(WeightedType t) { return ToString(t); }
std::optional<WeightedType> WeightedTypeFromName(std::string_view n) { return WeightedTypeFromString(n); }
std::string ActivationName(ActivationKind k) { return ToString(k); }
std::optional<ActivationKind> ActivationFromName(std::string_view n) { return ActivationKindFromString(n); }
std::string ComparisonName(Comparison c) { return ToString(c); }
std::optional<Comparison> ComparisonFromName(std::string_view n) { return ComparisonFromString(n); }
std::string HedgeName(Hedge h) { return ToString(h); }
std::optional<Hedge> HedgeFromName(std::string_view n) { return HedgeFromString(Lower(n)); }


std::string FormatDefuzzifier(const Defuzzifier& d) {
  std::string out = DefuzzifierName(d.kind);
  if (IsIntegral(d.kind)) out += " " + std::to_string(d.resolution);
  if (d.kind == DefuzzifierKind::kWeightedAverage || d.kind == DefuzzifierKind::kWeightedSum) {
    out += " " + WeightedTypeName(d.type);
  }
  return out;
}

static int ParseCount(const std::string& word, const char* what) {
  double v = ParseNumber(word);
  if (!(v >= 1 && v <= 1e9) || v != std::floor(v)) {
    throw std::invalid_argument(std::string("expected a positive integer ") + what + ", found " + Quote(word));
  }
  return static_cast<int>(v);
}

Defuzzifier ParseDefuzzifier(std::string_view text) {
  std::vector<std::string> w = SplitWords(text);
  if (w.empty()) throw std::invalid_argument("expected a defuzzifier, found end of line");
  Defuzzifier d;
  auto kind = DefuzzifierFromName(w[0]);
  if (!kind) throw std::invalid_argument("unknown defuzzifier " + Quote(w[0]));
  d.kind = *kind;
  if (IsIntegral(d.kind)) {
    if (w.size() > 2) throw std::invalid_argument("expected '" + w[0] + " resolution', found " + Quote(text));
    if (w.size() == 2) d.resolution = ParseCount(w[1], "resolution");
  } else if (d.kind == DefuzzifierKind::kNone) {
    if (w.size() > 1) throw std::invalid_argument("expected nothing after 'none', found " + Quote(w[1]));
  } else {
    if (w.size() > 2) throw std::invalid_argument("expected '" + w[0] + " type', found " + Quote(text));
    if (w.size() == 2) {
      auto type = WeightedTypeFromName(w[1]);
      if (!type) throw std::invalid_argument("unknown weighted type " + Quote(w[1]) + " (Automatic, TakagiSugeno, Tsukamoto)");
      d.type = *type;
    }
  }
  return d;
}

std::string FormatActivation(const Activation& a) {
  std::string out = ActivationName(a.kind);
  switch (a.kind) {
    case ActivationKind::kFirst:
    case ActivationKind::kLast:
      out += " " + std::to_string(a.count) + " " + FormatNumber(a.threshold);
      break;
    case ActivationKind::kThreshold:
      out += " " + ComparisonName(a.comparison) + " " + FormatNumber(a.threshold);
      break;
    case ActivationKind::kHighest:
    case ActivationKind::kLowest:
      out += " " + std::to_string(a.count);
      break;
    default:
      break;
  }
  return out;
}

Activation ParseActivation(std::string_view text) {
  std::vector<std::string> w = SplitWords(text);
  if (w.empty()) throw std::invalid_argument("expected an activation, found end of line");
  Activation a;
  auto kind = ActivationFromName(w[0]);
  if (!kind) throw std::invalid_argument("unknown activation " + Quote(w[0]));
  a.kind = *kind;
  std::size_t max_words = 1;
  switch (a.kind) {
    case ActivationKind::kFirst:
    case ActivationKind::kLast:
      max_words = 3;
      if (w.size() > 1) a.count = ParseCount(w[1], "count");
      if (w.size() > 2) a.threshold = ParseNumber(w[2]);
      break;
    case ActivationKind::kThreshold:
      max_words = 3;
      if (w.size() > 1) {
        auto c = ComparisonFromName(w[1]);
        if (!c) throw std::invalid_argument("unknown comparison " + Quote(w[1]) + " (<, <=, ==, !=, >=, >)");
        a.comparison = *c;
      }
      if (w.size() > 2) a.threshold = ParseNumber(w[2]);
      break;
    case ActivationKind::kHighest:
    case ActivationKind::kLowest:
      max_words = 2;
      if (w.size() > 1) a.count = ParseCount(w[1], "count");
      break;
    default:
      break;
  }
  if (w.size() > max_words) {
    throw std::invalid_argument("too many parameters for activation " + w[0] + ": " + Quote(text));
  }
  if (std::isnan(a.threshold)) throw std::invalid_argument("activation threshold is nan");
  return a;
}

// ---- terms ------------------------------------------------------------------

static int FixedArity(TermKind k) {
  switch (k) {
    case TermKind::kTriangle: case TermKind::kBell: return 3;
    case TermKind::kTrapezoid: case TermKind::kGaussianProduct: case TermKind::kSigmoidDifference:
    case TermKind::kSigmoidProduct: case TermKind::kPiShape: return 4;
    case TermKind::kConstant: return 1;
    case TermKind::kDiscrete: case TermKind::kLinear: return -1;
    default: return 2;
  }
}

Term MakeTerm(std::string name, TermKind kind, const std::vector<double>& values, int n_inputs) {
  Term t;
  t.name = std::move(name);
  t.kind = kind;
  const std::string kind_name = TermKindName(kind);
  const int n = static_cast<int>(values.size());
  if (kind == TermKind::kDiscrete) {
    if (n < 2) throw std::invalid_argument("Discrete takes pairs x y (at least one), found " + std::to_string(n) + " numbers");
    t.parameters.assign(values.begin(), values.begin() + (n - n % 2));
    if (n % 2 == 1) t.height = values.back();
  } else if (kind == TermKind::kLinear) {
    if (n != n_inputs + 1) {
      throw std::invalid_argument("Linear takes one coefficient per input variable plus a constant (" +
                                  std::to_string(n_inputs + 1) + "), found " + std::to_string(n));
    }
    t.parameters = values;
  } else if (kind == TermKind::kConstant) {
    if (n != 1) throw std::invalid_argument("Constant takes 1 parameter, found " + std::to_string(n));
    t.parameters = values;
  } else {
    const int arity = FixedArity(kind);
    if (n != arity && n != arity + 1) {
      throw std::invalid_argument(kind_name + " takes " + std::to_string(arity) + " parameters (" +
                                  std::to_string(arity + 1) + " with height), found " + std::to_string(n));
    }
    t.parameters.assign(values.begin(), values.begin() + arity);
    if (n == arity + 1) t.height = values.back();
  }
  for (std::size_t i = 0; i < t.parameters.size(); ++i) {
    // Binary's direction is +-inf by design; every other NaN/inf is a typo
    // or an overflow and must not reach the evaluator.
    const bool inf_ok = kind == TermKind::kBinary && i == 1;
    if (std::isnan(t.parameters[i]) || (!inf_ok && std::isinf(t.parameters[i]))) {
      throw std::invalid_argument(kind_name + " parameter " + std::to_string(i + 1) + " is " +
                                  FormatNumber(t.parameters[i]) + "; expected a finite number");
    }
  }
  if (!std::isfinite(t.height)) {
    throw std::invalid_argument(kind_name + " height is " + FormatNumber(t.height) + "; expected a finite number");
  }
  return t;
}

Term ParseTermText(std::string name, std::string_view text, int n_inputs) {
  const std::vector<std::string> words = SplitWords(text);
  const std::optional<TermKind> kind = words.empty() ? std::nullopt : TermKindFromName(words[0]);
  if (!kind) throw std::invalid_argument("expected a term 'Kind parameters...', found " + Quote(text));
  std::vector<double> values;
  for (std::size_t i = 1; i < words.size(); ++i) values.push_back(ParseNumber(words[i]));
  return MakeTerm(std::move(name), *kind, values, n_inputs);
}

std::vector<double> TermValuesWithHeight(const Term& t) {
  std::vector<double> v = t.parameters;
  if (t.height != 1.0 && t.kind != TermKind::kConstant && t.kind != TermKind::kLinear) v.push_back(t.height);
  return v;
}

// ---- rules ------------------------------------------------------------------

namespace {

struct Token {
  std::string text;
};

std::vector<std::string> Tokenize(std::string_view text) {
  std::vector<std::string> out;
  std::string current;
  auto flush = [&] {
    if (!current.empty()) out.push_back(std::move(current));
    current.clear();
  };
  for (char c : text) {
    if (std::isspace(static_cast<unsigned char>(c))) {
      flush();
    } else if (c == '(' || c == ')' || c == ',') {
      flush();
      out.emplace_back(1, c);
    } else {
      current += c;
    }
  }
  flush();
  return out;
}

class RuleParser {
 public:
  RuleParser(std::vector<std::string> tokens, const Engine& engine) : t_(std::move(tokens)), engine_(engine) {}

  Rule Parse() {
    Rule rule;
    Expect("if");
    rule.antecedent.root = ParseOr(rule.antecedent, 0);
    Expect("then");
    for (;;) {
      rule.consequent.push_back(ParseConclusion());
      if (AtKeyword("and") || At(",")) {
        ++pos_;
        continue;
      }
      break;
    }
    if (AtKeyword("with")) {
      ++pos_;
      if (pos_ >= t_.size()) throw std::invalid_argument("expected a weight after 'with', found end of line");
      rule.weight = ParseNumber(t_[pos_++]);
      if (!(rule.weight >= 0.0 && rule.weight <= 1.0)) {
        throw std::invalid_argument("rule weight " + FormatNumber(rule.weight) + " must be in [0, 1]");
      }
    }
    if (pos_ < t_.size()) throw std::invalid_argument("expected end of rule, found " + Quote(t_[pos_]));
    return rule;
  }

 private:
  bool At(const char* s) const { return pos_ < t_.size() && t_[pos_] == s; }
  bool AtKeyword(const char* s) const { return pos_ < t_.size() && IEquals(t_[pos_], s); }
  std::string Found() const { return pos_ < t_.size() ? Quote(t_[pos_]) : std::string("end of rule"); }
  void Expect(const char* keyword) {
    if (!AtKeyword(keyword)) throw std::invalid_argument(std::string("expected '") + keyword + "', found " + Found());
    ++pos_;
  }

  int Add(Antecedent& a, ExpressionNode node) {
    a.nodes.push_back(std::move(node));
    return static_cast<int>(a.nodes.size()) - 1;
  }

  int ParseOr(Antecedent& a, int depth) {
    int left = ParseAnd(a, depth);
    while (AtKeyword("or")) {
      ++pos_;
      int right = ParseAnd(a, depth);
      ExpressionNode n;
      n.kind = ExpressionNode::Kind::kOr;
      n.left = left;
      n.right = right;
      left = Add(a, n);
    }
    return left;
  }

  int ParseAnd(Antecedent& a, int depth) {
    int left = ParseFactor(a, depth);
    while (AtKeyword("and")) {
      ++pos_;
      int right = ParseFactor(a, depth);
      ExpressionNode n;
      n.kind = ExpressionNode::Kind::kAnd;
      n.left = left;
      n.right = right;
      left = Add(a, n);
    }
    return left;
  }

  int ParseFactor(Antecedent& a, int depth) {
    if (At("(")) {
      // Bounded so that "((((...". cannot exhaust the stack.
      if (depth > 100) throw std::invalid_argument("parentheses nested deeper than 100");
      ++pos_;
      int inner = ParseOr(a, depth + 1);
      if (!At(")")) throw std::invalid_argument("expected ')', found " + Found());
      ++pos_;
      return inner;
    }
    ExpressionNode n;
    n.kind = ExpressionNode::Kind::kProposition;
    n.proposition = ParseProposition();
    return Add(a, n);
  }

  Proposition ParseProposition() {
    if (pos_ >= t_.size()) throw std::invalid_argument("expected a variable, found end of rule");
    const std::string& name = t_[pos_];
    Proposition p;
    int index = engine_.FindInput(name);
    const std::vector<Term>* terms = nullptr;
    if (index >= 0) {
      p.variable.role = VariableRef::Role::kInput;
      terms = &engine_.inputs[static_cast<std::size_t>(index)].terms;
    } else if ((index = engine_.FindOutput(name)) >= 0) {
      p.variable.role = VariableRef::Role::kOutput;
      terms = &engine_.outputs[static_cast<std::size_t>(index)].terms;
    } else {
      throw std::invalid_argument("unknown variable " + Quote(name));
    }
    p.variable.index = index;
    ++pos_;
    Expect("is");
    p.term = ParseHedgesAndTerm(*terms, name, p.hedges, true);
    return p;
  }

  Conclusion ParseConclusion() {
    if (pos_ >= t_.size()) throw std::invalid_argument("expected an output variable, found end of rule");
    const std::string& name = t_[pos_];
    Conclusion c;
    c.output = engine_.FindOutput(name);
    if (c.output < 0) {
      throw std::invalid_argument((engine_.FindInput(name) >= 0 ? "expected an output variable, found input " : "unknown output variable ") +
                                  Quote(name));
    }
    ++pos_;
    Expect("is");
    c.term = ParseHedgesAndTerm(engine_.outputs[static_cast<std::size_t>(c.output)].terms, name, c.hedges, false);
    return c;
  }

  int ParseHedgesAndTerm(const std::vector<Term>& terms, const std::string& variable, std::vector<Hedge>& hedges,
                         bool allow_any) {
    for (;;) {
      if (pos_ >= t_.size()) throw std::invalid_argument("expected a term of " + Quote(variable) + ", found end of rule");
      const std::string& word = t_[pos_];
      // A term may be named like a hedge; the name wins.
      for (std::size_t i = 0; i < terms.size(); ++i) {
        if (terms[i].name == word) {
          ++pos_;
          return static_cast<int>(i);
        }
      }
      auto hedge = HedgeFromName(word);
      if (!hedge) throw std::invalid_argument("unknown term " + Quote(word) + " of variable " + Quote(variable));
      ++pos_;
      hedges.push_back(*hedge);
      if (*hedge == Hedge::kAny) {
        if (!allow_any) throw std::invalid_argument("hedge 'any' is not allowed in a conclusion");
        return -1;
      }
    }
  }

  std::vector<std::string> t_;
  std::size_t pos_ = 0;
  const Engine& engine_;
};

std::string Keyword(const char* k, bool upper) { return upper ? Upper(k) : std::string(k); }

std::string VariableName(const VariableRef& v, const Engine& e) {
  if (v.index < 0) return "?";
  const auto i = static_cast<std::size_t>(v.index);
  if (v.role == VariableRef::Role::kInput) return i < e.inputs.size() ? e.inputs[i].name : "?";
  return i < e.outputs.size() ? e.outputs[i].name : "?";
}

const std::vector<Term>* VariableTerms(const VariableRef& v, const Engine& e) {
  if (v.index < 0) return nullptr;
  const auto i = static_cast<std::size_t>(v.index);
  if (v.role == VariableRef::Role::kInput) return i < e.inputs.size() ? &e.inputs[i].terms : nullptr;
  return i < e.outputs.size() ? &e.outputs[i].terms : nullptr;
}

std::string HedgesAndTerm(const std::vector<Hedge>& hedges, int term, const std::vector<Term>* terms, bool upper) {
  std::string out;
  for (Hedge h : hedges) {
    out += (upper ? Upper(HedgeName(h)) : HedgeName(h));
    out += ' ';
  }
  if (term >= 0) {
    out += (terms && static_cast<std::size_t>(term) < terms->size()) ? (*terms)[static_cast<std::size_t>(term)].name
                                                                       : std::string("?");
  } else if (!out.empty()) {
    out.pop_back();
  }
  return out;
}

void FormatNode(const Antecedent& a, int index, const Engine& e, bool upper, int depth, std::string& out) {
  if (index < 0 || static_cast<std::size_t>(index) >= a.nodes.size() || depth > 10000) {
    out += "?";
    return;
  }
  const ExpressionNode& n = a.nodes[static_cast<std::size_t>(index)];
  if (n.kind == ExpressionNode::Kind::kProposition) {
    out += VariableName(n.proposition.variable, e) + " " + Keyword("is", upper) + " " +
           HedgesAndTerm(n.proposition.hedges, n.proposition.term, VariableTerms(n.proposition.variable, e), upper);
    return;
  }
  auto kind_of = [&](int i) {
    return (i >= 0 && static_cast<std::size_t>(i) < a.nodes.size()) ? a.nodes[static_cast<std::size_t>(i)].kind
                                                                     : ExpressionNode::Kind::kProposition;
  };
  const bool is_and = n.kind == ExpressionNode::Kind::kAnd;
  // Parenthesise what the left-associative, and-before-or parser would
  // otherwise read differently, so the tree itself round-trips.
  const bool left_paren = is_and && kind_of(n.left) == ExpressionNode::Kind::kOr;
  const bool right_paren = kind_of(n.right) == n.kind || (is_and && kind_of(n.right) == ExpressionNode::Kind::kOr);
  if (left_paren) out += "(";
  FormatNode(a, n.left, e, upper, depth + 1, out);
  if (left_paren) out += ")";
  out += " " + Keyword(is_and ? "and" : "or", upper) + " ";
  if (right_paren) out += "(";
  FormatNode(a, n.right, e, upper, depth + 1, out);
  if (right_paren) out += ")";
}

}  // namespace

Rule ParseRuleText(std::string_view text, const Engine& engine) {
  return RuleParser(Tokenize(text), engine).Parse();
}

std::string FormatRuleText(const Rule& rule, const Engine& engine, bool upper) {
  std::string out = Keyword("if", upper) + " ";
  FormatNode(rule.antecedent, rule.antecedent.root, engine, upper, 0, out);
  out += " " + Keyword("then", upper) + " ";
  for (std::size_t i = 0; i < rule.consequent.size(); ++i) {
    const Conclusion& c = rule.consequent[i];
    if (i > 0) out += " " + Keyword("and", upper) + " ";
    const bool ok = c.output >= 0 && static_cast<std::size_t>(c.output) < engine.outputs.size();
    const OutputVariable* o = ok ? &engine.outputs[static_cast<std::size_t>(c.output)] : nullptr;
    out += (o ? o->name : std::string("?")) + " " + Keyword("is", upper) + " " +
           HedgesAndTerm(c.hedges, c.term, o ? &o->terms : nullptr, upper);
  }
  if (rule.weight != 1.0) out += " " + Keyword("with", upper) + " " + FormatNumber(rule.weight);
  return out;
}

void ValidateOrThrow(const Engine& engine, const std::string& source_name) {
  std::vector<std::string> problems = RuleSetProblems(engine);
  if (problems.empty()) return;
  // Every problem at once, so a user fixes the file in one pass.
  std::string message = "invalid engine (" + std::to_string(problems.size()) + " problem" +
                        (problems.size() == 1 ? "" : "s") + "): " + problems.front();
  for (std::size_t i = 1; i < problems.size(); ++i) message += "; " + problems[i];
  throw ParseError(source_name, 0, message);
}

}  // namespace flctune::core::formats_detail
