// Seeded scenario generators (generators.hpp).
#include "flctune/sim/generators.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "flctune/base/random.hpp"
#include "flctune/sim/map_import.hpp"

namespace flctune::sim {
namespace {

constexpr double kPi = 3.141592653589793;
enum GeneratorKind : std::uint64_t { kRoomKind = 1, kCorridorKind = 2, kDynamicKind = 3 };

// Collects the first broken rule, Ceres-style: "Struct::field = value; rule".
class Checker {
 public:
  explicit Checker(std::string prefix) : prefix_(std::move(prefix)) {}
  template <typename T>
  void Range(const char* field, T value, T lo, T hi, const char* rule = nullptr) {
    if (error_ || (value >= lo && value <= hi)) return;  // NaN fails both comparisons
    std::ostringstream m;
    m << prefix_ << "::" << field << " = " << value << "; ";
    if (rule != nullptr) m << rule;
    else m << "must be in [" << lo << ", " << hi << "]";
    error_ = m.str();
  }
  void Rule(bool ok, const char* field, double value, const std::string& rule) {
    if (error_ || ok) return;
    std::ostringstream m;
    m << prefix_ << "::" << field << " = " << value << "; " << rule;
    error_ = m.str();
  }
  void Merge(const std::optional<std::string>& other) {
    if (!error_ && other) error_ = prefix_ + "." + *other;
  }
  std::optional<std::string> error_;

