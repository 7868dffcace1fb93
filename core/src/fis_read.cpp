// ReadFis: MATLAB/Octave FIS text to an Engine (see fis.hpp), with the
// '%flctune' trailer (and the older inline '#flctune' annotations) applied.
#include "flctune/core/fis.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "fis_names.hpp"
#include "flctune/base/error.hpp"
#include "formats_common.hpp"

namespace flctune::core {

using namespace formats_detail;
using namespace fis_detail;

namespace {

struct Line {
  int number = 0;
  std::string text;  // comments and quotes removed, trimmed
};

struct Annotation {
  int line = 0;
  std::string key;
  std::string value;
};

// One '%flctune <scope> <key>: <value>' line of the trailer block.
struct TrailerEntry {
  int line = 0;
  std::vector<std::string> words;  // the scope and key, e.g. {input, 2, lock-range}
  std::string value;
  int index = 0;  // N (1-based); 0 for engine
  int term = 0;   // M of "term M"; 0 otherwise
};

enum class SectionKind { kSystem, kInput, kOutput, kRules };

struct Section {
  SectionKind kind = SectionKind::kSystem;
  int header_line = 0;
  std::vector<Line> lines;
  std::vector<Annotation> annotations;  // [Input]/[Output]/[System]
};

constexpr const char* kAnnotation = "#flctune";  // inline annotations (flctune before issue 15)
constexpr const char* kRuleBlockComment = "# RuleBlock";

class FisReader {
 public:
  FisReader(const std::string& text, const std::string& source) : text_(text), source_(source) {}

  Engine Read() {
    Split();
    if (sections_.empty()) Fail(lines_seen_ > 0 ? 1 : 0, "expected [System], found no section (empty file?)");
    const Section* system = nullptr;
    const Section* rules = nullptr;
    std::vector<const Section*> inputs, outputs;
    for (const Section& s : sections_) {
      switch (s.kind) {
        case SectionKind::kSystem:
          if (system) Fail(s.header_line, "expected one [System] section, found a second");
          system = &s;
          break;
        case SectionKind::kInput: inputs.push_back(&s); break;
        case SectionKind::kOutput: outputs.push_back(&s); break;
        case SectionKind::kRules:
          if (rules) Fail(s.header_line, "expected one [Rules] section, found a second");
          rules = &s;
          break;
      }
    }
    if (!system) Fail(sections_.front().header_line, "expected a [System] section, found none");
    ReadSystem(*system);
    for (const Section* s : inputs) ReadVariable(*s, true);
    for (const Section* s : outputs) ReadVariable(*s, false);
    ApplyTrailerTerms();
    CheckCount(num_inputs_, static_cast<int>(engine_.inputs.size()), "NumInputs", "[Input]");
    CheckCount(num_outputs_, static_cast<int>(engine_.outputs.size()), "NumOutputs", "[Output]");
    if (!rules) Fail(last_line_, "expected a [Rules] section, found end of file (truncated?)");
    ReadRules(*rules);
    ApplyTrailerBlocks();
    int total_rules = 0;
    for (const auto& b : engine_.rule_blocks) total_rules += static_cast<int>(b.rules.size());
    CheckCount(num_rules_, total_rules, "NumRules", "rule rows");
    Configure();
    ApplyTrailerSettings();
    ValidateOrThrow(engine_, source_);
    return std::move(engine_);
  }

 private:
  [[noreturn]] void Fail(int line, const std::string& message) const { throw ParseError(source_, line, message); }

  void CheckCount(const std::pair<int, int>& declared, int found, const char* key, const char* what) const {
    if (declared.second > 0 && declared.first != found) {
      Fail(declared.second, std::string(key) + "=" + std::to_string(declared.first) + " but the file has " +
                                std::to_string(found) + " " + what + " (truncated file?)");
    }
  }

