// The interval-grid engine (see "Fast paths" in compiled.hpp): the whole
// evaluation of an engine of the paper's shape as interval lookups and a
// fixed-trip-count fold (RunIntervalGrid), and Compile's step that builds
// its tables and checks them against Membership (BuildIntervalGrid).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "compiled_layout.hpp"
#include "compiled_simd.hpp"
#include "flctune/core/defuzzify.hpp"
#include "flctune/core/membership.hpp"
#include "flctune/core/norms.hpp"

namespace flctune::core {

using namespace compiled_detail;

namespace {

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
  return static_cast<int>(ClampToBuckets((x - pos.origin) * pos.scale, pos.last));
}

}  // namespace

// ---------------------------------------------------------------------------
// The interval grid: building it (Compile)

// The branch Membership (membership.hpp) takes for a Triangle, Trapezoid
// or Ramp with finite parameters at x, line by line: false for a branch
// that returns h * 0.0 (a zero proposition: the term is left out of the
// interval), else the branch as an entry. A falling edge h (c - x) / (c - b)
// is stored as h (x - c) / -(c - b): fl(x - c) = -fl(c - x), and negating
// both operands of a product or quotient gives the same magnitude, so
// the value is the same double (up to the sign of a zero, and entry
// values are value + ..., which turns -0 into +0 as the reference has).
bool CompiledEngine::Impl::BranchAt(TermKind kind, const double* p, double h, double x, IntervalEntry* e) {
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
CompiledEngine::Impl::IntervalRunFn CompiledEngine::Impl::PickInterval(bool product, bool in_order) {
  if (product) return in_order ? &RunIntervalGrid<L, K, W, true, true> : &RunIntervalGrid<L, K, W, true, false>;
  return in_order ? &RunIntervalGrid<L, K, W, false, true> : &RunIntervalGrid<L, K, W, false, false>;
}
template <int L, int K>
CompiledEngine::Impl::IntervalRunFn CompiledEngine::Impl::PickInterval(int w, bool product, bool in_order) {
  switch (w) {
    case 1: return PickInterval<L, K, 1>(product, in_order);
    case 2: return PickInterval<L, K, 2>(product, in_order);
    default: return PickInterval<L, K, 4>(product, in_order);
  }
}
template <int L>
CompiledEngine::Impl::IntervalRunFn CompiledEngine::Impl::PickInterval(int k, int w, bool product, bool in_order) {
  switch (k) {
    case 1: return PickInterval<L, 1>(w, product, in_order);
    case 2: return PickInterval<L, 2>(w, product, in_order);
    case 3: return PickInterval<L, 3>(w, product, in_order);
    default: return PickInterval<L, 4>(w, product, in_order);
  }
}
CompiledEngine::Impl::IntervalRunFn CompiledEngine::Impl::PickInterval(int l, int k, int w, bool product,
                                                                       bool in_order) {
  switch (l) {
    case 1: return PickInterval<1>(k, w, product, in_order);
    case 2: return PickInterval<2>(k, w, product, in_order);
    case 3: return PickInterval<3>(k, w, product, in_order);
    default: return PickInterval<4>(k, w, product, in_order);
  }
}

// What BuildIntervalGrid assembles before it commits anything to the
// engine (so a late rejection leaves the engine unchanged).
struct CompiledEngine::Impl::IntervalDraft {
  // Per position d: the term list (global term indices, in order of first use).
  std::vector<std::vector<int>> lists;
  // Per position: the tuple stride of its list index (last position fastest).
  int stride[4] = {0, 0, 0, 0};
  // Per tuple: its rule, or `rules` (the trash rule) for none / padding.
  std::vector<int> tuple_rule;
  bool in_order = true;                   // tuple t is rule t
  // Per bucket of every position (from IntervalPosition::bucket_begin): the
  // number of cuts of lower buckets, its (<= 2, +inf padded) cuts, and
  // whether it holds more than two cuts.
  std::vector<int> base;
  std::vector<double> bucket_cuts;
  std::vector<bool> overflow;
  std::vector<int> position_buckets;      // per position: its bucket count
  // Per position, per interval: the entries (non-zero terms).
  std::vector<std::vector<std::vector<IntervalEntry>>> position_entries;
  // The padded rows and the final bucket records.
  std::vector<IntervalEntry> all_entries;
  std::vector<IntervalBucket> all_buckets;
};

// Position d of every rule names a plain (unhedged) term of one and the
// same input variable, every such term a Triangle, Trapezoid or Ramp with
// finite parameters and height: the positions' inputs and term lists.
bool CompiledEngine::Impl::CollectGridLists(const CompiledEngine& ce, const Block& b, IntervalGrid& g,
                                            IntervalDraft& draft) {
  const int length = b.chain_length, rules = b.rule_end - b.rule_begin;
  const int input_terms = ce.inputs_.empty() ? 0 : ce.inputs_.back().term_end;
  auto input_of = [&ce](int t) {
    for (std::size_t i = 0; i < ce.inputs_.size(); ++i) {
      if (ce.inputs_[i].term_begin <= t && t < ce.inputs_[i].term_end) return static_cast<int>(i);
    }
    return -1;
  };
  const int* slots = ce.uniform_slots_.data() + b.uniform_slot_begin;
  draft.lists.assign(static_cast<std::size_t>(length), {});
  for (int d = 0; d < length; ++d) {
    std::vector<int>& list = draft.lists[static_cast<std::size_t>(d)];
    int input = -1;
    for (int r = 0; r < rules; ++r) {
      const int t = slots[r * length + d];  // a plain slot's value index is its term (hedged: >= term count)
      if (t < 0 || t >= input_terms) return false;
      const int i = input_of(t);
      if (i < 0 || (r > 0 && i != input)) return false;
      input = i;
      if (std::find(list.begin(), list.end(), t) == list.end()) list.push_back(t);
    }
    g.position[d].input = input;
    const Input& in = ce.inputs_[static_cast<std::size_t>(input)];
    g.position[d].lock_range = in.lock_range;
    g.position[d].minimum = in.minimum;
    g.position[d].maximum = in.maximum;
    for (const int t : list) {
      const std::size_t gt = static_cast<std::size_t>(t);
      const TermKind kind = ce.term_kind_[gt];
      if (kind != TermKind::kTriangle && kind != TermKind::kTrapezoid && kind != TermKind::kRamp) return false;
      const int n = ExpectedParameterCount(kind);
      if (ce.term_param_count_[gt] < n || !std::isfinite(ce.term_height_[gt])) return false;
      const double* p = ce.params_.data() + ce.term_param_begin_[gt];
      if (!std::all_of(p, p + n, [](double v) { return std::isfinite(v); })) return false;
    }
  }
  return true;
}

// Complete grid: tuple = mixed radix of the list indices, last position
// fastest; a tuple with a padding entry (offset `rules`, larger than
// every real tuple) maps to the trash rule R = rules. False unless every
// tuple is one rule exactly once (and, out of order, R < 64).
bool CompiledEngine::Impl::MapGridTuples(const int* slots, int length, int rules, IntervalDraft& draft) {
  long product = 1;
  for (const std::vector<int>& list : draft.lists) product *= static_cast<long>(list.size());
  if (product != rules) return false;
  int* stride = draft.stride;
  for (int d = length - 1, s = 1; d >= 0; --d) {
    stride[d] = s;
    s *= static_cast<int>(draft.lists[static_cast<std::size_t>(d)].size());
  }
  std::vector<int>& tuple_rule = draft.tuple_rule;
  tuple_rule.assign(static_cast<std::size_t>((length + 1) * rules), rules);
  for (int r = 0; r < rules; ++r) {
    int tuple = 0;
    for (int d = 0; d < length; ++d) {
      const std::vector<int>& list = draft.lists[static_cast<std::size_t>(d)];
      tuple += static_cast<int>(std::find(list.begin(), list.end(), slots[r * length + d]) - list.begin()) * stride[d];
    }
    if (tuple_rule[static_cast<std::size_t>(tuple)] != rules) return false;  // each tuple once
    tuple_rule[static_cast<std::size_t>(tuple)] = r;
  }
  bool in_order = true;
  for (int t = 0; t < rules; ++t) in_order = in_order && tuple_rule[static_cast<std::size_t>(t)] == t;
  draft.in_order = in_order;
  return in_order || rules <= 63;  // the fired rules are one 64-bit set (rules and the trash rule)
}

// The branches of Membership test IsLt(x, p) == (x < lo(p)) and
// IsGt(x, p) == (x > hi(p)) == (x >= next(hi(p))) for the breakpoints
// p (see NotLessThreshold): between consecutive cuts every test, so
// every branch, is fixed. The sorted distinct cuts of one position.
bool CompiledEngine::Impl::CutPosition(const CompiledEngine& ce, const std::vector<int>& list,
                                       std::vector<double>* cuts_out) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double>& cuts = *cuts_out;
  for (const int t : list) {
    const std::size_t gt = static_cast<std::size_t>(t);
    const double* p = ce.params_.data() + ce.term_param_begin_[gt];
    for (int k = 0; k < ExpectedParameterCount(ce.term_kind_[gt]); ++k) {
      const double lo = NotLessThreshold(p[k]), hi = NotGreaterThreshold(p[k]);
      if (std::isnan(lo) || std::isnan(hi)) return false;
      cuts.push_back(lo);
      cuts.push_back(std::nextafter(hi, kInf));
    }
  }
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
  return std::all_of(cuts.begin(), cuts.end(), [](double c) { return std::isfinite(c); });
}

