// Membership functions: the ONE definition of every term's value.
//
// Both evaluators (evaluate.hpp, the reference; compiled.hpp, the flat one)
// call these functions, so they cannot disagree. They reproduce fuzzylite 6.0
// (src/term/*.cpp) operation by operation, including its tolerant
// comparisons: fuzzylite compares with an absolute epsilon of 1e-6
// (fuzzylite::macheps), e.g. `x <= start` is true for x = start + 5e-7. The
// comparisons below are those of fl::Operation (isLt, isLE, isEq, isGE, isGt).
//
//   Membership(kind, p, n, h, x):
//     NaN x                      -> NaN (every kind)
//     Triangle a b c             -> 0 outside [a, c]; 1 at b; linear ramps;
//                                   a = -inf or c = +inf gives a shoulder (1)
//     Trapezoid a b c d          -> 0 outside [a, d]; 1 on [b, c]; linear ramps
//     Rectangle s e              -> 1 on [s, e], else 0
//     Ramp s e                   -> s == e: 0; rising (s < e) or falling (s > e)
//     Gaussian m s               -> exp(-(x-m)^2 / (2 s^2))
//     GaussianProduct mA sA mB sB-> left Gaussian below mA, 1 between, right above mB
//     Bell c w s                 -> 1 / (1 + |(x-c)/w|^(2s))
//     Sigmoid i s                -> 1 / (1 + exp(-s (x-i)))
//     SigmoidDifference l r f rt -> |sig(r, l) - sig(f, rt)|
//     SigmoidProduct l r f rt    -> sig(r, l) * sig(f, rt)
//     SShape s e / ZShape s e    -> quadratic spline rising (falling) from s to e
//     PiShape bl tl tr br        -> SShape(bl, tl) * ZShape(tr, br)
//     Cosine c w                 -> 0.5 (1 + cos(2 pi (x-c) / w)) on [c-w/2, c+w/2]
//     Spike c w                  -> exp(-|10 (x-c) / w|)
//     Concave i e                -> i <= e: (e-i)/(2e-i-x) below e, 1 from e on;
//                                   i > e: (i-e)/(i-2e+x) above e, 1 up to e
//     Binary s d                 -> d > s: 1 for x >= s; d < s: 1 for x <= s; else 0
//     Discrete x1 y1 ... xn yn   -> y1 left of x1, yn right of xn, linear between
//     Constant v                 -> v (not scaled by the height, as fuzzylite)
//     Linear                     -> NaN here: needs the inputs, see LinearValue()
//   every other value is multiplied by the height h.
//
// Everything here is inline, allocation-free and takes plain arrays, so the
// flat evaluator can call it in its hot loop. Preconditions (checked by
// Engine::Validate, not here): `parameters` holds at least
// ExpectedParameterCount(kind) values (Discrete: an even count >= 2, x
// ascending). Nothing here throws.
#pragma once

#include <cmath>
#include <limits>

#include "flctune/core/engine.hpp"

