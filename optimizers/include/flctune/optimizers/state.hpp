// PopulationState: any population-based optimizer's state as one copyable
// value (type erasure, like pagmo's `algorithm`), so that the memetic driver,
// the island model and the campaign layer are written once for every
// algorithm.
//
// A state type T (GaState, PsoState, CmaesState, Nsga2State) qualifies when it has:
//   const Batch& Ask();                                    idempotent until Tell
//   const std::vector<std::uint64_t>& AskSlots() const;    BatchContext::index of the batch
//   GenerationRecord Tell(const std::vector<double>& f, double elapsed_s);
//   bool Inject(const Genome& x, double f, std::uint64_t evaluations);
//   std::vector<std::pair<Genome, double>> Best(int k) const;
//   int generation() const; bool started() const;
//   const Genome& best_x() const; double best_f() const;
//   std::uint64_t evaluations() const, nonfinite_evaluations() const;
//   const std::vector<GenerationRecord>& history() const;
//   const Bounds& bounds() const; double elapsed_s() const; std::uint64_t seed() const;
//   nlohmann::json ToJson(std::size_t history_from) const;   "format" is T::kFormat
//   static T FromJson(const nlohmann::json&, const std::vector<GenerationRecord>& earlier);
//   static constexpr const char* kFormat;
// Each member of PopulationState forwards to T's, with T's documented
// behaviour and exceptions.
//
// FromJson reads any registered format ("flctune.opt.ga_state",
// "flctune.opt.pso_state", "flctune.opt.cmaes_state"): the JSON of a
// PopulationState is exactly its T's, so checkpoints do not change when a
// caller moves from a typed state to a PopulationState. The registry of
// algorithms (method name, options, start, format) is memetic.hpp's
// StartState / InitialBatchSize; adding an algorithm adds one entry there
// (optimizers/src/registry.cpp).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "flctune/optimizers/problem.hpp"
#include "flctune/optimizers/types.hpp"

namespace flctune::opt {

class PopulationState {
 public:
  template <class T, class = std::enable_if_t<!std::is_same_v<std::decay_t<T>, PopulationState>>>
  PopulationState(T state)  // NOLINT(google-explicit-constructor): a state is a PopulationState
      : self_(std::make_unique<Model<T>>(std::move(state))) {}
  PopulationState(const PopulationState& other) : self_(other.self_->Clone()) {}
  PopulationState(PopulationState&&) noexcept = default;
  PopulationState& operator=(const PopulationState& other) {
    if (this != &other) self_ = other.self_->Clone();
    return *this;
  }
  PopulationState& operator=(PopulationState&&) noexcept = default;

  const Batch& Ask() { return self_->Ask(); }
  const std::vector<std::uint64_t>& AskSlots() const { return self_->AskSlots(); }
  GenerationRecord Tell(const std::vector<double>& fitness, double elapsed_s = 0.0) {
    return self_->Tell(fitness, elapsed_s);
  }
  bool Inject(const Genome& x, double f, std::uint64_t evaluations = 0) { return self_->Inject(x, f, evaluations); }
  std::vector<std::pair<Genome, double>> Best(int k) const { return self_->Best(k); }

  int generation() const { return self_->generation(); }
  bool started() const { return self_->started(); }
  const Genome& best_x() const { return self_->best_x(); }
  double best_f() const { return self_->best_f(); }
  std::uint64_t evaluations() const { return self_->evaluations(); }
  std::uint64_t nonfinite_evaluations() const { return self_->nonfinite_evaluations(); }
  const std::vector<GenerationRecord>& history() const { return self_->history(); }
  const Bounds& bounds() const { return self_->bounds(); }
  double elapsed_s() const { return self_->elapsed_s(); }
  std::uint64_t seed() const { return self_->seed(); }

