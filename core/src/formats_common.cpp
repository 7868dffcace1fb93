#include "formats_common.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <system_error>

#include "flctune/base/numbers.hpp"
#include "flctune/base/error.hpp"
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
  // The one number reader (base/numbers.hpp), throwing: every format reads
  // the same spellings the same way (1e-400 is 0 everywhere, 1e400 an error).
  if (const std::optional<double> v = base::ParseNumber(s)) return *v;
  const bool numeric = !s.empty() && s.find_first_not_of("0123456789.eE+-") == std::string_view::npos &&
                       s.find_first_of("0123456789") != std::string_view::npos;
  if (numeric) throw std::invalid_argument("number " + Quote(s) + " does not fit a double (largest about 1.8e308)");
  throw std::invalid_argument("expected a number, found " + Quote(s));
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
