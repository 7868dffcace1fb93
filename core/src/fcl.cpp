#include "flctune/core/fcl.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "flctune/base/error.hpp"
#include "flctune/core/rule.hpp"
#include "formats_common.hpp"

namespace flctune::core {

using namespace formats_detail;

namespace {

constexpr const char* kAnnotation = "//flctune";

struct Statement {
  int line = 0;
  std::string text;       // trimmed, no ';'
  bool annotation = false;
  std::string key, value;  // annotation
};

struct NameValue {
  const char* fcl;
  int value;
};

constexpr NameValue kTNorms[] = {
    {"MIN", static_cast<int>(TNorm::kMinimum)},           {"PROD", static_cast<int>(TNorm::kAlgebraicProduct)},
    {"BDIF", static_cast<int>(TNorm::kBoundedDifference)}, {"DPROD", static_cast<int>(TNorm::kDrasticProduct)},
    {"EPROD", static_cast<int>(TNorm::kEinsteinProduct)},  {"HPROD", static_cast<int>(TNorm::kHamacherProduct)},
    {"NMIN", static_cast<int>(TNorm::kNilpotentMinimum)},
};
constexpr NameValue kSNorms[] = {
    {"MAX", static_cast<int>(SNorm::kMaximum)},          {"ASUM", static_cast<int>(SNorm::kAlgebraicSum)},
    {"PROBOR", static_cast<int>(SNorm::kAlgebraicSum)},  {"BSUM", static_cast<int>(SNorm::kBoundedSum)},
    {"NSUM", static_cast<int>(SNorm::kNormalizedSum)},   {"DSUM", static_cast<int>(SNorm::kDrasticSum)},
    {"ESUM", static_cast<int>(SNorm::kEinsteinSum)},     {"HSUM", static_cast<int>(SNorm::kHamacherSum)},
    {"NMAX", static_cast<int>(SNorm::kNilpotentMaximum)}, {"SUM", static_cast<int>(SNorm::kUnboundedSum)},
};
constexpr NameValue kDefuzzifiers[] = {
    {"COG", static_cast<int>(DefuzzifierKind::kCentroid)},
    {"COA", static_cast<int>(DefuzzifierKind::kBisector)},
    {"MM", static_cast<int>(DefuzzifierKind::kMeanOfMaximum)},
    {"LM", static_cast<int>(DefuzzifierKind::kSmallestOfMaximum)},
    {"RM", static_cast<int>(DefuzzifierKind::kLargestOfMaximum)},
    {"COGS", static_cast<int>(DefuzzifierKind::kWeightedAverage)},
    {"COGSS", static_cast<int>(DefuzzifierKind::kWeightedSum)},
    {"NONE", static_cast<int>(DefuzzifierKind::kNone)},
};

template <std::size_t N>
std::optional<int> Lookup(const NameValue (&table)[N], const std::string& name) {
  for (const auto& e : table) {
    if (IEquals(name, e.fcl)) return e.value;
  }
  return std::nullopt;
}

template <std::size_t N>
std::string NameOf(const NameValue (&table)[N], int value) {
  for (const auto& e : table) {
    if (e.value == value) return e.fcl;
  }
  return "NONE";
}

// Removes (* *) and /* */ comments, keeping newlines so line numbers hold.
std::string StripBlockComments(const std::string& text, int& unterminated_line) {
  std::string out;
  out.reserve(text.size());
  int line = 1;
  unterminated_line = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    const bool starts = i + 1 < text.size() && ((c == '(' && text[i + 1] == '*') || (c == '/' && text[i + 1] == '*'));
    if (!starts) {
      if (c == '\n') ++line;
      out += c;
      continue;
    }
    const char close_first = c == '(' ? '*' : '*';
    const char close_second = c == '(' ? ')' : '/';
    const int start_line = line;
    i += 2;
    bool closed = false;
    for (; i < text.size(); ++i) {
      if (text[i] == '\n') {
        ++line;
        out += '\n';
      } else if (text[i] == close_first && i + 1 < text.size() && text[i + 1] == close_second) {
        ++i;
        closed = true;
        break;
      }
    }
    if (!closed) {
      unterminated_line = start_line;
      return out;
    }
    out += ' ';
  }
  return out;
}

// De Morgan duals (fuzzylite's T-norm/S-norm pairs).
SNorm DualOf(TNorm t) {
  switch (t) {
    case TNorm::kMinimum: return SNorm::kMaximum;
    case TNorm::kAlgebraicProduct: return SNorm::kAlgebraicSum;
    case TNorm::kBoundedDifference: return SNorm::kBoundedSum;
    case TNorm::kDrasticProduct: return SNorm::kDrasticSum;
    case TNorm::kEinsteinProduct: return SNorm::kEinsteinSum;
    case TNorm::kHamacherProduct: return SNorm::kHamacherSum;
    case TNorm::kNilpotentMinimum: return SNorm::kNilpotentMaximum;
  }
  return SNorm::kMaximum;
}

TNorm DualOf(SNorm s) {
  switch (s) {
    case SNorm::kAlgebraicSum: return TNorm::kAlgebraicProduct;
    case SNorm::kBoundedSum: return TNorm::kBoundedDifference;
    case SNorm::kDrasticSum: return TNorm::kDrasticProduct;
    case SNorm::kEinsteinSum: return TNorm::kEinsteinProduct;
    case SNorm::kHamacherSum: return TNorm::kHamacherProduct;
    case SNorm::kNilpotentMaximum: return TNorm::kNilpotentMinimum;
    default: return TNorm::kMinimum;
  }
}

class FclReader {
 public:
  FclReader(const std::string& text, const std::string& source) : text_(text), source_(source) {}

