// The compiled evaluator (see compiled.hpp for the model).
//
// Every arithmetic step mirrors the reference evaluator (evaluate.cpp) and
// fuzzylite 6 operation by operation and in the same order, because the
// contract is bit-identical outputs: a fold of min over three memberships
// is the same whichever evaluator runs it, but a sum of products is not
// once its order changes.
#include "flctune/core/compiled.hpp"

#include <algorithm>
#include <cassert>
#include <cstring>
#include <cmath>
#include <limits>
#include <stdexcept>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "flctune/core/defuzzify.hpp"
#include "flctune/core/membership.hpp"
#include "flctune/core/norms.hpp"

namespace flctune::core {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::uint8_t kNoImplication = 0xff;
// Largest per-position list of a grid block (GridRules keeps its non-zero
// indices on the stack).
constexpr int kMaxGridSize = 64;

// Thresholds that turn fuzzylite's tolerant comparisons against a fixed
// breakpoint p into exact ones. Claim: for every non-NaN x,
//   IsLt(x, p) == (x < lo)  with lo = the smallest double with !IsLt(lo, p),
//   IsGt(x, p) == (x > hi)  with hi = the largest double with !IsGt(hi, p).
// Proof for finite p: IsLt(x, p) = !IsEq(x, p) && x < p. For x >= p it is
// false. For x < p, IsEq(x, p) is fabs(x - p) < 1e-6 (x == p is false), and
// fabs(fl(x - p)) = fl(p - x) (round to nearest is symmetric), which is
// non-increasing in x (rounding is monotone). So {x : IsLt(x, p)} is a
// down-set of the doubles: exactly {x < lo}. Symmetrically {x : IsGt(x, p)}
// is an up-set, {x > hi}. For p = -inf: IsLt is never true (lo = -inf) and
// IsGt(x, -inf) == (x > -inf) (hi = -inf, as IsEq(-inf, -inf)); p = +inf is
// the mirror image. The boundary is searched from p -+ 1e-6 by single ulps
// with the real IsLt/IsGt, so it does not rely on any rounding estimate;
// NaN is returned (the caller then keeps the general path) if it is not
// found within a few ulps, or for NaN p.
double NotLessThreshold(double p) {
  using fuzzy_compare::IsLt;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (p != p) return kNaN;
  if (p == -kInf || p == kInf) return p;
  double t = p - kFuzzyliteEpsilon;
  for (int i = 0; IsLt(t, p); ++i) {  // up to the first x with !IsLt
    if (i > 64) return kNaN;
    t = std::nextafter(t, kInf);
  }
  for (int i = 0; !IsLt(std::nextafter(t, -kInf), p); ++i) {  // down while the one below is !IsLt
    if (i > 64) return kNaN;
    t = std::nextafter(t, -kInf);
  }
  return t;
}

double NotGreaterThreshold(double p) {
  using fuzzy_compare::IsGt;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (p != p) return kNaN;
  if (p == -kInf || p == kInf) return p;
  double t = p + kFuzzyliteEpsilon;
  for (int i = 0; IsGt(t, p); ++i) {
    if (i > 64) return kNaN;
    t = std::nextafter(t, -kInf);
  }
  for (int i = 0; !IsGt(std::nextafter(t, kInf), p); ++i) {
    if (i > 64) return kNaN;
    t = std::nextafter(t, kInf);
  }
  return t;
}

inline bool IsFinite(double x) { return std::isfinite(x); }

// The interval grid (CompiledEngine::IntervalGrid): most entries one
// interval can hold (a partition has 1-2; more only where several terms'
// breakpoints lie within the 1e-6 tolerance of each other).
constexpr int kMaxIntervalEntries = 16;
// Entries per stored interval row: W rounded up to even (packed pairs).
constexpr int IntervalRowWidth(int w) { return (w + 1) / 2 * 2; }

// An interval entry's membership at a finite x, the one expression both
// Compile's check and the run-time path use. Constant branch (h = 0, p = 0,
// den = 1): value + (0 (x - 0)) / 1 = value + (+-0) = value, exactly (value
// is not 0). Linear branch (value = 0): 0 + (h (x - p)) / den, the
// reference's double (0 + y == y except that -0 becomes +0: the same zero).
// Trapezoid's rising edge: 0 + h Min(1, (x - p) / den), with fl::Op::min
// written out (no NaN can occur: x, p finite, den finite and non-zero).
template <typename Entry>
inline double IntervalValue(const Entry& e, double x) {
  if (e.clip) {
    const double t = (x - e.p) / e.den;
    return e.value + e.h * (1.0 < t ? 1.0 : t);
  }
  return e.value + (e.h * (x - e.p)) / e.den;
}

// The interval grid's bucket of x (see IntervalPosition): monotone in x.
template <typename Position>
inline int BucketOf(const Position& pos, double x) {
  double t = (x - pos.origin) * pos.scale;
#if defined(__SSE2__)
  // maxsd/minsd: no branch (the compiler made one of the ternaries below).
  t = _mm_cvtsd_f64(_mm_min_sd(_mm_max_sd(_mm_set_sd(t), _mm_setzero_pd()), _mm_set_sd(pos.last)));
#else
  t = t > 0.0 ? t : 0.0;
  t = t < pos.last ? t : pos.last;
#endif
  return static_cast<int>(t);
}

}  // namespace

// ---------------------------------------------------------------------------
// Scratch

void Scratch::Reset() {
  std::fill(previous_.begin(), previous_.end(), kNaN);
}

// ---------------------------------------------------------------------------
// Compile

struct CompiledEngine::Impl {
  // Builds the slot for (global term, hedges) or (constant), deduplicated.
  static int SlotFor(CompiledEngine& ce, const Engine& engine, const Proposition& p) {
    const InputVariable& var = engine.inputs[static_cast<std::size_t>(p.variable.index)];
    Slot slot;
    if (!var.enabled) {
      slot.kind = Slot::Kind::kConstant;
      slot.constant = 0.0;
    } else if (!p.hedges.empty() && p.hedges.back() == Hedge::kAny) {
      // fuzzylite: the hedges applied (last first) to NaN; `any` gives 1.
      slot.kind = Slot::Kind::kConstant;
      slot.constant = ApplyHedges(p.hedges.data(), static_cast<int>(p.hedges.size()), kNaN);
    } else {
      slot.kind = Slot::Kind::kTerm;
      slot.term = ce.inputs_[static_cast<std::size_t>(p.variable.index)].term_begin + p.term;
    }
    // Deduplicate: the same (term, hedge chain) or the same constant.
    for (std::size_t i = 0; i < ce.slots_.size(); ++i) {
      const Slot& s = ce.slots_[i];
      if (s.kind != slot.kind) continue;
      if (slot.kind == Slot::Kind::kConstant) {
        if (std::memcmp(&s.constant, &slot.constant, sizeof(double)) == 0) return static_cast<int>(i);
        continue;
      }
      if (s.term != slot.term || s.hedge_count != static_cast<int>(p.hedges.size())) continue;
      if (std::equal(p.hedges.begin(), p.hedges.end(), ce.hedges_.begin() + s.hedge_begin)) {
        return static_cast<int>(i);
      }
    }
    if (slot.kind == Slot::Kind::kTerm) {
      slot.hedge_begin = static_cast<int>(ce.hedges_.size());
      slot.hedge_count = static_cast<int>(p.hedges.size());
      ce.hedges_.insert(ce.hedges_.end(), p.hedges.begin(), p.hedges.end());
    }
    ce.slots_.push_back(slot);
    return static_cast<int>(ce.slots_.size()) - 1;
  }

  // Appends the postfix program of the subtree at `node`; returns its max stack depth.
  static int Emit(CompiledEngine& ce, const Engine& engine, const Antecedent& a, int node) {
    const ExpressionNode& n = a.nodes[static_cast<std::size_t>(node)];
    if (n.kind == ExpressionNode::Kind::kProposition) {
      Op op;
      const Proposition& p = n.proposition;
      if (p.variable.role == VariableRef::Role::kInput) {
        op.kind = Op::Kind::kSlot;
        op.slot = SlotFor(ce, engine, p);
      } else {
        op.kind = Op::Kind::kOutputProposition;
        op.output = p.variable.index;
        op.term = p.term;
        op.hedge_begin = static_cast<int>(ce.hedges_.size());
        op.hedge_count = static_cast<int>(p.hedges.size());
        ce.hedges_.insert(ce.hedges_.end(), p.hedges.begin(), p.hedges.end());
        ce.any_output_proposition_ = true;
      }
      ce.ops_.push_back(op);
      return 1;
    }
    const int left = Emit(ce, engine, a, n.left);
    const int right = Emit(ce, engine, a, n.right);
    Op op;
    op.kind = n.kind == ExpressionNode::Kind::kAnd ? Op::Kind::kAnd : Op::Kind::kOr;
    ce.ops_.push_back(op);
    return std::max(left, right + 1);
  }

  using RunFn = void (*)(const CompiledEngine&, const Block&, Scratch&);
  template <int L, int K>
  static RunFn PickUniform(const Block& b) {
    const bool product = b.fast_kind == 2;
    if (product) {
      if (b.unit_weights) return b.grid ? &RunUniform<L, K, true, true, true> : &RunUniform<L, K, true, true, false>;
      return b.grid ? &RunUniform<L, K, true, false, true> : &RunUniform<L, K, true, false, false>;
    }
    if (b.unit_weights) return b.grid ? &RunUniform<L, K, false, true, true> : &RunUniform<L, K, false, true, false>;
    return b.grid ? &RunUniform<L, K, false, false, true> : &RunUniform<L, K, false, false, false>;
  }
  template <int L>
  static RunFn PickUniform(const Block& b) {
    switch (b.conclusion_count) {
      case 1: return PickUniform<L, 1>(b);
      case 2: return PickUniform<L, 2>(b);
      case 3: return PickUniform<L, 3>(b);
      default: return PickUniform<L, 4>(b);
    }
  }
  static RunFn PickUniform(const Block& b) {
    switch (b.chain_length) {
      case 1: return PickUniform<1>(b);
      case 2: return PickUniform<2>(b);
      case 3: return PickUniform<3>(b);
      default: return PickUniform<4>(b);
    }
  }

  // --- the interval grid (see CompiledEngine::IntervalGrid) ----------------
  using IntervalEntry = CompiledEngine::IntervalEntry;
  using IntervalRunFn = void (*)(const CompiledEngine&, const double*, Scratch&, double*);

  // The branch Membership (membership.hpp) takes for a Triangle, Trapezoid
  // or Ramp with finite parameters at x, line by line: false for a branch
  // that returns h * 0.0 (a zero proposition: the term is left out of the
  // interval), else the branch as an entry. A falling edge h (c - x) / (c - b)
  // is stored as h (x - c) / -(c - b): fl(x - c) = -fl(c - x), and negating
  // both operands of a product or quotient gives the same magnitude, so
  // the value is the same double (up to the sign of a zero, and entry
  // values are value + ..., which turns -0 into +0 as the reference has).
  static bool BranchAt(TermKind kind, const double* p, double h, double x, IntervalEntry* e) {
    using namespace fuzzy_compare;
    *e = IntervalEntry();
    auto constant = [&](double v) {
      e->value = v;
      return v != 0.0;
    };
    auto linear = [&](double from, double den, bool clip) {
      e->h = h;
      e->p = from;
      e->den = den;
      e->clip = clip ? 1 : 0;
      return true;
    };
    switch (kind) {
      case TermKind::kTriangle: {
        const double a = p[0], b = p[1], c = p[2];
        if (IsLt(x, a) || IsGt(x, c)) return false;
        if (IsEq(x, b)) return constant(h * 1.0);
        if (IsLt(x, b)) return linear(a, b - a, false);
        return linear(c, -(c - b), false);
      }
      case TermKind::kTrapezoid: {
        const double a = p[0], b = p[1], c = p[2], d = p[3];
        if (IsLt(x, a) || IsGt(x, d)) return false;
        if (IsLt(x, b)) return linear(a, b - a, true);
        if (IsLE(x, c)) return constant(h * 1.0);
        if (IsLt(x, d)) return linear(d, -(d - c), false);
        return false;  // d is finite: h * 0.0
      }
      case TermKind::kRamp: {
        const double start = p[0], end = p[1];
        if (IsEq(start, end)) return false;
        if (IsLt(start, end)) {
          if (IsLE(x, start)) return false;
          if (IsGE(x, end)) return constant(h * 1.0);
          return linear(start, end - start, false);
        }
        if (IsGE(x, start)) return false;
        if (IsLE(x, end)) return constant(h * 1.0);
        return linear(start, -(start - end), false);
      }
      default:
        return false;
    }
  }

