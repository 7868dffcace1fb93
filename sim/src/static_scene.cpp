#include "flctune/sim/static_scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "ray_kernels.hpp"

namespace flctune::sim {
namespace {

using kernels::kInf;


bool IsStatic(const Obstacle& o) { return !o.moving() || o.shape == Obstacle::Shape::kSegment; }

struct Aabb {
  double x0, y0, x1, y1;
};

Aabb BoundsOf(const Obstacle& o) {
  switch (o.shape) {
    case Obstacle::Shape::kCircle:
      return {o.pose.x_m - o.radius_m, o.pose.y_m - o.radius_m, o.pose.x_m + o.radius_m, o.pose.y_m + o.radius_m};
    case Obstacle::Shape::kBox: {
      const double c = std::fabs(std::cos(o.pose.yaw_rad)), s = std::fabs(std::sin(o.pose.yaw_rad));
      const double ex = c * o.half_width_m + s * o.half_height_m, ey = s * o.half_width_m + c * o.half_height_m;
      return {o.pose.x_m - ex, o.pose.y_m - ey, o.pose.x_m + ex, o.pose.y_m + ey};
    }
    case Obstacle::Shape::kSegment:
      break;
  }
  return {std::min(o.a.x_m, o.b.x_m), std::min(o.a.y_m, o.b.y_m), std::max(o.a.x_m, o.b.x_m),
          std::max(o.a.y_m, o.b.y_m)};
}

// A 64-bit hash of the doubles that define the static obstacles: each
// value's bits are mixed (splitmix64's finaliser) into a running state.
struct Hasher {
  std::uint64_t h = 0x9e3779b97f4a7c15ull;
  void Add(double v) {
    std::uint64_t z;
    std::memcpy(&z, &v, sizeof z);
    z ^= h + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    h = z ^ (z >> 31);
  }
};

void PushBox(BoxArrays* b, const Obstacle& o) {
  b->cx.push_back(static_cast<float>(o.pose.x_m));
  b->cy.push_back(static_cast<float>(o.pose.y_m));
  b->c.push_back(static_cast<float>(std::cos(o.pose.yaw_rad)));
  b->s.push_back(static_cast<float>(std::sin(o.pose.yaw_rad)));
  b->hw.push_back(static_cast<float>(o.half_width_m));
  b->hh.push_back(static_cast<float>(o.half_height_m));
}

void CopyBox(const BoxArrays& from, std::size_t i, BoxArrays* to, std::size_t j) {
  to->cx[j] = from.cx[i];
  to->cy[j] = from.cy[i];
  to->c[j] = from.c[i];
  to->s[j] = from.s[i];
  to->hw[j] = from.hw[i];
  to->hh[j] = from.hh[i];
}

template <typename V>
std::size_t Bytes(const V& v) {
  return v.capacity() * sizeof(typename V::value_type);
}

}  // namespace

std::optional<std::string> Validate(const StaticSceneOptions& o) {
  std::ostringstream os;
  if (o.grid_min_obstacles < 1) {
    os << "StaticSceneOptions::grid_min_obstacles = " << o.grid_min_obstacles << "; must be >= 1";
  } else if (!(o.cell_m >= 0.0) || !std::isfinite(o.cell_m)) {
    os << "StaticSceneOptions::cell_m = " << o.cell_m << "; must be >= 0 (0: automatic)";
  } else {
    return std::nullopt;
  }
  return os.str();
}

std::uint64_t StaticScene::Fingerprint(const Scenario& scenario) {
  Hasher h;
  for (const Obstacle& o : scenario.obstacles) {
    if (!IsStatic(o)) continue;
    h.Add(static_cast<double>(static_cast<int>(o.shape)));
    if (o.shape == Obstacle::Shape::kSegment) {
      h.Add(o.a.x_m);
      h.Add(o.a.y_m);
      h.Add(o.b.x_m);
      h.Add(o.b.y_m);
    } else {
      h.Add(o.pose.x_m);
      h.Add(o.pose.y_m);
      h.Add(o.pose.yaw_rad);
      h.Add(o.shape == Obstacle::Shape::kBox ? o.half_width_m : o.radius_m);
      h.Add(o.shape == Obstacle::Shape::kBox ? o.half_height_m : 0.0);
    }
  }
  return h.h;
}

StaticScene::StaticScene(const Scenario& scenario, const StaticSceneOptions& options) {
  if (auto err = Validate(options)) throw std::invalid_argument(*err);
  fingerprint_ = Fingerprint(scenario);
  std::vector<std::uint32_t> box_ids, circle_ids;
  for (std::size_t i = 0; i < scenario.obstacles.size(); ++i) {
    const Obstacle& o = scenario.obstacles[i];
    switch (o.shape) {
      case Obstacle::Shape::kCircle:
        kernels::CheckSize(o.radius_m, "radius_m", i);
        break;
      case Obstacle::Shape::kBox:
        kernels::CheckSize(o.half_width_m, "half_width_m", i);
        kernels::CheckSize(o.half_height_m, "half_height_m", i);
        break;
      case Obstacle::Shape::kSegment:
        break;
    }
    if (!IsStatic(o)) continue;
    const auto id = static_cast<std::uint32_t>(obstacles_.size());
    obstacles_.push_back(o);
    obstacles_.back().waypoints.clear();
    switch (o.shape) {
      case Obstacle::Shape::kCircle:
        circle_ids.push_back(id);
        circles_.cx.push_back(static_cast<float>(o.pose.x_m));
        circles_.cy.push_back(static_cast<float>(o.pose.y_m));
        circles_.r.push_back(static_cast<float>(o.radius_m));
        break;
      case Obstacle::Shape::kBox:
        box_ids.push_back(id);
        PushBox(&boxes_, o);
        break;
      case Obstacle::Shape::kSegment:
        segments_.ax.push_back(static_cast<float>(o.a.x_m));
        segments_.ay.push_back(static_cast<float>(o.a.y_m));
        segments_.ex.push_back(static_cast<float>(o.b.x_m - o.a.x_m));
        segments_.ey.push_back(static_cast<float>(o.b.y_m - o.a.y_m));
        break;
    }
  }
  if (boxes_.size() + circles_.size() >= options.grid_min_obstacles) Build(box_ids, circle_ids, options.cell_m);
}

void StaticScene::Build(const std::vector<std::uint32_t>& box_ids, const std::vector<std::uint32_t>& circle_ids,
                        double cell_m) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<Aabb> boxes(obstacles_.size());
  Aabb all{inf, inf, -inf, -inf};
  for (std::size_t i = 0; i < obstacles_.size(); ++i) {
    Aabb b = BoundsOf(obstacles_[i]);
    b = {b.x0 - kBinMargin_m, b.y0 - kBinMargin_m, b.x1 + kBinMargin_m, b.y1 + kBinMargin_m};
    boxes[i] = b;
    all = {std::min(all.x0, b.x0), std::min(all.y0, b.y0), std::max(all.x1, b.x1), std::max(all.y1, b.y1)};
  }
  if (!(std::isfinite(all.x0) && std::isfinite(all.y0) && std::isfinite(all.x1) && std::isfinite(all.y1))) return;
  const double w = all.x1 - all.x0, hgt = all.y1 - all.y0;
  double h = cell_m;
  if (h <= 0.0) {
    const double n = static_cast<double>(box_ids.size() + circle_ids.size());
    h = std::min(4.0, std::max(0.25, std::sqrt(w * hgt / n)));
  }
  // At most ~4 M cells (an 80 x 80 m map at 0.04 m would exceed it): coarsen.
  while ((w / h + 1.0) * (hgt / h + 1.0) > 4.0e6) h *= 2.0;
  cell_m_ = h;
  inv_cell_ = 1.0 / h;
  x0_ = all.x0;
  y0_ = all.y0;
  nx_ = std::max(1, static_cast<int>(std::ceil(w * inv_cell_)));
  ny_ = std::max(1, static_cast<int>(std::ceil(hgt * inv_cell_)));
  const std::size_t cells = cell_count();
  auto range = [&](const Aabb& b, int* i0, int* j0, int* i1, int* j1) {
    auto clampi = [](double v, int n) { return std::min(n - 1, std::max(0, static_cast<int>(std::floor(v)))); };
    *i0 = clampi((b.x0 - x0_) * inv_cell_, nx_);
    *i1 = clampi((b.x1 - x0_) * inv_cell_, nx_);
    *j0 = clampi((b.y0 - y0_) * inv_cell_, ny_);
    *j1 = clampi((b.y1 - y0_) * inv_cell_, ny_);
  };
  // Counting pass, then a fill pass (CSR).
  box_begin_.assign(cells + 1, 0);
  circle_begin_.assign(cells + 1, 0);
  id_begin_.assign(cells + 1, 0);
  std::vector<std::uint8_t> kind(obstacles_.size(), 2);  // 0 box, 1 circle, 2 segment
  for (std::uint32_t id : box_ids) kind[id] = 0;
  for (std::uint32_t id : circle_ids) kind[id] = 1;
  // Calls f(id, cell) for every cell that obstacle id's inflated box touches.
  const auto for_each_binning = [&](auto&& f) {
    for (std::size_t id = 0; id < obstacles_.size(); ++id) {
      int i0, j0, i1, j1;
      range(boxes[id], &i0, &j0, &i1, &j1);
      for (int j = j0; j <= j1; ++j) {
        for (int i = i0; i <= i1; ++i) f(id, static_cast<std::size_t>(j) * nx_ + i);
      }
    }
  };
  for_each_binning([&](std::size_t id, std::size_t c) {
    ++id_begin_[c + 1];
    if (kind[id] == 0) ++box_begin_[c + 1];
    if (kind[id] == 1) ++circle_begin_[c + 1];
  });
  for (std::size_t c = 0; c < cells; ++c) {
    box_begin_[c + 1] += box_begin_[c];
    circle_begin_[c + 1] += circle_begin_[c];
    id_begin_[c + 1] += id_begin_[c];
  }
  auto resize_boxes = [](BoxArrays* b, std::size_t n) {
    for (auto* v : {&b->cx, &b->cy, &b->c, &b->s, &b->hw, &b->hh}) v->resize(n);
  };
  resize_boxes(&cell_boxes_, box_begin_[cells]);
  for (auto* v : {&cell_circles_.cx, &cell_circles_.cy, &cell_circles_.r}) v->resize(circle_begin_[cells]);
  cell_ids_.resize(id_begin_[cells]);
  std::vector<std::uint32_t> box_at(box_begin_.begin(), box_begin_.end() - 1);
  std::vector<std::uint32_t> circle_at(circle_begin_.begin(), circle_begin_.end() - 1);
  std::vector<std::uint32_t> id_at(id_begin_.begin(), id_begin_.end() - 1);
  std::vector<std::uint32_t> slot(obstacles_.size(), 0);  // index in boxes_ / circles_
  for (std::size_t k = 0; k < box_ids.size(); ++k) slot[box_ids[k]] = static_cast<std::uint32_t>(k);
  for (std::size_t k = 0; k < circle_ids.size(); ++k) slot[circle_ids[k]] = static_cast<std::uint32_t>(k);
  for_each_binning([&](std::size_t id, std::size_t c) {
    cell_ids_[id_at[c]++] = static_cast<std::uint32_t>(id);
    if (kind[id] == 0) CopyBox(boxes_, slot[id], &cell_boxes_, box_at[c]++);
    if (kind[id] == 1) {
      const std::size_t k = circle_at[c]++;
      cell_circles_.cx[k] = circles_.cx[slot[id]];
      cell_circles_.cy[k] = circles_.cy[slot[id]];
      cell_circles_.r[k] = circles_.r[slot[id]];
    }
  });
}

