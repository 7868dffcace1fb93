#include "flctune/core/json_format.hpp"

#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "flctune/base/json_error_line.hpp"
#include "flctune/base/error.hpp"
#include "flctune/core/rule.hpp"
#include "formats_common.hpp"

namespace flctune::core {

using namespace formats_detail;
using nlohmann::json;

namespace {

constexpr int kMaxDepth = 64;
constexpr const char* kFormat = "flctune-ruleset";

int LineAt(const std::string& text, std::size_t byte) {
  int line = 1;
  for (std::size_t i = 0; i < byte && i < text.size(); ++i) {
    if (text[i] == '\n') ++line;
  }
  return line;
}

std::string PointerToken(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

// Records the line of every value by JSON pointer, and rejects what
// nlohmann would accept silently or could not survive: duplicate keys,
// numbers beyond a double, nesting that could exhaust the stack. On a syntax
// error it stops quietly and leaves the message to nlohmann.
class PositionScanner {
 public:
  PositionScanner(const std::string& text, const std::string& source) : s_(text), source_(source) {}

  std::map<std::string, int> Scan() {
    try {
      SkipSpace();
      Value("", 0);
    } catch (const Stop&) {
    }
    return std::move(lines_);
  }

 private:
  struct Stop {};

  void SkipSpace() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\n' || s_[i_] == '\r')) {
      if (s_[i_] == '\n') ++line_;
      ++i_;
    }
  }

  std::string String() {
    if (i_ >= s_.size() || s_[i_] != '"') throw Stop{};
    ++i_;
    std::string raw;
    while (i_ < s_.size() && s_[i_] != '"') {
      if (s_[i_] == '\\') {
        raw += s_[i_++];
        if (i_ >= s_.size()) throw Stop{};
      }
      if (s_[i_] == '\n') throw Stop{};
      raw += s_[i_++];
    }
    if (i_ >= s_.size()) throw Stop{};
    ++i_;
    // Keys are compared unescaped only for the common case; escaped keys are
    // rare in rule sets and at worst miss a duplicate check.
    return raw;
  }

  void Value(const std::string& pointer, int depth) {
    if (depth > kMaxDepth) {
      throw ParseError(source_, line_, "JSON nested deeper than " + std::to_string(kMaxDepth) + " levels");
    }
    if (i_ >= s_.size()) throw Stop{};
    lines_[pointer] = line_;
    const char c = s_[i_];
    if (c == '{') {
      ++i_;
      SkipSpace();
      std::set<std::string> keys;
      if (i_ < s_.size() && s_[i_] == '}') {
        ++i_;
        return;
      }
      for (;;) {
        SkipSpace();
        const int key_line = line_;
        std::string key = String();
        if (!keys.insert(key).second) throw ParseError(source_, key_line, "duplicate key " + Quote(key));
        SkipSpace();
        if (i_ >= s_.size() || s_[i_] != ':') throw Stop{};
        ++i_;
        SkipSpace();
        Value(pointer + "/" + PointerToken(key), depth + 1);
        SkipSpace();
        if (i_ < s_.size() && s_[i_] == ',') {
          ++i_;
          continue;
        }
        if (i_ < s_.size() && s_[i_] == '}') {
          ++i_;
          return;
        }
        throw Stop{};
      }
    }
    if (c == '[') {
      ++i_;
      SkipSpace();
      if (i_ < s_.size() && s_[i_] == ']') {
        ++i_;
        return;
      }
      for (int index = 0;; ++index) {
        SkipSpace();
        Value(pointer + "/" + std::to_string(index), depth + 1);
        SkipSpace();
        if (i_ < s_.size() && s_[i_] == ',') {
          ++i_;
          continue;
        }
        if (i_ < s_.size() && s_[i_] == ']') {
          ++i_;
          return;
        }
        throw Stop{};
      }
    }
    if (c == '"') {
      String();
      return;
    }
    std::size_t b = i_;
    while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '-' || s_[i_] == '+' ||
                              s_[i_] == '.')) {
      ++i_;
    }
    std::string token = s_.substr(b, i_ - b);
    if (token.empty()) throw Stop{};
    if (token == "true" || token == "false" || token == "null") return;
    if (token[0] == '-' || std::isdigit(static_cast<unsigned char>(token[0]))) {
      try {
        ParseNumber(token);
      } catch (const std::invalid_argument& e) {
        throw ParseError(source_, line_, e.what());
      }
      return;
    }
    throw Stop{};
  }

  const std::string& s_;
  const std::string& source_;
  std::size_t i_ = 0;
  int line_ = 1;
  std::map<std::string, int> lines_;
};

