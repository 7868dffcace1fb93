// The genome codec: which numbers of a template Engine move, and how a genome
// in [0, 1]^n becomes a controller that is valid BY CONSTRUCTION.
//
// Model
//   A TunableSpec lists
//     - breakpoint groups: the membership-function breakpoints of one or more
//       variables (input or output, by name; optionally a subset of terms);
//     - constant groups: the Constant terms (TSK consequents) of an output;
//   each with bounds and options. Codec(template, spec) turns that into genes.
//
//   Breakpoints of a group ("knots"):
//     1. Collect every position parameter of the group's terms (see
//        "Supported term kinds") and sort them by value. In PartitionMode::
//        kShared, parameters with the same template value (within 1e-9 of
//        the universe width) are ONE knot: term i's right foot = term i+1's
//        peak stays true for every genome (a strong partition stays strong).
//        In kFree, every parameter is its own knot; tied template values are
//        ordered left foot before peak before right foot, so splitting a tie
//        only ever widens the overlap of neighbouring terms.
//     2. Knots at or outside the universe [min, max], and breakpoints of
//        terms that are not selected, are pinned (never move).
//     3. The movable knots x_1 < ... < x_k are decoded left to right:
//          lower_i = max(template_i - below_i, min, x_{i-1} + gap_i)
//          upper_i = min(template_i + above_i, max, upper_{i+1} - gap_{i+1})
//                    (computed once from the right; pinned knots have
//                     upper = their value)
//          x_i     = lower_i + (upper_i - lower_i) * psi_i(gene_i)
//        where gap_i = min(min_gap, half the template spacing of the pair)
//        and psi_i is piecewise linear, strictly increasing, psi(0) = 0,
//        psi(1) = 1 and psi(template gene) = the template's relative position.
//        So the global order of all breakpoints is kept (with a minimum gap),
//        every term keeps its own parameter order, and the whole partition
//        is warped by a monotone map of the universe onto itself: a universe
//        covered by the template (every x has membership > 0 in some term)
//        stays covered.
//     4. Symmetry (symmetric = true): knots must be mirrored around the centre
//        s = (min + max) / 2 in the template; only knots > s are genes, a knot
//        at s is pinned, and knot -x decodes to exactly 2 s - x.
//     5. Several variables in one group (e.g. the three sector inputs) share
//        the same genes: their templates must have the same knots.
//   Scale parameters (Gaussian sigma, Bell width) are one gene each when
//   tune_scale is on: value = template * scale_ratio^(2 gene - 1), so
//   [template / ratio, template * ratio]; a mirrored term shares its twin's.
//   Constants: value = lower + (upper - lower) * psi(gene) on the group's
//   bounds, the same piecewise-linear psi.
//
// The fusion ramp (configs/controllers/README.md): the `fusion` output is decided by its
// own rule block on `obstacle_distance`, so "tuning the fusion ramp" is a
// breakpoint group on the input `obstacle_distance` (where x starts to fall),
// optionally with a constant group on the output `fusion` (the levels of x).
// DefaultNavigationSpec() does exactly that.
//
// Supported term kinds for breakpoint tuning (position parameters / scale):
//   Triangle a b c, Trapezoid a b c d, Rectangle start end, Ramp start end
//   (edge terms, rising or falling), PiShape bl tl tr br, SShape start end,
//   ZShape start end: every parameter is a position;
//   Gaussian mean sigma: mean is a position, sigma a scale;
//   Bell center width slope: center a position, width a scale, slope fixed.
//   Any other kind in a selected term throws std::invalid_argument; in a
//   non-selected term of the variable it is left alone (then coverage is only
//   guaranteed for the supported terms' part of the universe).
//
// Template round trip: every gene has a template value (template_genome(),
// 0.5 unless the template sits on one end of its range); decoding the
// template genome gives back the template BIT-EXACTLY: a gene equal to its
// template value whose left neighbour knot is at its template value decodes
// to the stored template number, not to a recomputed one (a jump of at most
// one rounding error, never a violation of order). Encode(Decode(g)) == g
// within 1e-9 wherever the map is invertible (upper > lower for that gene).
//
// Out-of-range genes are clamped to [0, 1]; a NaN gene takes its template
// value. No genome gives an invalid engine: no repair step, no rejection.
//
// Thread safety: a Codec is immutable after construction; Decode/Encode are
// const and may run concurrently (DecodeInto with one `out` per thread).
//
// Suggested campaign TOML layout (parsed in apps/, field for field):
//   [[tunable.breakpoints]]
//   variables = ["goal_heading"]        # several names = shared genes
//   terms = []                          # empty = every term
//   partition = "shared"                # "shared" | "free"
//   symmetric = true
//   bounds = { kind = "fraction", below = 0.15, above = 0.15 }  # "fraction" | "delta" | "interval"
//   min_gap_fraction = 0.01
//   tune_scale = true
//   scale_ratio = 2.0
//   [[tunable.constants]]
//   output = "tracking_v"
//   terms = []                          # empty = every Constant term
//   bounds = { kind = "interval", below = 0.0, above = 0.7 }
//   clip_to_universe = true
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "flctune/core/engine.hpp"

