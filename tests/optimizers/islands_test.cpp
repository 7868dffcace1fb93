// The island model and the master–worker pool, without MPI: N "ranks" are N
// threads of this process joined by an in-memory Communicator (ThreadRanks
// below, same collective semantics as MPI's). The CLI tests under mpirun are
// in tests/apps/mpi_campaign_test.cpp.
//
// What is checked: one island is exactly the single-process optimizer;
// islands stop together; migration happens at the configured generations
// with the configured counts and replaces only worse individuals; a run is
// a pure function of (seed, N) (repeatable, independent of thread timing);
// ring and fully connected differ; an archipelago resumed from its
// per-island states replays the uninterrupted run; master–worker gives the
// single-process result bit for bit; bad options are rejected.
#include <gtest/gtest.h>

#include <atomic>
#include <condition_variable>
#include <cmath>
#include <functional>
#include <limits>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include "flctune/base/random.hpp"
#include "flctune/optimizers/islands.hpp"
#include "flctune/optimizers/master_worker.hpp"
#include "flctune/optimizers/test_functions.hpp"

using namespace flctune::opt;

namespace {

// N ranks as N threads: every collective is "write my slot, wait for all,
// read, wait for all" on shared memory.
class ThreadRanks {
 public:
  explicit ThreadRanks(int n) : n_(n), slots_(static_cast<std::size_t>(n)) {}

  class Comm final : public Communicator {
   public:
    Comm(ThreadRanks& world, int rank) : w_(world), rank_(rank) {}
    int rank() const override { return rank_; }
    int size() const override { return w_.n_; }
    std::vector<double> AllGather(const std::vector<double>& mine) override {
      Put(mine);
      std::vector<double> all;
      for (const auto& s : w_.slots_) all.insert(all.end(), s.begin(), s.end());
      w_.Wait();
      return all;
    }
    std::vector<double> ShiftRing(const std::vector<double>& to_next) override {
      Put(to_next);
      std::vector<double> got = w_.slots_[static_cast<std::size_t>((rank_ + w_.n_ - 1) % w_.n_)];
      w_.Wait();
      return got;
    }
    void Broadcast(std::vector<double>& data, int root) override {
      Put(data);
      data = w_.slots_[static_cast<std::size_t>(root)];
      w_.Wait();
    }
    std::vector<std::vector<double>> Gather(const std::vector<double>& mine, int root) override {
      Put(mine);
      std::vector<std::vector<double>> out;
      if (rank_ == root) out = w_.slots_;
      w_.Wait();
      return out;
    }
    std::vector<std::vector<double>> AllToAll(const std::vector<std::vector<double>>& to) override {
      // My slot holds [length_0, block_0..., length_1, block_1, ...]; read my block from everyone's.
      std::vector<double> flat;
      for (const auto& block : to) {
        flat.push_back(static_cast<double>(block.size()));
        flat.insert(flat.end(), block.begin(), block.end());
      }
      Put(flat);
      std::vector<std::vector<double>> from;
      for (const auto& slot : w_.slots_) {
        std::size_t at = 0;
        for (int d = 0; d < rank_; ++d) at += 1 + static_cast<std::size_t>(slot[at]);
        const std::size_t length = static_cast<std::size_t>(slot[at]);
        from.emplace_back(slot.begin() + static_cast<std::ptrdiff_t>(at + 1),
                          slot.begin() + static_cast<std::ptrdiff_t>(at + 1 + length));
      }
      w_.Wait();
      return from;
    }
    void Barrier() override { AllGather({}); }
    [[noreturn]] void Abort(int) override { std::abort(); }

   private:
    void Put(const std::vector<double>& v) {
      w_.slots_[static_cast<std::size_t>(rank_)] = v;
      w_.Wait();
    }
    ThreadRanks& w_;
    int rank_;
  };

  // Runs body(comm) on n threads and joins them.
  void Run(const std::function<void(Communicator&)>& body) {
    std::vector<std::thread> threads;
    for (int r = 0; r < n_; ++r) {
      threads.emplace_back([this, r, &body] {
        Comm c(*this, r);
        body(c);
      });
    }
    for (auto& t : threads) t.join();
  }

