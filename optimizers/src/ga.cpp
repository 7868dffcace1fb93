#include "flctune/optimizers/ga.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "common.hpp"
#include "variation.hpp"
#include "flctune/base/random.hpp"
#include "flctune/base/schema.hpp"

namespace flctune::opt {

namespace {
using internal::Chance;
using internal::PolynomialMutation;
using internal::SbxVariable;
using internal::UniformGenome;

constexpr double kInf = std::numeric_limits<double>::infinity();

int Immigrants(const GaOptions& o) {
  return static_cast<int>(std::lround(o.cull_fraction * o.population_size));
}

nlohmann::json OptionsToJson(const GaOptions& o) {
  return {{"population_size", o.population_size},
          {"tournament_size", o.tournament_size},
          {"crossover_rate", EncodeDouble(o.crossover_rate)},
          {"sbx_eta", EncodeDouble(o.sbx_eta)},
          {"sbx_variable_rate", EncodeDouble(o.sbx_variable_rate)},
          {"mutation_rate", EncodeDouble(o.mutation_rate)},
          {"mutation_eta", EncodeDouble(o.mutation_eta)},
          {"elites", o.elites},
          {"cull_fraction", EncodeDouble(o.cull_fraction)},
          {"reevaluate_elites", o.reevaluate_elites},
          {"seed", o.seed}};
}

GaOptions OptionsFromJson(const nlohmann::json& j) {
  using namespace internal;
  const std::string owner = "GaState.options";
  GaOptions o;
  o.population_size = Get<int>(j, "population_size", owner);
  o.tournament_size = Get<int>(j, "tournament_size", owner);
  o.crossover_rate = GetDouble(j, "crossover_rate", owner);
  o.sbx_eta = GetDouble(j, "sbx_eta", owner);
  o.sbx_variable_rate = GetDouble(j, "sbx_variable_rate", owner);
  o.mutation_rate = GetDouble(j, "mutation_rate", owner);
  o.mutation_eta = GetDouble(j, "mutation_eta", owner);
  o.elites = Get<int>(j, "elites", owner);
  o.cull_fraction = GetDouble(j, "cull_fraction", owner);
  o.reevaluate_elites = Get<bool>(j, "reevaluate_elites", owner);
  o.seed = Get<std::uint64_t>(j, "seed", owner);
  return o;
}
}  // namespace

const base::Schema<GaOptions>& GaOptionsSchema() {
  using G = GaOptions;
  using namespace base;
  static const Schema<G> s{
      "optimizer.ga",
      "GaOptions",
      {Integer<G>("population_size", &G::population_size, AtLeast(4), "individuals per generation"),
       IntegerRule<G>("tournament_size", &G::tournament_size, "in [1, population_size]",
                      [](const G& o) -> std::optional<std::string> {
                        if (o.tournament_size >= 1 && o.tournament_size <= o.population_size) return std::nullopt;
                        return "in [1, population_size = " + std::to_string(o.population_size) + "]";
                      },
                      "contestants per tournament, drawn with replacement"),
       Number<G>("crossover_rate", &G::crossover_rate, "", Between(0, 1), "probability that a pair is recombined by SBX"),
       Number<G>("sbx_eta", &G::sbx_eta, "", Above(0).Finite(), "SBX distribution index: large = children near parents"),
       Number<G>("sbx_variable_rate", &G::sbx_variable_rate, "", Between(0, 1),
                 "probability that SBX touches each variable of a recombined pair"),
       Number<G>("mutation_rate", &G::mutation_rate, "", AtMostR(1).Note("<= 0 means 1/n"),
                 "per-variable mutation probability"),
       Number<G>("mutation_eta", &G::mutation_eta, "", Above(0).Finite(), "polynomial mutation distribution index"),
       IntegerRule<G>("elites", &G::elites, "in [0, population_size - immigrants - 2]",
                      [](const G& o) -> std::optional<std::string> {
                        if (o.elites >= 0 && o.elites + Immigrants(o) <= o.population_size - 2) return std::nullopt;
                        return ">= 0 and leave at least 2 children (population_size " + std::to_string(o.population_size) +
                               " - immigrants " + std::to_string(Immigrants(o)) + " - elites >= 2)";
                      },
                      "best individuals copied unchanged to the next generation"),
       Number<G>("cull_fraction", &G::cull_fraction, "", Between(0, 0.5),
                 "fraction replaced each generation by uniform random immigrants"),
       Flag<G>("reevaluate_elites", &G::reevaluate_elites, "re-evaluate the elites every generation (noisy fitness)")},
      {}};
  return s;
}

std::optional<std::string> Validate(const GaOptions& o) { return GaOptionsSchema().Validate(o); }

Specs GaSpecs() { return Specs{true, false, true, true}; }

GaState GaState::Start(const Bounds& bounds, const GaOptions& options, const Batch& initial) {
  if (auto error = Validate(options)) throw std::invalid_argument(*error);
  if (auto error = Validate(bounds)) throw std::invalid_argument(*error);
  if (initial.size() > static_cast<std::size_t>(options.population_size)) {
    throw std::invalid_argument("GaState::Start: " + std::to_string(initial.size()) +
                                " initial genomes for population_size " + std::to_string(options.population_size));
  }
  for (std::size_t i = 0; i < initial.size(); ++i) {
    if (!bounds.Contains(initial[i])) {
      throw std::invalid_argument("GaState::Start: initial genome " + std::to_string(i) +
                                  " has the wrong length or lies outside the bounds");
    }
  }
  GaState s;
  s.options_ = options;
  s.bounds_ = bounds;
  s.initial_ = initial;
  s.progress_.best_f = kInf;
  return s;
}

void GaState::MakeOffspring() {
  const int n_pop = options_.population_size;
  const std::size_t dim = bounds_.dimension();
  const std::uint64_t g = static_cast<std::uint64_t>(progress_.generation + 1);
  next_population_.resize(static_cast<std::size_t>(n_pop));
  next_fitness_.assign(static_cast<std::size_t>(n_pop), kInf);
  if (progress_.generation < 0) {
    for (int i = 0; i < n_pop; ++i) {
      if (static_cast<std::size_t>(i) < initial_.size()) {
        next_population_[static_cast<std::size_t>(i)] = initial_[static_cast<std::size_t>(i)];
      } else {
        UniformGenome(bounds_, Stream({options_.seed, Purpose::kInitialPopulation, 0, static_cast<std::uint64_t>(i), 0}),
                      next_population_[static_cast<std::size_t>(i)]);
      }
    }
    pending_ = next_population_;
    pending_slots_.resize(static_cast<std::size_t>(n_pop));
    for (int i = 0; i < n_pop; ++i) pending_slots_[static_cast<std::size_t>(i)] = static_cast<std::uint64_t>(i);
    return;
  }
  const std::vector<std::size_t> rank = internal::Rank(fitness_);
  const int elites = options_.elites;
  const int immigrants = Immigrants(options_);
  const int children = n_pop - elites - immigrants;
  for (int e = 0; e < elites; ++e) {
    next_population_[static_cast<std::size_t>(e)] = population_[rank[static_cast<std::size_t>(e)]];
    next_fitness_[static_cast<std::size_t>(e)] = fitness_[rank[static_cast<std::size_t>(e)]];
  }
  const double pm = options_.mutation_rate > 0 ? options_.mutation_rate : 1.0 / static_cast<double>(dim);
  auto tournament = [&](Stream& s) {
    std::size_t best = s.UniformInt(static_cast<std::uint32_t>(n_pop));
    for (int t = 1; t < options_.tournament_size; ++t) {
      const std::size_t c = s.UniformInt(static_cast<std::uint32_t>(n_pop));
      if (fitness_[c] < fitness_[best] || (fitness_[c] == fitness_[best] && c < best)) best = c;
    }
    return best;
  };
  for (int k = 0; 2 * k < children; ++k) {
    Stream s({options_.seed, Purpose::kOptimizer, g, static_cast<std::uint64_t>(k), 0});
    const std::size_t a = tournament(s), b = tournament(s);
    const std::size_t slot1 = static_cast<std::size_t>(elites + 2 * k);
    const bool has_second = 2 * k + 1 < children;
    // The second child is computed even when it has no slot, so a pair's
    // draws do not depend on the population parity.
    Genome& c1 = next_population_[slot1];
    c1 = population_[a];
    Genome c2_local;
    Genome& c2 = has_second ? next_population_[slot1 + 1] : c2_local;
    c2 = population_[b];
    if (Chance(s, options_.crossover_rate)) {
      for (std::size_t d = 0; d < dim; ++d) {
        if (Chance(s, options_.sbx_variable_rate)) {
          SbxVariable(c1[d], c2[d], bounds_.lower[d], bounds_.upper[d], options_.sbx_eta, s);
        }
      }
    }
    for (Genome* c : {&c1, &c2}) {
      for (std::size_t d = 0; d < dim; ++d) {
        if (Chance(s, pm)) {
          (*c)[d] = PolynomialMutation((*c)[d], bounds_.lower[d], bounds_.upper[d], options_.mutation_eta, s);
        }
      }
    }
  }
  for (int i = 0; i < immigrants; ++i) {
    UniformGenome(bounds_, Stream({options_.seed, Purpose::kInitialPopulation, g, static_cast<std::uint64_t>(i), 0}),
                  next_population_[static_cast<std::size_t>(elites + children + i)]);
  }
  const int first = options_.reevaluate_elites ? 0 : elites;
  pending_.resize(static_cast<std::size_t>(n_pop - first));
  pending_slots_.resize(pending_.size());
  for (int i = first; i < n_pop; ++i) {
    pending_[static_cast<std::size_t>(i - first)] = next_population_[static_cast<std::size_t>(i)];
    pending_slots_[static_cast<std::size_t>(i - first)] = static_cast<std::uint64_t>(i);
  }
}

const Batch& GaState::Ask() {
  if (!has_pending_) {
    MakeOffspring();
    has_pending_ = true;
  }
  return pending_;
}

GenerationRecord GaState::Tell(const std::vector<double>& fitness, double elapsed_s) {
  if (!has_pending_) throw std::logic_error("GaState::Tell called without a pending Ask()");
  if (fitness.size() != pending_.size()) {
    throw std::invalid_argument("GaState::Tell: " + std::to_string(fitness.size()) + " values for a batch of " +
                                std::to_string(pending_.size()));
  }
  for (std::size_t i = 0; i < fitness.size(); ++i) {
    double f = fitness[i];
    if (!std::isfinite(f)) {
      f = kInf;
      ++progress_.nonfinite;
    }
    const std::size_t slot = static_cast<std::size_t>(pending_slots_[i]);
    next_fitness_[slot] = f;
    if (f < progress_.best_f || progress_.best_x.empty()) {
      progress_.best_f = f;
      progress_.best_x = pending_[i];
    }
  }
  progress_.evaluations += fitness.size();
  population_.swap(next_population_);
  fitness_.swap(next_fitness_);
  has_pending_ = false;
  return internal::CloseGeneration(progress_, population_, fitness_, bounds_, elapsed_s);
}

bool GaState::Inject(const Genome& x, double f, std::uint64_t evaluations) {
  if (!bounds_.Contains(x)) throw std::invalid_argument("GaState::Inject: genome outside the bounds or wrong length");
  if (!started()) throw std::logic_error("GaState::Inject before the initial population was told");
  if (!std::isfinite(f)) f = kInf;
  has_pending_ = false;
  const std::size_t worst = internal::Rank(fitness_).back();
  const bool replaced = f < fitness_[worst];
  if (replaced) {
    population_[worst] = x;
    fitness_[worst] = f;
  }
  internal::AfterInject(progress_, x, f, evaluations, population_, fitness_, bounds_);
  return replaced;
}

std::vector<std::pair<Genome, double>> GaState::Best(int k) const {
  return internal::BestOf(population_, fitness_, k);
}

nlohmann::json GaState::ToJson(std::size_t history_from) const {
  nlohmann::json j;
  internal::StateHeaderToJson(j, kFormat, bounds_);
  internal::ProgressToJson(j, progress_, history_from);
  j["options"] = OptionsToJson(options_);
  j["population"] = EncodeMatrix(population_);
  j["fitness"] = EncodeDoubles(fitness_);
  j["initial"] = EncodeMatrix(initial_);
  return j;
}

GaState GaState::FromJson(const nlohmann::json& j, const std::vector<GenerationRecord>& earlier) {
  using namespace internal;
  const std::string owner = "GaState";
  const Bounds bounds = StateHeaderFromJson(j, kFormat, owner);
  const GaOptions options = OptionsFromJson(Field(j, "options", owner));
  GaState s = Start(bounds, options, DecodeMatrix(Field(j, "initial", owner), "GaState.initial"));
  s.progress_ = ProgressFromJson(j, owner, earlier);
  s.population_ = DecodeMatrix(Field(j, "population", owner), "GaState.population");
  s.fitness_ = DecodeDoubles(Field(j, "fitness", owner), "GaState.fitness");
  const std::size_t n = static_cast<std::size_t>(options.population_size);
  if (s.started()) {
    if (s.population_.size() != n || s.fitness_.size() != n) {
      throw std::invalid_argument("GaState: population/fitness size differs from options.population_size = " +
                                  std::to_string(n));
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!bounds.Contains(s.population_[i])) {
        throw std::invalid_argument("GaState: population[" + std::to_string(i) + "] outside the bounds");
      }
    }
  }
  return s;
}

bool operator==(const GaState& a, const GaState& b) {
  if (!internal::SameProgress(a.progress_, b.progress_) || a.population_.size() != b.population_.size() ||
      !internal::SameBits(a.fitness_, b.fitness_) || OptionsToJson(a.options_) != OptionsToJson(b.options_)) {
    return false;
  }
  for (std::size_t i = 0; i < a.population_.size(); ++i) {
    if (!internal::SameBits(a.population_[i], b.population_[i])) return false;
  }
  return true;
}

Summary Run(Problem& problem, GaState& state, const StoppingOptions& stopping, const Observer& observer) {
  return internal::Drive<GaState>(problem, state, stopping, observer, "ga");
}

Summary Run(Problem& problem, const GaOptions& options, const StoppingOptions& stopping, const Observer& observer) {
  if (auto error = Validate(options)) {
    Summary s;
    s.method = "ga";
    s.seed = options.seed;
    s.message = *error;
    return s;
  }
  GaState state = GaState::Start(problem.bounds(), options);
  return Run(problem, state, stopping, observer);
}

}  // namespace flctune::opt
