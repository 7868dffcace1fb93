// The compiled evaluator's SSE2 kernels (compiled_interval_grid.cpp uses
// them), kept apart from the engines' logic, each next to its plain C++
// equivalent for targets without SSE2. Every packed operation is, lane by
// lane, the scalar IEEE operation on the same operands, so both versions
// give the same bits; they differ only in speed.
#pragma once

#include <cstdint>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "flctune/core/membership.hpp"

namespace flctune::core::compiled_detail {

// Selecting without a jump: whether a rule fires is data-dependent and
// mispredicts often with real inputs.
namespace branchless {

inline std::uint64_t Bits(double x) {
  std::uint64_t u;
  std::memcpy(&u, &x, sizeof u);
  return u;
}
inline double FromBits(std::uint64_t u) {
  double x;
  std::memcpy(&x, &u, sizeof x);
  return x;
}
inline std::uint64_t Mask(bool b) { return -static_cast<std::uint64_t>(b); }
// b ? yes : no, without a branch.
[[maybe_unused]] inline double Select(bool b, double yes, double no) {  // the path without SSE2
  const std::uint64_t m = Mask(b);
  return FromBits((Bits(yes) & m) | (Bits(no) & ~m));
}
}  // namespace branchless

// clamp(t, 0, last), the interval grid's bucket clamp (see BucketOf).
inline double ClampToBuckets(double t, double last) {
#if defined(__SSE2__)
  // maxsd/minsd: no branch (the compiler made one of the ternaries below).
  return _mm_cvtsd_f64(_mm_min_sd(_mm_max_sd(_mm_set_sd(t), _mm_setzero_pd()), _mm_set_sd(last)));
#else
  t = t > 0.0 ? t : 0.0;
  t = t < last ? t : last;
  return t;
#endif
}

// The interval grid's K running sums sum_k += w z_k, as packed pairs where
// SSE2 is available (each lane is the scalar IEEE operation, so the bits
// are the same; the constant rows are padded to an even stride with 0).
template <int K>
struct TskSums {
  static constexpr int kStride = (K + 1) / 2 * 2;  // constants per row
#if defined(__SSE2__)
  __m128d pair[kStride / 2];
  TskSums() {
    for (__m128d& p : pair) p = _mm_setzero_pd();
  }
  void Add(double w, const double* c) {
    const __m128d wv = _mm_set1_pd(w);
    for (int q = 0; q < kStride / 2; ++q) pair[q] = _mm_add_pd(pair[q], _mm_mul_pd(wv, _mm_loadu_pd(c + 2 * q)));
  }
  // w = d when the rule fires (IsGt(d, 0) == d >= 1e-6), else +0; adds
  // w z_k and returns w. The mask is computed on the broadcast pair, so no
  // scalar-to-pair shuffles.
  double AddIfFires(double d, const double* c) {
    const __m128d dv = _mm_set1_pd(d);
    const __m128d wv = _mm_and_pd(_mm_cmpge_pd(dv, _mm_set1_pd(kFuzzyliteEpsilon)), dv);
    for (int q = 0; q < kStride / 2; ++q) pair[q] = _mm_add_pd(pair[q], _mm_mul_pd(wv, _mm_loadu_pd(c + 2 * q)));
    return _mm_cvtsd_f64(wv);
  }
  // sums[k] and sums[k] / wts (one packed division per pair).
  void Store(double wts, double* sums, double* quotients) const {
    const __m128d wv = _mm_set1_pd(wts);
    for (int q = 0; q < kStride / 2; ++q) {
      _mm_storeu_pd(sums + 2 * q, pair[q]);
      _mm_storeu_pd(quotients + 2 * q, _mm_div_pd(pair[q], wv));
    }
  }
#else
  double sum[kStride] = {};
  void Add(double w, const double* c) {
    for (int k = 0; k < kStride; ++k) sum[k] += w * c[k];
  }
  double AddIfFires(double d, const double* c) {
    const double w = branchless::Select(d >= kFuzzyliteEpsilon, d, 0.0);
    Add(w, c);
    return w;
  }
  void Store(double wts, double* sums, double* quotients) const {
    for (int k = 0; k < kStride; ++k) {
      sums[k] = sum[k];
      quotients[k] = sum[k] / wts;
    }
  }
#endif
};

// The interval grid's row of kRow entries without a clipped edge, stored as
// value[kRow], h[kRow], p[kRow], den[kRow] from `r`: value + (h (x - p)) / den
// per entry into `out` (IntervalValue's expression), two entries per
// instruction where SSE2 is available.
template <int kRow>
inline void LinearRowValues(const double* r, double x, double* out) {
#if defined(__SSE2__)
  const __m128d xv = _mm_set1_pd(x);
  for (int q = 0; q < kRow / 2; ++q) {
    const __m128d v = _mm_add_pd(
        _mm_loadu_pd(r + 2 * q),
        _mm_div_pd(_mm_mul_pd(_mm_loadu_pd(r + kRow + 2 * q), _mm_sub_pd(xv, _mm_loadu_pd(r + 2 * kRow + 2 * q))),
                   _mm_loadu_pd(r + 3 * kRow + 2 * q)));
    _mm_storeu_pd(out + 2 * q, v);
  }
#else
  for (int m = 0; m < kRow; ++m) out[m] = r[m] + (r[kRow + m] * (x - r[2 * kRow + m])) / r[3 * kRow + m];
#endif
}

}  // namespace flctune::core::compiled_detail
