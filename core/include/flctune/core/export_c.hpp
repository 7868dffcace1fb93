// A controller as standalone C99: NAME.h / NAME.c, no allocation, no
// dependency beyond <math.h>, for firmware (`flctune export --format c`).
//
// The code is generated from the compiled evaluator's arrays (compiled.hpp):
// per input term one membership call with its parameters as literals, per
// rule one straight-line fold of its antecedent, per output the in-place
// weighted sums. Every operation is the compiled evaluator's, on the same
// operands in the same order (fuzzylite's 1e-6 tolerant comparisons
// included), and every number is written as a C99 hexadecimal literal, so
// an ISO C compiler (no -ffast-math; -std=c99 keeps FP contraction off)
// computes the same doubles as `flctune infer` and NavigationController.
//
//   NAME_infer(const double in[], double out[])      the engine, stateless
//   NAME_infer_r(NAME_engine_state*, in, out)        ... with lock-previous memory
//   NAME_command(NAME_state*, const NAME_observation*, double* v, double* w)
//       the navigation step of core::NavigationController (navigation.hpp):
//       the NaN policy with its blind-spot memory, goal-input guards,
//       the engine, fusion and the command limits; after the stages in
//       front of it when the controller has them (CStageCode).
//
// Supported (the compiled evaluator's zero-order Takagi-Sugeno path, which
// the paper's controllers and every campaign template use): rule blocks with
// General activation whose rules are and-chains (conjunction Minimum or
// AlgebraicProduct) of unhedged propositions on input variables; outputs
// with Constant terms and WeightedAverage or WeightedSum; any lock-range,
// lock-previous, default value, rule weight, disabled variable or rule;
// input terms of every kind but Discrete and Linear. Anything else is
// refused with std::invalid_argument naming it ("C export: rule 3 of block
// 'b' uses the hedge 'very'; supported: ...").
#pragma once

#include <string>

#include "flctune/core/engine.hpp"
#include "flctune/core/navigation.hpp"

namespace flctune::core {

struct CSource {
  std::string header;  // NAME.h
  std::string source;  // NAME.c (includes "NAME.h" and <math.h>)
};

// A double as a C99 literal that reads back to the same bits: hexadecimal
// ("0x1.8p+1"), negative ones in parentheses, NAN, HUGE_VAL, (-HUGE_VAL).
std::string CLiteral(double value);

// True when `name` is a C identifier (letters, digits, _; not starting with
// a digit) of at most 64 characters.
bool IsCIdentifier(const std::string& name);

// The engine alone: NAME_infer and NAME_infer_r. `origin` (e.g. the rule
// set's path) is named in the header comment. Throws std::invalid_argument
// for an invalid engine, a bad name, or what the export does not support.
CSource ExportC(const Engine& engine, const std::string& name, const std::string& origin);

// C code of stages that run in front of the navigation step (the
// simulator's perception and guidance: control/export_c_stages.hpp writes it).
// Core splices the text in and knows nothing of what it does. Every member
// may be empty; all empty: NAME_command is the navigation step alone.
struct CStageCode {
  std::string doc;                 // the header's description of the stages (a comment's lines, " * ...\n")
  std::string declarations;        // header: macros and types, before NAME_observation
  std::string observation_fields;  // header: more members of NAME_observation ("  double time_s; ...\n")
  std::string state_fields;        // header: more members of NAME_state
  std::string functions;           // source: static functions, before NAME_command
  std::string reset;               // source: statements of NAME_reset (`state` in scope)
  // source: statements at the start of NAME_command, with `state`, the
  // caller's `observation` and `in`, a copy of it whose sector and goal
  // fields they may rewrite; the navigation step then runs on `in`.
  std::string step;

  bool empty() const { return doc.empty() && declarations.empty() && observation_fields.empty() &&
                              state_fields.empty() && functions.empty() && reset.empty() && step.empty(); }
};

// The engine plus NAME_command for `options` (the navigation schema is
// required: NavigationSchema::Resolve's message otherwise), with `stages`
// run in front of the navigation step.
CSource ExportC(const Engine& engine, const NavigationOptions& options, const std::string& name,
                const std::string& origin, const CStageCode& stages = {});

}  // namespace flctune::core