float StaticScene::CastBrute(float ox, float oy, float dx, float dy) const {
  float best = kernels::CastCircles(circles_.cx.data(), circles_.cy.data(), circles_.r.data(), circles_.size(), ox,
                                    oy, dx, dy, kInf);
  best = kernels::CastSegments(segments_.ax.data(), segments_.ay.data(), segments_.ex.data(), segments_.ey.data(),
                               segments_.size(), ox, oy, dx, dy, best);
  return kernels::CastBoxes(boxes_.cx.data(), boxes_.cy.data(), boxes_.c.data(), boxes_.s.data(), boxes_.hw.data(),
                            boxes_.hh.data(), boxes_.size(), ox, oy, dx, dy, best);
}

float StaticScene::CastRay(float ox, float oy, float dx, float dy, float max_t) const {
  if (!has_grid() || !(max_t <= kGridMaxRay_m)) return CastBrute(ox, oy, dx, dy);
  return CastGrid(ox, oy, dx, dy, max_t);
}

float StaticScene::CastGrid(float ox, float oy, float dx, float dy, float max_t) const {
  float best = kernels::CastSegments(segments_.ax.data(), segments_.ay.data(), segments_.ex.data(),
                                     segments_.ey.data(), segments_.size(), ox, oy, dx, dy, kInf);
  // Clip [0, max_t] to the grid's rectangle (slabs, in double).
  const double x = ox, y = oy, ux = dx, uy = dy;
  const double gx1 = x0_ + nx_ * cell_m_, gy1 = y0_ + ny_ * cell_m_;
  double t0 = 0.0, t1 = max_t;
  const auto clip = [&](double p, double u, double lo, double hi) {
    if (u == 0.0) return p >= lo && p <= hi;
    double a = (lo - p) / u, b = (hi - p) / u;
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    return t0 <= t1;
  };
  if (!clip(x, ux, x0_, gx1) || !clip(y, uy, y0_, gy1)) return best;
  const auto cell_of = [](double v, int n) { return std::min(n - 1, std::max(0, static_cast<int>(std::floor(v)))); };
  int i = cell_of((x + t0 * ux - x0_) * inv_cell_, nx_);
  int j = cell_of((y + t0 * uy - y0_) * inv_cell_, ny_);
  const int si = ux > 0.0 ? 1 : -1, sj = uy > 0.0 ? 1 : -1;
  // Parameter at which the ray crosses the next vertical / horizontal cell line.
  double tx = ux == 0.0 ? kInf : (x0_ + (i + (ux > 0.0 ? 1 : 0)) * cell_m_ - x) / ux;
  double ty = uy == 0.0 ? kInf : (y0_ + (j + (uy > 0.0 ? 1 : 0)) * cell_m_ - y) / uy;
  const double step_x = ux == 0.0 ? kInf : cell_m_ / std::fabs(ux);
  const double step_y = uy == 0.0 ? kInf : cell_m_ / std::fabs(uy);
  for (;;) {
    const std::size_t c = static_cast<std::size_t>(j) * nx_ + i;
    const std::uint32_t b0 = circle_begin_[c], b1 = circle_begin_[c + 1];
    if (b1 > b0) {
      best = kernels::CastCircles(cell_circles_.cx.data() + b0, cell_circles_.cy.data() + b0,
                                  cell_circles_.r.data() + b0, b1 - b0, ox, oy, dx, dy, best);
    }
    const std::uint32_t k0 = box_begin_[c], k1 = box_begin_[c + 1];
    if (k1 > k0) {
      best = kernels::CastBoxes(cell_boxes_.cx.data() + k0, cell_boxes_.cy.data() + k0, cell_boxes_.c.data() + k0,
                                cell_boxes_.s.data() + k0, cell_boxes_.hw.data() + k0, cell_boxes_.hh.data() + k0,
                                k1 - k0, ox, oy, dx, dy, best);
    }
    const double exit = std::min(tx, ty);
    if (static_cast<double>(best) <= exit || exit > t1) break;
    if (tx < ty) {
      i += si;
      if (i < 0 || i >= nx_) break;
      tx += step_x;
    } else {
      j += sj;
      if (j < 0 || j >= ny_) break;
      ty += step_y;
    }
  }
  return best;
}

