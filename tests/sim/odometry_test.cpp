// Wheel odometry: the true pose by default, a keyed drift model otherwise.
#include "flctune/sim/odometry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "flctune/sim/episode.hpp"

namespace flctune::sim {
namespace {

constexpr double kPi = 3.141592653589793;
constexpr double kDt = 1.0 / 60.0;

// A drive of `steps` physics steps at a constant twist from `p`, integrated
// in closed form (the unicycle's exact arc), not step by step.
Pose2 ExactArc(const Pose2& p, const Twist& t, double duration_s) {
  Pose2 q = p;
  const double th = t.w_radps * duration_s;
  if (t.w_radps == 0.0) {
    q.x_m += t.v_mps * duration_s * std::cos(p.yaw_rad);
    q.y_m += t.v_mps * duration_s * std::sin(p.yaw_rad);
  } else {
    const double rho = t.v_mps / t.w_radps;
    q.x_m += rho * (std::sin(p.yaw_rad + th) - std::sin(p.yaw_rad));
    q.y_m -= rho * (std::cos(p.yaw_rad + th) - std::cos(p.yaw_rad));
  }
  q.yaw_rad = p.yaw_rad + th;
  return q;
}

double AngleDiff(double a, double b) { return std::remainder(a - b, 2.0 * kPi); }

// One leg of a test drive: a twist held for `steps` physics steps.
struct Leg {
  Twist twist;
  int steps;
};
// 2 s straight, a 90 deg left turn on a 0.5 m radius, 1 s straight, a spin
// on the spot to the right, 3 s straight: 540 steps.
const std::vector<Leg>& Drive() {
  static const std::vector<Leg> legs = {{{0.5, 0.0}, 120},
                                        {{0.5, 1.0}, static_cast<int>(std::lround(0.5 * kPi / kDt))},
                                        {{0.4, 0.0}, 60},
                                        {{0.0, -2.0}, 45},
                                        {{0.3, 0.0}, 180}};
  return legs;
}

// Runs the drive through `odo`, feeding it the exact true pose after every
// step; returns the estimate after each leg.
std::vector<Pose2> RunDrive(WheelOdometry& odo, const Pose2& start, std::vector<Pose2>* truth) {
  std::vector<Pose2> out;
  Pose2 leg_start = start;
  for (const Leg& leg : Drive()) {
    Pose2 p = leg_start;
    for (int k = 1; k <= leg.steps; ++k) {
      p = ExactArc(leg_start, leg.twist, k * kDt);
      odo.Step(leg.twist, p, kDt);
    }
    leg_start = p;
    out.push_back(odo.pose());
    if (truth) truth->push_back(p);
  }
  return out;
}

TEST(Odometry, WithoutDriftTheEstimateIsTheTruePoseBitForBit) {
  const Pose2 start{1.25, -0.5, 0.3};
  WheelOdometry odo(OdometryDef{}, RobotDef{}, start, 7, 3);
  EXPECT_EQ(odo.pose().x_m, start.x_m);
  EXPECT_EQ(odo.pose().yaw_rad, start.yaw_rad);
  // Whatever twist is reported, the estimate is the pose it is given.
  const Pose2 poses[] = {{1.3, -0.49, 0.31}, {7.0, 8.0, -3.0}, {1e-300, -0.0, 3.141592653589793}};
  for (const Pose2& p : poses) {
    odo.Step(Twist{0.9, -2.5}, p, kDt);
    EXPECT_EQ(odo.pose().x_m, p.x_m);
    EXPECT_EQ(odo.pose().y_m, p.y_m);
    EXPECT_EQ(odo.pose().yaw_rad, p.yaw_rad);
  }
}

TEST(Odometry, EpisodeObservationsCarryTheTruePoseWithoutDrift) {
  Scenario s;
  s.start = {0.0, 0.0, 0.2};
  s.goal = {2.0, 1.0};
  s.timeout_s = 3.0;
  FunctionController c([](const Observation& o) { return Command{0.4, 1.2 * o.goal_heading_rad}; });
  std::vector<TraceRow> trace;
  EpisodeOptions eo;
  eo.trace = &trace;
  RunEpisode(s, RobotDef{}, SensorDef{}, c, eo);
  ASSERT_GT(trace.size(), 30u);
  for (const TraceRow& r : trace) {
    EXPECT_EQ(r.odom_x_m, r.x_m);
    EXPECT_EQ(r.odom_y_m, r.y_m);
    EXPECT_EQ(r.odom_yaw_rad, r.yaw_rad);
  }
}

TEST(Odometry, ZeroSigmaDriftFollowsTheExactArc) {
  OdometryDef d;
  d.drift = true;
  d.wheel_scale_sigma = 0.0;
  d.wheel_speed_sigma = 0.0;
  const Pose2 start{-1.0, 2.0, -0.7};
  WheelOdometry odo(d, RobotDef{}, start, 11, 4);
  std::vector<Pose2> truth;
  const std::vector<Pose2> est = RunDrive(odo, start, &truth);
  ASSERT_EQ(est.size(), truth.size());
  for (std::size_t k = 0; k < est.size(); ++k) {
    EXPECT_NEAR(est[k].x_m, truth[k].x_m, 1e-9) << "after leg " << k;
    EXPECT_NEAR(est[k].y_m, truth[k].y_m, 1e-9) << "after leg " << k;
    EXPECT_NEAR(AngleDiff(est[k].yaw_rad, truth[k].yaw_rad), 0.0, 1e-9) << "after leg " << k;
    EXPECT_LE(std::fabs(est[k].yaw_rad), kPi) << "yaw is wrapped";
  }
  // The closed form itself: the quarter turn of radius 0.5 ends 0.5 m ahead
  // and 0.5 m to the left of where it began.
  const Pose2 a = truth[0], b = truth[1];
  const double fwd = std::cos(a.yaw_rad) * (b.x_m - a.x_m) + std::sin(a.yaw_rad) * (b.y_m - a.y_m);
  const double left = -std::sin(a.yaw_rad) * (b.x_m - a.x_m) + std::cos(a.yaw_rad) * (b.y_m - a.y_m);
  EXPECT_NEAR(fwd, 0.5, 3e-3);  // the leg is 94 steps, 0.3 % short of exactly pi/2
  EXPECT_NEAR(left, 0.5, 3e-3);
}

TEST(Odometry, DriftIsDeterministicPerKeyAndDiffersBetweenKeys) {
  OdometryDef d;
  d.drift = true;
  const Pose2 start{0.0, 0.0, 0.0};
  WheelOdometry a(d, RobotDef{}, start, 5, 9), b(d, RobotDef{}, start, 5, 9);
  WheelOdometry other_key(d, RobotDef{}, start, 5, 10), other_seed(d, RobotDef{}, start, 6, 9);
  std::vector<Pose2> truth;
  const std::vector<Pose2> ea = RunDrive(a, start, &truth), eb = RunDrive(b, start, nullptr);
  const std::vector<Pose2> ek = RunDrive(other_key, start, nullptr), es = RunDrive(other_seed, start, nullptr);
  for (std::size_t k = 0; k < ea.size(); ++k) {
    EXPECT_EQ(ea[k].x_m, eb[k].x_m);
    EXPECT_EQ(ea[k].y_m, eb[k].y_m);
    EXPECT_EQ(ea[k].yaw_rad, eb[k].yaw_rad);
  }
  const Pose2 t = truth.back();
  const auto err = [&](const Pose2& p) { return std::hypot(p.x_m - t.x_m, p.y_m - t.y_m); };
  // 5.7 m driven with 1 % wheel-scale and 5 % per-step errors: the estimate
  // has drifted, by centimetres, not metres.
  EXPECT_GT(err(ea.back()), 1e-4);
  EXPECT_LT(err(ea.back()), 0.5);
  EXPECT_GT(std::hypot(ea.back().x_m - ek.back().x_m, ea.back().y_m - ek.back().y_m), 1e-6);
  EXPECT_GT(std::hypot(ea.back().x_m - es.back().x_m, ea.back().y_m - es.back().y_m), 1e-6);
}

TEST(Odometry, ScaleErrorMakesTheYawErrorGrowWithTheDistance) {
  // Only a per-episode scale error: driving straight, the estimate turns at
  // the constant rate (e_r - e_l) v / wheel_base, so its yaw error after
  // twice the distance is twice as large.
  OdometryDef d;
  d.drift = true;
  d.wheel_scale_sigma = 0.02;
  d.wheel_speed_sigma = 0.0;
  WheelOdometry odo(d, RobotDef{}, Pose2{}, 3, 1);
  const Twist t{0.5, 0.0};
  for (int k = 1; k <= 300; ++k) odo.Step(t, ExactArc(Pose2{}, t, k * kDt), kDt);
  const double yaw1 = odo.pose().yaw_rad;
  for (int k = 301; k <= 600; ++k) odo.Step(t, ExactArc(Pose2{}, t, k * kDt), kDt);
  const double yaw2 = odo.pose().yaw_rad;
  ASSERT_GT(std::fabs(yaw1), 1e-6);
  EXPECT_NEAR(yaw2 / yaw1, 2.0, 1e-9);
}

TEST(Odometry, ValidateNamesTheField) {
  OdometryDef d;
  EXPECT_FALSE(Validate(d).has_value());
  d.wheel_scale_sigma = -1.0;
  ASSERT_TRUE(Validate(d).has_value());
  EXPECT_EQ(*Validate(d), "OdometryDef::wheel_scale_sigma = -1; must be in [0, 0.5]");
  d = OdometryDef{};
  d.wheel_speed_sigma = std::nan("");
  ASSERT_TRUE(Validate(d).has_value());
  EXPECT_NE(Validate(d)->find("wheel_speed_sigma"), std::string::npos);
}

}  // namespace
}  // namespace flctune::sim
