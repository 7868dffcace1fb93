// Uniform and grid rule blocks (see Block in compiled_layout.hpp and "Fast
// paths" in compiled.hpp): the paper's rule blocks, run by the general
// engine through Block::run_uniform. UniformRules folds rules that share a
// prefix once per group; GridRules visits only the rule-table tuples whose
// every proposition is non-zero.
#include "compiled_layout.hpp"
#include "flctune/core/membership.hpp"
#include "flctune/core/norms.hpp"

namespace flctune::core {

using namespace compiled_detail;

namespace {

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

}  // namespace

template <int L, int K, bool kProduct, bool kUnitWeights, bool kGrid>
void CompiledEngine::Impl::RunUniform(const CompiledEngine& ce, const Block& block, Scratch& s) {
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

// The RunUniform instantiation for a block's (chain_length,
// conclusion_count, norm, unit weights, grid), chosen once by Compile.
template <int L, int K>
CompiledEngine::Impl::RunFn CompiledEngine::Impl::PickUniform(const Block& b) {
  const bool product = b.fast_kind == 2;
  if (product) {
    if (b.unit_weights) return b.grid ? &RunUniform<L, K, true, true, true> : &RunUniform<L, K, true, true, false>;
    return b.grid ? &RunUniform<L, K, true, false, true> : &RunUniform<L, K, true, false, false>;
  }
  if (b.unit_weights) return b.grid ? &RunUniform<L, K, false, true, true> : &RunUniform<L, K, false, true, false>;
  return b.grid ? &RunUniform<L, K, false, false, true> : &RunUniform<L, K, false, false, false>;
}
template <int L>
CompiledEngine::Impl::RunFn CompiledEngine::Impl::PickUniform(const Block& b) {
  switch (b.conclusion_count) {
    case 1: return PickUniform<L, 1>(b);
    case 2: return PickUniform<L, 2>(b);
    case 3: return PickUniform<L, 3>(b);
    default: return PickUniform<L, 4>(b);
  }
}
CompiledEngine::Impl::RunFn CompiledEngine::Impl::PickUniform(const Block& b) {
  switch (b.chain_length) {
    case 1: return PickUniform<1>(b);
    case 2: return PickUniform<2>(b);
    case 3: return PickUniform<3>(b);
    default: return PickUniform<4>(b);
  }
}

}  // namespace flctune::core
