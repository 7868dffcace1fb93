// Shared fixtures of the optimizer tests: a bounds-checking wrapper and the
// accuracy table (documented in optimizers/README.md).
#pragma once

#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "flctune/optimizers/problem.hpp"
#include "flctune/optimizers/test_functions.hpp"
#include "flctune/optimizers/types.hpp"

namespace flctune::opt::testing {

// Batch problem that evaluates a TestFunction and counts every genome it was
// asked to evaluate outside the box.
struct BoundsChecker {
  TestFunction f;
  std::shared_ptr<std::atomic<long>> outside = std::make_shared<std::atomic<long>>(0);
  std::shared_ptr<std::atomic<long>> seen = std::make_shared<std::atomic<long>>(0);
  Bounds bounds() const { return f.box; }
  std::vector<double> fitness(const Batch& genomes, const BatchContext&) const {
    std::vector<double> out;
    for (const Genome& x : genomes) {
      if (!f.box.Contains(x)) ++*outside;
      ++*seen;
      out.push_back(f.evaluate(x));
    }
    return out;
  }
};

// One row of the accuracy table: function, dimension, and the value each
// method must reach (for every one of the test seeds) within 1000 * n evaluations.
struct AccuracyRow {
  TestFunctionKind kind;
  std::size_t dimension;
  double ga;
  double pso;
};

// Accuracy table (optimizers/README.md): defaults, 1000 * n evaluations, seeds
// 1..3, optimum shifted off-centre. Thresholds are a few times the worst value
// measured over those seeds, so a regression of the operators (not noise: runs
// are deterministic) makes the tests fail. The ackley30 PSO threshold is loose
// on purpose: seed 1 is trapped in a local minimum at 1.50 (the other seeds
// reach 5e-5), and the test pins that behaviour instead of hiding it.
inline const AccuracyRow kAccuracyTable[] = {
    {TestFunctionKind::kSphere, 10, 1e-4, 1e-7},     {TestFunctionKind::kRosenbrock, 10, 15, 15},
    {TestFunctionKind::kRastrigin, 10, 0.01, 20},    {TestFunctionKind::kAckley, 10, 0.05, 0.01},
    {TestFunctionKind::kGriewank, 10, 0.25, 0.25},   {TestFunctionKind::kSphere, 30, 1e-4, 1e-7},
    {TestFunctionKind::kRosenbrock, 30, 150, 100},   {TestFunctionKind::kRastrigin, 30, 0.05, 100},
    {TestFunctionKind::kAckley, 30, 0.05, 2.5},     {TestFunctionKind::kGriewank, 30, 0.1, 0.1},
};

// A budget of evaluations only (generations unbounded).
inline StoppingOptions Budget(std::uint64_t evaluations) {
  StoppingOptions s;
  s.max_generations = 1 << 30;
  s.max_evaluations = evaluations;
  return s;
}

inline std::string RowName(const AccuracyRow& r) { return ToString(r.kind) + std::to_string(r.dimension); }

// One accuracy row for an optimizer (GaOptions or PsoOptions, run by
// opt::Run): for seeds 1..3 with default options and 1000 * n evaluations,
// the run uses its budget exactly as counted, never evaluates outside the
// box and reaches `limit`; the best point's value is its own.
template <class Options>
void ExpectAccuracy(const AccuracyRow& row, double limit, const char* method) {
  for (std::uint64_t seed : {1, 2, 3}) {
    BoundsChecker checker{TestFunction::Make(row.kind, row.dimension)};
    Problem problem(checker, RowName(row));
    Options options;
    options.seed = seed;
    const Summary s = Run(problem, options, Budget(1000 * row.dimension));
    EXPECT_EQ(s.termination, Termination::kMaxEvaluations) << s.Full();
    EXPECT_LE(s.evaluations, 1000 * row.dimension);
    EXPECT_EQ(s.evaluations, problem.evaluations());
    EXPECT_LE(s.best_f, limit) << method << " " << RowName(row) << " seed " << seed;
    EXPECT_EQ(*checker.outside, 0) << "genomes evaluated outside the box";
    EXPECT_EQ(*checker.seen, static_cast<long>(s.evaluations));
    EXPECT_TRUE(checker.f.box.Contains(s.best_x));
    EXPECT_DOUBLE_EQ(checker.f.evaluate(s.best_x), s.best_f);
    ::testing::Test::RecordProperty(RowName(row) + "_seed" + std::to_string(seed), std::to_string(s.best_f));
    std::printf("%s %-13s seed %llu best_f %.4g\n", method, RowName(row).c_str(), static_cast<unsigned long long>(seed),
                s.best_f);
  }
}

}  // namespace flctune::opt::testing