  void Split() {
    std::istringstream in(text_);
    std::string raw;
    int number = 0;
    Section* current = nullptr;
    bool in_rules = false;
    while (std::getline(in, raw)) {
      ++number;
      last_line_ = number;
      if (!raw.empty() && raw.back() == '\r') raw.pop_back();
      std::string trimmed = Trim(raw);
      if (!trimmed.empty()) ++lines_seen_;
      // Annotations and fuzzylite's block separators are comments to every
      // other reader; recognise them before comments are stripped.
      if (trimmed.rfind(kTrailer, 0) == 0) {
        trailer_.push_back(ParseTrailer(trimmed, number));
        continue;
      }
      if (trimmed.rfind(kAnnotation, 0) == 0) {
        if (!current) Fail(number, "expected a section before " + Quote(trimmed));
        Annotation a = ParseAnnotation(trimmed, number);
        if (in_rules) {
          rule_events_.push_back({number, "", a});
        } else {
          current->annotations.push_back(a);
        }
        continue;
      }
      if (in_rules && trimmed.rfind(kRuleBlockComment, 0) == 0) {
        Annotation a{number, "#block", Trim(trimmed.substr(std::string(kRuleBlockComment).size()))};
        rule_events_.push_back({number, "", a});
        continue;
      }
      std::string line = raw;
      std::size_t cut = std::min(line.find("//"), line.find('#'));
      if (cut != std::string::npos) line.resize(cut);
      line = Trim(line);
      if (line.empty() || line[0] == '%') continue;
      std::string unquoted;
      for (char c : line) {
        if (c != '\'') unquoted += c;
      }
      line = Trim(unquoted);
      // A line of quotes only ('') would reach the rule rows as an empty
      // text, which means "annotation" there (and had no line).
      if (line.empty()) Fail(number, "expected a section, key or rule row, found only quotes " + Quote(Trim(raw)));
      if (line[0] == '[') {
        Section s;
        s.header_line = number;
        std::size_t close = line.find(']');
        if (close == std::string::npos || Trim(line.substr(close + 1)) != "") {
          Fail(number, "expected a section header like [Input1], found " + Quote(line));
        }
        std::string name = line.substr(1, close - 1);
        auto numbered = [&](const char* prefix, SectionKind kind, int expected) {
          std::string p(prefix);
          if (name.rfind(p, 0) != 0) return false;
          std::string digits = name.substr(p.size());
          if (digits != std::to_string(expected)) {
            Fail(number, "expected [" + p + std::to_string(expected) + "] (sections are numbered in order), found " +
                             Quote(line));
          }
          s.kind = kind;
          return true;
        };
        if (name == "System") {
          s.kind = SectionKind::kSystem;
        } else if (name == "Rules") {
          s.kind = SectionKind::kRules;
        } else if (numbered("Input", SectionKind::kInput, inputs_seen_ + 1)) {
          ++inputs_seen_;
        } else if (numbered("Output", SectionKind::kOutput, outputs_seen_ + 1)) {
          ++outputs_seen_;
        } else {
          Fail(number, "expected [System], [InputN], [OutputN] or [Rules], found " + Quote(line));
        }
        sections_.push_back(std::move(s));
        current = &sections_.back();
        in_rules = current->kind == SectionKind::kRules;
        continue;
      }
      if (!current) Fail(number, "expected a section header such as [System], found " + Quote(line));
      if (in_rules) {
        rule_events_.push_back({number, line, Annotation{}});
      } else {
        current->lines.push_back({number, line});
      }
    }
  }

  Annotation ParseAnnotation(const std::string& trimmed, int number) const {
    std::string body = Trim(trimmed.substr(std::string(kAnnotation).size()));
    std::size_t colon = body.find(':');
    if (colon == std::string::npos) Fail(number, "expected '#flctune key: value', found " + Quote(trimmed));
    return Annotation{number, Trim(body.substr(0, colon)), Trim(body.substr(colon + 1))};
  }

  // "%flctune input 2 term 1: Ramp 0.3 0" -> scope {input, 2, term, 1}, value.
  TrailerEntry ParseTrailer(const std::string& trimmed, int number) const {
    const std::string body = Trim(trimmed.substr(std::string(kTrailer).size()));
    const std::size_t colon = body.find(':');
    if (colon == std::string::npos) Fail(number, "expected '%flctune <scope> <key>: <value>', found " + Quote(trimmed));
    TrailerEntry t;
    t.line = number;
    t.words = SplitWords(body.substr(0, colon));
    t.value = Trim(body.substr(colon + 1));
    const std::size_t n = t.words.size();
    const std::string& w0 = n ? t.words[0] : std::string();
    const bool ok = (w0 == "engine" && n == 2) ||
                    ((w0 == "input" || w0 == "output" || w0 == "block" || w0 == "rule") && n == 3) ||
                    ((w0 == "input" || w0 == "output") && n == 4 && t.words[2] == "term");
    if (!ok) {
      Fail(number, "expected '%flctune' engine KEY, input|output|block|rule N KEY or input|output N term M, found " +
                       Quote(trimmed));
    }
    if (n >= 3) t.index = Index(t.words[1], number);
    if (n == 4) t.term = Index(t.words[3], number);
    return t;
  }

