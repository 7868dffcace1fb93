#include "flctune/optimizers/nsga2.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "flctune/base/schema.hpp"
#include "common.hpp"
#include "flctune/base/random.hpp"
#include "flctune/optimizers/checkpoint.hpp"
#include "variation.hpp"

namespace flctune::opt {

namespace {
using internal::Chance;
using internal::Str;

constexpr double kInf = std::numeric_limits<double>::infinity();
// Stream index of a generation's two tournament permutations (above every pair index).
constexpr std::uint64_t kShuffleIndex = std::uint64_t{1} << 40;

nlohmann::json OptionsToJson(const Nsga2Options& o) {
  return {{"population_size", o.population_size},
          {"objectives", o.objectives},
          {"crossover_rate", EncodeDouble(o.crossover_rate)},
          {"sbx_eta", EncodeDouble(o.sbx_eta)},
          {"sbx_variable_rate", EncodeDouble(o.sbx_variable_rate)},
          {"mutation_rate", EncodeDouble(o.mutation_rate)},
          {"mutation_eta", EncodeDouble(o.mutation_eta)},
          {"seed", o.seed}};
}

Nsga2Options OptionsFromJson(const nlohmann::json& j) {
  using namespace internal;
  const std::string owner = "Nsga2State.options";
  Nsga2Options o;
  o.population_size = Get<int>(j, "population_size", owner);
  o.objectives = Get<int>(j, "objectives", owner);
  o.crossover_rate = GetDouble(j, "crossover_rate", owner);
  o.sbx_eta = GetDouble(j, "sbx_eta", owner);
  o.sbx_variable_rate = GetDouble(j, "sbx_variable_rate", owner);
  o.mutation_rate = GetDouble(j, "mutation_rate", owner);
  o.mutation_eta = GetDouble(j, "mutation_eta", owner);
  o.seed = Get<std::uint64_t>(j, "seed", owner);
  return o;
}

// Objective 0 of each member (the single-objective view: records, Best).
std::vector<double> FirstObjective(const std::vector<ObjectiveVector>& objectives) {
  std::vector<double> f(objectives.size());
  for (std::size_t i = 0; i < f.size(); ++i) f[i] = objectives[i][0];
  return f;
}

// The members of `points` that survive into a population of n: whole
// fronts while they fit, then the most crowded-apart of the next front.
std::vector<std::size_t> Survivors(const std::vector<ObjectiveVector>& points, const std::vector<double>& violations,
                                   std::size_t n) {
  std::vector<std::size_t> out;
  for (const std::vector<std::size_t>& front : NonDominatedSort(points, violations)) {
    if (out.size() + front.size() <= n) {
      out.insert(out.end(), front.begin(), front.end());
      if (out.size() == n) break;
      continue;
    }
    const std::vector<double> distance = CrowdingDistance(points, front);
    std::vector<std::size_t> order(front.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return distance[a] > distance[b]; });
    for (std::size_t i = 0; out.size() < n; ++i) out.push_back(front[order[i]]);
    break;
  }
  return out;
}
}  // namespace

const base::Schema<Nsga2Options>& Nsga2OptionsSchema() {
  using N = Nsga2Options;
  using namespace base;
  static const Schema<N> s{
      "optimizer.nsga2",
      "Nsga2Options",
      {IntegerRule<N>("population_size", &N::population_size, "a multiple of 4",
                      [](const N& o) -> std::optional<std::string> {
                        if (o.population_size >= 4 && o.population_size % 4 == 0) return std::nullopt;
                        return std::string("a multiple of 4");
                      },
                      "individuals per generation"),
       Number<N>("crossover_rate", &N::crossover_rate, "", Between(0, 1), "probability that a pair is recombined by SBX"),
       Number<N>("sbx_eta", &N::sbx_eta, "", Above(0).Finite(), "SBX distribution index"),
       Number<N>("sbx_variable_rate", &N::sbx_variable_rate, "", Between(0, 1),
                 "probability that SBX touches each variable of a recombined pair"),
       Number<N>("mutation_rate", &N::mutation_rate, "", AtMostR(1).Note("<= 0 means 1/n"),
                 "per-variable mutation probability"),
       Number<N>("mutation_eta", &N::mutation_eta, "", Above(0).Finite(), "polynomial mutation distribution index")},
      {}};
  return s;
}