std::string TypeName(const json& j) {
  switch (j.type()) {
    case json::value_t::null: return "null";
    case json::value_t::boolean: return "a boolean";
    case json::value_t::string: return "a string";
    case json::value_t::array: return "an array";
    case json::value_t::object: return "an object";
    case json::value_t::binary: return "binary";
    case json::value_t::discarded: return "nothing";
    default: return "a number";
  }
}

class JsonReader {
 public:
  JsonReader(const std::string& text, const std::string& source) : text_(text), source_(source) {}

  Engine Read() {
    if (Trim(text_).empty()) throw ParseError(source_, 0, "expected a JSON object, found an empty file");
    lines_ = PositionScanner(text_, source_).Scan();
    json root;
    try {
      root = json::parse(text_);
    } catch (const json::parse_error& e) {
      // nlohmann's what() already says "at line L, column C"; keep only the
      // explanation after the position.
      std::string what = e.what();
      std::size_t colon = what.find(": ", what.find("parse error"));
      std::string message = colon == std::string::npos ? what : what.substr(colon + 2);
      throw ParseError(source_, LineAt(text_, e.byte == 0 ? 0 : e.byte - 1), "malformed JSON: " + message);
    } catch (const json::exception& e) {
      // out_of_range 406, a number too large for a double: no byte offset.
      throw ParseError(source_, JsonErrorLine(text_), std::string("malformed JSON: ") + e.what());
    }
    ReadEngine(root);
    ValidateOrThrow(engine_, source_);
    return std::move(engine_);
  }

 private:
  int Line(std::string pointer) const {
    for (;;) {
      auto it = lines_.find(pointer);
      if (it != lines_.end()) return it->second;
      if (pointer.empty()) return 0;
      pointer.resize(pointer.rfind('/'));
    }
  }

  [[noreturn]] void Fail(const std::string& pointer, const std::string& message) const {
    throw ParseError(source_, Line(pointer), message + (pointer.empty() ? "" : " (at " + pointer + ")"));
  }

  void Object(const json& j, const std::string& p, std::initializer_list<const char*> allowed) const {
    if (!j.is_object()) Fail(p, "expected an object, found " + TypeName(j));
    for (auto it = j.begin(); it != j.end(); ++it) {
      bool ok = false;
      for (const char* a : allowed) ok = ok || it.key() == a;
      if (!ok) {
        std::string list;
        for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        Fail(p + "/" + PointerToken(it.key()), "unknown key " + Quote(it.key()) + " (expected one of: " + list + ")");
      }
    }
  }

  const json* Find(const json& j, const char* key) const {
    auto it = j.find(key);
    return it == j.end() ? nullptr : &*it;
  }

  std::string Str(const json& j, const std::string& p, const char* key, const std::string& fallback, bool required = false) const {
    const json* v = Find(j, key);
    const std::string q = p + "/" + key;
    if (!v) {
      if (required) Fail(p, std::string("missing required key '") + key + "'");
      return fallback;
    }
    if (!v->is_string()) Fail(q, std::string("expected a string for '") + key + "', found " + TypeName(*v));
    return v->get<std::string>();
  }

  bool Bool(const json& j, const std::string& p, const char* key, bool fallback) const {
    const json* v = Find(j, key);
    if (!v) return fallback;
    if (!v->is_boolean()) Fail(p + "/" + key, std::string("expected true or false for '") + key + "', found " + TypeName(*v));
    return v->get<bool>();
  }

  double Num(const json& v, const std::string& q) const {
    if (v.is_number()) return v.get<double>();
    if (v.is_string()) {
      const std::string s = v.get<std::string>();
      if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
      if (s == "inf") return std::numeric_limits<double>::infinity();
      if (s == "-inf") return -std::numeric_limits<double>::infinity();
      Fail(q, "expected a number (or \"nan\", \"inf\", \"-inf\"), found the string " + Quote(s));
    }
    Fail(q, "expected a number, found " + TypeName(v));
  }

  double Num(const json& j, const std::string& p, const char* key, double fallback) const {
    const json* v = Find(j, key);
    return v ? Num(*v, p + "/" + key) : fallback;
  }

