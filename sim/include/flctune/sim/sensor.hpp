// Range sensors: the TurtleBot2's depth camera (Asus Xtion Pro Live, as a
// laser scan from the depth image) and an optional 360-degree LiDAR.
//
// Model (one reading)
//   origin  = base pose + mount_x_m along the heading (the camera sits 0.087 m
//             BEHIND the base centre, so mount_x_m = -0.087)
//   ray i   = angle  -fov/2 + (i + 1/2) fov/num_rays  from the heading,
//             i = 0 is the rightmost ray (ROS LaserScan order: angle_min first)
//   r_i     = first hit along the ray (geometry.hpp), from the sensor origin
//   noise   : the camera measures axial depth z = r cos(angle); it gets
//             z' = z + N(0, sigma), sigma = noise_constant_m + noise_quadratic_per_m z^2
//             (Khoshelham & Elberink 2012: 1.425e-3 z^2 for the Kinect class),
//             r' = z' / cos(angle)  (no axial/angle coupling for a LiDAR: z = r)
//   range   : r' outside [min_range_m, max_range_m] -> NaN. Both the blind
//             spot (too close, the paper's limitation) and "nothing in
//             range" are NaN, as depthimage_to_laserscan publishes them; the
//             controller's NaN policy decides what they mean.
//   sub-sectors: the kSubsectors = 20 bins of `subsector_span_rad` centred on
//             the heading (index 0 rightmost); each holds the minimum valid
//             reading of the rays inside it (NaN when none). For the camera
//             every ray is its own sub-sector (20 rays of 2.925 deg).
//   sectors : right = sub-sectors 0..6, centre = 7..12, left = 13..19 (the
//             three 20-degree sectors of the OAFLC, split by ray-centre
//             angle at +-fov/6); each = min of its valid sub-sectors, NaN if none.
//   obstacle_distance = min over ALL valid rays (for the LiDAR: all around).
//
// Noise draws: one flctune::Stream per reading, keyed by the caller (the
// episode passes {seed, Purpose::kSensorNoise, episode key, step}), so the
// noise of a step depends on nothing but its key: identical for any thread
// count and any episode order. Every ray consumes exactly one normal draw,
// valid or not, so the draw count is fixed.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "flctune/base/random.hpp"
#include "flctune/sim/geometry.hpp"
#include "flctune/sim/scenario.hpp"

namespace flctune::sim {

constexpr int kSubsectors = 20;

struct SensorDef {
  enum class Kind { kDepthCamera, kLidar };
  Kind kind = Kind::kDepthCamera;   // kLidar: no depth-to-range conversion of the noise
  double fov_rad = 1.0210176124166828;  // 58.5 deg; (0, 2 pi]
  int num_rays = 20;                // >= 1, <= 4096; the camera: one ray per sub-sector
  double mount_x_m = -0.087;        // optical centre along the base heading; |.| <= 1
  double rate_hz = 30.0;            // readings (= control steps) per second; > 0
  double min_range_m = 0.4;         // near mode 0.4 (far mode 0.8); >= 0
  double max_range_m = 3.0;         // near mode 3.0 (far mode 4.0); > min_range_m
  double noise_constant_m = 0.0;    // sigma = constant + quadratic z^2; >= 0
  double noise_quadratic_per_m = 1.425e-3;  // >= 0
  // Angular window of the 20 sub-sectors, centred on the heading; (0, fov_rad].
  double subsector_span_rad = 1.0210176124166828;
};

// "SensorDef::num_rays = 0; must be in [1, 4096]" for the first bad field, or nullopt.
std::optional<std::string> Validate(const SensorDef& def);

SensorDef DepthCameraNearMode();   // the defaults above
SensorDef DepthCameraFarMode();    // 0.8 - 4.0 m
SensorDef Lidar360();              // TurtleBot3 LDS-01: 360 rays, 0.12 - 3.5 m, sigma 0.01 m, at the centre

// One reading, as the controller sees it. Every distance is in metres from
// the sensor origin, or NaN (invalid or nothing in range).
struct SensorReading {
  std::array<double, kSubsectors> subsector_m{};  // index 0 = rightmost
  double sector_left_m = 0.0;
  double sector_center_m = 0.0;
  double sector_right_m = 0.0;
  double obstacle_distance_m = 0.0;
};

// A sensor with its scratch memory sized once (no allocation per reading).
class RangeSensor {
 public:
  // Throws std::invalid_argument with the Validate() message.
  explicit RangeSensor(const SensorDef& def);

  // Reads the scene from the base pose. `noise` is nullptr for a noiseless
  // reading; otherwise num_rays normal draws are taken from it.
  SensorReading Read(const RayScene& scene, const Pose2& base, Stream* noise);

  // Takes num_rays ranges measured elsewhere (a ROS LaserScan resampled onto
  // this sensor's rays: ros/include/flctune/ros/scan_mapping.hpp) as the
  // current rays and summarises them with the code Read() uses. Throws
  // std::invalid_argument when rays_m.size() != num_rays.
  SensorReading Adopt(const std::vector<double>& rays_m);

  // The per-ray ranges of the last Read() or Adopt() (NaN when invalid), rightmost first.
  const std::vector<double>& rays_m() const { return rays_m_; }
  // Ray angle relative to the heading [rad].
  double ray_angle_rad(int i) const { return angles_[static_cast<std::size_t>(i)]; }
  Vec2 origin(const Pose2& base) const;
  const SensorDef& def() const { return def_; }

 private:
  SensorDef def_;
  std::vector<double> angles_, cos_, sin_;
  std::vector<int> subsector_of_;  // -1 when the ray is outside the sub-sector window
  std::vector<double> rays_m_;

  SensorReading Summarize() const;  // sub-sectors, sectors, obstacle distance of rays_m_
};

// Sector of sub-sector i: 0 right, 1 centre, 2 left.
int SectorOfSubsector(int i);

}  // namespace flctune::sim