  Engine Read() {
    Split();
    if (statements_.empty()) Fail(0, "expected FUNCTION_BLOCK, found an empty file");
    std::size_t i = 0;
    // FUNCTION_BLOCK is optional in practice (fuzzylite accepts files without it).
    bool saw_function_block = false, saw_end = false;
    while (i < statements_.size()) {
      const Statement& s = statements_[i];
      if (s.annotation) {
        ApplyEngineAnnotation(s);
        ++i;
        continue;
      }
      std::vector<std::string> w = SplitWords(s.text);
      const std::string head = Upper(w[0]);
      if (saw_end) Fail(s.line, "expected end of file after END_FUNCTION_BLOCK, found " + Quote(s.text));
      if (head == "FUNCTION_BLOCK") {
        if (saw_function_block) Fail(s.line, "expected one FUNCTION_BLOCK, found a second");
        saw_function_block = true;
        // The name is the rest of the statement after the keyword (searched
        // past it: "FUNCTION_BLOCK LOCK" must not find "LOCK" inside the keyword).
        const std::size_t after_keyword = s.text.find(w[0]) + w[0].size();
        engine_.name = w.size() > 1 ? Trim(s.text.substr(s.text.find(w[1], after_keyword))) : std::string();
        ++i;
      } else if (head == "END_FUNCTION_BLOCK") {
        saw_end = true;
        ++i;
      } else if (head == "VAR_INPUT" || head == "VAR_OUTPUT") {
        i = ReadVar(i, head == "VAR_INPUT");
      } else if (head == "FUZZIFY") {
        i = ReadFuzzify(i);
      } else if (head == "DEFUZZIFY") {
        i = ReadDefuzzify(i);
      } else if (head == "RULEBLOCK") {
        i = ReadRuleBlock(i);
      } else {
        Fail(s.line, "expected VAR_INPUT, VAR_OUTPUT, FUZZIFY, DEFUZZIFY, RULEBLOCK or END_FUNCTION_BLOCK, found " +
                         Quote(w[0]));
      }
    }
    if (saw_function_block && !saw_end) Fail(last_line_, "expected END_FUNCTION_BLOCK, found end of file (truncated?)");
    Finish();
    ValidateOrThrow(engine_, source_);
    return std::move(engine_);
  }

 private:
  [[noreturn]] void Fail(int line, const std::string& message) const { throw ParseError(source_, line, message); }

  void Split() {
    int unterminated = 0;
    std::string text = StripBlockComments(text_, unterminated);
    if (unterminated) Fail(unterminated, "expected the end of this comment, found end of file");
    std::istringstream in(text);
    std::string raw;
    int number = 0;
    while (std::getline(in, raw)) {
      ++number;
      last_line_ = number;
      std::string trimmed = Trim(raw);
      if (trimmed.rfind(kAnnotation, 0) == 0) {
        std::string body = Trim(trimmed.substr(std::string(kAnnotation).size()));
        std::size_t colon = body.find(':');
        if (colon == std::string::npos) Fail(number, "expected '//flctune key: value', found " + Quote(trimmed));
        Statement s;
        s.line = number;
        s.annotation = true;
        s.key = Trim(body.substr(0, colon));
        s.value = Trim(body.substr(colon + 1));
        statements_.push_back(s);
        continue;
      }
      std::size_t cut = std::min(raw.find("//"), raw.find('#'));
      if (cut != std::string::npos) raw.resize(cut);
      std::size_t start = 0;
      while (start <= raw.size()) {
        std::size_t semi = raw.find(';', start);
        std::string part = Trim(raw.substr(start, semi == std::string::npos ? std::string::npos : semi - start));
        if (!part.empty()) statements_.push_back(Statement{number, part, false, {}, {}});
        if (semi == std::string::npos) break;
        start = semi + 1;
      }
    }
  }

  // The index past the matching END_<tag>; fails on another opening block
  // or end of file (a truncated file).
  std::size_t BlockEnd(std::size_t begin, const std::string& end_tag) const {
    for (std::size_t i = begin + 1; i < statements_.size(); ++i) {
      if (statements_[i].annotation) continue;
      const std::string head = Upper(SplitWords(statements_[i].text)[0]);
      if (head == end_tag) return i;
      if (head == "VAR_INPUT" || head == "VAR_OUTPUT" || head == "FUZZIFY" || head == "DEFUZZIFY" ||
          head == "RULEBLOCK" || head == "END_FUNCTION_BLOCK" || head == "FUNCTION_BLOCK") {
        Fail(statements_[i].line, "expected " + end_tag + " before " + Quote(head));
      }
    }
    Fail(last_line_, "expected " + end_tag + " for the block opened on line " + std::to_string(statements_[begin].line) +
                         ", found end of file (truncated?)");
  }