  template <int L, int K, int W>
  static IntervalRunFn PickInterval(bool product, bool in_order) {
    if (product) return in_order ? &RunIntervalGrid<L, K, W, true, true> : &RunIntervalGrid<L, K, W, true, false>;
    return in_order ? &RunIntervalGrid<L, K, W, false, true> : &RunIntervalGrid<L, K, W, false, false>;
  }
  template <int L, int K>
  static IntervalRunFn PickInterval(int w, bool product, bool in_order) {
    switch (w) {
      case 1: return PickInterval<L, K, 1>(product, in_order);
      case 2: return PickInterval<L, K, 2>(product, in_order);
      default: return PickInterval<L, K, 4>(product, in_order);
    }
  }
  template <int L>
  static IntervalRunFn PickInterval(int k, int w, bool product, bool in_order) {
    switch (k) {
      case 1: return PickInterval<L, 1>(w, product, in_order);
      case 2: return PickInterval<L, 2>(w, product, in_order);
      case 3: return PickInterval<L, 3>(w, product, in_order);
      default: return PickInterval<L, 4>(w, product, in_order);
    }
  }
  static IntervalRunFn PickInterval(int l, int k, int w, bool product, bool in_order) {
    switch (l) {
      case 1: return PickInterval<1>(k, w, product, in_order);
      case 2: return PickInterval<2>(k, w, product, in_order);
      case 3: return PickInterval<3>(k, w, product, in_order);
      default: return PickInterval<4>(k, w, product, in_order);
    }
  }

  // Sets ce.interval_grid_.run when the whole engine qualifies (else leaves
  // it null and every evaluation takes the general path): exactly one
  // (enabled) rule block, uniform (see Block), concluding every output;
  // position d of every rule names a plain (unhedged) term of one and the
  // same input variable; the rules are each tuple of the positions' term
  // lists exactly once (in tuple order with <= 4096 rules, or in any order
  // with < 64); every such term is a Triangle, Trapezoid or Ramp with
  // finite parameters and height; weights in [0, 1]. Each interval's
  // entries are checked against Membership at sampled points (both ends and
  // inside), and the bucket lookup against the plain count of cuts, before
  // the path is taken.
  static void BuildIntervalGrid(CompiledEngine& ce) {
    using Block = CompiledEngine::Block;
    constexpr double kInf = std::numeric_limits<double>::infinity();
    constexpr double kMax = std::numeric_limits<double>::max();
    if (ce.blocks_.size() != 1) return;
    const Block& b = ce.blocks_[0];
    if (!b.uniform) return;
    const int length = b.chain_length, conclusions = b.conclusion_count;
    const int rules = b.rule_end - b.rule_begin;
    if (rules < 1 || rules > 4096 || conclusions != static_cast<int>(ce.outputs_.size())) return;
    const double* weights = ce.uniform_weights_.data() + b.uniform_weight_begin;
    if (!std::all_of(weights, weights + rules, [](double w) { return w >= 0.0 && w <= 1.0; })) return;
    const double* constants = ce.uniform_constants_.data() + b.uniform_constant_begin;
    const int input_terms = ce.inputs_.empty() ? 0 : ce.inputs_.back().term_end;
    auto input_of = [&ce](int t) {
      for (std::size_t i = 0; i < ce.inputs_.size(); ++i) {
        if (ce.inputs_[i].term_begin <= t && t < ce.inputs_[i].term_end) return static_cast<int>(i);
      }
      return -1;
    };
    const int* slots = ce.uniform_slots_.data() + b.uniform_slot_begin;
    CompiledEngine::IntervalGrid g;
    g.length = length;
    g.conclusions = conclusions;
    g.rules = rules;
    std::vector<std::vector<int>> lists(static_cast<std::size_t>(length));
    for (int d = 0; d < length; ++d) {
      std::vector<int>& list = lists[static_cast<std::size_t>(d)];
      int input = -1;
      for (int r = 0; r < rules; ++r) {
        const int t = slots[r * length + d];  // a plain slot's value index is its term (hedged: >= term count)
        if (t < 0 || t >= input_terms) return;
        const int i = input_of(t);
        if (i < 0 || (r > 0 && i != input)) return;
        input = i;
        if (std::find(list.begin(), list.end(), t) == list.end()) list.push_back(t);
      }
      g.position[d].input = input;
      const CompiledEngine::Input& in = ce.inputs_[static_cast<std::size_t>(input)];
      g.position[d].lock_range = in.lock_range;
      g.position[d].minimum = in.minimum;
      g.position[d].maximum = in.maximum;
      for (const int t : list) {
        const std::size_t gt = static_cast<std::size_t>(t);
        const TermKind kind = ce.term_kind_[gt];
        if (kind != TermKind::kTriangle && kind != TermKind::kTrapezoid && kind != TermKind::kRamp) return;
        const int n = ExpectedParameterCount(kind);
        if (ce.term_param_count_[gt] < n || !std::isfinite(ce.term_height_[gt])) return;
        const double* p = ce.params_.data() + ce.term_param_begin_[gt];
        if (!std::all_of(p, p + n, [](double v) { return std::isfinite(v); })) return;
      }
    }
    // Complete grid: tuple = mixed radix of the list indices, last position
    // fastest; a tuple with a padding entry (offset `rules`, larger than
    // every real tuple) maps to the trash rule R = rules.
    long product = 1;
    for (const std::vector<int>& list : lists) product *= static_cast<long>(list.size());
    if (product != rules) return;
    int stride[4] = {0, 0, 0, 0};
    for (int d = length - 1, s = 1; d >= 0; --d) {
      stride[d] = s;
      s *= static_cast<int>(lists[static_cast<std::size_t>(d)].size());
    }
    const int pad_offset = rules;
    std::vector<int> tuple_rule(static_cast<std::size_t>((length + 1) * rules), rules);
    for (int r = 0; r < rules; ++r) {
      int tuple = 0;
      for (int d = 0; d < length; ++d) {
        const std::vector<int>& list = lists[static_cast<std::size_t>(d)];
        tuple += static_cast<int>(std::find(list.begin(), list.end(), slots[r * length + d]) - list.begin()) * stride[d];
      }
      if (tuple_rule[static_cast<std::size_t>(tuple)] != rules) return;  // each tuple once
      tuple_rule[static_cast<std::size_t>(tuple)] = r;
    }
    bool in_order = true;
    for (int t = 0; t < rules; ++t) in_order = in_order && tuple_rule[static_cast<std::size_t>(t)] == t;
    if (!in_order && rules > 63) return;  // the fired rules are one 64-bit set (rules and the trash rule)

    // Per position: cuts, buckets, intervals, entries. Built into locals
    // first, so a late rejection leaves ce unchanged.
    std::vector<int> all_base;
    std::vector<double> all_bucket_cuts;
    std::vector<bool> all_overflow;
    std::vector<CompiledEngine::IntervalBucket> all_buckets;
    std::vector<IntervalEntry> all_entries;
    std::vector<std::vector<std::vector<IntervalEntry>>> position_entries(static_cast<std::size_t>(length));
    std::vector<int> position_buckets(static_cast<std::size_t>(length));
    for (int d = 0; d < length; ++d) {
      const std::vector<int>& list = lists[static_cast<std::size_t>(d)];
      CompiledEngine::IntervalPosition& pos = g.position[d];
      // The branches of Membership test IsLt(x, p) == (x < lo(p)) and
      // IsGt(x, p) == (x > hi(p)) == (x >= next(hi(p))) for the breakpoints
      // p (see NotLessThreshold): between consecutive cuts every test, so
      // every branch, is fixed.
      std::vector<double> cuts;
      for (const int t : list) {
        const std::size_t gt = static_cast<std::size_t>(t);
        const double* p = ce.params_.data() + ce.term_param_begin_[gt];
        for (int k = 0; k < ExpectedParameterCount(ce.term_kind_[gt]); ++k) {
          const double lo = NotLessThreshold(p[k]), hi = NotGreaterThreshold(p[k]);
          if (std::isnan(lo) || std::isnan(hi)) return;
          cuts.push_back(lo);
          cuts.push_back(std::nextafter(hi, kInf));
        }
      }
      std::sort(cuts.begin(), cuts.end());
      cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
      if (!std::all_of(cuts.begin(), cuts.end(), [](double c) { return std::isfinite(c); })) return;
      const int n = static_cast<int>(cuts.size());

      // Buckets: the fewest (a power of two up to 4096) with at most two
      // cuts each. bucket() is monotone in x (a difference, a product by a
      // positive scale, a clamp and a truncation, each monotone), so every
      // cut of a lower bucket is < x and every cut of a higher one is > x.
      // A bucket that still holds more (breakpoints a few 1e-6 apart) is
      // marked: rows falling into it take the general path.
      pos.origin = cuts.front();
      std::vector<int> bucket_of(cuts.size());
      std::vector<int> per_bucket;
      int bucket_count = 1;
      for (;; bucket_count *= 2) {
        const double span = cuts.back() - cuts.front();
        pos.scale = span > 0.0 ? bucket_count / span : 0.0;
        pos.last = bucket_count - 1;
        if (!std::isfinite(pos.scale)) return;
        per_bucket.assign(static_cast<std::size_t>(bucket_count), 0);
        bool overfull = false;
        for (std::size_t c = 0; c < cuts.size(); ++c) {
          bucket_of[c] = BucketOf(pos, cuts[c]);
          overfull = ++per_bucket[static_cast<std::size_t>(bucket_of[c])] > 2 || overfull;
        }
        if (!overfull || bucket_count == 4096) break;
      }
      pos.bucket_begin = static_cast<int>(all_base.size());
      position_buckets[static_cast<std::size_t>(d)] = bucket_count;
      for (int bk = 0; bk < bucket_count; ++bk) {
        int below = 0;
        double in_bucket[2] = {kInf, kInf};  // +inf: never <= a finite x
        int m = 0;
        for (std::size_t c = 0; c < cuts.size(); ++c) {
          if (bucket_of[c] < bk) ++below;
          if (bucket_of[c] == bk && m < 2) in_bucket[m++] = cuts[c];
        }
        all_base.push_back(below);
        all_bucket_cuts.push_back(in_bucket[0]);
        all_bucket_cuts.push_back(in_bucket[1]);
        all_overflow.push_back(per_bucket[static_cast<std::size_t>(bk)] > 2);
      }

      // Intervals: entries (non-zero terms), then the width.
      std::vector<std::vector<IntervalEntry>> interval_entries(static_cast<std::size_t>(n + 1));
      int width = 0, widest = 0;
      for (int k = 0; k <= n; ++k) {
        // Interval k: [cuts[k - 1], cuts[k]) (unbounded at the ends).
        const double lower = k == 0 ? -kMax : cuts[static_cast<std::size_t>(k - 1)];
        const double upper = k == n ? kMax : std::nextafter(cuts[static_cast<std::size_t>(k)], -kInf);
        std::vector<IntervalEntry>& entries = interval_entries[static_cast<std::size_t>(k)];
        for (std::size_t j = 0; j < list.size(); ++j) {
          const std::size_t gt = static_cast<std::size_t>(list[j]);
          IntervalEntry e;
          if (!BranchAt(ce.term_kind_[gt], ce.params_.data() + ce.term_param_begin_[gt], ce.term_height_[gt], lower, &e)) {
            continue;
          }
          if (!(std::isfinite(e.den) && e.den != 0.0)) return;
          e.offset = static_cast<int>(j) * stride[d];
          entries.push_back(e);
        }
        const int count = static_cast<int>(entries.size());
        widest = std::max(widest, count);
        if (upper - lower > 1e-5) width = std::max(width, count);
        // Check: at sampled points of the interval, the bucket lookup and
        // the plain count of cuts give k, and every term's Membership is
        // the entry's value (or 0 for a term left out); any disagreement
        // keeps the general path.
        for (int i = 0; i <= 8; ++i) {
          double x = i == 0 ? lower : i == 8 ? upper : lower / 8 * (8 - i) + upper / 8 * i;
          x = std::min(std::max(x, lower), upper);
          int index = 0;
          for (const double c : cuts) index += x >= c;
          const int bk = BucketOf(pos, x);
          const double* bc = all_bucket_cuts.data() + 2 * (pos.bucket_begin + bk);
          const int looked_up = all_base[static_cast<std::size_t>(pos.bucket_begin + bk)] + (x >= bc[0]) + (x >= bc[1]);
          if (index != k || (looked_up != k && !all_overflow[static_cast<std::size_t>(pos.bucket_begin + bk)])) return;
          for (std::size_t j = 0; j < list.size(); ++j) {
            const std::size_t gt = static_cast<std::size_t>(list[j]);
            const double expected = Membership(ce.term_kind_[gt], ce.params_.data() + ce.term_param_begin_[gt],
                                               ce.term_param_count_[gt], ce.term_height_[gt], x);
            double got = 0.0;
            for (const IntervalEntry& e : entries) {
              if (e.offset == static_cast<int>(j) * stride[d]) got = IntervalValue(e, x);
            }
            const bool same = (expected == 0.0 && got == 0.0) || std::memcmp(&expected, &got, sizeof(double)) == 0;
            if (!same) return;
          }
        }
      }
      if (widest > kMaxIntervalEntries) return;
      pos.width = width;
      position_entries[static_cast<std::size_t>(d)] = std::move(interval_entries);
    }
    // One width for every position (the run-time loops are unrolled for
    // it): the widest wide interval. Intervals narrower than 1e-5 (around a
    // breakpoint, within the tolerance) may hold more entries: left as they
    // are, they send the row to the general path; the others are padded.
    int width = 1;
    for (int d = 0; d < length; ++d) width = std::max(width, g.position[d].width);
    if (width > 4) return;
    if (width == 3) width = 4;  // instantiated for W = 1, 2, 4 (three overlapping terms are rare)
    const int row_width = (width + 1) / 2 * 2;  // IntervalRowWidth(W)
    for (int d = 0; d < length; ++d) {
      CompiledEngine::IntervalPosition& pos = g.position[d];
      pos.width = width;
      std::vector<int> interval_begin;  // per interval: entry begin, or -1 (more than W entries)
      for (std::vector<IntervalEntry>& entries : position_entries[static_cast<std::size_t>(d)]) {
        if (static_cast<int>(entries.size()) > width) {
          interval_begin.push_back(-1);
          continue;
        }
        IntervalEntry pad;  // value 0: a zero proposition, tuple -> trash rule
        pad.offset = pad_offset;
        entries.resize(static_cast<std::size_t>(row_width), pad);  // W, then to an even count (packed pairs)
        interval_begin.push_back(static_cast<int>(all_entries.size()));
        all_entries.insert(all_entries.end(), entries.begin(), entries.end());
      }
      // Bucket records: interval base + j for the j cuts of the bucket <= x.
      const int old_begin = pos.bucket_begin;
      pos.bucket_begin = static_cast<int>(all_buckets.size());
      for (int bk = 0; bk < position_buckets[static_cast<std::size_t>(d)]; ++bk) {
        CompiledEngine::IntervalBucket record;
        record.cut[0] = all_bucket_cuts[static_cast<std::size_t>(2 * (old_begin + bk))];
        record.cut[1] = all_bucket_cuts[static_cast<std::size_t>(2 * (old_begin + bk) + 1)];
        const int base = all_base[static_cast<std::size_t>(old_begin + bk)];
        for (int j = 0; j < 3; ++j) {
          const int k = base + j;
          const bool exists = k < static_cast<int>(interval_begin.size()) && !all_overflow[static_cast<std::size_t>(old_begin + bk)];
          record.begin[j] = exists ? interval_begin[static_cast<std::size_t>(k)] : -1;
          if (record.begin[j] >= 0) {  // (begin << 1) | whether an entry is a Trapezoid's clipped edge
            const IntervalEntry* e = all_entries.data() + record.begin[j];
            const bool clip = std::any_of(e, e + width, [](const IntervalEntry& q) { return q.clip != 0; });
            record.begin[j] = record.begin[j] * 4 + (clip ? 1 : 0);  // the row's first double | clip
          }
        }
        all_buckets.push_back(record);
      }
    }
    for (int k = 0; k < conclusions; ++k) {
      const int o = b.uniform_outputs[k];
      const CompiledEngine::Output& out = ce.outputs_[static_cast<std::size_t>(o)];
      CompiledEngine::IntervalOutput& io = g.outputs[k];
      io.output = o;
      io.weighted_average = out.defuzzifier.kind == DefuzzifierKind::kWeightedAverage;
      io.lock_range = out.lock_range;
      io.lock_previous = out.lock_previous;
      io.minimum = out.minimum;
      io.maximum = out.maximum;
      io.default_value = out.default_value;
    }
    g.lock_inputs = false;
    for (int d = 0; d < length; ++d) g.lock_inputs = g.lock_inputs || g.position[d].lock_range;
    g.track_previous = false;
    g.plain_outputs = true;
    for (int k = 0; k < conclusions; ++k) {
      const CompiledEngine::IntervalOutput& io = g.outputs[k];
      g.track_previous = g.track_previous || io.lock_previous;
      g.plain_outputs = g.plain_outputs && io.weighted_average && !io.lock_range && !io.lock_previous;
    }
    g.identity_outputs = true;
    for (int k = 0; k < conclusions; ++k) g.identity_outputs = g.identity_outputs && g.outputs[k].output == k;
    g.run = PickInterval(length, conclusions, width, b.fast_kind == 2, in_order);
    const int row = (conclusions + 1) / 2 * 2;  // TskSums<K>::kStride
    ce.interval_constants_.assign(static_cast<std::size_t>((rules + 1) * row), 0.0);
    for (int r = 0; r < rules; ++r) {
      for (int k = 0; k < conclusions; ++k) {
        ce.interval_constants_[static_cast<std::size_t>(r * row + k)] = constants[r * conclusions + k];
      }
    }
    ce.interval_tuple_weights_.clear();
    ce.interval_tuple_constants_.clear();
    g.unit_weights = std::all_of(weights, weights + rules, [](double w) { return w == 1.0; });
    for (const int r : tuple_rule) {
      ce.interval_tuple_weights_.push_back(r < rules ? weights[r] : 0.0);
      for (int k = 0; k < row; ++k) {
        ce.interval_tuple_constants_.push_back(ce.interval_constants_[static_cast<std::size_t>(r * row + k)]);
      }
    }
    ce.interval_tuple_rule_ = std::move(tuple_rule);
    ce.interval_buckets_ = std::move(all_buckets);
    // Rows of row_width entries as structure of arrays (packed pairs).
    const std::size_t rows = all_entries.size() / static_cast<std::size_t>(row_width);
    ce.interval_rows_.assign(rows * 4 * static_cast<std::size_t>(row_width), 0.0);
    ce.interval_row_offsets_.assign(all_entries.size(), 0);
    ce.interval_row_clips_.assign(all_entries.size(), 0);
    for (std::size_t r = 0; r < rows; ++r) {
      double* soa = ce.interval_rows_.data() + r * 4 * static_cast<std::size_t>(row_width);
      for (int m = 0; m < row_width; ++m) {
        const std::size_t i = r * static_cast<std::size_t>(row_width) + static_cast<std::size_t>(m);
        const IntervalEntry& e = all_entries[i];
        soa[m] = e.value;
        soa[row_width + m] = e.h;
        soa[2 * row_width + m] = e.p;
        soa[3 * row_width + m] = e.den;
        ce.interval_row_offsets_[i] = e.offset;
        ce.interval_row_clips_[i] = static_cast<std::uint8_t>(e.clip);
      }
    }
    ce.interval_grid_ = g;
  }