namespace flctune::core {

// fuzzylite's absolute tolerance for comparisons (fuzzylite::macheps, 1e-6).
inline constexpr double kFuzzyliteEpsilon = 1e-6;

// fl::Operation's tolerant comparisons; NaN == NaN is true, as in fuzzylite.
namespace fuzzy_compare {
inline bool IsEq(double a, double b) {
  return a == b || std::fabs(a - b) < kFuzzyliteEpsilon || (a != a && b != b);
}
inline bool IsLt(double a, double b) { return !IsEq(a, b) && a < b; }
inline bool IsGt(double a, double b) { return !IsEq(a, b) && a > b; }
inline bool IsLE(double a, double b) { return IsEq(a, b) || a < b; }
inline bool IsGE(double a, double b) { return IsEq(a, b) || a > b; }
// fl::Op::min/max: a NaN operand yields the other operand.
inline double Min(double a, double b) {
  if (a != a) return b;
  if (b != b) return a;
  return a < b ? a : b;
}
inline double Max(double a, double b) {
  if (a != a) return b;
  if (b != b) return a;
  return a > b ? a : b;
}
}  // namespace fuzzy_compare

// Number of parameters a kind takes (height excluded), or -1 when variable:
// Discrete (an even count >= 2) and Linear (one per input, optionally + 1).
inline constexpr int ExpectedParameterCount(TermKind kind) {
  switch (kind) {
    case TermKind::kTriangle: return 3;
    case TermKind::kTrapezoid: return 4;
    case TermKind::kRectangle: return 2;
    case TermKind::kRamp: return 2;
    case TermKind::kGaussian: return 2;
    case TermKind::kGaussianProduct: return 4;
    case TermKind::kBell: return 3;
    case TermKind::kSigmoid: return 2;
    case TermKind::kSigmoidDifference: return 4;
    case TermKind::kSigmoidProduct: return 4;
    case TermKind::kSShape: return 2;
    case TermKind::kZShape: return 2;
    case TermKind::kPiShape: return 4;
    case TermKind::kCosine: return 2;
    case TermKind::kSpike: return 2;
    case TermKind::kConcave: return 2;
    case TermKind::kBinary: return 2;
    case TermKind::kDiscrete: return -1;
    case TermKind::kConstant: return 1;
    case TermKind::kLinear: return -1;
  }
  return -1;
}

// Terms whose value is computed from the inputs rather than sampled over x
// (Takagi-Sugeno consequents).
inline constexpr bool IsTakagiSugenoTerm(TermKind kind) {
  return kind == TermKind::kConstant || kind == TermKind::kLinear;
}

// Terms fuzzylite can invert for Tsukamoto (Term::isMonotonic()).
inline constexpr bool IsMonotonic(TermKind kind) {
  return kind == TermKind::kRamp || kind == TermKind::kSigmoid || kind == TermKind::kSShape ||
         kind == TermKind::kZShape || kind == TermKind::kConcave;
}

namespace membership_detail {
inline double Logistic(double slope, double inflection, double x) {
  return 1.0 / (1.0 + std::exp(-slope * (x - inflection)));
}
inline double Square(double v) { return v * v; }
// Discrete: the points (x_i, y_i) interpolated linearly, clamped at both
// ends, as fuzzylite's Discrete::membership (a case of Membership).
inline double Discrete(const double* p, int parameter_count, double h, double x) {
  using namespace fuzzy_compare;
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  const int pairs = parameter_count / 2;
  if (pairs <= 0) return kNaN;  // fuzzylite throws "term is empty"
  if (IsLE(x, p[0])) return h * p[1];
  if (IsGE(x, p[2 * (pairs - 1)])) return h * p[2 * (pairs - 1) + 1];
  // std::lower_bound: first point with x_i >= x (exact comparison).
  int lo = 0, hi = pairs;
  while (lo < hi) {
    const int mid = lo + (hi - lo) / 2;
    if (p[2 * mid] < x) lo = mid + 1; else hi = mid;
  }
  const int lower_bound = lo;
  if (IsEq(x, p[2 * lower_bound])) return h * p[2 * lower_bound + 1];
  // std::upper_bound: first point with x_i > x.
  lo = 0;
  hi = pairs;
  while (lo < hi) {
    const int mid = lo + (hi - lo) / 2;
    if (!(x < p[2 * mid])) lo = mid + 1; else hi = mid;
  }
  const int upper = lo;
  const int lower = lower_bound - 1;
  const double x0 = p[2 * lower], y0 = p[2 * lower + 1];
  const double x1 = p[2 * upper], y1 = p[2 * upper + 1];
  return h * ((y1 - y0) / (x1 - x0) * (x - x0) + y0);  // fl::Op::scale
}
}  // namespace membership_detail

// The membership degree of x (see the table at the top of this file).
// `parameter_count` is only read by Discrete; Linear returns NaN.
inline double Membership(TermKind kind, const double* p, int parameter_count, double height, double x) {
  using namespace fuzzy_compare;
  using membership_detail::Logistic;
  using membership_detail::Square;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  if (x != x) return kNaN;
  const double h = height;
  switch (kind) {
    case TermKind::kTriangle: {
      const double a = p[0], b = p[1], c = p[2];
      if (IsLt(x, a) || IsGt(x, c)) return h * 0.0;
      if (IsEq(x, b)) return h * 1.0;
      if (IsLt(x, b)) {
        if (a == -kInf) return h * 1.0;
        return h * (x - a) / (b - a);
      }
      if (c == kInf) return h * 1.0;
      return h * (c - x) / (c - b);
    }
    case TermKind::kTrapezoid: {
      const double a = p[0], b = p[1], c = p[2], d = p[3];
      if (IsLt(x, a) || IsGt(x, d)) return h * 0.0;
      if (IsLt(x, b)) {
        if (a == -kInf) return h * 1.0;
        return h * Min(1.0, (x - a) / (b - a));
      }
      if (IsLE(x, c)) return h * 1.0;
      if (IsLt(x, d)) {
        if (d == kInf) return h * 1.0;
        return h * (d - x) / (d - c);
      }
      if (d == kInf) return h * 1.0;
      return h * 0.0;
    }
    case TermKind::kRectangle:
      if (IsLt(x, p[0]) || IsGt(x, p[1])) return h * 0.0;
      return h * 1.0;
    case TermKind::kRamp: {
      const double start = p[0], end = p[1];
      if (IsEq(start, end)) return h * 0.0;
      if (IsLt(start, end)) {
        if (IsLE(x, start)) return h * 0.0;
        if (IsGE(x, end)) return h * 1.0;
        return h * (x - start) / (end - start);
      }
      if (IsGE(x, start)) return h * 0.0;
      if (IsLE(x, end)) return h * 1.0;
      return h * (start - x) / (start - end);
    }
    case TermKind::kGaussian:
      return h * std::exp((-(x - p[0]) * (x - p[0])) / (2.0 * p[1] * p[1]));
    case TermKind::kGaussianProduct: {
      double a = 1.0, b = 1.0;
      if (IsLt(x, p[0])) a = std::exp((-(x - p[0]) * (x - p[0])) / (2.0 * p[1] * p[1]));
      if (IsGt(x, p[2])) b = std::exp((-(x - p[2]) * (x - p[2])) / (2.0 * p[3] * p[3]));
      return h * a * b;
    }
    case TermKind::kBell:
      return h * (1.0 / (1.0 + std::pow(std::fabs((x - p[0]) / p[1]), 2.0 * p[2])));
    case TermKind::kSigmoid:
      return h * 1.0 / (1.0 + std::exp(-p[1] * (x - p[0])));
    case TermKind::kSigmoidDifference:
      return h * std::fabs(Logistic(p[1], p[0], x) - Logistic(p[2], p[3], x));
    case TermKind::kSigmoidProduct: {
      // As fuzzylite 6: one division of the product of the denominators.
      const double a = 1.0 + std::exp(-p[1] * (x - p[0]));
      const double b = 1.0 + std::exp(-p[2] * (x - p[3]));
      return h * 1.0 / (a * b);
    }
    case TermKind::kSShape: {
      const double s = p[0], e = p[1];
      if (IsLE(x, s)) return h * 0.0;
      if (IsLE(x, 0.5 * (s + e))) return h * (2.0 * Square((x - s) / (e - s)));
      if (IsLt(x, e)) return h * (1.0 - 2.0 * Square((x - e) / (e - s)));
      return h * 1.0;
    }
    case TermKind::kZShape: {
      const double s = p[0], e = p[1];
      if (IsLE(x, s)) return h * 1.0;
      if (IsLE(x, 0.5 * (s + e))) return h * (1.0 - 2.0 * Square((x - s) / (e - s)));
      if (IsLt(x, e)) return h * (2.0 * Square((x - e) / (e - s)));
      return h * 0.0;
    }
    case TermKind::kPiShape: {
      const double bl = p[0], tl = p[1], tr = p[2], br = p[3];
      double s_shape;
      if (IsLE(x, bl)) s_shape = 0.0;
      else if (IsLE(x, 0.5 * (bl + tl))) s_shape = 2.0 * Square((x - bl) / (tl - bl));
      else if (IsLt(x, tl)) s_shape = 1.0 - 2.0 * Square((x - tl) / (tl - bl));
      else s_shape = 1.0;
      double z_shape;
      if (IsLE(x, tr)) z_shape = 1.0;
      else if (IsLE(x, 0.5 * (tr + br))) z_shape = 1.0 - 2.0 * Square((x - tr) / (br - tr));
      else if (IsLt(x, br)) z_shape = 2.0 * Square((x - br) / (br - tr));
      else z_shape = 0.0;
      return h * s_shape * z_shape;
    }
    case TermKind::kCosine: {
      const double c = p[0], w = p[1];
      if (IsLt(x, c - 0.5 * w) || IsGt(x, c + 0.5 * w)) return h * 0.0;
      const double pi = 4.0 * std::atan(1.0);  // as fuzzylite computes it
      return h * (0.5 * (1.0 + std::cos(2.0 / w * pi * (x - c))));
    }
    case TermKind::kSpike:
      return h * std::exp(-std::fabs(10.0 / p[1] * (x - p[0])));
    case TermKind::kConcave: {
      const double i = p[0], e = p[1];
      if (IsLE(i, e)) {  // increasing
        if (IsLt(x, e)) return h * (e - i) / (2.0 * e - i - x);
      } else {           // decreasing
        if (IsGt(x, e)) return h * (i - e) / (i - 2.0 * e + x);
      }
      return h * 1.0;
    }
    case TermKind::kBinary: {
      const double s = p[0], d = p[1];
      if (d > s && IsGE(x, s)) return h * 1.0;
      if (d < s && IsLE(x, s)) return h * 1.0;
      return h * 0.0;
    }
    case TermKind::kDiscrete:
      return membership_detail::Discrete(p, parameter_count, h, x);
    case TermKind::kConstant:
      return p[0];
    case TermKind::kLinear:
      return kNaN;
  }
  return kNaN;
}

// Value of a Linear term: sum_i c_i * input_i (+ c_n when there is one more
// coefficient than inputs), as fuzzylite's Linear::membership. Coefficients
// beyond inputs + 1 are ignored; missing ones count as zero.
inline double LinearValue(const double* coefficients, int coefficient_count, const double* inputs,
                          int input_count) {
  double result = 0.0;
  for (int i = 0; i < input_count; ++i) {
    if (i < coefficient_count) result += coefficients[i] * inputs[i];
  }
  if (coefficient_count > input_count) result += coefficients[coefficient_count - 1];
  return result;
}

// The output value z whose membership equals the activation degree w, for
// Tsukamoto inference (fuzzylite's Term::tsukamoto). [minimum, maximum] is
// the output's range (used by Sigmoid at w = 0 or 1). Non-monotonic kinds
// return Membership(w), as fuzzylite's default Term::tsukamoto does.
// Faithful to fuzzylite, including its oddities: Concave evaluates its own
// membership at w (not an exact inverse), SShape/ZShape pick the closer of
// two candidate roots.
inline double TsukamotoValue(TermKind kind, const double* p, int parameter_count, double height,
                             double activation_degree, double minimum, double maximum) {
  using namespace fuzzy_compare;
  const double w = activation_degree;
  switch (kind) {
    case TermKind::kRamp:
      return (p[1] - p[0]) / (1.0 - 0.0) * (w - 0.0) + p[0];  // fl::Op::scale(w, 0, 1, start, end)
    case TermKind::kSigmoid: {
      const double slope = p[1], inflection = p[0];
      if (IsEq(w, 1.0)) return IsGE(slope, 0.0) ? maximum : minimum;
      if (IsEq(w, 0.0)) return IsGE(slope, 0.0) ? minimum : maximum;
      return inflection + (std::log(1.0 / w - 1.0) / -slope);
    }
    case TermKind::kSShape: {
      const double s = p[0], e = p[1];
      const double difference = e - s;
      const double a = s + std::sqrt(0.5 * w * difference * difference);
      const double b = e + std::sqrt(-0.5 * (w - 1.0) * difference * difference);
      const double ma = Membership(kind, p, parameter_count, height, a);
      const double mb = Membership(kind, p, parameter_count, height, b);
      return std::fabs(w - ma) < std::fabs(w - mb) ? a : b;
    }
    case TermKind::kZShape: {
      const double s = p[0], e = p[1];
      const double difference = e - s;
      const double a = s + std::sqrt(-0.5 * (w - 1.0) * difference * difference);
      const double b = e + std::sqrt(0.5 * w * difference * difference);
      const double ma = Membership(kind, p, parameter_count, height, a);
      const double mb = Membership(kind, p, parameter_count, height, b);
      return std::fabs(w - ma) < std::fabs(w - mb) ? a : b;
    }
    case TermKind::kConcave: {
      const double i = p[0], e = p[1];
      return (i - e) / Membership(kind, p, parameter_count, height, w) + 2.0 * e - i;
    }
    default:
      return Membership(kind, p, parameter_count, height, w);
  }
}

}  // namespace flctune::core
