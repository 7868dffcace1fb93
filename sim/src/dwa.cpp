#include "flctune/sim/dwa.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace flctune::sim {

namespace {

std::optional<std::string> Bad(const char* field, double value, const char* rule) {
  std::ostringstream s;
  s << "DwaOptions::" << field << " = " << value << "; " << rule;
  return s.str();
}

bool In(double x, double lo, double hi) { return x >= lo && x <= hi; }
bool InOpen(double x, double lo, double hi) { return x > lo && x <= hi; }

// ROS's VelocityIterator: `n` evenly spaced values from lo to hi, both ends
// included, with a zero inserted where the range crosses it. Writes at
// most n + 1 values to `out`; returns how many.
int Spaced(double lo, double hi, int n, double* out) {
  if (hi <= lo || n <= 1) {
    out[0] = n <= 1 ? 0.5 * (lo + hi) : lo;
    return 1;
  }
  const double step = (hi - lo) / (n - 1);
  int count = 0;
  for (int k = 0; k < n; ++k) {
    const double value = k == n - 1 ? hi : lo + k * step;
    if (count > 0 && out[count - 1] < 0.0 && value > 0.0) out[count++] = 0.0;
    out[count++] = value;
  }
  return count;
}

double Clamp(double x, double lo, double hi) { return std::min(std::max(x, lo), hi); }

double SegmentDistance(Vec2 p, Vec2 a, Vec2 b) {
  const double dx = b.x_m - a.x_m, dy = b.y_m - a.y_m;
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0.0 ? ((p.x_m - a.x_m) * dx + (p.y_m - a.y_m) * dy) / len2 : 0.0;
  t = Clamp(t, 0.0, 1.0);
  return std::hypot(p.x_m - (a.x_m + t * dx), p.y_m - (a.y_m + t * dy));
}

double Distance(Vec2 a, Vec2 b) { return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m); }

}  // namespace

std::optional<std::string> Validate(const DwaOptions& o) {
  if (!InOpen(o.sim_time_s, 0.0, 10.0)) return Bad("sim_time_s", o.sim_time_s, "must be in (0, 10]");
  if (!InOpen(o.sim_period_s, 0.0, 2.0)) return Bad("sim_period_s", o.sim_period_s, "must be in (0, 2]");
  if (!InOpen(o.sim_granularity_m, 0.0, 1.0)) return Bad("sim_granularity_m", o.sim_granularity_m, "must be in (0, 1]");
  if (!InOpen(o.angular_sim_granularity_rad, 0.0, 1.0)) {
    return Bad("angular_sim_granularity_rad", o.angular_sim_granularity_rad, "must be in (0, 1]");
  }
  if (o.vx_samples < 1 || o.vx_samples > 100) return Bad("vx_samples", o.vx_samples, "must be in [1, 100]");
  if (o.vth_samples < 1 || o.vth_samples > 200) return Bad("vth_samples", o.vth_samples, "must be in [1, 200]");
  if (!In(o.min_trans_vel_mps, 0.0, 2.0)) return Bad("min_trans_vel_mps", o.min_trans_vel_mps, "must be in [0, 2]");
  if (!In(o.min_rot_vel_radps, 0.0, 10.0)) return Bad("min_rot_vel_radps", o.min_rot_vel_radps, "must be in [0, 10]");
  if (!In(o.path_distance_bias, 0.0, 1000.0)) return Bad("path_distance_bias", o.path_distance_bias, "must be in [0, 1000]");
  if (!In(o.goal_distance_bias, 0.0, 1000.0)) return Bad("goal_distance_bias", o.goal_distance_bias, "must be in [0, 1000]");
  if (!In(o.occdist_scale, 0.0, 100.0)) return Bad("occdist_scale", o.occdist_scale, "must be in [0, 100]");
  if (!In(o.forward_point_distance_m, 0.0, 5.0)) {
    return Bad("forward_point_distance_m", o.forward_point_distance_m, "must be in [0, 5]");
  }
  if (!In(o.xy_goal_tolerance_m, 0.0, 5.0)) return Bad("xy_goal_tolerance_m", o.xy_goal_tolerance_m, "must be in [0, 5]");
  if (!In(o.footprint_padding_m, 0.0, 1.0)) return Bad("footprint_padding_m", o.footprint_padding_m, "must be in [0, 1]");
  if (!In(o.costmap_resolution_m, 0.01, 0.5)) {
    return Bad("costmap_resolution_m", o.costmap_resolution_m, "must be in [0.01, 0.5]");
  }
  if (!In(o.inflation_radius_m, 0.0, 3.0)) return Bad("inflation_radius_m", o.inflation_radius_m, "must be in [0, 3]");
  if (!In(o.cost_scaling_factor, 0.0, 100.0)) {
    return Bad("cost_scaling_factor", o.cost_scaling_factor, "must be in [0, 100]");
  }
  if (!In(o.local_costmap_m, 0.5, 20.0)) return Bad("local_costmap_m", o.local_costmap_m, "must be in [0.5, 20]");
  if (!In(o.rotate_after_s, 0.0, 60.0)) return Bad("rotate_after_s", o.rotate_after_s, "must be in [0, 60]");
  if (!InOpen(o.rotate_vel_radps, 0.0, 10.0)) return Bad("rotate_vel_radps", o.rotate_vel_radps, "must be in (0, 10]");
  return std::nullopt;
}

