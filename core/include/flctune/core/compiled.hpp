// The compiled evaluator: an Engine flattened into plain arrays for hot loops.
//
// An optimizer evaluates a controller millions of times (genome x scenario x
// control step). The reference evaluator (evaluate.hpp) walks the Engine's
// object model; Compile() instead turns the engine into a few contiguous
// arrays that one const Evaluate() runs through with a switch on TermKind,
// no allocation, no virtual call and no string compare:
//
//   Compile(engine)                       once per controller (allocates)
//   scratch = compiled.MakeScratch()      once per thread/episode (allocates)
//   compiled.Evaluate(in, scratch, out)   every control step (no allocation)
//
// What Evaluate does, in order (the same steps as fuzzylite 6 Engine::process
// and our reference Evaluate, so the two agree):
//
//   1. inputs:  v_i = inputs[i], clamped to [min, max] when lock-range is on.
//   2. memberships: mu[t] = Membership(term t, v_i) for every input term,
//      once; then one "slot" per distinct (term, hedge chain) used by a
//      proposition: slot = ApplyHedges(hedges, mu[t]). A proposition on a
//      disabled input variable is the constant 0; a chain ending in `any`
//      is the constant ApplyHedges(hedges, NaN) (= 1 for `any` alone).
//   3. rule blocks in order, enabled ones only; per rule the antecedent is
//      either a chain "s1 op s2 op s3 ..." (left-deep, one operator: a fold
//      over slot indices, the paper's case) or a postfix program
//      (slot / output-proposition / and / or) run on a small stack.
//      degree = weight * antecedent; the block's activation method decides
//      which rules fire (General, First, Last, Threshold, Highest, Lowest,
//      Proportional, as fuzzylite); a fired rule adds (term, hedged degree,
//      implication) to each concluded output.
//   4. outputs: no term activated -> previous value (lock-previous, when
//      there is one) or the default value. Weighted defuzzifiers
//      (WeightedAverage, WeightedSum; Takagi-Sugeno or Tsukamoto, inferred
//      from the first activated term when Automatic) sum over the activated
//      terms. Integral defuzzifiers (Centroid, Bisector, MeanOfMaximum,
//      SmallestOfMaximum, LargestOfMaximum) use per-output sample grids
//      precomputed by Compile: table[term][i] = Membership(term, x_i) with
//      x_i = min + (i + 0.5) (max - min) / resolution, so aggregating is a
//      tight loop agg[i] = S(agg[i], I(table[term][i], degree)).
//      Finally lock-range clamps the value.
//
// Fast paths (chosen by Compile, invisible to callers; each is exact, i.e.
// it performs the reference's operations on the same operands in the same
// order, or skips only operations that provably leave the bits unchanged):
//   - Input memberships are computed per kind group, with the kind a
//     template argument (Membership's switch folds away).
//   - Triangle, Trapezoid and Ramp compare x against breakpoints with one
//     exact comparison each: Compile finds, per breakpoint p, the doubles
//     lo(p), hi(p) with IsLt(x, p) == (x < lo) and IsGt(x, p) == (x > hi) for
//     every non-NaN x (fuzzylite's 1e-6 tolerance is monotone in x; proof in
//     compiled.cpp), so every branch of Membership is taken as the reference
//     takes it. Triangles and (non-degenerate) Ramps live in flat
//     self-contained lists, one loop each.
//   - An output whose terms are all Constant with a weighted defuzzifier
//     ("zero-order TSK", the paper's controllers) and that no antecedent
//     reads is accumulated in place (sum += w z, weights += w) while rules
//     fire; nothing is stored per activated term. Its accumulators are
//     zeroed by the output step, ready for the next evaluation.
//   - "Uniform" blocks (General activation; every rule an and-chain of the
//     same length with conjunction Minimum or AlgebraicProduct, concluding
//     the same fast outputs): consecutive rules that share all but their
//     last proposition share the fold's prefix; a group whose prefix is 0
//     (product: or NaN) cannot fire and is skipped; pass 1 computes degrees
//     without a branch and keeps the firing rules, pass 2 accumulates them
//     in rule order. A uniform block that is a full rule table (the
//     cartesian product of per-position term lists, in any rule order) whose
//     consecutive rules mostly do not share a prefix (the OAFLC) instead
//     walks only the tuples whose every proposition is non-zero, then sorts
//     the firing rules back into rule order before summing.
//   - Integral defuzzifiers with Minimum/AlgebraicProduct implication and
//     Maximum aggregation on NaN-free tables aggregate each activated term
//     only over its support (where its row is not +0), with plain
//     comparisons (vectorised), and Centroid sums only the samples that can
//     be non-zero (a +0 sample adds nothing).
//   - The "interval grid" engine replaces all of Evaluate for the paper's
//     shape (uses_interval_grid() tells): exactly one enabled rule block,
//     uniform (above), concluding every output (zero-order TSK, weighted
//     average or sum, any lock-range/lock-previous/default); proposition d
//     of every rule names an unhedged term of the same input variable; the
//     rules are every tuple of those terms exactly once (in tuple order
//     with <= 4096 rules, or in any order with < 64); the terms are
//     Triangles, Trapezoids or Ramps with finite parameters; at most 4
//     terms non-zero at once away from breakpoints. Compile cuts each
//     input's line at the thresholds lo(p), next(hi(p)) of every breakpoint
//     (above): between two cuts every branch of every Membership is fixed,
//     so each interval stores only its non-zero terms as value + (h (x - p))
//     / den (the branch's own expression: the same double; a Trapezoid's
//     rising edge as h Min(1, (x - p) / den)), padded with zero entries to a
//     common width W; Compile checks every interval against Membership at
//     sampled points. Per evaluation: each input's interval by a bucket
//     table (a monotone bucket index, then at most two exact comparisons),
//     the W values (two per packed instruction, lane-wise the scalar IEEE
//     operations), the W^L tuples folded in proposition order (a tuple with
//     a zero proposition never fires: product +-0 or NaN, minimum <= 0, so
//     padding and absent terms are skipped exactly), and sum += w z,
//     weights += w over the fired rules in rule order: in tuple order a
//     rule that does not fire adds w = +0, which leaves a sum that is never
//     -0 unchanged; otherwise the fired rules are a 64-bit set visited in
//     ascending order. One division per pair of outputs. A NaN or infinite
//     input, or an interval within a few 1e-6 of several breakpoints that
//     holds more than W terms, is evaluated by the general path instead.

