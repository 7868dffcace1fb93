// Wheel odometry: the pose the robot believes it has.
//
// The controller never sees the true pose; it sees the odometry estimate in
// the odometry frame, which coincides with the world frame at the start of
// the episode (as a TurtleBot's `odom` frame starts where the base was
// switched on). By default the estimate IS the true pose (drift = false): the
// episode passes the simulator's pose through, bit for bit.
//
// Drift model (drift = true), Kobuki-like: the encoders measure each wheel's
// speed with
//   a per-episode scale error   (1 + e_l), (1 + e_r),  e ~ N(0, wheel_scale_sigma)
//                               (wheel radius and tyre wear; ~1 % on a Kobuki)
//   a per-step random error     + N(0, wheel_speed_sigma * |v_wheel|)
//                               (slip and encoder quantisation)
// and the estimate integrates the measured wheel speeds with the exact
// unicycle arc (robot.hpp ArcDelta) over every physics step. The yaw error
// grows with the difference of the two wheel errors, so the position error
// grows with the distance driven, as on a real base.
//
// Noise draws: the per-episode scale errors come from
// Stream{seed, Purpose::kOdometryNoise, episode key, 0, 0}; the per-step
// errors of physics step k from Stream{seed, kOdometryNoise, episode key,
// k + 1, 0}: a pure function of the key, identical for any thread count.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "flctune/sim/robot.hpp"
#include "flctune/sim/scenario.hpp"

namespace flctune::sim {

struct OdometryDef {
  // false: the estimate is the true pose (default). true: the drift model above.
  bool drift = false;
  // Standard deviation of each wheel's per-episode scale error [-]; [0, 0.5].
  // Default 0.01: a 1 % wheel-radius error, the order of a Kobuki's.
  double wheel_scale_sigma = 0.01;
  // Standard deviation of the per-step speed error, relative to the wheel's
  // speed [-]; [0, 1]. Default 0.05.
  double wheel_speed_sigma = 0.05;
};

// "OdometryDef::wheel_scale_sigma = -1; must be in [0, 0.5]" or nullopt.
std::optional<std::string> Validate(const OdometryDef& def);

// The estimate of one episode. A small value type: no allocation.
class WheelOdometry {
 public:
  // Starts at `start` (the odometry frame's origin is the world's at t = 0).
  // `noise_seed` and `episode_key` key the draws (see the header comment).
  WheelOdometry(const OdometryDef& def, const RobotDef& robot, const Pose2& start, std::uint64_t noise_seed,
                std::uint64_t episode_key);

  // One physics step of dt_s seconds during which the base moved with the
  // actual twist `actual` from the true pose `true_before` to `true_after`.
  // Without drift the estimate becomes `true_after` exactly.
  void Step(const Twist& actual, const Pose2& true_after, double dt_s);

  const Pose2& pose() const { return pose_; }

 private:
  OdometryDef def_;
  RobotDef robot_;
  Pose2 pose_;
  std::uint64_t seed_ = 0, key_ = 0, step_ = 0;
  double scale_l_ = 1.0, scale_r_ = 1.0;
};

}  // namespace flctune::sim
