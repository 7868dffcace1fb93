// The island model: one population (any algorithm of memetic.hpp) per rank ("island"), the best
// genomes migrating between islands at fixed generations.
//
// Model (N islands = comm.size(); K = migration_interval; m = migrants):
//   island r runs options.method exactly as one process would (memetic.hpp),
//     with its own seed IslandSeed(seed, r): island 0 keeps the campaign seed,
//     so ONE island is exactly the single-process algorithm;
//   after generation g = K, 2K, 3K, ... (after the island's own periodic
//   refinement, before the observer):
//     emigrants = the island's m best (genome, fitness), best first
//     ring:            receive the m emigrants of island (r - 1 + N) % N
//     fully_connected: receive the m best of all other islands' emigrants
//                      (ties: lower island first)
//     each received genome, best first, replaces the island's current worst
//     individual if it is better (Inject): no evaluation is spent;
//   each generation's population batches of all islands are evaluated
//   together: genome p of island i on rank (i + p) % N, the values sent back
//   to their island (load balance: an island whose genomes are slow to
//   evaluate spreads its cost over every rank instead of holding all ranks
//   up at the next collective; values are pure functions of (genome,
//   generation, index), so placement never changes a result); refinement
//   batches are evaluated by their own island;
//   every stopping rule and observer stop is agreed collectively: the run of
//   every island ends after the same generation, with the termination of the
//   lowest-numbered island that wanted to stop (islands stop together, so
//   every rank's checkpoint is of the same generation);
//   the end refinement (+nlopt methods) refines each island's own incumbent,
//   all islands at once; the archipelago's result is Champion(): the best
//   over islands (ties: lower island).
//
// Why migrant fitness values can be compared across islands: a noisy
// objective keyed by (generation, index) (problem.hpp's BatchContext) gives
// every island the same scenarios and noise in generation g, so a migrant's
// fitness was measured under the conditions of the island that receives it.
//
// Determinism: migration happens at fixed generations and every draw is
// keyed by (island seed, generation, individual), so a run is a pure
// function of (seed, N): the same for any thread count and any timing, and
// a resumed run replays the uninterrupted one. Different N give different
// (equally valid) runs; N = 1 gives the single-process run.
//
// Cost per migration: ring = 2 messages per island of m * (n + 1) doubles
// (n = genome length; 8 bytes each); fully connected = one allgather of
// N * m * (n + 1) doubles. Per generation: two 1-double allgathers for the
// stop agreement, and for the pooled evaluation an allgather of every
// island's batch (B * (n + 1) doubles per island) and an all-to-all of the
// values (B doubles per island).
//
// Errors: every rank must call RunIsland with the same options and problem
// dimension. An island whose evaluation throws cannot tell the others, which
// would wait forever in the next collective; RunIsland then prints
// "flctune island r: message" to stderr and ends the job (comm.Abort(1)).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "flctune/optimizers/communicator.hpp"
#include "flctune/optimizers/memetic.hpp"

namespace flctune::opt {

enum class MigrationTopology { kRing, kFullyConnected };  // "ring", "fully_connected"
std::string ToString(MigrationTopology t);
std::optional<MigrationTopology> MigrationTopologyFromString(const std::string& s);

struct IslandOptions {
  // Migrate after every K-th generation (K, 2K, ...). >= 1; default 5 (rare
  // enough that islands explore on their own, frequent enough that a good
  // genome spreads round a ring of 8 islands within a 40-generation run).
  int migration_interval = 5;
  // Emigrants per island and migration: its m best. >= 1, and at most the
  // population (swarm) size minus 1; default 2.
  int migrants = 2;
  MigrationTopology topology = MigrationTopology::kRing;  // default ring
};
// Names the field, its value and the rule it breaks; nothing when valid.
// `population` is the island's population or swarm size (0 = unchecked).
// The keys of a campaign's [islands]: every field above, with
// their rules (base/schema.hpp). Validate() is this table's check.
const base::Schema<IslandOptions>& IslandOptionsSchema();
std::optional<std::string> Validate(const IslandOptions& options, int population = 0);

// Island r's optimizer seed: `seed` itself for r = 0, otherwise a hash of
// (seed, r) through flctune::Stream (Purpose::kMigration). Pure.
std::uint64_t IslandSeed(std::uint64_t seed, int island);
// `options` with every algorithm's seed (ga.seed, pso.seed, ...) set to
// IslandSeed(that seed, island).
MemeticOptions ForIsland(const MemeticOptions& options, int island);

// What one island received in one migration.
struct MigrationReport {
  int generation = 0;         // the migration followed this generation
  int island = 0;             // the receiving island
  std::vector<int> sources;   // islands the received genomes came from, best first
  int received = 0;           // genomes offered
  int accepted = 0;           // of them, replaced a worse individual
  double best_received = 0.0; // fitness of the best genome offered (+inf when none)
};

// Called after every generation, like Observer, with the migration that
// happened after this generation (nullptr when none). Collective point: it
// may make collective calls of its own (every island is there).
using IslandObserver = std::function<Decision(const GenerationRecord&, const MigrationReport*)>;

// Runs this rank's island until the agreed stop. `state` must have been
// started with ForIsland(options, comm.rank()) (or read from that island's
// checkpoint). Collective. Returns this island's Summary (a kFailure Summary
// for invalid options, identical on every rank).
Summary RunIsland(Problem& problem, PopulationState& state, const MemeticOptions& options,
                  const IslandOptions& islands, Communicator& comm, const IslandObserver& observer = {});
// The same on a typed state (GaState, PsoState, ...), wrapped for the call.
template <class T, class = std::enable_if_t<!std::is_same_v<T, PopulationState>>>
Summary RunIsland(Problem& problem, T& state, const MemeticOptions& options, const IslandOptions& islands,
                  Communicator& comm, const IslandObserver& observer = {}) {
  return OnPopulationState(
      state, [&](PopulationState& s) { return RunIsland(problem, s, options, islands, comm, observer); });
}

// The best (genome, fitness) over all islands, given each island's own best;
// ties go to the lower island. Collective; the same result on every rank.
struct Champion {
  Genome x;
  double f = 0.0;
  int island = 0;
};
Champion FindChampion(const Genome& best_x, double best_f, Communicator& comm);

}  // namespace flctune::opt
