#include "flctune/sim/episode.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "flctune/base/random.hpp"

namespace flctune::sim {
namespace {

constexpr double kPi = 3.141592653589793;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double WrapPi(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;  // (-pi, pi]
}

int PhysicsStepsPerControl(const SensorDef& sensor, const WorldDef& world) {
  return static_cast<int>(std::lround(1.0 / (sensor.rate_hz * world.physics_dt_s)));
}

void ValidateScenario(const Scenario& s) {
  auto finite = [](double v) { return std::isfinite(v); };
  if (!finite(s.start.x_m) || !finite(s.start.y_m) || !finite(s.start.yaw_rad) || !finite(s.goal.x_m) ||
      !finite(s.goal.y_m)) {
    throw std::invalid_argument("scenario '" + s.name + "': start or goal is not finite");
  }
  if (!(s.goal_tolerance_m > 0.0)) throw std::invalid_argument("scenario '" + s.name + "': goal_tolerance_m must be > 0");
  if (!(s.timeout_s > 0.0 && s.timeout_s <= 1e6)) {
    throw std::invalid_argument("scenario '" + s.name + "': timeout_s must be in (0, 1e6]");
  }
}

}  // namespace

void GoalInRobotFrame(const Pose2& pose, const Vec2& goal, double* distance_m, double* heading_rad) {
  const double dx = goal.x_m - pose.x_m, dy = goal.y_m - pose.y_m;
  *distance_m = std::hypot(dx, dy);
  *heading_rad = WrapPi(std::atan2(dy, dx) - pose.yaw_rad);
}

void SetReading(const SensorReading& reading, const RangeSensor& sensor, Observation* obs) {
  obs->ray_m = sensor.rays_m().data();
  obs->num_rays = static_cast<int>(sensor.rays_m().size());
  obs->subsector_m = reading.subsector_m;
  obs->sector_left_m = reading.sector_left_m;
  obs->sector_center_m = reading.sector_center_m;
  obs->sector_right_m = reading.sector_right_m;
  obs->obstacle_distance_m = reading.obstacle_distance_m;
}

std::optional<std::string> Validate(const EpisodeOptions& options, const SensorDef& sensor) {
  if (auto err = Validate(options.world)) return "EpisodeOptions::world: " + *err;
  if (auto err = Validate(options.odometry)) return "EpisodeOptions::odometry: " + *err;
  if (auto err = Validate(sensor)) return err;
  const double ratio = 1.0 / (sensor.rate_hz * options.world.physics_dt_s);
  if (std::fabs(ratio - std::round(ratio)) > 1e-6 || std::round(ratio) < 1.0) {
    std::ostringstream os;
    os << "EpisodeOptions::world.physics_dt_s = " << options.world.physics_dt_s
       << "; must divide the control period 1/" << sensor.rate_hz << " s into a whole number >= 1 of steps";
    return os.str();
  }
  return std::nullopt;
}

namespace {

// Validates everything before the stepper builds anything (its first member).
const Scenario& CheckedScenario(const Scenario& scenario, const RobotDef& robot, const SensorDef& sensor,
                                const EpisodeOptions& options) {
  if (auto err = Validate(robot)) throw std::invalid_argument(*err);
  if (auto err = Validate(options, sensor)) throw std::invalid_argument(*err);
  ValidateScenario(scenario);
  return scenario;
}

}  // namespace

EpisodeStepper::EpisodeStepper(const Scenario& scenario, const RobotDef& robot, const SensorDef& sensor,
                               const EpisodeOptions& options)
    : scenario_(CheckedScenario(scenario, robot, sensor, options)),
      robot_(robot),
      options_(options),
      world_(scenario, options.world),
      id_(world_.CreateRobot(robot, scenario.start)),
      range_sensor_(sensor),
      odometry_(options.odometry, robot, scenario.start, options.noise_seed, options.noise_key) {
  substeps_ = PhysicsStepsPerControl(sensor, options.world);
  h_ = options.world.physics_dt_s;
  period_s_ = h_ * substeps_;
  tol2_ = scenario.goal_tolerance_m * scenario.goal_tolerance_m;
  radius_ = static_cast<float>(robot.radius_m);
  if (options.trace != nullptr) options.trace->clear();

  pose_ = scenario.start;
  clearance_ = static_cast<double>(world_.scene().Distance(static_cast<float>(pose_.x_m), static_cast<float>(pose_.y_m)) - radius_);
  res_.min_clearance_m = clearance_;
  if (clearance_ <= 0.0) {  // starts inside an obstacle
    res_.outcome = Outcome::kCollision;
    done_ = true;
  }
  if (!done_ && GoalReached(pose_)) {
    res_.outcome = Outcome::kSuccess;
    done_ = true;
  }
  info_.scenario = &scenario;
  info_.start = scenario.start;
  info_.goal_odom = scenario.goal;
}

EpisodeStepper::~EpisodeStepper() = default;

bool EpisodeStepper::GoalReached(const Pose2& p) const {
  const double dx = p.x_m - scenario_.goal.x_m, dy = p.y_m - scenario_.goal.y_m;
  return dx * dx + dy * dy <= tol2_;
}

double EpisodeStepper::time_s() const { return world_.time_s(); }

const Observation& EpisodeStepper::Observe() {
  if (observed_) return obs_;
  const double t = world_.time_s();
  Stream noise(StreamKey{options_.noise_seed, Purpose::kSensorNoise, options_.noise_key, static_cast<std::uint64_t>(k_), 0});
  const SensorReading reading = range_sensor_.Read(world_.scene(), pose_, options_.sensor_noise ? &noise : nullptr);
  Observation& obs = obs_;
  obs = Observation{};
  obs.time_s = t;
  obs.odom_pose = odometry_.pose();
  obs.goal_odom = scenario_.goal;
  GoalInRobotFrame(obs.odom_pose, obs.goal_odom, &obs.goal_distance_m, &obs.goal_heading_rad);
  SetReading(reading, range_sensor_, &obs);
  measured_ = world_.GetTwist(id_);
  obs.v_mps = measured_.v_mps;
  obs.w_radps = measured_.w_radps;
  observed_ = true;
  return obs_;
}

void EpisodeStepper::Apply(const Command& cmd) {
  if (done_) return;
  Observe();  // a no-op after the caller's Observe()
  observed_ = false;
  const double w_cmd = std::isnan(cmd.w_radps) ? 0.0 : std::max(-robot_.max_w_radps, std::min(robot_.max_w_radps, cmd.w_radps));
  if (k_ > 0) sum_abs_dw_ += std::fabs(w_cmd - prev_w_cmd_) / period_s_;
  prev_w_cmd_ = w_cmd;
  if (options_.trace != nullptr) AppendTrace(cmd);

  world_.SetCommand(id_, Twist{cmd.v_mps, cmd.w_radps});
  for (int s = 0; s < substeps_ && !done_; ++s) {
    world_.Step(h_);
    const Pose2 next = world_.GetPose(id_);
    odometry_.Step(world_.GetTwist(id_), next, h_);
    res_.path_length_m += std::hypot(next.x_m - pose_.x_m, next.y_m - pose_.y_m);
    pose_ = next;
    clearance_ = static_cast<double>(world_.scene().Distance(static_cast<float>(pose_.x_m), static_cast<float>(pose_.y_m)) - radius_);
    res_.min_clearance_m = std::min(res_.min_clearance_m, clearance_);
    if (world_.HasContact(id_) || clearance_ <= 0.0) {
      res_.outcome = Outcome::kCollision;
      done_ = true;
    } else if (GoalReached(pose_)) {
      res_.outcome = Outcome::kSuccess;
      done_ = true;
    }
  }
  ++k_;
  if (!done_ && world_.time_s() >= scenario_.timeout_s - 1e-9) {
    res_.outcome = Outcome::kTimeout;
    done_ = true;
  }
}

void EpisodeStepper::AppendTrace(const Command& cmd) const {
  const Observation& obs = obs_;
  TraceRow row;
  row.time_s = obs.time_s;
  row.x_m = pose_.x_m;
  row.y_m = pose_.y_m;
  row.yaw_rad = pose_.yaw_rad;
  row.v_mps = measured_.v_mps;
  row.w_radps = measured_.w_radps;
  row.cmd_v_mps = cmd.v_mps;
  row.cmd_w_radps = cmd.w_radps;
  row.tracking_v_mps = cmd.tracking_v_mps;
  row.tracking_w_radps = cmd.tracking_w_radps;
  row.avoid_v_mps = cmd.avoid_v_mps;
  row.avoid_w_radps = cmd.avoid_w_radps;
  row.fusion = cmd.fusion;
  row.goal_distance_m = obs.goal_distance_m;
  row.goal_heading_rad = obs.goal_heading_rad;
  row.sector_left_m = obs.sector_left_m;
  row.sector_center_m = obs.sector_center_m;
  row.sector_right_m = obs.sector_right_m;
  row.obstacle_distance_m = obs.obstacle_distance_m;
  row.clearance_m = clearance_;
  row.odom_x_m = obs.odom_pose.x_m;
  row.odom_y_m = obs.odom_pose.y_m;
  row.odom_yaw_rad = obs.odom_pose.yaw_rad;
  row.carrot_x_m = cmd.carrot_x_m;
  row.carrot_y_m = cmd.carrot_y_m;
  row.input_goal_distance_m = cmd.input_goal_distance_m;
  row.input_goal_heading_rad = cmd.input_goal_heading_rad;
  row.input_sector_left_m = cmd.input_sector_left_m;
  row.input_sector_center_m = cmd.input_sector_center_m;
  row.input_sector_right_m = cmd.input_sector_right_m;
  row.input_obstacle_distance_m = cmd.input_obstacle_distance_m;
  options_.trace->push_back(row);
}

EpisodeResult EpisodeStepper::Result() const {
  EpisodeResult res = res_;
  res.time_s = world_.time_s();
  res.control_steps = k_;
  res.final_pose = pose_;
  res.final_goal_distance_m = std::hypot(pose_.x_m - scenario_.goal.x_m, pose_.y_m - scenario_.goal.y_m);
  res.mean_abs_dw_dt_radps2 = k_ > 1 ? sum_abs_dw_ / static_cast<double>(k_ - 1) : 0.0;
  // The episode stops at the tolerance circle, so the straight remainder to
  // the goal is added: a robot on the shortest path scores 1, not 1 - tol/L.
  res.path_ratio = scenario_.shortest_path_m > 0.0
                       ? (res.path_length_m + res.final_goal_distance_m) / scenario_.shortest_path_m
                       : kNaN;
  const double optimal = scenario_.shortest_path_m > 0.0 ? scenario_.shortest_path_m / robot_.max_v_mps : 0.0;
  res.barn_score = BarnScore(res.success(), res.time_s, optimal);
  return res;
}

EpisodeResult RunEpisode(const Scenario& scenario, const RobotDef& robot, const SensorDef& sensor,
                         Controller& controller, const EpisodeOptions& options) {
  EpisodeStepper episode(scenario, robot, sensor, options);
  controller.Begin(episode.info());
  while (!episode.done()) {
    const Observation& obs = episode.Observe();
    episode.Apply(controller.Act(obs));
  }
  return episode.Result();
}

std::vector<EpisodeResult> RunBatch(const std::vector<ControllerFactory>& controllers,
                                    const std::vector<Scenario>& scenarios, const RobotDef& robot,
                                    const SensorDef& sensor, const BatchOptions& options) {
  if (auto err = Validate(robot)) throw std::invalid_argument(*err);
  EpisodeOptions episode;
  episode.noise_seed = options.noise_seed;
  episode.sensor_noise = options.sensor_noise;
  episode.world = options.world;
  episode.odometry = options.odometry;
  if (auto err = Validate(episode, sensor)) throw std::invalid_argument(*err);
  if (options.threads < 0) throw std::invalid_argument("BatchOptions::threads = " + std::to_string(options.threads) + "; must be >= 0");
  for (const Scenario& s : scenarios) ValidateScenario(s);
  if (!options.noise_keys.empty() && options.noise_keys.size() != scenarios.size()) {
    throw std::invalid_argument("BatchOptions::noise_keys has " + std::to_string(options.noise_keys.size()) +
                                " keys for " + std::to_string(scenarios.size()) + " scenarios");
  }
  for (const ControllerFactory& f : controllers) {
    if (!f) throw std::invalid_argument("RunBatch: empty ControllerFactory");
  }

  const std::size_t ns = scenarios.size();
  const std::size_t total = controllers.size() * ns;
  std::vector<EpisodeResult> results(total);
  if (total == 0) return results;
  // Box2D's lazy global initialisation happens in the first World, here,
  // single-threaded.
  { World warmup(Scenario{}, options.world); }

  std::mutex mu;
  std::exception_ptr error;
  std::size_t done = 0;
  const int threads = options.threads > 0 ? options.threads : omp_get_max_threads();
  const long long n = static_cast<long long>(total);
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (long long i = 0; i < n; ++i) {
    try {
      const std::size_t c = static_cast<std::size_t>(i) / ns, s = static_cast<std::size_t>(i) % ns;
      std::unique_ptr<Controller> controller = controllers[c]();
      if (!controller) throw std::invalid_argument("RunBatch: a ControllerFactory returned null");
      EpisodeOptions eo = episode;
      eo.noise_key = options.noise_keys.empty() ? s : options.noise_keys[s];
      if (options.trace) eo.trace = options.trace(c, s);
      results[static_cast<std::size_t>(i)] = RunEpisode(scenarios[s], robot, sensor, *controller, eo);
      if (options.progress) {
        std::lock_guard<std::mutex> lock(mu);
        options.progress(++done, total);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu);
      if (!error) error = std::current_exception();
    }
  }
  if (error) std::rethrow_exception(error);
  return results;
}

}  // namespace flctune::sim
