// Start/goal sampling on an imported map (map_sampling.hpp).
#include "flctune/sim/map_sampling.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "flctune/base/random.hpp"

namespace flctune::sim {
namespace {

// The fifth stream word, after the generators' 1 room, 2 corridor, 3 dynamic.
constexpr std::uint64_t kMapSamplingKind = 4;
constexpr double kPi = 3.14159265358979323846;

std::string Metres(double v) {
  if (std::isinf(v)) return "unlimited";
  std::ostringstream m;
  m << v;
  return m.str();
}

}  // namespace

std::optional<std::string> Validate(const MapSamplingOptions& o) {
  if (auto e = Validate(o.grid)) return e;
  std::ostringstream m;
  if (!(o.clearance_m >= 0.0 && o.clearance_m + o.grid.robot_radius_m <= 5.0)) {
    m << "MapSamplingOptions::clearance_m = " << o.clearance_m << "; must be >= 0 and robot radius + clearance <= 5 m";
  } else if (!(o.min_path_m >= 0.0 && std::isfinite(o.min_path_m))) {
    m << "MapSamplingOptions::min_path_m = " << o.min_path_m << "; must be finite and >= 0";
  } else if (!(o.max_path_m >= o.min_path_m)) {  // also catches NaN
    m << "MapSamplingOptions::max_path_m = " << o.max_path_m << "; must be >= min_path_m = " << o.min_path_m;
  } else if (!(o.goal_tolerance_m > 0.0 && std::isfinite(o.goal_tolerance_m))) {
    m << "MapSamplingOptions::goal_tolerance_m = " << o.goal_tolerance_m << "; must be finite and > 0";
  } else if (!(o.timeout_s >= 0.0 && std::isfinite(o.timeout_s))) {
    m << "MapSamplingOptions::timeout_s = " << o.timeout_s << "; must be > 0 (fixed) or 0 (from the path length)";
  } else if (!(o.max_attempts >= 1 && o.max_attempts <= 10000)) {
    m << "MapSamplingOptions::max_attempts = " << o.max_attempts << "; must be in [1, 10000]";
  } else {
    return std::nullopt;
  }
  return m.str();
}

double SampledTimeout(double path_m) { return std::max(60.0, 4.0 * path_m / 0.3); }

MapSampler::MapSampler(const ImportedMap& map, std::string source, const MapSamplingOptions& options)
    : options_(options) {
  if (auto e = Validate(options_)) throw std::invalid_argument(*e);
  if (options_.name.empty()) options_.name = "map/" + std::filesystem::path(source).stem().string();
  base_.name = options_.name;
  base_.source = std::move(source);
  base_.obstacles = map.obstacles;
  base_.min_corner = map.min_corner;
  base_.max_corner = map.max_corner;
  base_.goal_tolerance_m = options_.goal_tolerance_m;
  path_grid_ = OccupancyGrid::Build(base_, options_.grid);
  const double need = options_.grid.robot_radius_m + options_.clearance_m;
  GridOptions clear = options_.grid;
  clear.robot_radius_m += options_.clearance_m;
  const OccupancyGrid clear_grid = OccupancyGrid::Build(base_, clear);

  // Components of the path grid, with ShortestPath's moves (8-connected, no
  // corner cutting), so a goal in the start's component is reachable.
  const int w = path_grid_.width(), h = path_grid_.height();
  const std::size_t n = static_cast<std::size_t>(w) * h;
  std::vector<int> label(n, -1);
  std::vector<int> queue;
  static constexpr int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  static constexpr int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  int components = 0;
  std::int64_t free_cells = 0;
  for (int id0 = 0; id0 < static_cast<int>(n); ++id0) {
    if (label[id0] >= 0 || path_grid_.Blocked(id0 % w, id0 / w)) continue;
    queue.assign(1, id0);
    label[id0] = components;
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const int c = queue[head], cx = c % w, cy = c / w;
      for (int k = 0; k < 8; ++k) {
        const int nx = cx + kDx[k], ny = cy + kDy[k];
        if (path_grid_.Blocked(nx, ny)) continue;
        if (k >= 4 && (path_grid_.Blocked(nx, cy) || path_grid_.Blocked(cx, ny))) continue;
        const int nid = ny * w + nx;
        if (label[nid] >= 0) continue;
        label[nid] = components;
        queue.push_back(nid);
      }
    }
    free_cells += static_cast<std::int64_t>(queue.size());
    ++components;
  }

  // Candidate cells: centre clear by radius + clearance (hence free in the
  // path grid too), grouped by component in (component, cell) order.
  for (int id = 0; id < static_cast<int>(n); ++id) {
    if (!clear_grid.Blocked(id % w, id / w) && EdgeClearance(path_grid_.CellCentre(id % w, id / w)) >= need) {
      candidates_.push_back(id);
    }
  }
  if (candidates_.empty()) {
    std::ostringstream m;
    m << base_.name << ": no free space for the robot: no cell of the " << w << " x " << h << " grid at "
      << options_.grid.resolution_m << " m has a clearance of robot radius " << options_.grid.robot_radius_m
      << " m + clearance_m " << options_.clearance_m << " m from the obstacles and the map's edge (" << free_cells
      << " cells are free for the radius alone); lower clearance_m or check the map (unknown_is_occupied)";
    throw std::runtime_error(m.str());
  }
  std::stable_sort(candidates_.begin(), candidates_.end(),
                   [&](int a, int b) { return label[a] < label[b]; });
  candidate_group_.resize(candidates_.size());
  for (std::size_t k = 0; k < candidates_.size(); ++k) {
    if (k == 0 || label[candidates_[k]] != label[candidates_[k - 1]]) {
      group_begin_.push_back(static_cast<std::int64_t>(k));
      group_end_.push_back(static_cast<std::int64_t>(k));
    }
    candidate_group_[k] = static_cast<int>(group_begin_.size()) - 1;
    ++group_end_.back();
  }
}