  int Index(const std::string& word, int line) const {
    const double v = Number(word, line);
    if (!(v >= 1 && v <= 1e6) || v != std::floor(v)) Fail(line, "expected an index >= 1, found " + Quote(word));
    return static_cast<int>(v);
  }

  // The trailer's terms replace the MATLAB stand-ins of the MF lines.
  void ApplyTrailerTerms() {
    for (const TrailerEntry& t : trailer_) {
      if (t.term == 0) continue;
      const bool input = t.words[0] == "input";
      const std::size_t count = input ? engine_.inputs.size() : engine_.outputs.size();
      if (static_cast<std::size_t>(t.index) > count) Fail(t.line, "no " + t.words[0] + " " + t.words[1]);
      std::vector<Term>& terms = input ? engine_.inputs[static_cast<std::size_t>(t.index - 1)].terms
                                       : engine_.outputs[static_cast<std::size_t>(t.index - 1)].terms;
      if (static_cast<std::size_t>(t.term) > terms.size()) Fail(t.line, "no term " + t.words[3] + " in " + t.words[0] + " " + t.words[1]);
      Term& term = terms[static_cast<std::size_t>(t.term - 1)];
      try {
        term = ParseTermText(term.name, t.value, static_cast<int>(engine_.inputs.size()));
      } catch (const std::invalid_argument& e) {
        Fail(t.line, "term " + Quote(term.name) + ": " + e.what());
      }
    }
  }

  // "block N first-rule: R" splits the rule rows into blocks (R ascending,
  // the first 1); "block N name: ..." names them.
  void ApplyTrailerBlocks() {
    std::vector<std::pair<int, const TrailerEntry*>> firsts;  // block index, entry
    for (const TrailerEntry& t : trailer_) {
      if (t.words[0] == "block" && t.words[2] == "first-rule") firsts.push_back({t.index, &t});
    }
    if (firsts.empty()) return;
    if (engine_.rule_blocks.size() != 1) {
      Fail(firsts.front().second->line, "'%flctune block N first-rule' with '# RuleBlock' lines in [Rules]");
    }
    std::vector<Rule> rules = std::move(engine_.rule_blocks.front().rules);
    engine_.rule_blocks.clear();
    int expected_first = 1;
    for (std::size_t b = 0; b < firsts.size(); ++b) {
      const TrailerEntry& t = *firsts[b].second;
      const int first = Index(t.value, t.line);
      const int next = b + 1 < firsts.size() ? Index(firsts[b + 1].second->value, firsts[b + 1].second->line)
                                              : static_cast<int>(rules.size()) + 1;
      if (firsts[b].first != static_cast<int>(b) + 1 || first != expected_first || next < first ||
          next > static_cast<int>(rules.size()) + 1) {
        Fail(t.line, "expected block " + std::to_string(b + 1) + " first-rule: " + std::to_string(expected_first) +
                         " (blocks in order, rules 1.." + std::to_string(rules.size()) + "), found " + Quote(t.value));
      }
      RuleBlock block;
      for (int r = first; r < next; ++r) block.rules.push_back(std::move(rules[static_cast<std::size_t>(r - 1)]));
      engine_.rule_blocks.push_back(std::move(block));
      expected_first = next;
    }
    block_annotations_.assign(engine_.rule_blocks.size(), {});
    for (const TrailerEntry& t : trailer_) {
      if (t.words[0] == "block" && t.words[2] == "name") {
        if (static_cast<std::size_t>(t.index) > engine_.rule_blocks.size()) Fail(t.line, "no block " + t.words[1]);
        engine_.rule_blocks[static_cast<std::size_t>(t.index - 1)].name = t.value;
      }
    }
  }