 private:
  std::string prefix_;
};

std::optional<std::string> ValidateCommon(const GeneratorCommon& c) {
  Checker k("GeneratorCommon");
  k.Merge(Validate(c.grid));
  k.Range("max_attempts", c.max_attempts, 1, 10000);
  k.Rule(c.goal_tolerance_m > 0.0 && std::isfinite(c.goal_tolerance_m), "goal_tolerance_m", c.goal_tolerance_m,
         "must be finite and > 0");
  k.Rule(c.timeout_s > 0.0 && std::isfinite(c.timeout_s), "timeout_s", c.timeout_s, "must be finite and > 0");
  k.Range("start_goal_clearance_m", c.start_goal_clearance_m, 0.0, 10.0);
  return k.error_;
}

Obstacle Box(double x, double y, double hw, double hh, double yaw = 0.0) {
  Obstacle o;
  o.shape = Obstacle::Shape::kBox;
  o.pose = {x, y, yaw};
  o.half_width_m = hw;
  o.half_height_m = hh;
  return o;
}

Obstacle Circle(double x, double y, double r) {
  Obstacle o;
  o.shape = Obstacle::Shape::kCircle;
  o.pose = {x, y, 0.0};
  o.radius_m = r;
  return o;
}

double Dist(Vec2 a, Vec2 b) { return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m); }

std::string Name(const char* kind, std::uint64_t seed, std::uint64_t index) {
  return std::string(kind) + ":seed=" + std::to_string(seed) + "/" + std::to_string(index);
}

[[noreturn]] void GiveUp(const char* kind, std::uint64_t seed, std::uint64_t index, int attempts,
                         const std::string& why) {
  throw std::runtime_error(Name(kind, seed, index) + ": no valid scenario after " + std::to_string(attempts) +
                           " attempts (last: " + why + "); relax the options (fewer or smaller obstacles, a bigger "
                           "world, a shorter min_start_goal_distance_m)");
}

void ApplyCommon(const GeneratorCommon& c, Scenario* sc) {
  sc->goal_tolerance_m = c.goal_tolerance_m;
  sc->timeout_s = c.timeout_s;
}

// One draw of a room; false (with the reason) when this draw is unusable.
bool DrawRoom(const RoomOptions& o, Stream& rng, Scenario* sc, std::string* why) {
  const double W = o.width_m, H = o.height_m, t = o.wall_thickness_m;
  sc->obstacles.clear();
  sc->obstacles.push_back(Box(0.5 * W, -0.5 * t, 0.5 * W + t, 0.5 * t));
  sc->obstacles.push_back(Box(0.5 * W, H + 0.5 * t, 0.5 * W + t, 0.5 * t));
  sc->obstacles.push_back(Box(-0.5 * t, 0.5 * H, 0.5 * t, 0.5 * H + t));
  sc->obstacles.push_back(Box(W + 0.5 * t, 0.5 * H, 0.5 * t, 0.5 * H + t));
  sc->min_corner = {-t, -t};
  sc->max_corner = {W + t, H + t};
  const double c = o.wall_clearance_m;
  Vec2 start{rng.Uniform(c, W - c), rng.Uniform(c, H - c)}, goal{};
  bool far = false;
  for (int k = 0; k < 200 && !far; ++k) {
    goal = {rng.Uniform(c, W - c), rng.Uniform(c, H - c)};
    far = Dist(start, goal) >= o.min_start_goal_distance_m;
  }
  if (!far) {
    *why = "no goal at >= min_start_goal_distance_m from the start";
    return false;
  }
  const double bearing = std::atan2(goal.y_m - start.y_m, goal.x_m - start.x_m);
  double yaw = bearing + rng.Uniform(-o.start_yaw_jitter_rad, o.start_yaw_jitter_rad);
  yaw = std::remainder(yaw, 2.0 * kPi);
  sc->start = {start.x_m, start.y_m, yaw};
  sc->goal = goal;
  const double keep = o.common.grid.robot_radius_m + o.common.start_goal_clearance_m;
  for (int i = 0; i < o.obstacle_count; ++i) {
    for (int k = 0; k < 50; ++k) {
      const bool box = rng.Uniform() < o.box_fraction;
      const double a = rng.Uniform(o.min_size_m, o.max_size_m);
      const double b = rng.Uniform(o.min_size_m, o.max_size_m);
      const double x = rng.Uniform(0.0, W), y = rng.Uniform(0.0, H);
      const double yaw_o = rng.Uniform(0.0, kPi);
      const Obstacle ob = box ? Box(x, y, 0.5 * a, 0.5 * b, yaw_o) : Circle(x, y, 0.5 * a);
      if (DistanceToObstacle(ob, start) >= keep && DistanceToObstacle(ob, goal) >= keep) {
        sc->obstacles.push_back(ob);
        break;
      }
    }
  }
  return true;
}

bool CheckPath(const GeneratorCommon& c, Scenario* sc, std::string* why) {
  const PathResult r = ScenarioShortestPath(*sc, c.grid);
  if (!r.found()) {
    *why = std::string(ToString(r.status)) + ": " + r.message;
    return false;
  }
  sc->shortest_path_m = r.length_m;
  return true;
}

// The generators' one retry loop: attempt a = 0, 1, ... draws a scenario
// with its own stream {seed, kScenario, index, a, kind} until `draw(rng,
// &scenario, &why)` accepts it, or gives up naming the last reason. (Every
// attempt's draws depend on its key alone, so a scenario is a pure function
// of (options, seed, index).)
template <class Draw>
Scenario DrawUntilValid(const char* kind, GeneratorKind kind_key, const GeneratorCommon& c, std::uint64_t seed,
                        std::uint64_t index, Draw&& draw) {
  std::string why;
  for (int attempt = 0; attempt < c.max_attempts; ++attempt) {
    Stream rng({seed, Purpose::kScenario, index, static_cast<std::uint64_t>(attempt), kind_key});
    Scenario sc;
    sc.name = Name(kind, seed, index);
    sc.source = kind;
    ApplyCommon(c, &sc);
    if (draw(rng, &sc, &why)) return sc;
  }
  GiveUp(kind, seed, index, c.max_attempts, why);
}

}  // namespace

std::optional<std::string> Validate(const RoomOptions& o) {
  Checker k("RoomOptions");
  k.Merge(ValidateCommon(o.common));
  k.Range("width_m", o.width_m, 2.0, 100.0);
  k.Range("height_m", o.height_m, 2.0, 100.0);
  k.Range("obstacle_count", o.obstacle_count, 0, 2000);
  k.Range("box_fraction", o.box_fraction, 0.0, 1.0);
  k.Rule(o.min_size_m > 0.0 && o.min_size_m <= o.max_size_m, "min_size_m", o.min_size_m, "must be in (0, max_size_m]");
  k.Rule(o.max_size_m <= 0.5 * std::min(o.width_m, o.height_m), "max_size_m", o.max_size_m,
         "must be <= min(width_m, height_m) / 2");
  k.Range("wall_thickness_m", o.wall_thickness_m, 1e-3, 2.0, "must be in (0, 2]");
  k.Rule(o.wall_clearance_m >= o.common.grid.robot_radius_m &&
             2.0 * o.wall_clearance_m < std::min(o.width_m, o.height_m),
         "wall_clearance_m", o.wall_clearance_m, "must be >= robot radius and < min(width_m, height_m) / 2");
  const double diag = std::hypot(o.width_m - 2 * o.wall_clearance_m, o.height_m - 2 * o.wall_clearance_m);
  k.Rule(o.min_start_goal_distance_m > 0.0 && o.min_start_goal_distance_m < 0.95 * diag, "min_start_goal_distance_m",
         o.min_start_goal_distance_m,
         "must be in (0, 0.95 * diagonal of the area at wall_clearance_m from the walls = " +
             std::to_string(0.95 * diag) + ")");
  k.Range("start_yaw_jitter_rad", o.start_yaw_jitter_rad, 0.0, kPi);
  return k.error_;
}