  std::size_t ReadVar(std::size_t begin, bool input) {
    const std::string end_tag = "END_VAR";
    std::size_t end = BlockEnd(begin, end_tag);
    // "VAR_INPUT x : REAL" on the opening line is allowed too.
    std::vector<Statement> decls;
    {
      const Statement& open = statements_[begin];
      std::string rest = Trim(open.text.substr(SplitWords(open.text)[0].size()));
      if (!rest.empty()) decls.push_back(Statement{open.line, rest, false, {}, {}});
    }
    for (std::size_t i = begin + 1; i < end; ++i) {
      if (statements_[i].annotation) Fail(statements_[i].line, "annotations are not allowed inside VAR blocks");
      decls.push_back(statements_[i]);
    }
    for (const Statement& d : decls) {
      std::size_t colon = d.text.find(':');
      if (colon == std::string::npos) Fail(d.line, "expected 'name : REAL', found " + Quote(d.text));
      std::string name = Trim(d.text.substr(0, colon));
      std::string type = Trim(d.text.substr(colon + 1));
      std::size_t assign = type.find(":=");
      if (assign != std::string::npos) type = Trim(type.substr(0, assign));  // "x : REAL := 0" initial value ignored
      if (!IsValidName(name)) Fail(d.line, "expected a variable name, found " + Quote(name));
      if (!IEquals(type, "REAL")) Fail(d.line, "expected type REAL for " + Quote(name) + ", found " + Quote(type));
      if (engine_.FindInput(name) >= 0 || engine_.FindOutput(name) >= 0) {
        Fail(d.line, "variable " + Quote(name) + " is declared twice");
      }
      if (input) {
        InputVariable v;
        v.name = name;
        engine_.inputs.push_back(v);
        input_info_.emplace_back();
      } else {
        OutputVariable v;
        v.name = name;
        engine_.outputs.push_back(v);
        output_info_.emplace_back();
      }
    }
    return end + 1;
  }

  std::string BlockName(const Statement& s, const char* what) const {
    std::vector<std::string> w = SplitWords(s.text);
    if (w.size() != 2) Fail(s.line, std::string("expected '") + what + " <variable>', found " + Quote(s.text));
    return w[1];
  }

  // "KEY : VALUE" or "KEY := VALUE".
  std::string Value(const Statement& s, bool assign) const {
    const char* op = assign ? ":=" : ":";
    std::size_t at = s.text.find(op);
    if (at == std::string::npos) {
      Fail(s.line, std::string("expected '") + SplitWords(s.text)[0] + " " + op + " value', found " + Quote(s.text));
    }
    std::string v = Trim(s.text.substr(at + std::string(op).size()));
    if (!assign && !v.empty() && v[0] == '=') Fail(s.line, "expected ':' not ':=' in " + Quote(s.text));
    if (v.empty()) Fail(s.line, "expected a value after " + std::string(op) + ", found end of line");
    return v;
  }

  double Number(const std::string& s, int line) const {
    try {
      return ParseNumber(s);
    } catch (const std::invalid_argument& e) {
      Fail(line, e.what());
    }
  }

  bool Enabled(const Statement& s) const {
    std::string v = Value(s, false);
    if (IEquals(v, "TRUE")) return true;
    if (IEquals(v, "FALSE")) return false;
    Fail(s.line, "expected TRUE or FALSE, found " + Quote(v));
  }

  std::pair<double, double> Range(const Statement& s) const {
    std::string v = Value(s, true);
    std::string inner = v;
    if (inner.size() >= 2 && inner.front() == '(' && inner.back() == ')') inner = inner.substr(1, inner.size() - 2);
    std::size_t dots = inner.find("..");
    if (dots == std::string::npos) Fail(s.line, "expected RANGE := (minimum .. maximum), found " + Quote(v));
    double lo = Number(Trim(inner.substr(0, dots)), s.line);
    double hi = Number(Trim(inner.substr(dots + 2)), s.line);
    if (std::isnan(lo) || std::isnan(hi)) Fail(s.line, "RANGE must not be nan, found " + Quote(v));
    return {lo, hi};
  }

