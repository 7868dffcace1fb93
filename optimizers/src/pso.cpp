#include "flctune/optimizers/pso.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "flctune/base/schema.hpp"
#include "common.hpp"
#include "flctune/base/random.hpp"

namespace flctune::opt {

namespace {
using internal::Str;
constexpr double kInf = std::numeric_limits<double>::infinity();

nlohmann::json OptionsToJson(const PsoOptions& o) {
  return {{"swarm_size", o.swarm_size},
          {"variant", ToString(o.variant)},
          {"chi", EncodeDouble(o.chi)},
          {"c1", EncodeDouble(o.c1)},
          {"c2", EncodeDouble(o.c2)},
          {"inertia_start", EncodeDouble(o.inertia_start)},
          {"inertia_end", EncodeDouble(o.inertia_end)},
          {"inertia_generations", o.inertia_generations},
          {"topology", ToString(o.topology)},
          {"ring_radius", o.ring_radius},
          {"max_velocity_fraction", EncodeDouble(o.max_velocity_fraction)},
          {"seed", o.seed}};
}

PsoOptions OptionsFromJson(const nlohmann::json& j) {
  using namespace internal;
  const std::string owner = "PsoState.options";
  PsoOptions o;
  o.swarm_size = Get<int>(j, "swarm_size", owner);
  const auto variant = PsoVariantFromString(Get<std::string>(j, "variant", owner));
  if (!variant) throw std::invalid_argument(owner + ".variant: expected 'constriction' or 'inertia'");
  o.variant = *variant;
  o.chi = GetDouble(j, "chi", owner);
  o.c1 = GetDouble(j, "c1", owner);
  o.c2 = GetDouble(j, "c2", owner);
  o.inertia_start = GetDouble(j, "inertia_start", owner);
  o.inertia_end = GetDouble(j, "inertia_end", owner);
  o.inertia_generations = Get<int>(j, "inertia_generations", owner);
  const auto topology = TopologyFromString(Get<std::string>(j, "topology", owner));
  if (!topology) throw std::invalid_argument(owner + ".topology: expected 'gbest' or 'ring'");
  o.topology = *topology;
  o.ring_radius = Get<int>(j, "ring_radius", owner);
  o.max_velocity_fraction = GetDouble(j, "max_velocity_fraction", owner);
  o.seed = Get<std::uint64_t>(j, "seed", owner);
  return o;
}
}  // namespace

std::string ToString(PsoVariant v) { return v == PsoVariant::kConstriction ? "constriction" : "inertia"; }
std::optional<PsoVariant> PsoVariantFromString(const std::string& s) {
  if (s == "constriction") return PsoVariant::kConstriction;
  if (s == "inertia") return PsoVariant::kInertia;
  return std::nullopt;
}
std::string ToString(Topology t) { return t == Topology::kGlobalBest ? "gbest" : "ring"; }
std::optional<Topology> TopologyFromString(const std::string& s) {
  if (s == "gbest") return Topology::kGlobalBest;
  if (s == "ring") return Topology::kRing;
  return std::nullopt;
}

const base::Schema<PsoOptions>& PsoOptionsSchema() {
  using P = PsoOptions;
  using namespace base;
  static const Schema<P> s{
      "optimizer.pso",
      "PsoOptions",
      {Integer<P>("swarm_size", &P::swarm_size, AtLeast(2), "particles"),
       Choice<P, PsoVariant>("variant", &P::variant,
                             {{ToString(PsoVariant::kConstriction), PsoVariant::kConstriction},
                              {ToString(PsoVariant::kInertia), PsoVariant::kInertia}},
                             "velocity update: Clerc's constriction or an inertia weight schedule"),
       Number<P>("chi", &P::chi, "", Above(0).AtMost(1), "constriction factor (constriction)"),
       Number<P>("c1", &P::c1, "", AtLeast(0).Finite(), "cognitive acceleration"),
       Number<P>("c2", &P::c2, "", AtLeast(0).Finite(), "social acceleration"),
       Number<P>("inertia_start", &P::inertia_start, "", Between(0, 1.2), "inertia weight at generation 0 (inertia)"),
       Number<P>("inertia_end", &P::inertia_end, "", Between(0, 1.2), "inertia weight from inertia_generations on"),
       Integer<P>("inertia_generations", &P::inertia_generations, AtLeast(1),
                  "generations over which w goes from inertia_start to inertia_end"),
       Choice<P, Topology>("topology", &P::topology,
                           {{ToString(Topology::kGlobalBest), Topology::kGlobalBest},
                            {ToString(Topology::kRing), Topology::kRing}},
                           "who informs a particle: the whole swarm or its ring neighbours"),
       IntegerRule<P>("ring_radius", &P::ring_radius, "in [1, swarm_size / 2] (ring)",
                      [](const P& o) -> std::optional<std::string> {
                        if (o.topology != Topology::kRing || (o.ring_radius >= 1 && 2 * o.ring_radius <= o.swarm_size)) {
                          return std::nullopt;
                        }
                        return "in [1, swarm_size / 2 = " + std::to_string(o.swarm_size / 2) + "]";
                      },
                      "neighbours on each side (ring)"),
       Number<P>("max_velocity_fraction", &P::max_velocity_fraction, "", Above(0).AtMost(1),
                 "velocity clamp as a fraction of each box width")},
      {}};
  return s;
}

std::optional<std::string> Validate(const PsoOptions& o) { return PsoOptionsSchema().Validate(o); }

Specs PsoSpecs() { return Specs{true, false, true, true}; }

PsoState PsoState::Start(const Bounds& bounds, const PsoOptions& options, const Batch& initial) {
  if (auto error = Validate(options)) throw std::invalid_argument(*error);
  if (auto error = Validate(bounds)) throw std::invalid_argument(*error);
  if (initial.size() > static_cast<std::size_t>(options.swarm_size)) {
    throw std::invalid_argument("PsoState::Start: " + std::to_string(initial.size()) +
                                " initial positions for swarm_size " + std::to_string(options.swarm_size));
  }
  for (std::size_t i = 0; i < initial.size(); ++i) {
    if (!bounds.Contains(initial[i])) {
      throw std::invalid_argument("PsoState::Start: initial position " + std::to_string(i) +
                                  " has the wrong length or lies outside the bounds");
    }
  }
  PsoState s;
  s.options_ = options;
  s.bounds_ = bounds;
  s.initial_ = initial;
  s.progress_.best_f = kInf;
  s.slots_.resize(static_cast<std::size_t>(options.swarm_size));
  for (std::size_t i = 0; i < s.slots_.size(); ++i) s.slots_[i] = i;
  return s;
}

void PsoState::Move() {
  const std::size_t n = static_cast<std::size_t>(options_.swarm_size);
  const std::size_t dim = bounds_.dimension();
  const std::uint64_t g = static_cast<std::uint64_t>(progress_.generation + 1);
  next_x_.resize(n);
  next_v_.resize(n);
  if (progress_.generation < 0) {
    for (std::size_t i = 0; i < n; ++i) {
      Stream s({options_.seed, Purpose::kInitialPopulation, 0, i, 0});
      Genome& x = next_x_[i];
      Genome& v = next_v_[i];
      x.resize(dim);
      v.resize(dim);
      for (std::size_t d = 0; d < dim; ++d) {
        const double lo = bounds_.lower[d], w = bounds_.upper[d] - bounds_.lower[d];
        const double random_x = lo + w * s.Uniform();
        const double u = lo + w * s.Uniform();
        x[d] = i < initial_.size() ? initial_[i][d] : random_x;  // same draws either way
        v[d] = 0.5 * (u - x[d]);
      }
    }
    return;
  }
  // Neighbourhood bests from the previous generation's personal bests.
  neighbour_best_.resize(n);
  if (options_.topology == Topology::kGlobalBest) {
    std::size_t best = 0;
    for (std::size_t j = 1; j < n; ++j) {
      if (pf_[j] < pf_[best]) best = j;
    }
    std::fill(neighbour_best_.begin(), neighbour_best_.end(), best);
  } else {
    const long r = options_.ring_radius;
    for (std::size_t i = 0; i < n; ++i) {
      std::size_t best = i;
      for (long k = -r; k <= r; ++k) {
        const std::size_t j = static_cast<std::size_t>((static_cast<long>(i) + k + static_cast<long>(n)) %
                                                       static_cast<long>(n));
        if (pf_[j] < pf_[best]) best = j;
      }
      neighbour_best_[i] = best;
    }
  }
  const bool constriction = options_.variant == PsoVariant::kConstriction;
  double w = options_.inertia_end;
  if (!constriction && progress_.generation + 1 <= options_.inertia_generations) {
    const double t = static_cast<double>(progress_.generation + 1) / static_cast<double>(options_.inertia_generations);
    w = options_.inertia_start + (options_.inertia_end - options_.inertia_start) * t;
  }
  for (std::size_t i = 0; i < n; ++i) {
    Stream s({options_.seed, Purpose::kOptimizer, g, i, 0});
    const Genome& x = x_[i];
    const Genome& p = p_[i];
    const Genome& l = p_[neighbour_best_[i]];
    Genome& nx = next_x_[i];
    Genome& nv = next_v_[i];
    nx.resize(dim);
    nv.resize(dim);
    for (std::size_t d = 0; d < dim; ++d) {
      const double r1 = s.Uniform(), r2 = s.Uniform();
      const double pull = options_.c1 * r1 * (p[d] - x[d]) + options_.c2 * r2 * (l[d] - x[d]);
      double v = constriction ? options_.chi * (v_[i][d] + pull) : w * v_[i][d] + pull;
      const double vmax = options_.max_velocity_fraction * (bounds_.upper[d] - bounds_.lower[d]);
      v = std::clamp(v, -vmax, vmax);
      double y = x[d] + v;
      if (y < bounds_.lower[d]) {
        y = bounds_.lower[d];
        v = 0.0;
      } else if (y > bounds_.upper[d]) {
        y = bounds_.upper[d];
        v = 0.0;
      }
      nx[d] = y;
      nv[d] = v;
    }
  }
}

const Batch& PsoState::Ask() {
  if (!has_pending_) {
    Move();
    has_pending_ = true;
  }
  return next_x_;
}

GenerationRecord PsoState::Tell(const std::vector<double>& fitness, double elapsed_s) {
  if (!has_pending_) throw std::logic_error("PsoState::Tell called without a pending Ask()");
  if (fitness.size() != next_x_.size()) {
    throw std::invalid_argument("PsoState::Tell: " + std::to_string(fitness.size()) + " values for a swarm of " +
                                std::to_string(next_x_.size()));
  }
  const bool first = progress_.generation < 0;
  x_.swap(next_x_);
  v_.swap(next_v_);
  f_.resize(x_.size());
  if (first) {
    p_.resize(x_.size());
    pf_.assign(x_.size(), kInf);
  }
  for (std::size_t i = 0; i < fitness.size(); ++i) {
    double f = fitness[i];
    if (!std::isfinite(f)) {
      f = kInf;
      ++progress_.nonfinite;
    }
    f_[i] = f;
    if (first || f < pf_[i]) {
      p_[i] = x_[i];
      pf_[i] = f;
    }
    if (f < progress_.best_f || progress_.best_x.empty()) {
      progress_.best_f = f;
      progress_.best_x = x_[i];
    }
  }
  progress_.evaluations += fitness.size();
  has_pending_ = false;
  return internal::CloseGeneration(progress_, x_, f_, bounds_, elapsed_s);
}

bool PsoState::Inject(const Genome& x, double f, std::uint64_t evaluations) {
  if (!bounds_.Contains(x)) throw std::invalid_argument("PsoState::Inject: genome outside the bounds or wrong length");
  if (!started()) throw std::logic_error("PsoState::Inject before the initial swarm was told");
  if (!std::isfinite(f)) f = kInf;
  has_pending_ = false;
  const std::size_t worst = internal::Rank(pf_).back();
  const bool replaced = f < pf_[worst];
  if (replaced) {
    p_[worst] = x;
    pf_[worst] = f;
    x_[worst] = x;
    f_[worst] = f;
    std::fill(v_[worst].begin(), v_[worst].end(), 0.0);
  }
  internal::AfterInject(progress_, x, f, evaluations, x_, f_, bounds_);
  return replaced;
}

std::vector<std::pair<Genome, double>> PsoState::Best(int k) const {
  return internal::BestOf(p_, pf_, k);
}

nlohmann::json PsoState::ToJson(std::size_t history_from) const {
  nlohmann::json j;
  internal::StateHeaderToJson(j, kFormat, bounds_);
  internal::ProgressToJson(j, progress_, history_from);
  j["options"] = OptionsToJson(options_);
  j["positions"] = EncodeMatrix(x_);
  j["velocities"] = EncodeMatrix(v_);
  j["fitness"] = EncodeDoubles(f_);
  j["personal_best"] = EncodeMatrix(p_);
  j["personal_best_f"] = EncodeDoubles(pf_);
  j["initial"] = EncodeMatrix(initial_);
  return j;
}

PsoState PsoState::FromJson(const nlohmann::json& j, const std::vector<GenerationRecord>& earlier) {
  using namespace internal;
  const std::string owner = "PsoState";
  const Bounds bounds = StateHeaderFromJson(j, kFormat, owner);
  const PsoOptions options = OptionsFromJson(Field(j, "options", owner));
  PsoState s = Start(bounds, options, DecodeMatrix(Field(j, "initial", owner), "PsoState.initial"));
  s.progress_ = ProgressFromJson(j, owner, earlier);
  s.x_ = DecodeMatrix(Field(j, "positions", owner), "PsoState.positions");
  s.v_ = DecodeMatrix(Field(j, "velocities", owner), "PsoState.velocities");
  s.f_ = DecodeDoubles(Field(j, "fitness", owner), "PsoState.fitness");
  s.p_ = DecodeMatrix(Field(j, "personal_best", owner), "PsoState.personal_best");
  s.pf_ = DecodeDoubles(Field(j, "personal_best_f", owner), "PsoState.personal_best_f");
  if (s.started()) {
    const std::size_t n = static_cast<std::size_t>(options.swarm_size);
    if (s.x_.size() != n || s.v_.size() != n || s.f_.size() != n || s.p_.size() != n || s.pf_.size() != n) {
      throw std::invalid_argument("PsoState: swarm arrays differ from options.swarm_size = " + std::to_string(n));
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!bounds.Contains(s.x_[i]) || !bounds.Contains(s.p_[i]) || s.v_[i].size() != bounds.dimension()) {
        throw std::invalid_argument("PsoState: particle " + std::to_string(i) + " outside the bounds or wrong length");
      }
    }
  }
  return s;
}

bool operator==(const PsoState& a, const PsoState& b) {
  auto same_m = [](const Batch& x, const Batch& y) {
    if (x.size() != y.size()) return false;
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (!internal::SameBits(x[i], y[i])) return false;
    }
    return true;
  };
  return internal::SameProgress(a.progress_, b.progress_) && same_m(a.x_, b.x_) && same_m(a.v_, b.v_) &&
         same_m(a.p_, b.p_) && internal::SameBits(a.f_, b.f_) && internal::SameBits(a.pf_, b.pf_) &&
         OptionsToJson(a.options_) == OptionsToJson(b.options_);
}

Summary Run(Problem& problem, PsoState& state, const StoppingOptions& stopping, const Observer& observer) {
  return internal::Drive<PsoState>(problem, state, stopping, observer, "pso");
}

Summary Run(Problem& problem, const PsoOptions& options, const StoppingOptions& stopping, const Observer& observer) {
  if (auto error = Validate(options)) {
    Summary s;
    s.method = "pso";
    s.seed = options.seed;
    s.message = *error;
    return s;
  }
  PsoState state = PsoState::Start(problem.bounds(), options);
  return Run(problem, state, stopping, observer);
}

}  // namespace flctune::opt
