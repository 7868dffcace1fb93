// GA: accuracy at a fixed budget, feasibility, thread independence,
// bit-exact checkpoint/resume, NaN survival, stopping rules, options.
#include "flctune/optimizers/ga.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "flctune/optimizers/checkpoint.hpp"
#include "optimizers/test_support.hpp"

namespace flctune::opt {
namespace {

using testing::AccuracyRow;
using testing::BoundsChecker;
using testing::Budget;
using testing::kAccuracyTable;

// Accuracy: testing::kAccuracyTable, the ga column.
class GaAccuracy : public ::testing::TestWithParam<AccuracyRow> {};

TEST_P(GaAccuracy, ReachesDocumentedValueWithinBudgetAndStaysInBounds) {
  testing::ExpectAccuracy<GaOptions>(GetParam(), GetParam().ga, "ga");
}
INSTANTIATE_TEST_SUITE_P(Table, GaAccuracy, ::testing::ValuesIn(kAccuracyTable),
                         [](const auto& row_info) { return testing::RowName(row_info.param); });

TEST(Ga, SameSeedSameRunAndOneVersusTwoThreadsIdentical) {
  const TestFunction f = TestFunction::Make(TestFunctionKind::kRastrigin, 10);
  GaOptions options;
  options.seed = 42;
  GaState one = GaState::Start(f.box, options), two = one;
  Problem p1(f), p2(f);
  p1.set_threads(1);
  p2.set_threads(2);
  opt::Run(p1, one, Budget(2000));
  opt::Run(p2, two, Budget(2000));
  EXPECT_TRUE(one == two);
  EXPECT_EQ(one.population(), two.population());
  GaState other = GaState::Start(f.box, [] { GaOptions o; o.seed = 43; return o; }());
  Problem p3(f);
  opt::Run(p3, other, Budget(2000));
  EXPECT_FALSE(one == other);
}

TEST(Ga, KilledAndResumedFromCheckpointEqualsUninterruptedRun) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("flctune_ga_resume_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "ga.json").string();
  const TestFunction f = TestFunction::Make(TestFunctionKind::kAckley, 10);
  GaOptions options;
  options.seed = 7;
  options.reevaluate_elites = true;  // exercises the noisy-fitness path too
  StoppingOptions stop;
  stop.max_generations = 40;

  // Uninterrupted run; it checkpoints every generation, and we keep the
  // checkpoint of generation 13 as if the process had been killed after it.
  GaState full = GaState::Start(f.box, options);
  Problem p_full(f);
  const Summary s_full = opt::Run(p_full, full, stop, [&](const GenerationRecord& r) {
    if (r.generation <= 13) WriteCheckpointAtomic(path, full.ToJson());
    return Decision::kContinue;
  });
  ASSERT_EQ(s_full.termination, Termination::kMaxGenerations);

  GaState resumed = GaState::FromJson(ReadCheckpoint(path));
  EXPECT_EQ(resumed.generation(), 13);
  Problem p_resumed(f);
  const Summary s_resumed = opt::Run(p_resumed, resumed, stop);
  EXPECT_TRUE(resumed == full);
  EXPECT_EQ(resumed.population(), full.population());
  EXPECT_EQ(s_resumed.best_f, s_full.best_f);
  EXPECT_EQ(s_resumed.best_x, s_full.best_x);
  EXPECT_EQ(s_resumed.evaluations, s_full.evaluations);
  EXPECT_EQ(s_resumed.termination, s_full.termination);
  fs::remove_all(dir);
}

TEST(Ga, StoppedByObserverSerialisedAndContinuedEqualsUninterrupted) {
  const TestFunction f = TestFunction::Make(TestFunctionKind::kRosenbrock, 10);
  GaOptions options;
  options.seed = 3;
  const StoppingOptions stop = Budget(3000);
  Problem p1(f);
  GaState full = GaState::Start(f.box, options);
  opt::Run(p1, full, stop);

  Problem p2(f);
  GaState part = GaState::Start(f.box, options);
  const Summary first = opt::Run(p2, part, stop, [](const GenerationRecord& r) {
    return r.generation == 9 ? Decision::kStop : Decision::kContinue;
  });
  EXPECT_EQ(first.termination, Termination::kUserStop);
  EXPECT_EQ(first.generations, 9);
  GaState back = GaState::FromJson(nlohmann::json::parse(part.ToJson().dump()));
  EXPECT_TRUE(back == part);
  Problem p3(f);
  const Summary rest = opt::Run(p3, back, stop);
  EXPECT_EQ(rest.termination, Termination::kMaxEvaluations);
  EXPECT_TRUE(back == full);
  EXPECT_EQ(back.evaluations(), full.evaluations());
}

TEST(Ga, SurvivesNanFitnessAndCountsIt) {
  // NaN on the right half of the box; the optimum lies in the left half.
  const TestFunction sphere = TestFunction::Make(TestFunctionKind::kSphere, 5);
  Problem problem = Problem::FromFunction(sphere.box, [&](const Genome& x) {
    if (x[0] > 0.0) return std::numeric_limits<double>::quiet_NaN();
    Genome y = x;
    y[0] = x[0] - (-2.0) + sphere.optimum[0];  // optimum of x[0] moved to -2
    return sphere.evaluate(y);
  });
  const Summary s = opt::Run(problem, GaOptions{}, Budget(4000));
  EXPECT_GT(s.nonfinite_evaluations, 0u);
  EXPECT_EQ(s.nonfinite_evaluations, problem.nonfinite_evaluations());
  EXPECT_TRUE(s.IsSolutionUsable());
  EXPECT_LT(s.best_f, 1e-3);
  EXPECT_LE(s.best_x[0], 0.0);
  for (const auto& r : s.history) {
    EXPECT_FALSE(std::isnan(r.best_f));
    EXPECT_FALSE(std::isnan(r.mean_f));
  }
}

TEST(Ga, AllNanStillTerminatesWithUnusableSolution) {
  Problem problem = Problem::FromFunction(Bounds{{0, 0}, {1, 1}},
                                          [](const Genome&) { return std::numeric_limits<double>::quiet_NaN(); });
  StoppingOptions stop;
  stop.max_generations = 3;
  const Summary s = opt::Run(problem, GaOptions{}, stop);
  EXPECT_EQ(s.termination, Termination::kMaxGenerations);
  EXPECT_FALSE(s.IsSolutionUsable());
  EXPECT_EQ(s.nonfinite_evaluations, s.evaluations);
}

TEST(Ga, StoppingRules) {
  const TestFunction f = TestFunction::Make(TestFunctionKind::kSphere, 4);
  {
    Problem p(f);
    StoppingOptions stop;
    stop.target_f = 1e-2;
    const Summary s = opt::Run(p, GaOptions{}, stop);
    EXPECT_EQ(s.termination, Termination::kConverged) << s.Brief();
    EXPECT_LE(s.best_f, 1e-2);
    EXPECT_GT(s.history[s.history.size() - 2].best_f, 1e-2);  // stopped at the first generation that met it
  }
  {
    Problem p = Problem::FromFunction(f.box, [](const Genome&) { return 1.0; });
    StoppingOptions stop;
    stop.stagnation_generations = 5;
    const Summary s = opt::Run(p, GaOptions{}, stop);
    EXPECT_EQ(s.termination, Termination::kStagnation);
    EXPECT_EQ(s.generations, 5);
  }
  {
    Problem p(f);
    const Summary s = opt::Run(p, GaOptions{}, Budget(1000));
    EXPECT_EQ(s.termination, Termination::kMaxEvaluations);
    EXPECT_LE(s.evaluations, 1000u);
    EXPECT_GT(s.evaluations + 32, 1000u);  // stopped only when the next batch (32) did not fit
  }
  {
    Problem p(f);
    StoppingOptions stop;
    stop.max_generations = 7;
    const Summary s = opt::Run(p, GaOptions{}, stop);
    EXPECT_EQ(s.termination, Termination::kMaxGenerations);
    EXPECT_EQ(s.generations, 7);
    EXPECT_EQ(s.history.size(), 8u);
    EXPECT_EQ(s.evaluations, 40u + 7u * 32u);  // elites are not re-evaluated by default
  }
  {
    Problem p(f);
    const Summary s = opt::Run(p, GaOptions{}, Budget(10));
    EXPECT_EQ(s.termination, Termination::kFailure);
    EXPECT_NE(s.message.find("smaller than the initial population"), std::string::npos);
  }
}

TEST(Ga, WallTimeLimitStopsARunOfSlowEvaluations) {
  Problem p = Problem::FromFunction(Bounds{{0}, {1}}, [](const Genome& x) {
    volatile double s = 0;
    for (int i = 0; i < 200000; ++i) s = s + x[0];
    return static_cast<double>(s);
  });
  StoppingOptions stop;
  stop.max_generations = 1 << 30;
  stop.max_wall_time_s = 0.05;
  const Summary s = opt::Run(p, GaOptions{}, stop);
  EXPECT_EQ(s.termination, Termination::kMaxWallTime) << s.Brief();
  EXPECT_GE(s.history.back().elapsed_s, 0.05);
}

TEST(Ga, ManualAskTellLoopEqualsRun) {
  // The campaign layer drives generations itself; it must get the same run.
  const TestFunction f = TestFunction::Make(TestFunctionKind::kAckley, 6);
  StoppingOptions stop;
  stop.max_generations = 15;
  Problem p1(f);
  const Summary s = opt::Run(p1, GaOptions{}, stop);
  GaState state = GaState::Start(f.box, GaOptions{});
  Problem p2(f);
  for (int g = 0; g <= 15; ++g) {
    const Batch& batch = state.Ask();
    BatchContext ctx;
    ctx.generation = static_cast<std::uint64_t>(g);
    ctx.index = state.AskSlots();
    state.Tell(p2.Evaluate(batch, ctx));
  }
  EXPECT_EQ(state.best_f(), s.best_f);
  EXPECT_EQ(state.best_x(), s.best_x);
  EXPECT_EQ(state.evaluations(), s.evaluations);
  EXPECT_TRUE(GaSpecs().parallel_evaluation);
  EXPECT_FALSE(GaSpecs().needs_gradient);
}

TEST(Ga, BestSoFarIsMonotoneAndRecordsAreConsistent) {
  const TestFunction f = TestFunction::Make(TestFunctionKind::kGriewank, 10);
  Problem p(f);
  const Summary s = opt::Run(p, GaOptions{}, Budget(3000));
  for (std::size_t i = 1; i < s.history.size(); ++i) {
    EXPECT_LE(s.history[i].best_f, s.history[i - 1].best_f);
    EXPECT_GT(s.history[i].evaluations, s.history[i - 1].evaluations);
    EXPECT_EQ(s.history[i].generation, static_cast<int>(i));
    EXPECT_GE(s.history[i].mean_f, s.history[i].best_f);
    EXPECT_GE(s.history[i].diversity, 0.0);
  }
  EXPECT_GT(s.history.front().diversity, s.history.back().diversity);  // the population converges
  EXPECT_NE(s.Brief().find("ga: max_evaluations"), std::string::npos) << s.Brief();
  EXPECT_NE(s.Full().find("gen"), std::string::npos);
}

TEST(Ga, ExceptionFromProblemGivesFailureSummary) {
  Problem p = Problem::FromFunction(Bounds{{0}, {1}}, [](const Genome& x) -> double {
    if (x[0] > 0.9) throw std::runtime_error("simulator exploded");
    return x[0];
  });
  const Summary s = opt::Run(p, GaOptions{}, Budget(4000));
  EXPECT_EQ(s.termination, Termination::kFailure);
  EXPECT_NE(s.message.find("simulator exploded"), std::string::npos);
}

TEST(Ga, ValidateNamesFieldValueAndRule) {
  GaOptions o;
  EXPECT_FALSE(Validate(o));
  o.crossover_rate = 1.3;
  EXPECT_EQ(*Validate(o), "GaOptions::crossover_rate = 1.3; must be in [0, 1]");
  o = GaOptions{};
  o.population_size = 3;
  EXPECT_NE(Validate(o)->find("GaOptions::population_size = 3"), std::string::npos);
  o = GaOptions{};
  o.elites = 37;
  EXPECT_NE(Validate(o)->find("GaOptions::elites = 37"), std::string::npos);
  o = GaOptions{};
  o.tournament_size = 0;
  EXPECT_NE(Validate(o)->find("tournament_size"), std::string::npos);
  o = GaOptions{};
  o.sbx_eta = std::nan("");
  EXPECT_NE(Validate(o)->find("sbx_eta"), std::string::npos);
  o = GaOptions{};
  o.cull_fraction = 0.6;
  EXPECT_NE(Validate(o)->find("cull_fraction = 0.6"), std::string::npos);
  EXPECT_THROW(GaState::Start(Bounds{{0}, {1}}, o), std::invalid_argument);
  Problem p = Problem::FromFunction(Bounds{{0}, {1}}, [](const Genome& x) { return x[0]; });
  const Summary s = opt::Run(p, o, StoppingOptions{});
  EXPECT_EQ(s.termination, Termination::kFailure);
  EXPECT_EQ(p.evaluations(), 0u);
}

TEST(GaState, AskIsIdempotentAndTellChecksItsInput) {
  GaState s = GaState::Start(Bounds{{0, 0}, {1, 1}}, GaOptions{});
  EXPECT_THROW(s.Tell(std::vector<double>(40, 0.0)), std::logic_error);
  const Batch first = s.Ask();
  EXPECT_EQ(first.size(), 40u);
  EXPECT_EQ(s.Ask(), first);
  EXPECT_THROW(s.Tell(std::vector<double>(39, 0.0)), std::invalid_argument);
  std::vector<double> f(40);
  for (std::size_t i = 0; i < f.size(); ++i) f[i] = first[i][0] + first[i][1];
  const GenerationRecord r = s.Tell(f);
  EXPECT_EQ(r.generation, 0);
  EXPECT_EQ(s.evaluations(), 40u);
  EXPECT_EQ(s.Ask().size(), 32u);  // 40 - 8 elites; the 2 immigrants are part of the batch
  EXPECT_EQ(s.AskSlots().front(), 8u);
}

TEST(GaState, InitialGenomesSeedThePopulationAndInjectReplacesTheWorst) {
  const TestFunction f = TestFunction::Make(TestFunctionKind::kSphere, 3);
  GaState s = GaState::Start(f.box, GaOptions{}, {f.optimum});
  EXPECT_EQ(s.Ask()[0], f.optimum);
  Problem p(f);
  s.Tell(p.Evaluate(s.Ask(), BatchContext{}));
  EXPECT_EQ(s.best_f(), 0.0);
  EXPECT_THROW(GaState::Start(f.box, GaOptions{}, {{100.0, 0.0, 0.0}}), std::invalid_argument);

  GaState t = GaState::Start(f.box, GaOptions{});
  t.Tell(p.Evaluate(t.Ask(), BatchContext{}));
  const double worst = *std::max_element(t.fitness().begin(), t.fitness().end());
  t.Inject(f.optimum, 0.0, 5);
  EXPECT_EQ(t.best_f(), 0.0);
  EXPECT_EQ(t.best_x(), f.optimum);
  EXPECT_EQ(t.evaluations(), 45u);
  EXPECT_EQ(*std::max_element(t.fitness().begin(), t.fitness().end()) < worst, true);
  EXPECT_EQ(t.Best(1).front().second, 0.0);
  EXPECT_THROW(t.Inject({99, 99, 99}, 0.0), std::invalid_argument);
}

TEST(GaState, FromJsonRejectsBadStatesNamingTheField) {
  GaState s = GaState::Start(Bounds{{0, 0}, {1, 1}}, GaOptions{});
  Problem p = Problem::FromFunction(Bounds{{0, 0}, {1, 1}}, [](const Genome& x) { return x[0]; });
  s.Tell(p.Evaluate(s.Ask(), BatchContext{}));
  nlohmann::json j = s.ToJson();
  EXPECT_TRUE(GaState::FromJson(j) == s);
  nlohmann::json missing = j;
  missing.erase("population");
  try {
    GaState::FromJson(missing);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'population'"), std::string::npos) << e.what();
  }
  nlohmann::json bad = j;
  bad["fitness"][0] = "not-a-number";
  EXPECT_THROW(GaState::FromJson(bad), std::invalid_argument);
  bad = j;
  bad["population"][0][0] = EncodeDouble(5.0);  // outside the box
  EXPECT_THROW(GaState::FromJson(bad), std::invalid_argument);
  bad = j;
  bad["format"] = "flctune.opt.pso_state";
  EXPECT_THROW(GaState::FromJson(bad), std::invalid_argument);
  bad = j;
  bad["options"]["crossover_rate"] = EncodeDouble(2.0);
  EXPECT_THROW(GaState::FromJson(bad), std::invalid_argument);
}

}  // namespace
}  // namespace flctune::opt
