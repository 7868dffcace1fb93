#include "flctune/sim/guidance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "flctune/sim/grid.hpp"

namespace flctune::sim {
namespace {

constexpr double kPi = 3.141592653589793;
constexpr std::uint8_t kObstacleHits = 2;  // hits that make an observed obstacle
constexpr std::uint8_t kMaxHits = 6;
constexpr std::uint32_t kSmoothCostFloor = 100;  // see Smooth()

double WrapPi(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

std::string Bad(const char* field, double value, const char* rule) {
  std::ostringstream os;
  os << "GuidanceOptions::" << field << " = " << value << "; " << rule;
  return os.str();
}

bool SamePlanner(const PlannerOptions& a, const PlannerOptions& b) {
  return a.resolution_m == b.resolution_m && a.robot_radius_m == b.robot_radius_m && a.margin_m == b.margin_m &&
         a.cost_radius_m == b.cost_radius_m && a.cost_weight == b.cost_weight &&
         a.heuristic_weight == b.heuristic_weight && a.escape_m == b.escape_m;
}

// Visits the cells of the segment a -> b in order (Amanatides & Woo), calling
// f(ix, iy); stops early when f returns false. Returns false if stopped.
template <class F>
bool TraverseCells(const CostLayer& g, Vec2 a, Vec2 b, F&& f) {
  const double res = g.resolution_m();
  const double ax = (a.x_m - g.origin().x_m) / res, ay = (a.y_m - g.origin().y_m) / res;
  const double bx = (b.x_m - g.origin().x_m) / res, by = (b.y_m - g.origin().y_m) / res;
  int ix = static_cast<int>(std::floor(ax)), iy = static_cast<int>(std::floor(ay));
  const int ex = static_cast<int>(std::floor(bx)), ey = static_cast<int>(std::floor(by));
  const double dx = bx - ax, dy = by - ay;
  const int sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
  const double inf = std::numeric_limits<double>::infinity();
  const double tdx = dx != 0.0 ? std::fabs(1.0 / dx) : inf, tdy = dy != 0.0 ? std::fabs(1.0 / dy) : inf;
  double tx = dx != 0.0 ? (sx > 0 ? (ix + 1 - ax) : (ax - ix)) * tdx : inf;
  double ty = dy != 0.0 ? (sy > 0 ? (iy + 1 - ay) : (ay - iy)) * tdy : inf;
  const int steps = std::abs(ex - ix) + std::abs(ey - iy);
  for (int k = 0; k <= steps; ++k) {
    if (!f(ix, iy)) return false;
    if (tx < ty) {
      tx += tdx;
      ix += sx;
    } else {
      ty += tdy;
      iy += sy;
    }
  }
  return true;
}

}  // namespace

const char* ToString(GuidanceMode m) {
  switch (m) {
    case GuidanceMode::kGoal: return "goal";
    case GuidanceMode::kMap: return "map";
    case GuidanceMode::kOnline: return "online";
  }
  return "goal";
}

GuidanceMode GuidanceModeFromString(const std::string& name) {
  if (name == "goal") return GuidanceMode::kGoal;
  if (name == "map") return GuidanceMode::kMap;
  if (name == "online") return GuidanceMode::kOnline;
  throw std::invalid_argument("unknown guidance mode '" + name + "' (expected \"goal\", \"map\" or \"online\")");
}

std::optional<std::string> Validate(const GuidanceOptions& o) {
  if (!(o.lookahead_m > 0.0 && o.lookahead_m <= 10.0)) return Bad("lookahead_m", o.lookahead_m, "must be in (0, 10]");
  if (auto e = Validate(o.planner)) return "GuidanceOptions::planner: " + *e;
  if (!(o.update_period_s >= 0.0 && o.update_period_s <= 10.0)) {
    return Bad("update_period_s", o.update_period_s, "must be in [0, 10]");
  }
  if (!(o.replan_distance_m > 0.0 && std::isfinite(o.replan_distance_m))) {
    return Bad("replan_distance_m", o.replan_distance_m, "must be finite and > 0");
  }
  if (!(o.replan_lookahead_m >= 0.0 && std::isfinite(o.replan_lookahead_m))) {
    return Bad("replan_lookahead_m", o.replan_lookahead_m, "must be finite and >= 0");
  }
  if (!(o.min_replan_interval_s >= 0.0 && o.min_replan_interval_s <= 60.0)) {
    return Bad("min_replan_interval_s", o.min_replan_interval_s, "must be in [0, 60]");
  }
  if (!(o.stuck_s > 0.0 && std::isfinite(o.stuck_s))) return Bad("stuck_s", o.stuck_s, "must be finite and > 0");
  if (!(o.online_margin_m >= 0.5 && o.online_margin_m <= 100.0)) {
    return Bad("online_margin_m", o.online_margin_m, "must be in [0.5, 100]");
  }
  if (!(o.clear_nan_beyond_m >= 0.0 && std::isfinite(o.clear_nan_beyond_m))) {
    return Bad("clear_nan_beyond_m", o.clear_nan_beyond_m, "must be finite and >= 0");
  }
  return std::nullopt;
}

namespace {

// The prior map of a scenario: its static layer and the plan from its start.
// The one definition, for the cache and for a scenario without one, so an
// episode does not depend on whether its scenario carries a cache.
// String pulling: drops a point when the straight segment that skips it
// stays on non-lethal cells no costlier than the path it replaces (or than a
// floor that lets open-space staircases straighten). So paths keep the
// costmap's distance from obstacles but lose the 8-connected zigzag.
void SmoothPath(const CostLayer& layer, const CostLayer* extra, std::vector<Vec2>* points) {
  const CostLayer* base = &layer;
  std::vector<Vec2>& p = *points;
  if (p.size() < 3) return;
  const auto cost_at = [&](Vec2 q) -> std::uint32_t {
    const int ix = base->CellX(q.x_m), iy = base->CellY(q.y_m);
    if (!base->Inside(ix, iy)) return 1000;
    const std::size_t i = base->Index(ix, iy);
    return LethalCell(*base, extra, i) ? 1000u : CellCost(*base, extra, i);
  };
  std::size_t out = 1, anchor = 0;
  std::uint32_t limit = std::max(kSmoothCostFloor, cost_at(p[0]));
  for (std::size_t k = 1; k < p.size(); ++k) {
    limit = std::max(limit, std::min<std::uint32_t>(253, cost_at(p[k])));
    if (k + 1 < p.size()) {
      const Vec2 a = p[anchor], b = p[k + 1];
      const std::uint32_t lim = std::max(limit, std::min<std::uint32_t>(253, cost_at(p[k + 1])));
      const bool clear = TraverseCells(*base, a, b, [&](int ix, int iy) {
        if (!base->Inside(ix, iy)) return false;
        const std::size_t i = base->Index(ix, iy);
        if (LethalCell(*base, extra, i)) {
          // The start may sit in a lethal cell (escape); tolerate its own cell.
          return ix == base->CellX(p[0].x_m) && iy == base->CellY(p[0].y_m);
        }
        return CellCost(*base, extra, i) <= lim;
      });
      if (clear) continue;  // p[k] is skipped
    }
    p[out++] = p[k];
    anchor = k;
    limit = std::max(kSmoothCostFloor, std::min<std::uint32_t>(253, cost_at(p[k])));
  }
  p.resize(out);
}

std::shared_ptr<const PriorMap> BuildPriorMap(const Scenario& scenario, const PlannerOptions& options) {
  auto map = std::make_shared<PriorMap>();
  map->layer = CostLayer::FromScenario(scenario, options);
  Planner planner;
  map->initial = planner.Plan(map->layer, nullptr, {scenario.start.x_m, scenario.start.y_m}, scenario.goal);
  if (map->initial.found) {  // smoothed as every replan is
    SmoothPath(map->layer, nullptr, &map->initial.points);
    map->initial.length_m = 0.0;
    for (std::size_t k = 1; k < map->initial.points.size(); ++k) {
      map->initial.length_m += std::hypot(map->initial.points[k].x_m - map->initial.points[k - 1].x_m,
                                          map->initial.points[k].y_m - map->initial.points[k - 1].y_m);
    }
  }
  return map;
}

}  // namespace

std::shared_ptr<const PriorMap> PriorMapCache::Get(const Scenario& scenario, const PlannerOptions& options) {
  std::shared_ptr<Entry> entry;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (const auto& e : entries_) {
      if (SamePlanner(e->options, options)) entry = e;
    }
    if (!entry) {
      entry = std::make_shared<Entry>();
      entry->options = options;
      entries_.push_back(entry);
    }
  }
  std::call_once(entry->once, [&] { entry->map = BuildPriorMap(scenario, options); });
  return entry->map;
}

void AttachPriorMapCaches(std::vector<Scenario>& scenarios) {
  for (Scenario& s : scenarios) {
    if (!s.prior_maps) s.prior_maps = std::make_shared<PriorMapCache>();
  }
}

std::optional<std::string> CheckGuidance(const Scenario& s, const GuidanceOptions& o) {
  if (o.mode == GuidanceMode::kGoal) return std::nullopt;
  if (o.mode == GuidanceMode::kMap && !s.map_known) {
    return "scenario '" + s.name + "' comes without a map (" + s.source +
           "), so guidance mode \"map\" cannot plan on it; use \"online\"";
  }
  const double r = o.planner.robot_radius_m;
  const auto check = [&](const char* what, Vec2 p) -> std::optional<std::string> {
    const double c = StaticClearance(s.obstacles, p);
    if (c < r) {
      std::ostringstream os;
      os << "scenario '" << s.name << "': the " << what << " (" << p.x_m << ", " << p.y_m
         << ") is inside an obstacle or closer to one than the robot radius " << r << " m (clearance " << c
         << " m); move it into free space";
      return os.str();
    }
    return std::nullopt;
  };
  if (auto e = check("start", {s.start.x_m, s.start.y_m})) return e;
  return check("goal", s.goal);
}

Guidance::Guidance(const GuidanceOptions& options, const SensorDef& sensor) : options_(options), sensor_(sensor) {
  if (auto e = Validate(options)) throw std::invalid_argument(*e);
  if (auto e = Validate(sensor)) throw std::invalid_argument(*e);
  for (int i = 0; i < sensor.num_rays; ++i) {
    const double a = -0.5 * sensor.fov_rad + (i + 0.5) * sensor.fov_rad / sensor.num_rays;  // as RangeSensor
    ray_cos_.push_back(std::cos(a));
    ray_sin_.push_back(std::sin(a));
  }
}

void Guidance::Begin(const EpisodeInfo& info) {
  goal_ = info.goal_odom;
  path_.found = false;
  path_.points.clear();
  remaining_.clear();
  first_path_.clear();
  progress_ = 0;
  plans_ = 0;
  last_plan_s_ = last_update_s_ = -1e300;
  best_remaining_m_ = std::numeric_limits<double>::infinity();
  best_remaining_s_ = 0.0;
  new_obstacle_ = false;
  prior_.reset();
  outside_plan_ = false;
  plan_version_ = 0;
  if (options_.mode == GuidanceMode::kGoal) return;

  const PlannerOptions& po = options_.planner;
  if (options_.mode == GuidanceMode::kMap) {
    if (info.scenario == nullptr || !info.scenario->map_known) {  // nothing to plan on: an outside path, or the goal
      outside_plan_ = true;
      observed_ = CostLayer();
      hits_.clear();
      return;
    }
    const Scenario& sc = *info.scenario;
    prior_ = sc.prior_maps ? sc.prior_maps->Get(sc, po) : BuildPriorMap(sc, po);
    const CostLayer& L = prior_->layer;
    if (options_.observe_in_map_mode) {
      if (observed_.width() == L.width() && observed_.height() == L.height() && observed_.origin().x_m == L.origin().x_m &&
          observed_.origin().y_m == L.origin().y_m && SamePlanner(observed_.options(), po)) {
        observed_.Clear();
      } else {
        observed_ = CostLayer(L.origin(), L.width(), L.height(), po);
      }
    } else {
      observed_ = CostLayer();
    }
    planner_.Reserve(L);
    const bool from_start = info.start.x_m == sc.start.x_m && info.start.y_m == sc.start.y_m &&
                            info.goal_odom.x_m == sc.goal.x_m && info.goal_odom.y_m == sc.goal.y_m;
    if (from_start && prior_->initial.found) {
      path_ = prior_->initial;  // the shared plan
    }
  } else {  // online: a grid over start and goal, nothing known
    const double m = options_.online_margin_m, res = po.resolution_m;
    const Vec2 lo{std::min(info.start.x_m, goal_.x_m) - m, std::min(info.start.y_m, goal_.y_m) - m};
    const double w = std::fabs(info.start.x_m - goal_.x_m) + 2 * m, h = std::fabs(info.start.y_m - goal_.y_m) + 2 * m;
    observed_ = CostLayer(lo, static_cast<int>(std::ceil(w / res)), static_cast<int>(std::ceil(h / res)), po);
    planner_.Reserve(observed_);
  }
  hits_.assign(observed_.width() > 0 ? static_cast<std::size_t>(observed_.width()) * observed_.height() : 0, 0);
  // Paths are string-pulled to a few points; a raw A* path has at most a few
  // times (width + height) points on an open grid. Reserved here so that
  // replanning does not allocate per step (a maze can still grow them once).
  const std::size_t capacity = static_cast<std::size_t>(observed_.width() + observed_.height()) * 4 + 16;
  path_.points.reserve(capacity);
  remaining_.reserve(capacity);
  first_path_.reserve(capacity);
  if (path_.found) {
    first_path_ = path_.points;
    SetRemaining();
  }
}

void Guidance::SetRemaining() {
  const std::vector<Vec2>& p = path_.points;
  remaining_.assign(p.size(), 0.0);
  if (p.empty()) return;
  for (std::size_t k = p.size() - 1; k-- > 0;) {
    remaining_[k] = remaining_[k + 1] + std::hypot(p[k + 1].x_m - p[k].x_m, p[k + 1].y_m - p[k].y_m);
  }
}

void Guidance::AdoptOutsidePlan(const Observation& o) {
  plan_version_ = o.plan_version;
  ++plans_;
  std::vector<Vec2>& p = path_.points;
  p.clear();
  for (int k = 0; o.plan_m != nullptr && k < o.num_plan_points; ++k) {
    const Vec2 q = o.plan_m[k];
    if (std::isfinite(q.x_m) && std::isfinite(q.y_m)) p.push_back(q);  // the node refuses such paths; never trust one
  }
  if (!p.empty() && std::hypot(p.back().x_m - goal_.x_m, p.back().y_m - goal_.y_m) > 1e-6) p.push_back(goal_);
  path_.found = p.size() >= 2;
  progress_ = 0;
  best_remaining_m_ = std::numeric_limits<double>::infinity();
  best_remaining_s_ = o.time_s;
  if (!path_.found) {
    p.clear();
    return;
  }
  SetRemaining();
  path_.length_m = remaining_[0];
  if (first_path_.empty()) first_path_.assign(p.begin(), p.end());
}

void Guidance::ResetCell(int ix, int iy, int delta) {
  if (!observed_.Inside(ix, iy)) return;
  const std::size_t i = observed_.Index(ix, iy);
  if (prior_ && prior_->layer.obstacle(i)) return;  // already on the map
  std::uint8_t& h = hits_[i];
  const bool was = h >= kObstacleHits;
  const int v = std::max(0, std::min<int>(kMaxHits, h + delta));
  h = static_cast<std::uint8_t>(v);
  const bool is = h >= kObstacleHits;
  if (is && !was) {
    observed_.AddObstacle(ix, iy);
    new_obstacle_ = true;
  } else if (was && !is) {
    observed_.RemoveObstacle(ix, iy);
  }
}

void Guidance::Observe(const Observation& o) {
  if (observed_.width() == 0 || o.ray_m == nullptr) return;
  const double yaw = o.odom_pose.yaw_rad, ch = std::cos(yaw), sh = std::sin(yaw);
  const Vec2 origin{o.odom_pose.x_m + sensor_.mount_x_m * ch, o.odom_pose.y_m + sensor_.mount_x_m * sh};
  const double res = observed_.resolution_m();
  const int n = std::min(o.num_rays, static_cast<int>(ray_cos_.size()));
  for (int i = 0; i < n; ++i) {
    const double dx = ch * ray_cos_[i] - sh * ray_sin_[i], dy = sh * ray_cos_[i] + ch * ray_sin_[i];
    const double r = o.ray_m[i];
    const bool hit = !std::isnan(r);
    const double from = hit ? 0.0 : options_.clear_nan_beyond_m;
    const double to = hit ? r - 0.5 * res : sensor_.max_range_m;
    if (to > from) {
      const Vec2 a{origin.x_m + from * dx, origin.y_m + from * dy}, b{origin.x_m + to * dx, origin.y_m + to * dy};
      const int hx = hit ? observed_.CellX(origin.x_m + r * dx) : -1, hy = hit ? observed_.CellY(origin.y_m + r * dy) : -1;
      TraverseCells(observed_, a, b, [&](int ix, int iy) {
        if (ix != hx || iy != hy) ResetCell(ix, iy, -1);
        return true;
      });
    }
    if (hit) ResetCell(observed_.CellX(origin.x_m + r * dx), observed_.CellY(origin.y_m + r * dy), +2);
  }
}

void Guidance::Replan(Vec2 from, double t) {
  last_plan_s_ = t;
  ++plans_;
  const CostLayer* base = prior_ ? &prior_->layer : &observed_;
  const CostLayer* extra = prior_ && observed_.width() > 0 ? &observed_ : nullptr;
  planner_.PlanInto(*base, extra, from, goal_, &path_);
  progress_ = 0;
  best_remaining_m_ = std::numeric_limits<double>::infinity();
  best_remaining_s_ = t;
  if (!path_.found) return;

  SmoothPath(*base, extra, &path_.points);
  SetRemaining();
  path_.length_m = remaining_[0];
  if (first_path_.empty()) first_path_.assign(path_.points.begin(), path_.points.end());
}

GuidanceOutput Guidance::Update(const Observation& o) {
  GuidanceOutput out;
  out.goal_distance_m = o.goal_distance_m;
  out.goal_heading_rad = o.goal_heading_rad;
  if (options_.mode == GuidanceMode::kGoal) return out;

  const double t = o.time_s;
  const Vec2 pos{o.odom_pose.x_m, o.odom_pose.y_m};
  if (outside_plan_ && o.plan_version != plan_version_) AdoptOutsidePlan(o);
  if (t - last_update_s_ >= options_.update_period_s - 1e-9) {
    Observe(o);
    last_update_s_ = t;
  }

  // Nearest point of the path ahead (segments from progress_ on, up to the
  // replan look-ahead past the nearest one), as segment index and fraction.
  std::size_t seg = 0;
  double u = 0.0, dev = std::numeric_limits<double>::infinity();
  const auto project = [&] {
    const std::vector<Vec2>& p = path_.points;
    dev = std::numeric_limits<double>::infinity();
    for (std::size_t k = progress_; k + 1 < p.size(); ++k) {
      const double ex = p[k + 1].x_m - p[k].x_m, ey = p[k + 1].y_m - p[k].y_m;
      const double len2 = ex * ex + ey * ey;
      double f = len2 > 0.0 ? ((pos.x_m - p[k].x_m) * ex + (pos.y_m - p[k].y_m) * ey) / len2 : 0.0;
      f = std::max(0.0, std::min(1.0, f));
      const double d = std::hypot(p[k].x_m + f * ex - pos.x_m, p[k].y_m + f * ey - pos.y_m);
      if (d < dev) dev = d, seg = k, u = f;
      if (remaining_[progress_] - remaining_[k + 1] > options_.replan_distance_m + options_.lookahead_m + 3.0) break;
    }
  };

  // Path length from the projection (seg, u) to the goal.
  const auto remaining_at = [&] { return remaining_[seg + 1] + (1.0 - u) * (remaining_[seg] - remaining_[seg + 1]); };

  bool need = !path_.found;
  if (path_.found) {
    project();
    progress_ = seg;
    const double rem = remaining_at();
    if (rem < best_remaining_m_ - 0.2) {
      best_remaining_m_ = rem;
      best_remaining_s_ = t;
    }
    need = dev > options_.replan_distance_m || t - best_remaining_s_ > options_.stuck_s;
    if (!need && new_obstacle_) {  // is the path ahead blocked now?
      const CostLayer* base = prior_ ? &prior_->layer : &observed_;
      const CostLayer* extra = prior_ && observed_.width() > 0 ? &observed_ : nullptr;
      const double horizon = rem - options_.replan_lookahead_m;
      const Vec2 from{path_.points[seg].x_m + u * (path_.points[seg + 1].x_m - path_.points[seg].x_m),
                      path_.points[seg].y_m + u * (path_.points[seg + 1].y_m - path_.points[seg].y_m)};
      Vec2 a = from;
      // Cells within escape_m of the robot do not count: a robot squeezing
      // past an obstacle sits in lethal cells without being blocked.
      const int rx = base->CellX(pos.x_m), ry = base->CellY(pos.y_m);
      const int escape = static_cast<int>(std::ceil(options_.planner.escape_m / options_.planner.resolution_m));
      for (std::size_t k = seg + 1; k < path_.points.size() && !need; ++k) {
        const Vec2 b = path_.points[k];
        need = !TraverseCells(*base, a, b, [&](int ix, int iy) {
          if (!base->Inside(ix, iy) || (std::abs(ix - rx) <= escape && std::abs(iy - ry) <= escape)) return true;
          const std::size_t i = base->Index(ix, iy);
          return !LethalCell(*base, extra, i);
        });
        if (remaining_[k] < horizon) break;
        a = b;
      }
    }
  }
  new_obstacle_ = false;
  if (outside_plan_) need = false;  // the outside planner replans
  if (need && t - last_plan_s_ >= options_.min_replan_interval_s - 1e-9) {
    Replan(pos, t);
    if (path_.found) {
      project();
      progress_ = seg;
    }
  }
  if (!path_.found) return out;  // the goal fallback

  // The carrot: lookahead_m along the path from the nearest point.
  const std::vector<Vec2>& p = path_.points;
  const double rem = remaining_at();
  double left = options_.lookahead_m;
  Vec2 c{p[seg].x_m + u * (p[seg + 1].x_m - p[seg].x_m), p[seg].y_m + u * (p[seg + 1].y_m - p[seg].y_m)};
  for (std::size_t k = seg + 1; k < p.size(); ++k) {
    const double d = std::hypot(p[k].x_m - c.x_m, p[k].y_m - c.y_m);
    if (d >= left) {
      const double f = left / d;
      c = {c.x_m + f * (p[k].x_m - c.x_m), c.y_m + f * (p[k].y_m - c.y_m)};
      left = 0.0;
      break;
    }
    left -= d;
    c = p[k];
  }
  out.carrot = c;
  out.has_carrot = true;
  out.goal_distance_m = rem;
  out.goal_heading_rad = WrapPi(std::atan2(c.y_m - pos.y_m, c.x_m - pos.x_m) - o.odom_pose.yaw_rad);
  return out;
}

}  // namespace flctune::sim