 private:
  // A reusable barrier (std::barrier is C++20).
  void Wait() {
    std::unique_lock<std::mutex> lock(mutex_);
    const long phase = phase_;
    if (++arrived_ == n_) {
      arrived_ = 0;
      ++phase_;
      cv_.notify_all();
    } else {
      cv_.wait(lock, [&] { return phase_ != phase; });
    }
  }
  int n_;
  std::vector<std::vector<double>> slots_;
  std::mutex mutex_;
  std::condition_variable cv_;
  int arrived_ = 0;
  long phase_ = 0;
};

MemeticOptions Ga(std::uint64_t seed = 3, int generations = 12) {
  MemeticOptions o;
  o.method = Method::kGa;
  o.ga.population_size = 12;
  o.ga.elites = 2;
  o.ga.seed = seed;
  o.pso.seed = seed;
  o.cmaes.seed = seed;
  o.stopping.max_generations = generations;
  return o;
}

Problem Rastrigin(std::size_t n = 6) {
  const TestFunction f = TestFunction::Make(TestFunctionKind::kRastrigin, n);
  Problem p(f, f.name());
  p.set_threads(1);
  return p;
}

struct IslandOutcome {
  Summary summary;
  std::vector<MigrationReport> migrations;
  nlohmann::json state;
};

// Runs an archipelago of n islands (threads); outcome per island.
template <class State>
std::vector<IslandOutcome> Archipelago(int n, const MemeticOptions& options, const IslandOptions& islands,
                                       const std::function<State(const MemeticOptions&, int)>& start,
                                       const std::function<Decision(int island, const GenerationRecord&)>& stop = {}) {
  std::vector<IslandOutcome> out(static_cast<std::size_t>(n));
  ThreadRanks world(n);
  world.Run([&](Communicator& comm) {
    const int r = comm.rank();
    Problem problem = Rastrigin();
    const MemeticOptions mine = ForIsland(options, r);
    State state = start(mine, r);
    IslandOutcome& o = out[static_cast<std::size_t>(r)];
    o.summary = RunIsland(problem, state, mine, islands, comm, [&](const GenerationRecord& rec, const MigrationReport* m) {
      if (m) o.migrations.push_back(*m);
      return stop ? stop(r, rec) : Decision::kContinue;
    });
    o.state = state.ToJson();
  });
  return out;
}

GaState StartGa(const MemeticOptions& o, int) { return GaState::Start(Rastrigin().bounds(), o.ga); }

// Equal GA states, wall-clock fields aside (GaState's operator==).
bool SameGa(const nlohmann::json& a, const nlohmann::json& b) { return GaState::FromJson(a) == GaState::FromJson(b); }

}  // namespace

TEST(Islands, SeedsAreKeyedByIslandAndIslandZeroKeepsTheSeed) {
  EXPECT_EQ(IslandSeed(42, 0), 42u);
  std::set<std::uint64_t> seen = {42};
  for (int r = 1; r < 64; ++r) EXPECT_TRUE(seen.insert(IslandSeed(42, r)).second) << "island " << r;
  EXPECT_NE(IslandSeed(42, 1), IslandSeed(43, 1));
  const MemeticOptions o = ForIsland(Ga(42), 3);
  EXPECT_EQ(o.ga.seed, IslandSeed(42, 3));
  EXPECT_EQ(o.pso.seed, IslandSeed(42, 3));
  EXPECT_EQ(o.cmaes.seed, IslandSeed(42, 3));
}

TEST(Islands, OneIslandIsExactlyTheSingleProcessRun) {
  for (Method m : {Method::kGa, Method::kGaNlopt, Method::kPso, Method::kCmaes, Method::kCmaesNlopt}) {
    MemeticOptions o = Ga();
    o.method = m;
    o.nlopt.max_evaluations = 30;
    o.pso.swarm_size = 12;
    Problem single = Rastrigin();
    const Summary reference = Optimize(single, o);
    Problem p = Rastrigin();
    SingleProcess one;
    Summary s;
    if (m == Method::kPso) {
      PsoState state = PsoState::Start(p.bounds(), ForIsland(o, 0).pso);
      s = RunIsland(p, state, ForIsland(o, 0), IslandOptions{}, one);
    } else {
      PopulationState state = StartState(ForIsland(o, 0), p.bounds());  // any algorithm, through the registry
      s = RunIsland(p, state, ForIsland(o, 0), IslandOptions{}, one);
    }
    EXPECT_EQ(s.termination, reference.termination) << ToString(m);
    EXPECT_EQ(s.best_x, reference.best_x) << ToString(m);
    EXPECT_EQ(s.best_f, reference.best_f) << ToString(m);
    EXPECT_EQ(s.evaluations, reference.evaluations) << ToString(m);
  }
}

