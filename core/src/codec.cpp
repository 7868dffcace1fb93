// The genome codec (see codec.hpp for the model).
#include "flctune/core/codec.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <tuple>

namespace flctune::core {
namespace {

// Position parameters (moved by knots) and the scale parameter (-1: none) of
// a kind; false when the kind cannot be breakpoint-tuned.
bool TunableLayout(TermKind kind, std::vector<int>* positions, int* scale) {
  *scale = -1;
  switch (kind) {
    case TermKind::kTriangle: *positions = {0, 1, 2}; return true;
    case TermKind::kTrapezoid:
    case TermKind::kPiShape: *positions = {0, 1, 2, 3}; return true;
    case TermKind::kRectangle:
    case TermKind::kRamp:
    case TermKind::kSShape:
    case TermKind::kZShape: *positions = {0, 1}; return true;
    case TermKind::kGaussian:
    case TermKind::kBell: *positions = {0}; *scale = 1; return true;
    default: return false;
  }
}

const char* ParameterName(TermKind kind, int p) {
  static const char* const kTri[] = {"a", "b", "c", "d"};
  static const char* const kStartEnd[] = {"start", "end"};
  static const char* const kPi[] = {"bottomLeft", "topLeft", "topRight", "bottomRight"};
  switch (kind) {
    case TermKind::kTriangle:
    case TermKind::kTrapezoid: return kTri[p];
    case TermKind::kRectangle:
    case TermKind::kRamp:
    case TermKind::kSShape:
    case TermKind::kZShape: return kStartEnd[p];
    case TermKind::kPiShape: return kPi[p];
    case TermKind::kGaussian: return p == 0 ? "mean" : "sigma";
    case TermKind::kBell: return p == 0 ? "center" : (p == 1 ? "width" : "slope");
    default: return "p";
  }
}

const char* KindName(TermKind kind) {
  static const char* const kNames[] = {
      "Triangle", "Trapezoid", "Rectangle", "Ramp", "Gaussian", "GaussianProduct", "Bell",
      "Sigmoid", "SigmoidDifference", "SigmoidProduct", "SShape", "ZShape", "PiShape",
      "Cosine", "Spike", "Concave", "Binary", "Discrete", "Constant", "Linear"};
  const auto i = static_cast<std::size_t>(kind);
  return i < sizeof(kNames) / sizeof(kNames[0]) ? kNames[i] : "?";
}

std::string Num(double v) {
  std::ostringstream out;
  out.precision(17);
  out << v;
  return out.str();
}

// The [low, high] a number with template value t may take from its bounds.
void BoundsRange(const Bounds& b, double t, double width, double* low, double* high) {
  switch (b.kind) {
    case Bounds::Kind::kFractionOfUniverse:
      *low = t - b.below * width;
      *high = t + b.above * width;
      break;
    case Bounds::Kind::kDelta:
      *low = t - b.below;
      *high = t + b.above;
      break;
    case Bounds::Kind::kInterval:
      *low = std::min(b.below, t);
      *high = std::max(b.above, t);
      break;
  }
}

void CheckBounds(const Bounds& b, const std::string& where, std::vector<std::string>* problems) {
  if (!std::isfinite(b.below) || !std::isfinite(b.above)) {
    problems->push_back(where + ".below/above = " + Num(b.below) + "/" + Num(b.above) + " (must be finite)");
    return;
  }
  if (b.kind == Bounds::Kind::kInterval) {
    if (!(b.below < b.above))
      problems->push_back(where + " = [" + Num(b.below) + ", " + Num(b.above) +
                          "] (kind interval: below must be < above)");
    return;
  }
  if (b.below < 0.0) problems->push_back(where + ".below = " + Num(b.below) + " (must be >= 0)");
  if (b.above < 0.0) problems->push_back(where + ".above = " + Num(b.above) + " (must be >= 0)");
  if (!(b.below + b.above > 0.0))
    problems->push_back(where + ".below + above = " + Num(b.below + b.above) + " (must be > 0: nothing could move)");
}

}  // namespace

// ---------------------------------------------------------------- spec

std::vector<std::string> TunableSpec::Validate() const {
  std::vector<std::string> problems;
  std::vector<std::pair<std::string, std::size_t>> seen;  // variable, group
  for (std::size_t g = 0; g < breakpoints.size(); ++g) {
    const BreakpointGroup& group = breakpoints[g];
    const std::string where = "breakpoints[" + std::to_string(g) + "]";
    if (group.variables.empty()) problems.push_back(where + ".variables is empty (name at least one variable)");
    for (const std::string& name : group.variables) {
      if (name.empty()) problems.push_back(where + ".variables has an empty name");
      for (const auto& [other, other_group] : seen)
        if (other == name)
          problems.push_back(where + ".variables: '" + name + "' is already tuned by breakpoints[" +
                             std::to_string(other_group) + "]");
      seen.emplace_back(name, g);
    }
    if (!(group.min_gap_fraction > 0.0 && group.min_gap_fraction <= 0.5))
      problems.push_back(where + ".min_gap_fraction = " + Num(group.min_gap_fraction) + " (must be in (0, 0.5])");
    if (!(group.scale_ratio > 1.0 && std::isfinite(group.scale_ratio)))
      problems.push_back(where + ".scale_ratio = " + Num(group.scale_ratio) + " (must be finite and > 1)");
    CheckBounds(group.bounds, where + ".bounds", &problems);
  }
  for (std::size_t g = 0; g < constants.size(); ++g) {
    const std::string where = "constants[" + std::to_string(g) + "]";
    if (constants[g].output.empty()) problems.push_back(where + ".output is empty (name an output variable)");
    CheckBounds(constants[g].bounds, where + ".bounds", &problems);
  }
  return problems;
}

TunableSpec DefaultNavigationSpec() {
  TunableSpec spec;
  BreakpointGroup heading;
  heading.variables = {"goal_heading"};
  heading.symmetric = true;
  heading.bounds.below = heading.bounds.above = 0.15;  // of 2 pi: +-54 degrees before ordering
  spec.breakpoints.push_back(heading);
  BreakpointGroup distance;
  distance.variables = {"goal_distance"};
  spec.breakpoints.push_back(distance);
  BreakpointGroup sectors;
  sectors.variables = {"sector_left", "sector_center", "sector_right"};
  spec.breakpoints.push_back(sectors);
  BreakpointGroup fusion_ramp;
  fusion_ramp.variables = {"obstacle_distance"};
  spec.breakpoints.push_back(fusion_ramp);
  return spec;
}

const char* ToString(PartitionMode mode) { return mode == PartitionMode::kShared ? "shared" : "free"; }

const char* ToString(Bounds::Kind kind) {
  switch (kind) {
    case Bounds::Kind::kFractionOfUniverse: return "fraction";
    case Bounds::Kind::kDelta: return "delta";
    case Bounds::Kind::kInterval: return "interval";
  }
  return "?";
}

PartitionMode PartitionModeFromString(const std::string& text) {
  if (text == "shared") return PartitionMode::kShared;
  if (text == "free") return PartitionMode::kFree;
  throw std::invalid_argument("partition '" + text + "': expected shared or free");
}

Bounds::Kind BoundsKindFromString(const std::string& text) {
  if (text == "fraction") return Bounds::Kind::kFractionOfUniverse;
  if (text == "delta") return Bounds::Kind::kDelta;
  if (text == "interval") return Bounds::Kind::kInterval;
  throw std::invalid_argument("bounds kind '" + text + "': expected fraction, delta or interval");
}

// ---------------------------------------------------------------- helpers of the codec

namespace {

struct VariableView {
  std::string name;
  bool output = false;
  int index = -1;
  double minimum = 0.0, maximum = 0.0;
  const std::vector<Term>* terms = nullptr;  // non-owning view into the template
};

VariableView FindVariable(const Engine& e, const std::string& name, const std::string& where) {
  for (std::size_t i = 0; i < e.inputs.size(); ++i)
    if (e.inputs[i].name == name)
      return {name, false, static_cast<int>(i), e.inputs[i].minimum, e.inputs[i].maximum, &e.inputs[i].terms};
  for (std::size_t i = 0; i < e.outputs.size(); ++i)
    if (e.outputs[i].name == name)
      return {name, true, static_cast<int>(i), e.outputs[i].minimum, e.outputs[i].maximum, &e.outputs[i].terms};
  std::string known;
  for (const auto& v : e.inputs) known += (known.empty() ? "" : ", ") + v.name;
  for (const auto& v : e.outputs) known += (known.empty() ? "" : ", ") + v.name;
  throw std::invalid_argument(where + ": unknown variable '" + name + "' (the template has: " + known + ")");
}

Term& TermOf(Engine& e, bool output, int variable, int term) {
  return output ? e.outputs[static_cast<std::size_t>(variable)].terms[static_cast<std::size_t>(term)]
                : e.inputs[static_cast<std::size_t>(variable)].terms[static_cast<std::size_t>(term)];
}
const Term& TermOf(const Engine& e, bool output, int variable, int term) {
  return output ? e.outputs[static_cast<std::size_t>(variable)].terms[static_cast<std::size_t>(term)]
                : e.inputs[static_cast<std::size_t>(variable)].terms[static_cast<std::size_t>(term)];
}

struct Entry {
  double value = 0.0;
  double fraction = 0.0;  // rank of the parameter within its term, 0 = leftmost, 1 = rightmost
  int term = -1;
  int parameter = -1;
  bool pinned = false;
};

struct Proto {
  double value = 0.0;
  bool pinned = false;
  std::vector<Entry> entries;
};

bool Near(double a, double b, double tol) { return a == b || std::fabs(a - b) <= tol; }

}  // namespace

// ψ: [0, 1] -> [lower, upper], piecewise linear through (knee_gene, knee_position).
static double MapSegment(double gene, double knee_gene, double knee_position, double lower, double upper) {
  if (!(upper > lower)) return lower;
  double psi;
  if (gene <= knee_gene) {
    psi = knee_gene > 0.0 ? knee_position * (gene / knee_gene) : 0.0;
  } else {
    psi = knee_position + (1.0 - knee_position) * ((gene - knee_gene) / (1.0 - knee_gene));
  }
  return std::clamp(lower + (upper - lower) * psi, lower, upper);
}

static double UnmapSegment(double x, double knee_gene, double knee_position, double lower, double upper) {
  if (!(upper > lower) || std::isnan(x)) return knee_gene;
  const double u = std::clamp((x - lower) / (upper - lower), 0.0, 1.0);
  double gene;
  if (u <= knee_position) {
    gene = knee_position > 0.0 ? knee_gene * (u / knee_position) : knee_gene;
  } else {
    gene = knee_gene + (1.0 - knee_gene) * ((u - knee_position) / (1.0 - knee_position));
  }
  return std::clamp(gene, 0.0, 1.0);
}

static double KneeGene(double position) { return position <= 0.0 ? 0.0 : (position >= 1.0 ? 1.0 : 0.5); }

// ---------------------------------------------------------------- the codec

Codec::Codec(Engine template_engine, TunableSpec spec) : template_(std::move(template_engine)), spec_(std::move(spec)) {
  const std::vector<std::string> problems = spec_.Validate();
  if (!problems.empty()) {
    std::string message = "TunableSpec is invalid:";
    for (const std::string& p : problems) message += "\n  " + p;
    throw std::invalid_argument(message);
  }
  for (std::size_t g = 0; g < spec_.breakpoints.size(); ++g) AddBreakpointGroup(static_cast<int>(g));
  for (std::size_t g = 0; g < spec_.constants.size(); ++g) AddConstantGroup(static_cast<int>(g));
  // A parameter tuned by two genes would make the last writer win silently.
  std::vector<std::tuple<bool, int, int, int>> written;
  auto note = [&](const ParamRef& p) { written.emplace_back(p.output, p.variable, p.term, p.parameter); };
  for (const Chain& c : chains_)
    for (const Knot& k : c.knots) {
      if (k.pinned) continue;
      for (const ParamRef& p : k.params) note(p);
      for (const ParamRef& p : k.mirrors) note(p);
    }
  for (const ScaleGene& s : scales_)
    for (const ParamRef& p : s.params) note(p);
  for (const ConstantGene& c : constants_) note(c.param);
  std::sort(written.begin(), written.end());
  for (std::size_t i = 1; i < written.size(); ++i)
    if (written[i] == written[i - 1]) {
      const auto& [output, variable, term, parameter] = written[i];
      const Term& t = TermOf(template_, output, variable, term);
      const std::string vname = output ? template_.outputs[static_cast<std::size_t>(variable)].name
                                       : template_.inputs[static_cast<std::size_t>(variable)].name;
      throw std::invalid_argument("TunableSpec: " + vname + "." + t.name + "." + ParameterName(t.kind, parameter) +
                                  " is tuned by two groups");
    }
}

// ---------------------------------------------------------------- breakpoint groups, step by step

namespace {

// The group's variables, which must share one finite universe and the same
// term kinds in the same order.
std::vector<VariableView> GroupVariables(const Engine& template_engine, const BreakpointGroup& group,
                                         const std::string& where) {
  std::vector<VariableView> vars;
  for (const std::string& name : group.variables) vars.push_back(FindVariable(template_engine, name, where));
  const VariableView& first = vars.front();
  const double minimum = first.minimum, maximum = first.maximum;
  const double width = maximum - minimum;
  if (!(width > 0.0) || !std::isfinite(width))
    throw std::invalid_argument(where + ": variable '" + first.name + "' has universe [" + Num(minimum) + ", " +
                                Num(maximum) + "] (must be finite with minimum < maximum)");
  const std::size_t term_count = first.terms->size();
  for (const VariableView& v : vars) {
    if (v.minimum != minimum || v.maximum != maximum)
      throw std::invalid_argument(where + ": variables '" + first.name + "' and '" + v.name +
                                  "' share genes but have different universes");
    bool same = v.terms->size() == term_count;
    for (std::size_t t = 0; same && t < term_count; ++t) same = (*v.terms)[t].kind == (*first.terms)[t].kind;
    if (!same)
      throw std::invalid_argument(where + ": variables '" + first.name + "' and '" + v.name +
                                  "' share genes but do not have the same term kinds in the same order");
  }
  return vars;
}

// Which terms move (of every variable: they have the same terms).
std::vector<bool> SelectedTerms(const BreakpointGroup& group, const VariableView& first, const std::string& where) {
  const std::size_t term_count = first.terms->size();
  std::vector<bool> selected(term_count, group.terms.empty());
  for (const std::string& name : group.terms) {
    bool found = false;
    for (std::size_t t = 0; t < term_count; ++t)
      if ((*first.terms)[t].name == name) selected[t] = found = true;
    if (!found) throw std::invalid_argument(where + ": variable '" + first.name + "' has no term '" + name + "'");
  }
  return selected;
}

// The variable's knot entries: every position parameter of its
// breakpoint-tunable terms with its rank within the term (the terms are
// checked on the way), in the global order.
std::vector<Entry> KnotEntries(const VariableView& v, const std::vector<bool>& selected, double minimum, double maximum,
                               const std::string& where) {
  const std::size_t term_count = selected.size();
  std::vector<Entry> entries;
  for (std::size_t t = 0; t < term_count; ++t) {
    const Term& term = (*v.terms)[t];
    std::vector<int> positions;
    int scale = -1;
    if (!TunableLayout(term.kind, &positions, &scale)) {
      if (selected[t])
        throw std::invalid_argument(where + ": variable '" + v.name + "' term '" + term.name + "' is a " +
                                    KindName(term.kind) +
                                    ", which cannot be breakpoint-tuned (supported: Triangle, Trapezoid, Rectangle, "
                                    "Ramp, Gaussian, Bell, PiShape, SShape, ZShape); list the other terms in "
                                    "`terms`");
      continue;
    }
    const std::size_t needed = static_cast<std::size_t>(std::max(positions.back(), scale)) + 1;
    if (term.parameters.size() < needed)
      throw std::invalid_argument(where + ": variable '" + v.name + "' term '" + term.name + "' has " +
                                  std::to_string(term.parameters.size()) + " parameters, a " +
                                  KindName(term.kind) + " needs " + std::to_string(needed));
    for (int p : positions)
      if (std::isnan(term.parameters[static_cast<std::size_t>(p)]))
        throw std::invalid_argument(where + ": variable '" + v.name + "' term '" + term.name + "' parameter " +
                                    ParameterName(term.kind, p) + " is NaN");
    if (selected[t] && scale >= 0) {
      const double s = term.parameters[static_cast<std::size_t>(scale)];
      if (!(s > 0.0) || !std::isfinite(s))
        throw std::invalid_argument(where + ": variable '" + v.name + "' term '" + term.name + "' " +
                                    ParameterName(term.kind, scale) + " = " + Num(s) + " (must be finite and > 0)");
    }
    // Rank of each position within the term (stable for ties).
    std::vector<int> order = positions;
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      return term.parameters[static_cast<std::size_t>(a)] < term.parameters[static_cast<std::size_t>(b)];
    });
    for (std::size_t r = 0; r < order.size(); ++r) {
      Entry e;
      e.value = term.parameters[static_cast<std::size_t>(order[r])];
      e.fraction = order.size() > 1 ? static_cast<double>(r) / static_cast<double>(order.size() - 1) : 0.5;
      e.term = static_cast<int>(t);
      e.parameter = order[r];
      e.pinned = !selected[t] || !(e.value > minimum && e.value < maximum);
      entries.push_back(e);
    }
  }
  // Global order: by value; ties left foot first, so splitting a tie (kFree) widens overlaps.
  std::stable_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    if (a.value != b.value) return a.value < b.value;
    return a.fraction < b.fraction;
  });
  return entries;
}

