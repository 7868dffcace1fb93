// Obstacle memory: remembering, forgetting, clearing by rays, and the sector
// inputs computed from it, on hand-scripted observations whose geometry is
// worked out here from the sensor model (sensor.hpp), not from the code.
#include "flctune/sim/perception.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "flctune/sim/generators.hpp"
#include "flctune/sim/geometry.hpp"

namespace flctune::sim {
namespace {

constexpr double kPi = 3.141592653589793;
constexpr double kDeg = kPi / 180.0;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const SensorDef kCam{};  // Xtion near mode: 20 rays over 58.5 deg, 0.087 m behind the base centre

double RayAngle(int i) { return -0.5 * kCam.fov_rad + (i + 0.5) * kCam.fov_rad / kCam.num_rays; }
Vec2 SensorOrigin(const Pose2& p) {
  return {p.x_m + kCam.mount_x_m * std::cos(p.yaw_rad), p.y_m + kCam.mount_x_m * std::sin(p.yaw_rad)};
}
// The base pose whose sensor origin is `origin` when heading `yaw`.
Pose2 BaseWithSensorAt(Vec2 origin, double yaw) {
  return {origin.x_m - kCam.mount_x_m * std::cos(yaw), origin.y_m - kCam.mount_x_m * std::sin(yaw), yaw};
}
// The world point ray i reading r from pose p hits.
Vec2 Hit(const Pose2& p, int i, double r) {
  const Vec2 o = SensorOrigin(p);
  return {o.x_m + r * std::cos(p.yaw_rad + RayAngle(i)), o.y_m + r * std::sin(p.yaw_rad + RayAngle(i))};
}
double Dist(Vec2 a, Vec2 b) { return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m); }
double Bearing(const Pose2& p, Vec2 q) {
  const Vec2 o = SensorOrigin(p);
  return std::remainder(std::atan2(q.y_m - o.y_m, q.x_m - o.x_m) - p.yaw_rad, 2.0 * kPi);
}

// The rays of one frame (NaN = no valid reading) and the observation around them.
struct Frame {
  std::vector<double> rays = std::vector<double>(static_cast<std::size_t>(kCam.num_rays), kNaN);
  Frame& Set(int i, double r) {
    rays[static_cast<std::size_t>(i)] = r;
    return *this;
  }
  Observation At(const Pose2& pose, double t) const {
    Observation o;
    o.time_s = t;
    o.odom_pose = pose;
    o.ray_m = rays.data();
    o.num_rays = static_cast<int>(rays.size());
    return o;
  }
};

// Memory with the shipped controllers' kind of sectors: centre +-10 deg,
// sides 10..90 deg, obstacle_distance over +-90 deg.
PerceptionOptions Custom(double memory_s) {
  PerceptionOptions p;
  p.memory_s = memory_s;
  p.custom_sectors = true;
  p.center_half_rad = 10.0 * kDeg;
  p.side_outer_rad = 90.0 * kDeg;
  p.obstacle_half_rad = 90.0 * kDeg;
  return p;
}

TEST(ObstacleMemory, CornerSeenAheadStaysInTheSideSectorAfterTurningAway) {
  ObstacleMemory memory(Custom(3.0), kCam);
  ObstacleMemory camera_only(Custom(0.0), kCam);
  const Pose2 p0{0.0, 0.0, 0.0};
  const Frame ahead = Frame().Set(10, 1.5);  // the wall corner, straight ahead
  const SectorInputs s0 = memory.Update(ahead.At(p0, 0.0));
  EXPECT_EQ(s0.center_m, 1.5);
  EXPECT_TRUE(std::isnan(s0.left_m));
  EXPECT_TRUE(std::isnan(s0.right_m));
  camera_only.Update(ahead.At(p0, 0.0));
  const Vec2 corner = Hit(p0, 10, 1.5);

  // 1 s later the robot has driven on and turned 60 deg left: the camera
  // sees nothing, the corner is 59 deg to its right, out of the 29.25 deg
  // half field of view.
  const Pose2 p1{0.4, 0.1, 60.0 * kDeg};
  const double b = Bearing(p1, corner);
  ASSERT_LT(b, -0.5 * kCam.fov_rad);
  ASSERT_GT(b, -90.0 * kDeg);
  const SectorInputs s1 = memory.Update(Frame().At(p1, 1.0));
  EXPECT_NEAR(s1.right_m, Dist(SensorOrigin(p1), corner), 1e-12);
  EXPECT_NEAR(s1.obstacle_m, Dist(SensorOrigin(p1), corner), 1e-12);
  EXPECT_TRUE(std::isnan(s1.left_m));
  EXPECT_TRUE(std::isnan(s1.center_m));
  // The camera alone has forgotten it.
  EXPECT_TRUE(std::isnan(camera_only.Update(Frame().At(p1, 1.0)).right_m));

  // The same on the left after a right turn, and the point is the one seen.
  const Pose2 p2{0.4, -0.1, -60.0 * kDeg};
  const SectorInputs s2 = memory.Update(Frame().At(p2, 1.5));
  EXPECT_NEAR(s2.left_m, Dist(SensorOrigin(p2), corner), 1e-12);
  EXPECT_TRUE(std::isnan(s2.right_m));
  ASSERT_EQ(memory.size(), 1u);
  EXPECT_NEAR(memory.Points()[0].x_m, corner.x_m, 1e-12);
  EXPECT_NEAR(memory.Points()[0].y_m, corner.y_m, 1e-12);
}

TEST(ObstacleMemory, AGhostIsClearedByARayReadingBeyondIt) {
  const Pose2 p0{1.0, 2.0, 0.5};
  {  // A person at 1.5 m walks away: the same ray now reads the wall at 2.5 m.
    ObstacleMemory m(Custom(3.0), kCam);
    m.Update(Frame().Set(10, 1.5).At(p0, 0.0));
    const SectorInputs s = m.Update(Frame().Set(10, 2.5).At(p0, 0.1));
    EXPECT_EQ(s.center_m, 2.5);
    ASSERT_EQ(m.size(), 1u);
    EXPECT_NEAR(Dist(m.Points()[0], Hit(p0, 10, 2.5)), 0.0, 1e-12);
  }
  {  // A reading only 0.1 m beyond (less than clear_margin_m = 0.15) is noise, not a pass.
    ObstacleMemory m(Custom(3.0), kCam);
    m.Update(Frame().Set(10, 1.5).At(p0, 0.0));
    const SectorInputs s = m.Update(Frame().Set(10, 1.6).At(p0, 0.1));
    EXPECT_NEAR(s.center_m, 1.5, 1e-12);
    EXPECT_EQ(m.size(), 2u);
  }
  {  // From another heading the ray whose bearing is nearest the point decides.
    ObstacleMemory m(Custom(3.0), kCam);
    const Pose2 a = BaseWithSensorAt({0.0, 0.0}, 0.0);
    m.Update(Frame().Set(10, 1.5).At(a, 0.0));
    const Pose2 b = BaseWithSensorAt({0.0, 0.0}, RayAngle(10) - RayAngle(4));  // the point on ray 4's axis
    ASSERT_NEAR(Bearing(b, Hit(a, 10, 1.5)), RayAngle(4), 1e-12);
    // Its neighbours read far, ray 4 reads the point itself: kept.
    m.Update(Frame().Set(3, 2.9).Set(4, 1.5).Set(5, 2.9).At(b, 0.1));
    EXPECT_EQ(m.size(), 3u);  // the point (refreshed) and the two far hits
    // Ray 4 now reads beyond it: cleared.
    ObstacleMemory m2(Custom(3.0), kCam);
    m2.Update(Frame().Set(10, 1.5).At(a, 0.0));
    const SectorInputs s = m2.Update(Frame().Set(4, 2.5).At(b, 0.1));
    EXPECT_EQ(m2.size(), 1u);
    EXPECT_NEAR(s.right_m, 2.5, 1e-12);  // ray 4 (-17.55 deg) is in the right sector
    EXPECT_TRUE(std::isnan(s.center_m));
  }
}

TEST(ObstacleMemory, NaNClearsOnlyBeyondTheBlindSpotDistance) {
  const Pose2 p{0.0, 0.0, 0.0};
  const auto after_nan = [&](double r) {
    ObstacleMemory m(Custom(3.0), kCam);  // clear_nan_beyond_m = 0.8
    m.Update(Frame().Set(10, r).At(p, 0.0));
    const SectorInputs s = m.Update(Frame().At(p, 1.0 / 30.0));
    return std::make_pair(s, m.size());
  };
  // 0.6 m: the obstacle may have entered the 0.4 m blind spot; kept.
  auto [near, near_n] = after_nan(0.6);
  EXPECT_EQ(near_n, 1u);
  EXPECT_NEAR(near.center_m, 0.6, 1e-12);
  // 1.5 m: a NaN there means nothing up to the 3 m maximum range; cleared.
  auto [mid, mid_n] = after_nan(1.5);
  EXPECT_EQ(mid_n, 0u);
  EXPECT_TRUE(std::isnan(mid.center_m));
  // 2.9 m: NaN could be the far limit (2.9 + clear_margin > 3.0); kept.
  auto [far, far_n] = after_nan(2.9);
  EXPECT_EQ(far_n, 1u);
  EXPECT_NEAR(far.center_m, 2.9, 1e-12);
}

TEST(ObstacleMemory, PointsOlderThanMemorySAreGone) {
  ObstacleMemory m(Custom(1.0), kCam);
  const Pose2 p0{0.0, 0.0, 0.0};
  m.Update(Frame().Set(10, 1.5).At(p0, 0.0));
  const Vec2 q = Hit(p0, 10, 1.5);
  const Pose2 turned{0.0, 0.0, 90.0 * kDeg};  // the point 85 deg to the right, out of view
  const SectorInputs young = m.Update(Frame().At(turned, 1.0 - 1.0 / 30.0));
  EXPECT_NEAR(young.right_m, Dist(SensorOrigin(turned), q), 1e-12);
  const SectorInputs old = m.Update(Frame().At(turned, 1.0 + 1.0 / 30.0));
  EXPECT_TRUE(std::isnan(old.right_m));
  EXPECT_EQ(m.size(), 0u);
  // Reset forgets too.
  m.Update(Frame().Set(10, 1.5).At(p0, 2.0));
  ASSERT_EQ(m.size(), 1u);
  m.Reset();
  EXPECT_EQ(m.size(), 0u);
  EXPECT_TRUE(std::isnan(m.Update(Frame().At(turned, 2.1)).right_m));
}

TEST(ObstacleMemory, PointsBeyondMemoryRangeAreForgotten) {
  PerceptionOptions o = Custom(10.0);
  o.memory_range_m = 2.0;
  ObstacleMemory m(o, kCam);
  const Pose2 p0{0.0, 0.0, 0.0};
  m.Update(Frame().Set(10, 1.5).At(p0, 0.0));
  const Vec2 q = Hit(p0, 10, 1.5);
  const Pose2 near{0.0, 1.0, 90.0 * kDeg}, far{0.0, 2.0, 90.0 * kDeg};
  ASSERT_LT(Dist(SensorOrigin(near), q), 2.0);
  ASSERT_GT(Dist(SensorOrigin(far), q), 2.0);
  m.Update(Frame().At(near, 1.0));
  EXPECT_EQ(m.size(), 1u);  // behind the right sector's edge, but remembered
  m.Update(Frame().At(far, 2.0));
  EXPECT_EQ(m.size(), 0u);
  m.Update(Frame().At(near, 3.0));  // coming back does not bring it back
  EXPECT_EQ(m.size(), 0u);
}

TEST(ObstacleMemory, OneCellIsOnePointAndARepeatedHitRefreshesIt) {
  ObstacleMemory m(Custom(1.0), kCam);
  const Pose2 p0{0.3, -0.2, 0.1};
  m.Update(Frame().Set(10, 1.5).At(p0, 0.0));
  m.Update(Frame().Set(10, 1.5).At(p0, 0.9));
  ASSERT_EQ(m.size(), 1u);
  // Refreshed at 0.9 s: still there at 1.5 s (1 s memory), gone at 2 s.
  const Pose2 turned{0.3, -0.2, 0.1 + 90.0 * kDeg};
  EXPECT_FALSE(std::isnan(m.Update(Frame().At(turned, 1.5)).right_m));
  EXPECT_TRUE(std::isnan(m.Update(Frame().At(turned, 2.0)).right_m));
  // Neighbouring rays at 1.5 m are 7.7 cm apart, more than a 5 cm cell: three points.
  ObstacleMemory n(Custom(1.0), kCam);
  n.Update(Frame().Set(9, 1.5).Set(10, 1.5).Set(11, 1.5).At(p0, 0.0));
  EXPECT_EQ(n.size(), 3u);
  n.Update(Frame().Set(9, 1.5).Set(10, 1.5).Set(11, 1.5).At(p0, 0.1));
  EXPECT_EQ(n.size(), 3u);
  // A 0.5 m cell holds all three.
  PerceptionOptions coarse = Custom(1.0);
  coarse.memory_cell_m = 0.5;
  ObstacleMemory c(coarse, kCam);
  c.Update(Frame().Set(10, 1.5).Set(11, 1.5).At(BaseWithSensorAt({0.0, 0.0}, 0.0), 0.0));
  EXPECT_EQ(c.size(), 1u);
}

TEST(ObstacleMemory, CustomSectorBoundaries) {
  // A point 2 m from the sensor origin, then seen at bearing b by turning on
  // the spot around the sensor origin. NaN rays clear nothing here
  // (clear_nan_beyond_m = 10), so only the sector test decides.
  struct Case {
    double bearing_deg;
    int sector;  // 0 left, 1 centre, 2 right, -1 none
  };
  const Case cases[] = {{9, 1}, {-9, 1}, {11, 0}, {-11, 2}, {89, 0}, {-89, 2}, {91, -1}, {-91, -1}, {0, 1}};
  for (const Case& c : cases) {
    PerceptionOptions o = Custom(3.0);
    o.clear_nan_beyond_m = 10.0;
    ObstacleMemory m(o, kCam);
    const Pose2 a = BaseWithSensorAt({0.0, 0.0}, 0.0);
    m.Update(Frame().Set(10, 2.0).At(a, 0.0));
    const Pose2 b = BaseWithSensorAt({0.0, 0.0}, RayAngle(10) - c.bearing_deg * kDeg);
    ASSERT_NEAR(Bearing(b, Hit(a, 10, 2.0)), c.bearing_deg * kDeg, 1e-12);
    const SectorInputs s = m.Update(Frame().At(b, 0.1));
    const double got[3] = {s.left_m, s.center_m, s.right_m};
    for (int k = 0; k < 3; ++k) {
      if (k == c.sector) {
        EXPECT_NEAR(got[k], 2.0, 1e-12) << "bearing " << c.bearing_deg << " sector " << k;
      } else {
        EXPECT_TRUE(std::isnan(got[k])) << "bearing " << c.bearing_deg << " sector " << k << " = " << got[k];
      }
    }
    if (c.sector >= 0) {
      EXPECT_NEAR(s.obstacle_m, 2.0, 1e-12) << c.bearing_deg;
    } else {
      EXPECT_TRUE(std::isnan(s.obstacle_m)) << c.bearing_deg;
    }
  }
}

TEST(ObstacleMemory, ObstacleBandCountsOnlyWhatLiesAheadOfTheRobot) {
  // Ray 19 (27.79 deg) reads a wall beside the robot, ray 10 (1.46 deg) one ahead.
  const double a19 = RayAngle(19);
  const double beside = 0.6 / std::sin(a19);  // 0.6 m off the axis
  const Pose2 p{0.0, 0.0, 0.0};
  const Frame f = Frame().Set(19, beside).Set(10, 2.5);
  PerceptionOptions band = Custom(0.0);
  band.obstacle_band_m = 0.5;
  const SectorInputs with = ObstacleMemory(band, kCam).Update(f.At(p, 0.0));
  EXPECT_EQ(with.obstacle_m, 2.5);   // the wall beside is outside the 0.5 m band
  EXPECT_EQ(with.left_m, beside);    // but still in the left sector
  EXPECT_EQ(with.center_m, 2.5);
  const SectorInputs without = ObstacleMemory(Custom(0.0), kCam).Update(f.At(p, 0.0));
  EXPECT_EQ(without.obstacle_m, beside);
  // 0.49 m off the axis is inside the band.
  const double inside = 0.49 / std::sin(a19);
  const SectorInputs in = ObstacleMemory(band, kCam).Update(Frame().Set(19, inside).Set(10, 2.5).At(p, 0.0));
  EXPECT_EQ(in.obstacle_m, inside);
  // Points behind the sensor never count in the band, even with a 180 deg window.
  PerceptionOptions wide = band;
  wide.memory_s = 3.0;
  wide.obstacle_half_rad = kPi;
  wide.side_outer_rad = kPi;
  wide.clear_nan_beyond_m = 10.0;
  ObstacleMemory m(wide, kCam);
  const Pose2 a = BaseWithSensorAt({0.0, 0.0}, 0.0);
  m.Update(Frame().Set(10, 1.0).At(a, 0.0));
  const Pose2 back = BaseWithSensorAt({0.0, 0.0}, RayAngle(10) + kPi);  // the point right behind
  const SectorInputs s = m.Update(Frame().At(back, 0.1));
  EXPECT_TRUE(std::isnan(s.obstacle_m));
  EXPECT_FALSE(std::isnan(s.left_m) && std::isnan(s.right_m));  // the sides reach pi and see it
}

TEST(ObstacleMemory, WithoutMemoryAndWithTheSensorSectorsItPassesTheReadingThrough) {
  PerceptionOptions o;
  ASSERT_TRUE(o.identity());
  ObstacleMemory m(o, kCam);
  Observation obs = Frame().Set(10, 0.5).At(Pose2{}, 0.0);
  obs.sector_left_m = 2.75;
  obs.sector_center_m = kNaN;
  obs.sector_right_m = 1.0 / 3.0;
  obs.obstacle_distance_m = 0.9;
  const SectorInputs s = m.Update(obs);
  EXPECT_EQ(s.left_m, 2.75);
  EXPECT_TRUE(std::isnan(s.center_m));
  EXPECT_EQ(s.right_m, 1.0 / 3.0);
  EXPECT_EQ(s.obstacle_m, 0.9);
  EXPECT_EQ(m.size(), 0u);
}

TEST(ObstacleMemory, FirstFrameWithTheSensorSectorsEqualsTheSensorReading) {
  // With memory on but nothing remembered yet, the sensor's own split must
  // give exactly the camera's sectors (sensor.hpp), on real readings.
  PerceptionOptions o;
  o.memory_s = 2.0;
  RoomOptions ro;
  ro.obstacle_count = 30;
  const Scenario room = GenerateRoom(ro, 77, 0);
  const RayScene scene(room);
  RangeSensor cam(kCam);
  int compared = 0;
  for (int k = 0; k < 40; ++k) {
    const double t = k / 40.0;
    const Pose2 p{room.start.x_m + 6.0 * t * std::cos(room.start.yaw_rad), room.start.y_m + 6.0 * t * std::sin(room.start.yaw_rad),
                  room.start.yaw_rad + 6.0 * t};
    if (scene.Distance(static_cast<float>(p.x_m), static_cast<float>(p.y_m)) < 0.2f) continue;
    const SensorReading r = cam.Read(scene, p, nullptr);
    Observation obs;
    obs.odom_pose = p;
    obs.ray_m = cam.rays_m().data();
    obs.num_rays = kCam.num_rays;
    ObstacleMemory m(o, kCam);
    const SectorInputs s = m.Update(obs);
    const auto same = [](double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; };
    EXPECT_TRUE(same(s.left_m, r.sector_left_m)) << k << ": " << s.left_m << " vs " << r.sector_left_m;
    EXPECT_TRUE(same(s.center_m, r.sector_center_m)) << k << ": " << s.center_m << " vs " << r.sector_center_m;
    EXPECT_TRUE(same(s.right_m, r.sector_right_m)) << k << ": " << s.right_m << " vs " << r.sector_right_m;
    EXPECT_TRUE(same(s.obstacle_m, r.obstacle_distance_m)) << k;
    ++compared;
  }
  EXPECT_GT(compared, 20);
}

TEST(ObstacleMemory, ValidateNamesTheFieldAndTheConstructorThrows) {
  PerceptionOptions o;
  o.memory_s = -1.0;
  ASSERT_TRUE(Validate(o).has_value());
  EXPECT_EQ(*Validate(o), "PerceptionOptions::memory_s = -1; must be in [0, 60]");
  EXPECT_THROW(ObstacleMemory(o, kCam), std::invalid_argument);
  o = Custom(1.0);
  o.center_half_rad = o.side_outer_rad;  // the centre must be narrower than the sides
  ASSERT_TRUE(Validate(o).has_value());
  EXPECT_NE(Validate(o)->find("center_half_rad"), std::string::npos);
}

}  // namespace
}  // namespace flctune::sim
