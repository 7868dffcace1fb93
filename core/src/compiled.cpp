// The compiled evaluator (see compiled.hpp for the model): Compile, which
// flattens an Engine into the arrays of compiled_layout.hpp and chooses the
// fast paths, and the public entry points. The engines themselves live in
// compiled_general.cpp, compiled_uniform_grid.cpp and compiled_interval_grid.cpp.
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

#include "compiled_layout.hpp"
#include "flctune/core/membership.hpp"
#include "flctune/core/norms.hpp"

namespace flctune::core {

using namespace compiled_detail;

namespace compiled_detail {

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

}  // namespace compiled_detail

// ---------------------------------------------------------------------------
// Scratch and the engine as a value

void Scratch::Reset() {
  std::fill(previous_.begin(), previous_.end(), kNaN);
}

CompiledEngine::CompiledEngine() = default;
CompiledEngine::CompiledEngine(const CompiledEngine&) = default;
CompiledEngine::CompiledEngine(CompiledEngine&&) noexcept = default;
CompiledEngine& CompiledEngine::operator=(const CompiledEngine&) = default;
CompiledEngine& CompiledEngine::operator=(CompiledEngine&&) noexcept = default;
CompiledEngine::~CompiledEngine() = default;

// ---------------------------------------------------------------------------
// Compile: antecedents

// Builds the slot for (global term, hedges) or (constant), deduplicated.
int CompiledEngine::Impl::SlotFor(CompiledEngine& ce, const Engine& engine, const Proposition& p) {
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
int CompiledEngine::Impl::Emit(CompiledEngine& ce, const Engine& engine, const Antecedent& a, int node) {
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

// A left-deep chain "p1 op p2 op p3 ..." of input propositions with one
// operator: returns true and the slot list.
bool CompiledEngine::Impl::AsChain(const CompiledEngine& ce, int op_begin, int op_count, bool* is_or,
                                   std::vector<int>* slots) {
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

// ---------------------------------------------------------------------------
// Compile: its phases, in the order Compile runs them

// Every term of every variable into the term arrays (inputs first), and
// the variables' records and names.
void CompiledEngine::Impl::AddVariables(CompiledEngine& ce, const Engine& engine) {
  auto add_term = [&ce](const Term& t) {
    ce.term_kind_.push_back(t.kind);
    ce.term_param_begin_.push_back(static_cast<int>(ce.params_.size()));
    ce.term_param_count_.push_back(static_cast<int>(t.parameters.size()));
    ce.term_height_.push_back(t.height);
    ce.params_.insert(ce.params_.end(), t.parameters.begin(), t.parameters.end());
  };

  for (const InputVariable& v : engine.inputs) {
    Input in;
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
    Output out;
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
}

// The enabled blocks and their rules: antecedents as postfix programs (and
// as slot chains where they are one), conclusions. Returns, per output, how
// many conclusions name it (its activated-term capacity).
std::vector<int> CompiledEngine::Impl::AddRules(CompiledEngine& ce, const Engine& engine) {
  std::vector<int> capacity(engine.outputs.size(), 0);
  std::vector<int> chain;
  for (const RuleBlock& rb : engine.rule_blocks) {
    if (!rb.enabled) continue;  // fuzzylite skips disabled blocks entirely
    Block block;
    block.rule_begin = static_cast<int>(ce.rules_.size());
    block.has_conjunction = rb.conjunction.has_value();
    block.has_disjunction = rb.disjunction.has_value();
    block.has_implication = rb.implication.has_value();
    block.conjunction = rb.conjunction.value_or(TNorm::kMinimum);
    block.disjunction = rb.disjunction.value_or(SNorm::kMaximum);
    block.implication = rb.implication.value_or(TNorm::kMinimum);
    block.activation = rb.activation;
    for (const Rule& r : rb.rules) {
      CompiledRule cr;
      cr.weight = r.weight;
      cr.enabled = r.enabled;
      cr.op_begin = static_cast<int>(ce.ops_.size());
      const int depth = Emit(ce, engine, r.antecedent, r.antecedent.root);
      ce.max_stack_ = std::max(ce.max_stack_, depth);
      cr.op_count = static_cast<int>(ce.ops_.size()) - cr.op_begin;
      bool is_or = false;
      if (AsChain(ce, cr.op_begin, cr.op_count, &is_or, &chain)) {
        cr.chain = true;
        cr.chain_is_or = is_or;
        cr.chain_begin = static_cast<int>(ce.chain_slots_.size());
        cr.chain_count = static_cast<int>(chain.size());
        ce.chain_slots_.insert(ce.chain_slots_.end(), chain.begin(), chain.end());
      }
      cr.conclusion_begin = static_cast<int>(ce.conclusions_.size());
      for (const core::Conclusion& c : r.consequent) {
        Conclusion cc;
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
  return capacity;
}

// Where each slot's value lives in Scratch::slots_: a slot without hedges
// IS its term's membership (index = term), so nothing is copied; hedged
// and constant slots follow the memberships (index = terms + slot).
void CompiledEngine::Impl::AssignSlotValueIndices(CompiledEngine& ce) {
  const int term_count = static_cast<int>(ce.term_kind_.size());
  std::vector<int> value_index(ce.slots_.size());
  for (std::size_t i = 0; i < ce.slots_.size(); ++i) {
    const Slot& s = ce.slots_[i];
    const bool plain = s.kind == Slot::Kind::kTerm && s.hedge_count == 0;
    value_index[i] = plain ? s.term : term_count + static_cast<int>(i);
    if (s.kind == Slot::Kind::kTerm && !plain) ce.hedged_slot_index_.push_back(static_cast<int>(i));
  }
  for (Op& op : ce.ops_) {
    if (op.kind == Op::Kind::kSlot) op.slot = value_index[static_cast<std::size_t>(op.slot)];
  }
  for (int& k : ce.chain_slots_) k = value_index[static_cast<std::size_t>(k)];
}

// Outputs: activated-term segments, fast TSK outputs, sample tables.
void CompiledEngine::Impl::LayOutOutputs(CompiledEngine& ce, const Engine& engine, const std::vector<int>& capacity) {
  std::vector<bool> read_by_antecedent(engine.outputs.size(), false);
  for (const Op& op : ce.ops_) {
    if (op.kind == Op::Kind::kOutputProposition) read_by_antecedent[static_cast<std::size_t>(op.output)] = true;
  }
  int segment = 0;
  for (std::size_t o = 0; o < ce.outputs_.size(); ++o) {
    Output& out = ce.outputs_[o];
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
      TabulateOutput(ce, out, v);
    }
  }
}

// An integral defuzzifier's tables (see Output) and, for the left table,
// each term's support.
void CompiledEngine::Impl::TabulateOutput(CompiledEngine& ce, Output& out, const OutputVariable& v) {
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

// A block's fast path: fast_kind (General activation, and-chains, zero-order
// TSK outputs), then the uniform layout, then the grid.
void CompiledEngine::Impl::ChooseBlockFastPath(CompiledEngine& ce, Block& block) {
  bool all_and_chains = true;
  bool all_fast_outputs = true;
  for (int r = block.rule_begin; r < block.rule_end; ++r) {
    const CompiledRule& cr = ce.rules_[static_cast<std::size_t>(r)];
    if (!cr.chain || (cr.chain_count > 1 && cr.chain_is_or)) all_and_chains = false;
    for (int c = cr.conclusion_begin; c < cr.conclusion_begin + cr.conclusion_count; ++c) {
      const Conclusion& cc = ce.conclusions_[static_cast<std::size_t>(c)];
      if (cc.hedge_count != 0 || !ce.outputs_[static_cast<std::size_t>(cc.output)].fast_tsk) all_fast_outputs = false;
    }
  }
  if (all_and_chains && block.activation.kind == ActivationKind::kGeneral && all_fast_outputs) {
    const bool needs_conjunction = std::any_of(ce.rules_.begin() + block.rule_begin, ce.rules_.begin() + block.rule_end,
                                               [](const CompiledRule& cr) { return cr.chain_count > 1; });
    if (!needs_conjunction || block.conjunction == TNorm::kMinimum) block.fast_kind = 1;
    if (needs_conjunction && block.conjunction == TNorm::kAlgebraicProduct) block.fast_kind = 2;
  }
  if (block.fast_kind == 0 || block.rule_end == block.rule_begin) return;
  if (!LayOutUniformBlock(ce, block)) return;
  DetectGridBlock(ce, block);
}

// Whether the block is uniform (see Block); if so, lays out its rules with
// fixed strides and groups the rules that share their fold's prefix.
bool CompiledEngine::Impl::LayOutUniformBlock(CompiledEngine& ce, Block& block) {
  const CompiledRule& first = ce.rules_[static_cast<std::size_t>(block.rule_begin)];
  const int length = first.chain_count, conclusions = first.conclusion_count;
  bool uniform = length >= 1 && length <= 4 && conclusions >= 1 && conclusions <= 4;
  for (int k = 0; uniform && k < conclusions; ++k) {
    const int o = ce.conclusions_[static_cast<std::size_t>(first.conclusion_begin + k)].output;
    for (int j = 0; j < k; ++j) uniform = uniform && block.uniform_outputs[j] != o;  // distinct
    block.uniform_outputs[k] = o;
  }
  for (int r = block.rule_begin; uniform && r < block.rule_end; ++r) {
    const CompiledRule& cr = ce.rules_[static_cast<std::size_t>(r)];
    uniform = cr.enabled && cr.chain_count == length && cr.conclusion_count == conclusions;
    for (int k = 0; uniform && k < conclusions; ++k) {
      const Conclusion& cc = ce.conclusions_[static_cast<std::size_t>(cr.conclusion_begin + k)];
      uniform = cc.output == block.uniform_outputs[k] && std::isfinite(cc.constant);
    }
  }
  if (!uniform) return false;
  block.uniform = true;
  block.unit_weights = true;
  block.chain_length = length;
  block.conclusion_count = conclusions;
  block.uniform_slot_begin = static_cast<int>(ce.uniform_slots_.size());
  block.uniform_constant_begin = static_cast<int>(ce.uniform_constants_.size());
  block.uniform_weight_begin = static_cast<int>(ce.uniform_weights_.size());
  for (int r = block.rule_begin; r < block.rule_end; ++r) {
    const CompiledRule& cr = ce.rules_[static_cast<std::size_t>(r)];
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
      UniformGroup group;
      group.begin = r;
      group.count = 1;
      ce.uniform_groups_.push_back(group);
    }
  }
  block.uniform_group_count = static_cast<int>(ce.uniform_groups_.size()) - block.uniform_group_begin;
  return true;
}

// Grid? Position d's list: its distinct slots in order of first use; the
// block is a grid when the rules are exactly the lists' cartesian
// product, each tuple once (any order). Weights must be >= 0 (Validate
// guarantees [0, 1]) for the zero skip (GridRules).
void CompiledEngine::Impl::DetectGridBlock(CompiledEngine& ce, Block& block) {
  const int length = block.chain_length;
  const int* slots = ce.uniform_slots_.data() + block.uniform_slot_begin;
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
  if (!grid) return;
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

// Triangle, Trapezoid, Ramp: the exact thresholds of the tolerant
// comparisons (see PiecewiseTerm); not exact for the other kinds.
CompiledEngine::PiecewiseTerm CompiledEngine::Impl::PiecewiseTermOf(const CompiledEngine& ce, int t) {
  PiecewiseTerm q;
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
}

// Exact Triangles and non-degenerate exact Ramps into their own flat lists;
// returns, per global term, whether it went there.
std::vector<bool> CompiledEngine::Impl::FlattenPiecewiseInputTerms(CompiledEngine& ce) {
  std::vector<bool> flat(ce.term_kind_.size(), false);
  for (std::size_t i = 0; i < ce.inputs_.size(); ++i) {
    for (int t = ce.inputs_[i].term_begin; t < ce.inputs_[i].term_end; ++t) {
      const std::size_t g = static_cast<std::size_t>(t);
      const PiecewiseTerm q = PiecewiseTermOf(ce, t);
      if (!q.exact) continue;
      const double* p = ce.params_.data() + ce.term_param_begin_[g];
      if (ce.term_kind_[g] == TermKind::kTriangle) {
        TriangleTerm r;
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
        RampTerm r;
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
  return flat;
}

// Every other input term into the group of its kind (with its PiecewiseTerm).
void CompiledEngine::Impl::GroupInputTermsByKind(CompiledEngine& ce, const std::vector<bool>& flat) {
  for (int kind = 0; kind <= static_cast<int>(TermKind::kLinear); ++kind) {
    KindGroup group;
    group.kind = static_cast<TermKind>(kind);
    group.begin = static_cast<int>(ce.grouped_terms_.size());
    for (std::size_t i = 0; i < ce.inputs_.size(); ++i) {
      for (int t = ce.inputs_[i].term_begin; t < ce.inputs_[i].term_end; ++t) {
        const std::size_t g = static_cast<std::size_t>(t);
        if (ce.term_kind_[g] != group.kind || flat[g]) continue;
        GroupedTerm record;
        record.term = t;
        record.input = static_cast<int>(i);
        record.param_begin = ce.term_param_begin_[g];
        record.param_count = ce.term_param_count_[g];
        record.height = ce.term_height_[g];
        ce.grouped_terms_.push_back(record);
        ce.piecewise_terms_.push_back(PiecewiseTermOf(ce, t));
      }
    }
    group.end = static_cast<int>(ce.grouped_terms_.size());
    if (group.end > group.begin) ce.kind_groups_.push_back(group);
  }
}

CompiledEngine Compile(const Engine& engine) {
  const std::vector<std::string> errors = engine.Validate();
  if (!errors.empty()) {
    std::string message = "Compile: engine '" + engine.name + "' is not valid: " + errors.front();
    if (errors.size() > 1) message += " (and " + std::to_string(errors.size() - 1) + " more)";
    throw std::invalid_argument(message);
  }
  using Impl = CompiledEngine::Impl;
  CompiledEngine ce;
  Impl::AddVariables(ce, engine);
  const std::vector<int> capacity = Impl::AddRules(ce, engine);
  Impl::AssignSlotValueIndices(ce);
  Impl::LayOutOutputs(ce, engine, capacity);
  for (CompiledEngine::Block& block : ce.blocks_) Impl::ChooseBlockFastPath(ce, block);
  for (CompiledEngine::Block& block : ce.blocks_) {
    if (block.uniform) block.run_uniform = Impl::PickUniform(block);
  }
  Impl::BuildIntervalGrid(ce);
  // Input terms. Triangle, Trapezoid, Ramp: the exact thresholds of the
  // tolerant comparisons (PiecewiseTerm); exact Triangles and non-degenerate
  // exact Ramps go to their own flat lists, every other term to a kind group.
  Impl::GroupInputTermsByKind(ce, Impl::FlattenPiecewiseInputTerms(ce));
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
// Evaluate: the dispatch (the engines: compiled_general.cpp,
// compiled_uniform_grid.cpp, compiled_interval_grid.cpp)

void CompiledEngine::Evaluate(const double* inputs, Scratch& s, double* outputs) const {
  assert(s.input_values_.size() == inputs_.size() && s.previous_.size() == outputs_.size());
  // The interval grid engine, when Compile chose it (finite inputs only).
  // The general path is a function of its own, so that this one needs no
  // stack frame of its own.
  if (interval_grid_.run != nullptr) return interval_grid_.run(*this, inputs, s, outputs);  // a tail call
  EvaluateGeneral(inputs, s, outputs);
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
