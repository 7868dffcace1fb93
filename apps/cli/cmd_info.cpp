// `flctune info RULESET [--json FILE|-]`: what a rule set contains
// (variables, terms, rules, inference settings) and what kind of engine it
// is, with fuzzylite's reasons. Configuration problems are listed all at
// once; any makes the command exit 1 after printing. --json writes the same
// as JSON (`-`: to stdout, instead of the text).
#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "output.hpp"
#include "flctune/base/error.hpp"
#include "flctune/core/evaluate.hpp"
#include "flctune/core/formats.hpp"
#include "flctune/core/norms.hpp"
#include "flctune/core/numbers.hpp"
#include "flctune/core/rule.hpp"

namespace flctune::cli {
namespace {

struct InfoArgs {
  std::string ruleset;
  std::string json;
};

std::string TermText(const core::Term& t) {
  std::string out = t.name + " " + core::ToString(t.kind) + "(";
  for (std::size_t i = 0; i < t.parameters.size(); ++i) out += (i ? " " : "") + core::FormatNumber(t.parameters[i]);
  out += ")";
  if (t.height != 1.0) out += " height " + core::FormatNumber(t.height);
  return out;
}

std::string Range(double lo, double hi) { return "[" + core::FormatNumber(lo) + ", " + core::FormatNumber(hi) + "]"; }

std::string DefuzzifierText(const core::Defuzzifier& d) {
  std::string out = core::ToString(d.kind);
  if (core::IsIntegral(d.kind)) out += " (resolution " + std::to_string(d.resolution) + ")";
  if (core::IsWeighted(d.kind)) out += std::string(" (") + core::ToString(d.type) + ")";
  return out;
}

std::string ActivationText(const core::Activation& a) {
  std::string out = core::ToString(a.kind);
  switch (a.kind) {
    case core::ActivationKind::kFirst:
    case core::ActivationKind::kLast:
      out += " " + std::to_string(a.count) + " rule(s) with degree >= " + core::FormatNumber(a.threshold);
      break;
    case core::ActivationKind::kHighest:
    case core::ActivationKind::kLowest:
      out += " " + std::to_string(a.count) + " rule(s)";
      break;
    case core::ActivationKind::kThreshold:
      out += std::string(" degree ") + core::ToString(a.comparison) + " " + core::FormatNumber(a.threshold);
      break;
    default:
      break;
  }
  return out;
}

nlohmann::json Num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json TermsJson(const std::vector<core::Term>& terms) {
  nlohmann::json out = nlohmann::json::array();
  for (const core::Term& t : terms) {
    nlohmann::json p = nlohmann::json::array();
    for (double v : t.parameters) p.push_back(Num(v));
    out.push_back({{"name", t.name}, {"kind", core::ToString(t.kind)}, {"parameters", p}, {"height", Num(t.height)}});
  }
  return out;
}

nlohmann::json InfoJson(const InfoArgs& a, const core::Engine& e, core::EngineType type, const std::string& reason,
                        const std::vector<std::string>& problems) {
  nlohmann::json j;
  j["file"] = a.ruleset;
  j["format"] = core::ToString(core::FormatFromPath(a.ruleset));
  j["name"] = e.name;
  j["description"] = e.description;
  j["type"] = core::ToString(type);
  nlohmann::json reasons = nlohmann::json::array();
  std::istringstream lines(reason);
  for (std::string line; std::getline(lines, line);) reasons.push_back(line);
  j["type_reasons"] = reasons;
  nlohmann::json inputs = nlohmann::json::array(), outputs = nlohmann::json::array(), blocks = nlohmann::json::array();
  for (const core::InputVariable& v : e.inputs) {
    inputs.push_back({{"name", v.name}, {"minimum", Num(v.minimum)}, {"maximum", Num(v.maximum)}, {"enabled", v.enabled},
                      {"lock_range", v.lock_value_in_range}, {"terms", TermsJson(v.terms)}});
  }
  for (const core::OutputVariable& v : e.outputs) {
    outputs.push_back({{"name", v.name}, {"minimum", Num(v.minimum)}, {"maximum", Num(v.maximum)},
                       {"enabled", v.enabled}, {"lock_range", v.lock_value_in_range},
                       {"aggregation", v.aggregation ? core::ToString(*v.aggregation) : "none"},
                       {"defuzzifier", DefuzzifierText(v.defuzzifier)}, {"default", Num(v.default_value)},
                       {"lock_previous", v.lock_previous_value}, {"terms", TermsJson(v.terms)}});
  }
  for (const core::RuleBlock& b : e.rule_blocks) {
    nlohmann::json rules = nlohmann::json::array();
    for (const core::Rule& r : b.rules) rules.push_back({{"text", core::FormatRule(e, r)}, {"enabled", r.enabled}});
    blocks.push_back({{"name", b.name}, {"enabled", b.enabled},
                      {"conjunction", b.conjunction ? core::ToString(*b.conjunction) : "none"},
                      {"disjunction", b.disjunction ? core::ToString(*b.disjunction) : "none"},
                      {"implication", b.implication ? core::ToString(*b.implication) : "none"},
                      {"activation", ActivationText(b.activation)}, {"rules", rules}});
  }
  j["inputs"] = inputs;
  j["outputs"] = outputs;
  j["rule_blocks"] = blocks;
  j["validation"] = {{"ok", problems.empty()}, {"problems", problems}};
  return j;
}

void RunInfo(const InfoArgs& a) {
  // Parse only: info lists an invalid engine's problems instead of refusing it.
  const core::Engine e = core::ReadRuleSet(core::ReadTextFile(a.ruleset), core::FormatFromPath(a.ruleset), a.ruleset);
  std::ostringstream out;
  out << "Engine: " << (e.name.empty() ? "(unnamed)" : e.name) << "  [" << a.ruleset << ", "
      << core::ToString(core::FormatFromPath(a.ruleset)) << "]\n";
  if (!e.description.empty()) out << "  " << e.description << "\n";
  std::string reason;
  const core::EngineType type = core::InferEngineType(e, &reason);
  out << "Type: " << core::ToString(type) << "\n";
  std::istringstream reasons(reason);
  for (std::string line; std::getline(reasons, line);) out << "  " << line << "\n";

  out << "Inputs (" << e.inputs.size() << "):\n";
  for (const core::InputVariable& v : e.inputs) {
    out << "  " << v.name << " " << Range(v.minimum, v.maximum) << (v.enabled ? "" : " disabled")
        << (v.lock_value_in_range ? " lock-range" : "") << ", " << v.terms.size() << " terms\n";
    for (const core::Term& t : v.terms) out << "    " << TermText(t) << "\n";
  }
  out << "Outputs (" << e.outputs.size() << "):\n";
  for (const core::OutputVariable& v : e.outputs) {
    out << "  " << v.name << " " << Range(v.minimum, v.maximum) << (v.enabled ? "" : " disabled")
        << (v.lock_value_in_range ? " lock-range" : "") << ", " << v.terms.size() << " terms\n"
        << "    aggregation " << (v.aggregation ? core::ToString(*v.aggregation) : "none") << ", defuzzifier "
        << DefuzzifierText(v.defuzzifier) << ", default " << core::FormatNumber(v.default_value)
        << (v.lock_previous_value ? ", lock-previous" : "") << "\n";
    for (const core::Term& t : v.terms) out << "    " << TermText(t) << "\n";
  }
  out << "Rule blocks (" << e.rule_blocks.size() << "):\n";
  for (const core::RuleBlock& b : e.rule_blocks) {
    out << "  " << (b.name.empty() ? "(unnamed)" : b.name) << (b.enabled ? "" : " disabled") << ": "
        << b.rules.size() << " rules; conjunction " << (b.conjunction ? core::ToString(*b.conjunction) : "none")
        << ", disjunction " << (b.disjunction ? core::ToString(*b.disjunction) : "none") << ", implication "
        << (b.implication ? core::ToString(*b.implication) : "none") << ", activation "
        << ActivationText(b.activation) << "\n";
    int i = 0;
    for (const core::Rule& r : b.rules) {
      out << "    " << ++i << ". " << core::FormatRule(e, r) << (r.enabled ? "" : "   (disabled)") << "\n";
    }
  }
  const std::vector<std::string> problems = core::RuleSetProblems(e);
  if (problems.empty()) {
    out << "Validation: ok\n";
  } else {
    out << "Validation: " << problems.size() << " problem" << (problems.size() == 1 ? "" : "s") << "\n";
    for (const std::string& p : problems) out << "  - " << p << "\n";
  }
  if (a.json != "-") std::cout << out.str() << std::flush;
  if (!a.json.empty()) WriteOutput(a.json, InfoJson(a, e, type, reason, problems).dump(2) + "\n");
  if (!problems.empty()) {
    throw ParseError(a.ruleset, 0, "the rule set is not valid (" + std::to_string(problems.size()) + " problems, listed above)");
  }
}

}  // namespace

void AddInfoCommand(CLI::App& app) {
  auto args = std::make_shared<InfoArgs>();
  CLI::App* sub = app.add_subcommand(
      "info", "Describe a rule set: variables, terms, rules, inference settings and engine type (with reasons).");
  sub->add_option("ruleset", args->ruleset, "Rule set: .fll, .fis, .fcl or .json (chosen by extension)")->required();
  sub->add_option("--json", args->json, "Also write it all as JSON to FILE; - = stdout instead of the text");
  sub->callback([args] { RunInfo(*args); });
}

}  // namespace flctune::cli
