#include "flctune/optimizers/islands.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>
#include <tuple>

#include "flctune/base/schema.hpp"
#include "flctune/base/random.hpp"
#include "memetic_hooks.hpp"
#include "registry.hpp"

namespace flctune::opt {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A block of m emigrants as doubles: [f, x_0 .. x_{n-1}] per genome, padded
// with (+inf, lower bound) rows when the island has fewer than m, so every
// island sends the same length (collectives need it) and padding never wins.
std::vector<double> Pack(const std::vector<std::pair<Genome, double>>& emigrants, int m, const Bounds& bounds) {
  const std::size_t n = bounds.dimension();
  std::vector<double> out;
  out.reserve(static_cast<std::size_t>(m) * (n + 1));
  for (int k = 0; k < m; ++k) {
    if (k < static_cast<int>(emigrants.size())) {
      out.push_back(emigrants[static_cast<std::size_t>(k)].second);
      out.insert(out.end(), emigrants[static_cast<std::size_t>(k)].first.begin(),
                 emigrants[static_cast<std::size_t>(k)].first.end());
    } else {
      out.push_back(kInf);
      out.insert(out.end(), bounds.lower.begin(), bounds.lower.end());
    }
  }
  return out;
}

struct Immigrant {
  double f;
  int source;
  int order;  // position in its source's block (best first)
  Genome x;
};

std::vector<Immigrant> Unpack(const std::vector<double>& block, int source, int m, std::size_t n) {
  std::vector<Immigrant> out;
  for (int k = 0; k < m; ++k) {
    const auto row = block.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(k) * (n + 1));
    if (!(row[0] < kInf)) continue;  // padding (or an island with only +inf individuals)
    out.push_back(Immigrant{row[0], source, k, Genome(row + 1, row + 1 + static_cast<std::ptrdiff_t>(n))});
  }
  return out;
}

using State = PopulationState;

MigrationReport Migrate(State& state, const IslandOptions& o, Communicator& comm) {
  const int m = o.migrants;
  const std::size_t n = state.bounds().dimension();
  const std::vector<double> mine = Pack(state.Best(m), m, state.bounds());
  const int r = comm.rank(), size = comm.size();
  std::vector<Immigrant> in;
  if (o.topology == MigrationTopology::kRing) {
    in = Unpack(comm.ShiftRing(mine), (r + size - 1) % size, m, n);
  } else {
    const std::vector<double> all = comm.AllGather(mine);
    for (int s = 0; s < size; ++s) {
      if (s == r) continue;
      const std::vector<double> block(all.begin() + static_cast<std::ptrdiff_t>(mine.size() * static_cast<std::size_t>(s)),
                                      all.begin() + static_cast<std::ptrdiff_t>(mine.size() * static_cast<std::size_t>(s + 1)));
      for (Immigrant& i : Unpack(block, s, m, n)) in.push_back(std::move(i));
    }
    std::stable_sort(in.begin(), in.end(), [](const Immigrant& a, const Immigrant& b) {
      return std::tie(a.f, a.source, a.order) < std::tie(b.f, b.source, b.order);
    });
    if (static_cast<int>(in.size()) > m) in.resize(static_cast<std::size_t>(m));
  }
  MigrationReport report;
  report.generation = state.generation();
  report.island = r;
  report.best_received = in.empty() ? kInf : in.front().f;
  for (const Immigrant& i : in) {
    report.sources.push_back(i.source);
    ++report.received;
    if (state.Inject(i.x, i.f, 0)) ++report.accepted;
  }
  return report;
}

// Every island's population batch of a generation, evaluated together and
// spread evenly over the ranks: genome p of island i is evaluated by rank
// (i + p) % N, so each rank gets 1/N of every island's genomes and an
// island whose genomes are slow to evaluate (long episodes) slows every rank
// a little instead of one rank a lot. Values are pure functions of (genome,
// generation, index), so where a genome is evaluated never changes it: the
// run is the same as with every island evaluating its own batch.
// Other batch kinds (refinements) are evaluated by their own island.
struct Pooled {
  struct Shared {
    Problem local;
    Communicator* comm;
  };
  std::shared_ptr<Shared> shared;