// The variable's knot prototypes: its entries inside the universe, merged
// where they are one knot (shared partition: within tol; free: equal and pinned).
std::vector<Proto> MergeEntries(const std::vector<Entry>& entries, const BreakpointGroup& group, double minimum,
                                double maximum, double tol) {
  std::vector<Proto> protos;
  for (const Entry& e : entries) {
    if (!(e.value > minimum && e.value < maximum)) continue;  // at or beyond the universe: never moves
    const bool merge = !protos.empty() &&
                       (group.partition == PartitionMode::kShared ? Near(protos.back().value, e.value, tol)
                                                                  : (e.pinned && protos.back().pinned &&
                                                                     protos.back().value == e.value));
    if (!merge) {
      protos.emplace_back();
      protos.back().value = e.value;
    }
    protos.back().pinned = protos.back().pinned || e.pinned;
    protos.back().entries.push_back(e);
  }
  return protos;
}

void CheckSameBreakpoints(const std::vector<VariableView>& vars, const std::vector<std::vector<Proto>>& per_variable,
                          double tol, const std::string& where) {
  const VariableView& first = vars.front();
  for (std::size_t v = 1; v < vars.size(); ++v) {
    bool same = per_variable[v].size() == per_variable[0].size();
    for (std::size_t k = 0; same && k < per_variable[0].size(); ++k)
      same = Near(per_variable[v][k].value, per_variable[0][k].value, tol) &&
             per_variable[v][k].pinned == per_variable[0][k].pinned;
    if (!same)
      throw std::invalid_argument(where + ": variables '" + first.name + "' and '" + vars[v].name +
                                  "' share genes but their templates do not have the same breakpoints");
  }
}

}  // namespace