  Term ReadTerm(const Statement& s) const {
    std::string body = Trim(s.text.substr(SplitWords(s.text)[0].size()));
    std::size_t assign = body.find(":=");
    if (assign == std::string::npos) Fail(s.line, "expected 'TERM name := definition', found " + Quote(s.text));
    std::string name = Trim(body.substr(0, assign));
    std::string def = Trim(body.substr(assign + 2));
    if (!IsValidName(name)) Fail(s.line, "expected a term name, found " + Quote(name));
    if (def.empty()) Fail(s.line, "expected a definition for term " + Quote(name) + ", found end of line");
    TermKind kind;
    std::vector<double> values;
    if (def[0] == '(') {
      kind = TermKind::kDiscrete;
      // (x, y) (x, y) ...
      std::size_t i = 0;
      while (i < def.size()) {
        if (std::isspace(static_cast<unsigned char>(def[i]))) {
          ++i;
          continue;
        }
        if (def[i] != '(') Fail(s.line, "expected '(' of a point (x, y), found " + Quote(def.substr(i)));
        std::size_t close = def.find(')', i);
        if (close == std::string::npos) Fail(s.line, "expected ')' closing the point " + Quote(def.substr(i)));
        std::string pair = def.substr(i + 1, close - i - 1);
        std::size_t comma = pair.find(',');
        if (comma == std::string::npos) Fail(s.line, "expected a point (x, y), found " + Quote("(" + pair + ")"));
        values.push_back(Number(Trim(pair.substr(0, comma)), s.line));
        values.push_back(Number(Trim(pair.substr(comma + 1)), s.line));
        i = close + 1;
      }
    } else {
      std::vector<std::string> w = SplitWords(def);
      std::size_t first = 1;
      if (std::isdigit(static_cast<unsigned char>(w[0][0])) || w[0][0] == '-' || w[0][0] == '+' || w[0][0] == '.' ||
          IEquals(w[0], "nan") || IEquals(w[0], "inf")) {
        kind = TermKind::kConstant;
        first = 0;
      } else if (auto k = TermKindFromName(w[0])) {
        kind = *k;
      } else if (IEquals(w[0], "trian")) {
        kind = TermKind::kTriangle;
      } else if (IEquals(w[0], "trape")) {
        kind = TermKind::kTrapezoid;
      } else if (IEquals(w[0], "gauss")) {
        kind = TermKind::kGaussian;  // mean stdev: FLL order already
      } else if (IEquals(w[0], "gbell")) {
        kind = TermKind::kBell;  // a b mean -> center width slope, reordered below
      } else if (IEquals(w[0], "sigm")) {
        kind = TermKind::kSigmoid;  // gain center -> inflection slope, reordered below
      } else if (w[0] == "Function") {
        Fail(s.line, "term type 'Function' is not supported");
      } else {
        Fail(s.line, "unknown term type " + Quote(w[0]) + " for term " + Quote(name) +
                         " (an FLL class such as Triangle, jFuzzyLogic trian/trape/gauss/gbell/sigm, a number or points)");
      }
      for (std::size_t i = first; i < w.size(); ++i) {
        std::string word = w[i];
        if (!word.empty() && word.back() == ',') word.pop_back();
        values.push_back(Number(word, s.line));
      }
      if (IEquals(w[0], "gbell") && values.size() >= 3) values = {values[2], values[0], values[1]};
      if (IEquals(w[0], "sigm") && values.size() >= 2) std::swap(values[0], values[1]);
    }
    try {
      return MakeTerm(name, kind, values, static_cast<int>(engine_.inputs.size()));
    } catch (const std::invalid_argument& e) {
      Fail(s.line, "term " + Quote(name) + ": " + e.what());
    }
  }

  struct VariableInfo {
    bool has_range = false;
    bool has_aggregation = false;
    bool has_block = false;
  };

  template <typename V>
  void AddTerm(V& v, const Statement& s) {
    Term t = ReadTerm(s);
    for (const Term& existing : v.terms) {
      if (existing.name == t.name) Fail(s.line, "term " + Quote(t.name) + " of " + Quote(v.name) + " is defined twice");
    }
    v.terms.push_back(std::move(t));
  }

  // '//flctune term: Triangle 0 1 2' before a TERM: the term as it was
  // before the IEC writer turned it into a point list or singleton.
  template <typename V>
  void ApplyTermAnnotation(V& v, const Statement*& pending) const {
    if (!pending) return;
    const Statement& a = *pending;
    pending = nullptr;
    try {
      v.terms.back() = ParseTermText(v.terms.back().name, a.value, static_cast<int>(engine_.inputs.size()));
    } catch (const std::invalid_argument& e) {
      Fail(a.line, "term " + Quote(v.terms.back().name) + ": " + e.what());
    }
  }

  bool Bool(const Statement& a) const {
    if (a.value == "true") return true;
    if (a.value == "false") return false;
    Fail(a.line, "expected " + a.key + ": true|false, found " + Quote(a.value));
  }

  std::size_t ReadFuzzify(std::size_t begin) {
    const Statement& open = statements_[begin];
    std::size_t end = BlockEnd(begin, "END_FUZZIFY");
    const std::string name = BlockName(open, "FUZZIFY");
    const int index = engine_.FindInput(name);
    if (index < 0) {
      Fail(open.line, (engine_.FindOutput(name) >= 0 ? "expected an input variable, found output " : "undeclared input variable ") +
                          Quote(name) + " (declare it in VAR_INPUT)");
    }
    InputVariable& v = engine_.inputs[static_cast<std::size_t>(index)];
    VariableInfo& info = input_info_[static_cast<std::size_t>(index)];
    if (info.has_block) Fail(open.line, "second FUZZIFY block for " + Quote(name));
    info.has_block = true;
    const Statement* pending_term = nullptr;  // '//flctune term:' for the next TERM (the IEC dialect)
    for (std::size_t i = begin + 1; i < end; ++i) {
      const Statement& s = statements_[i];
      if (s.annotation) {
        if (s.key == "description") {
          v.description = s.value;
        } else if (s.key == "lock-range") {
          v.lock_value_in_range = Bool(s);
        } else if (s.key == "enabled") {
          v.enabled = Bool(s);
        } else if (s.key == "term") {
          pending_term = &s;
        } else {
          Fail(s.line, "unknown FUZZIFY annotation " + Quote(s.key) + " (description, lock-range, enabled, term)");
        }
        continue;
      }
      const std::string head = Upper(SplitWords(s.text)[0]);
      if (head == "TERM") {
        AddTerm(v, s);
        ApplyTermAnnotation(v, pending_term);
      } else if (head == "RANGE") {
        auto r = Range(s);
        v.minimum = r.first;
        v.maximum = r.second;
        info.has_range = true;
      } else if (head == "ENABLED") {
        v.enabled = Enabled(s);
      } else {
        Fail(s.line, "expected TERM, RANGE or ENABLED in FUZZIFY, found " + Quote(SplitWords(s.text)[0]));
      }
    }
    return end + 1;
  }