std::optional<std::string> Validate(const Nsga2Options& o) {
  if (o.objectives < 1) return "Nsga2Options::objectives = " + std::to_string(o.objectives) + "; must be >= 1";
  return Nsga2OptionsSchema().Validate(o);
}

bool ConstrainedDominates(const ObjectiveVector& a, double violation_a, const ObjectiveVector& b,
                          double violation_b) {
  if (violation_a != violation_b) return violation_a < violation_b;
  bool better = false;
  for (std::size_t j = 0; j < a.size(); ++j) {
    if (a[j] > b[j]) return false;
    if (a[j] < b[j]) better = true;
  }
  return better;
}

std::vector<std::vector<std::size_t>> NonDominatedSort(const std::vector<ObjectiveVector>& points,
                                                       const std::vector<double>& violations) {
  const std::size_t n = points.size();
  if (!violations.empty() && violations.size() != n) {
    throw std::invalid_argument("NonDominatedSort: " + std::to_string(violations.size()) + " violations for " +
                                std::to_string(n) + " points");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (points[i].size() != points[0].size()) throw std::invalid_argument("NonDominatedSort: ragged points");
    for (double v : points[i]) {
      if (std::isnan(v)) throw std::invalid_argument("NonDominatedSort: NaN in point " + std::to_string(i));
    }
    if (!violations.empty() && std::isnan(violations[i])) {
      throw std::invalid_argument("NonDominatedSort: NaN violation of point " + std::to_string(i));
    }
  }
  auto violation = [&](std::size_t i) { return violations.empty() ? 0.0 : violations[i]; };
  std::vector<std::vector<std::size_t>> dominated(n);  // S_p: the points p dominates
  std::vector<std::size_t> count(n, 0);                // n_p: how many dominate p
  for (std::size_t p = 0; p < n; ++p) {
    for (std::size_t q = p + 1; q < n; ++q) {
      if (ConstrainedDominates(points[p], violation(p), points[q], violation(q))) {
        dominated[p].push_back(q);
        ++count[q];
      } else if (ConstrainedDominates(points[q], violation(q), points[p], violation(p))) {
        dominated[q].push_back(p);
        ++count[p];
      }
    }
  }
  std::vector<std::vector<std::size_t>> fronts;
  std::vector<std::size_t> current;
  for (std::size_t p = 0; p < n; ++p) {
    if (count[p] == 0) current.push_back(p);
  }
  while (!current.empty()) {
    std::vector<std::size_t> next;
    for (std::size_t p : current) {
      for (std::size_t q : dominated[p]) {
        if (--count[q] == 0) next.push_back(q);
      }
    }
    std::sort(next.begin(), next.end());
    fronts.push_back(std::move(current));
    current = std::move(next);
  }
  return fronts;
}

std::vector<double> CrowdingDistance(const std::vector<ObjectiveVector>& points, const std::vector<std::size_t>& front) {
  const std::size_t n = front.size();
  std::vector<double> distance(n, 0.0);
  if (n == 0) return distance;
  const std::size_t m = points[front[0]].size();
  std::vector<std::size_t> order(n);
  for (std::size_t j = 0; j < m; ++j) {
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return points[front[a]][j] < points[front[b]][j]; });
    distance[order.front()] = kInf;
    distance[order.back()] = kInf;
    const double range = points[front[order.back()]][j] - points[front[order.front()]][j];
    if (!(range > 0) || !std::isfinite(range)) continue;
    for (std::size_t i = 1; i + 1 < n; ++i) {
      const double gap = points[front[order[i + 1]]][j] - points[front[order[i - 1]]][j];
      if (std::isfinite(gap)) distance[order[i]] += gap / range;
    }
  }
  return distance;
}

