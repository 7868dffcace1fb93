// PSO: accuracy at a fixed budget, feasibility, thread independence,
// bit-exact checkpoint/resume, NaN survival, variants, options.
#include "flctune/optimizers/pso.hpp"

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

// Accuracy: testing::kAccuracyTable, the pso column.
class PsoAccuracy : public ::testing::TestWithParam<AccuracyRow> {};

TEST_P(PsoAccuracy, ReachesDocumentedValueWithinBudgetAndStaysInBounds) {
  testing::ExpectAccuracy<PsoOptions>(GetParam(), GetParam().pso, "pso");
}
INSTANTIATE_TEST_SUITE_P(Table, PsoAccuracy, ::testing::ValuesIn(kAccuracyTable),
                         [](const auto& row_info) { return testing::RowName(row_info.param); });

TEST(Pso, EveryVariantAndTopologyStaysFeasibleAndImproves) {
  for (PsoVariant variant : {PsoVariant::kConstriction, PsoVariant::kInertia}) {
    for (Topology topology : {Topology::kGlobalBest, Topology::kRing}) {
      BoundsChecker checker{TestFunction::Make(TestFunctionKind::kAckley, 10)};
      Problem problem(checker);
      PsoOptions o;
      o.variant = variant;
      o.topology = topology;
      if (variant == PsoVariant::kInertia) o.c1 = o.c2 = 2.0;
      o.max_velocity_fraction = 1.0;  // hit the walls often
      const Summary s = opt::Run(problem, o, Budget(4000));
      EXPECT_EQ(*checker.outside, 0) << ToString(variant) << "/" << ToString(topology);
      EXPECT_LT(s.best_f, 0.5 * s.initial_f) << ToString(variant) << "/" << ToString(topology);
    }
  }
}

TEST(Pso, OneVersusTwoThreadsIdentical) {
  const TestFunction f = TestFunction::Make(TestFunctionKind::kRastrigin, 10);
  PsoOptions options;
  options.seed = 42;
  PsoState one = PsoState::Start(f.box, options), two = one;
  Problem p1(f), p2(f);
  p1.set_threads(1);
  p2.set_threads(2);
  opt::Run(p1, one, Budget(2000));
  opt::Run(p2, two, Budget(2000));
  EXPECT_TRUE(one == two);
  EXPECT_EQ(one.positions(), two.positions());
  EXPECT_EQ(one.velocities(), two.velocities());
}

TEST(Pso, KilledAndResumedFromCheckpointEqualsUninterruptedRun) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("flctune_pso_resume_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "pso.json").string();
  const TestFunction f = TestFunction::Make(TestFunctionKind::kGriewank, 10);
  StoppingOptions stop;
  stop.max_generations = 40;
  for (PsoVariant variant : {PsoVariant::kConstriction, PsoVariant::kInertia}) {
    PsoOptions options;
    options.seed = 11;
    options.variant = variant;
    options.inertia_generations = 30;
    PsoState full = PsoState::Start(f.box, options);
    Problem p_full(f);
    const Summary s_full = opt::Run(p_full, full, stop, [&](const GenerationRecord& r) {
      if (r.generation <= 17) WriteCheckpointAtomic(path, full.ToJson());
      return Decision::kContinue;
    });
    PsoState resumed = PsoState::FromJson(ReadCheckpoint(path));
    EXPECT_EQ(resumed.generation(), 17);
    Problem p_resumed(f);
    const Summary s_resumed = opt::Run(p_resumed, resumed, stop);
    EXPECT_TRUE(resumed == full) << ToString(variant);
    EXPECT_EQ(s_resumed.best_f, s_full.best_f);
    EXPECT_EQ(s_resumed.best_x, s_full.best_x);
    EXPECT_EQ(s_resumed.evaluations, s_full.evaluations);
  }
  fs::remove_all(dir);
}