// The steps of AddBreakpointGroup that use Codec's private types: a nested
// class of Codec, defined here only.
struct Codec::BreakpointSteps {
  // The chain of the first variable's prototypes (each knot with the
  // parameters of every variable); a symmetric chain pairs each knot above
  // the centre with its mirror below. *first_gap_cap_out: the first knot's gap cap.
  static Chain BuildChain(const BreakpointGroup& group, const std::vector<VariableView>& vars,
                          const std::vector<std::vector<Proto>>& per_variable, double tol, const std::string& where,
                          double* first_gap_cap_out) {
    const VariableView& first = vars.front();
    const double minimum = first.minimum, maximum = first.maximum;
    const double width = maximum - minimum;
    auto refs_of = [&](std::size_t k, bool* pinned) {
      std::vector<ParamRef> refs;
      for (std::size_t v = 0; v < vars.size(); ++v) {
        const Proto& p = per_variable[v][k];
        *pinned = *pinned || p.pinned;
        for (const Entry& e : p.entries)
          refs.push_back({vars[v].output, vars[v].index, e.term, e.parameter, e.value});
      }
      return refs;
    };

    const std::vector<Proto>& protos = per_variable[0];
    Chain chain;
    chain.symmetric = group.symmetric;
    chain.center = minimum + 0.5 * width;
    const double spec_gap = group.min_gap_fraction * width;
    double first_gap_cap = spec_gap;
    if (!group.symmetric) {
      chain.start = minimum;
      for (std::size_t k = 0; k < protos.size(); ++k) {
        Knot knot;
        knot.template_value = protos[k].value;
        knot.params = refs_of(k, &knot.pinned);
        chain.knots.push_back(std::move(knot));
      }
    } else {
      const double s = chain.center;
      chain.start = s;
      std::vector<std::size_t> negative, positive;
      bool has_center = false;
      for (std::size_t k = 0; k < protos.size(); ++k) {
        if (Near(protos[k].value, s, tol)) {
          has_center = true;  // stays at the centre: pinned
        } else if (protos[k].value < s) {
          negative.push_back(k);
        } else {
          positive.push_back(k);
        }
      }
      std::reverse(negative.begin(), negative.end());  // from the centre outwards
      if (negative.size() != positive.size())
        throw std::invalid_argument(where + ": variable '" + first.name + "' is not symmetric around " + Num(s) +
                                    ": " + std::to_string(negative.size()) + " breakpoints below the centre, " +
                                    std::to_string(positive.size()) + " above");
      for (std::size_t j = 0; j < positive.size(); ++j) {
        const double up = protos[positive[j]].value - s, down = s - protos[negative[j]].value;
        if (!Near(up, down, tol))
          throw std::invalid_argument(where + ": variable '" + first.name + "' is not symmetric around " + Num(s) +
                                      ": breakpoint " + Num(protos[positive[j]].value) + " has no mirror (nearest " +
                                      Num(protos[negative[j]].value) + ")");
        Knot knot;
        knot.template_value = protos[positive[j]].value;
        knot.params = refs_of(positive[j], &knot.pinned);
        knot.mirrors = refs_of(negative[j], &knot.pinned);
        chain.knots.push_back(std::move(knot));
      }
      // Without a knot at the centre, the innermost pair is 2 x apart: half the gap each.
      if (!has_center) first_gap_cap = 0.5 * spec_gap;
    }
    *first_gap_cap_out = first_gap_cap;
    return chain;
  }

