#include "flctune/sim/planner.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "flctune/sim/grid.hpp"

namespace flctune::sim {
namespace {

constexpr std::uint32_t kMaxCost = 253;
constexpr std::int64_t kMaxCells = 16'000'000;

std::string Bad(const char* field, double value, const char* rule) {
  std::ostringstream os;
  os << "PlannerOptions::" << field << " = " << value << "; " << rule;
  return os.str();
}

}  // namespace

std::optional<std::string> Validate(const PlannerOptions& o) {
  if (!(o.resolution_m >= 0.02 && o.resolution_m <= 0.5)) return Bad("resolution_m", o.resolution_m, "must be in [0.02, 0.5]");
  if (!(o.robot_radius_m >= 0.0 && o.robot_radius_m <= 2.0)) return Bad("robot_radius_m", o.robot_radius_m, "must be in [0, 2]");
  if (!(o.margin_m >= 0.0 && o.margin_m <= 2.0)) return Bad("margin_m", o.margin_m, "must be in [0, 2]");
  if (!(o.cost_radius_m > o.robot_radius_m + o.margin_m && o.cost_radius_m <= 3.0)) {
    return Bad("cost_radius_m", o.cost_radius_m, "must be > robot_radius_m + margin_m and <= 3");
  }
  if (!(o.cost_weight >= 0.0 && o.cost_weight <= 100.0)) return Bad("cost_weight", o.cost_weight, "must be in [0, 100]");
  if (!(o.heuristic_weight >= 1.0 && o.heuristic_weight <= 5.0)) {
    return Bad("heuristic_weight", o.heuristic_weight, "must be in [1, 5]");
  }
  if (!(o.escape_m >= 0.0 && o.escape_m <= 2.0)) return Bad("escape_m", o.escape_m, "must be in [0, 2]");
  return std::nullopt;
}

CostLayer::CostLayer(Vec2 origin, int width, int height, const PlannerOptions& options)
    : origin_(origin), width_(width), height_(height), options_(options) {
  if (auto e = Validate(options)) throw std::invalid_argument(*e);
  if (width < 1 || height < 1 || static_cast<std::int64_t>(width) * height > kMaxCells) {
    throw std::invalid_argument("CostLayer: " + std::to_string(width) + " x " + std::to_string(height) +
                                " cells; must be 1 to 16 million cells (use a coarser resolution_m)");
  }
  const double res = options.resolution_m;
  const double inscribed = options.robot_radius_m + options.margin_m;
  const int reach = static_cast<int>(std::ceil(options.cost_radius_m / res));
  for (int dy = -reach; dy <= reach; ++dy) {
    for (int dx = -reach; dx <= reach; ++dx) {
      const double d = res * std::hypot(static_cast<double>(dx), static_cast<double>(dy));
      if (d >= options.cost_radius_m) continue;
      Stamp s{dx, dy, d <= options.robot_radius_m, kMaxCost};
      if (d > inscribed) {
        s.cost = static_cast<std::uint32_t>(
            std::lround(kMaxCost * (options.cost_radius_m - d) / (options.cost_radius_m - inscribed)));
      }
      if (s.cost > 0 || s.lethal) stencil_.push_back(s);
    }
  }
  const std::size_t n = static_cast<std::size_t>(width) * height;
  lethal_.assign(n, 0);
  cost_.assign(n, 0);
  obstacle_.assign(n, 0);
}

CostLayer CostLayer::FromScenario(const Scenario& scenario, const PlannerOptions& options) {
  if (auto e = Validate(options)) throw std::invalid_argument(*e);
  GridOptions g;
  g.resolution_m = options.resolution_m;
  g.robot_radius_m = options.resolution_m * 0.7072;  // a cell whose square touches a shape
  g.max_cells = kMaxCells;
  const OccupancyGrid raster = OccupancyGrid::Build(scenario, g);
  CostLayer layer(raster.origin(), raster.width(), raster.height(), options);
  for (int iy = 0; iy < raster.height(); ++iy) {
    for (int ix = 0; ix < raster.width(); ++ix) {
      if (raster.Blocked(ix, iy)) layer.AddObstacle(ix, iy);
    }
  }
  return layer;
}

int CostLayer::CellX(double x_m) const { return static_cast<int>(std::floor((x_m - origin_.x_m) / options_.resolution_m)); }
int CostLayer::CellY(double y_m) const { return static_cast<int>(std::floor((y_m - origin_.y_m) / options_.resolution_m)); }
Vec2 CostLayer::CellCentre(int ix, int iy) const {
  return {origin_.x_m + (ix + 0.5) * options_.resolution_m, origin_.y_m + (iy + 0.5) * options_.resolution_m};
}

void CostLayer::Apply(int ix, int iy, int sign) {
  for (const Stamp& s : stencil_) {
    const int x = ix + s.dx, y = iy + s.dy;
    if (!Inside(x, y)) continue;
    const std::size_t i = Index(x, y);
    if (sign > 0) {
      lethal_[i] += s.lethal ? 1u : 0u;
      cost_[i] += s.cost;
    } else {
      lethal_[i] -= s.lethal ? 1u : 0u;
      cost_[i] -= s.cost;
    }
  }
}

void CostLayer::AddObstacle(int ix, int iy) {
  if (!Inside(ix, iy) || obstacle_[Index(ix, iy)]) return;
  obstacle_[Index(ix, iy)] = 1;
  Apply(ix, iy, +1);
}

void CostLayer::RemoveObstacle(int ix, int iy) {
  if (!Inside(ix, iy) || !obstacle_[Index(ix, iy)]) return;
  obstacle_[Index(ix, iy)] = 0;
  Apply(ix, iy, -1);
}

void CostLayer::Clear() {
  std::fill(lethal_.begin(), lethal_.end(), 0u);
  std::fill(cost_.begin(), cost_.end(), 0u);
  std::fill(obstacle_.begin(), obstacle_.end(), std::uint8_t{0});
}

void Planner::Reserve(const CostLayer& layer) {
  const std::size_t n = static_cast<std::size_t>(layer.width()) * layer.height();
  if (g_.size() < n) {
    g_.assign(n, 0.0f);
    parent_.assign(n, -1);
    seen_.assign(n, 0);
    closed_.assign(n, 0);
    generation_ = 0;
  }
  if (heap_.capacity() < n) heap_.reserve(n);
  if (cells_.capacity() < n) cells_.reserve(n);
}

PlanResult Planner::Plan(const CostLayer& layer, const CostLayer* extra, Vec2 start, Vec2 goal) {
  PlanResult r;
  PlanInto(layer, extra, start, goal, &r);
  return r;
}

void Planner::PlanInto(const CostLayer& layer, const CostLayer* extra, Vec2 start, Vec2 goal, PlanResult* out) {
  out->found = false;
  out->points.clear();
  out->length_m = 0.0;
  out->expanded = 0;
  const int sx = layer.CellX(start.x_m), sy = layer.CellY(start.y_m);
  const int gx = layer.CellX(goal.x_m), gy = layer.CellY(goal.y_m);
  if (!layer.Inside(sx, sy) || !layer.Inside(gx, gy)) return;
  Reserve(layer);
  if (++generation_ == 0) {  // wrapped: forget every stamp
    std::fill(seen_.begin(), seen_.end(), 0u);
    std::fill(closed_.begin(), closed_.end(), 0u);
    generation_ = 1;
  }
  const std::uint32_t gen = generation_;
  const PlannerOptions& o = layer.options();
  const double res = o.resolution_m;
  const int escape = static_cast<int>(std::ceil(o.escape_m / res));
  const std::size_t s = layer.Index(sx, sy), goal_i = layer.Index(gx, gy);
  const int w = layer.width();

  const auto lethal = [&](std::size_t i) { return LethalCell(layer, extra, i); };
  const auto cost = [&](std::size_t i) { return CellCost(layer, extra, i); };
  // Passable, and at what factor per metre (0 = impassable).
  const auto factor = [&](int x, int y, std::size_t i) -> double {
    const double c = 1.0 + o.cost_weight * cost(i) / static_cast<double>(kMaxCost);
    if (!lethal(i) || i == goal_i) return c;
    if (std::abs(x - sx) <= escape && std::abs(y - sy) <= escape) return 1.0 + 10.0 * o.cost_weight;
    return 0.0;
  };
  const auto heuristic = [&](int x, int y) {
    const double dx = std::abs(x - gx), dy = std::abs(y - gy);
    return o.heuristic_weight * res * (std::max(dx, dy) + (std::sqrt(2.0) - 1.0) * std::min(dx, dy));
  };

  heap_.clear();
  g_[s] = 0.0f;
  parent_[s] = -1;
  seen_[s] = gen;
  heap_.push_back({static_cast<float>(heuristic(sx, sy)), static_cast<std::int32_t>(s)});
  const auto cmp = std::greater<std::pair<float, std::int32_t>>();
  static const int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  static const int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  bool found = false;
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), cmp);
    const std::size_t c = static_cast<std::size_t>(heap_.back().second);
    heap_.pop_back();
    if (closed_[c] == gen) continue;
    closed_[c] = gen;
    ++out->expanded;
    if (c == goal_i) {
      found = true;
      break;
    }
    const int cx = static_cast<int>(c % static_cast<std::size_t>(w)), cy = static_cast<int>(c / static_cast<std::size_t>(w));
    for (int k = 0; k < 8; ++k) {
      const int nx = cx + kDx[k], ny = cy + kDy[k];
      if (!layer.Inside(nx, ny)) continue;
      const std::size_t n = layer.Index(nx, ny);
      if (closed_[n] == gen) continue;
      const double f = factor(nx, ny, n);
      if (f == 0.0) continue;
      if (k >= 4 && (factor(cx + kDx[k], cy, layer.Index(cx + kDx[k], cy)) == 0.0 ||
                     factor(cx, cy + kDy[k], layer.Index(cx, cy + kDy[k])) == 0.0)) {
        continue;  // no corner cutting past a lethal cell
      }
      const float ng = static_cast<float>(g_[c] + (k >= 4 ? std::sqrt(2.0) : 1.0) * res * f);
      if (seen_[n] != gen || ng < g_[n]) {
        seen_[n] = gen;
        g_[n] = ng;
        parent_[n] = static_cast<std::int32_t>(c);
        heap_.push_back({static_cast<float>(ng + heuristic(nx, ny)), static_cast<std::int32_t>(n)});
        std::push_heap(heap_.begin(), heap_.end(), cmp);
      }
    }
  }
  if (!found) return;
  cells_.clear();
  for (std::int32_t c = static_cast<std::int32_t>(goal_i); c >= 0; c = parent_[static_cast<std::size_t>(c)]) cells_.push_back(c);
  std::reverse(cells_.begin(), cells_.end());
  out->points.push_back(start);
  for (std::size_t k = 1; k + 1 < cells_.size(); ++k) {
    const std::size_t c = static_cast<std::size_t>(cells_[k]);
    out->points.push_back(layer.CellCentre(static_cast<int>(c % static_cast<std::size_t>(w)), static_cast<int>(c / static_cast<std::size_t>(w))));
  }
  out->points.push_back(goal);
  for (std::size_t k = 1; k < out->points.size(); ++k) {
    out->length_m += std::hypot(out->points[k].x_m - out->points[k - 1].x_m, out->points[k].y_m - out->points[k - 1].y_m);
  }
  out->found = true;
}

}  // namespace flctune::sim