namespace flctune::core {

// How far a number may move from its template value.
struct Bounds {
  enum class Kind : unsigned char {
    kFractionOfUniverse,  // [t - below * (max - min), t + above * (max - min)]
    kDelta,               // [t - below, t + above], in the variable's unit
    kInterval,            // [min(below, t), max(above, t)] absolute, in the variable's unit
  };
  Kind kind = Kind::kFractionOfUniverse;
  double below = 0.25;  // finite; >= 0 (kInterval: the lower end, < above)
  double above = 0.25;  // finite; >= 0 with below + above > 0 (kInterval: the upper end)
};

enum class PartitionMode : unsigned char {
  kShared,  // coinciding template breakpoints are one gene (strong partitions stay strong)
  kFree,    // every breakpoint its own gene (global order still kept)
};

// Moves the membership functions of one or more variables with the same partition.
struct BreakpointGroup {
  // Input or output variable names; >= 1. Several names share the genes
  // (their templates must have the same universe and knots).
  std::vector<std::string> variables;
  // Term names of the (first) variable to tune; empty = every term.
  std::vector<std::string> terms;
  PartitionMode partition = PartitionMode::kShared;
  // Mirror the partition around the centre of the universe (e.g. goal_heading).
  bool symmetric = false;
  // How far each knot may move (before the order constraint).
  Bounds bounds;
  // Smallest distance kept between neighbouring knots, as a fraction of the
  // universe width; in (0, 0.5]. Capped by half the template's own spacing.
  double min_gap_fraction = 0.01;
  // Tune Gaussian sigma and Bell width.
  bool tune_scale = true;
  // Scale genes span [template / ratio, template * ratio]; > 1.
  double scale_ratio = 2.0;
};

// Moves the Constant terms (zero-order TSK consequents) of one output.
struct ConstantGroup {
  std::string output;              // output variable name
  std::vector<std::string> terms;  // Constant term names; empty = every Constant term
  Bounds bounds;                   // around each constant's template value
  // Keep each constant within the output's [min, max] (a template constant
  // outside it still keeps its own value reachable).
  bool clip_to_universe = true;
};

// What moves in a template. Plain data; Validate() checks it alone, the
// Codec constructor checks it against a template.
struct TunableSpec {
  std::vector<BreakpointGroup> breakpoints;
  std::vector<ConstantGroup> constants;

  // Every problem at once, each naming the field, its value and the rule,
  // e.g. "breakpoints[1].min_gap_fraction = 0 (must be in (0, 0.5])". Empty = OK.
  std::vector<std::string> Validate() const;
};

// The default spec of the paper's navigation controller (configs/controllers/README.md):
//   goal_heading  (symmetric around 0, shared breakpoints, +-0.25 of universe),
//   goal_distance (shared breakpoints),
//   sector_left + sector_center + sector_right (ONE shared set of genes),
//   obstacle_distance (the fusion ramp).
// Every term of each variable; no constants (add ConstantGroups to tune the
// consequents, e.g. {"tracking_v"}, {"fusion"}).
TunableSpec DefaultNavigationSpec();

const char* ToString(PartitionMode mode);             // "shared", "free"
const char* ToString(Bounds::Kind kind);              // "fraction", "delta", "interval"
// Throw std::invalid_argument naming the accepted values.
PartitionMode PartitionModeFromString(const std::string& text);
Bounds::Kind BoundsKindFromString(const std::string& text);

class Codec {
 public:
  // Throws std::invalid_argument naming the group, variable and term when the
  // spec is invalid (TunableSpec::Validate), does not fit the template
  // (unknown variable or term, unsupported term kind, a symmetric group whose
  // template is not mirrored, shared variables with different partitions) or
  // when the template's tuned terms are themselves invalid (unordered
  // breakpoints, non-positive scale, NaN).
  Codec(Engine template_engine, TunableSpec spec);

