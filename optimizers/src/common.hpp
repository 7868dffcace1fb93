// Private helpers shared by the GA and PSO: ranking, per-generation
// statistics, stopping checks and the generic ask/evaluate/tell driver.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <functional>
#include <numeric>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "flctune/base/json_integer.hpp"

#include "flctune/optimizers/checkpoint.hpp"
#include "flctune/optimizers/problem.hpp"
#include "flctune/optimizers/types.hpp"

namespace flctune::opt::internal {

// Indices sorted by (f, index): deterministic with ties and +inf.
inline std::vector<std::size_t> Rank(const std::vector<double>& f) {
  std::vector<std::size_t> order(f.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return f[a] < f[b]; });
  return order;
}

// The k best points by fitness (ties in index order), with their fitness.
inline std::vector<std::pair<Genome, double>> BestOf(const Batch& points, const std::vector<double>& f, int k) {
  const std::vector<std::size_t> rank = Rank(f);
  std::vector<std::pair<Genome, double>> out;
  for (std::size_t i = 0; i < rank.size() && static_cast<int>(i) < k; ++i) out.emplace_back(points[rank[i]], f[rank[i]]);
  return out;
}

// Fills mean/std over finite values and the normalised diversity.
inline void PopulationStats(const Batch& pop, const std::vector<double>& f, const Bounds& bounds,
                            GenerationRecord& r) {
  double sum = 0.0, sum2 = 0.0;
  std::size_t finite = 0;
  for (double v : f) {
    if (std::isfinite(v)) {
      sum += v;
      ++finite;
    }
  }
  const double mean = finite ? sum / static_cast<double>(finite) : std::numeric_limits<double>::infinity();
  for (double v : f) {
    if (std::isfinite(v)) sum2 += (v - mean) * (v - mean);
  }
  r.mean_f = mean;
  r.std_f = finite ? std::sqrt(sum2 / static_cast<double>(finite)) : 0.0;
  const std::size_t n = bounds.dimension();
  std::vector<double> centroid(n, 0.0);
  for (const auto& x : pop) {
    for (std::size_t d = 0; d < n; ++d) centroid[d] += x[d];
  }
  for (double& c : centroid) c /= static_cast<double>(pop.size());
  double diversity = 0.0;
  for (const auto& x : pop) {
    double s = 0.0;
    for (std::size_t d = 0; d < n; ++d) {
      const double w = bounds.upper[d] - bounds.lower[d];
      if (w > 0) s += ((x[d] - centroid[d]) / w) * ((x[d] - centroid[d]) / w);
    }
    diversity += std::sqrt(s);
  }
  r.diversity = diversity / static_cast<double>(pop.size());
}

// Shortest of 15 or 17 significant digits that reads back as v (so 0.6
// prints "0.6", and a printed value is still exact).
inline std::string Str(double v) {
  for (int precision : {15, 17}) {
    std::ostringstream os;
    os.precision(precision);
    os << v;
    if (precision == 17 || std::stod(os.str()) == v) return os.str();
  }
  return {};
}

// The stopping rule that holds after the last record, if any.
inline std::optional<std::pair<Termination, std::string>> CheckStop(const std::vector<GenerationRecord>& history,
                                                                    const StoppingOptions& s) {
  if (history.empty()) return std::nullopt;
  const GenerationRecord& last = history.back();
  if (last.best_f <= s.target_f) {
    return std::make_pair(Termination::kConverged,
                          "best_f " + Str(last.best_f) + " <= target_f " + Str(s.target_f));
  }
  if (s.stagnation_generations > 0 && static_cast<int>(history.size()) > s.stagnation_generations) {
    const GenerationRecord& then = history[history.size() - 1 - static_cast<std::size_t>(s.stagnation_generations)];
    if (!(then.best_f - last.best_f > s.stagnation_tolerance)) {
      return std::make_pair(Termination::kStagnation,
                            "best_f improved by " + Str(then.best_f - last.best_f) + " <= " +
                                Str(s.stagnation_tolerance) + " in the last " +
                                std::to_string(s.stagnation_generations) + " generations");
    }
  }
  if (last.generation >= s.max_generations) {
    return std::make_pair(Termination::kMaxGenerations,
                          "reached max_generations = " + std::to_string(s.max_generations));
  }
  if (s.max_wall_time_s > 0 && last.elapsed_s >= s.max_wall_time_s) {
    return std::make_pair(Termination::kMaxWallTime, "elapsed " + Str(last.elapsed_s) + " s >= max_wall_time_s " +
                                                         Str(s.max_wall_time_s));
  }
  return std::nullopt;
}