// Buckets: the fewest (a power of two up to 4096) with at most two
// cuts each. bucket() is monotone in x (a difference, a product by a
// positive scale, a clamp and a truncation, each monotone), so every
// cut of a lower bucket is < x and every cut of a higher one is > x.
// A bucket that still holds more (breakpoints a few 1e-6 apart) is
// marked: rows falling into it take the general path.
bool CompiledEngine::Impl::BucketPosition(const std::vector<double>& cuts, IntervalPosition& pos, int d,
                                          IntervalDraft& draft) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  pos.origin = cuts.front();
  std::vector<int> bucket_of(cuts.size());
  std::vector<int> per_bucket;
  int bucket_count = 1;
  for (;; bucket_count *= 2) {
    const double span = cuts.back() - cuts.front();
    pos.scale = span > 0.0 ? bucket_count / span : 0.0;
    pos.last = bucket_count - 1;
    if (!std::isfinite(pos.scale)) return false;
    per_bucket.assign(static_cast<std::size_t>(bucket_count), 0);
    bool overfull = false;
    for (std::size_t c = 0; c < cuts.size(); ++c) {
      bucket_of[c] = BucketOf(pos, cuts[c]);
      overfull = ++per_bucket[static_cast<std::size_t>(bucket_of[c])] > 2 || overfull;
    }
    if (!overfull || bucket_count == 4096) break;
  }
  pos.bucket_begin = static_cast<int>(draft.base.size());
  draft.position_buckets[static_cast<std::size_t>(d)] = bucket_count;
  for (int bk = 0; bk < bucket_count; ++bk) {
    int below = 0;
    double in_bucket[2] = {kInf, kInf};  // +inf: never <= a finite x
    int m = 0;
    for (std::size_t c = 0; c < cuts.size(); ++c) {
      if (bucket_of[c] < bk) ++below;
      if (bucket_of[c] == bk && m < 2) in_bucket[m++] = cuts[c];
    }
    draft.base.push_back(below);
    draft.bucket_cuts.push_back(in_bucket[0]);
    draft.bucket_cuts.push_back(in_bucket[1]);
    draft.overflow.push_back(per_bucket[static_cast<std::size_t>(bk)] > 2);
  }
  return true;
}

