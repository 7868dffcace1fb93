// CMA-ES (optimizers/src/cmaes.cpp): accuracy on the classic functions,
// covariance adaptation on a rotated ellipsoid, bounds, NaN fitness,
// determinism across threads and resume, and the memetic/island glue.
#include "flctune/optimizers/cmaes.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "flctune/base/random.hpp"
#include "flctune/optimizers/memetic.hpp"
#include "flctune/optimizers/state.hpp"
#include "test_support.hpp"

namespace flctune::opt {
namespace {

using testing::BoundsChecker;
using testing::Budget;

// Separable ellipsoid sum 10^(6 i/(n-1)) z_i^2 (condition 1e6), optionally
// rotated by a fixed random orthogonal matrix, optimum shifted as the test
// functions' (at 0.3 of the box), box [-5, 5]^n.
struct Ellipsoid {
  std::size_t n = 10;
  bool rotated = false;
  std::vector<double> rotation;  // n x n, row-major, orthogonal
  Genome optimum;
  static Ellipsoid Make(std::size_t n, bool rotated) {
    Ellipsoid e;
    e.n = n;
    e.rotated = rotated;
    e.optimum.assign(n, 0.0);
    Stream s({77, Purpose::kGeneric, n, 0, 0});
    for (std::size_t d = 0; d < n; ++d) e.optimum[d] = (d % 2 ? 1.5 : -1.5) + 0.5 * s.Uniform();
    // Gram-Schmidt on Gaussian vectors.
    e.rotation.assign(n * n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      std::vector<double> v(n);
      for (double& x : v) x = s.Normal();
      for (std::size_t j = 0; j < i; ++j) {
        double dot = 0;
        for (std::size_t k = 0; k < n; ++k) dot += v[k] * e.rotation[j * n + k];
        for (std::size_t k = 0; k < n; ++k) v[k] -= dot * e.rotation[j * n + k];
      }
      double norm = 0;
      for (double x : v) norm += x * x;
      norm = std::sqrt(norm);
      for (std::size_t k = 0; k < n; ++k) e.rotation[i * n + k] = v[k] / norm;
    }
    return e;
  }
  Bounds bounds() const { return {std::vector<double>(n, -5.0), std::vector<double>(n, 5.0)}; }
  double evaluate(const Genome& x) const {
    double f = 0;
    for (std::size_t i = 0; i < n; ++i) {
      double z = 0;
      if (rotated) {
        for (std::size_t k = 0; k < n; ++k) z += rotation[i * n + k] * (x[k] - optimum[k]);
      } else {
        z = x[i] - optimum[i];
      }
      f += std::pow(10.0, 6.0 * static_cast<double>(i) / static_cast<double>(n - 1)) * z * z;
    }
    return f;
  }
};

Summary RunCmaes(Problem& p, std::uint64_t seed, std::uint64_t budget, CmaesOptions o = {}) {
  o.seed = seed;
  return opt::Run(p, o, Budget(budget));
}

// Documented accuracy (optimizers/README.md, "CMA-ES"): seeds 1..3, defaults.
TEST(Cmaes, SphereEllipsoidRosenbrockReachTheDocumentedAccuracy) {
  for (std::uint64_t seed : {1, 2, 3}) {
    BoundsChecker sphere{TestFunction::Make(TestFunctionKind::kSphere, 10)};
    Problem ps(sphere);
    const Summary a = RunCmaes(ps, seed, 3000);
    EXPECT_LE(a.best_f, 1e-10) << "sphere10 seed " << seed;
    EXPECT_EQ(*sphere.outside, 0);
    EXPECT_EQ(a.evaluations, ps.evaluations());
    EXPECT_LE(a.evaluations, 3000u);

    Problem pe(Ellipsoid::Make(10, false));
    EXPECT_LE(RunCmaes(pe, seed, 10000).best_f, 1e-8) << "ellipsoid10 seed " << seed;

    BoundsChecker rosen{TestFunction::Make(TestFunctionKind::kRosenbrock, 10)};
    Problem pr(rosen);
    const double r = RunCmaes(pr, seed, 20000).best_f;
    std::printf("rosenbrock10 seed %d: %.3g\n", static_cast<int>(seed), r);
    EXPECT_LE(r, 1e-6) << "rosenbrock10 seed " << seed;
    EXPECT_EQ(*rosen.outside, 0);
  }
}

TEST(Cmaes, CovarianceAdaptsToARotatedEllipsoid) {
  // The rotated ellipsoid (condition 1e6) is as easy for CMA-ES as the
  // separable one: C learns the rotation. 12000 evaluations in 10-d.
  for (std::uint64_t seed : {1, 2, 3}) {
    Problem rotated(Ellipsoid::Make(10, true));
    CmaesOptions o;
    o.seed = seed;
    CmaesState s = CmaesState::Start(rotated.bounds(), o);
    const Summary r = opt::Run(rotated, s, Budget(12000));
    EXPECT_LE(r.best_f, 1e-8) << "seed " << seed << ": " << r.Brief();
    // The learned C is far from diagonal: the rotation shows in its
    // off-diagonal entries.
    double off = 0.0, diag = 0.0;
    const std::size_t n = 10;
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; j < n; ++j) (i == j ? diag : off) += std::fabs(s.covariance()[i * n + j]);
    }
    EXPECT_GT(off, 0.1 * diag) << "C stayed (nearly) diagonal on a rotated problem";
  }
  // A method without covariance learning on the same budget: the GA stays far off.
  Problem rotated(Ellipsoid::Make(10, true));
  EXPECT_GT(opt::Run(rotated, GaOptions{}, Budget(12000)).best_f, 1e-3);
}