std::optional<std::string> Validate(const CorridorOptions& o) {
  Checker k("CorridorOptions");
  k.Merge(ValidateCommon(o.common));
  const double d = 2.0 * o.common.grid.robot_radius_m;
  k.Range("segments", o.segments, 1, 20);
  k.Rule(o.min_length_m > 0.0 && o.min_length_m <= o.max_length_m, "min_length_m", o.min_length_m,
         "must be in (0, max_length_m]");
  k.Range("max_length_m", o.max_length_m, o.min_length_m, 100.0);
  k.Rule(o.min_width_m > d && o.min_width_m <= o.max_width_m, "min_width_m", o.min_width_m,
         "must be > 2 * robot radius and <= max_width_m");
  k.Range("max_width_m", o.max_width_m, o.min_width_m, 10.0);
  k.Range("wall_thickness_m", o.wall_thickness_m, 0.05, 1.0);
  k.Range("door_probability", o.door_probability, 0.0, 1.0);
  k.Rule(o.door_width_m > d && o.door_width_m <= o.min_width_m, "door_width_m", o.door_width_m,
         "must be > 2 * robot radius and <= min_width_m");
  k.Range("side_rooms", o.side_rooms, 0, 20);
  k.Rule(o.room_size_m >= 1.0 && o.room_size_m <= 10.0 && o.room_size_m > o.door_width_m, "room_size_m",
         o.room_size_m, "must be in [1, 10] and > door_width_m");
  k.Range("clutter_count", o.clutter_count, 0, 100);
  k.Rule(o.clutter_size_m > 0.0 && o.clutter_size_m <= 1.0, "clutter_size_m", o.clutter_size_m, "must be in (0, 1]");
  return k.error_;
}

std::optional<std::string> Validate(const DynamicOptions& o) {
  Checker k("DynamicOptions");
  k.Merge(Validate(o.room));
  k.Range("moving_count", o.moving_count, 0, 200);
  k.Range("moving_box_fraction", o.moving_box_fraction, 0.0, 1.0);
  k.Rule(o.min_moving_size_m > 0.0 && o.min_moving_size_m <= o.max_moving_size_m, "min_moving_size_m",
         o.min_moving_size_m, "must be in (0, max_moving_size_m]");
  k.Range("max_moving_size_m", o.max_moving_size_m, o.min_moving_size_m, 2.0);
  k.Rule(o.min_speed_mps > 0.0 && o.min_speed_mps <= o.max_speed_mps, "min_speed_mps", o.min_speed_mps,
         "must be in (0, max_speed_mps]");
  k.Range("max_speed_mps", o.max_speed_mps, o.min_speed_mps, 3.0);
  k.Range("max_waypoints", o.max_waypoints, 2, 20);
  k.Range("loop_probability", o.loop_probability, 0.0, 1.0);
  return k.error_;
}

Scenario GenerateRoom(const RoomOptions& o, std::uint64_t seed, std::uint64_t index) {
  if (auto e = Validate(o)) throw std::invalid_argument(*e);
  return DrawUntilValid("room", kRoomKind, o.common, seed, index, [&](Stream& rng, Scenario* sc, std::string* why) {
    return DrawRoom(o, rng, sc, why) && CheckPath(o.common, sc, why);
  });
}