void DynamicWindowSamplesInto(const DwaOptions& o, const RobotDef& robot, double v_mps, double w_radps,
                              std::vector<DwaVelocity>* out) {
  out->clear();
  const double dv = robot.max_accel_mps2 * o.sim_period_s, dw = robot.max_alpha_radps2 * o.sim_period_s;
  // The window, clamped to the limits; a measured speed outside them (a
  // push) still gives a non-empty window at the nearest limit.
  const double v_hi = Clamp(v_mps + dv, 0.0, robot.max_v_mps), v_lo = Clamp(v_mps - dv, 0.0, v_hi);
  const double w_hi = Clamp(w_radps + dw, -robot.max_w_radps, robot.max_w_radps);
  const double w_lo = Clamp(w_radps - dw, -robot.max_w_radps, w_hi);
  double vs[128], ws[256];  // Validate: vx_samples <= 100, vth_samples <= 200
  const int nv = Spaced(v_lo, v_hi, o.vx_samples, vs);
  const int nw = Spaced(w_lo, w_hi, o.vth_samples, ws);
  constexpr double kEps = 1e-4;  // ROS's
  for (int i = 0; i < nv; ++i) {
    for (int j = 0; j < nw; ++j) {
      if (std::fabs(vs[i]) + kEps < o.min_trans_vel_mps && std::fabs(ws[j]) + kEps < o.min_rot_vel_radps) continue;
      out->push_back({vs[i], ws[j]});
    }
  }
}

std::vector<DwaVelocity> DynamicWindowSamples(const DwaOptions& o, const RobotDef& robot, double v_mps,
                                              double w_radps) {
  std::vector<DwaVelocity> out;
  DynamicWindowSamplesInto(o, robot, v_mps, w_radps, &out);
  return out;
}

Pose2 ArcPose(const Pose2& s, double v, double w, double t) {
  if (std::fabs(w) < 1e-9) {
    return {s.x_m + v * t * std::cos(s.yaw_rad), s.y_m + v * t * std::sin(s.yaw_rad), s.yaw_rad};
  }
  const double yaw = s.yaw_rad + w * t, r = v / w;
  return {s.x_m + r * (std::sin(yaw) - std::sin(s.yaw_rad)), s.y_m - r * (std::cos(yaw) - std::cos(s.yaw_rad)), yaw};
}

int ArcSteps(const DwaOptions& o, double v, double w) {
  const double n = std::max(std::fabs(v) * o.sim_time_s / o.sim_granularity_m,
                            std::fabs(w) * o.sim_time_s / o.angular_sim_granularity_rad);
  return std::max(1, static_cast<int>(std::ceil(n - 1e-9)));
}

