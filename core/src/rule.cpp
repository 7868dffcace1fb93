// The one rule grammar of flctune: a recursive-descent parser and printer
// for rule text, shared by FLL, FCL and JSON (RuleSyntax holds the only
// differences: keyword case and commas between conclusions).
#include "flctune/core/rule.hpp"

#include <cctype>
#include <stdexcept>
#include <string>
#include <vector>

#include "flctune/core/norms.hpp"
#include "flctune/core/numbers.hpp"

namespace flctune::core {
namespace {

std::vector<std::string> Tokenize(const std::string& text, const RuleSyntax& syntax) {
  std::vector<std::string> tokens;
  std::string current;
  auto flush = [&] {
    if (!current.empty()) tokens.push_back(current);
    current.clear();
  };
  for (char c : text) {
    if (std::isspace(static_cast<unsigned char>(c))) {
      flush();
    } else if (c == '(' || c == ')' || (c == ',' && syntax.comma_between_conclusions)) {
      flush();
      tokens.emplace_back(1, c);
    } else {
      current += c;
    }
  }
  flush();
  return tokens;
}

std::string Show(const std::string& token) {
  if (token.empty()) return "end of rule";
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

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}
std::string Upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

std::string TermList(const std::vector<Term>& terms) {
  std::string out;
  for (std::size_t i = 0; i < terms.size() && i < 8; ++i) out += (i ? ", " : "") + terms[i].name;
  if (terms.size() > 8) out += ", ...";
  return out;
}

int FindTerm(const std::vector<Term>& terms, const std::string& name) {
  for (std::size_t i = 0; i < terms.size(); ++i) {
    if (terms[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

class Parser {
 public:
  Parser(const Engine& engine, std::vector<std::string> tokens, const RuleSyntax& syntax)
      : engine_(engine), tokens_(std::move(tokens)), syntax_(syntax) {}

  Rule ParseWhole() {
    Rule rule;
    Expect("if");
    rule.antecedent.root = ParseOr(&rule.antecedent, 0);
    Expect("then");
    rule.consequent.push_back(ParseConclusion());
    while (AtKeyword("and") || (syntax_.comma_between_conclusions && Peek() == ",")) {
      Next();
      rule.consequent.push_back(ParseConclusion());
    }
    if (AtKeyword("with")) {
      Next();
      const std::string token = Next();
      const std::optional<double> w = ParseNumber(token);
      if (!w) throw std::invalid_argument("expected a weight (number) after 'with', found " + Show(token));
      if (!(*w >= 0.0 && *w <= 1.0)) throw std::invalid_argument("rule weight " + FormatNumber(*w) + " must be in [0, 1]");
      rule.weight = *w;
    }
    if (!AtEnd()) throw std::invalid_argument("expected end of rule, found " + Show(Peek()));
    return rule;
  }

 private:
  const std::string& Peek() const {
    static const std::string kEnd;
    return position_ < tokens_.size() ? tokens_[position_] : kEnd;
  }
  bool AtEnd() const { return position_ >= tokens_.size(); }
  bool AtKeyword(const char* keyword) const { return IsKeyword(Peek(), keyword); }
  bool IsKeyword(const std::string& token, const char* keyword) const {
    return syntax_.any_case_keywords ? Lower(token) == keyword : token == keyword;
  }
  std::string Next() {
    std::string t = Peek();
    if (!AtEnd()) ++position_;
    return t;
  }
  void Expect(const char* keyword) {
    const std::string t = Next();
    if (!IsKeyword(t, keyword)) throw std::invalid_argument(std::string("expected '") + keyword + "', found " + Show(t));
  }

  static int Add(Antecedent* a, ExpressionNode node) {
    a->nodes.push_back(std::move(node));
    return static_cast<int>(a->nodes.size()) - 1;
  }

  int ParseOr(Antecedent* a, int depth) {
    int left = ParseAnd(a, depth);
    while (AtKeyword("or")) {
      Next();
      const int right = ParseAnd(a, depth);
      ExpressionNode node;
      node.kind = ExpressionNode::Kind::kOr;
      node.left = left;
      node.right = right;
      left = Add(a, std::move(node));
    }
    return left;
  }

  int ParseAnd(Antecedent* a, int depth) {
    int left = ParsePrimary(a, depth);
    while (AtKeyword("and")) {
      Next();
      const int right = ParsePrimary(a, depth);
      ExpressionNode node;
      node.kind = ExpressionNode::Kind::kAnd;
      node.left = left;
      node.right = right;
      left = Add(a, std::move(node));
    }
    return left;
  }

  int ParsePrimary(Antecedent* a, int depth) {
    if (Peek() == "(") {
      if (depth >= kMaxRuleNesting) {
        throw std::invalid_argument("parentheses nested deeper than " + std::to_string(kMaxRuleNesting));
      }
      Next();
      const int inner = ParseOr(a, depth + 1);
      if (Peek() != ")") throw std::invalid_argument("expected ')', found " + Show(Peek()));
      Next();
      return inner;
    }
    ExpressionNode node;
    node.kind = ExpressionNode::Kind::kProposition;
    node.proposition = ParseProposition();
    return Add(a, std::move(node));
  }

  Proposition ParseProposition() {
    const std::string name = Next();
    if (name.empty() || name == "(" || name == ")" || IsKeyword(name, "then")) {
      throw std::invalid_argument("expected a variable, found " + Show(name));
    }
    Proposition p;
    const int input = engine_.FindInput(name);
    const int output = engine_.FindOutput(name);
    if (input >= 0) {
      p.variable = {VariableRef::Role::kInput, input};
    } else if (output >= 0) {
      p.variable = {VariableRef::Role::kOutput, output};
    } else {
      throw std::invalid_argument("unknown variable " + Show(name));
    }
    Expect("is");
    const bool is_input = p.variable.role == VariableRef::Role::kInput;
    const std::vector<Term>& terms = is_input ? engine_.inputs[input].terms : engine_.outputs[output].terms;
    ReadHedgesAndTerm(terms, name, /*allow_any=*/true, &p.hedges, &p.term);
    return p;
  }

  Conclusion ParseConclusion() {
    const std::string name = Next();
    const int output = engine_.FindOutput(name);
    if (output < 0) {
      if (engine_.FindInput(name) >= 0) {
        throw std::invalid_argument("expected an output variable, found input " + Show(name));
      }
      throw std::invalid_argument("unknown output variable " + Show(name));
    }
    Expect("is");
    Conclusion c;
    c.output = output;
    ReadHedgesAndTerm(engine_.outputs[output].terms, name, /*allow_any=*/false, &c.hedges, &c.term);
    return c;
  }

  // A hedge word is a hedge (as in fuzzylite), so a term named like a hedge
  // could never be named in a rule: it is refused here, in every format, with
  // the reason (and by Engine::Validate for engines built in code).
  void ReadHedgesAndTerm(const std::vector<Term>& terms, const std::string& variable, bool allow_any,
                         std::vector<Hedge>* hedges, int* term) {
    for (;;) {
      const std::string token = Next();
      const std::optional<Hedge> hedge = HedgeFromString(syntax_.any_case_keywords ? Lower(token) : token);
      if (hedge) {
        const int clash = FindTerm(terms, token);
        if (clash >= 0) {
          throw std::invalid_argument("term '" + token + "' of variable '" + variable +
                                      "' is named like a hedge; rename it (hedges: not, very, somewhat, extremely, "
                                      "seldom, any)");
        }
        if (*hedge == Hedge::kAny) {
          if (!allow_any) throw std::invalid_argument("hedge 'any' is not allowed in a conclusion");
          hedges->push_back(*hedge);
          *term = -1;
          return;
        }
        hedges->push_back(*hedge);
        continue;
      }
      const int t = FindTerm(terms, token);
      if (t < 0) {
        throw std::invalid_argument("unknown term " + Show(token) + " of variable '" + variable + "' (" +
                                    TermList(terms) + ")");
      }
      *term = t;
      return;
    }
  }

  const Engine& engine_;
  std::vector<std::string> tokens_;
  RuleSyntax syntax_;
  std::size_t position_ = 0;
};

std::string VariableName(const Engine& e, const VariableRef& v) {
  if (v.role == VariableRef::Role::kInput) {
    return v.index >= 0 && v.index < static_cast<int>(e.inputs.size()) ? e.inputs[v.index].name : "?";
  }
  return v.index >= 0 && v.index < static_cast<int>(e.outputs.size()) ? e.outputs[v.index].name : "?";
}

template <typename Variable>
std::string TermName(const std::vector<Variable>& vars, int var, int term) {
  if (var < 0 || var >= static_cast<int>(vars.size())) return "?";
  const auto& terms = vars[var].terms;
  return term >= 0 && term < static_cast<int>(terms.size()) ? terms[term].name : "?";
}

class Printer {
 public:
  Printer(const Engine& e, const RuleSyntax& syntax) : e_(e), upper_(syntax.upper_keywords) {}

  std::string Word(const char* w) const { return upper_ ? Upper(w) : std::string(w); }

  std::string HedgeText(const std::vector<Hedge>& hedges) const {
    std::string out;
    for (Hedge h : hedges) out += Word(ToString(h)) + " ";
    return out;
  }

  // Prints node `i`; `parent` is the operator above it and `right` whether
  // it is the right operand, to decide on parentheses.
  std::string Node(const Antecedent& a, int i, ExpressionNode::Kind parent, bool right, int depth) const {
    if (i < 0 || i >= static_cast<int>(a.nodes.size()) || depth > static_cast<int>(a.nodes.size())) return "?";
    const ExpressionNode& n = a.nodes[i];
    if (n.kind == ExpressionNode::Kind::kProposition) {
      const Proposition& p = n.proposition;
      std::string out = VariableName(e_, p.variable) + " " + Word("is") + " " + HedgeText(p.hedges);
      if (!p.hedges.empty() && p.hedges.back() == Hedge::kAny) {
        out.pop_back();  // trailing space after "any"
        return out;
      }
      out += p.variable.role == VariableRef::Role::kInput ? TermName(e_.inputs, p.variable.index, p.term)
                                                          : TermName(e_.outputs, p.variable.index, p.term);
      return out;
    }
    const char* op = n.kind == ExpressionNode::Kind::kAnd ? "and" : "or";
    std::string out = Node(a, n.left, n.kind, false, depth + 1) + " " + Word(op) + " " +
                      Node(a, n.right, n.kind, true, depth + 1);
    // Parenthesise an "or" under an "and", and a right operand of the same
    // operator (the parser is left-associative).
    const bool needs = (parent == ExpressionNode::Kind::kAnd && n.kind == ExpressionNode::Kind::kOr) ||
                       (right && parent == n.kind);
    return needs ? "(" + out + ")" : out;
  }

  std::string Rule(const core::Rule& rule) const {
    std::string out = Word("if") + " " + Antecedent(rule.antecedent) + " " + Word("then") + " ";
    for (std::size_t i = 0; i < rule.consequent.size(); ++i) {
      const Conclusion& c = rule.consequent[i];
      if (i) out += " " + Word("and") + " ";
      const std::string name =
          c.output >= 0 && c.output < static_cast<int>(e_.outputs.size()) ? e_.outputs[c.output].name : "?";
      out += name + " " + Word("is") + " " + HedgeText(c.hedges) + TermName(e_.outputs, c.output, c.term);
    }
    if (rule.weight != 1.0) out += " " + Word("with") + " " + FormatNumber(rule.weight);
    return out;
  }

  std::string Antecedent(const core::Antecedent& a) const {
    return Node(a, a.root, ExpressionNode::Kind::kProposition, false, 0);
  }

 private:
  const Engine& e_;
  bool upper_;
};

}  // namespace

Rule ParseRule(const Engine& engine, const std::string& text, const RuleSyntax& syntax) {
  Parser parser(engine, Tokenize(text, syntax), syntax);
  return parser.ParseWhole();
}

std::string FormatAntecedent(const Engine& engine, const Antecedent& antecedent) {
  return Printer(engine, RuleSyntax{}).Antecedent(antecedent);
}

std::string FormatRule(const Engine& engine, const Rule& rule, const RuleSyntax& syntax) {
  return Printer(engine, syntax).Rule(rule);
}

bool IsHedgeName(const std::string& name) { return HedgeFromString(Lower(name)).has_value(); }

}  // namespace flctune::core
