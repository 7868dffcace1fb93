#include "flctune/sim/robot.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "flctune/sim/robot_config.hpp"

namespace flctune::sim {
namespace {

double Clamp(double x, double lim) { return std::max(-lim, std::min(lim, x)); }

// Move x toward target by at most step.
double Approach(double x, double target, double step) {
  if (target > x + step) return x + step;
  if (target < x - step) return x - step;
  return target;
}

}  // namespace

std::optional<std::string> Validate(const RobotDef& d) { return RobotSchema().Validate(d); }

WheelSpeeds ToWheels(const Twist& t, const RobotDef& def) {
  const double half = 0.5 * def.wheel_separation_m * t.w_radps;
  return {t.v_mps - half, t.v_mps + half};
}

Twist FromWheels(const WheelSpeeds& w, const RobotDef& def) {
  return {0.5 * (w.left_mps + w.right_mps), (w.right_mps - w.left_mps) / def.wheel_separation_m};
}

Twist SaturateCommand(const Twist& command, const RobotDef& def) {
  // A NaN command (a controller bug) stops the robot rather than poisoning the state.
  Twist t{std::isnan(command.v_mps) ? 0.0 : Clamp(command.v_mps, def.max_v_mps),
          std::isnan(command.w_radps) ? 0.0 : Clamp(command.w_radps, def.max_w_radps)};
  const WheelSpeeds w = ToWheels(t, def);
  const double peak = std::max(std::fabs(w.left_mps), std::fabs(w.right_mps));
  const double limit = def.wheel_limit_mps();
  if (peak > limit) {
    const double k = limit / peak;  // same factor on both wheels: curvature kept
    t.v_mps *= k;
    t.w_radps *= k;
  }
  return t;
}

Twist StepDrive(const Twist& current, const Twist& command, const RobotDef& def, double dt_s) {
  const Twist target = SaturateCommand(command, def);
  const Twist smoothed{Approach(current.v_mps, target.v_mps, def.max_accel_mps2 * dt_s),
                       Approach(current.w_radps, target.w_radps, def.max_alpha_radps2 * dt_s)};
  return SaturateCommand(smoothed, def);
}

PoseDelta ArcDelta(double yaw_rad, const Twist& t, double dt_s) {
  const double dyaw = t.w_radps * dt_s;
  if (std::fabs(dyaw) < 1e-9) {
    // Straight (or nearly): second-order midpoint heading, exact in the limit.
    const double mid = yaw_rad + 0.5 * dyaw;
    return {t.v_mps * dt_s * std::cos(mid), t.v_mps * dt_s * std::sin(mid), dyaw};
  }
  const double r = t.v_mps / t.w_radps;
  return {r * (std::sin(yaw_rad + dyaw) - std::sin(yaw_rad)), -r * (std::cos(yaw_rad + dyaw) - std::cos(yaw_rad)), dyaw};
}

}  // namespace flctune::sim