  // A left-deep chain "p1 op p2 op p3 ..." of input propositions with one
  // operator: returns true and the slot list.
  static bool AsChain(const CompiledEngine& ce, int op_begin, int op_count, bool* is_or, std::vector<int>* slots) {
    const Op* ops = ce.ops_.data() + op_begin;
    if (op_count < 1 || ops[0].kind != Op::Kind::kSlot) return false;
    slots->assign(1, ops[0].slot);
    if (op_count == 1) {
      *is_or = false;
      return true;
    }
    if (op_count % 2 == 0) return false;
    const Op::Kind chain_op = ops[2].kind;
    if (chain_op != Op::Kind::kAnd && chain_op != Op::Kind::kOr) return false;
    for (int i = 1; i < op_count; i += 2) {
      if (ops[i].kind != Op::Kind::kSlot || ops[i + 1].kind != chain_op) return false;
      slots->push_back(ops[i].slot);
    }
    *is_or = chain_op == Op::Kind::kOr;
    return true;
  }
};

CompiledEngine Compile(const Engine& engine) {
  const std::vector<std::string> errors = engine.Validate();
  if (!errors.empty()) {
    std::string message = "Compile: engine '" + engine.name + "' is not valid: " + errors.front();
    if (errors.size() > 1) message += " (and " + std::to_string(errors.size() - 1) + " more)";
    throw std::invalid_argument(message);
  }
  using Impl = CompiledEngine::Impl;
  CompiledEngine ce;

  auto add_term = [&ce](const Term& t) {
    ce.term_kind_.push_back(t.kind);
    ce.term_param_begin_.push_back(static_cast<int>(ce.params_.size()));
    ce.term_param_count_.push_back(static_cast<int>(t.parameters.size()));
    ce.term_height_.push_back(t.height);
    ce.params_.insert(ce.params_.end(), t.parameters.begin(), t.parameters.end());
  };

  for (const InputVariable& v : engine.inputs) {
    CompiledEngine::Input in;
    in.minimum = v.minimum;
    in.maximum = v.maximum;
    in.lock_range = v.lock_value_in_range;
    in.term_begin = static_cast<int>(ce.term_kind_.size());
    for (const Term& t : v.terms) add_term(t);
    in.term_end = static_cast<int>(ce.term_kind_.size());
    ce.inputs_.push_back(in);
    ce.input_names_.push_back(v.name);
  }
  for (const OutputVariable& v : engine.outputs) {
    CompiledEngine::Output out;
    out.enabled = v.enabled;
    out.minimum = v.minimum;
    out.maximum = v.maximum;
    out.lock_range = v.lock_value_in_range;
    out.has_aggregation = v.aggregation.has_value();
    out.aggregation = v.aggregation.value_or(SNorm::kMaximum);
    out.defuzzifier = v.defuzzifier;
    out.default_value = v.default_value;
    out.lock_previous = v.lock_previous_value;
    out.term_begin = static_cast<int>(ce.term_kind_.size());
    out.term_count = static_cast<int>(v.terms.size());
    for (const Term& t : v.terms) add_term(t);
    ce.outputs_.push_back(out);
    ce.output_names_.push_back(v.name);
  }

  // Rules.
  std::vector<int> capacity(engine.outputs.size(), 0);
  std::vector<int> chain;
  for (const RuleBlock& rb : engine.rule_blocks) {
    if (!rb.enabled) continue;  // fuzzylite skips disabled blocks entirely
    CompiledEngine::Block block;
    block.rule_begin = static_cast<int>(ce.rules_.size());
    block.has_conjunction = rb.conjunction.has_value();
    block.has_disjunction = rb.disjunction.has_value();
    block.has_implication = rb.implication.has_value();
    block.conjunction = rb.conjunction.value_or(TNorm::kMinimum);
    block.disjunction = rb.disjunction.value_or(SNorm::kMaximum);
    block.implication = rb.implication.value_or(TNorm::kMinimum);
    block.activation = rb.activation;
    for (const Rule& r : rb.rules) {
      CompiledEngine::CompiledRule cr;
      cr.weight = r.weight;
      cr.enabled = r.enabled;
      cr.op_begin = static_cast<int>(ce.ops_.size());
      const int depth = Impl::Emit(ce, engine, r.antecedent, r.antecedent.root);
      ce.max_stack_ = std::max(ce.max_stack_, depth);
      cr.op_count = static_cast<int>(ce.ops_.size()) - cr.op_begin;
      bool is_or = false;
      if (Impl::AsChain(ce, cr.op_begin, cr.op_count, &is_or, &chain)) {
        cr.chain = true;
        cr.chain_is_or = is_or;
        cr.chain_begin = static_cast<int>(ce.chain_slots_.size());
        cr.chain_count = static_cast<int>(chain.size());
        ce.chain_slots_.insert(ce.chain_slots_.end(), chain.begin(), chain.end());
      }
      cr.conclusion_begin = static_cast<int>(ce.conclusions_.size());
      for (const core::Conclusion& c : r.consequent) {
        CompiledEngine::Conclusion cc;
        cc.output = c.output;
        cc.term = c.term;
        cc.hedge_begin = static_cast<int>(ce.hedges_.size());
        cc.hedge_count = static_cast<int>(c.hedges.size());
        ce.hedges_.insert(ce.hedges_.end(), c.hedges.begin(), c.hedges.end());
        const Term& t = engine.outputs[static_cast<std::size_t>(c.output)].terms[static_cast<std::size_t>(c.term)];
        cc.constant = t.kind == TermKind::kConstant ? t.parameters[0] : kNaN;
        ce.conclusions_.push_back(cc);
        ++capacity[static_cast<std::size_t>(c.output)];
      }
      cr.conclusion_count = static_cast<int>(ce.conclusions_.size()) - cr.conclusion_begin;
      ce.rules_.push_back(cr);
    }
    block.rule_end = static_cast<int>(ce.rules_.size());
    ce.blocks_.push_back(block);
  }

  // Where each slot's value lives in Scratch::slots_: a slot without hedges
  // IS its term's membership (index = term), so nothing is copied; hedged
  // and constant slots follow the memberships (index = terms + slot).
  const int term_count = static_cast<int>(ce.term_kind_.size());
  std::vector<int> value_index(ce.slots_.size());
  for (std::size_t i = 0; i < ce.slots_.size(); ++i) {
    const CompiledEngine::Slot& s = ce.slots_[i];
    const bool plain = s.kind == CompiledEngine::Slot::Kind::kTerm && s.hedge_count == 0;
    value_index[i] = plain ? s.term : term_count + static_cast<int>(i);
    if (s.kind == CompiledEngine::Slot::Kind::kTerm && !plain) ce.hedged_slot_index_.push_back(static_cast<int>(i));
  }
  for (CompiledEngine::Op& op : ce.ops_) {
    if (op.kind == CompiledEngine::Op::Kind::kSlot) op.slot = value_index[static_cast<std::size_t>(op.slot)];
  }
  for (int& k : ce.chain_slots_) k = value_index[static_cast<std::size_t>(k)];

  // Outputs: activated-term segments, fast TSK outputs, sample tables.
  std::vector<bool> read_by_antecedent(engine.outputs.size(), false);
  for (const CompiledEngine::Op& op : ce.ops_) {
    if (op.kind == CompiledEngine::Op::Kind::kOutputProposition) read_by_antecedent[static_cast<std::size_t>(op.output)] = true;
  }
  int segment = 0;
  for (std::size_t o = 0; o < ce.outputs_.size(); ++o) {
    CompiledEngine::Output& out = ce.outputs_[o];
    const OutputVariable& v = engine.outputs[o];
    out.activated_begin = segment;
    out.activated_capacity = capacity[o];
    segment += capacity[o];
    const bool all_constant = std::all_of(v.terms.begin(), v.terms.end(),
                                          [](const Term& t) { return t.kind == TermKind::kConstant; });
    const bool takagi_sugeno = v.defuzzifier.type != WeightedType::kTsukamoto;
    out.fast_tsk = v.enabled && IsWeighted(v.defuzzifier.kind) && all_constant && takagi_sugeno && !read_by_antecedent[o];
    out.has_linear_term = std::any_of(v.terms.begin(), v.terms.end(),
                                      [](const Term& t) { return t.kind == TermKind::kLinear; });
    if (IsIntegral(v.defuzzifier.kind) && IsFinite(v.minimum + v.maximum) && v.defuzzifier.resolution > 0) {
      const int resolution = v.defuzzifier.resolution;
      ce.max_resolution_ = std::max(ce.max_resolution_, resolution);
      const double dx = (v.maximum - v.minimum) / resolution;
      auto fill = [&](bool right_to_left) {
        const int begin = static_cast<int>(ce.tables_.size());
        for (int t = 0; t < out.term_count; ++t) {
          const std::size_t g = static_cast<std::size_t>(out.term_begin + t);
          const double* p = ce.params_.data() + ce.term_param_begin_[g];
          for (int i = 0; i < resolution; ++i) {
            // The exact expressions of DefuzzifyIntegral, so the points are bit-identical.
            const double x = right_to_left ? v.maximum - (i + 0.5) * dx : v.minimum + (i + 0.5) * dx;
            ce.tables_.push_back(Membership(ce.term_kind_[g], p, ce.term_param_count_[g], ce.term_height_[g], x));
          }
        }
        return begin;
      };
      const DefuzzifierKind kind = v.defuzzifier.kind;
      const std::size_t tables_begin = ce.tables_.size();
      if (kind != DefuzzifierKind::kLargestOfMaximum) {
        out.table_left_begin = fill(false);
        ce.support_lo_.resize(ce.term_kind_.size(), 0);
        ce.support_hi_.resize(ce.term_kind_.size(), 0);
        for (int t = 0; t < out.term_count; ++t) {
          const double* row = ce.tables_.data() + out.table_left_begin + t * resolution;
          auto positive_zero = [](double m) { return m == 0.0 && !std::signbit(m); };
          int lo = 0, hi = resolution;
          while (lo < hi && positive_zero(row[lo])) ++lo;
          while (hi > lo && positive_zero(row[hi - 1])) --hi;
          ce.support_lo_[static_cast<std::size_t>(out.term_begin + t)] = lo;
          ce.support_hi_[static_cast<std::size_t>(out.term_begin + t)] = hi;
        }
      }
      if (kind == DefuzzifierKind::kLargestOfMaximum || kind == DefuzzifierKind::kBisector) {
        out.table_right_begin = fill(true);
      }
      out.tables_nan_free = std::none_of(ce.tables_.begin() + static_cast<std::ptrdiff_t>(tables_begin), ce.tables_.end(),
                                         [](double m) { return std::isnan(m); });
    }
  }

  // Block fast paths.
  for (CompiledEngine::Block& block : ce.blocks_) {
    bool all_and_chains = true;
    bool all_fast_outputs = true;
    for (int r = block.rule_begin; r < block.rule_end; ++r) {
      const CompiledEngine::CompiledRule& cr = ce.rules_[static_cast<std::size_t>(r)];
      if (!cr.chain || (cr.chain_count > 1 && cr.chain_is_or)) all_and_chains = false;
      for (int c = cr.conclusion_begin; c < cr.conclusion_begin + cr.conclusion_count; ++c) {
        const CompiledEngine::Conclusion& cc = ce.conclusions_[static_cast<std::size_t>(c)];
        if (cc.hedge_count != 0 || !ce.outputs_[static_cast<std::size_t>(cc.output)].fast_tsk) all_fast_outputs = false;
      }
    }
    if (all_and_chains && block.activation.kind == ActivationKind::kGeneral && all_fast_outputs) {
      const bool needs_conjunction = std::any_of(ce.rules_.begin() + block.rule_begin, ce.rules_.begin() + block.rule_end,
                                                 [](const CompiledEngine::CompiledRule& cr) { return cr.chain_count > 1; });
      if (!needs_conjunction || block.conjunction == TNorm::kMinimum) block.fast_kind = 1;
      if (needs_conjunction && block.conjunction == TNorm::kAlgebraicProduct) block.fast_kind = 2;
    }
    if (block.fast_kind == 0 || block.rule_end == block.rule_begin) continue;
    // Uniform layout?
    const CompiledEngine::CompiledRule& first = ce.rules_[static_cast<std::size_t>(block.rule_begin)];
    const int length = first.chain_count, conclusions = first.conclusion_count;
    bool uniform = length >= 1 && length <= 4 && conclusions >= 1 && conclusions <= 4;
    for (int k = 0; uniform && k < conclusions; ++k) {
      const int o = ce.conclusions_[static_cast<std::size_t>(first.conclusion_begin + k)].output;
      for (int j = 0; j < k; ++j) uniform = uniform && block.uniform_outputs[j] != o;  // distinct
      block.uniform_outputs[k] = o;
    }
    for (int r = block.rule_begin; uniform && r < block.rule_end; ++r) {
      const CompiledEngine::CompiledRule& cr = ce.rules_[static_cast<std::size_t>(r)];
      uniform = cr.enabled && cr.chain_count == length && cr.conclusion_count == conclusions;
      for (int k = 0; uniform && k < conclusions; ++k) {
        const CompiledEngine::Conclusion& cc = ce.conclusions_[static_cast<std::size_t>(cr.conclusion_begin + k)];
        uniform = cc.output == block.uniform_outputs[k] && std::isfinite(cc.constant);
      }
    }
    if (!uniform) continue;
    block.uniform = true;
    block.unit_weights = true;
    block.chain_length = length;
    block.conclusion_count = conclusions;
    block.uniform_slot_begin = static_cast<int>(ce.uniform_slots_.size());
    block.uniform_constant_begin = static_cast<int>(ce.uniform_constants_.size());
    block.uniform_weight_begin = static_cast<int>(ce.uniform_weights_.size());
    for (int r = block.rule_begin; r < block.rule_end; ++r) {
      const CompiledEngine::CompiledRule& cr = ce.rules_[static_cast<std::size_t>(r)];
      for (int k = 0; k < length; ++k) ce.uniform_slots_.push_back(ce.chain_slots_[static_cast<std::size_t>(cr.chain_begin + k)]);
      for (int k = 0; k < conclusions; ++k) {
        ce.uniform_constants_.push_back(ce.conclusions_[static_cast<std::size_t>(cr.conclusion_begin + k)].constant);
      }
      ce.uniform_weights_.push_back(cr.weight);
      if (cr.weight != 1.0) block.unit_weights = false;
    }
    block.uniform_group_begin = static_cast<int>(ce.uniform_groups_.size());
    const int* slots = ce.uniform_slots_.data() + block.uniform_slot_begin;
    for (int r = 0; r < block.rule_end - block.rule_begin; ++r) {
      const bool same_prefix = r > 0 && length > 1 &&
                               std::equal(slots + r * length, slots + r * length + length - 1,
                                          slots + ce.uniform_groups_.back().begin * length);
      if (same_prefix) {
        ++ce.uniform_groups_.back().count;
      } else {
        CompiledEngine::UniformGroup group;
        group.begin = r;
        group.count = 1;
        ce.uniform_groups_.push_back(group);
      }
    }
    block.uniform_group_count = static_cast<int>(ce.uniform_groups_.size()) - block.uniform_group_begin;

    // Grid? Position d's list: its distinct slots in order of first use; the
    // block is a grid when the rules are exactly the lists' cartesian
    // product, each tuple once (any order). Weights must be >= 0 (Validate
    // guarantees [0, 1]) for the zero skip (GridRules).
    const int rule_count = block.rule_end - block.rule_begin;
    std::vector<std::vector<int>> lists(static_cast<std::size_t>(length));
    for (int r = 0; r < rule_count; ++r) {
      for (int d = 0; d < length; ++d) {
        std::vector<int>& list = lists[static_cast<std::size_t>(d)];
        const int slot = slots[r * length + d];
        if (std::find(list.begin(), list.end(), slot) == list.end()) list.push_back(slot);
      }
    }
    long product = 1;
    bool grid = std::all_of(ce.uniform_weights_.begin() + block.uniform_weight_begin, ce.uniform_weights_.end(),
                            [](double w) { return w >= 0.0; });
    for (const std::vector<int>& list : lists) {
      product *= static_cast<long>(list.size());
      grid = grid && static_cast<int>(list.size()) <= kMaxGridSize;
    }
    grid = grid && product == rule_count;
    // Measured: when consecutive rules share their prefix (groups of >= 2
    // rules, e.g. a table in mixed-radix order), UniformRules' group skip is
    // as cheap as the grid walk; the grid pays off when the groups are
    // mostly single rules (the OAFLC's order).
    grid = grid && 2 * block.uniform_group_count > rule_count;
    std::vector<int> tuple_rule(grid ? static_cast<std::size_t>(rule_count) : 0, -1);
    for (int r = 0; grid && r < rule_count; ++r) {
      int tuple = 0;
      for (int d = 0; d < length; ++d) {
        const std::vector<int>& list = lists[static_cast<std::size_t>(d)];
        const int j = static_cast<int>(std::find(list.begin(), list.end(), slots[r * length + d]) - list.begin());
        tuple = tuple * static_cast<int>(list.size()) + j;
      }
      grid = tuple_rule[static_cast<std::size_t>(tuple)] == -1;  // each tuple once
      tuple_rule[static_cast<std::size_t>(tuple)] = r;
    }
    if (grid) {
      block.grid = true;
      block.grid_in_order = true;
      for (int t = 0; t < rule_count; ++t) block.grid_in_order = block.grid_in_order && tuple_rule[static_cast<std::size_t>(t)] == t;
      block.grid_rule_begin = static_cast<int>(ce.grid_rules_.size());
      ce.grid_rules_.insert(ce.grid_rules_.end(), tuple_rule.begin(), tuple_rule.end());
      for (int d = 0; d < length; ++d) {
        block.grid_size[d] = static_cast<int>(lists[static_cast<std::size_t>(d)].size());
        block.grid_slot_begin[d] = static_cast<int>(ce.grid_slots_.size());
        ce.grid_slots_.insert(ce.grid_slots_.end(), lists[static_cast<std::size_t>(d)].begin(),
                              lists[static_cast<std::size_t>(d)].end());
      }
    }
  }

  for (CompiledEngine::Block& block : ce.blocks_) {
    if (block.uniform) block.run_uniform = Impl::PickUniform(block);
  }
  Impl::BuildIntervalGrid(ce);

  // Input terms. Triangle, Trapezoid, Ramp: the exact thresholds of the
  // tolerant comparisons (PiecewiseTerm); exact Triangles and non-degenerate
  // exact Ramps go to their own flat lists, every other term to a kind group.
  auto piece_of = [&ce](int t) {
    CompiledEngine::PiecewiseTerm q;
    const std::size_t g = static_cast<std::size_t>(t);
    const TermKind kind = ce.term_kind_[g];
    if (kind != TermKind::kTriangle && kind != TermKind::kTrapezoid && kind != TermKind::kRamp) return q;
    const int n = ExpectedParameterCount(kind);
    const double* p = ce.params_.data() + ce.term_param_begin_[g];
    q.exact = ce.term_param_count_[g] >= n;
    for (int k = 0; q.exact && k < n; ++k) {
      q.lo[k] = NotLessThreshold(p[k]);
      q.hi[k] = NotGreaterThreshold(p[k]);
      q.exact = !std::isnan(q.lo[k]) && !std::isnan(q.hi[k]);
    }
    if (kind == TermKind::kRamp && q.exact) {
      q.ramp_mode = fuzzy_compare::IsEq(p[0], p[1]) ? 0 : fuzzy_compare::IsLt(p[0], p[1]) ? 1 : 2;
    }
    return q;
  };
  std::vector<bool> flat(ce.term_kind_.size(), false);
  for (std::size_t i = 0; i < ce.inputs_.size(); ++i) {
    for (int t = ce.inputs_[i].term_begin; t < ce.inputs_[i].term_end; ++t) {
      const std::size_t g = static_cast<std::size_t>(t);
      const CompiledEngine::PiecewiseTerm q = piece_of(t);
      if (!q.exact) continue;
      const double* p = ce.params_.data() + ce.term_param_begin_[g];
      if (ce.term_kind_[g] == TermKind::kTriangle) {
        CompiledEngine::TriangleTerm r;
        r.input = static_cast<int>(i);
        r.term = t;
        r.a = p[0];
        r.b = p[1];
        r.c = p[2];
        r.height = ce.term_height_[g];
        r.lo_a = q.lo[0];
        r.lo_b = q.lo[1];
        r.hi_b = q.hi[1];
        r.hi_c = q.hi[2];
        ce.triangle_terms_.push_back(r);
        flat[g] = true;
      } else if (ce.term_kind_[g] == TermKind::kRamp && q.ramp_mode != 0) {
        CompiledEngine::RampTerm r;
        r.input = static_cast<int>(i);
        r.term = t;
        r.start = p[0];
        r.end = p[1];
        r.height = ce.term_height_[g];
        const bool rising = q.ramp_mode == 1;
        r.zero_edge = rising ? q.hi[0] : q.lo[0];
        r.one_edge = rising ? q.lo[1] : q.hi[1];
        (rising ? ce.rising_ramps_ : ce.falling_ramps_).push_back(r);
        flat[g] = true;
      }
    }
  }
  for (int kind = 0; kind <= static_cast<int>(TermKind::kLinear); ++kind) {
    CompiledEngine::KindGroup group;
    group.kind = static_cast<TermKind>(kind);
    group.begin = static_cast<int>(ce.grouped_terms_.size());
    for (std::size_t i = 0; i < ce.inputs_.size(); ++i) {
      for (int t = ce.inputs_[i].term_begin; t < ce.inputs_[i].term_end; ++t) {
        const std::size_t g = static_cast<std::size_t>(t);
        if (ce.term_kind_[g] != group.kind || flat[g]) continue;
        CompiledEngine::GroupedTerm record;
        record.term = t;
        record.input = static_cast<int>(i);
        record.param_begin = ce.term_param_begin_[g];
        record.param_count = ce.term_param_count_[g];
        record.height = ce.term_height_[g];
        ce.grouped_terms_.push_back(record);
        ce.piecewise_terms_.push_back(piece_of(t));
      }
    }
    group.end = static_cast<int>(ce.grouped_terms_.size());
    if (group.end > group.begin) ce.kind_groups_.push_back(group);
  }
  return ce;
}