TEST(Pso, SurvivesNanFitnessAndCountsIt) {
  const TestFunction sphere = TestFunction::Make(TestFunctionKind::kSphere, 5);
  Problem problem = Problem::FromFunction(sphere.box, [&](const Genome& x) {
    // NaN in a slab that does not contain the optimum.
    return std::fabs(x[1] - sphere.optimum[1]) > 2.0 ? std::numeric_limits<double>::quiet_NaN() : sphere.evaluate(x);
  });
  const Summary s = opt::Run(problem, PsoOptions{}, Budget(4000));
  EXPECT_GT(s.nonfinite_evaluations, 0u);
  EXPECT_EQ(s.nonfinite_evaluations, problem.nonfinite_evaluations());
  EXPECT_TRUE(s.IsSolutionUsable());
  EXPECT_LT(s.best_f, 1e-4);
}

TEST(Pso, ValidateNamesFieldValueAndRule) {
  PsoOptions o;
  EXPECT_FALSE(Validate(o));
  o.chi = 1.5;
  EXPECT_EQ(*Validate(o), "PsoOptions::chi = 1.5; must be in (0, 1]");
  o = PsoOptions{};
  o.ring_radius = 21;
  EXPECT_EQ(*Validate(o), "PsoOptions::ring_radius = 21; must be in [1, swarm_size / 2 = 20]");
  o = PsoOptions{};
  o.max_velocity_fraction = 0;
  EXPECT_NE(Validate(o)->find("max_velocity_fraction = 0"), std::string::npos);
  o = PsoOptions{};
  o.swarm_size = 1;
  EXPECT_NE(Validate(o)->find("swarm_size = 1"), std::string::npos);
  EXPECT_THROW(PsoState::Start(Bounds{{0}, {1}}, o), std::invalid_argument);
}

TEST(Pso, EnumsRoundTripThroughStrings) {
  for (PsoVariant v : {PsoVariant::kConstriction, PsoVariant::kInertia}) EXPECT_EQ(*PsoVariantFromString(ToString(v)), v);
  for (Topology t : {Topology::kGlobalBest, Topology::kRing}) EXPECT_EQ(*TopologyFromString(ToString(t)), t);
  EXPECT_EQ(ToString(Topology::kGlobalBest), "gbest");
  EXPECT_EQ(ToString(PsoVariant::kInertia), "inertia");
  EXPECT_FALSE(TopologyFromString("star"));
}

TEST(PsoState, AskTellInjectAndJsonChecks) {
  const TestFunction f = TestFunction::Make(TestFunctionKind::kSphere, 3);
  PsoState s = PsoState::Start(f.box, PsoOptions{}, {f.optimum});
  EXPECT_THROW(s.Tell(std::vector<double>(40, 0.0)), std::logic_error);
  const Batch first = s.Ask();
  EXPECT_EQ(first[0], f.optimum);
  EXPECT_EQ(s.Ask(), first);
  EXPECT_THROW(s.Tell(std::vector<double>(3, 0.0)), std::invalid_argument);
  Problem p(f);
  s.Tell(p.Evaluate(s.Ask(), BatchContext{}));
  EXPECT_EQ(s.best_f(), 0.0);
  PsoState t = PsoState::Start(f.box, PsoOptions{});
  t.Tell(p.Evaluate(t.Ask(), BatchContext{}));
  t.Inject(f.optimum, 0.0, 3);
  EXPECT_EQ(t.best_f(), 0.0);
  EXPECT_EQ(t.Best(1).front().first, f.optimum);
  EXPECT_EQ(t.evaluations(), 43u);
  nlohmann::json j = t.ToJson();
  EXPECT_TRUE(PsoState::FromJson(nlohmann::json::parse(j.dump())) == t);
  j.erase("velocities");
  EXPECT_THROW(PsoState::FromJson(j), std::invalid_argument);
  j = t.ToJson();
  j["options"]["topology"] = "star";
  EXPECT_THROW(PsoState::FromJson(j), std::invalid_argument);
}

}  // namespace
}  // namespace flctune::opt
