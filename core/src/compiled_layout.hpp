// The private layout of CompiledEngine (compiled.hpp): the element types of
// its flat arrays, the constants its engines share, and Impl, the nested
// class holding Compile's phases and the fast engines. Only core's sources
// include it (the compiled_*.cpp files and export_c.cpp, which generates C
// from these arrays); tests and tools use the public header.
//
// The compiled evaluator's files:
//   compiled.cpp                Compile and its phases, lookups, MakeScratch, Evaluate's dispatch
//   compiled_general.cpp        the general engine: every step, for any engine
//   compiled_uniform_grid.cpp   uniform and grid rule blocks (inside the general engine)
//   compiled_interval_grid.cpp  the interval-grid engine (all of Evaluate) and its build
//   compiled_simd.hpp           the SSE2 kernels, each next to its scalar equivalent
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "flctune/core/compiled.hpp"

namespace flctune::core {

namespace compiled_detail {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr std::uint8_t kNoImplication = 0xff;  // Scratch::activated_implication_: none
// Largest per-position list of a grid block (GridRules keeps its non-zero
// indices on the stack).
inline constexpr int kMaxGridSize = 64;

inline bool IsFinite(double x) { return std::isfinite(x); }

// The exact thresholds of fuzzylite's tolerant comparisons against a fixed
// breakpoint p (see compiled.cpp for the claim and its proof): for every
// non-NaN x, IsLt(x, p) == (x < NotLessThreshold(p)) and
// IsGt(x, p) == (x > NotGreaterThreshold(p)); NaN when not found.
double NotLessThreshold(double p);
double NotGreaterThreshold(double p);

}  // namespace compiled_detail

struct CompiledEngine::Input {
  double minimum = 0.0, maximum = 1.0;
  bool lock_range = false;
  int term_begin = 0, term_end = 0;     // global term indices
};

struct CompiledEngine::Slot {
  enum class Kind : std::uint8_t { kTerm, kConstant } kind = Kind::kTerm;
  int term = -1;                        // global term index (kTerm)
  int hedge_begin = 0, hedge_count = 0; // into hedges_
  double constant = 0.0;                // kConstant
};

struct CompiledEngine::Op {
  enum class Kind : std::uint8_t { kSlot, kOutputProposition, kAnd, kOr } kind = Kind::kSlot;
  int slot = -1;                        // kSlot: value index into Scratch::slots_ (after Compile)
  int output = -1, term = -1;           // kOutputProposition (term: local index, -1 for `any`)
  int hedge_begin = 0, hedge_count = 0; // kOutputProposition
};

struct CompiledEngine::Conclusion {
  int output = -1;
  int term = -1;                        // local index in the output
  int hedge_begin = 0, hedge_count = 0;
  double constant = 0.0;                // fast TSK outputs: the term's value
};

struct CompiledEngine::CompiledRule {
  bool chain = false;                   // antecedent is chain_slots_[chain_begin, +chain_count)
  bool chain_is_or = false;             // chain operator: false = and, true = or
  int chain_begin = 0, chain_count = 0;
  int op_begin = 0, op_count = 0;       // otherwise: postfix program in ops_
  int conclusion_begin = 0, conclusion_count = 0;
  double weight = 1.0;
  bool enabled = true;                  // disabled rules still count for First/Last/Highest/Lowest/Proportional
};

struct CompiledEngine::Block {
  int rule_begin = 0, rule_end = 0;
  bool has_conjunction = false, has_disjunction = false, has_implication = false;
  TNorm conjunction = TNorm::kMinimum;
  SNorm disjunction = SNorm::kMaximum;
  TNorm implication = TNorm::kMinimum;
  Activation activation;
  // 0: generic; 1: General + and-chains + Minimum; 2: ... + AlgebraicProduct
  int fast_kind = 0;
  // The "uniform" fast path (the paper's blocks): additionally every rule
  // is enabled, has `chain_length` (1-4) propositions and concludes the same
  // `conclusion_count` (1-4) distinct fast outputs in the same order, with
  // finite constants. Its rules are then laid out with fixed strides in
  // uniform_slots_ (rules x chain_length), uniform_constants_ (rules x
  // conclusion_count) and uniform_weights_ (rules), from the *_begin below.
  bool uniform = false;
  bool unit_weights = false;            // every weight is 1: skip the multiply
  int chain_length = 0, conclusion_count = 0;
  int uniform_outputs[4] = {-1, -1, -1, -1};
  int uniform_slot_begin = 0, uniform_constant_begin = 0, uniform_weight_begin = 0;
  // Consecutive rules whose first chain_length - 1 slots are the same
  // (a rule table in "last variable fastest" order) form a group: the
  // prefix of the fold is computed once per group (the same operands in
  // the same order, so the same bits).
  int uniform_group_begin = 0, uniform_group_count = 0;
  // "Grid" uniform blocks (the paper's rule tables): the rules are exactly
  // the cartesian product of per-position slot lists, in any order.
  // grid_size[d] slots for position d live in grid_slots_ from
  // grid_slot_begin[d]; grid_rules_[grid_rule_begin + tuple] is the local
  // rule of the tuple (j_0, ..., j_{L-1}), tuple = mixed radix, last
  // position fastest; grid_in_order: that map is the identity. Evaluate
  // then visits only the tuples whose every proposition is non-zero (see
  // GridRules in compiled_uniform_grid.cpp).
  bool grid = false, grid_in_order = false;
  int grid_size[4] = {0, 0, 0, 0};
  int grid_slot_begin[4] = {0, 0, 0, 0};
  int grid_rule_begin = 0;
  // Uniform blocks: the instantiation of RunUniform for this block's
  // (chain_length, conclusion_count, norm, unit weights, grid), chosen
  // once by Compile instead of per evaluation.
  void (*run_uniform)(const CompiledEngine&, const Block&, Scratch&) = nullptr;
};

struct CompiledEngine::UniformGroup {
  int begin = 0, count = 0;             // rules [begin, begin + count) of the block, local indices
};

// Input terms grouped by kind, so each group runs Membership with a
// compile-time kind (the switch folds away); the groups' [begin, end)
// index grouped_terms_.
struct CompiledEngine::KindGroup {
  TermKind kind = TermKind::kTriangle;
  int begin = 0, end = 0;
};

struct CompiledEngine::GroupedTerm {                    // one record per input term: one load stream
  int term = 0, input = 0, param_begin = 0, param_count = 0;
  double height = 1.0;
};

// Triangle, Trapezoid and Ramp terms (parallel to grouped_terms_, `exact`
// false for the others): fuzzylite's tolerant comparisons of x against a
// breakpoint p as one exact comparison each, via thresholds computed once
// by Compile: IsLt(x, p) == (x < lo[k]) and IsGt(x, p) == (x > hi[k]) for
// every non-NaN x, so IsEq(x, p) == (lo[k] <= x && x <= hi[k]),
// IsLE == (x <= hi[k]), IsGE == (x >= lo[k]) (proof in compiled.cpp).
struct CompiledEngine::PiecewiseTerm {
  bool exact = false;                   // thresholds valid (no NaN parameter)
  int ramp_mode = 0;                    // Ramp: 0 start == end (tolerant), 1 rising, 2 falling
  double lo[4] = {0, 0, 0, 0}, hi[4] = {0, 0, 0, 0};
};

// Exact Triangles and non-degenerate exact Ramps (the paper's terms), in
// flat self-contained records, not in the kind groups: one loop per list.
struct CompiledEngine::TriangleTerm {
  int input = 0, term = 0;
  double a = 0, b = 0, c = 0, height = 1.0;
  double lo_a = 0, lo_b = 0, hi_b = 0, hi_c = 0;  // PiecewiseTerm thresholds of a, b, c
};

struct CompiledEngine::RampTerm {                       // rising: start < end; falling: start > end
  int input = 0, term = 0;
  double start = 0, end = 0, height = 1.0;
  double zero_edge = 0, one_edge = 0;   // rising: hi(start), lo(end); falling: lo(start), hi(end)
};

// The interval grid engine (see Fast paths in compiled.hpp; BuildIntervalGrid
// and RunIntervalGrid in compiled_interval_grid.cpp).
// Chosen by Compile for a whole engine of one uniform rule block whose
// rules are a complete grid over input variables of Triangle/Trapezoid/
// Ramp terms. Per grid position d (the d-th proposition of every rule,
// always the same input), the sorted cuts c_0 < c_1 < ... split the real
// line into intervals where every term takes one fixed branch of
// Membership; interval k = #{c : x >= c}, found through a bucket table.
// Each interval lists only its terms that are not the constant 0, each as
// value + (h (x - p)) / den (or, for a Trapezoid's rising edge,
// value + h Min(1, (x - p) / den)), padded with zero entries to the
// position's fixed `width` (so every loop has a fixed trip count).
struct CompiledEngine::IntervalEntry {
  double value = 0.0;                   // the constant branch's value (h * 1.0), else 0
  double h = 0.0, p = 0.0, den = 1.0;   // the linear branch (h = 0, p = 0, den = 1 for a constant)
  int offset = 0;                       // list index j_d times the position's tuple stride; padding: R,
                                        // more than any real tuple (such tuples map to the trash rule)
  int clip = 0;                         // 1: h * Min(1, (x - p) / den) (Trapezoid a..b)
};

struct CompiledEngine::IntervalBucket {
  double cut[2] = {0.0, 0.0};
  // Per interval: (index of the row's first double in interval_rows_, a
  // multiple of 8) | (an entry has clip), or -1: more than W entries.
  int begin[3] = {-1, -1, -1};
};

struct CompiledEngine::IntervalTables {                 // the per-tuple tables, as pointers for the hot loop
  const int* tuple_rule;
  const double* tuple_weights;
  const double* tuple_constants;
  bool unit_weights;
};

struct CompiledEngine::Output {
  bool enabled = true;
  double minimum = 0.0, maximum = 1.0;
  bool lock_range = false;
  bool has_aggregation = false;
  SNorm aggregation = SNorm::kMaximum;
  Defuzzifier defuzzifier;
  double default_value = 0.0;
  bool lock_previous = false;
  int term_begin = 0, term_count = 0;   // global term indices
  bool fast_tsk = false;                // accumulated in place (see header)
  int activated_begin = 0, activated_capacity = 0;  // segment in Scratch::activated_*
  // Integral defuzzifiers: tables of Membership(term, x_i), one row of
  // `resolution` samples per term, at x_i = min + (i + 0.5) dx (left, for
  // Centroid, Bisector, MeanOfMaximum, SmallestOfMaximum) and/or at
  // x'_j = max - (j + 0.5) dx (right, for Bisector, LargestOfMaximum):
  // the exact points DefuzzifyIntegral (defuzzify.hpp) samples.
  int table_left_begin = -1, table_right_begin = -1;
  bool has_linear_term = false;         // Linear terms: value from the inputs, not tabulated
  bool tables_nan_free = false;         // no NaN in this output's tables: plain min/max (vectorised)
};

struct CompiledEngine::Impl {
  // --- Compile's phases (compiled.cpp), in the order Compile runs them ----
  static void AddVariables(CompiledEngine& ce, const Engine& engine);
  static std::vector<int> AddRules(CompiledEngine& ce, const Engine& engine);
  // Builds the slot for (global term, hedges) or (constant), deduplicated.
  static int SlotFor(CompiledEngine& ce, const Engine& engine, const Proposition& p);
  // Appends the postfix program of the subtree at `node`; returns its max stack depth.
  static int Emit(CompiledEngine& ce, const Engine& engine, const Antecedent& a, int node);
  // A left-deep chain "p1 op p2 op p3 ..." of input propositions with one
  // operator: returns true and the slot list.
  static bool AsChain(const CompiledEngine& ce, int op_begin, int op_count, bool* is_or, std::vector<int>* slots);
  static void AssignSlotValueIndices(CompiledEngine& ce);
  static void LayOutOutputs(CompiledEngine& ce, const Engine& engine, const std::vector<int>& capacity);
  static void TabulateOutput(CompiledEngine& ce, Output& out, const OutputVariable& v);
  static void ChooseBlockFastPath(CompiledEngine& ce, Block& block);
  static bool LayOutUniformBlock(CompiledEngine& ce, Block& block);
  static void DetectGridBlock(CompiledEngine& ce, Block& block);
  static PiecewiseTerm PiecewiseTermOf(const CompiledEngine& ce, int t);
  static std::vector<bool> FlattenPiecewiseInputTerms(CompiledEngine& ce);
  static void GroupInputTermsByKind(CompiledEngine& ce, const std::vector<bool>& flat);