  int Count(const json& j, const std::string& p, const char* key, int fallback) const {
    const json* v = Find(j, key);
    if (!v) return fallback;
    if (!v->is_number_integer() || v->get<long long>() < 1 || v->get<long long>() > 1000000000) {
      Fail(p + "/" + key, std::string("expected a positive integer for '") + key + "'");
    }
    return static_cast<int>(v->get<long long>());
  }

  const json& Array(const json& j, const std::string& p, const char* key) const {
    static const json empty = json::array();
    const json* v = Find(j, key);
    if (!v) return empty;
    if (!v->is_array()) Fail(p + "/" + key, std::string("expected an array for '") + key + "', found " + TypeName(*v));
    return *v;
  }

  template <typename E, typename F>
  std::optional<E> Choice(const json& j, const std::string& p, const char* key, F from_name, const char* what,
                          std::optional<E> fallback) const {
    const json* v = Find(j, key);
    if (!v || v->is_null()) return v ? std::nullopt : fallback;
    if (!v->is_string()) Fail(p + "/" + key, std::string("expected a ") + what + " name or null, found " + TypeName(*v));
    const std::string name = v->get<std::string>();
    if (name == "none") return std::nullopt;
    auto e = from_name(name);
    if (!e) Fail(p + "/" + key, std::string("unknown ") + what + " " + Quote(name));
    return e;
  }

  std::pair<double, double> Range(const json& j, const std::string& p) const {
    const json* v = Find(j, "range");
    if (!v) Fail(p, "missing required key 'range'");
    const std::string q = p + "/range";
    if (!v->is_array() || v->size() != 2) Fail(q, "expected 'range': [minimum, maximum]");
    double lo = Num((*v)[0], q + "/0"), hi = Num((*v)[1], q + "/1");
    if (std::isnan(lo) || std::isnan(hi)) Fail(q, "range must not be nan");
    return {lo, hi};
  }