// ---------------------------------------------------------------------------
// Lookups and scratch

int CompiledEngine::FindInput(const std::string& name) const {
  for (std::size_t i = 0; i < input_names_.size(); ++i) {
    if (input_names_[i] == name) return static_cast<int>(i);
  }
  return -1;
}

int CompiledEngine::FindOutput(const std::string& name) const {
  for (std::size_t i = 0; i < output_names_.size(); ++i) {
    if (output_names_[i] == name) return static_cast<int>(i);
  }
  return -1;
}

Scratch CompiledEngine::MakeScratch() const {
  Scratch s;
  int activated = 0;
  for (const Output& out : outputs_) activated += out.activated_capacity;
  s.input_values_.assign(inputs_.size(), kNaN);
  // Slots live after the raw memberships of every input term.
  s.slots_.assign(term_kind_.size() + slots_.size(), kNaN);
  // Constant slots (disabled variable, `any`) never change: written once here.
  for (std::size_t k = 0; k < slots_.size(); ++k) {
    if (slots_[k].kind == Slot::Kind::kConstant) s.slots_[term_kind_.size() + k] = slots_[k].constant;
  }
  s.stack_.assign(static_cast<std::size_t>(std::max(1, max_stack_)), 0.0);
  s.rule_degrees_.assign(rules_.size() + 1, 0.0);  // + the interval grid's trash rule
  s.rule_order_.assign(rules_.size(), 0);
  s.activated_term_.assign(static_cast<std::size_t>(activated), 0);
  s.activated_degree_.assign(static_cast<std::size_t>(activated), 0.0);
  s.activated_implication_.assign(static_cast<std::size_t>(activated), kNoImplication);
  s.activated_count_.assign(outputs_.size(), 0);
  s.weighted_sum_.assign(outputs_.size(), 0.0);
  s.weighted_weights_.assign(outputs_.size(), 0.0);
  s.aggregate_.assign(static_cast<std::size_t>(std::max(1, 2 * max_resolution_)), 0.0);
  s.previous_.assign(outputs_.size(), kNaN);
  return s;
}