float StaticScene::DistanceBrute(float px, float py) const {
  float best = kernels::DistanceCircles(circles_.cx.data(), circles_.cy.data(), circles_.r.data(), circles_.size(),
                                        px, py, kInf);
  best = kernels::DistanceSegments(segments_.ax.data(), segments_.ay.data(), segments_.ex.data(),
                                   segments_.ey.data(), segments_.size(), px, py, best);
  return kernels::DistanceBoxes(boxes_.cx.data(), boxes_.cy.data(), boxes_.c.data(), boxes_.s.data(),
                                boxes_.hw.data(), boxes_.hh.data(), boxes_.size(), px, py, best);
}

float StaticScene::Distance(float px, float py) const {
  return has_grid() ? DistanceGrid(px, py) : DistanceBrute(px, py);
}

float StaticScene::DistanceGrid(float px, float py) const {
  float best = kernels::DistanceSegments(segments_.ax.data(), segments_.ay.data(), segments_.ex.data(),
                                         segments_.ey.data(), segments_.size(), px, py, kInf);
  const auto visit = [&](int i, int j) {
    const std::size_t c = static_cast<std::size_t>(j) * nx_ + i;
    const std::uint32_t b0 = circle_begin_[c], b1 = circle_begin_[c + 1];
    if (b1 > b0) {
      best = kernels::DistanceCircles(cell_circles_.cx.data() + b0, cell_circles_.cy.data() + b0,
                                      cell_circles_.r.data() + b0, b1 - b0, px, py, best);
    }
    const std::uint32_t k0 = box_begin_[c], k1 = box_begin_[c + 1];
    if (k1 > k0) {
      best = kernels::DistanceBoxes(cell_boxes_.cx.data() + k0, cell_boxes_.cy.data() + k0,
                                    cell_boxes_.c.data() + k0, cell_boxes_.s.data() + k0,
                                    cell_boxes_.hw.data() + k0, cell_boxes_.hh.data() + k0, k1 - k0, px, py, best);
    }
  };
  const double x = px, y = py;
  const auto cell_of = [](double v, int n) { return std::min(n - 1, std::max(0, static_cast<int>(std::floor(v)))); };
  const int ci = cell_of((x - x0_) * inv_cell_, nx_), cj = cell_of((y - y0_) * inv_cell_, ny_);
  // Rounding allowance: a float distance is within ~1e-5 m of the exact one
  // at map coordinates; 1e-3 m (plus a relative term far out) is generous.
  const double tol = 1e-3 + 1e-6 * (std::fabs(x) + std::fabs(y));
  for (int k = 0;; ++k) {
    const int i0 = ci - k, i1 = ci + k, j0 = cj - k, j1 = cj + k;
    if (k == 0) {
      visit(ci, cj);
    } else {
      for (int i = std::max(i0, 0); i <= std::min(i1, nx_ - 1); ++i) {
        if (j0 >= 0) visit(i, j0);
        if (j1 < ny_) visit(i, j1);
      }
      for (int j = std::max(j0 + 1, 0); j <= std::min(j1 - 1, ny_ - 1); ++j) {
        if (i0 >= 0) visit(i0, j);
        if (i1 < nx_) visit(i1, j);
      }
    }
    // Every unvisited cell lies beyond one side of the visited block that
    // still has cells behind it; an obstacle binned in none of the visited
    // cells is at least that far away.
    double bound = kInf;
    bool more = false;
    if (i0 > 0) more = true, bound = std::min(bound, x - (x0_ + i0 * cell_m_));
    if (i1 < nx_ - 1) more = true, bound = std::min(bound, x0_ + (i1 + 1) * cell_m_ - x);
    if (j0 > 0) more = true, bound = std::min(bound, y - (y0_ + j0 * cell_m_));
    if (j1 < ny_ - 1) more = true, bound = std::min(bound, y0_ + (j1 + 1) * cell_m_ - y);
    if (!more || static_cast<double>(best) < bound - tol) break;
  }
  return best;
}

