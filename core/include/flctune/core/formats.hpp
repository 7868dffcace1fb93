// Rule-set formats: one entry point that picks FLL, FIS, FCL or JSON.
//
//   extension   format                                    reader / writer
//   .fll        fuzzylite 6 FLL                           fll.hpp
//   .fis        MATLAB Fuzzy Logic Toolbox FIS            fis.hpp
//   .fcl        IEC 61131-7 FCL (jFuzzyLogic, fuzzylite)  fcl.hpp
//   .json       flctune's JSON schema                     json_format.hpp
// Extensions match case-insensitively ("TIPPER.FIS" is FIS).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>
#include <string_view>

#include "flctune/core/engine.hpp"

namespace flctune::core {

enum class RuleSetFormat : std::uint8_t { kFll, kFis, kFcl, kJson };

// "fll", "fis", "fcl", "json" (the extension without the dot).
const char* ToString(RuleSetFormat format);
// Inverse of ToString, case-insensitive; nullopt for anything else.
std::optional<RuleSetFormat> RuleSetFormatFromString(std::string_view name);

// The format of `path` by its extension.
// Throws flctune::ParseError(path, 0, "unknown rule-set extension '.x'; expected .fll, .fis, .fcl or .json").
RuleSetFormat FormatFromPath(const std::string& path);

// Parses `text` in `format`; errors are flctune::ParseError located in
// `source_name`. Parsing only: an FLL engine that parses but cannot be
// evaluated is returned as is, so `flctune info` can list its problems
// (the FIS, FCL and JSON readers validate as they read).
Engine ReadRuleSet(const std::string& text, RuleSetFormat format, const std::string& source_name);

// The entry point for tools: reads the file at `path`, dispatches on its
// extension and checks Engine::Validate(), so the engine returned can be
// evaluated and compiled.
// Throws flctune::ParseError(path, 0, ...) when the file cannot be opened or
// is not a regular file, the extension is unknown, or the engine is invalid
// (the message lists every problem); otherwise whatever the format's reader throws.
Engine ReadRuleSetFile(const std::string& path);

// The whole file at `path` as bytes. Throws flctune::ParseError(path, 0,
// "cannot open: ...") when it is missing, not a regular file or unreadable.
std::string ReadTextFile(const std::string& path);

// Writes `engine` in `format`.
std::string WriteRuleSet(const Engine& engine, RuleSetFormat format);

// What makes `engine` unusable as a rule set: Engine::Validate()'s problems,
// plus "no output variables" and "no rules" (such an engine evaluates, to
// nothing). Every reader refuses an engine with any of them (a ParseError
// with line 0 listing them all), so an empty or output-less file is never
// loaded as a controller; `flctune info` lists them.
std::vector<std::string> RuleSetProblems(const Engine& engine);

}  // namespace flctune::core
