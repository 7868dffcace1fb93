// Episodes: one robot, one scenario, one controller, until success,
// collision or timeout; and a batch runner over (controllers x scenarios).
//
// One episode (control period T = 1 / sensor.rate_hz, physics step h):
//   world = World(scenario); robot at scenario.start; t = 0; k = 0
//   loop:
//     reading  = sensor.Read(scene at t, pose, Stream{seed, kSensorNoise, noise_key, k, 0})
//     command  = controller.Act(Observation{goal from the odometry pose, reading,
//                                           odometry pose, measured v and w, t})
//     repeat round(T / h) times (2 at 30 Hz / 60 Hz):
//       world.Step(h)                            (drive model, exact arc, Box2D contacts)
//       odometry.Step(actual twist, pose, h)     (odometry.hpp: the true pose unless it drifts)
//       collision if bumper contact or clearance <= 0; success if |pose - goal| <= tolerance
//       (the first event ends the episode; checks run after every physics step)
//     timeout if t >= scenario.timeout_s;  k += 1
//
// Before the first step the controller's Begin() gets the scenario, the start
// and the goal in the odometry frame (controller.hpp EpisodeInfo).
//
// Determinism: the only random draws are the sensor noise, keyed by
// (noise_seed, noise_key, control step), and the odometry drift when it is
// on (odometry.hpp, the same key words); a result is a pure function of
// (scenario, robot, sensor, controller, options), whatever the thread.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "flctune/sim/controller.hpp"
#include "flctune/sim/metrics.hpp"
#include "flctune/sim/odometry.hpp"
#include "flctune/sim/robot.hpp"
#include "flctune/sim/scenario.hpp"
#include "flctune/sim/sensor.hpp"
#include "flctune/sim/world.hpp"

namespace flctune::sim {

// One row per control step (the data of the paper's Fig. 11), taken at the
// start of the step: the observation, then the command it produced.
struct TraceRow {
  double time_s = 0.0;
  double x_m = 0.0, y_m = 0.0, yaw_rad = 0.0;
  double v_mps = 0.0, w_radps = 0.0;            // measured
  double cmd_v_mps = 0.0, cmd_w_radps = 0.0;    // controller output (before the drive model)
  double tracking_v_mps = 0.0, tracking_w_radps = 0.0;  // TFLC (NaN if none)
  double avoid_v_mps = 0.0, avoid_w_radps = 0.0;        // OAFLC (NaN if none)
  double fusion = 0.0;                                  // x (NaN if none)
  double goal_distance_m = 0.0, goal_heading_rad = 0.0;
  double sector_left_m = 0.0, sector_center_m = 0.0, sector_right_m = 0.0;
  double obstacle_distance_m = 0.0;
  double clearance_m = 0.0;                     // analytic, robot surface to nearest obstacle
  // The odometry estimate, and the navigation pipeline's diagnostics
  // (pipeline.hpp; NaN without a pipeline): the carrot and the inputs the
  // local controller saw after perception and guidance.
  double odom_x_m = 0.0, odom_y_m = 0.0, odom_yaw_rad = 0.0;
  double carrot_x_m = 0.0, carrot_y_m = 0.0;
  double input_goal_distance_m = 0.0, input_goal_heading_rad = 0.0;
  double input_sector_left_m = 0.0, input_sector_center_m = 0.0, input_sector_right_m = 0.0;
  double input_obstacle_distance_m = 0.0;
};

struct EpisodeOptions {
  std::uint64_t noise_seed = 1;  // sensor-noise stream seed
  std::uint64_t noise_key = 0;   // episode key (e.g. scenario index): same key, same noise
  bool sensor_noise = true;      // false: noiseless readings
  WorldDef world;                // physics step; must divide the control period
  OdometryDef odometry;          // the pose estimate the controller gets (default: the true pose)
  // Optional per-step trace sink (not owned); cleared, then one row appended
  // per control step. Reserve it to keep the loop allocation-free.
  std::vector<TraceRow>* trace = nullptr;
};

// "EpisodeOptions::world.physics_dt_s = ...; ..." or nullopt.
std::optional<std::string> Validate(const EpisodeOptions& options, const SensorDef& sensor);

// Runs one episode (an EpisodeStepper to the end, below). Throws std::invalid_argument for an invalid robot,
// sensor, options or scenario (before simulating anything); never throws
// from the loop.
EpisodeResult RunEpisode(const Scenario& scenario, const RobotDef& robot, const SensorDef& sensor,
                         Controller& controller, const EpisodeOptions& options);

// One episode, one control step at a time: exactly the loop RunEpisode runs
// (RunEpisode is this class), for drivers that put something between the
// observation and the command, such as the ROS bridge (ros/, flctune_ros_sim)
// that publishes the observation as messages and drives from cmd_vel.
//
//   EpisodeStepper episode(scenario, robot, sensor, options);
//   controller.Begin(episode.info());
//   while (!episode.done()) {
//     const Observation& o = episode.Observe();
//     episode.Apply(controller.Act(o));
//   }
//   const EpisodeResult r = episode.Result();
//
// Observe() reads the sensor at time_s() (the noise of control step k);
// Apply() hands the command to the drive model, runs the physics steps of
// one control period, ends the episode on the first event and appends the
// trace row. Observe/Apply alternate; Observe is idempotent until Apply.
class EpisodeStepper {
 public:
  // Throws std::invalid_argument for an invalid robot, sensor, options or
  // scenario. Keeps references to all four: they must outlive the stepper.
  EpisodeStepper(const Scenario& scenario, const RobotDef& robot, const SensorDef& sensor,
                 const EpisodeOptions& options);
  ~EpisodeStepper();
  EpisodeStepper(const EpisodeStepper&) = delete;
  EpisodeStepper& operator=(const EpisodeStepper&) = delete;