  std::size_t ReadDefuzzify(std::size_t begin) {
    const Statement& open = statements_[begin];
    std::size_t end = BlockEnd(begin, "END_DEFUZZIFY");
    const std::string name = BlockName(open, "DEFUZZIFY");
    const int index = engine_.FindOutput(name);
    if (index < 0) {
      Fail(open.line, (engine_.FindInput(name) >= 0 ? "expected an output variable, found input " : "undeclared output variable ") +
                          Quote(name) + " (declare it in VAR_OUTPUT)");
    }
    OutputVariable& v = engine_.outputs[static_cast<std::size_t>(index)];
    VariableInfo& info = output_info_[static_cast<std::size_t>(index)];
    if (info.has_block) Fail(open.line, "second DEFUZZIFY block for " + Quote(name));
    info.has_block = true;
    std::optional<Statement> defuzzifier_annotation;
    const Statement* pending_term = nullptr;
    for (std::size_t i = begin + 1; i < end; ++i) {
      const Statement& s = statements_[i];
      if (s.annotation) {
        if (s.key == "description") {
          v.description = s.value;
        } else if (s.key == "defuzzifier") {
          defuzzifier_annotation = s;
        } else if (s.key == "enabled") {
          v.enabled = Bool(s);
        } else if (s.key == "lock-range") {
          v.lock_value_in_range = Bool(s);
        } else if (s.key == "lock-previous") {
          v.lock_previous_value = Bool(s);
        } else if (s.key == "term") {
          pending_term = &s;
        } else {
          Fail(s.line, "unknown DEFUZZIFY annotation " + Quote(s.key) +
                           " (description, defuzzifier, enabled, lock-range, lock-previous, term)");
        }
        continue;
      }
      const std::string head = Upper(SplitWords(s.text)[0]);
      if (head == "TERM") {
        AddTerm(v, s);
        ApplyTermAnnotation(v, pending_term);
      } else if (head == "RANGE") {
        auto r = Range(s);
        v.minimum = r.first;
        v.maximum = r.second;
        info.has_range = true;
      } else if (head == "ENABLED") {
        v.enabled = Enabled(s);
      } else if (head == "METHOD") {
        std::string m = Value(s, false);
        v.defuzzifier = Defuzzifier{};
        if (auto k = Lookup(kDefuzzifiers, m)) {
          v.defuzzifier.kind = static_cast<DefuzzifierKind>(*k);
        } else if (auto d = DefuzzifierFromName(m)) {
          v.defuzzifier.kind = *d;
        } else {
          Fail(s.line, "unknown METHOD " + Quote(m) + " (COG, COA, MM, LM, RM, COGS, COGSS, NONE)");
        }
      } else if (head == "ACCU") {
        v.aggregation = SNormValue(s);
        info.has_aggregation = true;
      } else if (head == "DEFAULT") {
        std::string value = Value(s, true);
        if (IEquals(Trim(value), "NC")) {  // the standard's "no change": keep the previous value
          v.lock_previous_value = true;
          continue;
        }
        std::size_t bar = value.find('|');
        if (bar != std::string::npos) {
          std::string flag = Trim(value.substr(bar + 1));
          if (!IEquals(flag, "NC")) Fail(s.line, "expected NC after '|', found " + Quote(flag));
          v.lock_previous_value = true;
          value = Trim(value.substr(0, bar));
        }
        v.default_value = Number(value, s.line);
      } else if (head == "LOCK") {
        std::string value = Value(s, false);
        std::string flags = value;
        for (char& c : flags) {
          if (c == '|') c = ' ';
        }
        std::vector<std::string> w = SplitWords(flags);
        if (w.empty() || w.size() > 2) Fail(s.line, "expected LOCK : PREVIOUS | RANGE, found " + Quote(value));
        for (const std::string& f : w) {
          if (IEquals(f, "PREVIOUS")) {
            v.lock_previous_value = true;
          } else if (IEquals(f, "RANGE")) {
            v.lock_value_in_range = true;
          } else {
            Fail(s.line, "expected PREVIOUS or RANGE, found " + Quote(f));
          }
        }
      } else {
        Fail(s.line, "expected TERM, RANGE, METHOD, ACCU, DEFAULT, LOCK or ENABLED in DEFUZZIFY, found " +
                         Quote(SplitWords(s.text)[0]));
      }
    }
    if (defuzzifier_annotation) {
      try {
        v.defuzzifier = ParseDefuzzifier(defuzzifier_annotation->value);
      } catch (const std::invalid_argument& e) {
        Fail(defuzzifier_annotation->line, e.what());
      }
    }
    return end + 1;
  }

  std::optional<TNorm> TNormValue(const Statement& s) const {
    std::string v = Value(s, false);
    if (IEquals(v, "NONE")) return std::nullopt;
    if (auto k = Lookup(kTNorms, v)) return static_cast<TNorm>(*k);
    if (auto t = TNormFromName(v)) return t;
    Fail(s.line, "unknown T-norm " + Quote(v) + " (MIN, PROD, BDIF, DPROD, EPROD, HPROD, NMIN, NONE)");
  }

  std::optional<SNorm> SNormValue(const Statement& s) const {
    std::string v = Value(s, false);
    if (IEquals(v, "NONE")) return std::nullopt;
    if (auto k = Lookup(kSNorms, v)) return static_cast<SNorm>(*k);
    if (auto t = SNormFromName(v)) return t;
    Fail(s.line, "unknown S-norm " + Quote(v) + " (MAX, ASUM, BSUM, NSUM, DSUM, ESUM, HSUM, NMAX, SUM, NONE)");
  }