  // Gaps, bounds and the fixed upper limits (from the right).
  static void SetKnotLimits(Chain& chain, const BreakpointGroup& group, double width, double maximum,
                            double first_gap_cap) {
    const double spec_gap = group.min_gap_fraction * width;
    const std::size_t n = chain.knots.size();
    for (std::size_t k = 0; k < n; ++k) {
      Knot& knot = chain.knots[k];
      const double previous = k == 0 ? chain.start : chain.knots[k - 1].template_value;
      const double cap = k == 0 ? first_gap_cap : spec_gap;
      knot.gap = std::min(cap, 0.5 * (knot.template_value - previous));
      double high = 0.0;
      BoundsRange(group.bounds, knot.template_value, width, &knot.below, &high);
      knot.upper = std::min(high, maximum);
    }
    const double end_gap = n == 0 ? 0.0 : std::min(spec_gap, 0.5 * (maximum - chain.knots[n - 1].template_value));
    double next_upper = maximum, next_gap = end_gap;
    for (std::size_t k = n; k-- > 0;) {
      Knot& knot = chain.knots[k];
      knot.upper = knot.pinned ? knot.template_value : std::min(knot.upper, next_upper - next_gap);
      next_upper = knot.upper;
      next_gap = knot.gap;
    }
  }

  // Template positions and genes of the chain's free knots; then the chain
  // joins the codec's.
  static void AddKnotGenes(Codec& codec, Chain chain, const VariableView& first) {
    const std::size_t n = chain.knots.size();
    const int chain_index = static_cast<int>(codec.chains_.size());
    double previous = chain.start;
    for (std::size_t k = 0; k < n; ++k) {
      Knot& knot = chain.knots[k];
      if (!knot.pinned) {
        const double lower = std::max(knot.below, previous + knot.gap);
        const double position = knot.upper > lower ? (knot.template_value - lower) / (knot.upper - lower) : 0.5;
        knot.segment.knee_position = std::clamp(position, 0.0, 1.0);
        knot.segment.knee_gene = KneeGene(knot.segment.knee_position);
        knot.gene = static_cast<int>(codec.genes_.size());
        codec.genes_.push_back({GeneKind::kKnot, chain_index, static_cast<int>(k)});
        codec.template_genome_.push_back(knot.segment.knee_gene);
        std::vector<std::pair<int, int>> set;  // (term, parameter) of the first variable, in term order
        for (const ParamRef& p : knot.params)
          if (p.output == first.output && p.variable == first.index) set.emplace_back(p.term, p.parameter);
        std::sort(set.begin(), set.end());
        std::string name = first.name + ":";
        for (std::size_t j = 0; j < set.size(); ++j) {
          const Term& t = (*first.terms)[static_cast<std::size_t>(set[j].first)];
          name += std::string(j > 0 ? "=" : "") + t.name + "." + ParameterName(t.kind, set[j].second);
        }
        codec.names_.push_back(name);
      }
      previous = knot.template_value;
    }
    codec.chains_.push_back(std::move(chain));
  }

