#include "flctune/sim/odometry.hpp"

#include <cmath>
#include <sstream>

#include "flctune/base/random.hpp"
#include "flctune/sim/robot_config.hpp"

namespace flctune::sim {

std::optional<std::string> Validate(const OdometryDef& d) { return OdometrySchema().Validate(d); }

WheelOdometry::WheelOdometry(const OdometryDef& def, const RobotDef& robot, const Pose2& start,
                             std::uint64_t noise_seed, std::uint64_t episode_key)
    : def_(def), robot_(robot), pose_(start), seed_(noise_seed), key_(episode_key) {
  if (def_.drift) {
    Stream s(StreamKey{seed_, Purpose::kOdometryNoise, key_, 0, 0});
    scale_l_ = 1.0 + def_.wheel_scale_sigma * s.Normal();
    scale_r_ = 1.0 + def_.wheel_scale_sigma * s.Normal();
  }
}

void WheelOdometry::Step(const Twist& actual, const Pose2& true_after, double dt_s) {
  if (!def_.drift) {
    pose_ = true_after;
    return;
  }
  ++step_;
  Stream s(StreamKey{seed_, Purpose::kOdometryNoise, key_, step_, 0});
  WheelSpeeds w = ToWheels(actual, robot_);
  w.left_mps = w.left_mps * scale_l_ + def_.wheel_speed_sigma * std::fabs(w.left_mps) * s.Normal();
  w.right_mps = w.right_mps * scale_r_ + def_.wheel_speed_sigma * std::fabs(w.right_mps) * s.Normal();
  const PoseDelta d = ArcDelta(pose_.yaw_rad, FromWheels(w, robot_), dt_s);
  pose_.x_m += d.dx_m;
  pose_.y_m += d.dy_m;
  pose_.yaw_rad = std::remainder(pose_.yaw_rad + d.dyaw_rad, 2.0 * 3.141592653589793);
}

}  // namespace flctune::sim
