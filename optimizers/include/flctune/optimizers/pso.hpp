// Particle swarm optimisation: constriction (Clerc & Kennedy 2002) and
// inertia-weight (Shi & Eberhart 1998) variants, global-best and ring
// (lbest) topologies, velocity clamping, feasible positions.
//
// Model (N = swarm_size; all updates synchronous, from the swarm of the
// previous generation, so a generation is one parallel batch):
//
//   x_i uniform in the box; v_i = (u_i - x_i) / 2 with u_i uniform in the box;
//   evaluate; p_i = x_i (personal best)
//   repeat (generation g = 1, 2, ...)
//     for each particle i (draws from Stream{seed, kOptimizer, g, i, 0}):
//       l_i = best p_j over the neighbourhood: all j (kGlobalBest), or
//             j in {i - r, ..., i + r} mod N (kRing, r = ring_radius)
//       per variable d, r1, r2 ~ U[0, 1):
//         kConstriction: v = chi * (v + c1 r1 (p_i - x) + c2 r2 (l_i - x))
//         kInertia:      v = w_g v + c1 r1 (p_i - x) + c2 r2 (l_i - x),
//                        w_g linear from inertia_start to inertia_end over
//                        inertia_generations, then inertia_end
//       clamp |v_d| <= max_velocity_fraction * (upper_d - lower_d)
//       x_d += v_d; outside the box: x_d = the bound, v_d = 0 (absorbing
//       wall, pagmo's rule: the particle stays feasible and its momentum
//       along that axis is spent)
//     evaluate all x_i; p_i = x_i where f(x_i) < f(p_i)
//
// Ask/tell and JSON exactly as GaState (ga.hpp).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "flctune/optimizers/problem.hpp"
#include "flctune/optimizers/types.hpp"

namespace flctune::opt {

enum class PsoVariant { kConstriction, kInertia };  // "constriction", "inertia"
std::string ToString(PsoVariant v);
std::optional<PsoVariant> PsoVariantFromString(const std::string& s);

enum class Topology { kGlobalBest, kRing };  // "gbest", "ring"
std::string ToString(Topology t);
std::optional<Topology> TopologyFromString(const std::string& s);

struct PsoOptions {
  // Particles. >= 2; default 40.
  int swarm_size = 40;
  PsoVariant variant = PsoVariant::kConstriction;
  // Constriction factor (kConstriction). (0, 1]; default 0.7298 = Clerc's
  // chi for c1 + c2 = 4.1.
  double chi = 0.7298;
  // Cognitive and social accelerations. >= 0; default 2.05 each (Clerc). For
  // kInertia use about 2.0 (Shi & Eberhart) or 1.49445 with a fixed w = 0.7298.
  double c1 = 2.05;
  double c2 = 2.05;
  // Inertia weight schedule (kInertia). [0, 1.2]; defaults 0.9 -> 0.4.
  double inertia_start = 0.9;
  double inertia_end = 0.4;
  // Generations over which w goes from inertia_start to inertia_end. >= 1; default 100.
  int inertia_generations = 100;
  // kRing: gbest converges fast but is trapped on multimodal landscapes; a
  // ring spreads information slowly and keeps exploring. Default kRing
  // (see optimizers/README.md for the measured comparison).
  Topology topology = Topology::kRing;
  // Neighbours on each side in kRing. [1, swarm_size / 2]; default 6 (13 of
  // 40 particles inform each one). Measured at 1000 evaluations per
  // variable: radius 1..3 converge too slowly, gbest (radius 20) is trapped
  // on multimodal functions; see optimizers/README.md.
  int ring_radius = 6;
  // Velocity clamp as a fraction of each box width. (0, 1]; default 0.3
  // (0.5, pagmo's value, and 0.1..0.2 were measured worse with radius 6).
  double max_velocity_fraction = 0.3;
  // Seed of every draw. Default 1.
  std::uint64_t seed = 1;
};
// The keys of a campaign's [optimizer.pso]: every field above but seed, with
// their rules (base/schema.hpp). Validate() is this table's check.
const base::Schema<PsoOptions>& PsoOptionsSchema();
std::optional<std::string> Validate(const PsoOptions& options);
Specs PsoSpecs();

class PsoState {
 public:
  static constexpr const char* kFormat = "flctune.opt.pso_state";  // ToJson()'s "format"
  // `initial` positions (inside the box, at most swarm_size) take the first
  // particles. Throws std::invalid_argument on invalid options, bounds or initial positions.
  static PsoState Start(const Bounds& bounds, const PsoOptions& options, const Batch& initial = {});

  const Batch& Ask();  // the swarm's next positions; idempotent until Tell()
  const std::vector<std::uint64_t>& AskSlots() const { return slots_; }  // 0..N-1
  // Throws std::logic_error without a pending Ask(), std::invalid_argument on a size mismatch.
  GenerationRecord Tell(const std::vector<double>& fitness, double elapsed_s = 0.0);

  // Replaces the worst personal best (and that particle's position, velocity
  // zeroed) by (x, f) if better; returns whether it did. Throws
  // std::invalid_argument when x is outside the box.
  bool Inject(const Genome& x, double f, std::uint64_t evaluations = 0);
  std::vector<std::pair<Genome, double>> Best(int k) const;  // best personal bests first

  int generation() const { return progress_.generation; }
  bool started() const { return progress_.generation >= 0; }
  const Batch& positions() const { return x_; }
  const Batch& velocities() const { return v_; }
  const Batch& personal_best() const { return p_; }
  const std::vector<double>& personal_best_f() const { return pf_; }
  const std::vector<double>& fitness() const { return f_; }  // of the current positions
  const Genome& best_x() const { return progress_.best_x; }
  double best_f() const { return progress_.best_f; }
  std::uint64_t evaluations() const { return progress_.evaluations; }
  std::uint64_t nonfinite_evaluations() const { return progress_.nonfinite; }
  const std::vector<GenerationRecord>& history() const { return progress_.history; }
  const PsoOptions& options() const { return options_; }
  const Bounds& bounds() const { return bounds_; }
  double elapsed_s() const { return progress_.history.empty() ? 0.0 : progress_.history.back().elapsed_s; }
  std::uint64_t seed() const { return options_.seed; }

  // "format": "flctune.opt.pso_state", "version": 1. FromJson throws
  // std::invalid_argument naming the field.
  // history_from > 0 leaves out the first history_from records (a caller that
  // keeps them elsewhere; state.hpp, "History kept elsewhere").
  nlohmann::json ToJson(std::size_t history_from = 0) const;
  // `earlier`: the records a ToJson(history_from) left out.
  static PsoState FromJson(const nlohmann::json& j, const std::vector<GenerationRecord>& earlier = {});
  friend bool operator==(const PsoState& a, const PsoState& b);  // all but records' elapsed_s

 private:
  void Move();
  PsoOptions options_;
  Bounds bounds_;
  RunProgress progress_;
  Batch x_, v_, p_;
  std::vector<double> f_, pf_;
  Batch initial_;
  // Not serialised: rebuilt by Ask().
  bool has_pending_ = false;
  Batch next_x_, next_v_;
  std::vector<std::uint64_t> slots_;
  std::vector<std::size_t> neighbour_best_;
};

Summary Run(Problem& problem, const PsoOptions& options, const StoppingOptions& stopping,
            const Observer& observer = {});
Summary Run(Problem& problem, PsoState& state, const StoppingOptions& stopping, const Observer& observer = {});

}  // namespace flctune::opt