  // What the controller's Begin() gets (the scenario, start and goal).
  const EpisodeInfo& info() const { return info_; }
  // True once the episode has ended (also before the first step: a start
  // inside an obstacle or at the goal).
  bool done() const { return done_; }
  // The observation of the current control step; valid until Apply().
  const Observation& Observe();
  // The command for the last Observe(): one control period of physics.
  void Apply(const Command& command);

  double time_s() const;                   // simulated time since the start [s]
  long long control_step() const { return k_; }
  const Pose2& pose() const { return pose_; }  // the true pose
  const RangeSensor& sensor() const { return range_sensor_; }
  double control_period_s() const { return period_s_; }
  // The outcome so far (final once done()).
  EpisodeResult Result() const;

 private:
  bool GoalReached(const Pose2& p) const;
  void AppendTrace(const Command& cmd) const;

  const Scenario& scenario_;
  const RobotDef& robot_;
  const EpisodeOptions& options_;
  World world_;
  RobotId id_;
  RangeSensor range_sensor_;
  WheelOdometry odometry_;
  int substeps_ = 1;
  double h_ = 0.0, period_s_ = 0.0, tol2_ = 0.0;
  float radius_ = 0.0f;
  EpisodeInfo info_;
  EpisodeResult res_;
  Pose2 pose_;
  double clearance_ = 0.0;
  double sum_abs_dw_ = 0.0, prev_w_cmd_ = 0.0;
  bool done_ = false;
  bool observed_ = false;
  long long k_ = 0;
  Observation obs_;
  Twist measured_;
};

// Copies a reading and the sensor's current rays (valid until its next
// Read or Adopt) into the observation: the episode runner's and the ROS
// node's observations are made the same way.
void SetReading(const SensorReading& reading, const RangeSensor& sensor, Observation* observation);

// The goal in the robot frame: distance and heading in (-pi, pi].
void GoalInRobotFrame(const Pose2& pose, const Vec2& goal, double* distance_m, double* heading_rad);

struct BatchOptions {
  int threads = 0;                 // OpenMP threads; 0 = OpenMP's default
  std::uint64_t noise_seed = 1;    // every episode: noise_key = scenario index (common
                                   // random numbers across controllers)
  // Episode keys of the scenarios when they are a subset of a larger set
  // (noise_keys[s] replaces the index s; e.g. a rank's share of a validation
  // set keeps the noise of each scenario's place in the whole set). Empty =
  // the index; otherwise one key per scenario.
  std::vector<std::uint64_t> noise_keys;
  bool sensor_noise = true;
  WorldDef world;
  OdometryDef odometry;
  // Called after each finished episode with (done, total) from a worker
  // thread, serialised by the runner; may be empty.
  std::function<void(std::size_t, std::size_t)> progress;
  // The trace sink (EpisodeOptions::trace) of episode (controller c,
  // scenario s), called from a worker thread before it runs; null = no
  // trace. Each episode needs a sink of its own. May be empty.
  std::function<std::vector<TraceRow>*(std::size_t c, std::size_t s)> trace;
};

// Runs every (controller c, scenario s) episode, dynamic schedule.
// Result index: c * scenarios.size() + s. Bit-identical for any thread count.
// Throws std::invalid_argument before running anything for bad inputs, and
// rethrows (after the parallel region) an exception from a factory.
std::vector<EpisodeResult> RunBatch(const std::vector<ControllerFactory>& controllers,
                                    const std::vector<Scenario>& scenarios, const RobotDef& robot,
                                    const SensorDef& sensor, const BatchOptions& options);

}  // namespace flctune::sim