nlohmann::json RecordsToJson(const std::vector<GenerationRecord>& records);
std::vector<GenerationRecord> RecordsFromJson(const nlohmann::json& j);
bool SameRecords(const std::vector<GenerationRecord>& a, const std::vector<GenerationRecord>& b);

// The parts every state's JSON shares: "format", "version" (1), "bounds",
// and the RunProgress fields ("generation", "best_x", "best_f",
// "evaluations", "nonfinite_evaluations", "history").
void StateHeaderToJson(nlohmann::json& j, const char* format, const Bounds& bounds);
// Checks "format" and "version" and returns the bounds; throws
// std::invalid_argument naming `owner` and the field.
Bounds StateHeaderFromJson(const nlohmann::json& j, const char* format, const std::string& owner);
// history_from > 0: "history_from" and the records from that index on.
void ProgressToJson(nlohmann::json& j, const RunProgress& p, std::size_t history_from = 0);
// With "history_from" = k, `earlier` must hold the k records left out.
RunProgress ProgressFromJson(const nlohmann::json& j, const std::string& owner,
                             const std::vector<GenerationRecord>& earlier = {});
// Equal counters, best point (NaN equal to NaN) and records (elapsed_s aside).
bool SameProgress(const RunProgress& a, const RunProgress& b);
// Equal lengths and values, NaN equal to NaN.
bool SameBits(const std::vector<double>& a, const std::vector<double>& b);

// Reads a required field, naming it in the error.
inline const nlohmann::json& Field(const nlohmann::json& j, const char* name, const std::string& owner) {
  if (!j.is_object() || !j.contains(name)) throw std::invalid_argument(owner + ": missing field '" + name + "'");
  return j.at(name);
}
template <class T>
struct IsIntegerVector : std::false_type {};
template <class I>
struct IsIntegerVector<std::vector<I>> : std::bool_constant<std::is_integral_v<I> && !std::is_same_v<I, bool>> {};
// Integers through JsonInteger: nlohmann's get<int>() of a stored float is a
// static_cast, undefined behaviour when it does not fit (base/json_integer.hpp).
template <class T>
T Get(const nlohmann::json& j, const char* name, const std::string& owner) {
  const nlohmann::json& v = Field(j, name, owner);
  try {
    if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
      return JsonInteger<T>(v);
    } else if constexpr (IsIntegerVector<T>::value) {
      return JsonIntegers<typename T::value_type>(v);
    } else {
      return v.get<T>();
    }
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(owner + ": field '" + name + "': " + e.what());
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(owner + ": field '" + name + "': " + e.what());
  }
}
inline double GetDouble(const nlohmann::json& j, const char* name, const std::string& owner) {
  const nlohmann::json& v = Field(j, name, owner);
  if (v.is_string()) return DecodeDouble(v.get<std::string>(), owner + "." + name);
  if (v.is_number()) return v.get<double>();
  throw std::invalid_argument(owner + ": field '" + name + "' must be a number or hex-float string");
}

// The record of the generation just told, appended to p.history (p's
// generation advanced by one; counters already updated by the caller).
inline GenerationRecord CloseGeneration(RunProgress& p, const Batch& population, const std::vector<double>& fitness,
                                        const Bounds& bounds, double elapsed_s) {
  ++p.generation;
  GenerationRecord r;
  r.generation = p.generation;
  r.best_f = p.best_f;
  r.evaluations = p.evaluations;
  r.nonfinite_evaluations = p.nonfinite;
  r.elapsed_s = elapsed_s;
  PopulationStats(population, fitness, bounds, r);
  p.history.push_back(r);
  return r;
}

// After an Inject of (x, f) found with `evaluations` evaluations: the
// counters, the best point and the last record (statistics of the
// population as it now is).
inline void AfterInject(RunProgress& p, const Genome& x, double f, std::uint64_t evaluations, const Batch& population,
                        const std::vector<double>& fitness, const Bounds& bounds) {
  p.evaluations += evaluations;
  if (f < p.best_f) {
    p.best_f = f;
    p.best_x = x;
  }
  GenerationRecord& r = p.history.back();
  r.best_f = p.best_f;
  r.evaluations = p.evaluations;
  PopulationStats(population, fitness, bounds, r);
}