  // Scale genes: one per selected Gaussian/Bell term; mirrored terms share.
  static void AddScaleGenes(Codec& codec, const BreakpointGroup& group, const std::vector<VariableView>& vars,
                            const std::vector<bool>& selected, double tol, const std::string& where) {
    const VariableView& first = vars.front();
    const std::size_t term_count = selected.size();
    const Chain& c = codec.chains_.back();
    const double s = c.center;
    std::vector<int> gene_of_term(term_count, -1);
    auto center_of = [&](std::size_t t) { return (*first.terms)[t].parameters[0]; };
    auto scale_of = [&](std::size_t t) { return (*first.terms)[t].parameters[1]; };
    for (int pass = 0; pass < 2; ++pass) {
      for (std::size_t t = 0; t < term_count; ++t) {
        const Term& term = (*first.terms)[t];
        if (!selected[t] || (term.kind != TermKind::kGaussian && term.kind != TermKind::kBell)) continue;
        const bool mirrored_side = group.symmetric && center_of(t) < s && !Near(center_of(t), s, tol);
        if ((pass == 0) == mirrored_side) continue;
        int gene_scale = -1;
        if (mirrored_side) {
          for (std::size_t u = 0; u < term_count && gene_scale < 0; ++u)
            if (gene_of_term[u] >= 0 && (*first.terms)[u].kind == term.kind &&
                Near(center_of(u) - s, s - center_of(t), tol) && Near(scale_of(u), scale_of(t), tol))
              gene_scale = gene_of_term[u];
          if (gene_scale < 0)
            throw std::invalid_argument(where + ": variable '" + first.name + "' term '" + term.name +
                                        "' has no mirror term (same kind, mirrored centre, same " +
                                        ParameterName(term.kind, 1) + ") for the symmetric partition");
        } else {
          gene_scale = static_cast<int>(codec.scales_.size());
          ScaleGene sg;
          sg.template_value = scale_of(t);
          sg.log_ratio = std::log(group.scale_ratio);
          codec.scales_.push_back(sg);
          codec.genes_.push_back({GeneKind::kScale, -1, gene_scale});
          codec.template_genome_.push_back(0.5);
          codec.names_.push_back(first.name + ":" + term.name + "." + ParameterName(term.kind, 1));
        }
        gene_of_term[t] = gene_scale;
        for (const VariableView& v : vars)
          codec.scales_[static_cast<std::size_t>(gene_scale)].params.push_back(
              {v.output, v.index, static_cast<int>(t), 1, (*v.terms)[t].parameters[1]});
      }
    }
  }
};