namespace {

// Adds o.moving_count moving obstacles whose paths keep clear of the static
// ones and of start and goal (100 tries each); false (with `why`) when one
// cannot be placed.
bool PlaceMovingObstacles(const DynamicOptions& o, Stream& rng, Scenario* sc, std::string* why) {
  const RoomOptions& ro = o.room;
  const double keep = ro.common.grid.robot_radius_m + ro.common.start_goal_clearance_m;
  const std::vector<Obstacle> statics = sc->obstacles;
  const Vec2 start{sc->start.x_m, sc->start.y_m};
  bool ok = true;
  for (int m = 0; m < o.moving_count && ok; ++m) {
    ok = false;
    for (int k = 0; k < 100 && !ok; ++k) {
      const bool box = rng.Uniform() < o.moving_box_fraction;
      const double size = rng.Uniform(o.min_moving_size_m, o.max_moving_size_m);
      const double half = 0.5 * size;
      // The swept disc of a box is its circumcircle.
      const double reach = box ? half * std::sqrt(2.0) : half;
      const int n = 2 + static_cast<int>(rng.UniformInt(static_cast<std::uint32_t>(o.max_waypoints - 1)));
      Obstacle mv = box ? Box(0, 0, half, half) : Circle(0, 0, half);
      mv.speed_mps = rng.Uniform(o.min_speed_mps, o.max_speed_mps);
      mv.loop = rng.Uniform() < o.loop_probability;
      for (int w = 0; w < n; ++w) {
        mv.waypoints.push_back({rng.Uniform(reach, ro.width_m - reach), rng.Uniform(reach, ro.height_m - reach)});
      }
      mv.pose = {mv.waypoints[0].x_m, mv.waypoints[0].y_m, 0.0};
      if (Dist(mv.waypoints[0], start) < keep + reach || Dist(mv.waypoints[0], sc->goal) < keep + reach) continue;
      // Every leg (and the closing one of a loop) clear of the static obstacles.
      bool clear = true;
      const int legs = mv.loop ? n : n - 1;
      for (int leg = 0; leg < legs && clear; ++leg) {
        const Vec2 a = mv.waypoints[leg], b = mv.waypoints[(leg + 1) % n];
        const int steps = 1 + static_cast<int>(Dist(a, b) / 0.05);
        for (int s = 0; s <= steps && clear; ++s) {
          const double f = static_cast<double>(s) / steps;
          clear = StaticClearance(statics, {a.x_m + f * (b.x_m - a.x_m), a.y_m + f * (b.y_m - a.y_m)}) > reach + 0.05;
        }
      }
      if (!clear) continue;
      sc->obstacles.push_back(mv);
      ok = true;
    }
  }
  if (!ok) *why = "could not place moving obstacle clear of the static ones and of start/goal";
  return ok;
}

}  // namespace

Scenario GenerateDynamic(const DynamicOptions& o, std::uint64_t seed, std::uint64_t index) {
  if (auto e = Validate(o)) throw std::invalid_argument(*e);
  const RoomOptions& ro = o.room;
  return DrawUntilValid("dynamic", kDynamicKind, ro.common, seed, index, [&](Stream& rng, Scenario* sc, std::string* why) {
    return DrawRoom(ro, rng, sc, why) && CheckPath(ro.common, sc, why) && PlaceMovingObstacles(o, rng, sc, why);
  });
}