  // Everything else, after Configure() (as the inline annotations).
  void ApplyTrailerSettings() {
    std::vector<Rule*> rows;
    for (RuleBlock& b : engine_.rule_blocks) {
      for (Rule& r : b.rules) rows.push_back(&r);
    }
    for (const TrailerEntry& t : trailer_) {
      const std::string& scope = t.words[0];
      if (t.term != 0) continue;
      const std::string& key = t.words.back();
      const Annotation a{t.line, key, t.value};
      const auto i = static_cast<std::size_t>(t.index - 1);
      if (scope == "engine") {
        if (key != "description") Fail(t.line, "unknown engine annotation " + Quote(key));
        engine_.description = t.value;
      } else if (scope == "input") {
        if (i >= engine_.inputs.size()) Fail(t.line, "no input " + t.words[1]);
        ApplyVariable(a, engine_.inputs[i], nullptr);
      } else if (scope == "output") {
        if (i >= engine_.outputs.size()) Fail(t.line, "no output " + t.words[1]);
        ApplyVariable(a, engine_.outputs[i], &engine_.outputs[i]);
      } else if (scope == "block") {
        if (key == "first-rule" || key == "name") continue;
        if (i >= engine_.rule_blocks.size()) Fail(t.line, "no block " + t.words[1]);
        ApplyBlock(a, engine_.rule_blocks[i]);
      } else {
        if (i >= rows.size()) Fail(t.line, "no rule " + t.words[1]);
        if (key != "enabled") Fail(t.line, "unknown rule annotation " + Quote(key));
        rows[i]->enabled = Bool(a);
      }
    }
  }

  static std::pair<std::string, std::string> KeyValue(const Line& l, const FisReader& r) {
    std::size_t eq = l.text.find('=');
    if (eq == std::string::npos) r.Fail(l.number, "expected Key=Value, found " + Quote(l.text));
    return {Trim(l.text.substr(0, eq)), Trim(l.text.substr(eq + 1))};
  }

  double Number(const std::string& s, int line) const {
    try {
      return ParseNumber(s);
    } catch (const std::invalid_argument& e) {
      Fail(line, e.what());
    }
  }

  int Count(const std::string& s, int line, const std::string& key) const {
    double v = Number(s, line);
    if (!(v >= 0 && v <= 1e6) || v != std::floor(v)) {
      Fail(line, "expected a count for " + key + ", found " + Quote(s));
    }
    return static_cast<int>(v);
  }

  bool Flag(const std::string& s, int line, const std::string& key) const {
    double v = Number(s, line);
    if (v != 0.0 && v != 1.0) Fail(line, "expected 0 or 1 for " + key + ", found " + Quote(s));
    return v == 1.0;
  }

  void ReadSystem(const Section& s) {
    for (const Line& l : s.lines) {
      auto [key, value] = KeyValue(l, *this);
      if (key == "Name") {
        engine_.name = value;  // not referenced by rules: kept as written (as fuzzylite)
      } else if (key == "Type") {
        if (value != "mamdani" && value != "sugeno" && value != "tsukamoto" && value != "inverse tsukamoto" &&
            value != "hybrid" && value != "larsen" && value != "unknown") {
          Fail(l.number, "expected Type mamdani, sugeno, tsukamoto or hybrid, found " + Quote(value));
        }
      } else if (key == "Version") {
        Number(value, l.number);
      } else if (key == "NumInputs") {
        num_inputs_ = {Count(value, l.number, key), l.number};
      } else if (key == "NumOutputs") {
        num_outputs_ = {Count(value, l.number, key), l.number};
      } else if (key == "NumRules") {
        num_rules_ = {Count(value, l.number, key), l.number};
      } else if (key == "AndMethod") {
        and_ = TNormMethod(value, l.number, key);
      } else if (key == "OrMethod") {
        or_ = SNormMethod(value, l.number, key);
      } else if (key == "ImpMethod") {
        imp_ = TNormMethod(value, l.number, key);
      } else if (key == "AggMethod") {
        agg_ = SNormMethod(value, l.number, key);
      } else if (key == "DefuzzMethod") {
        if (auto v = FisLookup(kFisDefuzzifiers, value)) {
          defuzz_ = static_cast<DefuzzifierKind>(*v);
        } else if (auto k = DefuzzifierFromName(value)) {
          defuzz_ = *k;
        } else {
          Fail(l.number, "unknown DefuzzMethod " + Quote(value) + " (centroid, bisector, mom, som, lom, wtaver, wtsum)");
        }
      } else {
        Fail(l.number, "unknown [System] key " + Quote(key));
      }
    }
    for (const Annotation& a : s.annotations) {
      if (a.key == "description") {
        engine_.description = a.value;
      } else {
        Fail(a.line, "unknown [System] annotation " + Quote(a.key) + " (description)");
      }
    }
  }

  std::optional<TNorm> TNormMethod(const std::string& v, int line, const std::string& key) const {
    if (v.empty() || v == "none") return std::nullopt;
    if (auto x = FisLookup(kFisTNorms, v)) return static_cast<TNorm>(*x);
    if (auto x = TNormFromName(v)) return x;
    Fail(line, "unknown " + key + " " + Quote(v) + " (min, prod, bounded_difference, drastic_product, "
               "einstein_product, hamacher_product, nilpotent_minimum)");
  }