// ---------------------------------------------------------------------------
// Evaluate

double CompiledEngine::OutputActivationDegree(int output, int term, const Scratch& s) const {
  // fuzzylite's Aggregated::activationDegree: the activated degrees of that
  // term, combined by the aggregation S-norm (or summed without one).
  const Output& out = outputs_[static_cast<std::size_t>(output)];
  double result = 0.0;
  const int begin = out.activated_begin;
  const int count = s.activated_count_[static_cast<std::size_t>(output)];
  for (int k = begin; k < begin + count; ++k) {
    if (s.activated_term_[static_cast<std::size_t>(k)] != term) continue;
    const double degree = s.activated_degree_[static_cast<std::size_t>(k)];
    result = out.has_aggregation ? Apply(out.aggregation, result, degree) : result + degree;
  }
  return result;
}

double CompiledEngine::RunAntecedent(const CompiledRule& rule, const Block& block, Scratch& s) const {
  const double* slot_values = s.slots_.data();  // indices are value indices (see Compile)
  if (rule.chain) {
    const int* idx = chain_slots_.data() + rule.chain_begin;
    double degree = slot_values[idx[0]];
    if (rule.chain_is_or) {
      for (int k = 1; k < rule.chain_count; ++k) degree = Apply(block.disjunction, degree, slot_values[idx[k]]);
    } else {
      for (int k = 1; k < rule.chain_count; ++k) degree = Apply(block.conjunction, degree, slot_values[idx[k]]);
    }
    return degree;
  }
  double* stack = s.stack_.data();
  int top = 0;
  for (int i = rule.op_begin; i < rule.op_begin + rule.op_count; ++i) {
    const Op& op = ops_[static_cast<std::size_t>(i)];
    switch (op.kind) {
      case Op::Kind::kSlot:
        stack[top++] = slot_values[op.slot];
        break;
      case Op::Kind::kOutputProposition: {
        const Hedge* hedges = hedges_.data() + op.hedge_begin;
        double value;
        if (!outputs_[static_cast<std::size_t>(op.output)].enabled) {
          value = 0.0;
        } else if (op.hedge_count > 0 && hedges[op.hedge_count - 1] == Hedge::kAny) {
          value = ApplyHedges(hedges, op.hedge_count, kNaN);
        } else {
          value = ApplyHedges(hedges, op.hedge_count, OutputActivationDegree(op.output, op.term, s));
        }
        stack[top++] = value;
        break;
      }
      case Op::Kind::kAnd: {
        const double b = stack[--top];
        stack[top - 1] = Apply(block.conjunction, stack[top - 1], b);
        break;
      }
      case Op::Kind::kOr: {
        const double b = stack[--top];
        stack[top - 1] = Apply(block.disjunction, stack[top - 1], b);
        break;
      }
    }
  }
  return stack[0];
}

void CompiledEngine::Fire(const CompiledRule& rule, const Block& block, double rule_degree, Scratch& s) const {
  // Rule::trigger: only enabled rules of degree > 0 (with fuzzylite's 1e-6
  // tolerance). As fuzzylite's Consequent::modify, each conclusion's hedges
  // apply to the running degree, so they carry over to the next conclusions
  // of the rule ("then a is very x and b is y": b gets very(degree) too);
  // conclusions on a disabled output are skipped before their hedges.
  if (!rule.enabled || !fuzzy_compare::IsGt(rule_degree, 0.0)) return;
  double degree = rule_degree;
  for (int c = rule.conclusion_begin; c < rule.conclusion_begin + rule.conclusion_count; ++c) {
    const Conclusion& cc = conclusions_[static_cast<std::size_t>(c)];
    const Output& out = outputs_[static_cast<std::size_t>(cc.output)];
    if (!out.enabled) continue;
    if (cc.hedge_count > 0) degree = ApplyHedges(hedges_.data() + cc.hedge_begin, cc.hedge_count, degree);
    const std::size_t o = static_cast<std::size_t>(cc.output);
    if (out.fast_tsk) {
      s.weighted_sum_[o] += degree * cc.constant;
      s.weighted_weights_[o] += degree;
      ++s.activated_count_[o];
      continue;
    }
    const std::size_t k = static_cast<std::size_t>(out.activated_begin + s.activated_count_[o]++);
    s.activated_term_[k] = cc.term;
    s.activated_degree_[k] = degree;
    s.activated_implication_[k] = block.has_implication ? static_cast<std::uint8_t>(block.implication) : kNoImplication;
  }
}

void CompiledEngine::Aggregate(const Output& out, const Scratch& s, const double* input_values, int table_begin,
                               double* aggregate, int* range_lo, int* range_hi) const {
  // fuzzylite's Aggregated::membership(x) = fold over the activated terms of
  // S(mu, I(term(x), degree)), sampled on the grid. Term-major: each
  // activated term is one contiguous pass over its table row; per sample the
  // fold order is the reference's, hence the same bits.
  using namespace fuzzy_compare;
  const int resolution = out.defuzzifier.resolution;
  const std::size_t o = static_cast<std::size_t>(&out - outputs_.data());
  std::fill(aggregate, aggregate + resolution, 0.0);
  // Sample range that can be non-zero: the union of the activated terms'
  // supports when every pass below is a plain one (else everything).
  int lo = resolution, hi = 0;
  const bool left_table = table_begin == out.table_left_begin;
  for (int k = out.activated_begin; k < out.activated_begin + s.activated_count_[o]; ++k) {
    const std::size_t kk = static_cast<std::size_t>(k);
    const int term = s.activated_term_[kk];
    const double degree = s.activated_degree_[kk];
    const TNorm implication = static_cast<TNorm>(s.activated_implication_[kk]);
    const std::size_t g = static_cast<std::size_t>(out.term_begin + term);
    if (term_kind_[g] == TermKind::kLinear) {
      // Linear ignores x: one value from the inputs for every sample.
      const double m = LinearValue(params_.data() + term_param_begin_[g], term_param_count_[g], input_values,
                                   static_cast<int>(inputs_.size()));
      const double activated = Apply(implication, m, degree);
      for (int i = 0; i < resolution; ++i) aggregate[i] = Apply(out.aggregation, aggregate[i], activated);
      lo = 0;
      hi = resolution;
      continue;
    }
    const double* row = tables_.data() + table_begin + term * resolution;
    // Without NaN operands (tables checked at compile time; a fired degree is
    // never NaN; the aggregate starts at 0) fl::Op's min/max are exactly
    // `a < b ? a : b` / `a > b ? a : b`, which vectorise to minpd/maxpd.
    // Outside a term's support its row is +0, so I(+0, d) = +0 (d > 0) and
    // max(agg, +0) = agg (agg >= +0): those samples are left untouched.
    const bool plain = out.tables_nan_free && degree > 0.0;  // a hedged degree above 1 can be NaN
    const std::size_t g_term = static_cast<std::size_t>(out.term_begin + term);
    const int first = plain && left_table ? support_lo_[g_term] : 0;
    const int last = plain && left_table ? support_hi_[g_term] : resolution;
    if (plain && implication == TNorm::kMinimum && out.aggregation == SNorm::kMaximum) {
      for (int i = first; i < last; ++i) {
        const double m = row[i] < degree ? row[i] : degree;
        aggregate[i] = aggregate[i] > m ? aggregate[i] : m;
      }
      lo = std::min(lo, first);
      hi = std::max(hi, last);
    } else if (plain && implication == TNorm::kAlgebraicProduct && out.aggregation == SNorm::kMaximum) {
      for (int i = first; i < last; ++i) {
        const double m = row[i] * degree;
        aggregate[i] = aggregate[i] > m ? aggregate[i] : m;
      }
      lo = std::min(lo, first);
      hi = std::max(hi, last);
    } else if (implication == TNorm::kMinimum && out.aggregation == SNorm::kMaximum) {
      for (int i = 0; i < resolution; ++i) aggregate[i] = Max(aggregate[i], Min(row[i], degree));
    } else if (implication == TNorm::kAlgebraicProduct && out.aggregation == SNorm::kMaximum) {
      for (int i = 0; i < resolution; ++i) aggregate[i] = Max(aggregate[i], row[i] * degree);
    } else {
      for (int i = 0; i < resolution; ++i) {
        aggregate[i] = Apply(out.aggregation, aggregate[i], Apply(implication, row[i], degree));
      }
    }
    if (!(plain && (implication == TNorm::kMinimum || implication == TNorm::kAlgebraicProduct) &&
          out.aggregation == SNorm::kMaximum)) {
      lo = 0;
      hi = resolution;
    }
  }
  *range_lo = std::min(lo, hi);
  *range_hi = hi;
}