TEST(Islands, RingMigratesTheBestAtFixedGenerationsAndIsRepeatable) {
  IslandOptions isl;
  isl.migration_interval = 3;
  isl.migrants = 2;
  const auto a = Archipelago<GaState>(3, Ga(), isl, StartGa);
  const auto b = Archipelago<GaState>(3, Ga(), isl, StartGa);
  int accepted = 0;
  for (int r = 0; r < 3; ++r) {
    const IslandOutcome& o = a[static_cast<std::size_t>(r)];
    EXPECT_EQ(o.summary.termination, Termination::kMaxGenerations);
    EXPECT_EQ(o.summary.generations, 12);
    ASSERT_EQ(o.migrations.size(), 4u) << "after generations 3, 6, 9, 12";
    for (std::size_t k = 0; k < o.migrations.size(); ++k) {
      const MigrationReport& m = o.migrations[k];
      EXPECT_EQ(m.generation, 3 * static_cast<int>(k + 1));
      EXPECT_EQ(m.island, r);
      EXPECT_EQ(m.received, 2);
      EXPECT_LE(m.accepted, m.received);
      EXPECT_EQ(m.sources, (std::vector<int>{(r + 2) % 3, (r + 2) % 3})) << "ring: from the previous island";
      accepted += m.accepted;
    }
    // Same seed, same island count: the same run, whatever the threads' timing.
    EXPECT_TRUE(SameGa(o.state, b[static_cast<std::size_t>(r)].state)) << "island " << r;
    EXPECT_EQ(o.summary.best_x, b[static_cast<std::size_t>(r)].summary.best_x);
  }
  EXPECT_GT(accepted, 0) << "no migrant was ever better than a worst individual: the test proves little";
  // Islands start differently (their own seeds); by the last migration
  // they may well share the champion.
  EXPECT_NE(a[0].summary.history.front().best_f, a[1].summary.history.front().best_f);
}

TEST(Islands, CmaesIslandsMigrateThroughTheGenericStateAndAreRepeatable) {
  // CMA-ES on islands needs nothing of its own: PopulationState and the
  // registry carry it. Migrants are queued for the next generation's samples.
  MemeticOptions o = Ga();
  o.method = Method::kCmaes;
  IslandOptions isl;
  isl.migration_interval = 3;
  const auto start = [](const MemeticOptions& mine, int) { return StartState(mine, Rastrigin().bounds()); };
  const auto a = Archipelago<PopulationState>(3, o, isl, start);
  const auto b = Archipelago<PopulationState>(3, o, isl, start);
  for (int r = 0; r < 3; ++r) {
    const IslandOutcome& x = a[static_cast<std::size_t>(r)];
    EXPECT_EQ(x.summary.generations, 12);
    ASSERT_EQ(x.migrations.size(), 4u);
    EXPECT_EQ(x.migrations.front().accepted, 2) << "CMA-ES queues every migrant (lambda - 1 places)";
    EXPECT_TRUE(CmaesState::FromJson(x.state) == CmaesState::FromJson(b[static_cast<std::size_t>(r)].state));
  }
  EXPECT_NE(a[0].summary.history.front().best_f, a[1].summary.history.front().best_f);
}

TEST(Islands, PopulationBatchesAreSpreadEvenlyOverTheRanks) {
  // Islands of unequal populations (12, 6, 6): evaluated alone, rank 0
  // would do 132 evaluations and ranks 1 and 2 54 each; pooled (genome p of
  // island i on rank (i + p) % 3) every rank does 80. Every individual's
  // stored fitness must still be its own genome's value (values went back
  // to the right island and slot).
  struct Counting {
    TestFunction f;
    std::atomic<long>* count;
    Bounds bounds() const { return f.bounds(); }
    double evaluate(const Genome& x) const {
      ++*count;
      return f.evaluate(x);
    }
  };
  constexpr int kIslands = 3;
  const TestFunction rastrigin = TestFunction::Make(TestFunctionKind::kRastrigin, 6);
  std::vector<std::atomic<long>> counts(kIslands);
  std::vector<nlohmann::json> states(kIslands);
  ThreadRanks world(kIslands);
  IslandOptions isl;
  isl.migration_interval = 4;
  world.Run([&](Communicator& comm) {
    const int r = comm.rank();
    Problem p(Counting{rastrigin, &counts[static_cast<std::size_t>(r)]});
    p.set_threads(1);
    MemeticOptions mine = ForIsland(Ga(), r);
    mine.ga.population_size = r == 0 ? 12 : 6;
    mine.ga.cull_fraction = 0.0;
    GaState state = GaState::Start(p.bounds(), mine.ga);
    RunIsland(p, state, mine, isl, comm);
    states[static_cast<std::size_t>(r)] = state.ToJson();
  });
  for (int r = 0; r < kIslands; ++r) EXPECT_EQ(counts[static_cast<std::size_t>(r)].load(), 80) << "rank " << r;
  for (int r = 0; r < kIslands; ++r) {
    const GaState s = GaState::FromJson(states[static_cast<std::size_t>(r)]);
    ASSERT_EQ(s.population().size(), r == 0 ? 12u : 6u);
    for (std::size_t k = 0; k < s.population().size(); ++k) {
      EXPECT_EQ(s.fitness()[k], rastrigin.evaluate(s.population()[k])) << "island " << r << ", individual " << k;
    }
  }
}

