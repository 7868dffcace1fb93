// Rule-set format dispatch by file extension.
#include "flctune/core/formats.hpp"

#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "flctune/base/error.hpp"
#include "flctune/core/fcl.hpp"
#include "flctune/core/fis.hpp"
#include "flctune/core/fll.hpp"
#include "flctune/core/json_format.hpp"
#include "formats_common.hpp"

namespace flctune::core {
namespace {

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

}  // namespace

const char* ToString(RuleSetFormat format) {
  switch (format) {
    case RuleSetFormat::kFll: return "fll";
    case RuleSetFormat::kFis: return "fis";
    case RuleSetFormat::kFcl: return "fcl";
    case RuleSetFormat::kJson: return "json";
  }
  return "?";
}

std::optional<RuleSetFormat> RuleSetFormatFromString(std::string_view name) {
  const std::string n = Lower(name);
  if (n == "fll") return RuleSetFormat::kFll;
  if (n == "fis") return RuleSetFormat::kFis;
  if (n == "fcl") return RuleSetFormat::kFcl;
  if (n == "json") return RuleSetFormat::kJson;
  return std::nullopt;
}

RuleSetFormat FormatFromPath(const std::string& path) {
  const std::string extension = std::filesystem::path(path).extension().string();
  const std::optional<RuleSetFormat> f =
      extension.size() > 1 ? RuleSetFormatFromString(std::string_view(extension).substr(1)) : std::nullopt;
  if (!f) {
    throw ParseError(path, 0,
                     (extension.empty() ? std::string("no file extension") : "unknown rule-set extension '" + extension + "'") +
                         "; expected .fll, .fis, .fcl or .json");
  }
  return *f;
}

Engine ReadRuleSet(const std::string& text, RuleSetFormat format, const std::string& source_name) {
  switch (format) {
    case RuleSetFormat::kFll: return ReadFll(text, source_name);
    case RuleSetFormat::kFis: return ReadFis(text, source_name);
    case RuleSetFormat::kFcl: return ReadFcl(text, source_name);
    case RuleSetFormat::kJson: return ReadJson(text, source_name);
  }
  throw ParseError(source_name, 0, "unknown rule-set format");
}

std::string ReadTextFile(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw ParseError(path, 0, "cannot open: no such file");
  if (!std::filesystem::is_regular_file(path, ec)) throw ParseError(path, 0, "cannot open: not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParseError(path, 0, "cannot open: permission denied or unreadable");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

Engine ReadRuleSetFile(const std::string& path) {
  const RuleSetFormat format = FormatFromPath(path);
  Engine engine = ReadRuleSet(ReadTextFile(path), format, path);
  formats_detail::ValidateOrThrow(engine, path);
  return engine;
}

std::string WriteRuleSet(const Engine& engine, RuleSetFormat format) {
  switch (format) {
    case RuleSetFormat::kFll: return WriteFll(engine);
    case RuleSetFormat::kFis: return WriteFis(engine);
    case RuleSetFormat::kFcl: return WriteFcl(engine);
    case RuleSetFormat::kJson: return WriteJson(engine);
  }
  return std::string();
}

std::vector<std::string> RuleSetProblems(const Engine& engine) {
  std::vector<std::string> problems = engine.Validate();
  if (engine.outputs.empty()) problems.push_back("the engine has no output variables (nothing to infer)");
  std::size_t rules = 0;
  for (const RuleBlock& block : engine.rule_blocks) rules += block.rules.size();
  if (rules == 0) problems.push_back("the engine has no rules (every output would only ever be its default value)");
  return problems;
}

}  // namespace flctune::core
