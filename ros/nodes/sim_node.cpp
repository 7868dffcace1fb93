// flctune_ros_sim: one flctune scenario (or a few in a row) in the Box2D
// simulator, closed over ROS 1: the robot is driven from cmd_vel and the
// node publishes what the TurtleBot2 would (the ROS view of
// sim::EpisodeStepper, the loop `flctune eval` runs):
//   /clock                  rosgraph_msgs/Clock: the simulated time (run with use_sim_time)
//   scan                    sensor_msgs/LaserScan: the depth camera's rays with its
//                           geometry and noise (angle_min..angle_max at the ray centres)
//   odom                    nav_msgs/Odometry: the odometry pose and the measured twist
//   move_base_simple/goal   geometry_msgs/PoseStamped (latched): the scenario's goal
// Each control step: publish /clock, odom and scan stamped with the step's
// time, wait for one cmd_vel (lock-step; wall timeout ~step_timeout_s, then
// the previous command is kept), step one control period of physics.
// Before an episode it waits until flctune/status acknowledges the goal.
// At the end it writes the episode record `flctune eval --json` writes
// (apps::EvaluationJson; "index" is the scenario's in the set) to ~result
// and exits 0.
// Parameters: ~scenarios (required: a set or shorthand), ~index (0), ~count
// (1: episodes index .. index+count-1, one after the other), ~seed (1),
// ~no_noise (false), ~robot (robot TOML; default TurtleBot2), ~result
// (required), ~realtime_factor (0: as fast as the controller answers;
// r > 0: at most r times real time), ~step_timeout_s (5),
// ~controller_wait_s (30).
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/String.h>

#include <cmath>
#include <cstdio>
#include <exception>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "flctune/apps/sim_setup.hpp"
#include "flctune/base/atomic_file.hpp"
#include "flctune/sim/episode.hpp"
#include "flctune/sim/robot_config.hpp"

namespace {

namespace sim = flctune::sim;

struct SimParams {
  std::string scenarios, robot, result;
  int index = 0, count = 1, seed = 1;
  bool no_noise = false;
  double realtime_factor = 0.0, step_timeout_s = 5.0, controller_wait_s = 30.0;
};

class SimBridge {
 public:
  SimBridge(ros::NodeHandle& nh, const SimParams& p, const sim::RobotConfig& robot)
      : p_(p), robot_(robot) {
    clock_ = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
    scan_ = nh.advertise<sensor_msgs::LaserScan>("scan", 10);
    odom_ = nh.advertise<nav_msgs::Odometry>("odom", 10);
    goal_ = nh.advertise<geometry_msgs::PoseStamped>("move_base_simple/goal", 1, /*latch=*/true);
    cmd_sub_ = nh.subscribe("cmd_vel", 10, &SimBridge::OnCmd, this, ros::TransportHints().tcpNoDelay());
    nh_ = nh;
  }

  // Runs one episode; false when the controller never came up.
  bool Run(const sim::Scenario& scenario, std::size_t index, sim::EpisodeResult* result) {
    sim::EpisodeOptions eo;  // as `flctune eval` (apps::BatchOptionsFor; the noise key is the index)
    eo.noise_seed = static_cast<std::uint64_t>(p_.seed);
    eo.noise_key = index;
    eo.sensor_noise = !p_.no_noise;
    eo.world = robot_.world;
    eo.odometry = robot_.odometry;
    sim::EpisodeStepper episode(scenario, robot_.robot, robot_.sensor, eo);
    PublishClock(clock_base_s_);
    if (!AwaitController(scenario)) return false;
    const ros::WallTime wall_start = ros::WallTime::now();
    while (!episode.done()) {
      const sim::Observation& obs = episode.Observe();
      const double stamp = clock_base_s_ + obs.time_s;
      PublishClock(stamp);
      PublishOdom(obs, stamp);
      PublishScan(episode.sensor(), obs, stamp);
      AwaitCommand();
      sim::Command cmd;
      cmd.v_mps = cmd_.linear.x;
      cmd.w_radps = cmd_.angular.z;
      episode.Apply(cmd);
      if (p_.realtime_factor > 0.0) {
        const ros::WallTime due = wall_start + ros::WallDuration(episode.time_s() / p_.realtime_factor);
        if (ros::WallTime::now() < due) (due - ros::WallTime::now()).sleep();
      }
    }
    *result = episode.Result();
    // The next episode starts one control period later: /clock never goes back.
    clock_base_s_ += result->time_s + episode.control_period_s();
    cmd_ = geometry_msgs::Twist();
    return true;
  }

