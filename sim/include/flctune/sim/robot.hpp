// The TurtleBot2 (Kobuki) differential drive as plain data and pure functions.
//
// Model (one physics step of h seconds):
//
//   command (v*, w*)                       from the controller, held for a control period
//   1. clamp      v* to [-max_v, max_v], w* to [-max_w, max_w]
//   2. wheels     v_l = v* - w* b/2,  v_r = v* + w* b/2      (b = wheel_separation_m)
//   3. saturate   if max(|v_l|, |v_r|) > max_wheel: scale BOTH wheels by the
//                 same factor, so the curvature w/v of the command is kept
//                 (the robot slows down on the same arc instead of turning
//                 less, which is what the Kobuki firmware does)
//   4. smooth     v moves toward the saturated target by at most max_accel*h,
//                 w by at most max_alpha*h (the TurtleBot velocity smoother)
//   5. saturate   again (step 4 moves v and w independently, which can leave
//                 the wheel-speed polygon by a hair)
//   6. integrate  exact unicycle arc over h:
//                   yaw' = yaw + w h
//                   x'   = x + (v/w)(sin yaw' - sin yaw)     (x + v h cos yaw when w = 0)
//                   y'   = y - (v/w)(cos yaw' - cos yaw)
//
// The World (world.hpp) applies steps 1-5 with StepDrive() and then gives the
// Box2D body the velocity of the exact chord of step 6, so Box2D's
// semi-implicit Euler lands on the closed-form arc (tests pin this).
#pragma once

#include <optional>
#include <string>

namespace flctune::sim {

// The robot body and drive limits. Defaults: Kobuki base of the TurtleBot2.
struct RobotDef {
  double radius_m = 0.178;            // collision disc radius; (0, 2]
  double wheel_separation_m = 0.230;  // distance between the wheel contact points; (0, 2]
  double wheel_radius_m = 0.035;      // for wheel angular speeds only; (0, 1]
  double mass_kg = 2.4;               // base mass (+ payload); > 0; Box2D body mass
  double max_v_mps = 0.70;            // |v| limit, also the per-wheel linear speed limit; > 0
  double max_w_radps = 3.141592653589793;  // |w| limit, 180 deg/s; > 0
  double max_accel_mps2 = 1.0;        // |dv/dt| limit (velocity smoother); > 0
  double max_alpha_radps2 = 2.0;      // |dw/dt| limit (velocity smoother); > 0
  // Per-wheel linear speed limit [m/s]; <= 0 means "same as max_v_mps".
  double max_wheel_mps = 0.0;

  double wheel_limit_mps() const { return max_wheel_mps > 0.0 ? max_wheel_mps : max_v_mps; }
};

// "RobotDef::radius_m = -1; must be in (0, 2]" for the first bad field, or nullopt.
std::optional<std::string> Validate(const RobotDef& def);

// Body-frame velocities of the base.
struct Twist {
  double v_mps = 0.0;     // forward speed
  double w_radps = 0.0;   // yaw rate, + = counter-clockwise (left)
};

struct WheelSpeeds {
  double left_mps = 0.0;  // linear speed of the wheel's contact point
  double right_mps = 0.0;
};

WheelSpeeds ToWheels(const Twist& t, const RobotDef& def);
Twist FromWheels(const WheelSpeeds& w, const RobotDef& def);

// Steps 1-3: clamp to |v|, |w| limits, then scale both wheels so the faster
// one is at the wheel limit (curvature preserved). Pure.
Twist SaturateCommand(const Twist& command, const RobotDef& def);

// Steps 1-5 for one step of dt_s seconds from the current actual twist toward
// the command. Pure; dt_s > 0.
Twist StepDrive(const Twist& current, const Twist& command, const RobotDef& def, double dt_s);

// Step 6: the exact unicycle displacement over dt_s at constant twist.
// Returns (dx, dy, dyaw) in the world frame for a robot at heading yaw_rad.
struct PoseDelta {
  double dx_m = 0.0;
  double dy_m = 0.0;
  double dyaw_rad = 0.0;
};
PoseDelta ArcDelta(double yaw_rad, const Twist& t, double dt_s);

}  // namespace flctune::sim