  std::optional<SNorm> SNormMethod(const std::string& v, int line, const std::string& key) const {
    if (v.empty() || v == "none") return std::nullopt;
    if (auto x = FisLookup(kFisSNorms, v)) return static_cast<SNorm>(*x);
    if (auto x = SNormFromName(v)) return x;
    Fail(line, "unknown " + key + " " + Quote(v) + " (max, probor, bounded_sum, normalized_sum, drastic_sum, "
               "einstein_sum, hamacher_sum, nilpotent_maximum, sum)");
  }

  Term ReadTerm(const std::string& value, int line) const {
    std::size_t colon = value.find(':');
    if (colon == std::string::npos) Fail(line, "expected 'name':'type',[parameters], found " + Quote(value));
    std::string name = Trim(value.substr(0, colon));
    std::string rest = value.substr(colon + 1);
    std::size_t comma = rest.find(',');
    if (comma == std::string::npos) Fail(line, "expected 'name':'type',[parameters], found " + Quote(value));
    std::string type = Trim(rest.substr(0, comma));
    std::string params = Trim(rest.substr(comma + 1));
    if (params.size() < 2 || params.front() != '[' || params.back() != ']') {
      Fail(line, "expected [parameters] after the term type, found " + Quote(params));
    }
    if (type == "function") Fail(line, "term type 'function' (fuzzylite Function) is not supported");
    const FisType* fis_type = nullptr;
    for (const auto& t : FisTypes()) {
      if (type == t.name) fis_type = &t;
    }
    if (!fis_type) {
      Fail(line, "unknown term type " + Quote(type) + " (trimf, trapmf, gaussmf, gauss2mf, gbellmf, sigmf, dsigmf, "
                 "psigmf, smf, zmf, pimf, constant, linear, rampmf, rectmf, cosinemf, spikemf, concavemf, "
                 "binarymf, discretemf)");
    }
    std::string inner = params.substr(1, params.size() - 2);
    for (char& c : inner) {
      if (c == ',') c = ' ';
    }
    std::vector<double> values;
    for (const std::string& w : SplitWords(inner)) values.push_back(Number(w, line));
    std::vector<double> ordered = values;
    if (!fis_type->order.empty() && values.size() >= fis_type->order.size()) {
      for (std::size_t i = 0; i < fis_type->order.size(); ++i) ordered[i] = values[static_cast<std::size_t>(fis_type->order[i])];
    }
    try {
      return MakeTerm(ValidName(name), fis_type->kind, ordered, static_cast<int>(engine_.inputs.size()));
    } catch (const std::invalid_argument& e) {
      Fail(line, "term " + Quote(name) + " (" + type + "): " + e.what());
    }
  }

  void ReadVariable(const Section& s, bool input) {
    std::string name = "unnamed";
    double minimum = 0.0, maximum = 1.0;
    bool enabled = true, lock_range = false, lock_previous = false;
    double default_value = std::numeric_limits<double>::quiet_NaN();
    std::vector<Term> terms;
    std::pair<int, int> num_mfs{0, 0};
    for (const Line& l : s.lines) {
      auto [key, value] = KeyValue(l, *this);
      if (key == "Name") {
        name = ValidName(value);
      } else if (key == "Range") {
        std::vector<std::string> w;
        if (value.size() >= 2 && value.front() == '[' && value.back() == ']') {
          std::string inner = value.substr(1, value.size() - 2);
          for (char& c : inner) {
            if (c == ',') c = ' ';
          }
          w = SplitWords(inner);
        }
        if (w.size() != 2) Fail(l.number, "expected Range=[minimum maximum], found " + Quote(value));
        minimum = Number(w[0], l.number);
        maximum = Number(w[1], l.number);
        if (std::isnan(minimum) || std::isnan(maximum)) Fail(l.number, "Range must not be nan, found " + Quote(value));
      } else if (key == "NumMFs") {
        num_mfs = {Count(value, l.number, key), l.number};
      } else if (key.rfind("MF", 0) == 0 && key.size() > 2) {
        if (key.substr(2) != std::to_string(terms.size() + 1)) {
          Fail(l.number, "expected MF" + std::to_string(terms.size() + 1) + ", found " + Quote(key));
        }
        terms.push_back(ReadTerm(value, l.number));
      } else if (key == "Enabled") {
        enabled = Flag(value, l.number, key);
      } else if (!input && key == "Default") {
        default_value = Number(value, l.number);
      } else if (!input && key == "LockPrevious") {
        lock_previous = Flag(value, l.number, key);
      } else if (!input && key == "LockRange") {
        lock_range = Flag(value, l.number, key);
      } else {
        Fail(l.number, std::string("unknown [") + (input ? "Input" : "Output") + "] key " + Quote(key));
      }
    }
    if (num_mfs.second > 0 && num_mfs.first != static_cast<int>(terms.size())) {
      Fail(num_mfs.second, "NumMFs=" + std::to_string(num_mfs.first) + " but the section has " +
                               std::to_string(terms.size()) + " MF lines (truncated file?)");
    }
    if (input) {
      InputVariable v;
      v.name = name;
      v.minimum = minimum;
      v.maximum = maximum;
      v.enabled = enabled;
      v.terms = std::move(terms);
      engine_.inputs.push_back(std::move(v));
      input_annotations_.push_back(s.annotations);
    } else {
      OutputVariable v;
      v.name = name;
      v.minimum = minimum;
      v.maximum = maximum;
      v.enabled = enabled;
      v.lock_value_in_range = lock_range;
      v.lock_previous_value = lock_previous;
      v.default_value = default_value;
      v.terms = std::move(terms);
      engine_.outputs.push_back(std::move(v));
      output_annotations_.push_back(s.annotations);
    }
  }