// Intervals of position d: entries (non-zero terms), then the width (the
// most entries of an interval wider than 1e-5). Check: at sampled points
// of each interval, the bucket lookup and the plain count of cuts give
// its index, and every term's Membership is the entry's value (or 0 for a
// term left out); any disagreement keeps the general path.
bool CompiledEngine::Impl::SplitPosition(const CompiledEngine& ce, const std::vector<double>& cuts, int d,
                                         IntervalPosition& pos, IntervalDraft& draft) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr double kMax = std::numeric_limits<double>::max();
  const std::vector<int>& list = draft.lists[static_cast<std::size_t>(d)];
  const int n = static_cast<int>(cuts.size());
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
      if (!(std::isfinite(e.den) && e.den != 0.0)) return false;
      e.offset = static_cast<int>(j) * draft.stride[d];
      entries.push_back(e);
    }
    const int count = static_cast<int>(entries.size());
    widest = std::max(widest, count);
    if (upper - lower > 1e-5) width = std::max(width, count);
    for (int i = 0; i <= 8; ++i) {
      double x = i == 0 ? lower : i == 8 ? upper : lower / 8 * (8 - i) + upper / 8 * i;
      x = std::min(std::max(x, lower), upper);
      int index = 0;
      for (const double c : cuts) index += x >= c;
      const int bk = BucketOf(pos, x);
      const double* bc = draft.bucket_cuts.data() + 2 * (pos.bucket_begin + bk);
      const int looked_up = draft.base[static_cast<std::size_t>(pos.bucket_begin + bk)] + (x >= bc[0]) + (x >= bc[1]);
      if (index != k || (looked_up != k && !draft.overflow[static_cast<std::size_t>(pos.bucket_begin + bk)])) return false;
      for (std::size_t j = 0; j < list.size(); ++j) {
        const std::size_t gt = static_cast<std::size_t>(list[j]);
        const double expected = Membership(ce.term_kind_[gt], ce.params_.data() + ce.term_param_begin_[gt],
                                           ce.term_param_count_[gt], ce.term_height_[gt], x);
        double got = 0.0;
        for (const IntervalEntry& e : entries) {
          if (e.offset == static_cast<int>(j) * draft.stride[d]) got = IntervalValue(e, x);
        }
        const bool same = (expected == 0.0 && got == 0.0) || std::memcmp(&expected, &got, sizeof(double)) == 0;
        if (!same) return false;
      }
    }
  }
  if (widest > kMaxIntervalEntries) return false;
  pos.width = width;
  draft.position_entries[static_cast<std::size_t>(d)] = std::move(interval_entries);
  return true;
}

