// Standard multi-objective test problems (every objective minimised), for
// NSGA-II's tests and `flctune-bench multiobjective`, and a 2-objective
// hypervolume.
//
//   zdt1   n = 30, x in [0,1]^n, g = 1 + 9 sum_{i>=1} x_i / (n - 1)
//          f1 = x_0, f2 = g (1 - sqrt(f1 / g))                 (convex front)
//   zdt2   f2 = g (1 - (f1 / g)^2)                             (concave front)
//   zdt3   f2 = g (1 - sqrt(f1 / g) - (f1 / g) sin(10 pi f1))  (5 disconnected pieces)
//   dtlz2  M = 3 objectives, n = 12 (k = 10), x in [0,1]^n,
//          g = sum_{i>=2} (x_i - 0.5)^2, f = (1 + g) * the point of the unit
//          sphere's octant at angles (x_0 pi/2, x_1 pi/2)
// (Zitzler, Deb & Thiele 2000; Deb, Thiele, Laumanns & Zitzler 2002; the
// definitions pagmo's zdt and dtlz problems use.)
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "flctune/optimizers/problem.hpp"

namespace flctune::opt {

enum class MultiObjectiveKind { kZdt1, kZdt2, kZdt3, kDtlz2 };

inline std::string ToString(MultiObjectiveKind k) {
  constexpr const char* names[] = {"zdt1", "zdt2", "zdt3", "dtlz2"};
  return names[static_cast<int>(k)];
}

struct MultiObjectiveFunctionDef {
  MultiObjectiveKind kind = MultiObjectiveKind::kZdt1;
  std::size_t dimension = 30;
  int objectives = 2;
  Bounds box;

  static MultiObjectiveFunctionDef Make(MultiObjectiveKind kind) {
    MultiObjectiveFunctionDef d;
    d.kind = kind;
    d.dimension = kind == MultiObjectiveKind::kDtlz2 ? 12 : 30;
    d.objectives = kind == MultiObjectiveKind::kDtlz2 ? 3 : 2;
    d.box.lower.assign(d.dimension, 0.0);
    d.box.upper.assign(d.dimension, 1.0);
    return d;
  }

  // The objectives of x (length `objectives`).
  std::vector<double> evaluate(const Genome& x) const {
    constexpr double kPi = 3.14159265358979323846;
    if (kind == MultiObjectiveKind::kDtlz2) {
      double g = 0.0;
      for (std::size_t i = 2; i < x.size(); ++i) g += (x[i] - 0.5) * (x[i] - 0.5);
      const double a = x[0] * kPi / 2, b = x[1] * kPi / 2;
      return {(1 + g) * std::cos(a) * std::cos(b), (1 + g) * std::cos(a) * std::sin(b), (1 + g) * std::sin(a)};
    }
    double sum = 0.0;
    for (std::size_t i = 1; i < x.size(); ++i) sum += x[i];
    const double g = 1.0 + 9.0 * sum / static_cast<double>(x.size() - 1);
    const double f1 = x[0], r = f1 / g;
    switch (kind) {
      case MultiObjectiveKind::kZdt1: return {f1, g * (1 - std::sqrt(r))};
      case MultiObjectiveKind::kZdt2: return {f1, g * (1 - r * r)};
      default: return {f1, g * (1 - std::sqrt(r) - r * std::sin(10 * kPi * f1))};
    }
  }
};

// Hypervolume of 2-objective points (minimised) w.r.t. reference point
// (r0, r1): the area dominated by the points and dominating the reference.
// Points not strictly better than the reference in both objectives add nothing.
inline double Hypervolume2D(std::vector<std::pair<double, double>> points, double r0, double r1) {
  points.erase(std::remove_if(points.begin(), points.end(),
                              [&](const std::pair<double, double>& p) { return !(p.first < r0 && p.second < r1); }),
               points.end());
  std::sort(points.begin(), points.end());
  double area = 0.0, best_second = r1;
  for (const auto& p : points) {
    if (p.second < best_second) {
      area += (r0 - p.first) * (best_second - p.second);
      best_second = p.second;
    }
  }
  return area;
}

}  // namespace flctune::opt