  // "2.2" -> term index 1 with hedge very; returns false for code 0.
  bool Code(const std::string& word, int line, const std::vector<Term>& terms, const std::string& variable,
            bool conclusion, std::vector<Hedge>& hedges, int& term) const {
    double code = Number(word, line);
    if (!std::isfinite(code) || std::fabs(code) > 1e6) Fail(line, "expected a term code, found " + Quote(word));
    if (code == 0.0) return false;
    const double magnitude = std::fabs(code);
    const int whole = static_cast<int>(std::floor(magnitude + 1e-9));
    double fraction = magnitude - whole;
    if (fraction < 1e-6) fraction = 0.0;
    if (whole > static_cast<int>(terms.size())) {
      Fail(line, "term code " + word + " refers to term " + std::to_string(whole) + " of " + Quote(variable) +
                     ", which has " + std::to_string(terms.size()) + " terms");
    }
    hedges.clear();
    if (code < 0) hedges.push_back(Hedge::kNot);
    auto near = [&](double x) { return std::fabs(fraction - x) < 1e-6; };
    if (fraction == 0.0) {
    } else if (near(0.01)) {
      hedges.push_back(Hedge::kSeldom);
    } else if (near(0.05)) {
      hedges.push_back(Hedge::kSomewhat);
    } else if (near(0.2)) {
      hedges.push_back(Hedge::kVery);
    } else if (near(0.3)) {
      hedges.push_back(Hedge::kExtremely);
    } else if (near(0.4)) {
      hedges.push_back(Hedge::kVery);
      hedges.push_back(Hedge::kVery);
    } else if (near(0.99)) {
      hedges.push_back(Hedge::kAny);
    } else {
      Fail(line, "term code " + word + " has no hedge for fraction " + FormatNumber(fraction) +
                     " (.01 seldom, .05 somewhat, .2 very, .3 extremely, .4 very very, .99 any)");
    }
    const bool any = !hedges.empty() && hedges.back() == Hedge::kAny;
    if (any && conclusion) Fail(line, "hedge 'any' (code " + word + ") is not allowed for an output");
    if (any && whole != 0) Fail(line, "term code " + word + ": 'any' (.99) takes no term index");
    if (!any && whole == 0) Fail(line, "term code " + word + " has a hedge but no term index");
    term = any ? -1 : whole - 1;
    return true;
  }

  void ReadRules(const Section& s) {
    (void)s;
    RuleBlock* block = nullptr;
    auto new_block = [&](std::string name) {
      engine_.rule_blocks.emplace_back();
      engine_.rule_blocks.back().name = std::move(name);
      block_annotations_.emplace_back();
      block = &engine_.rule_blocks.back();
    };
    bool next_rule_disabled = false;
    for (const RuleEvent& ev : rule_events_) {
      if (ev.text.empty()) {
        if (ev.annotation.key == "#block") {
          new_block(ev.annotation.value);
        } else if (ev.annotation.key == "rule-enabled") {
          if (ev.annotation.value != "true" && ev.annotation.value != "false") {
            Fail(ev.line, "expected rule-enabled: true|false, found " + Quote(ev.annotation.value));
          }
          next_rule_disabled = ev.annotation.value == "false";
        } else {
          if (!block) new_block("");
          block_annotations_.back().push_back(ev.annotation);
        }
        continue;
      }
      if (!block) new_block("");
      Rule rule = ReadRule(ev.text, ev.line);
      rule.enabled = !next_rule_disabled;
      next_rule_disabled = false;
      block->rules.push_back(std::move(rule));
    }
  }

