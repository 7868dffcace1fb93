#include "flctune/ros/controller_core.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "flctune/sim/episode.hpp"

namespace flctune::ros {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Bad(const char* name, double value, const char* rule) {
  std::ostringstream os;
  os << "~" << name << " = " << value << "; " << rule;
  return os.str();
}

std::string Age(const char* what, double age_s) {
  std::ostringstream os;
  os.precision(3);
  os << what << " " << age_s << " s old";
  return os.str();
}

}  // namespace

std::optional<std::string> Validate(const ControllerNodeOptions& o) {
  if (!(o.rate_hz > 0.0 && o.rate_hz <= 1000.0)) return Bad("rate_hz", o.rate_hz, "must be in (0, 1000]");
  if (!(o.goal_tolerance_m > 0.0 && std::isfinite(o.goal_tolerance_m))) {
    return Bad("goal_tolerance_m", o.goal_tolerance_m, "must be finite and > 0");
  }
  if (!(o.scan_timeout_s > 0.0 && std::isfinite(o.scan_timeout_s))) {
    return Bad("scan_timeout_s", o.scan_timeout_s, "must be finite and > 0");
  }
  return std::nullopt;
}

const char* ToString(NodeState s) {
  switch (s) {
    case NodeState::kIdle: return "idle";
    case NodeState::kStale: return "stale";
    case NodeState::kBadScan: return "bad_scan";
    case NodeState::kDriving: return "driving";
    case NodeState::kReached: return "reached";
  }
  return "?";
}

ControllerCore::ControllerCore(const sim::ControllerFactory& factory, const sim::SensorDef& sensor,
                               const ControllerNodeOptions& options)
    : factory_(factory), sensor_(sensor), options_(options) {
  if (auto err = Validate(options)) throw std::invalid_argument(*err);
  if (!factory_) throw std::invalid_argument("ControllerCore: empty controller factory");
  controller_ = factory_();
  if (!controller_) throw std::invalid_argument("ControllerCore: the controller factory returned null");
  rays_m_.assign(static_cast<std::size_t>(sensor.num_rays), kNaN);
  episode_.map_known = false;  // a robot has no scenario map: guidance mode "map" follows SetPlan's path
}

void ControllerCore::SetGoal(const sim::Vec2& goal_odom, double stamp_s) {
  episode_.goal = goal_odom;
  episode_.goal_tolerance_m = options_.goal_tolerance_m;
  has_goal_ = true;
  begun_ = false;
  goal_stamp_s_ = stamp_s;
  scan_used_ = true;  // act on scans from now on only
  state_ = NodeState::kDriving;
  // A path to another goal is no path to this one; a path that ends at this
  // goal may have come before it (plan and goal are separate topics).
  if (!plan_.empty() && std::hypot(plan_.back().x_m - goal_odom.x_m, plan_.back().y_m - goal_odom.y_m) >
                            options_.goal_tolerance_m) {
    plan_.clear();
    ++plan_version_;
  }
}

bool ControllerCore::SetPlan(const std::vector<sim::Vec2>& points, std::string* error) {
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (!std::isfinite(points[k].x_m) || !std::isfinite(points[k].y_m)) {
      if (error) {
        std::ostringstream os;
        os << "plan pose " << k << " of " << points.size() << " is not finite (" << points[k].x_m << ", "
           << points[k].y_m << ")";
        *error = os.str();
      }
      return false;
    }
  }
  plan_ = points;
  ++plan_version_;
  return true;
}

bool ControllerCore::SetScan(const ScanView& scan, double stamp_s, std::string* error) {
  if (auto err = ValidateScan(scan)) {
    scan_refused_ = true;
    refusal_ = *err;
    if (error) *error = *err;
    return false;
  }
  scan_refused_ = false;
  ResampleScan(scan, sensor_.def(), &rays_m_);
  has_scan_ = true;
  scan_used_ = has_goal_ && stamp_s < goal_stamp_s_;  // a scan from before the goal is not acted on
  scan_stamp_s_ = stamp_s;
  return true;
}

void ControllerCore::SetOdom(const sim::Pose2& pose, double v_mps, double w_radps, double stamp_s) {
  has_odom_ = true;
  odom_pose_ = pose;
  v_mps_ = v_mps;
  w_radps_ = w_radps;
  odom_stamp_s_ = stamp_s;
}