namespace {

// An axis-aligned rectangle [x0, x1] x [y0, y1].
struct Rect {
  double x0, y0, x1, y1;
  bool Overlaps(const Rect& o, double margin) const {
    return x0 - margin < o.x1 && o.x0 - margin < x1 && y0 - margin < o.y1 && o.y0 - margin < y1;
  }
};

Rect FromAxis(Vec2 p, Vec2 d, double along0, double along1, double across0, double across1) {
  // Rectangle spanning [along0, along1] along unit axis d (axis-aligned) and
  // [across0, across1] along its left normal, measured from p.
  const Vec2 n{-d.y_m, d.x_m};
  const double ax[4] = {along0, along1, along0, along1}, cr[4] = {across0, across0, across1, across1};
  Rect r{1e300, 1e300, -1e300, -1e300};
  for (int k = 0; k < 4; ++k) {
    const double x = p.x_m + d.x_m * ax[k] + n.x_m * cr[k], y = p.y_m + d.y_m * ax[k] + n.y_m * cr[k];
    r = {std::min(r.x0, x), std::min(r.y0, y), std::max(r.x1, x), std::max(r.y1, y)};
  }
  return r;
}

struct Segment {
  Vec2 p, d;   // start point and unit direction (axis-aligned)
  double length;
};

bool DrawCorridor(const CorridorOptions& o, Stream& rng, Scenario* sc, std::string* why) {
  const double w = rng.Uniform(o.min_width_m, o.max_width_m), t = o.wall_thickness_m;
  std::vector<Segment> segs;
  std::vector<Rect> free_rects, corridor_rects;
  Vec2 p{0.0, 0.0}, d{1.0, 0.0};
  for (int i = 0; i < o.segments; ++i) {
    bool placed = false;
    for (int k = 0; k < 20 && !placed; ++k) {
      Vec2 di = d;
      if (i > 0) {
        const double s = rng.Uniform() < 0.5 ? 1.0 : -1.0;
        di = {-s * d.y_m, s * d.x_m};
      }
      const double len = rng.Uniform(o.min_length_m, o.max_length_m);
      const Rect r = FromAxis(p, di, -0.5 * w, len + 0.5 * w, -0.5 * w, 0.5 * w);
      bool overlap = false;
      for (std::size_t j = 0; j + 1 < corridor_rects.size() && !overlap; ++j) {  // all but the adjacent one
        overlap = r.Overlaps(corridor_rects[j], 2.0 * t + 0.5);
      }
      if (overlap) continue;
      segs.push_back({p, di, len});
      corridor_rects.push_back(r);
      p = {p.x_m + di.x_m * len, p.y_m + di.y_m * len};
      d = di;
      placed = true;
    }
    if (!placed) {
      *why = "corridor segments kept overlapping";
      return false;
    }
  }
  free_rects = corridor_rects;
  // Door walls across the corridor (cells forced to wall), as two pieces around the opening.
  std::vector<Rect> door_walls;
  for (int i = 0; i + 1 < o.segments; ++i) {
    if (!(rng.Uniform() < o.door_probability)) continue;
    const Segment& s = segs[static_cast<std::size_t>(i)];
    if (s.length < 2.0 * w) continue;
    const double at = rng.Uniform(w, s.length - w);
    const double slack = 0.5 * (w - o.door_width_m);
    const double off = rng.Uniform(-slack, slack);
    door_walls.push_back(FromAxis(s.p, s.d, at - 0.5 * t, at + 0.5 * t, -0.5 * w - t, off - 0.5 * o.door_width_m));
    door_walls.push_back(FromAxis(s.p, s.d, at - 0.5 * t, at + 0.5 * t, off + 0.5 * o.door_width_m, 0.5 * w + t));
  }
  // Side rooms off a corridor side, joined by a door opening through the wall.
  std::vector<Rect> rooms, openings;
  const double rs = o.room_size_m;
  for (int m = 0; m < o.side_rooms; ++m) {
    for (int k = 0; k < 10; ++k) {
      const Segment& s = segs[rng.UniformInt(static_cast<std::uint32_t>(segs.size()))];
      const double side = rng.Uniform() < 0.5 ? 1.0 : -1.0;
      if (s.length < rs + 2.0 * t) continue;
      const double at = rng.Uniform(0.5 * rs + t, s.length - 0.5 * rs - t);
      const double a0 = 0.5 * w + t, a1 = 0.5 * w + t + rs;
      const Rect room = side > 0 ? FromAxis(s.p, s.d, at - 0.5 * rs, at + 0.5 * rs, a0, a1)
                                 : FromAxis(s.p, s.d, at - 0.5 * rs, at + 0.5 * rs, -a1, -a0);
      bool overlap = false;
      for (const Rect& r : corridor_rects) overlap = overlap || room.Overlaps(r, t * 0.5);
      for (const Rect& r : rooms) overlap = overlap || room.Overlaps(r, 2.0 * t + 0.2);
      if (overlap) continue;
      const double h = 0.5 * o.door_width_m;
      openings.push_back(side > 0 ? FromAxis(s.p, s.d, at - h, at + h, 0.5 * w - 0.01, a0 + 0.01)
                                  : FromAxis(s.p, s.d, at - h, at + h, -a0 - 0.01, -0.5 * w + 0.01));
      rooms.push_back(room);
      break;
    }
  }
  free_rects.insert(free_rects.end(), rooms.begin(), rooms.end());
  // Layout grid.
  const double cell = 0.05;
  Rect bb = free_rects[0];
  for (const Rect& r : free_rects) bb = {std::min(bb.x0, r.x0), std::min(bb.y0, r.y0), std::max(bb.x1, r.x1), std::max(bb.y1, r.y1)};
  const double margin = t + 2.0 * cell;
  bb = {bb.x0 - margin, bb.y0 - margin, bb.x1 + margin, bb.y1 + margin};
  const int nx = static_cast<int>(std::ceil((bb.x1 - bb.x0) / cell)), ny = static_cast<int>(std::ceil((bb.y1 - bb.y0) / cell));
  if (static_cast<double>(nx) * ny > 4e6) {
    *why = "corridor layout larger than 4e6 cells";
    return false;
  }
  std::vector<std::uint8_t> fr(static_cast<std::size_t>(nx) * ny, 0);
  auto paint = [&](const Rect& r, std::uint8_t v) {
    const int ix0 = std::max(0, static_cast<int>(std::ceil((r.x0 - bb.x0) / cell - 0.5)));
    const int ix1 = std::min(nx - 1, static_cast<int>(std::floor((r.x1 - bb.x0) / cell - 0.5)));
    const int iy0 = std::max(0, static_cast<int>(std::ceil((r.y0 - bb.y0) / cell - 0.5)));
    const int iy1 = std::min(ny - 1, static_cast<int>(std::floor((r.y1 - bb.y0) / cell - 0.5)));
    for (int iy = iy0; iy <= iy1; ++iy) {
      for (int ix = ix0; ix <= ix1; ++ix) fr[static_cast<std::size_t>(iy) * nx + ix] = v;
    }
  };
  for (const Rect& r : free_rects) paint(r, 1);
  for (const Rect& r : door_walls) paint(r, 0);
  for (const Rect& r : openings) paint(r, 1);
  // Walls: non-free cells within the wall thickness of a free cell (Chebyshev).
  const int kw = std::max(1, static_cast<int>(std::lround(t / cell)));
  MapCells walls;
  walls.width = nx;
  walls.height = ny;
  walls.occupied.assign(fr.size(), 0);
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      if (fr[static_cast<std::size_t>(iy) * nx + ix]) continue;
      bool near = false;
      for (int dy = -kw; dy <= kw && !near; ++dy) {
        for (int dx = -kw; dx <= kw && !near; ++dx) {
          const int jx = ix + dx, jy = iy + dy;
          near = jx >= 0 && jy >= 0 && jx < nx && jy < ny && fr[static_cast<std::size_t>(jy) * nx + jx];
        }
      }
      // MapCells rows run from the top.
      if (near) walls.occupied[static_cast<std::size_t>(ny - 1 - iy) * nx + ix] = 1;
    }
  }
  sc->obstacles.clear();
  for (const CellRect& r : MergeCells(walls)) {
    const double x = bb.x0 + (r.col + 0.5 * r.cols) * cell;
    const double y = bb.y0 + (ny - r.row - 0.5 * r.rows) * cell;
    sc->obstacles.push_back(Box(x, y, 0.5 * r.cols * cell, 0.5 * r.rows * cell));
  }
  sc->min_corner = {bb.x0, bb.y0};
  sc->max_corner = {bb.x0 + nx * cell, bb.y0 + ny * cell};
  const Segment& first = segs.front();
  const Segment& last = segs.back();
  sc->start = {first.p.x_m, first.p.y_m, std::atan2(first.d.y_m, first.d.x_m)};
  sc->goal = {last.p.x_m + last.d.x_m * last.length, last.p.y_m + last.d.y_m * last.length};
  // Clutter inside the corridors, away from start and goal.
  const double keep = o.common.grid.robot_radius_m + o.common.start_goal_clearance_m;
  const Vec2 start{sc->start.x_m, sc->start.y_m};
  for (int c = 0; c < o.clutter_count; ++c) {
    for (int k = 0; k < 50; ++k) {
      const Segment& s = segs[rng.UniformInt(static_cast<std::uint32_t>(segs.size()))];
      const double half = 0.5 * o.clutter_size_m;
      const double along = rng.Uniform(0.0, s.length);
      const double across = rng.Uniform(-0.5 * w + half, 0.5 * w - half);
      const bool box = rng.Uniform() < 0.5;
      const Vec2 n{-s.d.y_m, s.d.x_m};
      const double x = s.p.x_m + s.d.x_m * along + n.x_m * across, y = s.p.y_m + s.d.y_m * along + n.y_m * across;
      const Obstacle ob = box ? Box(x, y, half, half, rng.Uniform(0.0, kPi)) : Circle(x, y, half);
      if (DistanceToObstacle(ob, start) >= keep && DistanceToObstacle(ob, sc->goal) >= keep) {
        sc->obstacles.push_back(ob);
        break;
      }
    }
  }
  return true;
}

}  // namespace

Scenario GenerateCorridor(const CorridorOptions& o, std::uint64_t seed, std::uint64_t index) {
  if (auto e = Validate(o)) throw std::invalid_argument(*e);
  return DrawUntilValid("corridor", kCorridorKind, o.common, seed, index, [&](Stream& rng, Scenario* sc, std::string* why) {
    return DrawCorridor(o, rng, sc, why) && CheckPath(o.common, sc, why);
  });
}

}  // namespace flctune::sim