// Agreement with the reference evaluator: bit-identical outputs. Both call
// the same Membership/Apply/ApplyHedge functions (membership.hpp, norms.hpp)
// with the same operands in the same order; precomputed tables hold exactly
// the values the reference computes on the fly. tests/core/compiled_test.cpp
// checks this (EXPECT that the bits agree, NaN == NaN) on every fuzzylite
// example and on engines covering every term kind, norm, hedge, activation
// and defuzzifier, on random inputs including NaN and out-of-range values.
//
// Thread safety: a CompiledEngine is immutable after Compile(); share one
// between threads freely. Everything Evaluate writes (including the
// lock-previous memory) lives in the caller's Scratch: one Scratch per
// thread (or per episode), never shared while in use.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "flctune/core/engine.hpp"

namespace flctune::core {

class CompiledEngine;

// Caller-owned working memory of one CompiledEngine (sized by MakeScratch,
// never resized by Evaluate). Also holds the state that survives between
// evaluations: each output's last finite value (for lock-previous). A Scratch belongs to the engine that made it; passing it
// to another engine is a precondition violation (checked with sizes only).
class Scratch {
 public:
  Scratch() = default;

  // Forget the previous output values (fuzzylite's Engine::restart): the
  // next evaluation behaves like the first one.
  void Reset();

 private:
  friend class CompiledEngine;
  std::vector<double> input_values_;    // per input, after lock-range
  std::vector<double> slots_;           // memberships of every input term, then hedged/constant slots
  std::vector<double> stack_;           // postfix evaluation stack
  std::vector<double> rule_degrees_;    // per rule (all blocks), + 1 (the interval grid's trash rule)
  std::vector<int> rule_order_;         // Highest/Lowest: rules sorted by degree
  std::vector<int> activated_term_;     // per output segment: activated term (local index)
  std::vector<double> activated_degree_;
  std::vector<std::uint8_t> activated_implication_;  // TNorm, or 0xff when none
  std::vector<int> activated_count_;    // per output
  std::vector<double> weighted_sum_;    // per output: fast TSK accumulators
  std::vector<double> weighted_weights_;
  std::vector<double> aggregate_;       // integral defuzzifiers: left and right sample buffers
  std::vector<double> previous_;        // per output: last finite value (NaN initially)
};

class CompiledEngine {
 public:
  CompiledEngine();  // an empty engine: no inputs, no outputs
  // Copies and moves as a value. Declared here and defaulted in compiled.cpp,
  // where the private element types of the arrays below are complete.
  CompiledEngine(const CompiledEngine&);
  CompiledEngine(CompiledEngine&&) noexcept;
  CompiledEngine& operator=(const CompiledEngine&);
  CompiledEngine& operator=(CompiledEngine&&) noexcept;
  ~CompiledEngine();