StepOutput ControllerCore::Stop(NodeState state, std::string reason) {
  state_ = state;
  StepOutput out;
  out.state = state;
  out.reason = std::move(reason);
  out.sector_left_m = out.sector_center_m = out.sector_right_m = out.obstacle_distance_m = kNaN;
  if (has_goal_ && has_odom_) sim::GoalInRobotFrame(odom_pose_, episode_.goal, &out.goal_distance_m, &out.goal_heading_rad);
  return out;
}

std::optional<StepOutput> ControllerCore::Poll(double now_s) {
  if (!has_goal_) {
    if (state_ == NodeState::kIdle && begun_) return std::nullopt;
    begun_ = true;  // idle: one zero command, then quiet
    return Stop(NodeState::kIdle, "no goal");
  }
  if (state_ == NodeState::kReached) return Stop(NodeState::kReached, "goal reached");
  if (scan_refused_) return Stop(NodeState::kBadScan, refusal_);
  // A new scan waits for odometry at least as new, for one control period at
  // most; a stop is not published meanwhile (so a simulator in lock-step,
  // whose odometry may arrive just after the scan, gets one reply per step).
  const bool waiting_for_odom = !scan_used_ && has_scan_ && (!has_odom_ || odom_stamp_s_ < scan_stamp_s_);
  if (waiting_for_odom && now_s - scan_stamp_s_ < 1.0 / options_.rate_hz) return std::nullopt;
  if (!has_scan_) return Stop(NodeState::kStale, "no scan yet");
  if (!has_odom_) return Stop(NodeState::kStale, "no odometry yet");
  if (now_s - scan_stamp_s_ > options_.scan_timeout_s) return Stop(NodeState::kStale, Age("scan", now_s - scan_stamp_s_));
  if (now_s - odom_stamp_s_ > options_.scan_timeout_s) return Stop(NodeState::kStale, Age("odometry", now_s - odom_stamp_s_));
  const double dx = odom_pose_.x_m - episode_.goal.x_m, dy = odom_pose_.y_m - episode_.goal.y_m;
  if (std::hypot(dx, dy) <= options_.goal_tolerance_m) return Stop(NodeState::kReached, "goal reached");
  if (scan_used_) return std::nullopt;
  return Step(now_s);
}

StepOutput ControllerCore::Step(double now_s) {
  (void)now_s;
  scan_used_ = true;
  if (!begun_) {  // as the episode runner: Begin before the first step
    episode_.start = odom_pose_;
    sim::EpisodeInfo info;
    info.scenario = &episode_;
    info.start = odom_pose_;
    info.goal_odom = episode_.goal;
    controller_->Begin(info);
    episode_start_s_ = scan_stamp_s_;
    begun_ = true;
  }
  const sim::SensorReading reading = sensor_.Adopt(rays_m_);
  sim::Observation obs;
  obs.time_s = scan_stamp_s_ - episode_start_s_;
  obs.odom_pose = odom_pose_;
  obs.goal_odom = episode_.goal;
  sim::GoalInRobotFrame(obs.odom_pose, obs.goal_odom, &obs.goal_distance_m, &obs.goal_heading_rad);
  sim::SetReading(reading, sensor_, &obs);
  obs.v_mps = v_mps_;
  obs.w_radps = w_radps_;
  obs.plan_m = plan_.data();
  obs.num_plan_points = static_cast<int>(plan_.size());
  obs.plan_version = plan_version_;

  StepOutput out;
  out.command = controller_->Act(obs);
  out.stepped = true;
  out.state = state_ = NodeState::kDriving;
  // Never publish a NaN to a robot: a NaN component is a zero.
  out.v_mps = std::isnan(out.command.v_mps) ? 0.0 : out.command.v_mps;
  out.w_radps = std::isnan(out.command.w_radps) ? 0.0 : out.command.w_radps;
  out.time_s = obs.time_s;
  out.goal_distance_m = obs.goal_distance_m;
  out.goal_heading_rad = obs.goal_heading_rad;
  out.sector_left_m = obs.sector_left_m;
  out.sector_center_m = obs.sector_center_m;
  out.sector_right_m = obs.sector_right_m;
  out.obstacle_distance_m = obs.obstacle_distance_m;
  return out;
}

}  // namespace flctune::ros