void Codec::AddBreakpointGroup(int group_index) {
  const BreakpointGroup& group = spec_.breakpoints[static_cast<std::size_t>(group_index)];
  const std::string where = "breakpoints[" + std::to_string(group_index) + "]";
  const std::vector<VariableView> vars = GroupVariables(template_, group, where);
  const VariableView& first = vars.front();
  const double minimum = first.minimum, maximum = first.maximum;
  const double width = maximum - minimum;
  const std::vector<bool> selected = SelectedTerms(group, first, where);
  const double tol = 1e-9 * width;
  // Sorted knot prototypes of each variable of the group.
  std::vector<std::vector<Proto>> per_variable;
  for (const VariableView& v : vars) {
    per_variable.push_back(MergeEntries(KnotEntries(v, selected, minimum, maximum, where), group, minimum, maximum, tol));
  }
  CheckSameBreakpoints(vars, per_variable, tol, where);
  double first_gap_cap = 0.0;
  Chain chain = BreakpointSteps::BuildChain(group, vars, per_variable, tol, where, &first_gap_cap);
  BreakpointSteps::SetKnotLimits(chain, group, width, maximum, first_gap_cap);
  BreakpointSteps::AddKnotGenes(*this, std::move(chain), first);
  if (!group.tune_scale) return;
  BreakpointSteps::AddScaleGenes(*this, group, vars, selected, tol, where);
}