  // --- the general engine's steps (compiled_general.cpp) -------------------
  // Declared inline: defined and used in that file only, so each folds into
  // EvaluateGeneral as when they were one function (no call per step).
  static inline void RunBlock(const CompiledEngine& ce, const Block& block, const double* slot_values, Scratch& s);
  static inline void RunSelectingBlock(const CompiledEngine& ce, const Block& block, Scratch& s);
  static inline void DefuzzifyOutputs(const CompiledEngine& ce, const double* values, Scratch& s, double* outputs);

  // --- uniform and grid blocks (compiled_uniform_grid.cpp) -----------------
  template <int L, int K, bool kProduct, bool kUnitWeights, bool kGrid>
  static void RunUniform(const CompiledEngine& ce, const Block& block, Scratch& s);
  using RunFn = void (*)(const CompiledEngine&, const Block&, Scratch&);
  // The RunUniform instantiation for the block (Block::run_uniform).
  static RunFn PickUniform(const Block& b);
  template <int L>
  static RunFn PickUniform(const Block& b);
  template <int L, int K>
  static RunFn PickUniform(const Block& b);

  // --- the interval grid (compiled_interval_grid.cpp) ----------------------
  template <int L, int K, int W, bool kProduct, bool kInOrder>
  static void RunIntervalGrid(const CompiledEngine& ce, const double* inputs, Scratch& s, double* outputs);
  using IntervalRunFn = void (*)(const CompiledEngine&, const double*, Scratch&, double*);
  static IntervalRunFn PickInterval(int l, int k, int w, bool product, bool in_order);
  template <int L>
  static IntervalRunFn PickInterval(int k, int w, bool product, bool in_order);
  template <int L, int K>
  static IntervalRunFn PickInterval(int w, bool product, bool in_order);
  template <int L, int K, int W>
  static IntervalRunFn PickInterval(bool product, bool in_order);
  // Sets ce.interval_grid_.run when the whole engine qualifies (see there),
  // in these steps; each false rejects the engine.
  static void BuildIntervalGrid(CompiledEngine& ce);
  struct IntervalDraft;
  static bool CollectGridLists(const CompiledEngine& ce, const Block& b, IntervalGrid& g, IntervalDraft& draft);
  static bool MapGridTuples(const int* slots, int length, int rules, IntervalDraft& draft);
  static bool CutPosition(const CompiledEngine& ce, const std::vector<int>& list, std::vector<double>* cuts);
  static bool BucketPosition(const std::vector<double>& cuts, IntervalPosition& pos, int d, IntervalDraft& draft);
  static bool BranchAt(TermKind kind, const double* p, double h, double x, IntervalEntry* e);
  static bool SplitPosition(const CompiledEngine& ce, const std::vector<double>& cuts, int d, IntervalPosition& pos,
                            IntervalDraft& draft);
  static void PadIntervals(IntervalGrid& g, int width, int pad_offset, IntervalDraft& draft);
  static void SetIntervalOutputs(const CompiledEngine& ce, const Block& b, IntervalGrid& g);
  static void StoreIntervalTables(CompiledEngine& ce, const double* weights, const double* constants, int row_width,
                                  IntervalGrid& g, IntervalDraft& draft);
};

}  // namespace flctune::core