Nsga2State Nsga2State::Start(const Bounds& bounds, const Nsga2Options& options, const Batch& initial) {
  if (auto error = Validate(options)) throw std::invalid_argument(*error);
  if (auto error = Validate(bounds)) throw std::invalid_argument(*error);
  if (initial.size() > static_cast<std::size_t>(options.population_size)) {
    throw std::invalid_argument("Nsga2State::Start: " + std::to_string(initial.size()) +
                                " initial genomes for population_size " + std::to_string(options.population_size));
  }
  for (std::size_t i = 0; i < initial.size(); ++i) {
    if (!bounds.Contains(initial[i])) {
      throw std::invalid_argument("Nsga2State::Start: initial genome " + std::to_string(i) +
                                  " has the wrong length or lies outside the bounds");
    }
  }
  Nsga2State s;
  s.options_ = options;
  s.bounds_ = bounds;
  s.initial_ = initial;
  s.progress_.best_f = kInf;
  return s;
}

void Nsga2State::RankPopulation() {
  const std::size_t n = population_.size();
  rank_.assign(n, 0);
  crowding_.assign(n, 0.0);
  const std::vector<std::vector<std::size_t>> fronts = NonDominatedSort(objectives_, violations_);
  for (std::size_t r = 0; r < fronts.size(); ++r) {
    const std::vector<double> d = CrowdingDistance(objectives_, fronts[r]);
    for (std::size_t i = 0; i < fronts[r].size(); ++i) {
      rank_[fronts[r][i]] = static_cast<int>(r);
      crowding_[fronts[r][i]] = d[i];
    }
  }
}

void Nsga2State::MakeOffspring() {
  const int n_pop = options_.population_size;
  const std::size_t dim = bounds_.dimension();
  pending_.resize(static_cast<std::size_t>(n_pop));
  pending_slots_.resize(static_cast<std::size_t>(n_pop));
  if (progress_.generation < 0) {
    for (int i = 0; i < n_pop; ++i) {
      const std::size_t slot = static_cast<std::size_t>(i);
      if (slot < initial_.size()) {
        pending_[slot] = initial_[slot];
      } else {
        internal::UniformGenome(
            bounds_, Stream({options_.seed, Purpose::kInitialPopulation, 0, static_cast<std::uint64_t>(i), 0}),
            pending_[slot]);
      }
      pending_slots_[slot] = slot;
    }
    return;
  }
  const std::uint64_t g = static_cast<std::uint64_t>(progress_.generation + 1);
  const double pm = options_.mutation_rate > 0 ? options_.mutation_rate : 1.0 / static_cast<double>(dim);
  // Deb's tournaments: two random permutations of P; pair k takes the
  // winners of entries (4j, 4j+1) and (4j+2, 4j+3) of permutation k / (N/4),
  // j = k % (N/4), so every member enters exactly two tournaments per permutation.
  std::vector<std::size_t> shuffled[2];
  for (std::uint64_t p = 0; p < 2; ++p) {
    std::vector<std::size_t>& order = shuffled[p];
    order.resize(static_cast<std::size_t>(n_pop));
    std::iota(order.begin(), order.end(), std::size_t{0});
    Stream s({options_.seed, Purpose::kOptimizer, g, kShuffleIndex, p});
    for (std::size_t i = order.size() - 1; i > 0; --i) std::swap(order[i], order[s.UniformInt(static_cast<std::uint32_t>(i + 1))]);
  }
  auto tournament = [&](std::size_t a, std::size_t b, Stream& s) {
    if (rank_[a] != rank_[b]) return rank_[a] < rank_[b] ? a : b;
    if (crowding_[a] != crowding_[b]) return crowding_[a] > crowding_[b] ? a : b;
    return (s.NextU32() & 1u) ? a : b;
  };
  const int quarter = n_pop / 4;
  for (int k = 0; 2 * k < n_pop; ++k) {
    Stream s({options_.seed, Purpose::kOptimizer, g, static_cast<std::uint64_t>(k), 0});
    const std::vector<std::size_t>& order = shuffled[k / quarter];
    const std::size_t j = static_cast<std::size_t>(4 * (k % quarter));
    const std::size_t a = tournament(order[j], order[j + 1], s), b = tournament(order[j + 2], order[j + 3], s);
    Genome& c1 = pending_[static_cast<std::size_t>(2 * k)];
    Genome& c2 = pending_[static_cast<std::size_t>(2 * k + 1)];
    c1 = population_[a];
    c2 = population_[b];
    if (Chance(s, options_.crossover_rate)) {
      for (std::size_t d = 0; d < dim; ++d) {
        if (Chance(s, options_.sbx_variable_rate)) {
          internal::SbxVariable(c1[d], c2[d], bounds_.lower[d], bounds_.upper[d], options_.sbx_eta, s);
        }
      }
    }
    for (Genome* c : {&c1, &c2}) {
      for (std::size_t d = 0; d < dim; ++d) {
        if (Chance(s, pm)) {
          (*c)[d] = internal::PolynomialMutation((*c)[d], bounds_.lower[d], bounds_.upper[d], options_.mutation_eta, s);
        }
      }
    }
  }
  for (int i = 0; i < n_pop; ++i) pending_slots_[static_cast<std::size_t>(i)] = static_cast<std::uint64_t>(n_pop + i);
}