  int missed_commands() const { return missed_; }

 private:
  void OnCmd(const geometry_msgs::Twist::ConstPtr& m) {
    cmd_ = *m;
    ++commands_;
  }
  void OnStatus(const std_msgs::String::ConstPtr& m) {
    if (acked_goal_s_ == awaited_goal_s_) return;  // only the acknowledgement matters here
    const nlohmann::json j = nlohmann::json::parse(m->data, nullptr, /*allow_exceptions=*/false);
    if (j.is_object() && j.contains("goal_stamp") && j["goal_stamp"].is_number()) acked_goal_s_ = j["goal_stamp"].get<double>();
  }

  void PublishClock(double t) {
    rosgraph_msgs::Clock c;
    c.clock.fromSec(t);
    clock_.publish(c);
  }

  bool AwaitController(const sim::Scenario& scenario) {
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(p_.controller_wait_s);
    auto* queue = ros::getGlobalCallbackQueue();
    // The status only for the goal's acknowledgement: unsubscribed during the
    // episode, so the controller does not build it at every step.
    status_sub_ = nh_.subscribe("flctune/status", 10, &SimBridge::OnStatus, this);
    // Connections first, so no step's messages are lost.
    while (ros::ok() && (scan_.getNumSubscribers() == 0 || odom_.getNumSubscribers() == 0 ||
                         cmd_sub_.getNumPublishers() == 0 || status_sub_.getNumPublishers() == 0)) {
      if (ros::WallTime::now() > deadline) return false;
      queue->callAvailable(ros::WallDuration(0.01));
    }
    geometry_msgs::PoseStamped g;
    g.header.stamp.fromSec(clock_base_s_);
    g.header.frame_id = "odom";
    g.pose.position.x = scenario.goal.x_m;
    g.pose.position.y = scenario.goal.y_m;
    g.pose.orientation.w = 1.0;
    awaited_goal_s_ = g.header.stamp.toSec();
    goal_.publish(g);
    while (ros::ok() && acked_goal_s_ != awaited_goal_s_) {
      if (ros::WallTime::now() > deadline) return false;
      queue->callAvailable(ros::WallDuration(0.01));
    }
    status_sub_.shutdown();
    commands_ = 0;
    return ros::ok();
  }

  void AwaitCommand() {
    auto* queue = ros::getGlobalCallbackQueue();
    const long long want = commands_ + 1;
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(p_.step_timeout_s);
    while (ros::ok() && commands_ < want) {
      if (ros::WallTime::now() > deadline) {
        ++missed_;
        ROS_WARN_THROTTLE(1.0, "no cmd_vel within %.1f s: keeping the last command", p_.step_timeout_s);
        break;
      }
      queue->callAvailable(ros::WallDuration(0.005));
    }
    commands_ = want;
  }

  void PublishOdom(const sim::Observation& obs, double stamp) {
    nav_msgs::Odometry o;
    o.header.stamp.fromSec(stamp);
    o.header.frame_id = "odom";
    o.child_frame_id = "base_footprint";
    o.pose.pose.position.x = obs.odom_pose.x_m;
    o.pose.pose.position.y = obs.odom_pose.y_m;
    o.pose.pose.orientation.z = std::sin(0.5 * obs.odom_pose.yaw_rad);
    o.pose.pose.orientation.w = std::cos(0.5 * obs.odom_pose.yaw_rad);
    o.twist.twist.linear.x = obs.v_mps;
    o.twist.twist.angular.z = obs.w_radps;
    odom_.publish(o);
  }

  void PublishScan(const sim::RangeSensor& sensor, const sim::Observation& obs, double stamp) {
    const sim::SensorDef& d = sensor.def();
    sensor_msgs::LaserScan s;
    s.header.stamp.fromSec(stamp);
    s.header.frame_id = "camera_depth_frame";
    s.angle_min = static_cast<float>(sensor.ray_angle_rad(0));
    s.angle_max = static_cast<float>(sensor.ray_angle_rad(d.num_rays - 1));
    s.angle_increment = static_cast<float>(d.fov_rad / d.num_rays);
    s.scan_time = static_cast<float>(1.0 / d.rate_hz);
    s.range_min = static_cast<float>(d.min_range_m);
    s.range_max = static_cast<float>(d.max_range_m);
    s.ranges.resize(static_cast<std::size_t>(obs.num_rays));
    for (int i = 0; i < obs.num_rays; ++i) s.ranges[static_cast<std::size_t>(i)] = static_cast<float>(obs.ray_m[i]);
    scan_.publish(s);
  }