  std::vector<Term> Terms(const json& j, const std::string& p) const {
    std::vector<Term> terms;
    const json& list = Array(j, p, "terms");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string q = p + "/terms/" + std::to_string(i);
      const json& t = list[i];
      Object(t, q, {"name", "type", "parameters", "height"});
      std::string name = Str(t, q, "name", "", true);
      if (!IsValidName(name)) Fail(q + "/name", "expected a term name of letters, digits, '_' or '.', found " + Quote(name));
      std::string type = Str(t, q, "type", "", true);
      auto kind = TermKindFromName(type);
      if (!kind) {
        Fail(q + "/type", "unknown term type " + Quote(type) + (type == "Function" ? " (Function is not supported)" : ""));
      }
      const json* params = Find(t, "parameters");
      if (!params) Fail(q, "missing required key 'parameters'");
      if (!params->is_array()) Fail(q + "/parameters", "expected an array of numbers, found " + TypeName(*params));
      std::vector<double> values;
      for (std::size_t k = 0; k < params->size(); ++k) values.push_back(Num((*params)[k], q + "/parameters/" + std::to_string(k)));
      if (*kind == TermKind::kDiscrete && values.size() % 2 == 1) {
        Fail(q + "/parameters", "Discrete takes pairs x y; found an odd count " + std::to_string(values.size()) +
                                    " (use \"height\" for the height)");
      }
      const json* height = Find(t, "height");
      if (height && (*kind == TermKind::kConstant || *kind == TermKind::kLinear)) {
        Fail(q + "/height", type + " terms have no height");
      }
      for (const Term& existing : terms) {
        if (existing.name == name) Fail(q + "/name", "term " + Quote(name) + " is defined twice");
      }
      Term term;
      try {
        term = MakeTerm(name, *kind, values, static_cast<int>(engine_.inputs.size()));
      } catch (const std::invalid_argument& e) {
        Fail(q + "/parameters", "term " + Quote(name) + ": " + e.what());
      }
      if (term.height != 1.0) {
        Fail(q + "/parameters", "term " + Quote(name) + ": too many parameters for " + type + " (use \"height\" for the height)");
      }
      if (height) {
        term.height = Num(*height, q + "/height");
        if (!std::isfinite(term.height)) Fail(q + "/height", "height must be a finite number");
      }
      terms.push_back(std::move(term));
    }
    return terms;
  }

  void ReadEngine(const json& root) {
    Object(root, "", {"format", "version", "name", "description", "inputs", "outputs", "rule_blocks"});
    if (const json* f = Find(root, "format")) {
      if (!f->is_string() || f->get<std::string>() != kFormat) {
        Fail("/format", std::string("expected \"format\": \"") + kFormat + "\"");
      }
    }
    if (const json* v = Find(root, "version")) {
      if (!v->is_number_integer() || v->get<long long>() != 1) Fail("/version", "expected \"version\": 1");
    }
    engine_.name = Str(root, "", "name", "");
    engine_.description = Str(root, "", "description", "");
    std::set<std::string> names;
    auto unique = [&](const std::string& name, const std::string& q) {
      if (!IsValidName(name)) Fail(q, "expected a variable name of letters, digits, '_' or '.', found " + Quote(name));
      if (!names.insert(name).second) Fail(q, "variable " + Quote(name) + " is defined twice");
    };
    const json& inputs = Array(root, "", "inputs");
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      const std::string p = "/inputs/" + std::to_string(i);
      const json& j = inputs[i];
      Object(j, p, {"name", "description", "enabled", "range", "lock_range", "terms"});
      InputVariable v;
      v.name = Str(j, p, "name", "", true);
      unique(v.name, p + "/name");
      v.description = Str(j, p, "description", "");
      v.enabled = Bool(j, p, "enabled", true);
      std::tie(v.minimum, v.maximum) = Range(j, p);
      v.lock_value_in_range = Bool(j, p, "lock_range", false);
      engine_.inputs.push_back(std::move(v));
    }
    // Terms after all inputs: Linear's arity is the number of inputs.
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      engine_.inputs[i].terms = Terms(inputs[i], "/inputs/" + std::to_string(i));
    }
    const json& outputs = Array(root, "", "outputs");
    for (std::size_t i = 0; i < outputs.size(); ++i) {
      const std::string p = "/outputs/" + std::to_string(i);
      const json& j = outputs[i];
      Object(j, p, {"name", "description", "enabled", "range", "lock_range", "aggregation", "defuzzifier", "default",
                    "lock_previous", "terms"});
      OutputVariable v;
      v.name = Str(j, p, "name", "", true);
      unique(v.name, p + "/name");
      v.description = Str(j, p, "description", "");
      v.enabled = Bool(j, p, "enabled", true);
      std::tie(v.minimum, v.maximum) = Range(j, p);
      v.lock_value_in_range = Bool(j, p, "lock_range", false);
      v.aggregation = Choice<SNorm>(j, p, "aggregation", SNormFromName, "S-norm", std::nullopt);
      v.default_value = Num(j, p, "default", std::numeric_limits<double>::quiet_NaN());
      v.lock_previous_value = Bool(j, p, "lock_previous", false);
      if (const json* d = Find(j, "defuzzifier"); d && !d->is_null()) {
        const std::string q = p + "/defuzzifier";
        Object(*d, q, {"type", "resolution", "weighted_type"});
        std::string type = Str(*d, q, "type", "", true);
        auto kind = DefuzzifierFromName(type);
        if (!kind) Fail(q + "/type", "unknown defuzzifier " + Quote(type));
        v.defuzzifier.kind = *kind;
        if (Find(*d, "resolution") && !IsIntegral(*kind)) Fail(q + "/resolution", type + " takes no resolution");
        v.defuzzifier.resolution = Count(*d, q, "resolution", 100);
        if (Find(*d, "weighted_type") && (IsIntegral(*kind) || *kind == DefuzzifierKind::kNone)) {
          Fail(q + "/weighted_type", type + " takes no weighted_type");
        }
        auto wt = Choice<WeightedType>(*d, q, "weighted_type", WeightedTypeFromName, "weighted type", WeightedType::kAutomatic);
        v.defuzzifier.type = wt.value_or(WeightedType::kAutomatic);
      }
      v.terms = Terms(j, p);
      engine_.outputs.push_back(std::move(v));
    }
    const json& blocks = Array(root, "", "rule_blocks");
    for (std::size_t b = 0; b < blocks.size(); ++b) {
      const std::string p = "/rule_blocks/" + std::to_string(b);
      const json& j = blocks[b];
      Object(j, p, {"name", "description", "enabled", "conjunction", "disjunction", "implication", "activation", "rules"});
      RuleBlock block;
      block.name = Str(j, p, "name", "");
      block.description = Str(j, p, "description", "");
      block.enabled = Bool(j, p, "enabled", true);
      block.conjunction = Choice<TNorm>(j, p, "conjunction", TNormFromName, "T-norm", std::nullopt);
      block.disjunction = Choice<SNorm>(j, p, "disjunction", SNormFromName, "S-norm", std::nullopt);
      block.implication = Choice<TNorm>(j, p, "implication", TNormFromName, "T-norm", std::nullopt);
      if (const json* a = Find(j, "activation")) {
        const std::string q = p + "/activation";
        Object(*a, q, {"type", "count", "threshold", "comparison"});
        std::string type = Str(*a, q, "type", "", true);
        auto kind = ActivationFromName(type);
        if (!kind) Fail(q + "/type", "unknown activation " + Quote(type));
        block.activation.kind = *kind;
        block.activation.count = Count(*a, q, "count", 1);
        block.activation.threshold = Num(*a, q, "threshold", 0.0);
        if (std::isnan(block.activation.threshold)) Fail(q + "/threshold", "threshold must not be nan");
        auto c = Choice<Comparison>(*a, q, "comparison", ComparisonFromName, "comparison", Comparison::kGreaterOrEqual);
        block.activation.comparison = c.value_or(Comparison::kGreaterOrEqual);
      }
      const json& rules = Array(j, p, "rules");
      for (std::size_t r = 0; r < rules.size(); ++r) {
        const std::string q = p + "/rules/" + std::to_string(r);
        const json& rj = rules[r];
        std::string text;
        bool enabled = true;
        if (rj.is_string()) {
          text = rj.get<std::string>();
        } else if (rj.is_object()) {
          Object(rj, q, {"rule", "enabled"});
          text = Str(rj, q, "rule", "", true);
          enabled = Bool(rj, q, "enabled", true);
        } else {
          Fail(q, "expected rule text or {\"rule\": text, \"enabled\": bool}, found " + TypeName(rj));
        }
        try {
          Rule rule = ParseRule(engine_, text, RuleSyntax::Json());
          rule.enabled = enabled;
          block.rules.push_back(std::move(rule));
        } catch (const std::invalid_argument& e) {
          Fail(q, e.what());
        }
      }
      engine_.rule_blocks.push_back(std::move(block));
    }
  }

  const std::string& text_;
  const std::string& source_;
  std::map<std::string, int> lines_;
  Engine engine_;
};