const Batch& Nsga2State::Ask() {
  if (!has_pending_) {
    MakeOffspring();
    has_pending_ = true;
  }
  return pending_;
}

GenerationRecord Nsga2State::Tell(const std::vector<double>& objectives, double elapsed_s) {
  return TellWithViolations(objectives, {}, elapsed_s);
}

GenerationRecord Nsga2State::TellWithViolations(const std::vector<double>& objectives,
                                                const std::vector<double>& violations, double elapsed_s) {
  if (!has_pending_) throw std::logic_error("Nsga2State::Tell called without a pending Ask()");
  const std::size_t m = static_cast<std::size_t>(options_.objectives);
  if (objectives.size() != pending_.size() * m) {
    throw std::invalid_argument("Nsga2State::Tell: " + std::to_string(objectives.size()) + " values for a batch of " +
                                std::to_string(pending_.size()) + " genomes with " + std::to_string(m) +
                                " objectives");
  }
  if (!violations.empty() && violations.size() != pending_.size()) {
    throw std::invalid_argument("Nsga2State::TellWithViolations: " + std::to_string(violations.size()) +
                                " violations for a batch of " + std::to_string(pending_.size()));
  }
  std::vector<ObjectiveVector> told(pending_.size());
  std::vector<double> told_violation(pending_.size(), 0.0);
  for (std::size_t i = 0; i < pending_.size(); ++i) {
    told[i].assign(objectives.begin() + static_cast<std::ptrdiff_t>(i * m),
                   objectives.begin() + static_cast<std::ptrdiff_t>((i + 1) * m));
    double v = violations.empty() ? 0.0 : violations[i];
    bool finite = std::isfinite(v) && v >= 0.0;
    for (double x : told[i]) finite = finite && std::isfinite(x);
    if (!finite) {
      ++progress_.nonfinite;
      told[i].assign(m, kInf);
      v = kInf;
    }
    told_violation[i] = v;
    if (v == 0.0 && (told[i][0] < progress_.best_f || progress_.best_x.empty())) {
      progress_.best_f = told[i][0];
      progress_.best_x = pending_[i];
    }
  }
  progress_.evaluations += pending_.size();
  if (progress_.generation < 0) {
    population_ = pending_;
    objectives_ = std::move(told);
    violations_ = std::move(told_violation);
  } else {
    Batch pool = population_;
    pool.insert(pool.end(), pending_.begin(), pending_.end());
    std::vector<ObjectiveVector> pool_f = objectives_;
    pool_f.insert(pool_f.end(), told.begin(), told.end());
    std::vector<double> pool_v = violations_;
    pool_v.insert(pool_v.end(), told_violation.begin(), told_violation.end());
    std::vector<std::size_t> keep =
        Survivors(pool_f, pool_v, static_cast<std::size_t>(options_.population_size));
    std::sort(keep.begin(), keep.end());  // survivors keep their order in R: slots stay deterministic
    population_.clear();
    objectives_.clear();
    violations_.clear();
    for (std::size_t i : keep) {
      population_.push_back(std::move(pool[i]));
      objectives_.push_back(std::move(pool_f[i]));
      violations_.push_back(pool_v[i]);
    }
  }
  has_pending_ = false;
  RankPopulation();
  return internal::CloseGeneration(progress_, population_, FirstObjective(objectives_), bounds_, elapsed_s);
}