  std::size_t ReadRuleBlock(std::size_t begin) {
    const Statement& open = statements_[begin];
    std::size_t end = BlockEnd(begin, "END_RULEBLOCK");
    RuleBlock block;
    std::vector<std::string> w = SplitWords(open.text);
    if (w.size() > 2) Fail(open.line, "expected 'RULEBLOCK [name]', found " + Quote(open.text));
    if (w.size() == 2) block.name = w[1];
    PendingBlock pending;
    bool next_disabled = false;
    for (std::size_t i = begin + 1; i < end; ++i) {
      const Statement& s = statements_[i];
      if (s.annotation) {
        try {
          if (s.key == "description") {
            block.description = s.value;
          } else if (s.key == "activation") {
            block.activation = ParseActivation(s.value);
          } else if (s.key == "rule-enabled") {
            next_disabled = !Bool(s);
          } else if (s.key == "enabled") {
            block.enabled = Bool(s);
          } else {
            Fail(s.line, "unknown RULEBLOCK annotation " + Quote(s.key) +
                             " (description, activation, rule-enabled, enabled)");
          }
        } catch (const std::invalid_argument& e) {
          Fail(s.line, e.what());
        }
        continue;
      }
      const std::string head = Upper(SplitWords(s.text)[0]);
      if (head == "AND") {
        block.conjunction = TNormValue(s);
        pending.explicit_and = true;
      } else if (head == "OR") {
        block.disjunction = SNormValue(s);
        pending.explicit_or = true;
      } else if (head == "ACT") {
        block.implication = TNormValue(s);
      } else if (head == "ACCU") {
        pending.accumulation = SNormValue(s);
        pending.has_accumulation = true;
      } else if (head == "ENABLED") {
        block.enabled = Enabled(s);
      } else if (head == "RULE" || head.rfind("RULE", 0) == 0) {
        std::size_t colon = s.text.find(':');
        if (colon == std::string::npos) Fail(s.line, "expected 'RULE n : IF ... THEN ...', found " + Quote(s.text));
        pending.rules.push_back({s.line, Trim(s.text.substr(colon + 1)), !next_disabled});
        next_disabled = false;
      } else {
        Fail(s.line, "expected AND, OR, ACT, ACCU, ENABLED or RULE in RULEBLOCK, found " + Quote(SplitWords(s.text)[0]));
      }
    }
    engine_.rule_blocks.push_back(std::move(block));
    pending_.push_back(std::move(pending));
    return end + 1;
  }

  void ApplyEngineAnnotation(const Statement& s) {
    if (s.key == "description") {
      engine_.description = s.value;
    } else {
      Fail(s.line, "unknown annotation " + Quote(s.key) + " outside a block (description)");
    }
  }

  // Rules are parsed once every variable and term is known (FCL does not
  // require RULEBLOCKs to come last).
  void Finish() {
    for (std::size_t b = 0; b < engine_.rule_blocks.size(); ++b) {
      RuleBlock& block = engine_.rule_blocks[b];
      const PendingBlock& pending = pending_[b];
      for (const PendingRule& r : pending.rules) {
        try {
          Rule rule = ParseRule(engine_, r.text, RuleSyntax::Fcl());
          rule.enabled = r.enabled;
          block.rules.push_back(std::move(rule));
        } catch (const std::invalid_argument& e) {
          Fail(r.line, e.what());
        }
      }
      // jFuzzyLogic: "AND : MIN" implies "OR : MAX" (De Morgan duals) and
      // vice versa. Applied only when a rule needs the missing operator, so
      // files that state both (or need neither) read exactly as written.
      bool uses_and = false, uses_or = false;
      for (const Rule& rule : block.rules) {
        for (const ExpressionNode& n : rule.antecedent.nodes) {
          uses_and = uses_and || n.kind == ExpressionNode::Kind::kAnd;
          uses_or = uses_or || n.kind == ExpressionNode::Kind::kOr;
        }
      }
      if (uses_or && !block.disjunction && block.conjunction && !pending.explicit_or) {
        block.disjunction = DualOf(*block.conjunction);
      }
      if (uses_and && !block.conjunction && block.disjunction && !pending.explicit_and) {
        block.conjunction = DualOf(*block.disjunction);
      }
      if (pending.has_accumulation) {
        for (const Rule& rule : block.rules) {
          for (const Conclusion& c : rule.consequent) {
            const auto o = static_cast<std::size_t>(c.output);
            if (!output_info_[o].has_aggregation) engine_.outputs[o].aggregation = pending.accumulation;
          }
        }
      }
    }
    // jFuzzyLogic allows RANGE to be omitted: take the span of the terms.
    auto derive = [](auto& v) {
      double lo = INFINITY, hi = -INFINITY;
      for (const Term& t : v.terms) {
        const bool positions = t.kind == TermKind::kTriangle || t.kind == TermKind::kTrapezoid ||
                               t.kind == TermKind::kRectangle || t.kind == TermKind::kRamp ||
                               t.kind == TermKind::kSShape || t.kind == TermKind::kZShape ||
                               t.kind == TermKind::kPiShape || t.kind == TermKind::kConstant;
        if (t.kind == TermKind::kDiscrete) {
          for (std::size_t i = 0; i + 1 < t.parameters.size(); i += 2) lo = std::min(lo, t.parameters[i]), hi = std::max(hi, t.parameters[i]);
        } else if (positions) {
          for (double p : t.parameters) lo = std::min(lo, p), hi = std::max(hi, p);
        }
      }
      if (lo <= hi) v.minimum = lo, v.maximum = hi;
    };
    for (std::size_t i = 0; i < engine_.inputs.size(); ++i) {
      if (!input_info_[i].has_range) derive(engine_.inputs[i]);
    }
    for (std::size_t i = 0; i < engine_.outputs.size(); ++i) {
      if (!output_info_[i].has_range) derive(engine_.outputs[i]);
    }
  }