  Rule ReadRule(const std::string& text, int line) const {
    const std::string pattern = "expected a rule 'inputs, outputs (weight) : connector', found " + Quote(text);
    std::size_t comma = text.find(',');
    std::size_t open = text.find('(');
    std::size_t close = text.find(')');
    std::size_t colon = text.find(':');
    if (comma == std::string::npos || open == std::string::npos || close == std::string::npos ||
        colon == std::string::npos || !(comma < open && open < close && close < colon) ||
        text.find(',', comma + 1) != std::string::npos) {
      Fail(line, pattern);
    }
    std::vector<std::string> in_codes = SplitWords(text.substr(0, comma));
    std::vector<std::string> out_codes = SplitWords(text.substr(comma + 1, open - comma - 1));
    std::string weight_text = Trim(text.substr(open + 1, close - open - 1));
    if (!Trim(text.substr(close + 1, colon - close - 1)).empty()) Fail(line, pattern);
    std::string connector = Trim(text.substr(colon + 1));
    if (in_codes.size() != engine_.inputs.size()) {
      Fail(line, "expected " + std::to_string(engine_.inputs.size()) + " input codes, found " +
                     std::to_string(in_codes.size()));
    }
    if (out_codes.size() != engine_.outputs.size()) {
      Fail(line, "expected " + std::to_string(engine_.outputs.size()) + " output codes, found " +
                     std::to_string(out_codes.size()));
    }
    ExpressionNode::Kind op;
    if (connector == "1") {
      op = ExpressionNode::Kind::kAnd;
    } else if (connector == "2") {
      op = ExpressionNode::Kind::kOr;
    } else {
      Fail(line, "expected connector 1 (and) or 2 (or), found " + Quote(connector));
    }
    Rule rule;
    rule.weight = Number(weight_text, line);
    if (!(rule.weight >= 0.0 && rule.weight <= 1.0)) {
      Fail(line, "expected a rule weight in [0, 1], found " + Quote(weight_text));
    }
    Antecedent& a = rule.antecedent;
    for (std::size_t i = 0; i < in_codes.size(); ++i) {
      ExpressionNode n;
      n.kind = ExpressionNode::Kind::kProposition;
      if (!Code(in_codes[i], line, engine_.inputs[i].terms, engine_.inputs[i].name, false, n.proposition.hedges,
                n.proposition.term)) {
        continue;
      }
      n.proposition.variable = {VariableRef::Role::kInput, static_cast<int>(i)};
      a.nodes.push_back(n);
      const int leaf = static_cast<int>(a.nodes.size()) - 1;
      if (a.root < 0) {
        a.root = leaf;
      } else {
        ExpressionNode join;
        join.kind = op;
        join.left = a.root;
        join.right = leaf;
        a.nodes.push_back(join);
        a.root = static_cast<int>(a.nodes.size()) - 1;
      }
    }
    if (a.root < 0) Fail(line, "rule has no antecedent: every input code is 0");
    for (std::size_t i = 0; i < out_codes.size(); ++i) {
      Conclusion c;
      if (!Code(out_codes[i], line, engine_.outputs[i].terms, engine_.outputs[i].name, true, c.hedges, c.term)) {
        continue;
      }
      c.output = static_cast<int>(i);
      rule.consequent.push_back(c);
    }
    if (rule.consequent.empty()) Fail(line, "rule has no consequent: every output code is 0");
    return rule;
  }