bool Nsga2State::Inject(const Genome& x, double f, std::uint64_t evaluations) {
  if (!bounds_.Contains(x)) throw std::invalid_argument("Nsga2State::Inject: genome outside the bounds or wrong length");
  if (!started()) throw std::logic_error("Nsga2State::Inject before the initial population was told");
  has_pending_ = false;
  if (options_.objectives != 1) {
    progress_.evaluations += evaluations;
    progress_.history.back().evaluations = progress_.evaluations;
    return false;
  }
  if (!std::isfinite(f)) f = kInf;
  std::vector<std::size_t> order(population_.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (violations_[a] != violations_[b]) return violations_[a] < violations_[b];
    return objectives_[a][0] < objectives_[b][0];
  });
  const std::size_t last = order.back();
  const bool replaced = f < objectives_[last][0] || violations_[last] > 0.0;
  if (replaced) {
    population_[last] = x;
    objectives_[last] = {f};
    violations_[last] = std::isfinite(f) ? 0.0 : kInf;
    RankPopulation();
  }
  internal::AfterInject(progress_, x, f, evaluations, population_, FirstObjective(objectives_), bounds_);
  return replaced;
}

std::vector<std::pair<Genome, double>> Nsga2State::Best(int k) const {
  std::vector<std::size_t> order(population_.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (violations_[a] != violations_[b]) return violations_[a] < violations_[b];
    if (rank_[a] != rank_[b]) return rank_[a] < rank_[b];
    return objectives_[a][0] < objectives_[b][0];
  });
  std::vector<std::pair<Genome, double>> out;
  for (std::size_t i = 0; i < order.size() && static_cast<int>(i) < k; ++i) {
    out.emplace_back(population_[order[i]], objectives_[order[i]][0]);
  }
  return out;
}

std::vector<std::pair<Genome, ObjectiveVector>> Nsga2State::Front() const {
  std::vector<std::size_t> members;
  for (std::size_t i = 0; i < population_.size(); ++i) {
    if (rank_[i] != 0 || violations_[i] != 0.0) continue;
    bool duplicate = false;
    for (std::size_t j : members) duplicate = duplicate || internal::SameBits(population_[i], population_[j]);
    if (!duplicate) members.push_back(i);
  }
  std::stable_sort(members.begin(), members.end(),
                   [&](std::size_t a, std::size_t b) { return objectives_[a] < objectives_[b]; });
  std::vector<std::pair<Genome, ObjectiveVector>> out;
  for (std::size_t i : members) out.emplace_back(population_[i], objectives_[i]);
  return out;
}

nlohmann::json Nsga2State::ToJson(std::size_t history_from) const {
  nlohmann::json j;
  internal::StateHeaderToJson(j, kFormat, bounds_);
  internal::ProgressToJson(j, progress_, history_from);
  j["options"] = OptionsToJson(options_);
  j["population"] = EncodeMatrix(population_);
  j["objectives"] = EncodeMatrix(objectives_);
  j["violations"] = EncodeDoubles(violations_);
  j["initial"] = EncodeMatrix(initial_);
  return j;
}