TEST(Islands, AcceptedMigrantsCountTowardsTheIslandsBest) {
  // Every migration offers finite genomes, and an island that accepted a
  // migrant ends with a best at least as good as it (the replacement rule
  // itself, worst individual only and only when better, is GaState::Inject's,
  // tested in ga_test.cpp).
  IslandOptions isl;
  isl.migration_interval = 1;
  isl.migrants = 3;
  const auto out = Archipelago<GaState>(2, Ga(5, 6), isl, StartGa);
  for (const IslandOutcome& o : out) {
    for (const MigrationReport& m : o.migrations) {
      EXPECT_TRUE(std::isfinite(m.best_received));
      if (m.accepted > 0) {
        // The state's final best can only be better than or equal to any accepted migrant.
        EXPECT_LE(o.summary.best_f, m.best_received);
      }
    }
  }
}

TEST(Islands, FullyConnectedTakesTheBestOfAllOthers) {
  IslandOptions isl;
  isl.migration_interval = 4;
  isl.migrants = 2;
  isl.topology = MigrationTopology::kFullyConnected;
  const auto full = Archipelago<GaState>(4, Ga(), isl, StartGa);
  for (int r = 0; r < 4; ++r) {
    for (const MigrationReport& m : full[static_cast<std::size_t>(r)].migrations) {
      EXPECT_EQ(m.received, 2);
      for (int s : m.sources) EXPECT_NE(s, r) << "an island never receives its own emigrants";
    }
  }
  isl.topology = MigrationTopology::kRing;
  const auto ring = Archipelago<GaState>(4, Ga(), isl, StartGa);
  bool differs = false;
  for (int r = 0; r < 4; ++r) {
    differs = differs || !SameGa(full[static_cast<std::size_t>(r)].state, ring[static_cast<std::size_t>(r)].state);
  }
  EXPECT_TRUE(differs);
}

TEST(Islands, IslandsStopTogetherWhenOneStops) {
  // Island 1's observer asks to stop after generation 5: every island ends
  // after generation 5 with kUserStop.
  const auto out = Archipelago<GaState>(3, Ga(), IslandOptions{}, StartGa, [](int island, const GenerationRecord& rec) {
    return island == 1 && rec.generation == 5 ? Decision::kStop : Decision::kContinue;
  });
  for (const IslandOutcome& o : out) {
    EXPECT_EQ(o.summary.termination, Termination::kUserStop);
    EXPECT_EQ(o.summary.generations, 5);
  }
  EXPECT_NE(out[0].summary.message.find("island 1"), std::string::npos) << out[0].summary.message;
}

TEST(Islands, ResumedArchipelagoReplaysTheUninterruptedRun) {
  IslandOptions isl;
  isl.migration_interval = 2;
  const MemeticOptions o = Ga(9, 10);
  const auto reference = Archipelago<GaState>(2, o, isl, StartGa);
  // Stop everyone after generation 5 (mid-way between migrations), keep the states...
  const auto first = Archipelago<GaState>(2, o, isl, StartGa, [](int, const GenerationRecord& rec) {
    return rec.generation == 5 ? Decision::kStop : Decision::kContinue;
  });
  // ... and continue each island from its serialised state.
  const auto resumed = Archipelago<GaState>(2, o, isl, [&](const MemeticOptions&, int r) {
    return GaState::FromJson(first[static_cast<std::size_t>(r)].state);
  });
  for (int r = 0; r < 2; ++r) {
    EXPECT_TRUE(SameGa(resumed[static_cast<std::size_t>(r)].state, reference[static_cast<std::size_t>(r)].state))
        << "island " << r;
  }
}

