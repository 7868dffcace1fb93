// ros/src/scan_mapping.cpp: LaserScan -> the sensor's rays by real angles,
// and the refusal of malformed scans.
#include "flctune/ros/scan_mapping.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace flctune::ros {
namespace {

// A scan at the simulated camera's ray centres (what flctune_ros_sim publishes).
ScanView CameraScan(const sim::SensorDef& d, const std::vector<float>& ranges) {
  const double w = d.fov_rad / d.num_rays;
  ScanView s;
  s.angle_min_rad = -0.5 * d.fov_rad + 0.5 * w;
  s.angle_increment_rad = w;
  s.angle_max_rad = s.angle_min_rad + (static_cast<int>(ranges.size()) - 1) * w;
  s.range_min_m = d.min_range_m;
  s.range_max_m = d.max_range_m;
  s.ranges_m = ranges.data();
  s.num_ranges = static_cast<int>(ranges.size());
  return s;
}

TEST(ScanMapping, RaysAtTheSensorAnglesComeBackUnchanged) {
  const sim::SensorDef d;
  std::vector<float> ranges(20);
  for (int i = 0; i < 20; ++i) ranges[static_cast<std::size_t>(i)] = 0.5f + 0.1f * static_cast<float>(i);
  const ScanView s = CameraScan(d, ranges);
  ASSERT_FALSE(ValidateScan(s));
  std::vector<double> rays;
  ResampleScan(s, d, &rays);
  ASSERT_EQ(rays.size(), 20u);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(rays[static_cast<std::size_t>(i)], static_cast<double>(ranges[static_cast<std::size_t>(i)]));
  // The summary is the simulated sensor's: right sector = rays 0..6.
  sim::RangeSensor sensor(d);
  const sim::SensorReading r = sensor.Adopt(rays);
  EXPECT_EQ(r.sector_right_m, static_cast<double>(ranges[0]));
  EXPECT_EQ(r.sector_center_m, static_cast<double>(ranges[7]));
  EXPECT_EQ(r.sector_left_m, static_cast<double>(ranges[13]));
  EXPECT_EQ(r.obstacle_distance_m, static_cast<double>(ranges[0]));
}

TEST(ScanMapping, AnglesDecideTheSectorNotTheIndex) {
  // The same readings with the angles running left to right: the close
  // reading at index 0 is now the leftmost ray.
  const sim::SensorDef d;
  std::vector<float> ranges(20, 2.5f);
  ranges[0] = 0.6f;
  ScanView s = CameraScan(d, ranges);
  std::swap(s.angle_min_rad, s.angle_max_rad);
  s.angle_increment_rad = -s.angle_increment_rad;
  ASSERT_FALSE(ValidateScan(s));
  std::vector<double> rays;
  ResampleScan(s, d, &rays);
  EXPECT_EQ(rays[19], 0.6f);
  EXPECT_EQ(rays[0], 2.5f);
  sim::RangeSensor sensor(d);
  const sim::SensorReading r = sensor.Adopt(rays);
  EXPECT_EQ(r.sector_left_m, 0.6f);
  EXPECT_EQ(r.sector_right_m, 2.5f);
}

TEST(ScanMapping, AWiderFinerScanIsBinnedByAngleWithTheMinimum) {
  // 640 rays over 1.2 rad (wider than the 58.5 deg camera model): rays
  // outside the model's field of view are dropped, the others go to the
  // sensor ray whose angular bin holds them, the nearest reading winning.
  const sim::SensorDef d;
  const int n = 640;
  const double fov = 1.2, inc = fov / (n - 1);
  std::vector<float> ranges(static_cast<std::size_t>(n), 3.5f);  // beyond max_range_m = 3: NaN
  std::vector<int> expected_bin(static_cast<std::size_t>(n));
  const double w = d.fov_rad / d.num_rays;
  for (int j = 0; j < n; ++j) {
    const double a = -0.5 * fov + j * inc;
    expected_bin[static_cast<std::size_t>(j)] = static_cast<int>(std::floor((a + 0.5 * d.fov_rad) / w));
  }
  ranges[0] = 0.5f;    // -0.6 rad: outside the model's +-0.51 rad
  ranges[330] = 1.0f;  // just left of the centre
  ranges[331] = 0.9f;  // same bin, nearer
  ranges[500] = 2.0f;
  ScanView s;
  s.angle_min_rad = -0.5 * fov;
  s.angle_max_rad = 0.5 * fov;
  s.angle_increment_rad = inc;
  s.range_min_m = 0.1;
  s.range_max_m = 10.0;
  s.ranges_m = ranges.data();
  s.num_ranges = n;
  ASSERT_FALSE(ValidateScan(s));
  std::vector<double> rays;
  ResampleScan(s, d, &rays);
  ASSERT_EQ(expected_bin[330], expected_bin[331]);
  for (int i = 0; i < 20; ++i) {
    const double r = rays[static_cast<std::size_t>(i)];
    if (i == expected_bin[330]) {
      EXPECT_EQ(r, 0.9f);
    } else if (i == expected_bin[500]) {
      EXPECT_EQ(r, 2.0f);
    } else {
      EXPECT_TRUE(std::isnan(r)) << "ray " << i << " = " << r;
    }
  }
  EXPECT_LT(expected_bin[0], 0);  // the 0.5 m reading was outside, and dropped
}

TEST(ScanMapping, InvalidReadingsAreNaN) {
  const sim::SensorDef d;  // 0.4 .. 3.0 m
  std::vector<float> ranges(20, 1.0f);
  ranges[1] = std::nanf("");
  ranges[2] = INFINITY;
  ranges[3] = 0.3f;   // inside the scan's range_min 0.2, below the sensor's 0.4
  ranges[4] = 3.2f;   // above the sensor's max
  ScanView s = CameraScan(d, ranges);
  s.range_min_m = 0.2;
  s.range_max_m = 5.0;
  std::vector<double> rays;
  ResampleScan(s, d, &rays);
  for (int i = 1; i <= 4; ++i) EXPECT_TRUE(std::isnan(rays[static_cast<std::size_t>(i)])) << i;
  EXPECT_EQ(rays[0], 1.0);
}

TEST(ScanMapping, MalformedScansAreRefusedWithAReason) {
  const sim::SensorDef d;
  std::vector<float> ranges(20, 1.0f);
  const ScanView good = CameraScan(d, ranges);
  ASSERT_FALSE(ValidateScan(good));
  ScanView s = good;
  s.num_ranges = 0;
  EXPECT_EQ(*ValidateScan(s), "scan: no ranges");
  s = good;
  s.num_ranges = 12;  // the angles say 20
  EXPECT_NE(ValidateScan(s)->find("12 ranges"), std::string::npos);
  s = good;
  s.angle_min_rad = std::nan("");
  EXPECT_NE(ValidateScan(s)->find("must be finite"), std::string::npos);
  s = good;
  s.angle_increment_rad = 0.0;
  EXPECT_TRUE(ValidateScan(s));
  s = good;
  s.num_intensities = 3;
  EXPECT_NE(ValidateScan(s)->find("3 intensities"), std::string::npos);
  s = good;
  s.range_max_m = s.range_min_m;
  EXPECT_TRUE(ValidateScan(s));
}

}  // namespace
}  // namespace flctune::ros