std::uint8_t InflationCost(const DwaOptions& o, double robot_radius_m, double d) {
  const double inscribed = robot_radius_m + o.footprint_padding_m;
  if (d <= 0.0) return kDwaLethal;
  if (d <= inscribed) return kDwaInscribed;
  if (d > o.inflation_radius_m) return 0;
  return static_cast<std::uint8_t>((kDwaInscribed - 1) * std::exp(-o.cost_scaling_factor * (d - inscribed)));
}

// ---------------------------------------------------------------- costmap

DwaCostmap::DwaCostmap(const DwaOptions& o, double robot_radius_m, double reach_m) : res_(o.costmap_resolution_m) {
  const int inflate = static_cast<int>(std::ceil(o.inflation_radius_m / res_));
  inner_ = static_cast<int>(std::ceil(reach_m / res_)) + 1;
  half_ = inner_ + inflate;
  size_ = 2 * half_ + 1;
  cost_.assign(static_cast<std::size_t>(size_) * size_, 0);
  obstacle_.assign(cost_.size(), 0);
  for (int dy = -inflate; dy <= inflate; ++dy) {
    for (int dx = -inflate; dx <= inflate; ++dx) {
      const std::uint8_t c = InflationCost(o, robot_radius_m, res_ * std::hypot(dx, dy));
      if (c > 0) stencil_.push_back({dx, dy, c});
    }
  }
}

void DwaCostmap::Build(Vec2 centre, const std::vector<Vec2>& points) {
  cx0_ = static_cast<long>(std::floor(centre.x_m / res_));
  cy0_ = static_cast<long>(std::floor(centre.y_m / res_));
  std::fill(cost_.begin(), cost_.end(), 0);
  std::fill(obstacle_.begin(), obstacle_.end(), 0);
  for (const Vec2& p : points) {
    const long ix = static_cast<long>(std::floor(p.x_m / res_)) - cx0_ + half_;
    const long iy = static_cast<long>(std::floor(p.y_m / res_)) - cy0_ + half_;
    if (ix < 0 || iy < 0 || ix >= size_ || iy >= size_) continue;
    std::uint8_t& seen = obstacle_[static_cast<std::size_t>(iy * size_ + ix)];
    if (seen) continue;
    seen = 1;
    for (const Stamp& s : stencil_) {
      const long x = ix + s.dx, y = iy + s.dy;
      if (x < 0 || y < 0 || x >= size_ || y >= size_) continue;
      std::uint8_t& c = cost_[static_cast<std::size_t>(y * size_ + x)];
      if (s.cost > c) c = s.cost;
    }
  }
}

std::optional<std::uint8_t> DwaCostmap::Cost(double x_m, double y_m) const {
  const long dx = static_cast<long>(std::floor(x_m / res_)) - cx0_;
  const long dy = static_cast<long>(std::floor(y_m / res_)) - cy0_;
  if (dx < -inner_ || dy < -inner_ || dx > inner_ || dy > inner_) return std::nullopt;
  return cost_[static_cast<std::size_t>((dy + half_) * size_ + dx + half_)];
}

// ---------------------------------------------------------------- scoring

double PathDistance(const DwaLocalPlan& plan, Vec2 p) {
  const std::vector<Vec2>& q = plan.points;
  if (q.size() == 1) return Distance(p, q[0]);
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k + 1 < q.size(); ++k) best = std::min(best, SegmentDistance(p, q[k], q[k + 1]));
  return best;
}

double GoalDistance(const DwaLocalPlan& plan, Vec2 p) { return Distance(p, plan.local_goal()); }

