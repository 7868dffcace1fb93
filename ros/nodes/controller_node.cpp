// flctune_ros_controller: a controller file (the same files `flctune eval`
// takes) driving a robot over ROS 1. The logic is ControllerCore
// (ros/include/flctune/ros/controller_core.hpp); this file only converts
// messages. Topics (relative, so a launch file can remap them):
//   in   scan                   sensor_msgs/LaserScan  (depthimage_to_laserscan on a TurtleBot2)
//        odom                   nav_msgs/Odometry
//        move_base_simple/goal  geometry_msgs/PoseStamped, in the odometry frame
//        plan                   nav_msgs/Path in the odometry frame, optional: the
//                               global path a controller with guidance mode "map"
//                               follows (move_base's ~NavfnROS/plan, say)
//   out  cmd_vel                geometry_msgs/Twist (cmd_vel_mux/input/navi on a TurtleBot2)
//        flctune/status         std_msgs/String, one JSON object per output:
//                               state, reason, sectors, fusion, carrot, goal inputs
// Parameters: ~controller (required), ~robot (robot TOML; default TurtleBot2
// with the Xtion in near mode), ~rate_hz (default: the sensor's rate),
// ~goal_tolerance_m (0.25), ~scan_timeout_s (0.5).
// A controller whose guidance mode is "map" plans on the scenario's map in
// simulation. A robot has no such map, so here it follows the latest path on
// `plan` instead (and steers to the goal until one arrives); replanning is
// the planner's job. Controllers of the other modes ignore `plan`.
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/String.h>

#include <cmath>
#include <exception>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "flctune/apps/controller_file.hpp"
#include "flctune/apps/sim_setup.hpp"
#include "flctune/ros/controller_core.hpp"