  int dimension() const { return static_cast<int>(genes_.size()); }
  // The genome lives in [0, 1]^n: {lower, upper}, each of size dimension().
  std::pair<std::vector<double>, std::vector<double>> bounds() const;
  // The template's own genome; Decode(template_genome()) == template, bit-exact.
  const std::vector<double>& template_genome() const { return template_genome_; }
  // One name per gene for logs: "goal_heading:Aligned.c=PosThirty.b=PosRight.start"
  // (knot: every parameter of the first variable it sets, non-negative half
  // when symmetric), "tracking_v:Fast" (constant),
  // "goal_distance:Near.sigma" (scale).
  const std::vector<std::string>& names() const { return names_; }
  const Engine& template_engine() const { return template_; }
  const TunableSpec& spec() const { return spec_; }

  // genome: dimension() values. Never throws for any values (clamped, NaN ->
  // template value); the vector overload throws std::invalid_argument on a
  // size mismatch.
  Engine Decode(const double* genome) const;
  Engine Decode(const std::vector<double>& genome) const;
  // As Decode, into `out`: when `out` already has the template's structure
  // (a copy of template_engine() or a previous Decode) only the tuned numbers
  // are written, so nothing allocates; numbers the spec does not tune are NOT
  // reset, so do not pass an unrelated engine. Otherwise `out` is first
  // replaced by a copy of the template. ~2 us for the paper controller's 36
  // genes (Decode, which copies the template, ~15 us).
  void DecodeInto(const double* genome, Engine& out) const;

  // The genome of an engine with the template's structure (same variables,
  // terms and kinds); values outside what the codec can reach are clamped to
  // the nearest reachable gene. Throws std::invalid_argument on a structure
  // mismatch.
  std::vector<double> Encode(const Engine& engine) const;

 private:
  struct ParamRef {
    bool output = false;
    int variable = -1;
    int term = -1;
    int parameter = -1;
    double template_value = 0.0;
  };
  // A piecewise-linear map of a gene onto [lower, upper] with psi(knee_gene) = knee_position.
  struct Segment {
    double knee_gene = 0.5;      // the template gene
    double knee_position = 0.5;  // (template - lower) / (upper - lower) at the template
  };
  struct Knot {
    double template_value = 0.0;
    bool pinned = false;
    int gene = -1;          // index into genes_; -1 when pinned
    double below = 0.0;     // lowest value from the bounds (before order)
    double upper = 0.0;     // highest value, order and bounds included (fixed)
    double gap = 0.0;       // minimum distance to the previous knot of the chain
    Segment segment;
    std::vector<ParamRef> params;   // set to x
    std::vector<ParamRef> mirrors;  // set to 2 s - x (symmetric groups)
  };
  struct Chain {
    double start = 0.0;     // pinned value before the first knot (min, or s when symmetric)
    double center = 0.0;    // s
    bool symmetric = false;
    std::vector<Knot> knots;  // ascending; the last is followed by the pinned universe maximum
  };
  struct ScaleGene {
    std::vector<ParamRef> params;  // every parameter set by this gene
    double template_value = 1.0;
    double log_ratio = 0.0;        // ln(scale_ratio)
  };
  struct ConstantGene {
    ParamRef param;
    double lower = 0.0, upper = 0.0;
    Segment segment;
  };
  enum class GeneKind : unsigned char { kKnot, kScale, kConstant };
  struct Gene {
    GeneKind kind = GeneKind::kKnot;
    int chain = -1;  // kKnot: index into chains_
    int index = -1;  // kKnot: knot of that chain; otherwise index into scales_ / constants_
  };

  struct BreakpointSteps;  // AddBreakpointGroup's steps on these types (codec.cpp)
  void AddBreakpointGroup(int group_index);
  void AddConstantGroup(int group_index);
  double GeneValue(const double* genome, int gene) const;

  Engine template_;
  TunableSpec spec_;
  std::vector<Chain> chains_;
  std::vector<ScaleGene> scales_;
  std::vector<ConstantGene> constants_;
  std::vector<Gene> genes_;
  std::vector<double> template_genome_;
  std::vector<std::string> names_;
};

}  // namespace flctune::core