void Codec::AddConstantGroup(int group_index) {
  const ConstantGroup& group = spec_.constants[static_cast<std::size_t>(group_index)];
  const std::string where = "constants[" + std::to_string(group_index) + "]";
  int output = -1;  // (a local search: the codec needs nothing of engine.cpp but Validate in tests)
  for (std::size_t i = 0; i < template_.outputs.size(); ++i)
    if (template_.outputs[i].name == group.output) output = static_cast<int>(i);
  if (output < 0) {
    std::string known;
    for (const auto& v : template_.outputs) known += (known.empty() ? "" : ", ") + v.name;
    throw std::invalid_argument(where + ": unknown output variable '" + group.output + "' (outputs: " + known + ")");
  }
  const OutputVariable& var = template_.outputs[static_cast<std::size_t>(output)];
  std::vector<std::size_t> chosen;
  if (group.terms.empty()) {
    for (std::size_t t = 0; t < var.terms.size(); ++t)
      if (var.terms[t].kind == TermKind::kConstant) chosen.push_back(t);
    if (chosen.empty())
      throw std::invalid_argument(where + ": output '" + var.name + "' has no Constant terms to tune");
  }
  for (const std::string& name : group.terms) {
    std::size_t t = 0;
    while (t < var.terms.size() && var.terms[t].name != name) ++t;
    if (t == var.terms.size())
      throw std::invalid_argument(where + ": output '" + var.name + "' has no term '" + name + "'");
    if (var.terms[t].kind != TermKind::kConstant)
      throw std::invalid_argument(where + ": output '" + var.name + "' term '" + name + "' is a " +
                                  KindName(var.terms[t].kind) + ", not a Constant");
    chosen.push_back(t);
  }
  const double width = var.maximum - var.minimum;
  for (std::size_t t : chosen) {
    const Term& term = var.terms[t];
    if (term.parameters.empty() || !std::isfinite(term.parameters[0]))
      throw std::invalid_argument(where + ": output '" + var.name + "' term '" + term.name +
                                  "' has no finite constant value");
    const double value = term.parameters[0];
    ConstantGene cg;
    cg.param = {true, output, static_cast<int>(t), 0, value};
    BoundsRange(group.bounds, value, std::isfinite(width) ? width : 0.0, &cg.lower, &cg.upper);
    if (group.clip_to_universe) {
      cg.lower = std::max(cg.lower, std::min(value, var.minimum));
      cg.upper = std::min(cg.upper, std::max(value, var.maximum));
    }
    const double position = cg.upper > cg.lower ? (value - cg.lower) / (cg.upper - cg.lower) : 0.5;
    cg.segment.knee_position = std::clamp(position, 0.0, 1.0);
    cg.segment.knee_gene = KneeGene(cg.segment.knee_position);
    genes_.push_back({GeneKind::kConstant, -1, static_cast<int>(constants_.size())});
    template_genome_.push_back(cg.segment.knee_gene);
    names_.push_back(var.name + ":" + term.name);
    constants_.push_back(cg);
  }
}

std::pair<std::vector<double>, std::vector<double>> Codec::bounds() const {
  return {std::vector<double>(genes_.size(), 0.0), std::vector<double>(genes_.size(), 1.0)};
}

double Codec::GeneValue(const double* genome, int gene) const {
  const double g = genome[gene];
  if (std::isnan(g)) return template_genome_[static_cast<std::size_t>(gene)];
  return std::clamp(g, 0.0, 1.0);
}

Engine Codec::Decode(const double* genome) const {
  Engine out = template_;
  DecodeInto(genome, out);
  return out;
}

Engine Codec::Decode(const std::vector<double>& genome) const {
  if (genome.size() != genes_.size())
    throw std::invalid_argument("Codec::Decode: genome has " + std::to_string(genome.size()) +
                                " genes, the codec expects " + std::to_string(genes_.size()));
  return Decode(genome.data());
}

namespace {
bool SameStructure(const Engine& a, const Engine& b) {
  if (a.inputs.size() != b.inputs.size() || a.outputs.size() != b.outputs.size()) return false;
  auto same_terms = [](const std::vector<Term>& x, const std::vector<Term>& y) {
    if (x.size() != y.size()) return false;
    for (std::size_t t = 0; t < x.size(); ++t)
      if (x[t].kind != y[t].kind || x[t].parameters.size() != y[t].parameters.size()) return false;
    return true;
  };
  for (std::size_t i = 0; i < a.inputs.size(); ++i)
    if (!same_terms(a.inputs[i].terms, b.inputs[i].terms)) return false;
  for (std::size_t i = 0; i < a.outputs.size(); ++i)
    if (!same_terms(a.outputs[i].terms, b.outputs[i].terms)) return false;
  return true;
}
}  // namespace