  Bounds bounds() const { return shared->local.bounds(); }
  std::vector<double> fitness(const Batch& genomes, const BatchContext& context) const {
    Problem& local = shared->local;
    Communicator& comm = *shared->comm;
    if (context.kind != BatchKind::kPopulation || comm.size() == 1) return local.Evaluate(genomes, context);
    const int n_ranks = comm.size(), me = comm.rank();
    const std::size_t n = local.dimension();
    // Batch sizes and generations of all islands.
    const std::vector<double> heads =
        comm.AllGather({static_cast<double>(genomes.size()), static_cast<double>(context.generation)});
    std::size_t widest = 0;
    for (int r = 0; r < n_ranks; ++r) {
      widest = std::max(widest, static_cast<std::size_t>(heads[static_cast<std::size_t>(2 * r)]));
      if (heads[static_cast<std::size_t>(2 * r + 1)] != static_cast<double>(context.generation)) {
        throw std::logic_error("islands: population batches of different generations met (the islands are out of step)");
      }
    }
    // Everyone's genomes with their indices: [index, x...] per row, padded to `widest` rows.
    std::vector<double> mine(widest * (n + 1), 0.0);
    for (std::size_t p = 0; p < genomes.size(); ++p) {
      mine[p * (n + 1)] = static_cast<double>(context.IndexOf(p));
      std::copy(genomes[p].begin(), genomes[p].end(), mine.begin() + static_cast<std::ptrdiff_t>(p * (n + 1) + 1));
    }
    const std::vector<double> all = comm.AllGather(mine);
    // My share, island by island, in genome order.
    Batch share;
    BatchContext share_context;
    share_context.generation = context.generation;
    share_context.kind = context.kind;
    std::vector<std::size_t> share_count(static_cast<std::size_t>(n_ranks), 0);
    for (int i = 0; i < n_ranks; ++i) {
      const std::size_t size_i = static_cast<std::size_t>(heads[static_cast<std::size_t>(2 * i)]);
      for (std::size_t p = 0; p < size_i; ++p) {
        if (static_cast<int>((static_cast<std::size_t>(i) + p) % static_cast<std::size_t>(n_ranks)) != me) continue;
        const auto row = all.begin() + static_cast<std::ptrdiff_t>((static_cast<std::size_t>(i) * widest + p) * (n + 1));
        share_context.index.push_back(static_cast<std::uint64_t>(row[0]));
        share.emplace_back(row + 1, row + 1 + static_cast<std::ptrdiff_t>(n));
        ++share_count[static_cast<std::size_t>(i)];
      }
    }
    const std::vector<double> values = share.empty() ? std::vector<double>{} : local.Evaluate(share, share_context);
    // Back to the owners: values for island i go to rank i.
    std::vector<std::vector<double>> to(static_cast<std::size_t>(n_ranks));
    std::size_t k = 0;
    for (int i = 0; i < n_ranks; ++i) {
      to[static_cast<std::size_t>(i)].assign(values.begin() + static_cast<std::ptrdiff_t>(k),
                                             values.begin() + static_cast<std::ptrdiff_t>(k + share_count[static_cast<std::size_t>(i)]));
      k += share_count[static_cast<std::size_t>(i)];
    }
    const std::vector<std::vector<double>> from = comm.AllToAll(to);
    // Rank s evaluated my genomes p with (me + p) % N == s, in p order.
    std::vector<double> f(genomes.size());
    std::vector<std::size_t> next(static_cast<std::size_t>(n_ranks), 0);
    for (std::size_t p = 0; p < genomes.size(); ++p) {
      const std::size_t s = (static_cast<std::size_t>(me) + p) % static_cast<std::size_t>(n_ranks);
      if (next[s] >= from[s].size()) throw std::runtime_error("islands: a rank returned too few values");
      f[p] = from[s][next[s]++];
    }
    return f;
  }
};

Summary Island(Problem& problem, State& state, const MemeticOptions& options, const IslandOptions& islands,
               Communicator& comm, const IslandObserver& observer) {
  const int population = InitialBatchSize(options, state.bounds().dimension());
  if (auto error = Validate(islands, population)) {
    Summary s;
    s.method = ToString(options.method) + " islands";
    s.message = *error;
    return s;
  }
  std::optional<MigrationReport> last_migration;
  internal::DriveHooks<State> hooks;
  hooks.after_tell = [&](State& s, Problem&) {
    last_migration.reset();
    if (comm.size() > 1 && s.generation() > 0 && s.generation() % islands.migration_interval == 0) {
      last_migration = Migrate(s, islands, comm);
    }
  };
  hooks.agree = [&](std::optional<Termination> mine) -> std::optional<std::pair<Termination, int>> {
    const std::vector<double> all = comm.AllGather({mine ? static_cast<double>(static_cast<int>(*mine)) : -1.0});
    for (int r = 0; r < static_cast<int>(all.size()); ++r) {
      if (all[static_cast<std::size_t>(r)] >= 0) {
        return std::make_pair(static_cast<Termination>(static_cast<int>(all[static_cast<std::size_t>(r)])), r);
      }
    }
    return std::nullopt;
  };
  Observer per_generation;
  if (observer) {
    per_generation = [&](const GenerationRecord& record) {
      return observer(record, last_migration ? &*last_migration : nullptr);
    };
  }
  Problem pooled(Pooled{std::make_shared<Pooled::Shared>(Pooled::Shared{problem, &comm})}, problem.name());
  pooled.set_threads(problem.threads());
  Summary summary = internal::OptimizeWithHooks(pooled, state, options, per_generation, hooks);
  if (summary.termination == Termination::kFailure && summary.message.rfind("exception: ", 0) == 0 && comm.size() > 1) {
    // Failed inside the run (an exception on this island only): the other
    // islands wait in a collective and would never learn of it.
    std::fprintf(stderr, "flctune island %d: %s\n", comm.rank(), summary.message.c_str());
    std::fflush(stderr);
    comm.Abort(1);
  }
  summary.method = ToString(options.method) + " islands";
  return summary;
}

}  // namespace

