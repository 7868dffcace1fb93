// C99 text of the perception and guidance stages (export_c_stages.hpp).
// Each expression below is the C++ expression of sim/src/perception.cpp or
// sim/src/guidance.cpp on the same operands in the same order; constants the C++
// computes from the options (cosines, squared ranges, sums) are computed
// here the same way and written as exact literals, so the C computes the
// same doubles.
#include "flctune/control/export_c_stages.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace flctune::control {
namespace {

using sim::GuidanceMode;
using sim::GuidanceOptions;
using sim::PerceptionOptions;
using sim::PipelineOptions;
using sim::SensorDef;

constexpr double kPi = 3.141592653589793;

std::string L(double v) { return core::CLiteral(v); }

// For comments: a short decimal.
std::string Short(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

std::string Upper(const std::string& s) {
  std::string out = s;
  for (char& c : out) c = static_cast<char>(c >= 'a' && c <= 'z' ? c - 'a' + 'A' : c);
  return out;
}

// The C of ObstacleMemory (sim/src/perception.cpp).
void Perception(const PerceptionOptions& o, const SensorDef& sensor, const std::string& name, core::CStageCode* out) {
  const std::string up = Upper(name);
  const int n = sensor.num_rays;
  const bool memory = o.memory_s > 0.0;
  const double step = sensor.fov_rad / n;
  std::ostringstream cos_list, sin_list;
  for (int i = 0; i < n; ++i) {
    const double a = -0.5 * sensor.fov_rad + (i + 0.5) * step;  // as ObstacleMemory's constructor
    cos_list << (i ? ", " : "") << L(std::cos(a));
    sin_list << (i ? ", " : "") << L(std::sin(a));
  }
  double c = o.center_half_rad, s = o.side_outer_rad, h = o.obstacle_half_rad;
  if (!o.custom_sectors) {
    c = sensor.subsector_span_rad / 6.0;
    s = sensor.subsector_span_rad / 2.0;
    h = std::min(kPi, sensor.fov_rad / 2.0);
  }
  const double half_fov = 0.5 * sensor.fov_rad;
  const double band = o.custom_sectors ? o.obstacle_band_m : 0.0;
  std::size_t slots = 16;
  while (slots < 2 * static_cast<std::size_t>(o.capacity)) slots *= 2;

  std::ostringstream doc;
  doc << " *   perception (flctune's ObstacleMemory, sim/perception.hpp): "
      << (memory ? "an obstacle memory (hits\n *     remembered " + Short(o.memory_s) + " s within " + Short(o.memory_range_m) +
                       " m, cleared by rays that see through them) and "
                 : "no memory;\n *     ")
      << (o.custom_sectors ? "custom sectors" : "the sensor's sectors") << " from this frame's rays"
      << (memory ? " and the\n *     remembered points" : "")
      << ". It replaces the observation's four sector fields, which are\n"
      << " *     then ignored; it needs time_s, the pose and ray_m.\n";
  out->doc += doc.str();

  std::ostringstream decl;
  decl << "#include <stdint.h>\n\n#define " << up << "_NUM_RAYS " << n << "  /* ray_m[] of the observation */\n";
  if (memory) {
    decl << "#define " << up << "_MEMORY_CAPACITY " << o.capacity << "  /* remembered points; when full, new hits are dropped */\n"
         << "#define " << up << "_MEMORY_SLOTS " << slots << "\n\n"
         << "typedef struct {\n  double x_m, y_m, seen_s;\n  int32_t cx, cy;  /* deduplication cell */\n} " << name
         << "_memory_point;\n\n";
  } else {
    decl << "\n";
  }
  out->declarations += decl.str();

  if (memory) {
    out->state_fields += "  " + name + "_memory_point memory_pool[" + up + "_MEMORY_CAPACITY];\n" + "  int32_t memory_free[" + up +
                         "_MEMORY_CAPACITY];\n" + "  int32_t memory_alive[" + up + "_MEMORY_CAPACITY];\n" +
                         "  int32_t memory_slots[" + up + "_MEMORY_SLOTS];  /* cell hash -> pool index, or -1; may be stale */\n" +
                         "  int memory_free_count, memory_alive_count;\n";
    out->reset += "  state->memory_alive_count = 0;\n  state->memory_free_count = 0;\n  for (k = " + up +
                  "_MEMORY_CAPACITY - 1; k >= 0; --k) state->memory_free[state->memory_free_count++] = k;\n  for (k = 0; k < " +
                  up + "_MEMORY_SLOTS; ++k) state->memory_slots[k] = -1;\n";
  }

  std::ostringstream f;
  f << "static const double ray_cos[" << n << "] = {" << cos_list.str() << "};\n"
    << "static const double ray_sin[" << n << "] = {" << sin_list.str() << "};\n\n"
    << "/* |bearing of (x, y)| <= theta, from cos and sin of theta in (0, pi]. */\n"
    << "static int within(double x, double abs_y, double cos_t, double sin_t) { return x * sin_t - abs_y * cos_t >= 0.0; }\n\n"
    << "/* A point at (lx, ly) in the sensor frame, squared range r2, into the sector minima\n"
    << " * best[4]: left, centre, right, obstacle. */\n"
    << "static void sector_add(double best[4], double lx, double ly, double r2) {\n"
    << "  const double ay = fabs(ly);\n  int k;\n"
    << "  if (r2 < best[3] && within(lx, ay, " << L(std::cos(h)) << ", " << L(std::sin(h)) << ")"
    << (band > 0.0 ? " && (lx >= 0.0 && ay <= " + L(band) + ")" : std::string()) << ") best[3] = r2;\n"
    << "  if (within(lx, ay, " << L(std::cos(c)) << ", " << L(std::sin(c)) << ")) {\n    k = 1;\n"
    << "  } else if (within(lx, ay, " << L(std::cos(s)) << ", " << L(std::sin(s)) << ")) {\n    k = ly < 0.0 ? 2 : 0;\n"
    << "  } else {\n    return;\n  }\n  if (r2 < best[k]) best[k] = r2;\n}\n\n";
  if (memory) {
    f << "static void memory_remember(" << name << "_state* s, double x, double y, double t) {\n"
      << "  const int32_t cx = (int32_t)floor(x / " << L(o.memory_cell_m) << ");\n"
      << "  const int32_t cy = (int32_t)floor(y / " << L(o.memory_cell_m) << ");\n"
      << "  const uint32_t h = (uint32_t)cx * 73856093u ^ (uint32_t)cy * 19349663u;\n"
      << "  int32_t* slot = &s->memory_slots[(h ^ (h >> 15)) & " << (slots - 1) << "u];\n"
      << "  int32_t idx;\n"
      << "  if (*slot >= 0) { /* refresh a live point of this very cell */\n"
      << "    " << name << "_memory_point* p = &s->memory_pool[*slot];\n"
      << "    if (p->cx == cx && p->cy == cy && p->seen_s > -HUGE_VAL) {\n"
      << "      p->x_m = x;\n      p->y_m = y;\n      p->seen_s = t;\n      return;\n    }\n  }\n"
      << "  if (s->memory_free_count == 0) return; /* full: dropped */\n"
      << "  idx = s->memory_free[--s->memory_free_count];\n"
      << "  s->memory_pool[idx].x_m = x;\n  s->memory_pool[idx].y_m = y;\n  s->memory_pool[idx].seen_s = t;\n"
      << "  s->memory_pool[idx].cx = cx;\n  s->memory_pool[idx].cy = cy;\n"
      << "  s->memory_alive[s->memory_alive_count++] = idx;\n  *slot = idx;\n}\n\n";
  }
  f << "static void perceive(" << name << "_state* s, const " << name << "_observation* o, double sectors[4]) {\n"
    << "  const double ch = cos(o->yaw_rad), sh = sin(o->yaw_rad);\n"
    << "  const double ox = o->x_m + " << L(sensor.mount_x_m) << " * ch, oy = o->y_m + " << L(sensor.mount_x_m) << " * sh;\n"
    << "  const double t = o->time_s;\n"
    << "  const int n = o->ray_m != 0 ? " << n << " : 0;\n"
    << "  double best[4];\n  int i;\n"
    << "  for (i = 0; i < 4; ++i) best[i] = HUGE_VAL;\n";
  if (memory) {
    f << "  for (i = 0; i < s->memory_alive_count;) { /* forget and clear; the rest count */\n"
      << "    const int32_t idx = s->memory_alive[i];\n"
      << "    " << name << "_memory_point* p = &s->memory_pool[idx];\n"
      << "    const double dx = p->x_m - ox, dy = p->y_m - oy;\n"
      << "    const double lx = ch * dx + sh * dy, ly = -sh * dx + ch * dy;\n"
      << "    const double r2 = lx * lx + ly * ly;\n"
      << "    int forget = t - p->seen_s > " << L(o.memory_s) << " || r2 > " << L(o.memory_range_m * o.memory_range_m) << ";\n"
      << "    if (!forget && n > 0 && within(lx, fabs(ly), " << L(std::cos(std::min(half_fov, kPi))) << ", "
      << L(std::sin(std::min(half_fov, kPi))) << ")) {\n"
      << "      const double a = atan2(ly, lx);\n"
      << "      int k = (int)floor((a + " << L(half_fov) << ") / " << L(step) << ");\n"
      << "      double along, lateral;\n"
      << "      k = k < 0 ? 0 : (k >= n ? n - 1 : k);\n"
      << "      along = ray_cos[k] * lx + ray_sin[k] * ly;\n"
      << "      lateral = fabs(ray_cos[k] * ly - ray_sin[k] * lx);\n"
      << "      if (lateral <= " << L(o.clear_width_m) << ") {\n"
      << "        const double r = o->ray_m[k];\n"
      << "        if (isnan(r)) {\n"
      << "          forget = along >= " << L(o.clear_nan_beyond_m) << " && along + " << L(o.clear_margin_m)
      << " <= " << L(sensor.max_range_m) << ";\n"
      << "        } else {\n          forget = r >= along + " << L(o.clear_margin_m) << ";\n        }\n      }\n    }\n"
      << "    if (forget) {\n      p->seen_s = -HUGE_VAL;\n      s->memory_free[s->memory_free_count++] = idx;\n"
      << "      s->memory_alive[i] = s->memory_alive[--s->memory_alive_count];\n      continue;\n    }\n"
      << "    sector_add(best, lx, ly, r2);\n    ++i;\n  }\n";
  } else {
    f << "  (void)s;\n  (void)ch;\n  (void)sh;\n  (void)ox;\n  (void)oy;\n  (void)t;\n";
  }
  f << "  for (i = 0; i < n; ++i) { /* this frame's hits count" << (memory ? ", and are remembered" : "") << " */\n"
    << "    const double r = o->ray_m[i];\n"
    << "    if (isnan(r)) continue;\n"
    << "    sector_add(best, r * ray_cos[i], r * ray_sin[i], r * r);\n";
  if (memory) {
    f << "    {\n      const double dx = ch * ray_cos[i] - sh * ray_sin[i], dy = sh * ray_cos[i] + ch * ray_sin[i];\n"
      << "      memory_remember(s, ox + r * dx, oy + r * dy, t);\n    }\n";
  }
  f << "  }\n  for (i = 0; i < 4; ++i) sectors[i] = best[i] < HUGE_VAL ? sqrt(best[i]) : NAN;\n}\n\n";
  out->functions += f.str();
  out->step += "  {\n    double sectors[4];\n    perceive(state, observation, sectors);\n"
               "    in.sector_left_m = sectors[0];\n    in.sector_center_m = sectors[1];\n"
               "    in.sector_right_m = sectors[2];\n    in.obstacle_distance_m = sectors[3];\n  }\n";
}

// The C of Guidance::Update's path following (sim/src/guidance.cpp).
void Guide(const GuidanceOptions& g, const std::string& name, core::CStageCode* out) {
  const std::string up = Upper(name);
  out->doc += std::string(" *   guidance (\"") + ToString(g.mode) +
              "\" in flctune, sim/guidance.hpp): follows the path given with the\n"
              " *     observation (plan_xy; the C code does not plan): goal_heading := the bearing of the carrot " +
              Short(g.lookahead_m) +
              " m\n"
              " *     along the path beyond the path point nearest the robot, goal_distance := the path length\n"
              " *     left from there. Without a path (none yet, an empty one, or more than " +
              up +
              "_PLAN_CAPACITY\n"
              " *     points) the observation's goal fields are used as they are.\n";
  out->declarations += "#define " + up + "_PLAN_CAPACITY " + std::to_string(kCPlanCapacity) +
                       "  /* points of the path followed; longer plans count as none */\n\n";
  out->state_fields += "  double path_x_m[" + up + "_PLAN_CAPACITY], path_y_m[" + up + "_PLAN_CAPACITY];\n" +
                       "  double path_remaining_m[" + up + "_PLAN_CAPACITY];  /* path length from point k to the goal */\n" +
                       "  int path_count;              /* 0: no path (the goal fallback) */\n" +
                       "  int path_progress;           /* index of the nearest path segment */\n" +
                       "  unsigned long path_version;  /* the plan_version followed (0: none) */\n" +
                       "  int plan_too_long;           /* the last plan had more than " + up + "_PLAN_CAPACITY points */\n" +
                       "  double carrot_x_m, carrot_y_m;  /* the last step's carrot, odometry frame; NaN without a path */\n";
  out->reset += "  state->path_count = 0;\n  state->path_progress = 0;\n  state->path_version = 0;\n"
                "  state->plan_too_long = 0;\n  state->carrot_x_m = NAN;\n  state->carrot_y_m = NAN;\n";
  std::ostringstream f;
  f << "static double wrap_pi(double a) {\n  a = fmod(a + " << L(kPi) << ", " << L(2.0 * kPi) << ");\n  if (a <= 0.0) a += "
    << L(2.0 * kPi) << ";\n  return a - " << L(kPi) << ";\n}\n\n"
    << "/* A new plan: its finite points, extended to the goal, and the path length left from each. */\n"
    << "static void adopt_plan(" << name << "_state* s, const " << name << "_observation* o) {\n"
    << "  int k, n = 0;\n"
    << "  s->path_version = o->plan_version;\n  s->path_progress = 0;\n  s->path_count = 0;\n  s->plan_too_long = 0;\n"
    << "  for (k = 0; o->plan_xy != 0 && k < o->plan_count; ++k) {\n"
    << "    const double x = o->plan_xy[2 * k], y = o->plan_xy[2 * k + 1];\n"
    << "    if (!isfinite(x) || !isfinite(y)) continue;\n"
    << "    if (n == " << up << "_PLAN_CAPACITY) {\n      s->plan_too_long = 1;\n      return;\n    }\n"
    << "    s->path_x_m[n] = x;\n    s->path_y_m[n] = y;\n    ++n;\n  }\n"
    << "  if (n > 0 && hypot(s->path_x_m[n - 1] - o->goal_x_m, s->path_y_m[n - 1] - o->goal_y_m) > " << L(1e-6) << ") {\n"
    << "    if (n == " << up << "_PLAN_CAPACITY) {\n      s->plan_too_long = 1;\n      return;\n    }\n"
    << "    s->path_x_m[n] = o->goal_x_m;\n    s->path_y_m[n] = o->goal_y_m;\n    ++n;\n  }\n"
    << "  if (n < 2) return;\n"
    << "  s->path_remaining_m[n - 1] = 0.0;\n"
    << "  for (k = n - 1; k-- > 0;) {\n"
    << "    s->path_remaining_m[k] = s->path_remaining_m[k + 1] + hypot(s->path_x_m[k + 1] - s->path_x_m[k],\n"
    << "                                                                s->path_y_m[k + 1] - s->path_y_m[k]);\n  }\n"
    << "  s->path_count = n;\n}\n\n"
    << "static void guide(" << name << "_state* s, const " << name << "_observation* o, double* distance, double* heading) {\n"
    << "  const double* X = s->path_x_m;\n  const double* Y = s->path_y_m;\n  const double* R = s->path_remaining_m;\n"
    << "  const double px = o->x_m, py = o->y_m;\n"
    << "  int seg = 0, k;\n  double u = 0.0, dev = HUGE_VAL, rem, left, cx, cy;\n"
    << "  if (o->plan_version != s->path_version) adopt_plan(s, o);\n"
    << "  s->carrot_x_m = NAN;\n  s->carrot_y_m = NAN;\n"
    << "  if (s->path_count == 0) return; /* the goal fallback */\n"
    << "  for (k = s->path_progress; k + 1 < s->path_count; ++k) { /* the nearest point ahead */\n"
    << "    const double ex = X[k + 1] - X[k], ey = Y[k + 1] - Y[k];\n"
    << "    const double len2 = ex * ex + ey * ey;\n"
    << "    double f = len2 > 0.0 ? ((px - X[k]) * ex + (py - Y[k]) * ey) / len2 : 0.0, d;\n"
    << "    f = std_max(0.0, std_min(1.0, f));\n"
    << "    d = hypot(X[k] + f * ex - px, Y[k] + f * ey - py);\n"
    << "    if (d < dev) {\n      dev = d;\n      seg = k;\n      u = f;\n    }\n"
    << "    if (R[s->path_progress] - R[k + 1] > " << L(g.replan_distance_m + g.lookahead_m + 3.0) << ") break;\n  }\n"
    << "  s->path_progress = seg;\n"
    << "  rem = R[seg + 1] + (1.0 - u) * (R[seg] - R[seg + 1]);\n"
    << "  left = " << L(g.lookahead_m) << ";\n"
    << "  cx = X[seg] + u * (X[seg + 1] - X[seg]);\n  cy = Y[seg] + u * (Y[seg + 1] - Y[seg]);\n"
    << "  for (k = seg + 1; k < s->path_count; ++k) { /* the carrot */\n"
    << "    const double d = hypot(X[k] - cx, Y[k] - cy);\n"
    << "    if (d >= left) {\n      const double f = left / d;\n      cx = cx + f * (X[k] - cx);\n      cy = cy + f * (Y[k] - cy);\n"
    << "      left = 0.0;\n      break;\n    }\n"
    << "    left -= d;\n    cx = X[k];\n    cy = Y[k];\n  }\n"
    << "  s->carrot_x_m = cx;\n  s->carrot_y_m = cy;\n"
    << "  *distance = rem;\n  *heading = wrap_pi(atan2(cy - py, cx - px) - o->yaw_rad);\n}\n\n";
  out->functions += f.str();
  out->step += "  guide(state, observation, &in.goal_distance_m, &in.goal_heading_rad);\n";
}

}  // namespace

core::CStageCode PipelineCStages(const PipelineOptions& options, const SensorDef& sensor, const std::string& name) {
  if (auto e = Validate(options)) throw std::invalid_argument(*e);
  if (auto e = Validate(sensor)) throw std::invalid_argument(*e);
  core::CStageCode code;
  if (options.identity()) return code;
  code.observation_fields =
      "  /* The stages' inputs. */\n"
      "  double time_s;               /* since the episode start [s] */\n"
      "  double x_m, y_m, yaw_rad;    /* the base's pose in the odometry frame [m, m, rad] */\n";
  if (!options.perception.identity()) {
    code.observation_fields += "  const double* ray_m;         /* " + Upper(name) +
                               "_NUM_RAYS ranges [m] from the sensor origin, rightmost first;\n"
                               "                                  NaN = invalid; a null pointer: no frame */\n";
  }
  if (options.guidance.mode != GuidanceMode::kGoal) {
    code.observation_fields +=
        "  double goal_x_m, goal_y_m;   /* the goal in the odometry frame [m] */\n"
        "  const double* plan_xy;       /* the path to follow: x0, y0, x1, y1, ... (odometry frame, robot to goal) */\n"
        "  int plan_count;              /* its points */\n"
        "  unsigned long plan_version;  /* change it whenever the path changes; 0: no path yet */\n";
  }
  if (!options.perception.identity()) Perception(options.perception, sensor, name, &code);
  if (options.guidance.mode != GuidanceMode::kGoal) Guide(options.guidance, name, &code);
  return code;
}

}  // namespace flctune::control