  // (Counted by the name arrays, which have one entry per variable.)
  int input_count() const { return static_cast<int>(input_names_.size()); }
  int output_count() const { return static_cast<int>(output_names_.size()); }
  // Names, in the engine's order (for lookups at set-up time, never per step).
  const std::string& input_name(int i) const { return input_names_.at(static_cast<std::size_t>(i)); }
  const std::string& output_name(int o) const { return output_names_.at(static_cast<std::size_t>(o)); }
  // Index of the variable with that name, or -1.
  int FindInput(const std::string& name) const;
  int FindOutput(const std::string& name) const;

  // A scratch sized for this engine, with no previous values. Allocates.
  Scratch MakeScratch() const;

  // Whether Compile chose the interval-grid engine (see Fast paths) for
  // this engine. For tests and benchmarks; outputs are the same either way.
  bool uses_interval_grid() const { return interval_grid_.run != nullptr; }

  // Evaluates the engine: inputs[input_count()] -> outputs[output_count()]
  // (input and output order of the Engine). NaN inputs are allowed (they
  // propagate as fuzzylite's do: NaN memberships, skipped by min/max). A
  // disabled output keeps its previous value (NaN before the first one).
  // Never allocates, never throws. Precondition: `scratch` came from this
  // engine's MakeScratch (or a copy of this engine's); checked only by
  // debug assertions.
  void Evaluate(const double* inputs, Scratch& scratch, double* outputs) const;

  // Convenience for tests and tools: checks sizes, resizes `outputs`.
  // Throws std::invalid_argument when inputs.size() != input_count().
  void Evaluate(const std::vector<double>& inputs, Scratch& scratch, std::vector<double>& outputs) const;

 private:
  friend CompiledEngine Compile(const Engine& engine);
  friend struct CSourceWriter;  // export_c.cpp: C code generated from these arrays
  struct Impl;  // Compile's phases and the engines' helpers (compiled_layout.hpp)

  // The flat arrays. Their element types are private and defined in
  // core/src/compiled_layout.hpp, which documents each field; only the
  // arrays themselves are declared here (std::vector allows an incomplete
  // element type), because the engine holds them by value: Evaluate reaches
  // each through one load from `this`, as it would with the types here.
  struct Input;
  struct Slot;
  struct Op;
  struct Conclusion;
  struct CompiledRule;
  struct Block;
  struct UniformGroup;
  struct KindGroup;
  struct GroupedTerm;
  struct PiecewiseTerm;
  struct TriangleTerm;
  struct RampTerm;
  struct IntervalEntry;
  struct IntervalBucket;
  struct IntervalTables;
  struct Output;

  // --- terms: every term of every variable, inputs first -----------------
  std::vector<TermKind> term_kind_;
  std::vector<int> term_param_begin_;     // into params_
  std::vector<int> term_param_count_;
  std::vector<double> term_height_;
  std::vector<double> params_;

  // --- inputs -------------------------------------------------------------
  std::vector<Input> inputs_;
  std::vector<std::string> input_names_;

  // --- proposition slots: hedged input memberships ------------------------
  std::vector<Slot> slots_;
  std::vector<int> hedged_slot_index_;    // slots recomputed per evaluation
  std::vector<Hedge> hedges_;

  // --- antecedents --------------------------------------------------------
  std::vector<Op> ops_;
  std::vector<int> chain_slots_;          // value indices into Scratch::slots_

  // --- consequents --------------------------------------------------------
  std::vector<Conclusion> conclusions_;
  std::vector<CompiledRule> rules_;

  // --- rule blocks and their fast layouts -----------------------------------
  std::vector<int> grid_slots_;
  std::vector<int> grid_rules_;
  std::vector<UniformGroup> uniform_groups_;
  std::vector<Block> blocks_;
  std::vector<int> uniform_slots_;
  std::vector<double> uniform_constants_;
  std::vector<double> uniform_weights_;

  // --- input terms by evaluation path (kind groups, flat lists) -----------
  std::vector<KindGroup> kind_groups_;
  std::vector<GroupedTerm> grouped_terms_;
  std::vector<PiecewiseTerm> piecewise_terms_;
  std::vector<TriangleTerm> triangle_terms_;
  std::vector<RampTerm> rising_ramps_, falling_ramps_;