std::string ToString(MigrationTopology t) { return t == MigrationTopology::kRing ? "ring" : "fully_connected"; }

std::optional<MigrationTopology> MigrationTopologyFromString(const std::string& s) {
  if (s == "ring") return MigrationTopology::kRing;
  if (s == "fully_connected") return MigrationTopology::kFullyConnected;
  return std::nullopt;
}

const base::Schema<IslandOptions>& IslandOptionsSchema() {
  using I = IslandOptions;
  using namespace base;
  static const Schema<I> s{
      "islands",
      "IslandOptions",
      {Integer<I>("migration_interval", &I::migration_interval, AtLeast(1), "generations between migrations"),
       Integer<I>("migrants", &I::migrants, AtLeast(1), "individuals each island sends per migration"),
       Choice<I, MigrationTopology>("topology", &I::topology,
                                    {{ToString(MigrationTopology::kRing), MigrationTopology::kRing},
                                     {ToString(MigrationTopology::kFullyConnected), MigrationTopology::kFullyConnected}},
                                    "who receives an island's migrants")},
      {}};
  return s;
}

std::optional<std::string> Validate(const IslandOptions& o, int population) {
  if (auto e = IslandOptionsSchema().Validate(o)) return e;
  if (population > 0 && o.migrants >= population) {
    return "IslandOptions::migrants = " + std::to_string(o.migrants) + "; must be < the population size " +
           std::to_string(population) + " (an island cannot replace its whole population)";
  }
  return std::nullopt;
}

std::uint64_t IslandSeed(std::uint64_t seed, int island) {
  if (island == 0) return seed;
  Stream s(StreamKey{seed, Purpose::kMigration, static_cast<std::uint64_t>(island), 0, 0});
  return s.NextU64();
}

MemeticOptions ForIsland(const MemeticOptions& options, int island) {
  MemeticOptions o = options;
  for (const internal::AlgorithmEntry& e : internal::Algorithms()) {
    e.reseed(o, [island](std::uint64_t seed) { return IslandSeed(seed, island); });
  }
  return o;
}

Summary RunIsland(Problem& problem, PopulationState& state, const MemeticOptions& options,
                  const IslandOptions& islands, Communicator& comm, const IslandObserver& observer) {
  if (auto wrong = internal::CheckMethodFor(state, options.method)) return *wrong;
  return Island(problem, state, options, islands, comm, observer);
}

Champion FindChampion(const Genome& best_x, double best_f, Communicator& comm) {
  // Lengths must agree for the allgather: an island with no best yet sends
  // +inf and zeros of the common length (the largest, agreed first).
  const std::vector<double> lengths = comm.AllGather({static_cast<double>(best_x.size())});
  const std::size_t n = static_cast<std::size_t>(*std::max_element(lengths.begin(), lengths.end()));
  std::vector<double> mine(n + 1, 0.0);
  mine[0] = best_x.size() == n ? best_f : kInf;
  if (best_x.size() == n) std::copy(best_x.begin(), best_x.end(), mine.begin() + 1);
  const std::vector<double> all = comm.AllGather(mine);
  Champion c;
  c.f = kInf;
  c.island = -1;
  for (int r = 0; r < comm.size(); ++r) {
    const auto row = all.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(r) * (n + 1));
    if (c.island < 0 || row[0] < c.f) {
      c.f = row[0];
      c.island = r;
      c.x.assign(row + 1, row + 1 + static_cast<std::ptrdiff_t>(n));
    }
  }
  return c;
}

}  // namespace flctune::opt