double MapSampler::EdgeClearance(Vec2 p) const {
  return std::min({p.x_m - base_.min_corner.x_m, base_.max_corner.x_m - p.x_m, p.y_m - base_.min_corner.y_m,
                   base_.max_corner.y_m - p.y_m});
}

double MapSampler::Clearance(Vec2 p) const { return std::min(StaticClearance(base_.obstacles, p), EdgeClearance(p)); }

Scenario MapSampler::Sample(std::uint64_t index) const {
  const double res = path_grid_.resolution_m();
  const Vec2 origin = path_grid_.origin();
  const int w = path_grid_.width();
  const double radius = options_.grid.robot_radius_m;
  const double need = radius + options_.clearance_m;
  const auto point_in = [&](int id, Stream& rng) {
    const double u = rng.Uniform(), v = rng.Uniform();
    return Vec2{origin.x_m + (id % w + u) * res, origin.y_m + (id / w + v) * res};
  };
  int not_clear = 0, too_short = 0, too_long = 0, unreachable = 0;
  std::string last;
  for (int attempt = 0; attempt < options_.max_attempts; ++attempt) {
    Stream rng({options_.seed, Purpose::kScenario, index, static_cast<std::uint64_t>(attempt), kMapSamplingKind});
    // Every attempt makes the same draws, whatever is rejected.
    const std::size_t ks = rng.UniformInt(static_cast<std::uint32_t>(candidates_.size()));
    const Vec2 start = point_in(candidates_[ks], rng);
    const int group = candidate_group_[ks];
    const std::int64_t gsize = group_end_[group] - group_begin_[group];
    const std::size_t kg =
        static_cast<std::size_t>(group_begin_[group] + rng.UniformInt(static_cast<std::uint32_t>(gsize)));
    const Vec2 goal = point_in(candidates_[kg], rng);
    const double yaw = rng.Uniform(-kPi, kPi);

    const double sc = Clearance(start), gc = Clearance(goal);
    if (sc < need || gc < need) {
      ++not_clear;
      std::ostringstream m;
      m << (sc < need ? "start" : "goal") << " clearance " << std::min(sc, gc) << " m < " << need << " m";
      last = m.str();
      continue;
    }
    const double straight = std::hypot(goal.x_m - start.x_m, goal.y_m - start.y_m);
    if (straight <= options_.goal_tolerance_m) {
      ++too_short;
      last = "goal within goal_tolerance_m of the start";
      continue;
    }
    if (straight > options_.max_path_m) {
      ++too_long;
      std::ostringstream m;
      m << "straight line " << straight << " m > max_path_m " << options_.max_path_m << " m";
      last = m.str();
      continue;
    }
    const PathResult path = ShortestPath(path_grid_, base_.obstacles, radius, start, goal);
    if (!path.found()) {
      ++unreachable;
      last = std::string(ToString(path.status)) + ": " + path.message;
      continue;
    }
    if (path.length_m < options_.min_path_m || path.length_m > options_.max_path_m) {
      ++(path.length_m < options_.min_path_m ? too_short : too_long);
      std::ostringstream m;
      m << "shortest path " << path.length_m << " m outside [min_path_m, max_path_m] = [" << options_.min_path_m << ", "
        << Metres(options_.max_path_m) << "] m";
      last = m.str();
      continue;
    }
    Scenario out = base_;
    out.name = options_.name + ":seed=" + std::to_string(options_.seed) + "/" + std::to_string(index);
    out.start = {start.x_m, start.y_m, yaw};
    out.goal = goal;
    out.shortest_path_m = path.length_m;
    out.timeout_s = options_.timeout_s > 0.0 ? options_.timeout_s : SampledTimeout(path.length_m);
    return out;
  }
  std::ostringstream m;
  m << options_.name << ":seed=" << options_.seed << "/" << index << ": no start/goal pair after "
    << options_.max_attempts << " attempts (clearance_m = " << options_.clearance_m
    << ", min_path_m = " << options_.min_path_m << ", max_path_m = " << Metres(options_.max_path_m) << "): "
    << not_clear << " not clear, " << too_short << " too short, " << too_long << " too long, " << unreachable
    << " unreachable; last: " << last;
  throw std::runtime_error(m.str());
}

std::vector<Scenario> SampleMapScenarios(const ImportedMap& map, const std::string& source,
                                         const MapSamplingOptions& options, std::uint64_t first, std::uint64_t count) {
  const MapSampler sampler(map, source, options);
  std::vector<Scenario> out;
  out.reserve(static_cast<std::size_t>(count));
  for (std::uint64_t i = 0; i < count; ++i) out.push_back(sampler.Sample(first + i));
  return out;
}

}  // namespace flctune::sim