  struct PendingRule {
    int line;
    std::string text;
    bool enabled;
  };
  struct PendingBlock {
    std::vector<PendingRule> rules;
    std::optional<SNorm> accumulation;
    bool has_accumulation = false;
    bool explicit_and = false, explicit_or = false;
  };

  const std::string& text_;
  const std::string& source_;
  std::vector<Statement> statements_;
  int last_line_ = 0;
  Engine engine_;
  std::vector<VariableInfo> input_info_, output_info_;
  std::vector<PendingBlock> pending_;
};

std::string OneLine(const std::string& s) {
  std::string out;
  for (char c : s) out += (c == '\n' || c == '\r') ? ' ' : c;
  return out;
}

std::string TermText(const Term& t) {
  if (t.kind == TermKind::kDiscrete && t.height == 1.0) {
    std::string out;
    for (std::size_t i = 0; i + 1 < t.parameters.size(); i += 2) {
      if (i) out += " ";
      out += "(" + FormatNumber(t.parameters[i]) + ", " + FormatNumber(t.parameters[i + 1]) + ")";
    }
    return out;
  }
  if (t.kind == TermKind::kConstant && t.parameters.size() == 1) return FormatNumber(t.parameters[0]);
  std::string out = TermKindName(t.kind);
  for (double v : TermValuesWithHeight(t)) out += " " + FormatNumber(v);
  return out;
}


}  // namespace

Engine ReadFcl(const std::string& text, const std::string& source_name) {
  return FclReader(text, source_name).Read();
}

namespace {

// The IEC 61131-7 form of a term: a point list for the piecewise-linear
// kinds (degrees outside the first and last point are those points', as the
// standard defines, so a Ramp is exact), a singleton for a Constant;
// nullopt for the kinds the standard has no form for.
std::optional<std::string> IecTermText(const Term& t) {
  const std::vector<double>& p = t.parameters;
  const double h = t.height;
  auto points = [&](std::vector<std::pair<double, double>> xy) {
    // A vertical first or last edge (Trapezoid 0 0 2 3): the zero at its
    // foot would extend beyond the point list, so it is left out.
    if (xy.size() > 2 && xy[0].first == xy[1].first && xy[0].second == 0.0) xy.erase(xy.begin());
    if (xy.size() > 2 && xy[xy.size() - 1].first == xy[xy.size() - 2].first && xy.back().second == 0.0) xy.pop_back();
    std::string out;
    for (std::size_t i = 0; i < xy.size(); ++i) {
      out += (i ? " " : "") + std::string("(") + FormatNumber(xy[i].first) + ", " + FormatNumber(xy[i].second * h) + ")";
    }
    return out;
  };
  switch (t.kind) {
    case TermKind::kTriangle: return points({{p[0], 0}, {p[1], 1}, {p[2], 0}});
    case TermKind::kTrapezoid: return points({{p[0], 0}, {p[1], 1}, {p[2], 1}, {p[3], 0}});
    case TermKind::kRamp:
      if (p[0] == p[1]) return std::nullopt;
      return p[0] < p[1] ? points({{p[0], 0}, {p[1], 1}}) : points({{p[1], 1}, {p[0], 0}});
    case TermKind::kDiscrete: {
      std::vector<std::pair<double, double>> xy;
      for (std::size_t i = 0; i + 1 < p.size(); i += 2) xy.push_back({p[i], p[i + 1]});
      return points(xy);
    }
    case TermKind::kConstant: return FormatNumber(p[0]);
    default: return std::nullopt;
  }
}

}  // namespace

std::string WriteFcl(const Engine& engine) { return WriteFcl(engine, FclDialect::kFuzzylite); }