// ---- writer -------------------------------------------------------------------

std::string S(const std::string& s) { return json(s).dump(); }

std::string N(double x) {
  if (std::isnan(x) || std::isinf(x)) return "\"" + FormatNumber(x) + "\"";
  // JSON readers take "-0" as the integer 0; "-0.0" keeps the sign.
  if (x == 0.0 && std::signbit(x)) return "-0.0";
  return FormatNumber(x);
}

template <typename T>
std::string OrNull(const std::optional<T>& v, std::string (*name)(T)) {
  return v ? S(name(*v)) : std::string("null");
}

void WriteTerms(std::ostringstream& out, const std::vector<Term>& terms) {
  out << "      \"terms\": [";
  for (std::size_t i = 0; i < terms.size(); ++i) {
    const Term& t = terms[i];
    out << (i ? ",\n" : "\n") << "        {\"name\": " << S(t.name) << ", \"type\": " << S(TermKindName(t.kind))
        << ", \"parameters\": [";
    for (std::size_t k = 0; k < t.parameters.size(); ++k) out << (k ? ", " : "") << N(t.parameters[k]);
    out << "]";
    if (t.height != 1.0 && t.kind != TermKind::kConstant && t.kind != TermKind::kLinear) out << ", \"height\": " << N(t.height);
    out << "}";
  }
  out << (terms.empty() ? "]\n" : "\n      ]\n");
}

void WriteVariableHead(std::ostringstream& out, const std::string& name, const std::string& description, bool enabled,
                       double minimum, double maximum, bool lock_range) {
  out << "      \"name\": " << S(name) << ",\n";
  if (!description.empty()) out << "      \"description\": " << S(description) << ",\n";
  if (!enabled) out << "      \"enabled\": false,\n";
  out << "      \"range\": [" << N(minimum) << ", " << N(maximum) << "],\n";
  if (lock_range) out << "      \"lock_range\": true,\n";
}

}  // namespace

Engine ReadJson(const std::string& text, const std::string& source_name) {
  return JsonReader(text, source_name).Read();
}