bool CompiledEngine::Defuzzify(int output, const Scratch& s, const double* input_values, double* aggregate,
                               double* value) const {
  const Output& out = outputs_[static_cast<std::size_t>(output)];
  const std::size_t o = static_cast<std::size_t>(output);
  const int count = s.activated_count_[o];
  if (count == 0) return false;
  const DefuzzifierKind kind = out.defuzzifier.kind;

  if (IsWeighted(kind)) {
    if (out.fast_tsk) {
      *value = kind == DefuzzifierKind::kWeightedAverage ? s.weighted_sum_[o] / s.weighted_weights_[o]
                                                         : s.weighted_sum_[o];
      return true;
    }
    WeightedType type = out.defuzzifier.type;
    const int first = s.activated_term_[static_cast<std::size_t>(out.activated_begin)];
    if (type == WeightedType::kAutomatic) {
      type = IsTakagiSugenoTerm(term_kind_[static_cast<std::size_t>(out.term_begin + first)]) ? WeightedType::kTakagiSugeno
                                                                                             : WeightedType::kTsukamoto;
    }
    double sum = 0.0, weights = 0.0;
    for (int k = out.activated_begin; k < out.activated_begin + count; ++k) {
      const std::size_t kk = static_cast<std::size_t>(k);
      const double w = s.activated_degree_[kk];
      const std::size_t g = static_cast<std::size_t>(out.term_begin + s.activated_term_[kk]);
      const TermKind tk = term_kind_[g];
      const double* p = params_.data() + term_param_begin_[g];
      const int n = term_param_count_[g];
      double z;
      if (tk == TermKind::kLinear) {
        z = LinearValue(p, n, input_values, static_cast<int>(inputs_.size()));
      } else if (type == WeightedType::kTakagiSugeno) {
        z = Membership(tk, p, n, term_height_[g], w);  // also fuzzylite's "inverse Tsukamoto"
      } else {
        z = TsukamotoValue(tk, p, n, term_height_[g], w, out.minimum, out.maximum);
      }
      sum += w * z;
      weights += w;
    }
    *value = kind == DefuzzifierKind::kWeightedAverage ? sum / weights : sum;
    return true;
  }

  if (!IsIntegral(kind) || !out.has_aggregation || out.defuzzifier.resolution <= 0) return false;
  for (int k = out.activated_begin; k < out.activated_begin + count; ++k) {
    // fuzzylite throws without an implication, then uses the no-rule value.
    if (s.activated_implication_[static_cast<std::size_t>(k)] == kNoImplication) return false;
  }
  if (!IsFinite(out.minimum + out.maximum)) {
    *value = kNaN;
    return true;
  }
  const int resolution = out.defuzzifier.resolution;
  double* left = aggregate;
  double* right = aggregate + resolution;
  int lo = 0, hi = resolution, unused_lo = 0, unused_hi = 0;
  if (out.table_left_begin >= 0) Aggregate(out, s, input_values, out.table_left_begin, left, &lo, &hi);
  if (out.table_right_begin >= 0) Aggregate(out, s, input_values, out.table_right_begin, right, &unused_lo, &unused_hi);
  // DefuzzifyIntegral asks for mu at its sample points in its own order; the
  // left points come in order i = 0, 1, ... and the right ones j = 0, 1, ...
  // (Bisector interleaves them), so two cursors answer from the grids. A
  // point is recognised as the next left one by recomputing it with the
  // same expression (bit-identical); the two only coincide at the last
  // Bisector sample, where both grids hold the same value.
  const double minimum = out.minimum;
  const double dx = (out.maximum - out.minimum) / resolution;
  int next_left = 0, next_right = 0;
  if (kind == DefuzzifierKind::kBisector) {
    auto mu = [&](double x) {
      if (next_left < resolution && x == minimum + (next_left + 0.5) * dx) return left[next_left++];
      return right[next_right++];
    };
    *value = DefuzzifyIntegral(kind, resolution, out.minimum, out.maximum, mu);
  } else if (kind == DefuzzifierKind::kLargestOfMaximum) {
    *value = DefuzzifyIntegral(kind, resolution, out.minimum, out.maximum, [&](double) { return right[next_right++]; });
  } else if (kind == DefuzzifierKind::kCentroid) {
    // DefuzzifyIntegral's Centroid over the samples that can be non-zero:
    // a +0 sample adds +-0 to sums that start at +0 and so never are -0,
    // which leaves their bits unchanged; the result is the reference's.
    double area = 0.0, x_centroid = 0.0;
    for (int i = lo; i < hi; ++i) {
      const double x = minimum + (i + 0.5) * dx;
      x_centroid += left[i] * x;
      area += left[i];
    }
    *value = x_centroid / area;
  } else {  // MeanOfMaximum, SmallestOfMaximum: left points, in order
    *value = DefuzzifyIntegral(kind, resolution, out.minimum, out.maximum, [&](double) { return left[next_left++]; });
  }
  return true;
}

namespace {

// Selecting without a jump: whether a rule fires is data-dependent and
// mispredicts often with real inputs.
namespace branchless {

inline std::uint64_t Bits(double x) {
  std::uint64_t u;
  std::memcpy(&u, &x, sizeof u);
  return u;
}
inline double FromBits(std::uint64_t u) {
  double x;
  std::memcpy(&x, &u, sizeof x);
  return x;
}
inline std::uint64_t Mask(bool b) { return -static_cast<std::uint64_t>(b); }
// b ? yes : no, without a branch.
[[maybe_unused]] inline double Select(bool b, double yes, double no) {  // the path without SSE2
  const std::uint64_t m = Mask(b);
  return FromBits((Bits(yes) & m) | (Bits(no) & ~m));
}
}  // namespace branchless

// Membership of every term of one kind group, with the kind a template
// argument so Membership's switch folds to that one case.
template <TermKind K, typename Record>
inline void MembershipsOfKind(const Record* terms, int n, const double* params, const double* values, double* mu) {
  for (int i = 0; i < n; ++i) {
    const Record& t = terms[i];
    mu[t.term] = Membership(K, params + t.param_begin, t.param_count, t.height, values[t.input]);
  }
}

// Triangle, Trapezoid, Ramp with the thresholds of PiecewiseTerm: the
// branches of Membership (membership.hpp) one for one, each tolerant
// comparison replaced by its exact equivalent (see TolerantThresholds), so
// the same branch is taken and the same expression on the same operands is
// returned: the same bits.
template <typename Piece>
inline double TriangleMembership(const double* p, double h, double x, const Piece& q) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (x != x) return std::numeric_limits<double>::quiet_NaN();
  const double a = p[0], b = p[1], c = p[2];
  if (x < q.lo[0] || x > q.hi[2]) return h * 0.0;      // IsLt(x, a) || IsGt(x, c)
  if (q.lo[1] <= x && x <= q.hi[1]) return h * 1.0;    // IsEq(x, b)
  if (x < q.lo[1]) {                                   // IsLt(x, b)
    if (a == -kInf) return h * 1.0;
    return h * (x - a) / (b - a);
  }
  if (c == kInf) return h * 1.0;
  return h * (c - x) / (c - b);
}

template <typename Piece>
inline double TrapezoidMembership(const double* p, double h, double x, const Piece& q) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (x != x) return std::numeric_limits<double>::quiet_NaN();
  const double a = p[0], b = p[1], c = p[2], d = p[3];
  if (x < q.lo[0] || x > q.hi[3]) return h * 0.0;      // IsLt(x, a) || IsGt(x, d)
  if (x < q.lo[1]) {                                   // IsLt(x, b)
    if (a == -kInf) return h * 1.0;
    return h * fuzzy_compare::Min(1.0, (x - a) / (b - a));
  }
  if (x <= q.hi[2]) return h * 1.0;                    // IsLE(x, c)
  if (x < q.lo[3]) {                                   // IsLt(x, d)
    if (d == kInf) return h * 1.0;
    return h * (d - x) / (d - c);
  }
  if (d == kInf) return h * 1.0;
  return h * 0.0;
}

template <typename Piece>
inline double RampMembership(const double* p, double h, double x, const Piece& q) {
  if (x != x) return std::numeric_limits<double>::quiet_NaN();
  const double start = p[0], end = p[1];
  if (q.ramp_mode == 0) return h * 0.0;                // IsEq(start, end)
  if (q.ramp_mode == 1) {                              // IsLt(start, end)
    if (x <= q.hi[0]) return h * 0.0;                  // IsLE(x, start)
    if (x >= q.lo[1]) return h * 1.0;                  // IsGE(x, end)
    return h * (x - start) / (end - start);
  }
  if (x >= q.lo[0]) return h * 0.0;                    // IsGE(x, start)
  if (x <= q.hi[1]) return h * 1.0;                    // IsLE(x, end)
  return h * (start - x) / (start - end);
}

template <TermKind K, typename Record, typename Piece>
inline void PiecewiseMemberships(const Record* terms, const Piece* pieces, int n, const double* params,
                                 const double* values, double* mu) {
  for (int i = 0; i < n; ++i) {
    const Record& t = terms[i];
    const Piece& q = pieces[i];
    const double* p = params + t.param_begin;
    const double x = values[t.input];
    double m;
    if (!q.exact) m = Membership(K, p, t.param_count, t.height, x);
    else if (K == TermKind::kTriangle) m = TriangleMembership(p, t.height, x, q);
    else if (K == TermKind::kTrapezoid) m = TrapezoidMembership(p, t.height, x, q);
    else m = RampMembership(p, t.height, x, q);
    mu[t.term] = m;
  }
}

// Adds the n fired rules (degrees and rule indices, in rule order) to the
// weighted-average sums of K outputs, in that order (the order fixes the bits).
template <int K>
inline void AccumulateFired(const double* degree_buffer, const int* rule_buffer, int n, const double* constants,
                            double* sum, double* wts) {
  double s[K], w[K];
  for (int k = 0; k < K; ++k) {
    s[k] = sum[k];
    w[k] = wts[k];
  }
  for (int i = 0; i < n; ++i) {
    const double d = degree_buffer[i];
    const double* c = constants + rule_buffer[i] * K;
    for (int k = 0; k < K; ++k) {
      s[k] += d * c[k];
      w[k] += d;
    }
  }
  for (int k = 0; k < K; ++k) {
    sum[k] = s[k];
    wts[k] = w[k];
  }
}

// One uniform fast block: L propositions per rule, K conclusions per rule,
// conjunction Minimum or AlgebraicProduct. Two passes, so that the
// sequential sums (whose order the reference fixes) only run over the rules
// that fire: pass 1 computes every degree without a branch and appends
// (degree, rule) to a buffer, advancing only when the rule fires; pass 2
// accumulates sum += w z, weights += w in rule order. A rule that does not
// fire is not added at all, as in the reference, so the bits agree.
template <int L, int K, bool kProduct, bool kUnitWeights, typename Group>
inline void UniformRules(const Group* groups, int group_count, const int* slots, const double* constants,
                         const double* weights, const double* v, double* degree_buffer, int* rule_buffer, double* sum,
                         double* wts, int* fired) {
  auto op = [](double a, double b) { return kProduct ? a * b : fuzzy_compare::Min(a, b); };
  int n = 0;
  for (int g = 0; g < group_count; ++g) {
    const int begin = groups[g].begin, end = begin + groups[g].count;
    // The fold's prefix: the first L - 1 propositions, shared by the group.
    const int* prefix = slots + begin * L;
    double head = v[prefix[0]];
    for (int k = 1; k < L - 1; ++k) head = op(head, v[prefix[k]]);
    // A zero (product: or NaN) prefix makes every degree of the group <= 0 or
    // NaN, so none fires: skipping the group is exact. With partitions of
    // unity most prefixes are zero (only the neighbouring sets overlap).
    if (L > 1 && (kProduct ? !(head != 0.0) : head == 0.0)) continue;
    for (int r = begin; r < end; ++r) {
      double degree = L == 1 ? v[slots[r]] : op(head, v[slots[r * L + L - 1]]);
      if (!kUnitWeights) degree = weights[r] * degree;  // 1 * d == d exactly
      degree_buffer[n] = degree;
      rule_buffer[n] = r;
      // IsGt(degree, 0) with the 1e-6 tolerance is exactly degree >= 1e-6 (false for NaN).
      n += degree >= kFuzzyliteEpsilon;
    }
  }
  AccumulateFired<K>(degree_buffer, rule_buffer, n, constants, sum, wts);
  *fired = n;
}

// One grid fast block (see Block::grid): the same rules, degrees and sums
// as UniformRules, but only the rules whose every proposition is non-zero
// are visited. Skipping a rule with a zero (+0 or -0) proposition is exact:
// with AlgebraicProduct its fold is +-0 or NaN, with Minimum it is <= 0
// (fl::Op::min skips NaN), and weight (>= 0, checked by Compile) times that
// is never >= 1e-6, so the reference does not fire it either. Pass 1 visits
// the tuples (each position's non-zero entries in list order) and keeps the
// firing (degree, rule); when tuple order is not rule order, those are
// sorted by rule (distinct keys: a unique order); pass 2 sums them in rule
// order, as the reference.
struct GridWork {
  double value[4][kMaxGridSize];  // per position: the non-zero proposition values, in list order
  int tuple_offset[4][kMaxGridSize];  // their j_d * stride_d
  int count[4];
};

// Returns the new fill of the buffers (a value, not a pointer: int stores
// through a pointer could alias g's counts and offsets and force reloads).
template <int D, int L, bool kProduct, bool kUnitWeights>
inline int GridLevel(const GridWork& g, double head, int tuple, const int* tuple_rule, const double* weights,
                     double* degree_buffer, int* rule_buffer, int n) {
  const int count = g.count[D];
  const double* values = g.value[D];
  const int* offsets = g.tuple_offset[D];
  for (int m = 0; m < count; ++m) {
    const double value = values[m];
    const double fold = D == 0 ? value : (kProduct ? head * value : fuzzy_compare::Min(head, value));
    const int t = tuple + offsets[m];
    if constexpr (D + 1 < L) {
      n = GridLevel<D + 1, L, kProduct, kUnitWeights>(g, fold, t, tuple_rule, weights, degree_buffer, rule_buffer, n);
    } else {
      const int r = tuple_rule[t];
      const double degree = kUnitWeights ? fold : weights[r] * fold;  // 1 * d == d exactly
      degree_buffer[n] = degree;
      rule_buffer[n] = r;
      // IsGt(degree, 0) with the 1e-6 tolerance is exactly degree >= 1e-6 (false for NaN).
      n += degree >= kFuzzyliteEpsilon;
    }
  }
  return n;
}