TEST(Cmaes, BoundsAreRespectedWhenTheOptimumIsOnTheBoundary) {
  // f = sum (x - 7)^2 on [-5, 5]^n: the optimum is the corner x = 5; every
  // sample is repaired into the box, and the run converges to the corner.
  const std::size_t n = 8;
  std::shared_ptr<std::atomic<long>> outside = std::make_shared<std::atomic<long>>(0);
  const Bounds box{std::vector<double>(n, -5.0), std::vector<double>(n, 5.0)};
  Problem p = Problem::FromFunction(box, [box, outside](const Genome& x) {
    if (!box.Contains(x)) ++*outside;
    double f = 0;
    for (double v : x) f += (v - 7.0) * (v - 7.0);
    return f;
  });
  const Summary s = RunCmaes(p, 5, 2000);
  EXPECT_EQ(*outside, 0);
  EXPECT_NEAR(s.best_f, 4.0 * n, 1e-9);
  for (double v : s.best_x) EXPECT_NEAR(v, 5.0, 1e-9);
}

TEST(Cmaes, NanFitnessIsSurvived) {
  // NaN on half the box (x_0 > 0) and at random points elsewhere: those
  // are ranked last, counted, and the run still finds the sphere's optimum
  // shifted into the valid half.
  const Bounds box{std::vector<double>(6, -5.0), std::vector<double>(6, 5.0)};
  Problem p = Problem::FromFunction(box, [](const Genome& x) {
    if (x[0] > 0.0 || std::fmod(std::fabs(x[1]) * 1e4, 10.0) < 1.0) return std::numeric_limits<double>::quiet_NaN();
    double f = 0;
    for (double v : x) f += (v + 1.0) * (v + 1.0);
    return f;
  });
  const Summary s = RunCmaes(p, 3, 3000);
  EXPECT_TRUE(s.IsSolutionUsable()) << s.Full();
  EXPECT_LE(s.best_f, 1e-6) << s.Brief();
  EXPECT_GT(s.nonfinite_evaluations, 100u);
}

TEST(Cmaes, OneVersusTwoThreadsAndResumeAreBitIdentical) {
  const TestFunction f = TestFunction::Make(TestFunctionKind::kRastrigin, 8);
  CmaesOptions o;
  o.seed = 11;
  Problem one(f);
  one.set_threads(1);
  const Summary a = opt::Run(one, o, Budget(6000));
  Problem two(f);
  two.set_threads(2);
  const Summary b = opt::Run(two, o, Budget(6000));
  EXPECT_EQ(a.best_x, b.best_x);
  EXPECT_EQ(a.best_f, b.best_f);
  EXPECT_EQ(a.evaluations, b.evaluations);

  // Stopped at generation 40, written, read back and continued: the same
  // state as the uninterrupted run, and the same bytes when written again.
  CmaesState full = CmaesState::Start(f.box, o);
  Problem pf(f);
  const Summary s_full = opt::Run(pf, full, Budget(6000));
  EXPECT_GT(full.restarts(), 0) << "the test should cross an IPOP restart";
  CmaesState part = CmaesState::Start(f.box, o);
  Problem pp(f);
  opt::Run(pp, part, Budget(6000), [](const GenerationRecord& r) { return r.generation == 40 ? Decision::kStop : Decision::kContinue; });
  const std::string text = part.ToJson().dump();
  CmaesState back = CmaesState::FromJson(nlohmann::json::parse(text));
  EXPECT_EQ(back.ToJson().dump(), text);
  Problem pr(f);
  const Summary rest = opt::Run(pr, back, Budget(6000));
  EXPECT_TRUE(back == full);
  EXPECT_EQ(rest.best_f, s_full.best_f);
  EXPECT_EQ(rest.evaluations, s_full.evaluations);
  EXPECT_EQ(a.best_f, s_full.best_f);
}