std::string WriteJson(const Engine& engine) {
  std::ostringstream out;
  out << "{\n  \"format\": \"" << kFormat << "\",\n  \"version\": 1,\n";
  out << "  \"name\": " << S(engine.name) << ",\n";
  if (!engine.description.empty()) out << "  \"description\": " << S(engine.description) << ",\n";
  out << "  \"inputs\": [";
  for (std::size_t i = 0; i < engine.inputs.size(); ++i) {
    const InputVariable& v = engine.inputs[i];
    out << (i ? ",\n" : "\n") << "    {\n";
    WriteVariableHead(out, v.name, v.description, v.enabled, v.minimum, v.maximum, v.lock_value_in_range);
    WriteTerms(out, v.terms);
    out << "    }";
  }
  out << (engine.inputs.empty() ? "],\n" : "\n  ],\n");
  out << "  \"outputs\": [";
  for (std::size_t i = 0; i < engine.outputs.size(); ++i) {
    const OutputVariable& v = engine.outputs[i];
    out << (i ? ",\n" : "\n") << "    {\n";
    WriteVariableHead(out, v.name, v.description, v.enabled, v.minimum, v.maximum, v.lock_value_in_range);
    out << "      \"aggregation\": " << OrNull(v.aggregation, &SNormName) << ",\n";
    const Defuzzifier& d = v.defuzzifier;
    if (d.kind == DefuzzifierKind::kNone) {
      out << "      \"defuzzifier\": null,\n";
    } else if (IsIntegral(d.kind)) {
      out << "      \"defuzzifier\": {\"type\": " << S(DefuzzifierName(d.kind)) << ", \"resolution\": " << d.resolution << "},\n";
    } else {
      out << "      \"defuzzifier\": {\"type\": " << S(DefuzzifierName(d.kind))
          << ", \"weighted_type\": " << S(WeightedTypeName(d.type)) << "},\n";
    }
    out << "      \"default\": " << N(v.default_value) << ",\n";
    if (v.lock_previous_value) out << "      \"lock_previous\": true,\n";
    WriteTerms(out, v.terms);
    out << "    }";
  }
  out << (engine.outputs.empty() ? "],\n" : "\n  ],\n");
  out << "  \"rule_blocks\": [";
  for (std::size_t b = 0; b < engine.rule_blocks.size(); ++b) {
    const RuleBlock& block = engine.rule_blocks[b];
    out << (b ? ",\n" : "\n") << "    {\n";
    out << "      \"name\": " << S(block.name) << ",\n";
    if (!block.description.empty()) out << "      \"description\": " << S(block.description) << ",\n";
    if (!block.enabled) out << "      \"enabled\": false,\n";
    out << "      \"conjunction\": " << OrNull(block.conjunction, &TNormName) << ",\n";
    out << "      \"disjunction\": " << OrNull(block.disjunction, &SNormName) << ",\n";
    out << "      \"implication\": " << OrNull(block.implication, &TNormName) << ",\n";
    const Activation& a = block.activation;
    out << "      \"activation\": {\"type\": " << S(ActivationName(a.kind));
    if (a.kind == ActivationKind::kFirst || a.kind == ActivationKind::kLast || a.kind == ActivationKind::kHighest ||
        a.kind == ActivationKind::kLowest) {
      out << ", \"count\": " << a.count;
    }
    if (a.kind == ActivationKind::kFirst || a.kind == ActivationKind::kLast || a.kind == ActivationKind::kThreshold) {
      out << ", \"threshold\": " << N(a.threshold);
    }
    if (a.kind == ActivationKind::kThreshold) out << ", \"comparison\": " << S(ComparisonName(a.comparison));
    out << "},\n";
    out << "      \"rules\": [";
    for (std::size_t r = 0; r < block.rules.size(); ++r) {
      const Rule& rule = block.rules[r];
      out << (r ? ",\n" : "\n") << "        ";
      const std::string text = S(FormatRule(engine, rule, RuleSyntax::Json()));
      if (rule.enabled) {
        out << text;
      } else {
        out << "{\"rule\": " << text << ", \"enabled\": false}";
      }
    }
    out << (block.rules.empty() ? "]\n" : "\n      ]\n");
    out << "    }";
  }
  out << (engine.rule_blocks.empty() ? "]\n" : "\n  ]\n");
  out << "}\n";
  return out.str();
}

}  // namespace flctune::core
