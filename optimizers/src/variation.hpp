// Private: the real-coded variation operators shared by the GA and NSGA-II
// (Deb's bounded SBX and polynomial mutation, uniform sampling in the box).
#pragma once

#include <algorithm>
#include <cmath>
#include <utility>

#include "flctune/base/random.hpp"
#include "flctune/optimizers/problem.hpp"

namespace flctune::opt::internal {

// pow(b, e) by squaring when e is a small non-negative integer (the default
// distribution indices give e = 16 and 21): a third of the GA's time went to
// libm pow. Deterministic either way; only the rounding differs from pow().
inline double Power(double b, double e) {
  if (e >= 0 && e <= 64 && e == std::floor(e)) {
    unsigned k = static_cast<unsigned>(e);
    double result = 1.0;
    while (k) {
      if (k & 1u) result *= b;
      b *= b;
      k >>= 1;
    }
    return result;
  }
  return std::pow(b, e);
}

// Bernoulli(p) from 32 bits: half the Philox work of Uniform() for the
// many per-variable coin flips.
inline bool Chance(Stream& s, double p) { return static_cast<double>(s.NextU32()) * 0x1.0p-32 < p; }

// Deb's bounded SBX on one variable pair (NSGA-II reference code, realcross).
inline void SbxVariable(double& x1, double& x2, double lo, double hi, double eta, Stream& s) {
  if (std::fabs(x1 - x2) <= 1e-14 || hi <= lo) return;
  const double y1 = std::min(x1, x2), y2 = std::max(x1, x2);
  const double u = s.Uniform();
  const double inv = 1.0 / (eta + 1.0);
  auto betaq = [&](double beta) {
    const double alpha = 2.0 - 1.0 / Power(beta, eta + 1.0);
    return u <= 1.0 / alpha ? std::pow(u * alpha, inv) : std::pow(1.0 / (2.0 - u * alpha), inv);
  };
  const double spread = y2 - y1;
  double c1 = 0.5 * ((y1 + y2) - betaq(1.0 + 2.0 * (y1 - lo) / spread) * spread);
  double c2 = 0.5 * ((y1 + y2) + betaq(1.0 + 2.0 * (hi - y2) / spread) * spread);
  c1 = std::clamp(c1, lo, hi);
  c2 = std::clamp(c2, lo, hi);
  if (s.NextU32() & 1u) std::swap(c1, c2);
  x1 = c1;
  x2 = c2;
}

// Deb's bounded polynomial mutation (NSGA-II reference code, real_mutate_ind).
inline double PolynomialMutation(double y, double lo, double hi, double eta, Stream& s) {
  if (hi <= lo) return y;
  const double width = hi - lo;
  const double d1 = (y - lo) / width, d2 = (hi - y) / width;
  const double r = s.Uniform();
  const double power = 1.0 / (eta + 1.0);
  double deltaq;
  if (r < 0.5) {
    const double val = 2.0 * r + (1.0 - 2.0 * r) * Power(1.0 - d1, eta + 1.0);
    deltaq = std::pow(val, power) - 1.0;
  } else {
    const double val = 2.0 * (1.0 - r) + 2.0 * (r - 0.5) * Power(1.0 - d2, eta + 1.0);
    deltaq = 1.0 - std::pow(val, power);
  }
  return std::clamp(y + deltaq * width, lo, hi);
}

inline void UniformGenome(const Bounds& b, Stream s, Genome& x) {
  x.resize(b.dimension());
  for (std::size_t d = 0; d < x.size(); ++d) x[d] = b.lower[d] + (b.upper[d] - b.lower[d]) * s.Uniform();
}

}  // namespace flctune::opt::internal