template <int L, int K, bool kProduct, bool kUnitWeights>
inline void GridRules(const int* size, const int* const* lists, const int* tuple_rule, bool in_order,
                      const double* constants, const double* weights, const double* v, double* degree_buffer,
                      int* rule_buffer, double* sum, double* wts, int* fired) {
  GridWork g;
  int stride = 1;
  for (int d = L - 1; d >= 0; --d) {
    const int list_size = size[d];
    const int* list = lists[d];
    double* values = g.value[d];
    int* offsets = g.tuple_offset[d];
    int count = 0;
    for (int j = 0; j < list_size; ++j) {
      const double value = v[list[j]];
      values[count] = value;
      offsets[count] = j * stride;
      count += value != 0.0;  // NaN is kept: Minimum skips it, so the rule may still fire
    }
    g.count[d] = count;
    stride *= list_size;
  }
  const int n = GridLevel<0, L, kProduct, kUnitWeights>(g, 0.0, 0, tuple_rule, weights, degree_buffer, rule_buffer, 0);
  if (!in_order) {
    // Insertion sort by rule: n is small (the tuples with no zero proposition).
    for (int i = 1; i < n; ++i) {
      const int r = rule_buffer[i];
      const double d = degree_buffer[i];
      int j = i - 1;
      for (; j >= 0 && rule_buffer[j] > r; --j) {
        rule_buffer[j + 1] = rule_buffer[j];
        degree_buffer[j + 1] = degree_buffer[j];
      }
      rule_buffer[j + 1] = r;
      degree_buffer[j + 1] = d;
    }
  }
  AccumulateFired<K>(degree_buffer, rule_buffer, n, constants, sum, wts);
  *fired = n;
}

// The interval grid's K running sums sum_k += w z_k, as packed pairs where
// SSE2 is available (each lane is the scalar IEEE operation, so the bits
// are the same; the constant rows are padded to an even stride with 0).
template <int K>
struct TskSums {
  static constexpr int kStride = (K + 1) / 2 * 2;  // constants per row
#if defined(__SSE2__)
  __m128d pair[kStride / 2];
  TskSums() {
    for (__m128d& p : pair) p = _mm_setzero_pd();
  }
  void Add(double w, const double* c) {
    const __m128d wv = _mm_set1_pd(w);
    for (int q = 0; q < kStride / 2; ++q) pair[q] = _mm_add_pd(pair[q], _mm_mul_pd(wv, _mm_loadu_pd(c + 2 * q)));
  }
  // w = d when the rule fires (IsGt(d, 0) == d >= 1e-6), else +0; adds
  // w z_k and returns w. The mask is computed on the broadcast pair, so no
  // scalar-to-pair shuffles.
  double AddIfFires(double d, const double* c) {
    const __m128d dv = _mm_set1_pd(d);
    const __m128d wv = _mm_and_pd(_mm_cmpge_pd(dv, _mm_set1_pd(kFuzzyliteEpsilon)), dv);
    for (int q = 0; q < kStride / 2; ++q) pair[q] = _mm_add_pd(pair[q], _mm_mul_pd(wv, _mm_loadu_pd(c + 2 * q)));
    return _mm_cvtsd_f64(wv);
  }
  // sums[k] and sums[k] / wts (one packed division per pair).
  void Store(double wts, double* sums, double* quotients) const {
    const __m128d wv = _mm_set1_pd(wts);
    for (int q = 0; q < kStride / 2; ++q) {
      _mm_storeu_pd(sums + 2 * q, pair[q]);
      _mm_storeu_pd(quotients + 2 * q, _mm_div_pd(pair[q], wv));
    }
  }
#else
  double sum[kStride] = {};
  void Add(double w, const double* c) {
    for (int k = 0; k < kStride; ++k) sum[k] += w * c[k];
  }
  double AddIfFires(double d, const double* c) {
    const double w = branchless::Select(d >= kFuzzyliteEpsilon, d, 0.0);
    Add(w, c);
    return w;
  }
  void Store(double wts, double* sums, double* quotients) const {
    for (int k = 0; k < kStride; ++k) {
      sums[k] = sum[k];
      quotients[k] = sum[k] / wts;
    }
  }
#endif
};

// Step 2 and (in order) 3 of RunIntervalGrid: position D's W entries,
// each extending the fold `head` and tuple index of positions < D.
template <int D, int L, int W, int K, bool kProduct, bool kInOrder, typename Tables>
inline void IntervalTuples(const double (&value)[L][IntervalRowWidth(W)], const int (&offset)[L][W], double head,
                           int tuple, const Tables& tables, TskSums<K>& sums, double& wts, double* degree,
                           std::uint64_t& fired) {
  for (int m = 0; m < W; ++m) {
    const double v = value[D][m];
    const double fold = D == 0 ? v : (kProduct ? head * v : (head < v ? head : v));
    const int t = tuple + offset[D][m];
    if constexpr (D + 1 < L) {
      IntervalTuples<D + 1, L, W, K, kProduct, kInOrder>(value, offset, fold, t, tables, sums, wts, degree, fired);
    } else {
      // A weight of 1: 1 * d == d exactly. A tuple with padding (weight 0,
      // constants 0) has a fold of +-0 (product) or <= 0 (minimum): it never fires.
      const double dr = tables.unit_weights ? fold : tables.tuple_weights[t] * fold;
      if (kInOrder) {
        wts += sums.AddIfFires(dr, tables.tuple_constants + t * TskSums<K>::kStride);
      } else {
        const int r = tables.tuple_rule[t];  // < 64 (Compile keeps larger out-of-order grids general)
        degree[r] = dr;
        fired |= static_cast<std::uint64_t>(dr >= kFuzzyliteEpsilon) << r;
      }
    }
  }
}

}  // namespace

void CompiledEngine::ComputeMemberships(const double* values, double* mu) const {
  // The flat lists: the branches of Membership with the thresholds of
  // PiecewiseTerm (see TriangleMembership, RampMembership).
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (const TriangleTerm& t : triangle_terms_) {
    const double x = values[t.input], h = t.height;
    double m;
    if (x != x) m = kNaN;
    else if (x < t.lo_a || x > t.hi_c) m = h * 0.0;              // IsLt(x, a) || IsGt(x, c)
    else if (t.lo_b <= x && x <= t.hi_b) m = h * 1.0;            // IsEq(x, b)
    else if (x < t.lo_b) m = t.a == -kInf ? h * 1.0 : h * (x - t.a) / (t.b - t.a);  // IsLt(x, b)
    else m = t.c == kInf ? h * 1.0 : h * (t.c - x) / (t.c - t.b);
    mu[t.term] = m;
  }
  for (const RampTerm& t : rising_ramps_) {
    const double x = values[t.input], h = t.height;
    double m;
    if (x != x) m = kNaN;
    else if (x <= t.zero_edge) m = h * 0.0;                      // IsLE(x, start)
    else if (x >= t.one_edge) m = h * 1.0;                       // IsGE(x, end)
    else m = h * (x - t.start) / (t.end - t.start);
    mu[t.term] = m;
  }
  for (const RampTerm& t : falling_ramps_) {
    const double x = values[t.input], h = t.height;
    double m;
    if (x != x) m = kNaN;
    else if (x >= t.zero_edge) m = h * 0.0;                      // IsGE(x, start)
    else if (x <= t.one_edge) m = h * 1.0;                       // IsLE(x, end)
    else m = h * (t.start - x) / (t.start - t.end);
    mu[t.term] = m;
  }
  for (const KindGroup& g : kind_groups_) {
    const GroupedTerm* terms = grouped_terms_.data() + g.begin;
    const PiecewiseTerm* pieces = piecewise_terms_.data() + g.begin;
    const int n = g.end - g.begin;
#define FLCTUNE_KIND_CASE(K)                                                            \
  case TermKind::K:                                                                     \
    MembershipsOfKind<TermKind::K>(terms, n, params_.data(), values, mu);               \
    break;
    switch (g.kind) {
      case TermKind::kTriangle:
        PiecewiseMemberships<TermKind::kTriangle>(terms, pieces, n, params_.data(), values, mu);
        break;
      case TermKind::kTrapezoid:
        PiecewiseMemberships<TermKind::kTrapezoid>(terms, pieces, n, params_.data(), values, mu);
        break;
      case TermKind::kRamp:
        PiecewiseMemberships<TermKind::kRamp>(terms, pieces, n, params_.data(), values, mu);
        break;
      FLCTUNE_KIND_CASE(kRectangle)
      FLCTUNE_KIND_CASE(kGaussian)
      FLCTUNE_KIND_CASE(kGaussianProduct)
      FLCTUNE_KIND_CASE(kBell)
      FLCTUNE_KIND_CASE(kSigmoid)
      FLCTUNE_KIND_CASE(kSigmoidDifference)
      FLCTUNE_KIND_CASE(kSigmoidProduct)
      FLCTUNE_KIND_CASE(kSShape)
      FLCTUNE_KIND_CASE(kZShape)
      FLCTUNE_KIND_CASE(kPiShape)
      FLCTUNE_KIND_CASE(kCosine)
      FLCTUNE_KIND_CASE(kSpike)
      FLCTUNE_KIND_CASE(kConcave)
      FLCTUNE_KIND_CASE(kBinary)
      FLCTUNE_KIND_CASE(kDiscrete)
      FLCTUNE_KIND_CASE(kConstant)
      FLCTUNE_KIND_CASE(kLinear)
    }
#undef FLCTUNE_KIND_CASE
  }
}

template <int L, int K, bool kProduct, bool kUnitWeights, bool kGrid>
void CompiledEngine::RunUniform(const CompiledEngine& ce, const Block& block, Scratch& s) {
  const double* constants = ce.uniform_constants_.data() + block.uniform_constant_begin;
  const double* weights = ce.uniform_weights_.data() + block.uniform_weight_begin;
  const double* v = s.slots_.data();
  double sum[K], wts[K];
  for (int k = 0; k < K; ++k) {
    sum[k] = s.weighted_sum_[static_cast<std::size_t>(block.uniform_outputs[k])];
    wts[k] = s.weighted_weights_[static_cast<std::size_t>(block.uniform_outputs[k])];
  }
  int fired = 0;
  double* degree_buffer = s.rule_degrees_.data();
  int* rule_buffer = s.rule_order_.data();
  if (kGrid) {
    const int* lists[4];
    for (int d = 0; d < L; ++d) lists[d] = ce.grid_slots_.data() + block.grid_slot_begin[d];
    GridRules<L, K, kProduct, kUnitWeights>(block.grid_size, lists, ce.grid_rules_.data() + block.grid_rule_begin,
                                            block.grid_in_order, constants, weights, v, degree_buffer, rule_buffer,
                                            sum, wts, &fired);
  } else {
    UniformRules<L, K, kProduct, kUnitWeights>(ce.uniform_groups_.data() + block.uniform_group_begin,
                                               block.uniform_group_count,
                                               ce.uniform_slots_.data() + block.uniform_slot_begin, constants, weights,
                                               v, degree_buffer, rule_buffer, sum, wts, &fired);
  }
  for (int k = 0; k < K; ++k) {
    const std::size_t o = static_cast<std::size_t>(block.uniform_outputs[k]);
    s.weighted_sum_[o] = sum[k];
    s.weighted_weights_[o] = wts[k];
    s.activated_count_[o] += fired;
  }
}

