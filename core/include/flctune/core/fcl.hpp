// IEC 61131-7 Fuzzy Control Language (FCL): read jFuzzyLogic's, fuzzylite's
// and the standard's own form; write fuzzylite's dialect or the standard's.
//
//   FUNCTION_BLOCK tipper
//   VAR_INPUT  service : REAL; END_VAR          (VAR_OUTPUT likewise)
//   FUZZIFY service
//     RANGE := (0 .. 10);                       optional: else from the terms
//     TERM poor := (0, 1) (4, 0);               points -> Discrete
//     TERM good := trian 1 5 9;                 jFuzzyLogic: trian trape gauss gbell sigm
//     TERM great := Triangle 5 10 15;           fuzzylite: any FLL class name, FLL order
//     TERM x := 0.5;                            a number -> Constant (singleton)
//     ENABLED : TRUE;                           fuzzylite extension
//   END_FUZZIFY
//   DEFUZZIFY tip
//     TERM ...;
//     METHOD : COG;       COG Centroid, COA Bisector, MM MeanOfMaximum,
//                         LM SmallestOfMaximum, RM LargestOfMaximum,
//                         COGS WeightedAverage, COGSS WeightedSum
//     ACCU : MAX;         aggregation (jFuzzyLogic may put ACCU in the RULEBLOCK:
//                         then it applies to the outputs that block concludes)
//     DEFAULT := 0 | NC;  value when no rule fires; NC = keep the previous value
//                         (the standard: DEFAULT := 0; or DEFAULT := NC;)
//     LOCK : RANGE;       fuzzylite: PREVIOUS and/or RANGE
//   END_DEFUZZIFY
//   RULEBLOCK first
//     AND : MIN;  OR : MAX;  ACT : MIN;
//     RULE 1 : IF service IS poor OR food IS rancid THEN tip IS cheap WITH 0.5;
//   END_RULEBLOCK
//   END_FUNCTION_BLOCK
//
// T-norms MIN PROD BDIF DPROD EPROD HPROD NMIN; S-norms MAX ASUM (PROBOR) BSUM
// NSUM DSUM ESUM HSUM NMAX SUM; NONE; fuzzylite class names are accepted too.
// As in jFuzzyLogic, a block that states only AND (or only OR) while its rules
// use the other connector gets the De Morgan dual (MIN <-> MAX, PROD <-> ASUM,
// BDIF <-> BSUM, ...); the writer always states both, so this never applies
// to our files.
// Keywords are case-insensitive, rule text follows engine.hpp's grammar (IS,
// NOT and the other hedges, parentheses, "," or AND between conclusions).
// Comments: // # (* *) /* */. One statement per line or several separated
// by ';'. Terms may carry a trailing height (fuzzylite's convention).
//
// Writing: fuzzylite's dialect (FLL class names and parameter order, rule
// text in lowercase FLL syntax, terminated by ';'), so every term kind
// round-trips and fuzzylite reads the file; jFuzzyLogic reads the point lists,
// the numbers and the rules but not the class names. What FCL cannot carry
// (resolution, weighted type, activation, input lock-range, descriptions,
// disabled rules) is written as `//flctune <key>: <value>` comments, as in
// fis.hpp; the reader applies them, other readers skip them.
//
// Writing, FclDialect::kIec (`flctune export --format fcl --dialect iec`):
// the standard's own form, which jFuzzyLogic and other IEC tools read:
// Triangle, Trapezoid, Ramp and Discrete terms as point lists "(x, mu)
// ...", whose first and last degrees extend beyond them as the standard
// defines (so a Ramp is exact), Constant terms as singletons "TERM x :=
// 0.3;" (with METHOD : COGS for a weighted average), ACCU / AND / OR / ACT
// with the standard's names, DEFAULT := value or NC, upper-case rule
// keywords. The original term (Triangle 0 1 2...) is kept in a preceding
// `//flctune term:` comment, so ReadFcl gives back the same engine; ENABLED,
// LOCK and NaN defaults, which the standard lacks, become annotations too.
// Terms with no IEC form (Gaussian, Bell, sigmoids, S/Z/Pi shapes, Cosine,
// Spike, Concave, Binary, Rectangle, Linear, a step Ramp) are refused.
#pragma once

#include <string>

#include "flctune/core/engine.hpp"

namespace flctune::core {

// Parses FCL text; `source_name` prefixes every error. Throws
// flctune::ParseError("source:line: expected X, found Y") for syntax errors,
// unknown blocks/keywords/term types/methods, FUZZIFY/DEFUZZIFY/rules naming
// undeclared variables or terms, wrong parameter counts, NaN or out-of-range
// numbers, a block left open at end of file (truncated), and, with line 0,
// an engine that fails Engine::Validate().
Engine ReadFcl(const std::string& text, const std::string& source_name);

enum class FclDialect { kFuzzylite, kIec };

// Prints `engine` in fuzzylite's FCL dialect; ReadFcl reads it back to the
// same engine. Does not throw.
std::string WriteFcl(const Engine& engine);
// The same in the chosen dialect. kIec throws std::invalid_argument naming
// the variable and term for a term with no IEC form.
std::string WriteFcl(const Engine& engine, FclDialect dialect);

}  // namespace flctune::core
