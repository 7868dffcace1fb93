// NSGA-II (optimizers/src/nsga2.cpp): the sort and the crowding distance
// against hand-computed fronts, constraint domination, convergence on ZDT1,
// bounds, NaN objectives, resume, and the single-objective registry entry.
#include "flctune/optimizers/nsga2.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "flctune/optimizers/memetic.hpp"
#include "flctune/optimizers/multiobjective_functions.hpp"
#include "flctune/optimizers/state.hpp"
#include "test_support.hpp"

namespace flctune::opt {
namespace {

using testing::Budget;
using Fronts = std::vector<std::vector<std::size_t>>;

constexpr double kInf = std::numeric_limits<double>::infinity();

// p3 is dominated by p1 only, p4 by p1, p2, p3, p5 by everything but p5;
// p6 duplicates p0 (equal points do not dominate each other).
const std::vector<ObjectiveVector> kPoints = {{1, 5}, {2, 3}, {3, 1}, {2, 4}, {4, 4}, {5, 5}, {1, 5}};

TEST(Nsga2, NonDominatedSortMatchesHandComputedFronts) {
  EXPECT_EQ(NonDominatedSort(kPoints), (Fronts{{0, 1, 2, 6}, {3}, {4}, {5}}));
  // Three objectives: (1,1,1) dominates all; the two middle points trade off.
  EXPECT_EQ(NonDominatedSort({{2, 2, 3}, {1, 1, 1}, {2, 3, 2}, {3, 3, 3}}), (Fronts{{1}, {0, 2}, {3}}));
  EXPECT_TRUE(NonDominatedSort({}).empty());
  EXPECT_THROW(NonDominatedSort({{1, 2}, {1}}), std::invalid_argument);
  EXPECT_THROW(NonDominatedSort({{1, std::nan("")}}), std::invalid_argument);
  EXPECT_THROW(NonDominatedSort(kPoints, {0, 0}), std::invalid_argument);
}

TEST(Nsga2, ConstraintDominationPutsInfeasiblePointsLast) {
  // p2 becomes infeasible: behind every feasible point, whatever its objectives.
  EXPECT_EQ(NonDominatedSort(kPoints, {0, 0, 0.5, 0, 0, 0, 0}), (Fronts{{0, 1, 6}, {3}, {4}, {5}, {2}}));
  // Among infeasible points the smaller violation wins; equal violations compare objectives.
  EXPECT_EQ(NonDominatedSort({{1, 1}, {0, 0}, {5, 5}, {2, 2}}, {2, 3, 2, 0}), (Fronts{{3}, {0}, {2}, {1}}));
  EXPECT_TRUE(ConstrainedDominates({9, 9}, 0, {0, 0}, 1e-9));
  EXPECT_FALSE(ConstrainedDominates({1, 1}, 0, {1, 1}, 0));
}

TEST(Nsga2, CrowdingDistanceMatchesHandComputedValues) {
  // a(0,4) b(1,2) c(3,1) d(4,0): ranges 4 and 4.
  // b: (3 - 0)/4 + (4 - 1)/4 = 1.5; c: (4 - 1)/4 + (2 - 0)/4 = 1.25; ends +inf.
  const std::vector<ObjectiveVector> points = {{9, 9}, {0, 4}, {1, 2}, {3, 1}, {4, 0}};
  const std::vector<double> d = CrowdingDistance(points, {1, 2, 3, 4});
  EXPECT_EQ(d, (std::vector<double>{kInf, 1.5, 1.25, kInf}));
  // A constant objective adds nothing; two members are both ends.
  EXPECT_EQ(CrowdingDistance({{1, 0}, {1, 1}, {1, 3}}, {0, 1, 2}), (std::vector<double>{kInf, 1.0, kInf}));
  EXPECT_EQ(CrowdingDistance({{1, 2}, {2, 1}}, {0, 1}), (std::vector<double>{kInf, kInf}));
  // Infinite values (failed genomes) give no NaN.
  for (double v : CrowdingDistance({{kInf, kInf}, {kInf, kInf}, {kInf, kInf}}, {0, 1, 2})) EXPECT_FALSE(std::isnan(v));
}

// Runs NSGA-II on a test problem for `generations`, counting genomes asked outside the box.
struct Zdt {
  MultiObjectiveFunctionDef def;
  long outside = 0;
  MultiObjectiveResult operator()(const Batch& batch, const BatchContext&) {
    MultiObjectiveResult r;
    for (const Genome& x : batch) {
      if (!def.box.Contains(x)) ++outside;
      for (double v : def.evaluate(x)) r.objectives.push_back(v);
    }
    return r;
  }
};

Summary RunZdt(Nsga2State& state, Zdt& zdt, int generations) {
  StoppingOptions stop;
  stop.max_generations = generations;
  return RunNsga2([&](const Batch& b, const BatchContext& c) { return zdt(b, c); }, state, stop);
}

double FrontHypervolume(const Nsga2State& s) {
  std::vector<std::pair<double, double>> points;
  for (const auto& member : s.Front()) points.emplace_back(member.second[0], member.second[1]);
  return Hypervolume2D(points, 1.1, 1.1);
}

TEST(Nsga2, ConvergesOnZdt1InsideTheBox) {
  // Optimal front f2 = 1 - sqrt(f1): hypervolume w.r.t. (1.1, 1.1) is
  // integral_0^1 (1.1 - (1 - sqrt f1)) df1 + 0.1 * 1.1 = 0.8767. 100 x 200 generations
  // (20,100 evaluations) reach > 0.86 (measured 0.8656, 0.8677 median, of seeds 1..3).
  for (std::uint64_t seed : {1, 2, 3}) {
    Zdt zdt{MultiObjectiveFunctionDef::Make(MultiObjectiveKind::kZdt1)};
    Nsga2Options o;
    o.objectives = 2;
    o.seed = seed;
    Nsga2State s = Nsga2State::Start(zdt.def.box, o);
    const Summary r = RunZdt(s, zdt, 200);
    EXPECT_EQ(r.termination, Termination::kMaxGenerations) << r.Full();
    EXPECT_EQ(r.evaluations, 20100u);
    EXPECT_EQ(zdt.outside, 0);
    for (const Genome& x : s.population()) EXPECT_TRUE(zdt.def.box.Contains(x));
    EXPECT_GT(FrontHypervolume(s), 0.86) << "seed " << seed;
    EXPECT_GE(s.Front().size(), 90u);
  }
}

TEST(Nsga2, NanObjectivesAreSurvivedAndNeverOnTheFront) {
  Zdt zdt{MultiObjectiveFunctionDef::Make(MultiObjectiveKind::kZdt1)};
  auto nan_half = [&](const Batch& batch, const BatchContext& c) {
    MultiObjectiveResult r = zdt(batch, c);
    for (std::size_t i = 0; i < batch.size(); ++i) {
      if (batch[i][1] > 0.5) r.objectives[2 * i + 1] = std::nan("");
    }
    return r;
  };
  Nsga2Options o;
  o.objectives = 2;
  Nsga2State s = Nsga2State::Start(zdt.def.box, o);
  StoppingOptions stop;
  stop.max_generations = 50;
  const Summary r = RunNsga2(nan_half, s, stop);
  EXPECT_EQ(r.termination, Termination::kMaxGenerations) << r.Full();
  EXPECT_GT(s.nonfinite_evaluations(), 20u);
  ASSERT_FALSE(s.Front().empty());
  for (const auto& member : s.Front()) {
    EXPECT_LE(member.first[1], 0.5);
    for (double v : member.second) EXPECT_TRUE(std::isfinite(v));
  }
  EXPECT_TRUE(std::isfinite(s.best_f()));
  // An all-NaN batch still gives a state that runs on.
  Nsga2State t = Nsga2State::Start(zdt.def.box, o);
  t.Ask();
  t.Tell(std::vector<double>(200, std::nan("")));
  EXPECT_EQ(t.nonfinite_evaluations(), 100u);
  EXPECT_TRUE(t.Front().empty());
  t.Ask();
  EXPECT_NO_THROW(t.Tell(std::vector<double>(200, 1.0)));
  EXPECT_FALSE(t.Front().empty());
}

TEST(Nsga2, ResumeIsBitIdentical) {
  Nsga2Options o;
  o.objectives = 3;
  o.population_size = 40;
  o.seed = 7;
  Zdt full_problem{MultiObjectiveFunctionDef::Make(MultiObjectiveKind::kDtlz2)};
  Nsga2State full = Nsga2State::Start(full_problem.def.box, o, {Genome(12, 0.25)});
  RunZdt(full, full_problem, 30);
  Zdt part_problem{full_problem.def};
  Nsga2State part = Nsga2State::Start(full_problem.def.box, o, {Genome(12, 0.25)});
  RunZdt(part, part_problem, 12);
  part.Ask();  // a pending batch is not part of the state
  const std::string text = part.ToJson().dump();
  Nsga2State back = Nsga2State::FromJson(nlohmann::json::parse(text));
  EXPECT_EQ(back.ToJson().dump(), text);
  EXPECT_TRUE(back == part);
  EXPECT_EQ(back.ranks(), part.ranks());
  RunZdt(back, part_problem, 30);
  EXPECT_TRUE(back == full);  // every field but the records' wall-clock elapsed_s
  // A bad state names its field.
  nlohmann::json bad = nlohmann::json::parse(text);
  bad["violations"] = nlohmann::json::array();
  try {
    Nsga2State::FromJson(bad);
    ADD_FAILURE() << "expected a throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("violations"), std::string::npos) << e.what();
  }
}

TEST(Nsga2, OptionsAndTellAreChecked) {
  Nsga2Options o;
  o.population_size = 7;
  EXPECT_NE(Validate(o)->find("population_size = 7"), std::string::npos);
  o = Nsga2Options{};
  o.objectives = 0;
  EXPECT_NE(Validate(o)->find("objectives"), std::string::npos);
  o = Nsga2Options{};
  o.sbx_eta = kInf;
  EXPECT_NE(Validate(o)->find("sbx_eta"), std::string::npos);
  o = Nsga2Options{};
  o.objectives = 2;
  o.population_size = 4;
  const Bounds box{{0, 0}, {1, 1}};
  EXPECT_THROW(Nsga2State::Start(box, o, {{2.0, 0.0}}), std::invalid_argument);
  Nsga2State s = Nsga2State::Start(box, o, {{0.25, 0.75}});
  EXPECT_THROW(s.Tell({}), std::logic_error);
  EXPECT_EQ(s.Ask().front(), (Genome{0.25, 0.75}));
  EXPECT_THROW(s.Tell({1, 2, 3}), std::invalid_argument);
  EXPECT_THROW(s.TellWithViolations(std::vector<double>(8, 1.0), {0}), std::invalid_argument);
  // A multi-objective state takes no scalar immigrant.
  s.Tell({0, 1, 1, 0, 1, 1, 0.5, 0.5});
  EXPECT_FALSE(s.Inject({0.5, 0.5}, -1.0, 3));
  EXPECT_EQ(s.evaluations(), 7u);
  EXPECT_EQ(s.Front().size(), 3u);  // (1,1) is dominated by (0.5,0.5)
}

TEST(Nsga2, IsASingleObjectiveMethodOfTheRegistry) {
  EXPECT_EQ(*MethodFromString("nsga2"), Method::kNsga2);
  const TestFunction f = TestFunction::Make(TestFunctionKind::kSphere, 5);
  MemeticOptions o;
  o.method = Method::kNsga2;
  o.nsga2.population_size = 20;
  o.stopping = Budget(4000);
  Problem one(f);
  one.set_threads(1);
  const Summary a = Optimize(one, o);
  Problem two(f);
  two.set_threads(2);
  const Summary b = Optimize(two, o);
  EXPECT_EQ(a.method, "nsga2");
  EXPECT_LE(a.evaluations, 4000u);
  EXPECT_LT(a.best_f, 1e-3) << a.Brief();
  EXPECT_EQ(a.best_x, b.best_x);
  PopulationState state = StartState(o, f.box);
  EXPECT_STREQ(state.format(), Nsga2State::kFormat);
  Problem q(f);
  o.stopping.max_generations = 3;
  Optimize(q, state, o);
  const PopulationState back = PopulationState::FromJson(state.ToJson());
  ASSERT_NE(back.As<Nsga2State>(), nullptr);
  EXPECT_TRUE(*back.As<Nsga2State>() == *state.As<Nsga2State>());
  // Injection replaces the worst member when better.
  Nsga2State n = *state.As<Nsga2State>();
  EXPECT_TRUE(n.Inject(f.optimum, 0.0, 5));
  EXPECT_EQ(n.best_f(), 0.0);
  EXPECT_EQ(n.Best(1).front().second, 0.0);
}

}  // namespace
}  // namespace flctune::opt
