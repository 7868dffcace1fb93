#include "flctune/ros/scan_mapping.hpp"

#include <cmath>
#include <limits>
#include <sstream>

namespace flctune::ros {
namespace {

constexpr double kPi = 3.141592653589793;

double WrapPi(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

}  // namespace

std::optional<std::string> ValidateScan(const ScanView& s) {
  std::ostringstream os;
  if (s.num_ranges <= 0 || s.ranges_m == nullptr) return std::string("scan: no ranges");
  if (!std::isfinite(s.angle_min_rad) || !std::isfinite(s.angle_max_rad) || !std::isfinite(s.angle_increment_rad)) {
    os << "scan: angle_min " << s.angle_min_rad << ", angle_max " << s.angle_max_rad << ", angle_increment "
       << s.angle_increment_rad << "; all must be finite";
    return os.str();
  }
  if (s.angle_increment_rad == 0.0) return std::string("scan: angle_increment = 0");
  const double expected = (s.angle_max_rad - s.angle_min_rad) / s.angle_increment_rad + 1.0;
  if (!(std::fabs(expected - s.num_ranges) <= 1.0 + 1e-6)) {
    os << "scan: " << s.num_ranges << " ranges, but angle_min..angle_max in steps of angle_increment make "
       << expected;
    return os.str();
  }
  if (s.num_intensities != 0 && s.num_intensities != s.num_ranges) {
    os << "scan: " << s.num_intensities << " intensities for " << s.num_ranges << " ranges";
    return os.str();
  }
  if (!std::isfinite(s.range_min_m) || !std::isfinite(s.range_max_m) || !(s.range_max_m > s.range_min_m)) {
    os << "scan: range_min " << s.range_min_m << ", range_max " << s.range_max_m << "; need finite, max > min";
    return os.str();
  }
  return std::nullopt;
}

void ResampleScan(const ScanView& scan, const sim::SensorDef& sensor, std::vector<double>* rays_m) {
  const int n = sensor.num_rays;
  rays_m->assign(static_cast<std::size_t>(n), std::numeric_limits<double>::quiet_NaN());
  const double width = sensor.fov_rad / static_cast<double>(n);
  const double lo = std::fmax(scan.range_min_m, sensor.min_range_m);
  const double hi = std::fmin(scan.range_max_m, sensor.max_range_m);
  for (int j = 0; j < scan.num_ranges; ++j) {
    const double r = static_cast<double>(scan.ranges_m[j]);
    if (!(r >= lo && r <= hi)) continue;  // NaN, inf, out of either range
    const double angle = WrapPi(scan.angle_min_rad + static_cast<double>(j) * scan.angle_increment_rad);
    double bin = std::floor((angle + 0.5 * sensor.fov_rad) / width);
    if (bin >= static_cast<double>(n) && sensor.fov_rad >= 2.0 * kPi - 1e-9) bin = 0.0;  // +pi is -pi all around
    if (!(bin >= 0.0 && bin < static_cast<double>(n))) continue;  // outside the field of view
    double& ray = (*rays_m)[static_cast<std::size_t>(bin)];
    if (std::isnan(ray) || r < ray) ray = r;
  }
}

}  // namespace flctune::ros