std::string WriteFcl(const Engine& engine, FclDialect dialect) {
  const bool iec = dialect == FclDialect::kIec;
  std::ostringstream fcl;
  if (iec) {
    fcl << "(* Written by flctune in IEC 61131-7 FCL: point lists and singletons. '//flctune' comments keep what\n"
           "   the standard cannot express (the original terms, resolutions, locks); other readers skip them. *)\n\n";
  } else {
    fcl << "// Written by flctune in fuzzylite's FCL dialect. '//flctune' lines keep what FCL cannot express.\n\n";
  }
  auto terms = [&](const std::string& variable, const std::vector<Term>& ts) {
    for (const Term& t : ts) {
      if (!iec) {
        fcl << "  TERM " << t.name << " := " << TermText(t) << ";\n";
        continue;
      }
      const std::optional<std::string> text = IecTermText(t);
      if (!text) {
        throw std::invalid_argument("variable '" + variable + "' term '" + t.name + "': " + TermKindName(t.kind) +
                                    " has no IEC 61131-7 form (point lists and singletons only; use the fuzzylite dialect)");
      }
      if (t.kind != TermKind::kDiscrete && t.kind != TermKind::kConstant) {
        fcl << "  " << kAnnotation << " term: " << TermText(t) << "\n";
      } else if (t.kind == TermKind::kConstant && t.height != 1.0) {
        fcl << "  " << kAnnotation << " term: " << TermText(t) << "\n";
      }
      fcl << "  TERM " << t.name << " := " << *text << ";\n";
    }
  };
  auto enabled = [&](bool on) {
    if (on) return;
    if (iec) {
      fcl << "  " << kAnnotation << " enabled: false\n";
    } else {
      fcl << "  ENABLED : FALSE;\n";
    }
  };
  fcl << "FUNCTION_BLOCK " << engine.name << "\n";
  if (!engine.description.empty()) fcl << kAnnotation << " description: " << OneLine(engine.description) << "\n";
  fcl << "\nVAR_INPUT\n";
  for (const InputVariable& v : engine.inputs) fcl << "  " << v.name << ": REAL;\n";
  fcl << "END_VAR\n\nVAR_OUTPUT\n";
  for (const OutputVariable& v : engine.outputs) fcl << "  " << v.name << ": REAL;\n";
  fcl << "END_VAR\n\n";
  for (const InputVariable& v : engine.inputs) {
    fcl << "FUZZIFY " << v.name << "\n";
    if (!v.description.empty()) fcl << "  " << kAnnotation << " description: " << OneLine(v.description) << "\n";
    enabled(v.enabled);
    if (v.lock_value_in_range) fcl << "  " << kAnnotation << " lock-range: true\n";
    fcl << "  RANGE := (" << FormatNumber(v.minimum) << " .. " << FormatNumber(v.maximum) << ");\n";
    terms(v.name, v.terms);
    fcl << "END_FUZZIFY\n\n";
  }
  for (const OutputVariable& v : engine.outputs) {
    fcl << "DEFUZZIFY " << v.name << "\n";
    if (!v.description.empty()) fcl << "  " << kAnnotation << " description: " << OneLine(v.description) << "\n";
    enabled(v.enabled);
    fcl << "  RANGE := (" << FormatNumber(v.minimum) << " .. " << FormatNumber(v.maximum) << ");\n";
    terms(v.name, v.terms);
    const Defuzzifier& d = v.defuzzifier;
    fcl << "  METHOD : " << NameOf(kDefuzzifiers, static_cast<int>(d.kind)) << ";\n";
    const bool plain = (IsIntegral(d.kind) && d.resolution == Defuzzifier{}.resolution) ||
                       (!IsIntegral(d.kind) && (d.kind == DefuzzifierKind::kNone || d.type == WeightedType::kAutomatic));
    if (!plain) fcl << "  " << kAnnotation << " defuzzifier: " << FormatDefuzzifier(d) << "\n";
    // fuzzylite's importer has no short name for UnboundedSum; its class name reads everywhere.
    std::string accu = !v.aggregation                              ? std::string("NONE")
                       : *v.aggregation == SNorm::kUnboundedSum ? std::string(iec ? "SUM" : "UnboundedSum")
                                                                  : NameOf(kSNorms, static_cast<int>(*v.aggregation));
    fcl << "  ACCU : " << accu << ";\n";
    if (!iec) {
      fcl << "  DEFAULT := " << FormatNumber(v.default_value) << (v.lock_previous_value ? " | NC" : "") << ";\n";
      if (v.lock_value_in_range) fcl << "  LOCK : RANGE;\n";
    } else {
      // The standard: DEFAULT := value | NC (keep the previous value); no NaN, no locks.
      if (!std::isnan(v.default_value)) {
        fcl << "  DEFAULT := " << FormatNumber(v.default_value) << ";\n";
        if (v.lock_previous_value) fcl << "  " << kAnnotation << " lock-previous: true\n";
      } else if (v.lock_previous_value) {
        fcl << "  DEFAULT := NC;\n";
      }
      if (v.lock_value_in_range) fcl << "  " << kAnnotation << " lock-range: true\n";
    }
    fcl << "END_DEFUZZIFY\n\n";
  }
  for (const RuleBlock& b : engine.rule_blocks) {
    fcl << "RULEBLOCK " << b.name << "\n";
    if (!b.description.empty()) fcl << "  " << kAnnotation << " description: " << OneLine(b.description) << "\n";
    enabled(b.enabled);
    // When only one of AND/OR is set, the other is written as NONE: a reader
    // following jFuzzyLogic would otherwise infer the De Morgan dual.
    if (b.conjunction || b.disjunction) {
      fcl << "  AND : " << (b.conjunction ? NameOf(kTNorms, static_cast<int>(*b.conjunction)) : std::string("NONE")) << ";\n";
      fcl << "  OR : " << (b.disjunction ? NameOf(kSNorms, static_cast<int>(*b.disjunction)) : std::string("NONE")) << ";\n";
    }
    if (b.implication) fcl << "  ACT : " << NameOf(kTNorms, static_cast<int>(*b.implication)) << ";\n";
    if (b.activation.kind != ActivationKind::kGeneral) {
      fcl << "  " << kAnnotation << " activation: " << FormatActivation(b.activation) << "\n";
    }
    for (std::size_t r = 0; r < b.rules.size(); ++r) {
      if (!b.rules[r].enabled) fcl << "  " << kAnnotation << " rule-enabled: false\n";
      fcl << "  RULE " << r + 1 << " : " << FormatRule(engine, b.rules[r], iec ? RuleSyntax::Fcl() : RuleSyntax::Json()) << ";\n";
    }
    fcl << "END_RULEBLOCK\n\n";
  }
  fcl << "END_FUNCTION_BLOCK\n";
  return fcl.str();
}

}  // namespace flctune::core
