// The general engine: every step of Evaluate (see compiled.hpp) for any
// engine, as the reference evaluator and fuzzylite run them. It is the
// whole evaluation unless Compile chose the interval grid, which hands it
// the rows it cannot take (non-finite inputs, overfull intervals); uniform
// and grid rule blocks run inside it (compiled_uniform_grid.cpp).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "compiled_layout.hpp"
#include "flctune/core/defuzzify.hpp"
#include "flctune/core/membership.hpp"
#include "flctune/core/norms.hpp"

namespace flctune::core {

using namespace compiled_detail;

// ---------------------------------------------------------------------------
// Rules and outputs, step by step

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

// ---------------------------------------------------------------------------
// Memberships (step 2)

namespace {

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

// ---------------------------------------------------------------------------
// The steps in order

// 3. One rule block: the uniform fast path, the and-chain fast path, General
// activation (each rule fires in order), or a selecting activation.
inline void CompiledEngine::Impl::RunBlock(const CompiledEngine& ce, const Block& block, const double* slot_values,
                                           Scratch& s) {
  using namespace fuzzy_compare;
  if (block.uniform) {
    block.run_uniform(ce, block, s);
    return;
  }
  if (block.fast_kind != 0) {
    // General activation, and-chains, zero-order TSK outputs only.
    for (int r = block.rule_begin; r < block.rule_end; ++r) {
      const CompiledRule& rule = ce.rules_[static_cast<std::size_t>(r)];
      if (!rule.enabled) continue;
      const int* idx = ce.chain_slots_.data() + rule.chain_begin;
      double degree = slot_values[idx[0]];
      if (block.fast_kind == 1) {
        for (int k = 1; k < rule.chain_count; ++k) degree = Min(degree, slot_values[idx[k]]);
      } else {
        for (int k = 1; k < rule.chain_count; ++k) degree = degree * slot_values[idx[k]];
      }
      degree = rule.weight * degree;
      if (!IsGt(degree, 0.0)) continue;
      for (int c = rule.conclusion_begin; c < rule.conclusion_begin + rule.conclusion_count; ++c) {
        const Conclusion& cc = ce.conclusions_[static_cast<std::size_t>(c)];
        const std::size_t o = static_cast<std::size_t>(cc.output);
        s.weighted_sum_[o] += degree * cc.constant;
        s.weighted_weights_[o] += degree;
        ++s.activated_count_[o];
      }
    }
    return;
  }

  if (block.activation.kind == ActivationKind::kGeneral) {
    // Rules fire in order, each seeing the outputs the previous ones activated.
    for (int r = block.rule_begin; r < block.rule_end; ++r) {
      const CompiledRule& rule = ce.rules_[static_cast<std::size_t>(r)];
      if (!rule.enabled) continue;  // no side effects: nothing to compute
      ce.Fire(rule, block, rule.weight * ce.RunAntecedent(rule, block, s), s);
    }
    return;
  }
  RunSelectingBlock(ce, block, s);
}

// The activation methods other than General first compute every degree,
// then choose which rules fire.
inline void CompiledEngine::Impl::RunSelectingBlock(const CompiledEngine& ce, const Block& block, Scratch& s) {
  using namespace fuzzy_compare;
  const Activation& activation = block.activation;
  double* degrees = s.rule_degrees_.data();
  double sum_of_degrees = 0.0;
  for (int r = block.rule_begin; r < block.rule_end; ++r) {
    const CompiledRule& rule = ce.rules_[static_cast<std::size_t>(r)];
    degrees[r] = rule.weight * ce.RunAntecedent(rule, block, s);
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
          ce.Fire(ce.rules_[static_cast<std::size_t>(r)], block, degrees[r], s);
          ++activated;
        }
      }
      break;
    }
    case ActivationKind::kThreshold: {
      for (int r = block.rule_begin; r < block.rule_end; ++r) {
        if (Compare(activation.comparison, degrees[r], activation.threshold)) {
          ce.Fire(ce.rules_[static_cast<std::size_t>(r)], block, degrees[r], s);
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
        ce.Fire(ce.rules_[static_cast<std::size_t>(order[i])], block, degrees[order[i]], s);
      }
      break;
    }
    case ActivationKind::kProportional: {
      for (int r = block.rule_begin; r < block.rule_end; ++r) {
        ce.Fire(ce.rules_[static_cast<std::size_t>(r)], block, degrees[r] / sum_of_degrees, s);
      }
      break;
    }
    case ActivationKind::kGeneral:
      break;
  }
}

// 4. Outputs (OutputVariable::defuzzify).
inline void CompiledEngine::Impl::DefuzzifyOutputs(const CompiledEngine& ce, const double* values, Scratch& s,
                                                   double* outputs) {
  const std::size_t output_count = ce.outputs_.size();
  const Output* outs = ce.outputs_.data();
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
    } else if (!ce.Defuzzify(static_cast<int>(o), s, values, s.aggregate_.data(), &result)) {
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

void CompiledEngine::EvaluateGeneral(const double* inputs, Scratch& s, double* outputs) const {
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

  // Fresh fuzzy outputs: activated_count_, weighted_sum_ and
  // weighted_weights_ are all 0 here; step 4 zeroes them again after
  // reading them (inside its loop: a separate zeroing loop here became three
  // memset calls, a measurable part of a TSK evaluation).

  // 3. Rule blocks.
  for (const Block& block : blocks_) Impl::RunBlock(*this, block, slot_values, s);

  // 4. Outputs.
  Impl::DefuzzifyOutputs(*this, values, s, outputs);
}

}  // namespace flctune::core