  SimParams p_;
  sim::RobotConfig robot_;
  ros::NodeHandle nh_;
  ros::Publisher clock_, scan_, odom_, goal_;
  ros::Subscriber cmd_sub_, status_sub_;
  geometry_msgs::Twist cmd_;
  long long commands_ = 0;
  int missed_ = 0;
  double acked_goal_s_ = -1.0, awaited_goal_s_ = -2.0;
  double clock_base_s_ = 0.0;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "flctune_ros_sim");
  ros::NodeHandle nh, pnh("~");
  try {
    SimParams p;
    if (!pnh.getParam("scenarios", p.scenarios)) throw std::invalid_argument("~scenarios is required");
    if (!pnh.getParam("result", p.result)) throw std::invalid_argument("~result is required");
    pnh.param<std::string>("robot", p.robot, "");
    pnh.param("index", p.index, p.index);
    pnh.param("count", p.count, p.count);
    pnh.param("seed", p.seed, p.seed);
    pnh.param("no_noise", p.no_noise, p.no_noise);
    pnh.param("realtime_factor", p.realtime_factor, p.realtime_factor);
    pnh.param("step_timeout_s", p.step_timeout_s, p.step_timeout_s);
    pnh.param("controller_wait_s", p.controller_wait_s, p.controller_wait_s);
    if (!(p.realtime_factor >= 0.0)) throw std::invalid_argument("~realtime_factor must be >= 0");
    if (p.seed < 0) throw std::invalid_argument("~seed must be >= 0");
    flctune::apps::SimSetup setup;  // the robot and the scenarios as `flctune eval` loads them
    setup.config = flctune::apps::LoadRobotOrDefault(p.robot);
    const sim::RobotConfig& robot = setup.config;
    const std::vector<sim::Scenario> scenarios = flctune::apps::LoadScenariosFor(p.scenarios, robot);
    const long long n = static_cast<long long>(scenarios.size());
    if (p.count < 1 || p.index < 0 || p.index + p.count > n) {
      throw std::invalid_argument("~index " + std::to_string(p.index) + ", ~count " + std::to_string(p.count) +
                                  ": the set '" + p.scenarios + "' has " + std::to_string(n) + " scenarios");
    }
    SimBridge bridge(nh, p, robot);
    std::vector<sim::EpisodeResult> results;
    const ros::WallTime start = ros::WallTime::now();
    double simulated_s = 0.0;
    for (int i = p.index; i < p.index + p.count; ++i) {
      const sim::Scenario& scenario = scenarios[static_cast<std::size_t>(i)];
      setup.scenarios.push_back(scenario);
      sim::EpisodeResult r;
      if (!bridge.Run(scenario, static_cast<std::size_t>(i), &r)) {
        throw std::runtime_error("no controller answered within ~controller_wait_s = " + std::to_string(p.controller_wait_s) + " s");
      }
      simulated_s += r.time_s;
      ROS_INFO("episode %d (%s): %s at %.3f s", i, scenario.name.c_str(), sim::ToString(r.outcome), r.time_s);
      results.push_back(r);
    }
    const double wall_s = (ros::WallTime::now() - start).toSec();
    std::string controller;
    ros::param::param<std::string>("flctune_ros_controller/controller", controller, "");
    nlohmann::json record = flctune::apps::EvaluationJson(setup, controller, p.scenarios, static_cast<std::uint64_t>(p.seed),
                                                          !p.no_noise, results);
    for (std::size_t k = 0; k < results.size(); ++k) record["episodes"][k]["index"] = static_cast<std::size_t>(p.index) + k;
    flctune::WriteFileAtomic(p.result, record.dump(2) + "\n");
    std::printf("flctune_ros_sim: %d episodes, %.3f s simulated in %.3f s wall: %.1fx real time; %d missed commands\n",
                p.count, simulated_s, wall_s, simulated_s / wall_s, bridge.missed_commands());
    std::fflush(stdout);
  } catch (const std::exception& e) {
    ROS_FATAL("flctune_ros_sim: %s", e.what());
    return 1;
  }
  return 0;
}