void StaticScene::Query(double min_x, double min_y, double max_x, double max_y,
                        std::vector<std::uint32_t>* ids) const {
  if (!has_grid()) {
    for (std::size_t id = 0; id < obstacles_.size(); ++id) ids->push_back(static_cast<std::uint32_t>(id));
    return;
  }
  const auto cell_of = [](double v, int n) { return std::min(n - 1, std::max(0, static_cast<int>(std::floor(v)))); };
  if (max_x < x0_ || max_y < y0_ || min_x > x0_ + nx_ * cell_m_ || min_y > y0_ + ny_ * cell_m_) return;
  const int i0 = cell_of((min_x - x0_) * inv_cell_, nx_), i1 = cell_of((max_x - x0_) * inv_cell_, nx_);
  const int j0 = cell_of((min_y - y0_) * inv_cell_, ny_), j1 = cell_of((max_y - y0_) * inv_cell_, ny_);
  for (int j = j0; j <= j1; ++j) {
    for (int i = i0; i <= i1; ++i) {
      const std::size_t c = static_cast<std::size_t>(j) * nx_ + i;
      ids->insert(ids->end(), cell_ids_.begin() + id_begin_[c], cell_ids_.begin() + id_begin_[c + 1]);
    }
  }
}

std::size_t StaticScene::memory_bytes() const {
  std::size_t n = Bytes(obstacles_) + Bytes(box_begin_) + Bytes(circle_begin_) + Bytes(id_begin_) + Bytes(cell_ids_);
  for (const BoxArrays* b : {&boxes_, &cell_boxes_}) {
    n += Bytes(b->cx) + Bytes(b->cy) + Bytes(b->c) + Bytes(b->s) + Bytes(b->hw) + Bytes(b->hh);
  }
  for (const CircleArrays* c : {&circles_, &cell_circles_}) n += Bytes(c->cx) + Bytes(c->cy) + Bytes(c->r);
  n += Bytes(segments_.ax) + Bytes(segments_.ay) + Bytes(segments_.ex) + Bytes(segments_.ey);
  return n;
}

void ShareStaticScenes(std::vector<Scenario>* scenarios, const StaticSceneOptions& options) {
  if (auto err = Validate(options)) throw std::invalid_argument(*err);
  std::unordered_map<std::uint64_t, std::shared_ptr<const StaticScene>> built;
  for (Scenario& s : *scenarios) {
    std::size_t n = 0;
    for (const Obstacle& o : s.obstacles) n += IsStatic(o) && o.shape != Obstacle::Shape::kSegment;
    if (n < options.grid_min_obstacles) continue;
    const std::uint64_t f = StaticScene::Fingerprint(s);
    if (s.static_scene != nullptr && s.static_scene->fingerprint() == f) continue;
    std::shared_ptr<const StaticScene>& shared = built[f];
    if (shared == nullptr) shared = std::make_shared<const StaticScene>(s, options);
    s.static_scene = shared;
  }
}

}  // namespace flctune::sim
