// Ray and distance kernels over structure-of-arrays ranges of one shape kind.
//
// RayScene's brute-force pass (all obstacles of a kind) and StaticScene's grid
// cells (the copies binned into one cell) run these same functions on the
// same floats. Each obstacle's candidate is therefore the same float in both
// paths, and min is order-independent, so a grid cast returns exactly the
// float of the brute-force cast whenever it visits the obstacle that gives
// the minimum (static_scene.cpp says why it always does).
//
// Each kernel takes the running `best` and returns min(best, candidates).
// Obstacles are processed in chunks: an element-wise loop over a chunk
// writes candidates to a small stack array (this loop vectorises: no
// branches, no reduction), then a scalar pass takes the minimum.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>

namespace flctune::sim::kernels {

// The size check every scene builder applies: throws std::invalid_argument
// "obstacle 3: radius_m = -1.000000; must be finite and >= 0".
inline void CheckSize(double v, const char* what, std::size_t index) {
  if (!(v >= 0.0) || !std::isfinite(v)) {
    throw std::invalid_argument("obstacle " + std::to_string(index) + ": " + what + " = " + std::to_string(v) +
                                "; must be finite and >= 0");
  }
}

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr std::size_t kChunk = 64;

inline float MinOf(const float* t, std::size_t n, float best) {
  float m0 = best, m1 = kInf, m2 = kInf, m3 = kInf;
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    m0 = t[i] < m0 ? t[i] : m0;
    m1 = t[i + 1] < m1 ? t[i + 1] : m1;
    m2 = t[i + 2] < m2 ? t[i + 2] : m2;
    m3 = t[i + 3] < m3 ? t[i + 3] : m3;
  }
  for (; i < n; ++i) m0 = t[i] < m0 ? t[i] : m0;
  return std::min(std::min(m0, m1), std::min(m2, m3));
}

// Circles: m = o - c, b = m.d, c = m.m - r^2, t = -b - sqrt(b^2 - c); 0 when
// the origin is inside. Two passes: the discriminants (vectorised;
// std::sqrt's errno handling would stop the vectoriser), then a sqrt only
// for the few circles that are hit.
inline float CastCircles(const float* __restrict cx, const float* __restrict cy, const float* __restrict cr,
                         std::size_t count, float ox, float oy, float dx, float dy, float best) {
  float t[kChunk];
  float bb[kChunk];
  for (std::size_t base = 0; base < count; base += kChunk) {
    const std::size_t n = std::min(kChunk, count - base);
    for (std::size_t i = 0; i < n; ++i) {
      const float mx = ox - cx[base + i], my = oy - cy[base + i], r = cr[base + i];
      const float b = mx * dx + my * dy;
      const float c = mx * mx + my * my - r * r;
      const float disc = b * b - c;
      // Candidate: the circle's line is crossed ahead (b < 0) or the origin is inside (c <= 0).
      const bool candidate = (disc >= 0.0f) & ((b < 0.0f) | (c <= 0.0f));
      t[i] = candidate ? disc : -1.0f;
      bb[i] = c <= 0.0f ? 1e30f : b;  // inside: marked by a huge b
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (t[i] < 0.0f) continue;
      if (bb[i] == 1e30f) {
        best = 0.0f;
        continue;
      }
      const float th = -bb[i] - std::sqrt(t[i]);
      if (th >= 0.0f && th < best) best = th;
    }
  }
  return best;
}

// Segments a + u e, u in [0, 1]: solve o + t d = a + u e.
inline float CastSegments(const float* __restrict ax, const float* __restrict ay, const float* __restrict ex,
                          const float* __restrict ey, std::size_t count, float ox, float oy, float dx, float dy,
                          float best) {
  float t[kChunk];
  for (std::size_t base = 0; base < count; base += kChunk) {
    const std::size_t n = std::min(kChunk, count - base);
    for (std::size_t i = 0; i < n; ++i) {
      const float wx = ax[base + i] - ox, wy = ay[base + i] - oy;
      const float sx = ex[base + i], sy = ey[base + i];
      const float denom = dx * sy - dy * sx;
      const float tn = wx * sy - wy * sx;  // t * denom
      const float un = wx * dy - wy * dx;  // u * denom
      // Parallel (denom = 0): inv = inf, th and u are inf or NaN and fail
      // the comparisons below, a miss.
      const float inv = 1.0f / denom;
      const float th = tn * inv, u = un * inv;
      const bool hit = (th >= 0.0f) & (u >= 0.0f) & (u <= 1.0f);
      t[i] = hit ? th : kInf;
    }
    best = MinOf(t, n, best);
  }
  return best;
}