TEST(Islands, InvalidOptionsAreRejectedWithTheFieldName) {
  IslandOptions o;
  o.migration_interval = 0;
  ASSERT_TRUE(Validate(o).has_value());
  EXPECT_NE(Validate(o)->find("migration_interval"), std::string::npos);
  o = IslandOptions{};
  o.migrants = 0;
  EXPECT_NE(Validate(o).value_or("").find("migrants"), std::string::npos);
  o.migrants = 12;
  EXPECT_NE(Validate(o, 12).value_or("").find("population"), std::string::npos);
  EXPECT_FALSE(Validate(IslandOptions{}, 12).has_value());
  EXPECT_EQ(MigrationTopologyFromString("ring"), MigrationTopology::kRing);
  EXPECT_EQ(MigrationTopologyFromString("fully_connected"), MigrationTopology::kFullyConnected);
  EXPECT_FALSE(MigrationTopologyFromString("star").has_value());
  // Through RunIsland: a kFailure Summary, no exception, no collective.
  Problem p = Rastrigin();
  GaState s = GaState::Start(p.bounds(), Ga().ga);
  SingleProcess one;
  IslandOptions bad;
  bad.migrants = 40;
  EXPECT_EQ(RunIsland(p, s, Ga(), bad, one).termination, Termination::kFailure);
}

TEST(Islands, ChampionIsTheBestOverIslandsTiesToTheLowerIsland) {
  ThreadRanks world(3);
  std::vector<Champion> got(3);
  world.Run([&](Communicator& comm) {
    const double f[] = {2.0, 1.0, 1.0};
    got[static_cast<std::size_t>(comm.rank())] =
        FindChampion({static_cast<double>(comm.rank()), 0.5}, f[comm.rank()], comm);
  });
  for (const Champion& c : got) {
    EXPECT_EQ(c.island, 1);
    EXPECT_EQ(c.f, 1.0);
    EXPECT_EQ(c.x, (Genome{1.0, 0.5}));
  }
}

TEST(MasterWorker, DistributedEvaluationIsTheSingleProcessRunBitForBit) {
  // A noisy problem keyed by (generation, index), like the campaign's
  // objective: spreading the batch must not change any value.
  struct Noisy {
    Bounds bounds() const { return Rastrigin().bounds(); }
    std::vector<double> fitness(const Batch& x, const BatchContext& ctx) const {
      std::vector<double> f;
      for (std::size_t i = 0; i < x.size(); ++i) {
        flctune::Stream s({7, flctune::Purpose::kGeneric, ctx.generation, ctx.IndexOf(i), 0});
        double v = 0.0;
        for (double xi : x[i]) v += xi * xi;
        f.push_back(v + 0.1 * s.Uniform());
      }
      return f;
    }
  };
  for (Method m : {Method::kGaNlopt, Method::kPso}) {
    MemeticOptions o = Ga();
    o.method = m;
    o.nlopt.max_evaluations = 25;
    o.pso.swarm_size = 10;
    Problem single(Noisy{}, "noisy");
    const Summary reference = Optimize(single, o);
    for (int ranks : {2, 3}) {
      ThreadRanks world(ranks);
      Summary got;
      world.Run([&](Communicator& comm) {
        Problem local(Noisy{}, "noisy");
        if (comm.rank() != 0) {
          ServeEvaluations(local, comm);
          return;
        }
        Problem p = DistributedProblem(local, comm);
        got = Optimize(p, o);
        ReleaseWorkers(comm);
      });
      EXPECT_EQ(got.best_x, reference.best_x) << ToString(m) << ", " << ranks << " ranks";
      EXPECT_EQ(got.best_f, reference.best_f);
      EXPECT_EQ(got.evaluations, reference.evaluations);
      ASSERT_EQ(got.history.size(), reference.history.size());
      for (std::size_t g = 0; g < got.history.size(); ++g) EXPECT_EQ(got.history[g].mean_f, reference.history[g].mean_f);
    }
  }
}

TEST(MasterWorker, RolesAreChecked) {
  SingleProcess one;
  Problem p = Rastrigin();
  EXPECT_THROW(ServeEvaluations(p, one), std::logic_error);  // rank 0 is the master
  ThreadRanks world(2);
  world.Run([&](Communicator& comm) {
    Problem local = Rastrigin();
    if (comm.rank() == 1) {
      EXPECT_THROW(DistributedProblem(local, comm), std::logic_error);
      ServeEvaluations(local, comm);
    } else {
      ReleaseWorkers(comm);
    }
  });
}