void Codec::DecodeInto(const double* genome, Engine& out) const {
  if (!SameStructure(out, template_)) out = template_;
  auto write = [&](const ParamRef& p, double v) {
    TermOf(out, p.output, p.variable, p.term).parameters[static_cast<std::size_t>(p.parameter)] = v;
  };
  for (const Chain& chain : chains_) {
    double previous = chain.start;
    double previous_template = chain.start;
    for (const Knot& knot : chain.knots) {
      double x = knot.template_value;
      if (!knot.pinned) {
        const double g = GeneValue(genome, knot.gene);
        if (!(g == knot.segment.knee_gene && previous == previous_template)) {
          const double lower = std::max(knot.below, previous + knot.gap);
          x = MapSegment(g, knot.segment.knee_gene, knot.segment.knee_position, lower, knot.upper);
        }
      }
      // At its template value every parameter gets its own stored number (bit-exact round trip).
      const bool at_template = x == knot.template_value;
      for (const ParamRef& p : knot.params) write(p, at_template ? p.template_value : x);
      for (const ParamRef& p : knot.mirrors)
        write(p, at_template ? p.template_value : 2.0 * chain.center - x);
      previous = x;
      previous_template = knot.template_value;
    }
  }
  for (std::size_t i = 0; i < genes_.size(); ++i) {
    const Gene& gene = genes_[i];
    if (gene.kind == GeneKind::kScale) {
      const ScaleGene& sg = scales_[static_cast<std::size_t>(gene.index)];
      const double g = GeneValue(genome, static_cast<int>(i));
      const double x = g == 0.5 ? sg.template_value : sg.template_value * std::exp(sg.log_ratio * (2.0 * g - 1.0));
      for (const ParamRef& p : sg.params) write(p, g == 0.5 ? p.template_value : x);
    } else if (gene.kind == GeneKind::kConstant) {
      const ConstantGene& cg = constants_[static_cast<std::size_t>(gene.index)];
      const double g = GeneValue(genome, static_cast<int>(i));
      write(cg.param, g == cg.segment.knee_gene
                          ? cg.param.template_value
                          : MapSegment(g, cg.segment.knee_gene, cg.segment.knee_position, cg.lower, cg.upper));
    }
  }
}

std::vector<double> Codec::Encode(const Engine& engine) const {
  if (!SameStructure(engine, template_))
    throw std::invalid_argument("Codec::Encode: the engine '" + engine.name +
                                "' does not have the template's structure (variables, terms, kinds, parameter counts)");
  auto read = [&](const ParamRef& p) {
    return TermOf(engine, p.output, p.variable, p.term).parameters[static_cast<std::size_t>(p.parameter)];
  };
  std::vector<double> genome(genes_.size(), 0.5);
  for (const Chain& chain : chains_) {
    double previous = chain.start;  // as Decode will see it
    double previous_template = chain.start;
    for (const Knot& knot : chain.knots) {
      double x = knot.template_value;
      if (!knot.pinned) {
        const double value = read(knot.params.front());
        const double lower = std::max(knot.below, previous + knot.gap);
        double g;
        if (value == knot.template_value && previous == previous_template) {
          g = knot.segment.knee_gene;
        } else {
          g = UnmapSegment(value, knot.segment.knee_gene, knot.segment.knee_position, lower, knot.upper);
        }
        genome[static_cast<std::size_t>(knot.gene)] = g;
        x = (g == knot.segment.knee_gene && previous == previous_template)
                ? knot.template_value
                : MapSegment(g, knot.segment.knee_gene, knot.segment.knee_position, lower, knot.upper);
      }
      previous = x;
      previous_template = knot.template_value;
    }
  }
  for (std::size_t i = 0; i < genes_.size(); ++i) {
    const Gene& gene = genes_[i];
    if (gene.kind == GeneKind::kScale) {
      const ScaleGene& sg = scales_[static_cast<std::size_t>(gene.index)];
      const double x = read(sg.params.front());
      double g = 0.5;
      if (x != sg.template_value) g = x > 0.0 ? 0.5 + std::log(x / sg.template_value) / (2.0 * sg.log_ratio) : 0.0;
      genome[i] = std::isnan(g) ? 0.5 : std::clamp(g, 0.0, 1.0);
    } else if (gene.kind == GeneKind::kConstant) {
      const ConstantGene& cg = constants_[static_cast<std::size_t>(gene.index)];
      const double x = read(cg.param);
      genome[i] = x == cg.param.template_value
                      ? cg.segment.knee_gene
                      : UnmapSegment(x, cg.segment.knee_gene, cg.segment.knee_position, cg.lower, cg.upper);
    }
  }
  return genome;
}

}  // namespace flctune::core