// Boxes: slab test in the box frame p = R^T (o - c), q = R^T d.
inline float CastBoxes(const float* __restrict cx, const float* __restrict cy, const float* __restrict cc,
                       const float* __restrict cs, const float* __restrict hw, const float* __restrict hh,
                       std::size_t count, float ox, float oy, float dx, float dy, float best) {
  float t[kChunk];
  for (std::size_t base = 0; base < count; base += kChunk) {
    const std::size_t n = std::min(kChunk, count - base);
    for (std::size_t i = 0; i < n; ++i) {
      const float rx = ox - cx[base + i], ry = oy - cy[base + i];
      const float c = cc[base + i], s = cs[base + i];
      const float px = c * rx + s * ry, py = -s * rx + c * ry;
      const float qx = c * dx + s * dy, qy = -s * dx + c * dy;
      // 1/q is +-inf for an axis-parallel ray; the slab bounds are then
      // +-inf too (or NaN exactly on a face, which fails every comparison
      // below and counts as a miss: a grazing ray).
      const float ix = 1.0f / qx, iy = 1.0f / qy;
      const float t1x = (-hw[base + i] - px) * ix, t2x = (hw[base + i] - px) * ix;
      const float t1y = (-hh[base + i] - py) * iy, t2y = (hh[base + i] - py) * iy;
      const float tminx = t1x < t2x ? t1x : t2x, tmaxx = t1x < t2x ? t2x : t1x;
      const float tminy = t1y < t2y ? t1y : t2y, tmaxy = t1y < t2y ? t2y : t1y;
      const float tmin = tminx > tminy ? tminx : tminy;
      const float tmax = tmaxx < tmaxy ? tmaxx : tmaxy;
      const float enter = tmin > 0.0f ? tmin : 0.0f;
      t[i] = (tmax >= enter) ? enter : kInf;
    }
    best = MinOf(t, n, best);
  }
  return best;
}

inline float DistanceCircles(const float* __restrict cx, const float* __restrict cy, const float* __restrict cr,
                             std::size_t count, float px, float py, float best) {
  float t[kChunk];
  for (std::size_t base = 0; base < count; base += kChunk) {
    const std::size_t n = std::min(kChunk, count - base);
    for (std::size_t i = 0; i < n; ++i) {
      const float mx = px - cx[base + i], my = py - cy[base + i];
      t[i] = std::sqrt(mx * mx + my * my) - cr[base + i];
    }
    best = MinOf(t, n, best);
  }
  return best;
}

inline float DistanceSegments(const float* __restrict ax, const float* __restrict ay, const float* __restrict ex,
                              const float* __restrict ey, std::size_t count, float px, float py, float best) {
  float t[kChunk];
  for (std::size_t base = 0; base < count; base += kChunk) {
    const std::size_t n = std::min(kChunk, count - base);
    for (std::size_t i = 0; i < n; ++i) {
      const float wx = px - ax[base + i], wy = py - ay[base + i];
      const float sx = ex[base + i], sy = ey[base + i];
      const float len2 = sx * sx + sy * sy;
      const float inv = len2 > 0.0f ? 1.0f / (len2 > 0.0f ? len2 : 1.0f) : 0.0f;
      float u = (wx * sx + wy * sy) * inv;
      u = u < 0.0f ? 0.0f : u;
      u = u > 1.0f ? 1.0f : u;
      const float qx = wx - u * sx, qy = wy - u * sy;
      t[i] = std::sqrt(qx * qx + qy * qy);
    }
    best = MinOf(t, n, best);
  }
  return best;
}

inline float DistanceBoxes(const float* __restrict cx, const float* __restrict cy, const float* __restrict cc,
                           const float* __restrict cs, const float* __restrict hw, const float* __restrict hh,
                           std::size_t count, float px, float py, float best) {
  float t[kChunk];
  for (std::size_t base = 0; base < count; base += kChunk) {
    const std::size_t n = std::min(kChunk, count - base);
    for (std::size_t i = 0; i < n; ++i) {
      const float rx = px - cx[base + i], ry = py - cy[base + i];
      const float c = cc[base + i], s = cs[base + i];
      const float lx = std::fabs(c * rx + s * ry) - hw[base + i];
      const float ly = std::fabs(-s * rx + c * ry) - hh[base + i];
      const float ox = lx > 0.0f ? lx : 0.0f, oy = ly > 0.0f ? ly : 0.0f;
      const float inside = lx > ly ? lx : ly;
      t[i] = std::sqrt(ox * ox + oy * oy) + (inside < 0.0f ? inside : 0.0f);
    }
    best = MinOf(t, n, best);
  }
  return best;
}

}  // namespace flctune::sim::kernels