Nsga2State Nsga2State::FromJson(const nlohmann::json& j, const std::vector<GenerationRecord>& earlier) {
  using namespace internal;
  const std::string owner = "Nsga2State";
  const Bounds bounds = StateHeaderFromJson(j, kFormat, owner);
  const Nsga2Options options = OptionsFromJson(Field(j, "options", owner));
  Nsga2State s = Start(bounds, options, DecodeMatrix(Field(j, "initial", owner), "Nsga2State.initial"));
  s.progress_ = ProgressFromJson(j, owner, earlier);
  s.population_ = DecodeMatrix(Field(j, "population", owner), "Nsga2State.population");
  s.objectives_ = DecodeMatrix(Field(j, "objectives", owner), "Nsga2State.objectives");
  s.violations_ = DecodeDoubles(Field(j, "violations", owner), "Nsga2State.violations");
  if (s.started()) {
    const std::size_t n = static_cast<std::size_t>(options.population_size);
    if (s.population_.size() != n || s.objectives_.size() != n || s.violations_.size() != n) {
      throw std::invalid_argument("Nsga2State: population/objectives/violations size differs from "
                                  "options.population_size = " + std::to_string(n));
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!bounds.Contains(s.population_[i])) {
        throw std::invalid_argument("Nsga2State: population[" + std::to_string(i) + "] outside the bounds");
      }
      if (s.objectives_[i].size() != static_cast<std::size_t>(options.objectives)) {
        throw std::invalid_argument("Nsga2State: objectives[" + std::to_string(i) + "] has " +
                                    std::to_string(s.objectives_[i].size()) + " values for " +
                                    std::to_string(options.objectives) + " objectives");
      }
      for (double v : s.objectives_[i]) {
        if (std::isnan(v)) throw std::invalid_argument("Nsga2State: NaN in objectives[" + std::to_string(i) + "]");
      }
      if (!(s.violations_[i] >= 0.0)) {
        throw std::invalid_argument("Nsga2State: violations[" + std::to_string(i) + "] must be >= 0");
      }
    }
    s.RankPopulation();
  }
  return s;
}

bool operator==(const Nsga2State& a, const Nsga2State& b) {
  if (!internal::SameProgress(a.progress_, b.progress_) || a.population_.size() != b.population_.size() ||
      a.objectives_.size() != b.objectives_.size() || !internal::SameBits(a.violations_, b.violations_) ||
      OptionsToJson(a.options_) != OptionsToJson(b.options_)) {
    return false;
  }
  for (std::size_t i = 0; i < a.population_.size(); ++i) {
    if (!internal::SameBits(a.population_[i], b.population_[i]) ||
        !internal::SameBits(a.objectives_[i], b.objectives_[i])) {
      return false;
    }
  }
  return true;
}

Summary RunNsga2(const MultiObjectiveFunction& function, Nsga2State& state, const StoppingOptions& stopping,
                 const Observer& observer) {
  // The scalar driver, on a Problem whose values are the objectives: the
  // state is told through a thin adapter that keeps the batch's full result.
  struct Adapter {
    Nsga2State& state;
    MultiObjectiveResult last;
    const Batch& Ask() { return state.Ask(); }
    const std::vector<std::uint64_t>& AskSlots() const { return state.AskSlots(); }
    GenerationRecord Tell(const std::vector<double>&, double elapsed_s) {
      return state.TellWithViolations(last.objectives, last.violations, elapsed_s);
    }
    int generation() const { return state.generation(); }
    bool started() const { return state.started(); }
    const Genome& best_x() const { return state.best_x(); }
    double best_f() const { return state.best_f(); }
    std::uint64_t evaluations() const { return state.evaluations(); }
    std::uint64_t nonfinite_evaluations() const { return state.nonfinite_evaluations(); }
    const std::vector<GenerationRecord>& history() const { return state.history(); }
    const Bounds& bounds() const { return state.bounds(); }
    double elapsed_s() const { return state.elapsed_s(); }
    std::uint64_t seed() const { return state.seed(); }
  } adapter{state, {}};
  struct Objectives {
    Bounds box;
    const MultiObjectiveFunction* function;
    MultiObjectiveResult* last;
    Bounds bounds() const { return box; }
    std::vector<double> fitness(const Batch& batch, const BatchContext& context) const {
      *last = (*function)(batch, context);
      return std::vector<double>(batch.size(), 0.0);
    }
  };
  Problem problem(Objectives{state.bounds(), &function, &adapter.last}, "nsga2 objectives");
  return internal::Drive(problem, adapter, stopping, observer, "nsga2");
}

}  // namespace flctune::opt