TEST(Cmaes, IpopRestartsGrowThePopulationAndSpendTheBudget) {
  // Rastrigin traps a single run; tol_fun restarts it with 2, 4, ... times lambda.
  const TestFunction f = TestFunction::Make(TestFunctionKind::kRastrigin, 5);
  Problem p(f);
  CmaesOptions o;
  o.seed = 2;
  CmaesState s = CmaesState::Start(f.box, o);
  const int lambda0 = s.lambda();
  EXPECT_EQ(lambda0, 4 + static_cast<int>(std::floor(3 * std::log(5.0))));
  const Summary r = opt::Run(p, s, Budget(20000));
  EXPECT_EQ(r.termination, Termination::kMaxEvaluations);
  EXPECT_GT(r.evaluations, 20000u - static_cast<std::uint64_t>(s.lambda()));
  ASSERT_GE(s.restarts(), 2);
  EXPECT_EQ(s.lambda(), lambda0 << s.restarts());
  EXPECT_FALSE(s.last_restart_reason().empty());
  o.max_restarts = 0;
  CmaesState single = CmaesState::Start(f.box, o);
  Problem q(f);
  opt::Run(q, single, Budget(20000));
  EXPECT_EQ(single.restarts(), 0);
  EXPECT_LT(r.best_f, 1.0) << "IPOP should find (near) the global optimum of 5-d Rastrigin";
}

TEST(Cmaes, OptionsAreValidatedAndInitialGenomesComeFirst) {
  CmaesOptions o;
  o.population_size = 3;
  EXPECT_NE(Validate(o)->find("population_size = 3"), std::string::npos);
  o = CmaesOptions{};
  o.sigma0 = 0;
  EXPECT_NE(Validate(o)->find("sigma0"), std::string::npos);
  o = CmaesOptions{};
  o.max_condition = 1;
  EXPECT_TRUE(Validate(o));
  const Bounds box{{0, 0}, {1, 1}};
  EXPECT_THROW(CmaesState::Start(box, CmaesOptions{}, {{2.0, 0.0}}), std::invalid_argument);
  CmaesState s = CmaesState::Start(box, CmaesOptions{}, {{0.25, 0.75}});
  EXPECT_EQ(s.Ask().front(), (Genome{0.25, 0.75}));
  EXPECT_EQ(s.Ask().size(), 6u);  // 4 + floor(3 ln 2)
}

TEST(Cmaes, IsAMethodOfTheMemeticDriverAndAPopulationState) {
  EXPECT_EQ(*MethodFromString("cmaes"), Method::kCmaes);
  EXPECT_EQ(ToString(Method::kCmaesNlopt), "cmaes+nlopt");
  const TestFunction f = TestFunction::Make(TestFunctionKind::kRosenbrock, 6);
  MemeticOptions o;
  o.method = Method::kCmaesNlopt;
  o.stopping = Budget(3000);
  o.nlopt.max_evaluations = 300;
  Problem p(f);
  const Summary s = Optimize(p, o);
  EXPECT_EQ(s.method, "cmaes+nlopt");
  EXPECT_LE(s.evaluations, 3000u);
  EXPECT_NE(s.message.find("end refinement"), std::string::npos) << s.message;
  // A checkpoint dispatches on its format.
  PopulationState state = StartState(o, f.box);
  EXPECT_STREQ(state.format(), CmaesState::kFormat);
  Problem q(f);
  o.stopping.max_generations = 3;
  Optimize(q, state, o);
  const PopulationState back = PopulationState::FromJson(state.ToJson());
  ASSERT_NE(back.As<CmaesState>(), nullptr);
  EXPECT_TRUE(*back.As<CmaesState>() == *state.As<CmaesState>());
  // Memetic injection: the refined point is sampled in the next generation.
  CmaesState c = *state.As<CmaesState>();
  const Genome x = f.optimum;
  EXPECT_TRUE(c.Inject(x, 0.0, 5));
  EXPECT_EQ(c.best_f(), 0.0);
  const Batch& next = c.Ask();
  EXPECT_NE(std::find(next.begin(), next.end(), x), next.end());
}

}  // namespace
}  // namespace flctune::opt