// Every interval's entries padded to `width` (then to an even count), or
// left out (more than W entries), and the final bucket records: interval
// base + j for the j cuts of the bucket <= x, as row codes.
void CompiledEngine::Impl::PadIntervals(IntervalGrid& g, int width, int pad_offset, IntervalDraft& draft) {
  const int row_width = (width + 1) / 2 * 2;  // IntervalRowWidth(W)
  for (int d = 0; d < g.length; ++d) {
    IntervalPosition& pos = g.position[d];
    pos.width = width;
    std::vector<int> interval_begin;  // per interval: entry begin, or -1 (more than W entries)
    for (std::vector<IntervalEntry>& entries : draft.position_entries[static_cast<std::size_t>(d)]) {
      if (static_cast<int>(entries.size()) > width) {
        interval_begin.push_back(-1);
        continue;
      }
      IntervalEntry pad;  // value 0: a zero proposition, tuple -> trash rule
      pad.offset = pad_offset;
      entries.resize(static_cast<std::size_t>(row_width), pad);  // W, then to an even count (packed pairs)
      interval_begin.push_back(static_cast<int>(draft.all_entries.size()));
      draft.all_entries.insert(draft.all_entries.end(), entries.begin(), entries.end());
    }
    // Bucket records: interval base + j for the j cuts of the bucket <= x.
    const int old_begin = pos.bucket_begin;
    pos.bucket_begin = static_cast<int>(draft.all_buckets.size());
    for (int bk = 0; bk < draft.position_buckets[static_cast<std::size_t>(d)]; ++bk) {
      IntervalBucket record;
      record.cut[0] = draft.bucket_cuts[static_cast<std::size_t>(2 * (old_begin + bk))];
      record.cut[1] = draft.bucket_cuts[static_cast<std::size_t>(2 * (old_begin + bk) + 1)];
      const int base = draft.base[static_cast<std::size_t>(old_begin + bk)];
      for (int j = 0; j < 3; ++j) {
        const int k = base + j;
        const bool exists = k < static_cast<int>(interval_begin.size()) && !draft.overflow[static_cast<std::size_t>(old_begin + bk)];
        record.begin[j] = exists ? interval_begin[static_cast<std::size_t>(k)] : -1;
        if (record.begin[j] >= 0) {  // (begin << 1) | whether an entry is a Trapezoid's clipped edge
          const IntervalEntry* e = draft.all_entries.data() + record.begin[j];
          const bool clip = std::any_of(e, e + width, [](const IntervalEntry& q) { return q.clip != 0; });
          record.begin[j] = record.begin[j] * 4 + (clip ? 1 : 0);  // the row's first double | clip
        }
      }
      draft.all_buckets.push_back(record);
    }
  }
}