  // engine->configure(...) of fuzzylite, then the annotations.
  void Configure() {
    for (RuleBlock& b : engine_.rule_blocks) {
      b.conjunction = and_;
      b.disjunction = or_;
      b.implication = imp_;
    }
    for (OutputVariable& o : engine_.outputs) {
      o.aggregation = agg_;
      bool all_tsk = !o.terms.empty();
      for (const Term& t : o.terms) all_tsk = all_tsk && (t.kind == TermKind::kConstant || t.kind == TermKind::kLinear);
      o.defuzzifier = Defuzzifier{};
      o.defuzzifier.kind = defuzz_;
      if (all_tsk && IsIntegral(defuzz_)) o.defuzzifier.kind = DefuzzifierKind::kWeightedAverage;
    }
    for (std::size_t i = 0; i < engine_.inputs.size(); ++i) {
      for (const Annotation& a : input_annotations_[i]) ApplyVariable(a, engine_.inputs[i], nullptr);
    }
    for (std::size_t i = 0; i < engine_.outputs.size(); ++i) {
      for (const Annotation& a : output_annotations_[i]) ApplyVariable(a, engine_.outputs[i], &engine_.outputs[i]);
    }
    for (std::size_t i = 0; i < engine_.rule_blocks.size(); ++i) {
      for (const Annotation& a : block_annotations_[i]) ApplyBlock(a, engine_.rule_blocks[i]);
    }
  }

  bool Bool(const Annotation& a) const {
    if (a.value == "true") return true;
    if (a.value == "false") return false;
    Fail(a.line, "expected " + a.key + ": true|false, found " + Quote(a.value));
  }

  template <typename V>
  void ApplyVariable(const Annotation& a, V& v, OutputVariable* o) const {
    try {
      if (a.key == "description") {
        v.description = a.value;
      } else if (a.key == "enabled") {
        v.enabled = Bool(a);
      } else if (a.key == "lock-range") {
        v.lock_value_in_range = Bool(a);
      } else if (o && a.key == "aggregation") {
        if (a.value == "none") {
          o->aggregation.reset();
        } else if (auto s = SNormFromName(a.value)) {
          o->aggregation = s;
        } else {
          Fail(a.line, "unknown aggregation " + Quote(a.value));
        }
      } else if (o && a.key == "defuzzifier") {
        o->defuzzifier = ParseDefuzzifier(a.value);
      } else if (o && a.key == "default") {
        o->default_value = Number(a.value, a.line);
      } else if (o && a.key == "lock-previous") {
        o->lock_previous_value = Bool(a);
      } else {
        Fail(a.line, "unknown variable annotation " + Quote(a.key));
      }
    } catch (const std::invalid_argument& e) {
      Fail(a.line, e.what());
    }
  }

  void ApplyBlock(const Annotation& a, RuleBlock& b) const {
    auto tnorm = [&]() -> std::optional<TNorm> {
      if (a.value == "none") return std::nullopt;
      if (auto t = TNormFromName(a.value)) return t;
      Fail(a.line, "unknown T-norm " + Quote(a.value));
    };
    try {
      if (a.key == "description") {
        b.description = a.value;
      } else if (a.key == "enabled") {
        b.enabled = Bool(a);
      } else if (a.key == "conjunction") {
        b.conjunction = tnorm();
      } else if (a.key == "implication") {
        b.implication = tnorm();
      } else if (a.key == "disjunction") {
        if (a.value == "none") {
          b.disjunction.reset();
        } else if (auto s = SNormFromName(a.value)) {
          b.disjunction = s;
        } else {
          Fail(a.line, "unknown S-norm " + Quote(a.value));
        }
      } else if (a.key == "activation") {
        b.activation = ParseActivation(a.value);
      } else {
        Fail(a.line, "unknown rule-block annotation " + Quote(a.key));
      }
    } catch (const std::invalid_argument& e) {
      Fail(a.line, e.what());
    }
  }

  struct RuleEvent {
    int line;
    std::string text;  // a rule row; empty for an annotation
    Annotation annotation;
  };

  const std::string& text_;
  const std::string& source_;
  std::vector<Section> sections_;
  std::vector<RuleEvent> rule_events_;
  std::vector<TrailerEntry> trailer_;
  int inputs_seen_ = 0, outputs_seen_ = 0, lines_seen_ = 0, last_line_ = 0;
  Engine engine_;
  std::pair<int, int> num_inputs_{0, 0}, num_outputs_{0, 0}, num_rules_{0, 0};  // value, line
  std::optional<TNorm> and_, imp_;
  std::optional<SNorm> or_, agg_;
  DefuzzifierKind defuzz_ = DefuzzifierKind::kNone;
  std::vector<std::vector<Annotation>> input_annotations_, output_annotations_, block_annotations_;
};

}  // namespace

Engine ReadFis(const std::string& text, const std::string& source_name) {
  return FisReader(text, source_name).Read();
}

}  // namespace flctune::core