namespace {

using flctune::ros::ControllerCore;
using flctune::ros::StepOutput;

double YawOf(const geometry_msgs::Quaternion& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

class ControllerNode {
 public:
  ControllerNode(ros::NodeHandle& nh, ros::NodeHandle& pnh, const flctune::apps::ControllerFile& file,
                 const flctune::sim::RobotConfig& robot, const flctune::ros::ControllerNodeOptions& options)
      : core_(flctune::apps::MakeControllerFactory(file, robot), robot.sensor, options), options_(options) {
    cmd_ = nh.advertise<geometry_msgs::Twist>("cmd_vel", 10);
    status_ = nh.advertise<std_msgs::String>("flctune/status", 10, /*latch=*/true);
    scan_sub_ = nh.subscribe("scan", 10, &ControllerNode::OnScan, this, ros::TransportHints().tcpNoDelay());
    odom_sub_ = nh.subscribe("odom", 10, &ControllerNode::OnOdom, this, ros::TransportHints().tcpNoDelay());
    goal_sub_ = nh.subscribe("move_base_simple/goal", 2, &ControllerNode::OnGoal, this);
    plan_sub_ = nh.subscribe("plan", 2, &ControllerNode::OnPlan, this);
    timer_ = nh.createTimer(ros::Duration(1.0 / options.rate_hz), [this](const ros::TimerEvent&) { Poll(); });
    (void)pnh;
  }

 private:
  void OnScan(const sensor_msgs::LaserScan::ConstPtr& m) {
    flctune::ros::ScanView v;
    v.angle_min_rad = m->angle_min;
    v.angle_max_rad = m->angle_max;
    v.angle_increment_rad = m->angle_increment;
    v.range_min_m = m->range_min;
    v.range_max_m = m->range_max;
    v.ranges_m = m->ranges.data();
    v.num_ranges = static_cast<int>(m->ranges.size());
    v.num_intensities = static_cast<int>(m->intensities.size());
    std::string error;
    if (!core_.SetScan(v, m->header.stamp.toSec(), &error)) ROS_ERROR_THROTTLE(1.0, "refused a scan: %s", error.c_str());
    Poll();
  }
  void OnOdom(const nav_msgs::Odometry::ConstPtr& m) {
    odom_frame_ = m->header.frame_id;
    const auto& p = m->pose.pose;
    core_.SetOdom({p.position.x, p.position.y, YawOf(p.orientation)}, m->twist.twist.linear.x, m->twist.twist.angular.z,
                  m->header.stamp.toSec());
    Poll();
  }
  void OnGoal(const geometry_msgs::PoseStamped::ConstPtr& m) {
    if (!m->header.frame_id.empty() && !odom_frame_.empty() && m->header.frame_id != odom_frame_) {
      ROS_ERROR("refused a goal in frame '%s': goals must be in the odometry frame '%s' (no tf here)",
                m->header.frame_id.c_str(), odom_frame_.c_str());
      return;
    }
    core_.SetGoal({m->pose.position.x, m->pose.position.y}, m->header.stamp.toSec());
    ROS_INFO("goal (%.3f, %.3f)", m->pose.position.x, m->pose.position.y);
    Publish(std::nullopt);  // the status acknowledges the goal (flctune_ros_sim waits for it)
  }
  void OnPlan(const nav_msgs::Path::ConstPtr& m) {
    if (!m->header.frame_id.empty() && !odom_frame_.empty() && m->header.frame_id != odom_frame_) {
      ROS_ERROR_THROTTLE(1.0, "refused a plan in frame '%s': plans must be in the odometry frame '%s' (no tf here)",
                         m->header.frame_id.c_str(), odom_frame_.c_str());
      return;
    }
    std::vector<flctune::sim::Vec2> points;
    points.reserve(m->poses.size());
    for (const auto& p : m->poses) points.push_back({p.pose.position.x, p.pose.position.y});
    std::string error;
    if (!core_.SetPlan(points, &error)) {
      ROS_ERROR_THROTTLE(1.0, "refused a plan: %s", error.c_str());
      return;
    }
    ROS_INFO_THROTTLE(5.0, "plan of %zu poses", points.size());
  }

  void Poll() {
    const double now = ros::Time::now().toSec();
    const std::optional<StepOutput> out = core_.Poll(now);
    if (!out) return;
    if (!out->stepped) {
      // Safety stops: at most at the control rate, and a throttled warning.
      if (out->state == last_state_ && now - last_stop_s_ < 1.0 / options_.rate_hz) return;
      last_stop_s_ = now;
      if (out->state == flctune::ros::NodeState::kStale) ROS_WARN_THROTTLE(2.0, "stopped: %s", out->reason.c_str());
    }
    if (out->state != last_state_) ROS_INFO("state %s", flctune::ros::ToString(out->state));
    last_state_ = out->state;
    geometry_msgs::Twist t;
    t.linear.x = out->v_mps;
    t.angular.z = out->w_radps;
    cmd_.publish(t);
    Publish(out);
  }

  void Publish(const std::optional<StepOutput>& out) {
    if (out && status_.getNumSubscribers() == 0) return;  // the JSON costs more than the step
    nlohmann::json j;
    j["state"] = flctune::ros::ToString(out ? out->state : core_.state());
    if (core_.has_goal()) j["goal_stamp"] = core_.goal_stamp_s();  // the acknowledgement flctune_ros_sim waits for
    if (out) {
      const flctune::sim::Command& c = out->command;
      j["reason"] = out->reason;
      j["time_s"] = out->time_s;
      j["v_mps"] = out->v_mps;
      j["w_radps"] = out->w_radps;
      j["sectors_m"] = {{"left", Number(out->sector_left_m)}, {"center", Number(out->sector_center_m)},
                        {"right", Number(out->sector_right_m)}, {"obstacle", Number(out->obstacle_distance_m)}};
      j["goal_distance_m"] = Number(out->goal_distance_m);
      j["goal_heading_rad"] = Number(out->goal_heading_rad);
      j["fusion"] = Number(c.fusion);
      j["carrot"] = {Number(c.carrot_x_m), Number(c.carrot_y_m)};
    }
    std_msgs::String s;
    s.data = j.dump();
    status_.publish(s);
  }

  ControllerCore core_;
  flctune::ros::ControllerNodeOptions options_;
  ros::Publisher cmd_, status_;
  ros::Subscriber scan_sub_, odom_sub_, goal_sub_, plan_sub_;
  ros::Timer timer_;
  std::string odom_frame_;
  flctune::ros::NodeState last_state_ = flctune::ros::NodeState::kIdle;
  double last_stop_s_ = -1e9;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "flctune_ros_controller");
  ros::NodeHandle nh, pnh("~");
  try {
    std::string controller_path, robot_path;
    if (!pnh.getParam("controller", controller_path)) throw std::invalid_argument("~controller is required");
    pnh.param<std::string>("robot", robot_path, "");
    const flctune::sim::RobotConfig robot = flctune::apps::LoadRobotOrDefault(robot_path);
    const flctune::apps::ControllerFile file = flctune::apps::LoadControllerFile(controller_path);
    if (file.pipeline.guidance.mode == flctune::sim::GuidanceMode::kMap) {
      ROS_INFO("guidance mode \"map\": following the path on %s", ros::names::resolve("plan").c_str());
    }
    flctune::ros::ControllerNodeOptions options;
    options.rate_hz = robot.sensor.rate_hz;
    pnh.param("rate_hz", options.rate_hz, options.rate_hz);
    pnh.param("goal_tolerance_m", options.goal_tolerance_m, options.goal_tolerance_m);
    pnh.param("scan_timeout_s", options.scan_timeout_s, options.scan_timeout_s);
    ControllerNode node(nh, pnh, file, robot, options);
    ROS_INFO("flctune_ros_controller: %s at %.1f Hz", controller_path.c_str(), options.rate_hz);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("flctune_ros_controller: %s", e.what());
    return 1;
  }
  return 0;
}