// The whole evaluation of an interval-grid engine (see IntervalGrid): the
// reference's steps with everything that cannot change the result left
// out. 1. per position, the input (lock-range), its interval (bucket
// lookup) and the values of that interval's W entries (non-zero terms,
// then zero padding); 2. the W^L tuples of those entries, position 0
// slowest (unrolled), each folded in proposition order (the reference's
// left-deep fold, the same operands in the same order; fl::Op::min written
// out, no NaN can occur) into degree = weight * fold, which fires when
// IsGt(degree, 0), i.e. degree >= 1e-6; 3. the sums sum += w z, weights += w
// over the fired rules in rule order, as the reference: in_order (tuple
// order is rule order, and entries are in list order): straight through
// the tuples, a rule that does not fire adding w = +-0 (w z = +-0, and
// adding +-0 to a sum that is not -0, as these never are, changes no bit);
// otherwise: the fired rules as a bit set, visited in ascending order;
// 4. the outputs as the general step 4. A tuple with a zero proposition
// (a term left out, or padding) cannot fire (see GridWork), so leaving it
// out is exact. A non-finite input or an interval with more entries than
// W hands the row, with nothing written yet, to EvaluateGeneral.
template <int L, int K, int W, bool kProduct, bool kInOrder>
void CompiledEngine::RunIntervalGrid(const CompiledEngine& ce, const double* inputs, Scratch& s, double* outputs) {
  const IntervalGrid& g = ce.interval_grid_;
  double x[L];
  double finite = 0.0;
  for (int d = 0; d < L; ++d) {
    const IntervalPosition& pos = g.position[d];
    x[d] = inputs[pos.input];
    if (g.lock_inputs && pos.lock_range) x[d] = Bound(x[d], pos.minimum, pos.maximum);
    finite += x[d] - x[d];  // 0 for finite inputs; NaN if any is NaN or infinite
  }
  if (!(finite == 0.0)) return ce.EvaluateGeneral(inputs, s, outputs);  // NaN or infinite input
  constexpr int kRow = IntervalRowWidth(W);
  double value[L][kRow];
  int offset[L][W];
  for (int d = 0; d < L; ++d) {
    const IntervalPosition& pos = g.position[d];
    const IntervalBucket& bucket = ce.interval_buckets_[static_cast<std::size_t>(pos.bucket_begin + BucketOf(pos, x[d]))];
    const int code = bucket.begin[static_cast<int>(x[d] >= bucket.cut[0]) + static_cast<int>(x[d] >= bucket.cut[1])];
    if (code < 0) return ce.EvaluateGeneral(inputs, s, outputs);  // a narrow interval with more entries
    // code = (row * 4 kRow) | clip: the row's first double, a multiple of 8;
    // row: value[kRow], h[kRow], p[kRow], den[kRow] (see IntervalValue).
    const double* r = ce.interval_rows_.data() + (code & ~1);
    if (code & 1) {  // a Trapezoid's rising edge among them (rare): entry by entry
      const std::uint8_t* clip = ce.interval_row_clips_.data() + (code >> 2);
      for (int m = 0; m < kRow; ++m) {
        if (clip[m]) {
          const double t = (x[d] - r[2 * kRow + m]) / r[3 * kRow + m];
          value[d][m] = r[m] + r[kRow + m] * (1.0 < t ? 1.0 : t);
        } else {
          value[d][m] = r[m] + (r[kRow + m] * (x[d] - r[2 * kRow + m])) / r[3 * kRow + m];
        }
      }
    } else {
#if defined(__SSE2__)
      // value + (h (x - p)) / den, two entries per instruction (each lane
      // the scalar IEEE operation: the same bits as IntervalValue).
      const __m128d xv = _mm_set1_pd(x[d]);
      for (int q = 0; q < kRow / 2; ++q) {
        const __m128d v = _mm_add_pd(
            _mm_loadu_pd(r + 2 * q),
            _mm_div_pd(_mm_mul_pd(_mm_loadu_pd(r + kRow + 2 * q), _mm_sub_pd(xv, _mm_loadu_pd(r + 2 * kRow + 2 * q))),
                       _mm_loadu_pd(r + 3 * kRow + 2 * q)));
        _mm_storeu_pd(&value[d][2 * q], v);
      }
#else
      for (int m = 0; m < kRow; ++m) value[d][m] = r[m] + (r[kRow + m] * (x[d] - r[2 * kRow + m])) / r[3 * kRow + m];
#endif
    }
    const int* offsets = ce.interval_row_offsets_.data() + (code >> 2);  // row * kRow
    for (int m = 0; m < W; ++m) offset[d][m] = offsets[m];
  }
  TskSums<K> sums;
  double wts = 0.0;
  std::uint64_t fired = 0;  // out of order: bit r = rule r fired (bit R, the trash rule, never: weight 0)
  const IntervalTables tables{ce.interval_tuple_rule_.data(), ce.interval_tuple_weights_.data(),
                              ce.interval_tuple_constants_.data(), g.unit_weights};
  double* degree = s.rule_degrees_.data();
  IntervalTuples<0, L, W, K, kProduct, kInOrder>(value, offset, 0.0, 0, tables, sums, wts, degree, fired);
  // Whether any rule fired: in order, a fired rule adds its w >= 1e-6 to wts
  // and the others +0, so wts > 0 exactly when one did.
  bool any = wts > 0.0;
  if (!kInOrder) {
    const double* constants = ce.interval_constants_.data();
    any = fired != 0;
    for (std::uint64_t bits = fired; bits != 0; bits &= bits - 1) {  // ascending rule order
      const int r = __builtin_ctzll(bits);
      const double dr = degree[r];
      sums.Add(dr, constants + r * TskSums<K>::kStride);
      wts += dr;
    }
  }
  double sum[TskSums<K>::kStride], quotient[TskSums<K>::kStride];  // quotient: for WeightedAverage
  sums.Store(wts, sum, quotient);
  if (g.plain_outputs && any) {
    // The common case in one go: every output a WeightedAverage without
    // lock-range or lock-previous, and a rule fired.
    if (g.identity_outputs) {
      for (int k = 0; k < K; ++k) outputs[k] = quotient[k];
    } else {
      for (int k = 0; k < K; ++k) outputs[g.outputs[k].output] = quotient[k];
    }
    return;
  }
  double* previous = s.previous_.data();
  for (int k = 0; k < K; ++k) {
    const IntervalOutput& out = g.outputs[k];
    const int o = out.output;
    double result;
    if (any) {
      result = out.weighted_average ? quotient[k] : sum[k];
    } else {
      result = out.lock_previous && !std::isnan(previous[o]) ? previous[o] : out.default_value;
    }
    if (out.lock_range) result = Bound(result, out.minimum, out.maximum);
    // The last finite value, as the general step 4 keeps it; only
    // lock-previous outputs ever read it.
    if (g.track_previous && IsFinite(result)) previous[o] = result;
    outputs[o] = result;
  }
}

void CompiledEngine::Evaluate(const double* inputs, Scratch& s, double* outputs) const {
  assert(s.input_values_.size() == inputs_.size() && s.previous_.size() == outputs_.size());
  // The interval grid engine, when Compile chose it (finite inputs only).
  // The general path is a function of its own, so that this one needs no
  // stack frame of its own.
  if (interval_grid_.run != nullptr) return interval_grid_.run(*this, inputs, s, outputs);  // a tail call
  EvaluateGeneral(inputs, s, outputs);
}

void CompiledEngine::EvaluateGeneral(const double* inputs, Scratch& s, double* outputs) const {
  using namespace fuzzy_compare;

  // 1. Inputs.
  // (Sizes and data pointers in locals: the stores through double* below
  // could alias the vectors' internals, so the compiler would reload them.)
  double* values = s.input_values_.data();
  const Input* ins = inputs_.data();
  const std::size_t input_count = inputs_.size();
  for (std::size_t i = 0; i < input_count; ++i) {
    const Input& in = ins[i];
    values[i] = in.lock_range ? Bound(inputs[i], in.minimum, in.maximum) : inputs[i];  // defuzzify.hpp
  }

  // 2. Memberships, then slots.
  double* mu = s.slots_.data();
  ComputeMemberships(values, mu);
  double* slot_values = mu;  // value indices: memberships, then hedged and constant slots
  for (const int k : hedged_slot_index_) {
    const Slot& slot = slots_[static_cast<std::size_t>(k)];
    slot_values[term_kind_.size() + static_cast<std::size_t>(k)] =
        ApplyHedges(hedges_.data() + slot.hedge_begin, slot.hedge_count, mu[slot.term]);
  }

  // Fresh fuzzy outputs.
  // Fresh fuzzy outputs: activated_count_, weighted_sum_ and
  // weighted_weights_ are all 0 here; step 4 zeroes them again after
  // reading them (inside its loop: a separate zeroing loop here became three
  // memset calls, a measurable part of a TSK evaluation).
  const std::size_t output_count = outputs_.size();

  // 3. Rule blocks.
  for (const Block& block : blocks_) {
    if (block.uniform) {
      block.run_uniform(*this, block, s);
      continue;
    }
    if (block.fast_kind != 0) {
      // General activation, and-chains, zero-order TSK outputs only.
      for (int r = block.rule_begin; r < block.rule_end; ++r) {
        const CompiledRule& rule = rules_[static_cast<std::size_t>(r)];
        if (!rule.enabled) continue;
        const int* idx = chain_slots_.data() + rule.chain_begin;
        double degree = slot_values[idx[0]];
        if (block.fast_kind == 1) {
          for (int k = 1; k < rule.chain_count; ++k) degree = Min(degree, slot_values[idx[k]]);
        } else {
          for (int k = 1; k < rule.chain_count; ++k) degree = degree * slot_values[idx[k]];
        }
        degree = rule.weight * degree;
        if (!IsGt(degree, 0.0)) continue;
        for (int c = rule.conclusion_begin; c < rule.conclusion_begin + rule.conclusion_count; ++c) {
          const Conclusion& cc = conclusions_[static_cast<std::size_t>(c)];
          const std::size_t o = static_cast<std::size_t>(cc.output);
          s.weighted_sum_[o] += degree * cc.constant;
          s.weighted_weights_[o] += degree;
          ++s.activated_count_[o];
        }
      }
      continue;
    }

    const Activation& activation = block.activation;
    if (activation.kind == ActivationKind::kGeneral) {
      // Rules fire in order, each seeing the outputs the previous ones activated.
      for (int r = block.rule_begin; r < block.rule_end; ++r) {
        const CompiledRule& rule = rules_[static_cast<std::size_t>(r)];
        if (!rule.enabled) continue;  // no side effects: nothing to compute
        Fire(rule, block, rule.weight * RunAntecedent(rule, block, s), s);
      }
      continue;
    }

    // The other methods first compute every degree, then choose.
    double* degrees = s.rule_degrees_.data();
    double sum_of_degrees = 0.0;
    for (int r = block.rule_begin; r < block.rule_end; ++r) {
      const CompiledRule& rule = rules_[static_cast<std::size_t>(r)];
      degrees[r] = rule.weight * RunAntecedent(rule, block, s);
      sum_of_degrees += degrees[r];
    }
    switch (activation.kind) {
      case ActivationKind::kFirst:
      case ActivationKind::kLast: {
        int activated = 0;
        const bool forward = activation.kind == ActivationKind::kFirst;
        const int n = block.rule_end - block.rule_begin;
        for (int j = 0; j < n; ++j) {
          const int r = forward ? block.rule_begin + j : block.rule_end - 1 - j;
          // A disabled rule that passes still counts (as the reference and fuzzylite).
          if (activated < activation.count && IsGt(degrees[r], 0.0) && IsGE(degrees[r], activation.threshold)) {
            Fire(rules_[static_cast<std::size_t>(r)], block, degrees[r], s);
            ++activated;
          }
        }
        break;
      }
      case ActivationKind::kThreshold: {
        for (int r = block.rule_begin; r < block.rule_end; ++r) {
          if (Compare(activation.comparison, degrees[r], activation.threshold)) {
            Fire(rules_[static_cast<std::size_t>(r)], block, degrees[r], s);
          }
        }
        break;
      }
      case ActivationKind::kHighest:
      case ActivationKind::kLowest: {
        // Candidates with degree > 0, ordered by degree (ties: rule order),
        // then the first `count` fire in that order.
        int* order = s.rule_order_.data();
        int n = 0;
        for (int r = block.rule_begin; r < block.rule_end; ++r) {
          if (IsGt(degrees[r], 0.0)) order[n++] = r;
        }
        const bool highest = activation.kind == ActivationKind::kHighest;
        // Insertion sort: stable, in place, no allocation; blocks are small.
        for (int i = 1; i < n; ++i) {
          const int r = order[i];
          int j = i - 1;
          while (j >= 0 && (highest ? degrees[order[j]] < degrees[r] : degrees[order[j]] > degrees[r])) {
            order[j + 1] = order[j];
            --j;
          }
          order[j + 1] = r;
        }
        for (int i = 0; i < n && i < activation.count; ++i) {
          Fire(rules_[static_cast<std::size_t>(order[i])], block, degrees[order[i]], s);
        }
        break;
      }
      case ActivationKind::kProportional: {
        for (int r = block.rule_begin; r < block.rule_end; ++r) {
          Fire(rules_[static_cast<std::size_t>(r)], block, degrees[r] / sum_of_degrees, s);
        }
        break;
      }
      case ActivationKind::kGeneral:
        break;
    }
  }

  // 4. Outputs (OutputVariable::defuzzify).
  const Output* outs = outputs_.data();
  double* previous = s.previous_.data();
  int* counts = s.activated_count_.data();
  double* sums = s.weighted_sum_.data();
  double* weights = s.weighted_weights_.data();
  for (std::size_t o = 0; o < output_count; ++o) {
    const Output& out = outs[o];
    double result = kNaN;
    if (!out.enabled) {
      // result stays NaN
    } else if (out.fast_tsk) {
      // Inline for the zero-order TSK outputs (the hot case).
      if (counts[o] > 0) {
        result = out.defuzzifier.kind == DefuzzifierKind::kWeightedAverage ? sums[o] / weights[o] : sums[o];
      } else {
        result = out.lock_previous && !std::isnan(previous[o]) ? previous[o] : out.default_value;
      }
    } else if (!Defuzzify(static_cast<int>(o), s, values, s.aggregate_.data(), &result)) {
      result = out.lock_previous && !std::isnan(previous[o]) ? previous[o] : out.default_value;
    }
    if (out.enabled) {
      if (out.lock_range) result = Bound(result, out.minimum, out.maximum);
      if (IsFinite(result)) previous[o] = result;
    }
    outputs[o] = result;
    // Ready for the next evaluation (see "Fresh fuzzy outputs").
    counts[o] = 0;
    sums[o] = 0.0;
    weights[o] = 0.0;
  }
}

void CompiledEngine::Evaluate(const std::vector<double>& inputs, Scratch& scratch, std::vector<double>& outputs) const {
  if (inputs.size() != inputs_.size()) {
    throw std::invalid_argument("CompiledEngine::Evaluate: " + std::to_string(inputs.size()) + " inputs given, engine has " +
                                std::to_string(inputs_.size()));
  }
  if (scratch.previous_.size() != outputs_.size() || scratch.input_values_.size() != inputs_.size()) {
    throw std::invalid_argument("CompiledEngine::Evaluate: the scratch was not made by this engine's MakeScratch()");
  }
  outputs.resize(outputs_.size());
  Evaluate(inputs.data(), scratch, outputs.data());
}

}  // namespace flctune::core
