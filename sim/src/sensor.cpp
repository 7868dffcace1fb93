#include "flctune/sim/sensor.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace flctune::sim {
namespace {

constexpr double kPi = 3.141592653589793;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Bad(const char* field, double value, const char* rule) {
  std::ostringstream os;
  os << "SensorDef::" << field << " = " << value << "; " << rule;
  return os.str();
}

// NaN-ignoring minimum: a NaN reading never hides a valid one.
double MinValid(double a, double b) {
  if (std::isnan(a)) return b;
  if (std::isnan(b)) return a;
  return a < b ? a : b;
}

}  // namespace

std::optional<std::string> Validate(const SensorDef& d) {
  if (!(d.fov_rad > 0.0 && d.fov_rad <= 2.0 * kPi + 1e-12)) return Bad("fov_rad", d.fov_rad, "must be in (0, 2 pi]");
  if (d.num_rays < 1 || d.num_rays > 4096) return Bad("num_rays", d.num_rays, "must be in [1, 4096]");
  if (!(std::fabs(d.mount_x_m) <= 1.0)) return Bad("mount_x_m", d.mount_x_m, "must be in [-1, 1]");
  if (!(d.rate_hz > 0.0 && d.rate_hz <= 1000.0)) return Bad("rate_hz", d.rate_hz, "must be in (0, 1000]");
  if (!(d.min_range_m >= 0.0)) return Bad("min_range_m", d.min_range_m, "must be >= 0");
  if (!(d.max_range_m > d.min_range_m && d.max_range_m <= 100.0)) {
    return Bad("max_range_m", d.max_range_m, "must be > min_range_m and <= 100");
  }
  if (!(d.noise_constant_m >= 0.0)) return Bad("noise_constant_m", d.noise_constant_m, "must be >= 0");
  if (!(d.noise_quadratic_per_m >= 0.0)) return Bad("noise_quadratic_per_m", d.noise_quadratic_per_m, "must be >= 0");
  if (!(d.subsector_span_rad > 0.0 && d.subsector_span_rad <= d.fov_rad + 1e-12)) {
    return Bad("subsector_span_rad", d.subsector_span_rad, "must be in (0, fov_rad]");
  }
  return std::nullopt;
}

SensorDef DepthCameraNearMode() { return SensorDef{}; }

SensorDef DepthCameraFarMode() {
  SensorDef d;
  d.min_range_m = 0.8;
  d.max_range_m = 4.0;
  return d;
}

SensorDef Lidar360() {
  SensorDef d;
  d.kind = SensorDef::Kind::kLidar;
  d.fov_rad = 2.0 * kPi;
  d.num_rays = 360;
  d.mount_x_m = 0.0;
  d.rate_hz = 30.0;  // the LDS-01 spins at 5 Hz; we sample at the control rate
  d.min_range_m = 0.12;
  d.max_range_m = 3.5;
  d.noise_constant_m = 0.01;
  d.noise_quadratic_per_m = 0.0;
  d.subsector_span_rad = 1.0210176124166828;  // the camera's window, for a like-for-like OAFLC input
  return d;
}

int SectorOfSubsector(int i) { return i <= 6 ? 0 : (i <= 12 ? 1 : 2); }

RangeSensor::RangeSensor(const SensorDef& def) : def_(def) {
  if (auto err = Validate(def)) throw std::invalid_argument(*err);
  const std::size_t n = static_cast<std::size_t>(def.num_rays);
  angles_.resize(n);
  cos_.resize(n);
  sin_.resize(n);
  subsector_of_.resize(n);
  rays_m_.assign(n, kNaN);
  const double half_span = 0.5 * def.subsector_span_rad;
  for (std::size_t i = 0; i < n; ++i) {
    const double a = -0.5 * def.fov_rad + (static_cast<double>(i) + 0.5) * def.fov_rad / static_cast<double>(n);
    angles_[i] = a;
    cos_[i] = std::cos(a);
    sin_[i] = std::sin(a);
    if (a < -half_span || a > half_span) {
      subsector_of_[i] = -1;
    } else {
      const int k = static_cast<int>(std::floor((a + half_span) / def.subsector_span_rad * kSubsectors));
      subsector_of_[i] = k < 0 ? 0 : (k >= kSubsectors ? kSubsectors - 1 : k);
    }
  }
}