  // T's JSON, unchanged (its "format" names T).
  //
  // History kept elsewhere: the state's history() grows by one record a
  // generation, and a caller that checkpoints every generation would
  // rewrite all of it each time. ToJson(k) writes "history_from": k and only
  // the records from k on; FromJson(j, earlier) takes the k records it left
  // out (the campaign keeps them in its append-only history.jsonl).
  nlohmann::json ToJson(std::size_t history_from = 0) const { return self_->ToJson(history_from); }
  // The "format" of ToJson(), e.g. "flctune.opt.ga_state".
  const char* format() const { return self_->format(); }
  // Reads any registered format. Throws std::invalid_argument naming the
  // format when none is registered, or T::FromJson's error.
  // `earlier`: the records ToJson(history_from) left out (history_from of them).
  static PopulationState FromJson(const nlohmann::json& j, const std::vector<GenerationRecord>& earlier = {});

  // The typed state inside, or nullptr when it is not a T.
  template <class T>
  T* As() {
    auto* m = dynamic_cast<Model<T>*>(self_.get());
    return m ? &m->state : nullptr;
  }
  template <class T>
  const T* As() const {
    const auto* m = dynamic_cast<const Model<T>*>(self_.get());
    return m ? &m->state : nullptr;
  }

 private:
  struct Concept {
    virtual ~Concept() = default;
    virtual std::unique_ptr<Concept> Clone() const = 0;
    virtual const Batch& Ask() = 0;
    virtual const std::vector<std::uint64_t>& AskSlots() const = 0;
    virtual GenerationRecord Tell(const std::vector<double>& f, double elapsed_s) = 0;
    virtual bool Inject(const Genome& x, double f, std::uint64_t evaluations) = 0;
    virtual std::vector<std::pair<Genome, double>> Best(int k) const = 0;
    virtual int generation() const = 0;
    virtual bool started() const = 0;
    virtual const Genome& best_x() const = 0;
    virtual double best_f() const = 0;
    virtual std::uint64_t evaluations() const = 0;
    virtual std::uint64_t nonfinite_evaluations() const = 0;
    virtual const std::vector<GenerationRecord>& history() const = 0;
    virtual const Bounds& bounds() const = 0;
    virtual double elapsed_s() const = 0;
    virtual std::uint64_t seed() const = 0;
    virtual nlohmann::json ToJson(std::size_t history_from) const = 0;
    virtual const char* format() const = 0;
  };
  template <class T>
  struct Model final : Concept {
    explicit Model(T s) : state(std::move(s)) {}
    std::unique_ptr<Concept> Clone() const override { return std::make_unique<Model<T>>(state); }
    const Batch& Ask() override { return state.Ask(); }
    const std::vector<std::uint64_t>& AskSlots() const override { return state.AskSlots(); }
    GenerationRecord Tell(const std::vector<double>& f, double elapsed_s) override { return state.Tell(f, elapsed_s); }
    bool Inject(const Genome& x, double f, std::uint64_t evaluations) override { return state.Inject(x, f, evaluations); }
    std::vector<std::pair<Genome, double>> Best(int k) const override { return state.Best(k); }
    int generation() const override { return state.generation(); }
    bool started() const override { return state.started(); }
    const Genome& best_x() const override { return state.best_x(); }
    double best_f() const override { return state.best_f(); }
    std::uint64_t evaluations() const override { return state.evaluations(); }
    std::uint64_t nonfinite_evaluations() const override { return state.nonfinite_evaluations(); }
    const std::vector<GenerationRecord>& history() const override { return state.history(); }
    const Bounds& bounds() const override { return state.bounds(); }
    double elapsed_s() const override { return state.elapsed_s(); }
    std::uint64_t seed() const override { return state.seed(); }
    nlohmann::json ToJson(std::size_t history_from) const override { return state.ToJson(history_from); }
    const char* format() const override { return T::kFormat; }
    T state;
  };
  std::unique_ptr<Concept> self_;
};

// Runs `body(PopulationState&)` on `typed` wrapped as a value and moves the
// result back into `typed` (the typed overloads of Optimize, RunIsland and
// RefineIncumbent are this; `typed` must not be read while `body` runs).
template <class T, class Body>
auto OnPopulationState(T& typed, Body&& body) {
  PopulationState s(std::move(typed));
  struct MoveBack {
    PopulationState& s;
    T& typed;
    ~MoveBack() { typed = std::move(*s.As<T>()); }
  } move_back{s, typed};
  return body(s);
}

}  // namespace flctune::opt