// The outputs of the K conclusions and the flags the run-time path tests.
void CompiledEngine::Impl::SetIntervalOutputs(const CompiledEngine& ce, const Block& b, IntervalGrid& g) {
  const int length = g.length, conclusions = g.conclusions;
  for (int k = 0; k < conclusions; ++k) {
    const int o = b.uniform_outputs[k];
    const Output& out = ce.outputs_[static_cast<std::size_t>(o)];
    IntervalOutput& io = g.outputs[k];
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
    const IntervalOutput& io = g.outputs[k];
    g.track_previous = g.track_previous || io.lock_previous;
    g.plain_outputs = g.plain_outputs && io.weighted_average && !io.lock_range && !io.lock_previous;
  }
  g.identity_outputs = true;
  for (int k = 0; k < conclusions; ++k) g.identity_outputs = g.identity_outputs && g.outputs[k].output == k;
}

// Commits the draft to the engine: per-rule and per-tuple constants and
// weights, bucket records, and the rows as structure of arrays.
void CompiledEngine::Impl::StoreIntervalTables(CompiledEngine& ce, const double* weights, const double* constants,
                                               int row_width, IntervalGrid& g, IntervalDraft& draft) {
  const int rules = g.rules, conclusions = g.conclusions;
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
  for (const int r : draft.tuple_rule) {
    ce.interval_tuple_weights_.push_back(r < rules ? weights[r] : 0.0);
    for (int k = 0; k < row; ++k) {
      ce.interval_tuple_constants_.push_back(ce.interval_constants_[static_cast<std::size_t>(r * row + k)]);
    }
  }
  ce.interval_tuple_rule_ = std::move(draft.tuple_rule);
  ce.interval_buckets_ = std::move(draft.all_buckets);
  // Rows of row_width entries as structure of arrays (packed pairs).
  const std::vector<IntervalEntry>& all_entries = draft.all_entries;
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
void CompiledEngine::Impl::BuildIntervalGrid(CompiledEngine& ce) {
  if (ce.blocks_.size() != 1) return;
  const Block& b = ce.blocks_[0];
  if (!b.uniform) return;
  const int length = b.chain_length, conclusions = b.conclusion_count;
  const int rules = b.rule_end - b.rule_begin;
  if (rules < 1 || rules > 4096 || conclusions != static_cast<int>(ce.outputs_.size())) return;
  const double* weights = ce.uniform_weights_.data() + b.uniform_weight_begin;
  if (!std::all_of(weights, weights + rules, [](double w) { return w >= 0.0 && w <= 1.0; })) return;
  const double* constants = ce.uniform_constants_.data() + b.uniform_constant_begin;
  IntervalGrid g;
  g.length = length;
  g.conclusions = conclusions;
  g.rules = rules;
  IntervalDraft draft;
  if (!CollectGridLists(ce, b, g, draft)) return;
  if (!MapGridTuples(ce.uniform_slots_.data() + b.uniform_slot_begin, length, rules, draft)) return;

  // Per position: cuts, buckets, intervals, entries.
  draft.position_entries.resize(static_cast<std::size_t>(length));
  draft.position_buckets.resize(static_cast<std::size_t>(length));
  for (int d = 0; d < length; ++d) {
    std::vector<double> cuts;
    if (!CutPosition(ce, draft.lists[static_cast<std::size_t>(d)], &cuts)) return;
    if (!BucketPosition(cuts, g.position[d], d, draft)) return;
    if (!SplitPosition(ce, cuts, d, g.position[d], draft)) return;
  }
  // One width for every position (the run-time loops are unrolled for
  // it): the widest wide interval. Intervals narrower than 1e-5 (around a
  // breakpoint, within the tolerance) may hold more entries: left as they
  // are, they send the row to the general path; the others are padded.
  int width = 1;
  for (int d = 0; d < length; ++d) width = std::max(width, g.position[d].width);
  if (width > 4) return;
  if (width == 3) width = 4;  // instantiated for W = 1, 2, 4 (three overlapping terms are rare)
  const int pad_offset = rules;
  PadIntervals(g, width, pad_offset, draft);
  SetIntervalOutputs(ce, b, g);
  g.run = PickInterval(length, conclusions, width, b.fast_kind == 2, draft.in_order);
  StoreIntervalTables(ce, weights, constants, (width + 1) / 2 * 2, g, draft);
}

// ---------------------------------------------------------------------------
// The interval grid: evaluating with it

namespace {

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
void CompiledEngine::Impl::RunIntervalGrid(const CompiledEngine& ce, const double* inputs, Scratch& s, double* outputs) {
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
      // value + (h (x - p)) / den (the same bits as IntervalValue), two
      // entries per packed instruction where SSE2 is available.
      LinearRowValues<kRow>(r, x[d], value[d]);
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

}  // namespace flctune::core