Vec2 RangeSensor::origin(const Pose2& base) const {
  return {base.x_m + def_.mount_x_m * std::cos(base.yaw_rad), base.y_m + def_.mount_x_m * std::sin(base.yaw_rad)};
}

SensorReading RangeSensor::Read(const RayScene& scene, const Pose2& base, Stream* noise) {
  const double ch = std::cos(base.yaw_rad), sh = std::sin(base.yaw_rad);
  const float ox = static_cast<float>(base.x_m + def_.mount_x_m * ch);
  const float oy = static_cast<float>(base.y_m + def_.mount_x_m * sh);
  // Rays stop at max range plus a noise margin: a hit slightly beyond the
  // range can be measured inside it.
  const float max_t = static_cast<float>(def_.max_range_m * 1.25 + 0.1);
  const bool camera = def_.kind == SensorDef::Kind::kDepthCamera;

  const std::size_t n = rays_m_.size();
  double spare = 0.0;  // Box-Muller gives normals in pairs
  for (std::size_t i = 0; i < n; ++i) {
    // Direction of ray i in the world: rotate (cos a, sin a) by the heading.
    const double dx = ch * cos_[i] - sh * sin_[i];
    const double dy = sh * cos_[i] + ch * sin_[i];
    const float hit = scene.CastRay(ox, oy, static_cast<float>(dx), static_cast<float>(dy), max_t);
    double g = 0.0;
    if (noise != nullptr) {
      if ((i & 1u) == 0) {
        // Two normals from two 32-bit uniforms (u1 in (0, 1], u2 in [0, 1)).
        const double u1 = (static_cast<double>(noise->NextU32()) + 1.0) * 0x1.0p-32;
        const double u2 = static_cast<double>(noise->NextU32()) * 0x1.0p-32;
        const double rad = std::sqrt(-2.0 * std::log(u1));
        g = rad * std::cos(2.0 * kPi * u2);
        spare = rad * std::sin(2.0 * kPi * u2);
      } else {
        g = spare;
      }
    }
    double r = kNaN;
    if (hit < std::numeric_limits<float>::infinity()) {
      r = static_cast<double>(hit);
      if (noise != nullptr) {
        const double c = camera ? cos_[i] : 1.0;
        const double z = r * c;  // axial depth
        const double sigma = def_.noise_constant_m + def_.noise_quadratic_per_m * z * z;
        r = (z + sigma * g) / c;
      }
      if (!(r >= def_.min_range_m && r <= def_.max_range_m)) r = kNaN;
    }
    rays_m_[i] = r;
  }
  return Summarize();
}

SensorReading RangeSensor::Adopt(const std::vector<double>& rays_m) {
  if (rays_m.size() != rays_m_.size()) {
    throw std::invalid_argument("RangeSensor::Adopt: " + std::to_string(rays_m.size()) + " rays for a sensor of " +
                                std::to_string(rays_m_.size()));
  }
  rays_m_ = rays_m;
  return Summarize();
}

SensorReading RangeSensor::Summarize() const {
  SensorReading out;
  out.subsector_m.fill(kNaN);
  double obstacle = kNaN;
  for (std::size_t i = 0; i < rays_m_.size(); ++i) {
    const double r = rays_m_[i];
    obstacle = MinValid(obstacle, r);
    const int k = subsector_of_[i];
    if (k >= 0) out.subsector_m[static_cast<std::size_t>(k)] = MinValid(out.subsector_m[static_cast<std::size_t>(k)], r);
  }
  double sector[3] = {kNaN, kNaN, kNaN};
  for (int k = 0; k < kSubsectors; ++k) {
    const int s = SectorOfSubsector(k);
    sector[s] = MinValid(sector[s], out.subsector_m[static_cast<std::size_t>(k)]);
  }
  out.sector_right_m = sector[0];
  out.sector_center_m = sector[1];
  out.sector_left_m = sector[2];
  out.obstacle_distance_m = obstacle;
  return out;
}

}  // namespace flctune::sim