// Hooks a memetic driver uses between generations (may Inject into the state).
template <class State>
using AfterTell = std::function<void(State&, Problem&)>;

// Turns this process's wish to stop (nothing = go on) into the decision all
// cooperating processes take: the termination of the lowest-numbered island
// that wants to stop, and that island's number. Islands agree through it so
// that every rank ends at the same generation with the same termination.
using Agreement = std::function<std::optional<std::pair<Termination, int>>(std::optional<Termination>)>;

template <class State>
struct DriveHooks {
  AfterTell<State> after_tell;  // after each Tell(), before the observer; empty = none
  Agreement agree;              // empty = this process decides alone
};

// Ask -> evaluate -> tell until a stopping rule holds.
template <class State>
Summary Drive(Problem& problem, State& state, const StoppingOptions& stopping, const Observer& observer,
              const std::string& method, const DriveHooks<State>& hooks = {}) {
  Summary summary;
  summary.method = method;
  summary.seed = state.seed();
  const auto t0 = std::chrono::steady_clock::now();
  const double base_elapsed = state.elapsed_s();
  auto elapsed = [&] {
    return base_elapsed + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  auto finish = [&](Termination t, std::string message) {
    summary.termination = t;
    summary.message = std::move(message);
    summary.best_x = state.best_x();
    summary.best_f = state.started() ? state.best_f() : std::numeric_limits<double>::infinity();
    summary.evaluations = state.evaluations();
    summary.nonfinite_evaluations = state.nonfinite_evaluations();
    summary.generations = state.generation();
    summary.history = state.history();
    if (!summary.history.empty()) summary.initial_f = summary.history.front().best_f;
    summary.total_time_s = elapsed() - base_elapsed;
    return summary;
  };
  // A local reason to stop (or none) -> what this process does: stop with
  // its own reason, stop because another island did, or go on.
  auto decide = [&](std::optional<std::pair<Termination, std::string>> local) {
    if (!hooks.agree) return local;
    const auto agreed = hooks.agree(local ? std::optional<Termination>(local->first) : std::nullopt);
    if (!agreed || local) return local;
    return std::optional<std::pair<Termination, std::string>>(std::make_pair(
        agreed->first, "island " + std::to_string(agreed->second) + " ended the run (" + ToString(agreed->first) + ")"));
  };
  if (auto error = Validate(stopping)) return finish(Termination::kFailure, *error);
  if (problem.dimension() != state.bounds().dimension()) {
    return finish(Termination::kFailure, "problem dimension " + std::to_string(problem.dimension()) +
                                             " != state dimension " + std::to_string(state.bounds().dimension()));
  }
  try {
    for (;;) {
      auto stop = CheckStop(state.history(), stopping);
      const Batch& batch = state.Ask();
      if (!stop && stopping.max_evaluations > 0 && state.evaluations() + batch.size() > stopping.max_evaluations) {
        if (!state.started()) {
          stop = std::make_pair(Termination::kFailure, "max_evaluations = " + std::to_string(stopping.max_evaluations) +
                                                           " is smaller than the initial population (" +
                                                           std::to_string(batch.size()) + ")");
        } else {
          stop = std::make_pair(Termination::kMaxEvaluations,
                                "the next batch of " + std::to_string(batch.size()) + " would exceed max_evaluations = " +
                                    std::to_string(stopping.max_evaluations) + " (used " +
                                    std::to_string(state.evaluations()) + ")");
        }
      }
      if (auto decided = decide(std::move(stop))) return finish(decided->first, decided->second);
      BatchContext context;
      context.generation = static_cast<std::uint64_t>(state.generation() + 1);
      context.kind = BatchKind::kPopulation;
      context.index = state.AskSlots();
      const std::vector<double> f = problem.Evaluate(batch, context);
      state.Tell(f, elapsed());
      if (hooks.after_tell) hooks.after_tell(state, problem);
      std::optional<std::pair<Termination, std::string>> user_stop;
      if (observer && observer(state.history().back()) == Decision::kStop) {
        user_stop = std::make_pair(Termination::kUserStop,
                                   "the observer stopped the run after generation " + std::to_string(state.generation()));
      }
      if (auto decided = decide(std::move(user_stop))) return finish(decided->first, decided->second);
    }
  } catch (const std::exception& e) {
    return finish(Termination::kFailure, std::string("exception: ") + e.what());
  }
}

}  // namespace flctune::opt::internal