  // --- the "interval grid" engine (see Fast paths and compiled_layout.hpp) --
  // IntervalGrid and its parts stay defined here: interval_grid_ is held by
  // value, so RunIntervalGrid reads it at a fixed offset from the engine
  // with no extra load per evaluation (an incomplete type could only sit
  // behind a pointer).
  struct IntervalPosition {
    int input = 0;
    bool lock_range = false;
    double minimum = 0.0, maximum = 1.0;  // the input's range (lock-range)
    // Bucket b = clamp(trunc((x - origin) * scale), 0, last) is monotone in
    // x; the record of bucket b holds its (<= 2, +inf padded) cuts and the
    // row code of each interval it meets: begin[#{its cuts <= x}].
    double origin = 0.0, scale = 0.0, last = 0.0;
    int bucket_begin = 0;                 // into interval_buckets_
    int width = 0;                        // entries per interval (the same W for every position); an
                                          // interval with more (only ones narrower than 1e-5) sends
                                          // the row to the general path
  };
  struct IntervalOutput {
    int output = 0;
    bool weighted_average = true, lock_range = false, lock_previous = false;
    double minimum = 0.0, maximum = 1.0, default_value = 0.0;
  };
  struct IntervalGrid {
    int length = 0, conclusions = 0;      // L positions, K outputs (= every output)
    IntervalPosition position[4];
    IntervalOutput outputs[4];            // conclusion k's output
    int rules = 0;                        // R; rule R is the "trash" rule of padded tuples (weight 0, constants 0)
    bool lock_inputs = false;             // an input has lock-range
    bool track_previous = false;          // an output has lock-previous: keep Scratch::previous_
    bool plain_outputs = false;           // every output WeightedAverage, no lock-range, no lock-previous
    bool identity_outputs = false;        // conclusion k is output k
    bool unit_weights = false;            // every rule weight is 1: no multiply
    // Evaluate's whole body for this (L, K, W, norm, whether tuple order is
    // rule order: then no bit set is needed). On a non-finite input or an
    // overfull interval it hands the row, having written nothing, to
    // EvaluateGeneral.
    void (*run)(const CompiledEngine&, const double*, Scratch&, double*) = nullptr;
  };
  IntervalGrid interval_grid_;
  std::vector<IntervalBucket> interval_buckets_;
  // Interval rows (row_width = W rounded up to even entries, padding
  // included): value[rw], h[rw], p[rw], den[rw] per row (structure of
  // arrays, for packed arithmetic), and per entry its offset and clip flag.
  std::vector<double> interval_rows_;
  std::vector<int> interval_row_offsets_;
  std::vector<std::uint8_t> interval_row_clips_;
  // Per tuple index t in [0, (L + 1) R) (a tuple with padding has t >= R):
  // its rule (R for padding), weight (0 for padding) and the rule's K
  // constants (0 for padding); and per rule r <= R the K constants. Rows of
  // constants have an even stride (K rounded up, padded with 0).
  std::vector<int> interval_tuple_rule_;
  std::vector<double> interval_tuple_weights_;
  std::vector<double> interval_tuple_constants_;
  std::vector<double> interval_constants_;

  // --- outputs ------------------------------------------------------------
  std::vector<Output> outputs_;
  std::vector<std::string> output_names_;
  std::vector<double> tables_;
  // Per global term index (output terms with a left table): the samples
  // [support_lo_, support_hi_) outside which its left-table row is +0.
  std::vector<int> support_lo_, support_hi_;
  int max_resolution_ = 0;
  int max_stack_ = 0;
  bool any_output_proposition_ = false;

  // The general engine's steps (compiled_general.cpp); the uniform, grid
  // and interval-grid engines are Impl's (compiled_layout.hpp).
  void ComputeMemberships(const double* values, double* mu) const;
  void EvaluateGeneral(const double* inputs, Scratch& s, double* outputs) const;  // every step, no fast engine
  double RunAntecedent(const CompiledRule& rule, const Block& block, Scratch& s) const;
  double OutputActivationDegree(int output, int term, const Scratch& s) const;
  void Fire(const CompiledRule& rule, const Block& block, double degree, Scratch& s) const;
  // False when the output takes its no-rule value (as the reference).
  bool Defuzzify(int output, const Scratch& s, const double* input_values, double* aggregate, double* value) const;
  // Returns the sample range [*lo, *hi) outside which the aggregate is +0.
  void Aggregate(const Output& out, const Scratch& s, const double* input_values, int table_begin,
                 double* aggregate, int* lo, int* hi) const;
};

// Flattens `engine` for fast evaluation. Allocates; call once per
// controller (e.g. per genome), not per step.
// Precondition: engine.Validate() is empty. Throws std::invalid_argument
// with the first Validate() messages otherwise.
CompiledEngine Compile(const Engine& engine);

}  // namespace flctune::core
