#include "flctune/sim/perception.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace flctune::sim {
namespace {

constexpr double kPi = 3.141592653589793;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// S(theta) = x sin(theta) - |y| cos(theta) >= 0  <=>  |bearing of (x, y)| <= theta,
// for theta in (0, pi]: sector tests without atan2.
inline bool Within(double x, double abs_y, double cos_t, double sin_t) { return x * sin_t - abs_y * cos_t >= 0.0; }

std::string Bad(const char* field, double value, const char* rule) {
  std::ostringstream os;
  os << "PerceptionOptions::" << field << " = " << value << "; " << rule;
  return os.str();
}

}  // namespace

std::optional<std::string> Validate(const PerceptionOptions& o) {
  if (!(o.memory_s >= 0.0 && o.memory_s <= 60.0)) return Bad("memory_s", o.memory_s, "must be in [0, 60]");
  if (!(o.memory_range_m > 0.0 && o.memory_range_m <= 50.0)) {
    return Bad("memory_range_m", o.memory_range_m, "must be in (0, 50]");
  }
  if (!(o.memory_cell_m >= 0.005 && o.memory_cell_m <= 1.0)) {
    return Bad("memory_cell_m", o.memory_cell_m, "must be in [0.005, 1]");
  }
  if (!(o.clear_margin_m >= 0.0 && o.clear_margin_m <= 2.0)) {
    return Bad("clear_margin_m", o.clear_margin_m, "must be in [0, 2]");
  }
  if (!(o.clear_width_m >= 0.0 && o.clear_width_m <= 1.0)) return Bad("clear_width_m", o.clear_width_m, "must be in [0, 1]");
  if (!(o.clear_nan_beyond_m >= 0.0 && std::isfinite(o.clear_nan_beyond_m))) {
    return Bad("clear_nan_beyond_m", o.clear_nan_beyond_m, "must be finite and >= 0");
  }
  if (o.capacity < 16 || o.capacity > (1 << 20)) return Bad("capacity", o.capacity, "must be in [16, 1048576]");
  if (o.custom_sectors) {
    if (!(o.side_outer_rad > 0.0 && o.side_outer_rad <= kPi + 1e-12)) {
      return Bad("side_outer_rad", o.side_outer_rad, "must be in (0, pi]");
    }
    if (!(o.center_half_rad > 0.0 && o.center_half_rad < o.side_outer_rad)) {
      return Bad("center_half_rad", o.center_half_rad, "must be in (0, side_outer_rad)");
    }
    if (!(o.obstacle_half_rad > 0.0 && o.obstacle_half_rad <= kPi + 1e-12)) {
      return Bad("obstacle_half_rad", o.obstacle_half_rad, "must be in (0, pi]");
    }
    if (!(o.obstacle_band_m >= 0.0 && o.obstacle_band_m <= 5.0)) {
      return Bad("obstacle_band_m", o.obstacle_band_m, "must be in [0, 5]");
    }
  }
  return std::nullopt;
}

ObstacleMemory::ObstacleMemory(const PerceptionOptions& options, const SensorDef& sensor)
    : options_(options), sensor_(sensor) {
  if (auto e = Validate(options)) throw std::invalid_argument(*e);
  if (auto e = Validate(sensor)) throw std::invalid_argument(*e);
  const int n = sensor.num_rays;
  ray_step_rad_ = sensor.fov_rad / n;
  for (int i = 0; i < n; ++i) {
    const double a = -0.5 * sensor.fov_rad + (i + 0.5) * ray_step_rad_;  // as RangeSensor
    ray_angle_.push_back(a);
    ray_cos_.push_back(std::cos(a));
    ray_sin_.push_back(std::sin(a));
  }
  double c = options.center_half_rad, o = options.side_outer_rad, h = options.obstacle_half_rad;
  if (!options.custom_sectors) {  // the sensor's own split (sensor.hpp)
    c = sensor.subsector_span_rad / 6.0;
    o = sensor.subsector_span_rad / 2.0;
    h = std::min(kPi, sensor.fov_rad / 2.0);
  }
  c_cos_ = std::cos(c), c_sin_ = std::sin(c);
  o_cos_ = std::cos(o), o_sin_ = std::sin(o);
  ob_cos_ = std::cos(h), ob_sin_ = std::sin(h);
  const std::size_t cap = static_cast<std::size_t>(options.capacity);
  pool_.resize(cap);
  free_.reserve(cap);
  alive_.reserve(cap);
  std::size_t slots = 16;
  while (slots < 2 * cap) slots *= 2;
  slots_.assign(slots, -1);
  slot_mask_ = static_cast<std::uint32_t>(slots - 1);
  Reset();
}

void ObstacleMemory::Reset() {
  alive_.clear();
  free_.clear();
  for (int i = options_.capacity - 1; i >= 0; --i) free_.push_back(i);
  std::fill(slots_.begin(), slots_.end(), -1);
}

std::uint32_t ObstacleMemory::Slot(std::int32_t cx, std::int32_t cy) const {
  const std::uint32_t h = static_cast<std::uint32_t>(cx) * 73856093u ^ static_cast<std::uint32_t>(cy) * 19349663u;
  return (h ^ (h >> 15)) & slot_mask_;
}

