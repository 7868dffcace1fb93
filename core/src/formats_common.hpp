// Private helpers shared by the FIS, FCL and JSON readers and writers:
// exact number text, fuzzylite spellings of the enums, term arity, and a
// small rule-text parser/printer (the FLL rule grammar of engine.hpp, with
// case-insensitive keywords so FCL's "IF x IS y THEN" reads the same).
//
// Errors inside these helpers are std::invalid_argument with a message
// only; each reader wraps them into flctune::ParseError with its line.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "flctune/core/engine.hpp"
#include "flctune/core/norms.hpp"  // IsIntegral, enum names

namespace flctune::core::formats_detail {

// ---- text -----------------------------------------------------------------
std::string Trim(std::string_view s);
std::string Lower(std::string_view s);
std::string Upper(std::string_view s);
bool IEquals(std::string_view a, std::string_view b);
// Splits on runs of whitespace.
std::vector<std::string> SplitWords(std::string_view s);
// `s` made safe to print in an error: at most 40 characters, non-printable
// bytes as \xNN, in quotes ("'abc'"); "end of line" for an empty string.
std::string Quote(std::string_view s);
// fuzzylite's Op::validName: keeps [A-Za-z0-9_.], drops the rest; "unnamed"
// when nothing is left. Names in rule text must survive this.
std::string ValidName(std::string_view s);
bool IsValidName(std::string_view s);

// ---- numbers --------------------------------------------------------------
// Parses the whole of `s` as a double: decimal or exponent notation, an
// optional sign, "nan", "inf", "infinity" (any case). Throws
// std::invalid_argument naming the token when it is not a number or does not
// fit a double (1e400, 500-digit numbers): never silently rounds to inf/0.
double ParseNumber(std::string_view s);
// Shortest text that parses back to exactly `x` ("nan", "inf", "-inf").
std::string FormatNumber(double x);

// ---- fuzzylite spellings (FLL class names) ----------------------------------
std::string TermKindName(TermKind k);
std::optional<TermKind> TermKindFromName(std::string_view name);
std::string TNormName(TNorm n);
std::optional<TNorm> TNormFromName(std::string_view name);
std::string SNormName(SNorm n);
std::optional<SNorm> SNormFromName(std::string_view name);
std::string DefuzzifierName(DefuzzifierKind k);  // "none" for kNone
std::optional<DefuzzifierKind> DefuzzifierFromName(std::string_view name);
std::string WeightedTypeName(WeightedType t);
std::optional<WeightedType> WeightedTypeFromName(std::string_view name);
std::string ActivationName(ActivationKind k);
std::optional<ActivationKind> ActivationFromName(std::string_view name);
std::string ComparisonName(Comparison c);  // "<", "<=", "==", "!=", ">=", ">"
std::optional<Comparison> ComparisonFromName(std::string_view name);
std::string HedgeName(Hedge h);
std::optional<Hedge> HedgeFromName(std::string_view name);  // case-insensitive

// FLL-style property values: "Centroid 200", "WeightedAverage TakagiSugeno",
// "none"; "General", "Highest 2", "First 1 0.5", "Threshold >= 0.5".
std::string FormatDefuzzifier(const Defuzzifier& d);
Defuzzifier ParseDefuzzifier(std::string_view text);     // throws invalid_argument
std::string FormatActivation(const Activation& a);
Activation ParseActivation(std::string_view text);       // throws invalid_argument

// ---- terms ------------------------------------------------------------------
// Builds a term from parameters in FLL order where a trailing extra number is
// the height (as fuzzylite's Term::configure). Discrete takes pairs (an odd
// count: the last is the height); Linear takes exactly `n_inputs + 1`
// coefficients; Constant exactly one. Throws invalid_argument
// "Triangle takes 3 parameters (4 with height), found 2".
Term MakeTerm(std::string name, TermKind kind, const std::vector<double>& values, int n_inputs);
// A term from its FLL text after the name, "Triangle 0 1 2" (the kind, then
// MakeTerm's values): the annotations of the FIS and FCL writers. Throws
// invalid_argument for an unknown kind, a bad number or a bad count.
Term ParseTermText(std::string name, std::string_view text, int n_inputs);
// Parameters in FLL order followed by the height when it is not 1.
std::vector<double> TermValuesWithHeight(const Term& t);

// Rule text: core/rule.hpp (ParseRule/FormatRule with RuleSyntax::Fcl() or Json()).

// Throws flctune::ParseError(source, 0, ...) listing Engine::Validate()'s
// messages when the engine is not valid.
void ValidateOrThrow(const Engine& engine, const std::string& source_name);

}  // namespace flctune::core::formats_detail