DwaScore ScoreTrajectory(const DwaOptions& o, const DwaCostmap& costmap, const DwaLocalPlan& plan, const Pose2& start,
                         DwaVelocity sample) {
  DwaScore score;
  const int n = ArcSteps(o, sample.v_mps, sample.w_radps);
  const double dt = o.sim_time_s / n;
  // Points along the arc by rotating the heading vector (no sin/cos per point).
  double hx = std::cos(start.yaw_rad), hy = std::sin(start.yaw_rad);
  const double rc = std::cos(sample.w_radps * dt), rs = std::sin(sample.w_radps * dt);
  const bool straight = std::fabs(sample.w_radps) < 1e-9;
  const double r = straight ? 0.0 : sample.v_mps / sample.w_radps;
  // Centre of the turning circle: start + r (-sin, cos).
  const double cx = start.x_m - r * hy, cy = start.y_m + r * hx;
  double x = start.x_m, y = start.y_m, max_cost = 0.0;
  for (int k = 0; k <= n; ++k) {
    if (k > 0) {
      const double nx = hx * rc - hy * rs;
      hy = hx * rs + hy * rc;
      hx = nx;
      if (straight) {
        x = start.x_m + sample.v_mps * dt * k * hx;
        y = start.y_m + sample.v_mps * dt * k * hy;
      } else {
        x = cx + r * hy;
        y = cy - r * hx;
      }
    }
    const std::optional<std::uint8_t> c = costmap.Cost(x, y);
    if (!c || *c >= kDwaInscribed) return score;
    max_cost = std::max(max_cost, static_cast<double>(*c));
  }
  const Vec2 end{x, y};
  const Vec2 front{x + o.forward_point_distance_m * hx, y + o.forward_point_distance_m * hy};
  score.valid = true;
  score.obstacle_cost = max_cost;
  score.path_m = PathDistance(plan, end);
  score.goal_m = GoalDistance(plan, end);
  double path = score.path_m, goal = score.goal_m;
  if (o.forward_point_distance_m > 0.0) {
    if (plan.use_front_path) path += PathDistance(plan, front);
    goal += Distance(front, plan.front_goal);
  }
  score.total = o.path_distance_bias * path + o.goal_distance_bias * goal + o.occdist_scale * max_cost;
  return score;
}

// ---------------------------------------------------------------- controller

DwaController::DwaController(const DwaOptions& options, const RobotDef& robot)
    : options_(options),
      robot_(robot),
      costmap_((Validate(options) ? DwaOptions{} : options), robot.radius_m,
               std::min(robot.max_v_mps * options.sim_time_s, 0.5 * options.local_costmap_m)) {
  if (auto e = Validate(options)) throw std::invalid_argument(*e);
  if (auto e = Validate(robot)) throw std::invalid_argument(*e);
  points_.reserve(4096);
  plan_.points.reserve(1024);
  samples_.reserve(static_cast<std::size_t>(options.vx_samples + 1) * (options.vth_samples + 1));
}

void DwaController::Reset() { invalid_since_s_ = -1.0; }

namespace {

// The parameter t in [0, 1] where a -> b leaves the circle (c, r), given a
// inside it; 1 when b is inside too.
double ExitParameter(Vec2 a, Vec2 b, Vec2 c, double r) {
  const double dx = b.x_m - a.x_m, dy = b.y_m - a.y_m;
  const double fx = a.x_m - c.x_m, fy = a.y_m - c.y_m;
  const double A = dx * dx + dy * dy, B = 2.0 * (fx * dx + fy * dy), C = fx * fx + fy * fy - r * r;
  if (A <= 0.0 || (b.x_m - c.x_m) * (b.x_m - c.x_m) + (b.y_m - c.y_m) * (b.y_m - c.y_m) <= r * r) return 1.0;
  const double disc = std::max(0.0, B * B - 4.0 * A * C);
  return Clamp((-B + std::sqrt(disc)) / (2.0 * A), 0.0, 1.0);
}

}  // namespace

