// Rule text <-> Rule: the one rule grammar of flctune, shared by FLL, FCL and
// JSON (fuzzylite's grammar), resolved against an engine.
//
//   rule        := "if" antecedent "then" conclusion (("and" | ",") conclusion)* ["with" weight]
//   antecedent  := disjunct ("or" disjunct)*          -- "and" binds tighter than "or",
//   disjunct    := primary ("and" primary)*           -- both left-associative,
//   primary     := proposition | "(" antecedent ")"   -- as fuzzylite's shunting-yard
//   proposition := variable "is" hedge* term | variable "is" hedge* "any"
//   conclusion  := output "is" hedge* term
//   hedge       := "not" | "very" | "somewhat" | "extremely" | "seldom"
//   weight      := a number in [0, 1] (base/numbers.hpp ParseNumber)
//
// Tokens are separated by whitespace; parentheses need no spaces around them.
// Parentheses nest at most kMaxRuleNesting deep (rule text from a file cannot
// exhaust the stack). The formats differ only in RuleSyntax: FLL's keywords
// and hedges are lower-case and case-sensitive (as fuzzylite) and "," is part
// of a name; FCL and JSON read keywords and hedges in any case and accept ","
// between conclusions (IEC 61131-7); FCL writes them upper-case.
//
// A hedge word is read as a hedge (as fuzzylite does), so a term named like a
// hedge in any case ("very", "NOT") could not be named in a rule: every
// format refuses it, the parser with "term 'very' of variable 'x' is named
// like a hedge" and Engine::Validate for engines built in code. In the
// antecedent a variable may be an input or an output (chained engines: "if
// Power is LOW then ..." reads the output's activation so far); a conclusion
// must name an output.
//
// Example: "if (service is poor or food is rancid) and service is not very good
//           then tip is cheap and mood is bad with 0.5"
#pragma once

#include <string>

#include "flctune/core/engine.hpp"

namespace flctune::core {

inline constexpr int kMaxRuleNesting = 100;

// The differences between the formats' rule text (see above).
struct RuleSyntax {
  bool any_case_keywords = false;          // read "IF", "If", "VERY" as keywords and hedges
  bool comma_between_conclusions = false;  // "then a is x, b is y"
  bool upper_keywords = false;             // print IF/THEN/IS/AND/OR/WITH and hedges upper-case

  static RuleSyntax Fll() { return {}; }
  static RuleSyntax Fcl() { return {true, true, true}; }
  static RuleSyntax Json() { return {true, true, false}; }
};

// Parses `text` (one rule, without the FLL "rule:" prefix) against the
// variables and terms of `engine`.
// Throws std::invalid_argument with a message naming the offending token,
// e.g. "unknown term 'grat' of variable 'service' (poor, good, excellent)",
// "unknown variable 'sevice'", "expected 'then', found end of rule".
Rule ParseRule(const Engine& engine, const std::string& text, const RuleSyntax& syntax = RuleSyntax::Fll());

// Prints a rule back in the grammar above; ParseRule(FormatRule(r)) == r.
// Parentheses appear only where the tree needs them. The weight is written
// ("with 0.5") only when it is not 1. Indices must be valid for `engine`
// (Engine::Validate); an invalid index prints as "?".
std::string FormatRule(const Engine& engine, const Rule& rule, const RuleSyntax& syntax = RuleSyntax::Fll());

// The antecedent alone ("a is x and (b is y or c is z)").
std::string FormatAntecedent(const Engine& engine, const Antecedent& antecedent);

// True when `name` reads as a hedge in some format (any case): such a name
// cannot be a term's.
bool IsHedgeName(const std::string& name);

}  // namespace flctune::core
