// Memetic methods (GA+NLopt, PSO+NLopt) and the method-string entry point.
#include "flctune/optimizers/memetic.hpp"

#include <gtest/gtest.h>

#include "optimizers/test_support.hpp"

namespace flctune::opt {
namespace {

using testing::BoundsChecker;

MemeticOptions WithBudget(Method m, std::uint64_t evaluations) {
  MemeticOptions o;
  o.method = m;
  o.stopping.max_generations = 1 << 30;
  o.stopping.max_evaluations = evaluations;
  return o;
}

TEST(Memetic, RefinementBeatsThePureMethodOnASmoothFunctionAtEqualBudget) {
  const TestFunction f = TestFunction::Make(TestFunctionKind::kSphere, 10);
  for (auto [pure, hybrid] : {std::pair{Method::kGa, Method::kGaNlopt}, std::pair{Method::kPso, Method::kPsoNlopt}}) {
    Problem p1(f), p2(f);
    const Summary a = Optimize(p1, WithBudget(pure, 3000));
    const Summary b = Optimize(p2, WithBudget(hybrid, 3000));
    EXPECT_LE(b.evaluations, 3000u);
    EXPECT_EQ(b.evaluations, p2.evaluations());
    EXPECT_LT(b.best_f, a.best_f * 1e-3) << ToString(hybrid) << " " << b.Brief();
    EXPECT_NE(b.message.find("end refinement nlopt:bobyqa"), std::string::npos) << b.message;
    EXPECT_EQ(b.method, ToString(hybrid));
  }
}

TEST(Memetic, PeriodicRefinementStaysInBudgetAndInBounds) {
  BoundsChecker checker{TestFunction::Make(TestFunctionKind::kRosenbrock, 10)};
  Problem problem(checker);
  MemeticOptions o = WithBudget(Method::kGaNlopt, 6000);
  o.refine_every = 20;
  o.nlopt.max_evaluations = 300;
  std::vector<std::uint64_t> evaluations;
  const Summary s = Optimize(problem, o, [&](const GenerationRecord& r) {
    evaluations.push_back(r.evaluations);
    return Decision::kContinue;
  });
  EXPECT_LE(s.evaluations, 6000u);
  EXPECT_EQ(s.evaluations, problem.evaluations());
  EXPECT_EQ(*checker.outside, 0);
  // A refinement after generation 20 shows as a jump of more than one batch.
  ASSERT_GT(evaluations.size(), 21u);
  EXPECT_GT(evaluations[20] - evaluations[19], 32u);
  EXPECT_LT(s.best_f, 1.0) << s.Brief();
}

TEST(Memetic, ObserverStopSkipsTheEndRefinementSoResumeRefinesOnce) {
  const TestFunction f = TestFunction::Make(TestFunctionKind::kSphere, 5);
  const MemeticOptions o = WithBudget(Method::kPsoNlopt, 2000);
  Problem p_full(f);
  PsoState full = PsoState::Start(f.box, o.pso);
  const Summary s_full = Optimize(p_full, full, o);

  Problem p_part(f);
  PsoState part = PsoState::Start(f.box, o.pso);
  const Summary first = Optimize(p_part, part, o, [](const GenerationRecord& r) {
    return r.generation == 5 ? Decision::kStop : Decision::kContinue;
  });
  EXPECT_EQ(first.termination, Termination::kUserStop);
  EXPECT_EQ(first.evaluations, 6u * 40u);  // no refinement yet
  PsoState back = PsoState::FromJson(part.ToJson());
  Problem p_rest(f);
  const Summary rest = Optimize(p_rest, back, o);
  EXPECT_EQ(rest.best_f, s_full.best_f);
  EXPECT_EQ(rest.best_x, s_full.best_x);
  EXPECT_EQ(rest.evaluations, s_full.evaluations);
  EXPECT_TRUE(back == full);
}

TEST(Memetic, PeriodicRefinementResumesBitIdentically) {
  const TestFunction f = TestFunction::Make(TestFunctionKind::kRosenbrock, 6);
  MemeticOptions o = WithBudget(Method::kGaNlopt, 5000);
  o.refine_every = 5;
  o.nlopt.max_evaluations = 100;
  Problem p_full(f);
  GaState full = GaState::Start(f.box, o.ga);
  const Summary s_full = Optimize(p_full, full, o);

  Problem p_part(f);
  GaState part = GaState::Start(f.box, o.ga);
  Optimize(p_part, part, o, [](const GenerationRecord& r) {
    return r.generation == 10 ? Decision::kStop : Decision::kContinue;  // after the refinement of generation 10
  });
  EXPECT_EQ(part.evaluations(), 40u + 10u * 32u + 2u * 100u);
  GaState back = GaState::FromJson(nlohmann::json::parse(part.ToJson().dump()));
  Problem p_rest(f);
  const Summary rest = Optimize(p_rest, back, o);
  EXPECT_TRUE(back == full);
  EXPECT_EQ(rest.best_f, s_full.best_f);
  EXPECT_EQ(rest.evaluations, s_full.evaluations);
}

// ToJson(k) leaves the first k history records to the caller (the campaign
// appends them to history.jsonl); FromJson(j, those k) is the same state.
TEST(PopulationState, HistoryKeptElsewhereRoundTrips) {
  const TestFunction f = TestFunction::Make(TestFunctionKind::kRosenbrock, 4);
  for (Method m : {Method::kGa, Method::kPso, Method::kCmaes}) {
    MemeticOptions o = WithBudget(m, 1u << 30);
    o.stopping.max_generations = 6;
    Problem problem(f);
    PopulationState state = StartState(o, f.box, {});
    Optimize(problem, state, o);
    const std::vector<GenerationRecord>& all = state.history();
    ASSERT_EQ(all.size(), 7u) << ToString(m);
    const nlohmann::json j = nlohmann::json::parse(state.ToJson(4).dump());
    EXPECT_EQ(j.at("history_from").get<int>(), 4) << ToString(m);
    EXPECT_EQ(j.at("history").at("generation").size(), 3u) << ToString(m);
    const std::vector<GenerationRecord> earlier(all.begin(), all.begin() + 4);
    const PopulationState back = PopulationState::FromJson(j, earlier);
    EXPECT_EQ(back.ToJson().dump(), state.ToJson().dump()) << ToString(m);
    // Without the records it left out (or with too few) it is refused.
    EXPECT_THROW(PopulationState::FromJson(j), std::invalid_argument) << ToString(m);
    EXPECT_THROW(PopulationState::FromJson(j, {all.begin(), all.begin() + 3}), std::invalid_argument) << ToString(m);
    // k = 0 is the whole history, as before.
    EXPECT_FALSE(state.ToJson().contains("history_from")) << ToString(m);
  }
}

TEST(Memetic, ValidationAndMethodMismatch) {
  MemeticOptions o = WithBudget(Method::kGaNlopt, 100);
  o.nlopt.max_evaluations = 200;
  EXPECT_NE(Validate(o)->find("must exceed nlopt.max_evaluations = 200"), std::string::npos);
  Problem p = Problem::FromFunction(Bounds{{0}, {1}}, [](const Genome& x) { return x[0]; });
  EXPECT_EQ(Optimize(p, o).termination, Termination::kFailure);
  o = WithBudget(Method::kPso, 1000);
  GaState g = GaState::Start(p.bounds(), GaOptions{});
  const Summary s = Optimize(p, g, o);
  EXPECT_EQ(s.termination, Termination::kFailure);
  EXPECT_NE(s.message.find("cannot continue a GaState"), std::string::npos);
  EXPECT_EQ(p.evaluations(), 0u);
}

TEST(Memetic, RefineIncumbentForACallerDrivenLoop) {
  const TestFunction f = TestFunction::Make(TestFunctionKind::kSphere, 6);
  Problem problem(f);
  GaState s = GaState::Start(f.box, GaOptions{});
  EXPECT_THROW(RefineIncumbent(problem, s, NloptOptions{}), std::logic_error);
  s.Tell(problem.Evaluate(s.Ask(), BatchContext{}));
  const double before = s.best_f();
  const Summary r = RefineIncumbent(problem, s, NloptOptions{});
  EXPECT_LT(s.best_f(), before * 1e-3);
  EXPECT_EQ(s.best_f(), r.best_f);
  EXPECT_EQ(s.evaluations(), 40u + r.evaluations);
  EXPECT_EQ(s.evaluations(), problem.evaluations());
  EXPECT_EQ(s.Best(1).front().second, r.best_f);  // the refined point is in the population
  EXPECT_FALSE(NloptSpecs().parallel_evaluation);
}

TEST(Method, StringsOfTheCampaignToml) {
  for (Method m : {Method::kGa, Method::kPso, Method::kGaNlopt, Method::kPsoNlopt, Method::kCmaes, Method::kCmaesNlopt}) {
    EXPECT_EQ(*MethodFromString(ToString(m)), m);
  }
  EXPECT_EQ(ToString(Method::kPsoNlopt), "pso+nlopt");
  EXPECT_EQ(GlobalAlgorithm(Method::kCmaesNlopt), "cmaes");
  EXPECT_TRUE(UsesNlopt(Method::kCmaesNlopt));
  EXPECT_FALSE(UsesNlopt(Method::kCmaes));
  EXPECT_FALSE(MethodFromString("cma-es"));
}

// Population values 1 lower than refinement values: the stored incumbent
// value is "lucky" the way a noisy training best is. Starting from it, no
// refined point is kept; re-measured (reevaluate_start), the refinement
// moves and reports a truly better point as refined_x.
struct LuckyPopulation {
  Bounds box{std::vector<double>(4, -1.0), std::vector<double>(4, 1.0)};
  Bounds bounds() const { return box; }
  static double Sphere(const Genome& x) {
    double f = 0.0;
    for (double v : x) f += (v - 0.3) * (v - 0.3);
    return f;
  }
  std::vector<double> fitness(const Batch& batch, const BatchContext& context) const {
    std::vector<double> f;
    for (const Genome& x : batch) f.push_back(Sphere(x) - (context.kind == BatchKind::kPopulation ? 1.0 : 0.0));
    return f;
  }
};

TEST(Memetic, ReevaluatedStartLetsTheEndRefinementHelpUnderLuckyValues) {
  MemeticOptions o;
  o.method = Method::kCmaesNlopt;
  o.stopping = testing::Budget(200);
  o.nlopt.max_evaluations = 60;
  Problem stale_problem(LuckyPopulation{});
  const Summary stale = Optimize(stale_problem, o);
  ASSERT_FALSE(stale.refined_x.empty());
  EXPECT_EQ(stale.refined_x, stale.best_x) << "no refined point beats the lucky stored value";
  o.nlopt.reevaluate_start = true;
  Problem fresh_problem(LuckyPopulation{});
  const Summary fresh = Optimize(fresh_problem, o);
  ASSERT_FALSE(fresh.refined_x.empty());
  EXPECT_EQ(fresh.best_x, stale.best_x) << "the global stage is the same; the stored best stays";
  EXPECT_LT(LuckyPopulation::Sphere(fresh.refined_x), LuckyPopulation::Sphere(stale.best_x));
  EXPECT_EQ(fresh.refined_f, LuckyPopulation::Sphere(fresh.refined_x));
  EXPECT_EQ(fresh.evaluations, stale.evaluations) << "the start's re-measurement is inside the refinement budget";
}

}  // namespace
}  // namespace flctune::opt