void ObstacleMemory::Remember(double x, double y, double t) {
  const auto cx = static_cast<std::int32_t>(std::floor(x / options_.memory_cell_m));
  const auto cy = static_cast<std::int32_t>(std::floor(y / options_.memory_cell_m));
  std::int32_t& slot = slots_[Slot(cx, cy)];
  // A slot may point at a point that was forgotten, or reused for another
  // cell: only a live point of this very cell is refreshed. (alive_ holds
  // indices; a forgotten point has seen_s = -inf.)
  if (slot >= 0) {
    Point& p = pool_[static_cast<std::size_t>(slot)];
    if (p.cx == cx && p.cy == cy && p.seen_s > -kInf) {
      p.x = x, p.y = y, p.seen_s = t;
      return;
    }
  }
  if (free_.empty()) return;  // full: drop (see the header)
  const std::int32_t idx = free_.back();
  free_.pop_back();
  pool_[static_cast<std::size_t>(idx)] = Point{x, y, t, cx, cy};
  alive_.push_back(idx);
  slot = idx;
}

SectorInputs ObstacleMemory::Update(const Observation& o) {
  if (options_.identity()) {
    return SectorInputs{o.sector_left_m, o.sector_center_m, o.sector_right_m, o.obstacle_distance_m};
  }
  const double yaw = o.odom_pose.yaw_rad;
  const double ch = std::cos(yaw), sh = std::sin(yaw);
  const double ox = o.odom_pose.x_m + sensor_.mount_x_m * ch;
  const double oy = o.odom_pose.y_m + sensor_.mount_x_m * sh;
  const double t = o.time_s;
  const int n = o.ray_m != nullptr ? std::min(o.num_rays, static_cast<int>(ray_angle_.size())) : 0;
  const double half_fov = 0.5 * sensor_.fov_rad;
  const double fov_cos = std::cos(std::min(half_fov, kPi)), fov_sin = std::sin(std::min(half_fov, kPi));
  const double range2 = options_.memory_range_m * options_.memory_range_m;
  double best[4] = {kInf, kInf, kInf, kInf};  // left, centre, right, obstacle (squared ranges)
  const double band = options_.custom_sectors ? options_.obstacle_band_m : 0.0;

  const auto add = [&](double lx, double ly, double r2) {
    const double ay = std::fabs(ly);
    if (r2 < best[3] && Within(lx, ay, ob_cos_, ob_sin_) && (band <= 0.0 || (lx >= 0.0 && ay <= band))) best[3] = r2;
    int k;
    if (Within(lx, ay, c_cos_, c_sin_)) {
      k = 1;
    } else if (Within(lx, ay, o_cos_, o_sin_)) {
      k = ly < 0.0 ? 2 : 0;
    } else {
      return;
    }
    if (r2 < best[k]) best[k] = r2;
  };

  // 1-2. Forget and clear the remembered points; the rest count.
  for (std::size_t j = 0; j < alive_.size();) {
    const std::int32_t idx = alive_[j];
    Point& p = pool_[static_cast<std::size_t>(idx)];
    const double dx = p.x - ox, dy = p.y - oy;
    const double lx = ch * dx + sh * dy, ly = -sh * dx + ch * dy;
    const double r2 = lx * lx + ly * ly;
    bool forget = t - p.seen_s > options_.memory_s || r2 > range2;
    if (!forget && n > 0 && Within(lx, std::fabs(ly), fov_cos, fov_sin)) {
      const double a = std::atan2(ly, lx);
      int i = static_cast<int>(std::floor((a + half_fov) / ray_step_rad_));
      i = i < 0 ? 0 : (i >= n ? n - 1 : i);
      const double along = ray_cos_[i] * lx + ray_sin_[i] * ly;
      const double lateral = std::fabs(ray_cos_[i] * ly - ray_sin_[i] * lx);
      if (lateral <= options_.clear_width_m) {
        const double r = o.ray_m[i];
        if (std::isnan(r)) {
          forget = along >= options_.clear_nan_beyond_m && along + options_.clear_margin_m <= sensor_.max_range_m;
        } else {
          forget = r >= along + options_.clear_margin_m;
        }
      }
    }
    if (forget) {
      p.seen_s = -kInf;
      free_.push_back(idx);
      alive_[j] = alive_.back();
      alive_.pop_back();
      continue;
    }
    add(lx, ly, r2);
    ++j;
  }

  // 3-4. This frame's hits count, and are remembered.
  for (int i = 0; i < n; ++i) {
    const double r = o.ray_m[i];
    if (std::isnan(r)) continue;
    add(r * ray_cos_[i], r * ray_sin_[i], r * r);
    if (options_.memory_s > 0.0) {
      const double dx = ch * ray_cos_[i] - sh * ray_sin_[i], dy = sh * ray_cos_[i] + ch * ray_sin_[i];
      Remember(ox + r * dx, oy + r * dy, t);
    }
  }

  const auto out = [](double r2) { return r2 < kInf ? std::sqrt(r2) : kNaN; };
  return SectorInputs{out(best[0]), out(best[1]), out(best[2]), out(best[3])};
}

std::vector<Vec2> ObstacleMemory::Points() const {
  std::vector<Vec2> out;
  PointsInto(&out);
  return out;
}

void ObstacleMemory::PointsInto(std::vector<Vec2>* out) const {
  out->clear();
  for (std::int32_t idx : alive_) out->push_back({pool_[static_cast<std::size_t>(idx)].x, pool_[static_cast<std::size_t>(idx)].y});
}

}  // namespace flctune::sim
