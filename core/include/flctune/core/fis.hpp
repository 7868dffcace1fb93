// MATLAB Fuzzy Logic Toolbox .fis files, as fuzzylite 6 reads and writes them.
//
// Format (one `Key=Value` a line, strings in single quotes; `%`, `#` and `//`
// start comments):
//
//   [System]
//   Name='tipper'            Type='mamdani'|'sugeno'|'tsukamoto'|'hybrid'
//   NumInputs=2  NumOutputs=1  NumRules=3          (checked against the file)
//   AndMethod='min'  OrMethod='max'  ImpMethod='min'  AggMethod='max'
//   DefuzzMethod='centroid'
//   [Input1]                  (numbered 1..NumInputs, in order)
//   Name='service'  Range=[0 10]  NumMFs=3
//   MF1='poor':'gaussmf',[1.5 0]                    (MATLAB parameter order)
//   [Output1]   ... as [Input], plus fuzzylite's optional keys
//               Default=<number>  LockPrevious=0|1  LockRange=0|1  Enabled=0|1
//   [Rules]
//   1 3, 1 (1) : 2       input term codes, output term codes (weight) : connector
//
// Term types: trimf trapmf gaussmf gauss2mf gbellmf sigmf dsigmf psigmf smf zmf
// pimf constant linear (MATLAB) and fuzzylite's rampmf rectmf cosinemf spikemf
// concavemf binarymf discretemf. MATLAB's parameter orders are mapped to
// fuzzylite's (e.g. gaussmf [sigma mean] -> Gaussian mean sigma; gbellmf
// [width slope center] -> Bell center width slope; sigmf [slope inflection];
// dsigmf/psigmf [rising left falling right]). One extra trailing number is
// the term height (fuzzylite's convention; MATLAB has no heights).
// 'function' (fuzzylite's Function term) is not supported: a ParseError.
//
// Rule codes: 1-based term index, 0 = variable not used, negative = "not",
// and the fraction is a hedge, exactly as fuzzylite: .01 seldom, .05
// somewhat, .2 very, .3 extremely, .4 very very, .99 any (so 2.2 is
// "very <term 2>", -1.3 is "not extremely <term 1>"). Connector 1 = and,
// 2 = or (one connector per rule: FIS cannot mix them or nest parentheses).
// Antecedents can only use input variables (one proposition each).
//
// Rule blocks: FIS has one [Rules] section and one set of norms. The reader
// starts a new rule block at each `# RuleBlock <name>` comment line (what
// fuzzylite's exporter writes for multi-block engines; fuzzylite itself merges
// them into one block); without such lines all rules form one block. Every
// block gets the [System] norms and General activation; every output gets
// AggMethod and DefuzzMethod, with resolution 100 for integral defuzzifiers.
// One deliberate difference from fuzzylite: an output whose terms are all
// Constant/Linear gets WeightedAverage (WeightedSum for 'wtsum') even when
// DefuzzMethod is integral, since an integral defuzzifier over constants is
// meaningless; this is how the 'hybrid' examples are meant to be read.
//
// Writing (issue 15): WriteFis writes what MATLAB (R2019b or later) and
// Octave's fuzzy-logic-toolkit (0.4.6) read, in the order Octave's strict
// readfis expects ([System] keys from Name to DefuzzMethod, then Name, Range,
// NumMFs and the MF lines of each variable, then the rule rows), with only
// their membership functions (trimf trapmf gaussmf gauss2mf gbellmf sigmf
// dsigmf psigmf smf zmf pimf constant linear), Type 'mamdani' or 'sugeno', and
// their method names (min prod max probor sum centroid bisector mom lom som
// wtaver wtsum; Octave's einstein_product, hamacher_sum, ... for the other
// norms). fuzzylite's Ramp becomes trapmf with its flat top (or foot)
// outside the range: [s e hi+w hi+2w] rising, [lo-2w lo-w e s] falling, w =
// the range's width, exact on the range and one width beyond it (linsmf and
// linzmf would be exact, but Octave and MATLAB before R2022b lack them).
// Refused (std::invalid_argument): Rectangle, Cosine, Spike, Concave, Binary,
// Discrete and degenerate (start = end) Ramp terms, hybrid and Tsukamoto
// engines. Rule codes carry hedges as fuzzylite's fractions, which Octave
// reads (as powers) and MATLAB does not.
//
// Exact round trip: what FIS cannot carry (the original ramps, term
// heights, per-block norms and activation, block names and boundaries,
// per-output defuzzifier, resolution, aggregation, default, lock-previous,
// lock-range, enabled, descriptions, disabled rules) is written in ONE block
// of comment lines at the end of the file, which MATLAB, Octave and fuzzylite
// skip and this reader applies:
//   %flctune <scope> <key>: <value in FLL spelling>
// scope: engine | input N | output N | block N | rule N (1-based; rules
// numbered in file order) | input N term M | output N term M, e.g.
//   %flctune input 1 term 1: Ramp 0.3 0
//   %flctune output 2 defuzzifier: Centroid 200
//   %flctune block 2 first-rule: 13
//   %flctune block 2 name: avoidance
//   %flctune rule 7 enabled: false
// The reader also accepts the inline '#flctune <key>: <value>' annotations
// and '# RuleBlock' lines of older flctune and of fuzzylite's exporter.
// Numbers are written with the shortest text that reads back to the same
// double.
#pragma once

#include <string>

#include "flctune/core/engine.hpp"

namespace flctune::core {

// Parses the text of a .fis file. `source_name` (usually the path) prefixes
// every error. Throws flctune::ParseError("source:line: expected X, found Y")
// for syntax errors, unknown keys/types/methods, wrong parameter counts, NaN
// or out-of-range numbers, term codes beyond a variable's terms, counts
// (NumInputs, NumMFs, NumRules...) that disagree with the file (a truncated
// file), and, with line 0, for an engine that fails Engine::Validate().
Engine ReadFis(const std::string& text, const std::string& source_name);

// Prints `engine` as .fis text that MATLAB and Octave read and ReadFis reads
// back to the same engine. Throws std::invalid_argument naming the variable
// and term for a term MATLAB has no function for, the engine type when it is
// hybrid or Tsukamoto, and the block and rule when a rule cannot be written
// in FIS (mixed and/or or parentheses, output variables or a variable used
// twice in an antecedent, a hedge combination without a code).
std::string WriteFis(const Engine& engine);

}  // namespace flctune::core