void MakeLocalPlan(const DwaOptions& o, const std::vector<Vec2>& path, Vec2 robot, Vec2 goal, DwaLocalPlan* plan) {
  plan->points.clear();
  const double half = 0.5 * o.local_costmap_m;
  Vec2 from = robot;
  std::size_t next = 0;  // the path point after `from`
  const Vec2 line[2] = {robot, goal};
  const Vec2* q = path.size() >= 2 ? path.data() : line;
  const std::size_t n = path.size() >= 2 ? path.size() : 2;
  if (path.size() >= 2) {
    // The nearest point of the polyline (the first one on ties).
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k + 1 < n; ++k) {
      const double dx = q[k + 1].x_m - q[k].x_m, dy = q[k + 1].y_m - q[k].y_m, len2 = dx * dx + dy * dy;
      const double t = len2 > 0.0 ? Clamp(((robot.x_m - q[k].x_m) * dx + (robot.y_m - q[k].y_m) * dy) / len2, 0.0, 1.0) : 0.0;
      const Vec2 p{q[k].x_m + t * dx, q[k].y_m + t * dy};
      const double d = Distance(p, robot);
      if (d < best) best = d, from = p, next = k + 1;
    }
  } else {
    next = 1;
  }
  plan->points.push_back(from);
  bool inside = Distance(from, robot) <= half;
  for (std::size_t k = next; k < n && inside; ++k) {
    const Vec2 a = plan->points.back();
    const double t = ExitParameter(a, q[k], robot, half);
    plan->points.push_back({a.x_m + t * (q[k].x_m - a.x_m), a.y_m + t * (q[k].y_m - a.y_m)});
    inside = t >= 1.0;
  }
  const bool goal_inside = inside;  // the walk reached the path's end within the window
  // ROS draws the nose to a point forward_point_distance beyond the final
  // goal (along robot -> goal), and stops aligning the nose with the path
  // once the robot is that near the goal.
  plan->front_goal = plan->local_goal();
  const double to_goal = Distance(goal, robot);
  if (goal_inside && to_goal > 0.0) {
    const double f = o.forward_point_distance_m / to_goal;
    plan->front_goal = {plan->front_goal.x_m + f * (goal.x_m - robot.x_m), plan->front_goal.y_m + f * (goal.y_m - robot.y_m)};
  }
  plan->use_front_path = to_goal > o.forward_point_distance_m;
}

Command DwaController::ActWith(const Observation& o, const PipelineView& view) {
  Command c;
  const Vec2 robot{o.odom_pose.x_m, o.odom_pose.y_m};
  if (Distance(o.goal_odom, robot) <= options_.xy_goal_tolerance_m) return c;
  if (view.memory) {
    view.memory->PointsInto(&points_);
  } else {
    points_.clear();
  }
  costmap_.Build(robot, points_);
  static const std::vector<Vec2> kNoPath;
  MakeLocalPlan(options_, view.guidance ? view.guidance->path() : kNoPath, robot, o.goal_odom, &plan_);
  const DwaLocalPlan& plan = plan_;
  DynamicWindowSamplesInto(options_, robot_, o.v_mps, o.w_radps, &samples_);
  double best = std::numeric_limits<double>::infinity();
  bool found = false;
  for (const DwaVelocity& s : samples_) {
    const DwaScore score = ScoreTrajectory(options_, costmap_, plan, o.odom_pose, s);
    if (score.valid && score.total < best) {
      best = score.total;
      c.v_mps = s.v_mps;
      c.w_radps = s.w_radps;
      found = true;
    }
  }
  if (found) {
    invalid_since_s_ = -1.0;
    return c;
  }
  if (invalid_since_s_ < 0.0) invalid_since_s_ = o.time_s;
  if (o.time_s - invalid_since_s_ >= options_.rotate_after_s) {
    // The pipeline's goal heading is the carrot's bearing (+ = left).
    c.w_radps = o.goal_heading_rad >= 0.0 ? options_.rotate_vel_radps : -options_.rotate_vel_radps;
  }
  return c;
}

ControllerFactory MakeDwaFactory(const DwaOptions& options, const PipelineOptions& pipeline, const RobotDef& robot,
                                 const SensorDef& sensor) {
  if (auto e = Validate(options)) throw std::invalid_argument(*e);
  if (auto e = Validate(robot)) throw std::invalid_argument(*e);
  if (auto e = Validate(pipeline)) throw std::invalid_argument(*e);
  if (auto e = Validate(sensor)) throw std::invalid_argument(*e);
  if (!(pipeline.perception.memory_s > 0.0)) {
    throw std::invalid_argument("the DWA builds its costmap from the obstacle memory: perception memory_s must be > 0");
  }
  return [options, pipeline, robot, sensor]() -> std::unique_ptr<Controller> {
    return std::make_unique<PipelineController>(std::make_unique<DwaController>(options, robot), pipeline, sensor);
  };
}

}  // namespace flctune::sim
