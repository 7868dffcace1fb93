// Scenario sets: shorthands and set TOML files (scenario_set.hpp).
#include "flctune/sim/scenario_set.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include "flctune/base/error.hpp"
#include "flctune/base/numbers.hpp"
#include "flctune/base/toml_reader.hpp"
#include "flctune/sim/generators.hpp"
#include "flctune/sim/grid.hpp"
#include "flctune/sim/guidance.hpp"
#include "flctune/sim/map_import.hpp"
#include "flctune/sim/map_sampling.hpp"
#include "flctune/sim/sdf_import.hpp"
#include "flctune/sim/static_scene.hpp"

namespace flctune::sim {
namespace {

namespace fs = std::filesystem;

using base::toml_reader::Reader;

// "; did you mean 'room'?" for a scenario set kind or table name that is a typo.
std::string Suggest(const std::string& key, const std::set<std::string>& known) {
  std::string best;
  int best_d = 4;
  for (const std::string& k : known) {
    const int d = base::toml_reader::EditDistance(key, k);
    if (d < best_d) {
      best_d = d;
      best = k;
    }
  }
  return best.empty() ? std::string() : "; did you mean '" + best + "'?";
}

int LineOf(const toml::node& n) { return base::toml_reader::LineOf(n); }

// Errors at the table's line or at a key's line, in the words given (no
// "table.key: " prefix: the messages name their key).
[[noreturn]] void FailTable(const Reader& p, const std::string& message) {
  throw ParseError(p.file(), p.TableLine(), message);
}
[[noreturn]] void FailKey(const Reader& p, const std::string& key, const std::string& message) {
  throw ParseError(p.file(), p.Line(key), message);
}

[[noreturn]] void FailLine(const Reader& p, int line, const std::string& message) {
  throw ParseError(p.file(), line, message);
}

// A finite number (a scenario has no use for inf or NaN).
bool Number(Reader& p, const std::string& key, double& out) {
  if (!p.Double(key, out)) return false;
  if (!std::isfinite(out)) FailKey(p, key, key + " = " + base::FormatNumber(out) + ": not a finite number");
  return true;
}
bool IntIn(Reader& p, const std::string& key, int& out, std::int64_t lo, std::int64_t hi) {
  std::int64_t v = 0;
  if (!p.Int64(key, v)) return false;
  if (v < lo || v > hi) {
    FailKey(p, key, key + " = " + std::to_string(v) + "; must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  out = static_cast<int>(v);
  return true;
}

// --- option tables -------------------------------------------------------

void ReadCommon(Reader& p, const LoadOptions& lo, GeneratorCommon* c) {
  c->grid.robot_radius_m = lo.robot_radius_m;
  c->grid.resolution_m = lo.resolution_m;
  IntIn(p, "max_attempts", c->max_attempts, 1, 10000);
  Number(p, "goal_tolerance_m", c->goal_tolerance_m);
  Number(p, "timeout_s", c->timeout_s);
  Number(p, "start_goal_clearance_m", c->start_goal_clearance_m);
}

void ReadRoom(Reader& p, const LoadOptions& lo, RoomOptions* o) {
  ReadCommon(p, lo, &o->common);
  Number(p, "width_m", o->width_m);
  Number(p, "height_m", o->height_m);
  IntIn(p, "obstacle_count", o->obstacle_count, 0, 2000);
  Number(p, "box_fraction", o->box_fraction);
  Number(p, "min_size_m", o->min_size_m);
  Number(p, "max_size_m", o->max_size_m);
  Number(p, "wall_thickness_m", o->wall_thickness_m);
  Number(p, "wall_clearance_m", o->wall_clearance_m);
  Number(p, "min_start_goal_distance_m", o->min_start_goal_distance_m);
  Number(p, "start_yaw_jitter_rad", o->start_yaw_jitter_rad);
}

void ReadCorridor(Reader& p, const LoadOptions& lo, CorridorOptions* o) {
  ReadCommon(p, lo, &o->common);
  IntIn(p, "segments", o->segments, 1, 20);
  Number(p, "min_length_m", o->min_length_m);
  Number(p, "max_length_m", o->max_length_m);
  Number(p, "min_width_m", o->min_width_m);
  Number(p, "max_width_m", o->max_width_m);
  Number(p, "wall_thickness_m", o->wall_thickness_m);
  Number(p, "door_probability", o->door_probability);
  Number(p, "door_width_m", o->door_width_m);
  IntIn(p, "side_rooms", o->side_rooms, 0, 20);
  Number(p, "room_size_m", o->room_size_m);
  IntIn(p, "clutter_count", o->clutter_count, 0, 100);
  Number(p, "clutter_size_m", o->clutter_size_m);
}

void ReadDynamic(Reader& p, const LoadOptions& lo, DynamicOptions* o) {
  ReadRoom(p, lo, &o->room);
  IntIn(p, "moving_count", o->moving_count, 0, 200);
  Number(p, "moving_box_fraction", o->moving_box_fraction);
  Number(p, "min_moving_size_m", o->min_moving_size_m);
  Number(p, "max_moving_size_m", o->max_moving_size_m);
  Number(p, "min_speed_mps", o->min_speed_mps);
  Number(p, "max_speed_mps", o->max_speed_mps);
  IntIn(p, "max_waypoints", o->max_waypoints, 2, 20);
  Number(p, "loop_probability", o->loop_probability);
}

struct Batch {
  std::int64_t count = 10, seed = 1, first = 0;
};

Batch ReadBatch(Reader& p) {
  Batch b;
  if (p.Int64("count", b.count) && (b.count < 1 || b.count > 100000)) {
    FailKey(p, "count", "count = " + std::to_string(b.count) + "; must be in [1, 100000]");
  }
  if (p.Int64("seed", b.seed) && b.seed < 0) FailKey(p, "seed", "seed = " + std::to_string(b.seed) + "; must be >= 0");
  if (p.Int64("first", b.first) && b.first < 0) FailKey(p, "first", "first = " + std::to_string(b.first) + "; must be >= 0");
  return b;
}

std::string Resolve(const std::string& path, const std::string& base_dir) {
  const fs::path p(path);
  if (p.is_absolute() || base_dir.empty()) return path;
  return (fs::path(base_dir) / p).lexically_normal().string();
}

// Runs `make` and relabels its failures with the table's location.
template <typename F>
auto Located(const Reader& p, F&& make) -> decltype(make()) {
  try {
    return make();
  } catch (const ParseError&) {
    throw;
  } catch (const std::exception& e) {
    FailTable(p, e.what());
  }
}

void Finalise(const Reader& p, const LoadOptions& lo, Scenario& sc) {
  GridOptions g;
  g.robot_radius_m = lo.robot_radius_m;
  g.resolution_m = lo.resolution_m;
  Located(p, [&] {
    ComputeShortestPath(sc, g);
    return 0;
  });
}

template <typename Options, typename Read, typename Gen>
void LoadGenerated(Reader& p, const LoadOptions& lo, Read read, Gen gen, std::vector<Scenario>* out) {
  Options o;
  read(p, lo, &o);
  const Batch b = ReadBatch(p);
  p.Finish();
  if (auto e = Validate(o)) FailTable(p, *e);
  for (std::int64_t i = 0; i < b.count; ++i) {
    out->push_back(Located(p, [&] {
      return gen(o, static_cast<std::uint64_t>(b.seed), static_cast<std::uint64_t>(b.first + i));
    }));
  }
}

void ReadStartGoal(Reader& p, Pose2* start, Vec2* goal) {
  std::vector<double> v;
  bool have_start = false, have_goal = false;
  if (p.Numbers("start", v, 2, 3)) {
    *start = {v[0], v[1], v.size() > 2 ? v[2] : 0.0};
    have_start = true;
  }
  if (p.Numbers("goal", v, 2, 2)) {
    *goal = {v[0], v[1]};
    have_goal = true;
  }
  const bool sx = Number(p, "start_x", start->x_m), sy = Number(p, "start_y", start->y_m);
  Number(p, "start_yaw", start->yaw_rad);
  const bool gx = Number(p, "goal_x", goal->x_m), gy = Number(p, "goal_y", goal->y_m);
  have_start = have_start || (sx && sy);
  have_goal = have_goal || (gx && gy);
  if (!have_start || !have_goal) {
    FailTable(p, "a start and a goal are required: start = [x, y, yaw] and goal = [x, y] (TOML) or "
                     "start_x=..,start_y=..,goal_x=..,goal_y=.. (shorthand)");
  }
}

void LoadBarn(Reader& p, const LoadOptions& lo, const std::string& base_dir, std::vector<Scenario>* out) {
  std::string path;
  if (!p.String("path", path)) FailTable(p, "barn needs a path (a world file or a folder of world_N.world)");
  std::int64_t first = 0, count = -1;
  if (p.Int64("first", first) && first < 0) FailKey(p, "first", "first = " + std::to_string(first) + "; must be >= 0");
  if (p.Int64("count", count) && count < 1) FailKey(p, "count", "count = " + std::to_string(count) + "; must be >= 1");
  BarnProtocol proto;
  Number(p, "goal_tolerance_m", proto.goal_tolerance_m);
  Number(p, "timeout_s", proto.timeout_s);
  p.Finish();
  path = Resolve(path, base_dir);
  std::vector<std::string> files;
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    for (std::string& f : BarnWorldFiles(path)) {
      const std::string stem = fs::path(f).stem().string();  // world_N
      if (std::stoll(stem.substr(6)) >= first) files.push_back(std::move(f));
    }
    if (count > 0 && static_cast<std::int64_t>(files.size()) > count) files.resize(static_cast<std::size_t>(count));
    if (files.empty()) FailTable(p, "no BARN world with number >= " + std::to_string(first) + " in " + path);
  } else if (fs::exists(path, ec)) {
    files.push_back(path);
  } else {
    FailTable(p, "barn path '" + path + "' does not exist");
  }
  for (const std::string& f : files) {
    Scenario sc = BarnScenario(f, proto);
    sc.map_known = false;  // the challenge gives no map
    Finalise(p, lo, sc);
    out->push_back(std::move(sc));
  }
}

void LoadSdf(Reader& p, const LoadOptions& lo, const std::string& base_dir, std::vector<Scenario>* out) {
  std::string path, name;
  if (!p.String("path", path)) FailTable(p, "sdf needs a path to a world file");
  Pose2 start;
  Vec2 goal;
  ReadStartGoal(p, &start, &goal);
  double margin = 1.0;
  SdfImportOptions so;
  Number(p, "margin_m", margin);
  Number(p, "ignore_above_m", so.ignore_above_m);
  p.Bool("use_state_poses", so.use_state_poses);
  Scenario defaults;
  Number(p, "goal_tolerance_m", defaults.goal_tolerance_m);
  Number(p, "timeout_s", defaults.timeout_s);
  p.String("name", name);
  p.Finish();
  if (!(margin >= 0.0)) FailKey(p, "margin_m", "margin_m must be >= 0");
  if (auto e = Validate(so)) FailKey(p, "ignore_above_m", *e);
  Scenario sc = SdfScenario(Resolve(path, base_dir), start, goal, margin, so);
  if (!name.empty()) sc.name = name;
  sc.goal_tolerance_m = defaults.goal_tolerance_m;
  sc.timeout_s = defaults.timeout_s;
  Finalise(p, lo, sc);
  out->push_back(std::move(sc));
}

// Maps imported so far in one LoadScenarioSet call, by (file, unknown policy):
// each map is read and merged into boxes once, however many entries use it.
using MapCache = std::map<std::pair<std::string, bool>, std::shared_ptr<const ImportedMap>>;

// [[map]] / map: without start or goal: sample count pairs (map_sampling.hpp).
const char* const kMapStartGoalKeys[] = {"start", "goal", "start_x", "start_y", "start_yaw", "goal_x", "goal_y"};
const char* const kMapSamplingKeys[] = {"count", "seed", "first", "clearance_m", "min_path_m", "max_path_m", "max_attempts"};

void LoadSampledMap(Reader& p, const LoadOptions& lo, const std::string& path, const std::string& base_dir,
                    MapCache* maps, std::vector<Scenario>* out) {
  MapSamplingOptions so;
  so.grid.robot_radius_m = lo.robot_radius_m;
  so.grid.resolution_m = lo.resolution_m;
  const Batch b = ReadBatch(p);
  so.seed = static_cast<std::uint64_t>(b.seed);
  Number(p, "clearance_m", so.clearance_m);
  Number(p, "min_path_m", so.min_path_m);
  Number(p, "max_path_m", so.max_path_m);
  Number(p, "goal_tolerance_m", so.goal_tolerance_m);
  if (Number(p, "timeout_s", so.timeout_s) && !(so.timeout_s > 0.0)) {
    FailKey(p, "timeout_s", "timeout_s must be > 0 (omit it for max(60, 4 * shortest path / 0.3 m/s))");
  }
  IntIn(p, "max_attempts", so.max_attempts, 1, 10000);
  MapImportOptions mo;
  p.Bool("unknown_is_occupied", mo.unknown_is_occupied);
  p.String("name", so.name);
  p.Finish();
  if (auto e = Validate(so)) FailTable(p, *e);
  const std::string resolved = Resolve(path, base_dir);
  std::shared_ptr<const ImportedMap>& m = (*maps)[{resolved, mo.unknown_is_occupied}];
  if (m == nullptr) m = std::make_shared<const ImportedMap>(ImportMap(resolved, mo));  // once for all `count` scenarios
  std::vector<Scenario> s = Located(p, [&] {
    return SampleMapScenarios(*m, resolved, so, static_cast<std::uint64_t>(b.first), static_cast<std::uint64_t>(b.count));
  });
  for (Scenario& sc : s) out->push_back(std::move(sc));
}

void LoadMap(Reader& p, const LoadOptions& lo, const std::string& base_dir, MapCache* maps,
             std::vector<Scenario>* out) {
  std::string path, name;
  if (!p.String("path", path)) FailTable(p, "map needs a path to a map_server YAML file");
  if (std::none_of(std::begin(kMapStartGoalKeys), std::end(kMapStartGoalKeys), [&](const char* k) { return p.Contains(k); })) {
    return LoadSampledMap(p, lo, path, base_dir, maps, out);
  }
  for (const char* k : kMapSamplingKeys) {
    if (p.Contains(k)) {
      FailKey(p, k, std::string("'") + k + "' samples start/goal pairs; give either start and goal (one scenario) or " +
                       "count/seed without them (sampling)");
    }
  }
  Pose2 start;
  Vec2 goal;
  ReadStartGoal(p, &start, &goal);
  MapImportOptions mo;
  p.Bool("unknown_is_occupied", mo.unknown_is_occupied);
  Scenario sc;
  Number(p, "goal_tolerance_m", sc.goal_tolerance_m);
  Number(p, "timeout_s", sc.timeout_s);
  p.String("name", name);
  p.Finish();
  const std::string resolved = Resolve(path, base_dir);
  std::shared_ptr<const ImportedMap>& m = (*maps)[{resolved, mo.unknown_is_occupied}];
  if (m == nullptr) m = std::make_shared<const ImportedMap>(ImportMap(resolved, mo));
  sc.name = name.empty() ? "map/" + fs::path(resolved).stem().string() : name;
  sc.source = resolved;
  sc.start = start;
  sc.goal = goal;
  sc.obstacles = m->obstacles;
  sc.min_corner = m->min_corner;
  sc.max_corner = m->max_corner;
  Finalise(p, lo, sc);
  out->push_back(std::move(sc));
}

// --- explicit [[scenario]] tables -----------------------------------------

void Bounds(const Scenario& sc, Vec2* lo, Vec2* hi) {
  *lo = {std::min(sc.start.x_m, sc.goal.x_m), std::min(sc.start.y_m, sc.goal.y_m)};
  *hi = {std::max(sc.start.x_m, sc.goal.x_m), std::max(sc.start.y_m, sc.goal.y_m)};
  auto grow = [&](double x, double y) {
    *lo = {std::min(lo->x_m, x), std::min(lo->y_m, y)};
    *hi = {std::max(hi->x_m, x), std::max(hi->y_m, y)};
  };
  for (const Obstacle& o : sc.obstacles) {
    if (o.shape == Obstacle::Shape::kSegment) {
      grow(o.a.x_m, o.a.y_m);
      grow(o.b.x_m, o.b.y_m);
      continue;
    }
    const double e = o.shape == Obstacle::Shape::kCircle ? o.radius_m : std::hypot(o.half_width_m, o.half_height_m);
    grow(o.pose.x_m - e, o.pose.y_m - e);
    grow(o.pose.x_m + e, o.pose.y_m + e);
    for (const Vec2& w : o.waypoints) {
      grow(w.x_m - e, w.y_m - e);
      grow(w.x_m + e, w.y_m + e);
    }
  }
}

Obstacle ReadObstacle(const toml::table& t, const std::string& file) {
  Reader p(t, "scenario.obstacle", file);
  Obstacle o;
  std::string shape;
  if (!p.String("shape", shape)) FailTable(p, "obstacle needs shape = \"box\", \"circle\" or \"segment\"");
  std::vector<double> v;
  if (shape == "box" || shape == "circle") {
    o.shape = shape == "box" ? Obstacle::Shape::kBox : Obstacle::Shape::kCircle;
    if (!p.Numbers("pose", v, 2, 3)) FailTable(p, shape + " needs pose = [x, y] or [x, y, yaw]");
    o.pose = {v[0], v[1], v.size() > 2 ? v[2] : 0.0};
    if (shape == "box") {
      if (!p.Numbers("size_m", v, 2, 2)) FailTable(p, "box needs size_m = [width, height]");
      if (!(v[0] > 0.0 && v[1] > 0.0)) FailKey(p, "size_m", "size_m: both sizes must be > 0");
      o.half_width_m = 0.5 * v[0];
      o.half_height_m = 0.5 * v[1];
    } else {
      if (!Number(p, "radius_m", o.radius_m)) FailTable(p, "circle needs radius_m");
      if (!(o.radius_m > 0.0)) FailKey(p, "radius_m", "radius_m = " + std::to_string(o.radius_m) + "; must be > 0");
    }
  } else if (shape == "segment") {
    o.shape = Obstacle::Shape::kSegment;
    if (!p.Numbers("a", v, 2, 2)) FailTable(p, "segment needs a = [x, y]");
    o.a = {v[0], v[1]};
    if (!p.Numbers("b", v, 2, 2)) FailTable(p, "segment needs b = [x, y]");
    o.b = {v[0], v[1]};
  } else {
    FailKey(p, "shape", "shape = \"" + shape + "\"; expected \"box\", \"circle\" or \"segment\"");
  }
  p.Allow({"waypoints"});
  if (const toml::node* w = t.get("waypoints")) {
    const toml::array* arr = w->as_array();
    if (arr == nullptr) FailLine(p, LineOf(*w), "waypoints must be an array of [x, y] pairs");
    for (const toml::node& e : *arr) {
      const toml::array* pt = e.as_array();
      const auto x = pt != nullptr && pt->size() == 2 ? (*pt)[0].value<double>() : std::nullopt;
      const auto y = pt != nullptr && pt->size() == 2 ? (*pt)[1].value<double>() : std::nullopt;
      if (!x || !y || !std::isfinite(*x) || !std::isfinite(*y)) FailLine(p, LineOf(e), "waypoints: each entry must be [x, y] numbers");
      o.waypoints.push_back({*x, *y});
    }
    if (o.waypoints.size() < 2) FailLine(p, LineOf(*w), "waypoints: need at least 2 points");
    if (o.shape == Obstacle::Shape::kSegment) FailLine(p, LineOf(*w), "a segment cannot move");
  }
  Number(p, "speed_mps", o.speed_mps);
  p.Bool("loop", o.loop);
  p.Finish();
  if (!o.waypoints.empty() && !(o.speed_mps > 0.0 && o.speed_mps <= 5.0)) {
    FailTable(p, "moving obstacle: speed_mps = " + std::to_string(o.speed_mps) + "; must be in (0, 5]");
  }
  if (!o.waypoints.empty()) o.pose = {o.waypoints[0].x_m, o.waypoints[0].y_m, o.pose.yaw_rad};
  return o;
}

void LoadExplicit(const toml::table& t, const std::string& file, const LoadOptions& lo, int ordinal,
                  std::vector<Scenario>* out) {
  Reader p(t, "scenario", file);
  Scenario sc;
  sc.name = fs::path(file).stem().string() + "/" + std::to_string(ordinal);
  sc.source = file;
  p.String("name", sc.name);
  ReadStartGoal(p, &sc.start, &sc.goal);
  Number(p, "goal_tolerance_m", sc.goal_tolerance_m);
  Number(p, "timeout_s", sc.timeout_s);
  if (!(sc.goal_tolerance_m > 0.0)) FailKey(p, "goal_tolerance_m", "goal_tolerance_m must be > 0");
  if (!(sc.timeout_s > 0.0)) FailKey(p, "timeout_s", "timeout_s must be > 0");
  p.Allow({"obstacle"});
  if (const toml::node* obs = t.get("obstacle")) {
    const toml::array* arr = obs->as_array();
    if (arr == nullptr || !arr->is_array_of_tables()) {
      FailLine(p, LineOf(*obs), "obstacle must be an array of tables: [[scenario.obstacle]]");
    }
    for (const toml::node& e : *arr) sc.obstacles.push_back(ReadObstacle(*e.as_table(), file));
  }
  std::vector<double> lo_v, hi_v;
  const bool have_lo = p.Numbers("min_corner", lo_v, 2, 2), have_hi = p.Numbers("max_corner", hi_v, 2, 2);
  p.Finish();
  Vec2 blo, bhi;
  Bounds(sc, &blo, &bhi);
  sc.min_corner = have_lo ? Vec2{lo_v[0], lo_v[1]} : Vec2{blo.x_m - 1.0, blo.y_m - 1.0};
  sc.max_corner = have_hi ? Vec2{hi_v[0], hi_v[1]} : Vec2{bhi.x_m + 1.0, bhi.y_m + 1.0};
  if (!(sc.min_corner.x_m < sc.max_corner.x_m && sc.min_corner.y_m < sc.max_corner.y_m)) {
    FailTable(p, "min_corner must be below and left of max_corner");
  }
  Finalise(p, lo, sc);
  out->push_back(std::move(sc));
}

// --- shorthand --------------------------------------------------------------

const char* const kKinds[] = {"room", "corridor", "dynamic", "barn", "sdf", "map"};

// A shorthand's items ("count=3,seed=1", after an optional path) as a TOML
// table, so that shorthands and set files are read by one reader: each value
// is read as a TOML value ("3", "0.5", "true", "[1, 2]") and otherwise kept
// as text ("../maps/lab.yaml", "lab"). Its keys have no line (0).
toml::table ShorthandTable(const std::string& spec, const std::string& kind, const std::string& rest) {
  std::vector<std::string> items;
  {
    std::string item;
    std::istringstream in(rest);
    while (std::getline(in, item, ',')) items.push_back(item);
  }
  toml::table t;
  const bool has_path = kind == "barn" || kind == "sdf" || kind == "map";
  std::size_t i = 0;
  if (has_path) {
    if (items.empty() || items[0].empty() || items[0].find('=') != std::string::npos) {
      throw ParseError(spec, 0, kind + ": needs a path first, e.g. " + kind + ":PATH[,key=value...]");
    }
    t.insert("path", items[0]);
    i = 1;
  }
  for (; i < items.size(); ++i) {
    const std::string& it = items[i];
    const std::size_t eq = it.find('=');
    if (eq == std::string::npos || eq == 0) throw ParseError(spec, 0, "expected key=value, found '" + it + "'");
    const std::string key = it.substr(0, eq), text = it.substr(eq + 1);
    if (key == "path") throw ParseError(spec, 0, "the path comes first, not as path=");
    if (t.contains(key)) throw ParseError(spec, 0, "key '" + key + "' given twice");
    toml::table value;
    try {
      value = toml::parse(std::string_view("v = " + text), std::string_view(spec));
    } catch (const toml::parse_error&) {
      value = toml::table{};
      value.insert("v", text);
    }
    t.insert(key, *value.get("v"));  // a copy keeps no source line
  }
  return t;
}

std::vector<Scenario> LoadShorthand(const std::string& spec, const std::string& kind, const std::string& rest,
                                    const LoadOptions& lo) {
  toml::table items = ShorthandTable(spec, kind, rest);
  Reader p(items, kind, spec);
  std::vector<Scenario> out;
  MapCache maps;
  if (kind == "room") LoadGenerated<RoomOptions>(p, lo, ReadRoom, GenerateRoom, &out);
  else if (kind == "corridor") LoadGenerated<CorridorOptions>(p, lo, ReadCorridor, GenerateCorridor, &out);
  else if (kind == "dynamic") LoadGenerated<DynamicOptions>(p, lo, ReadDynamic, GenerateDynamic, &out);
  else if (kind == "barn") LoadBarn(p, lo, lo.base_dir, &out);
  else if (kind == "sdf") LoadSdf(p, lo, lo.base_dir, &out);
  else LoadMap(p, lo, lo.base_dir, &maps, &out);
  ShareStaticScenes(&out);
  return out;
}

void CheckLoadOptions(const LoadOptions& lo) {
  GridOptions g;
  g.robot_radius_m = lo.robot_radius_m;
  g.resolution_m = lo.resolution_m;
  if (auto e = Validate(g)) throw std::invalid_argument("LoadOptions: " + *e);
}

}  // namespace

std::vector<Scenario> ParseScenarioSetToml(const std::string& text, const std::string& file, const LoadOptions& lo) {
  CheckLoadOptions(lo);
  const toml::table root = base::toml_reader::ParseToml(text, file);
  const std::string base_dir = fs::path(file).parent_path().string();
  struct Entry {
    int line;
    std::string kind;
    const toml::table* table;
  };
  std::vector<Entry> entries;
  std::set<std::string> known(std::begin(kKinds), std::end(kKinds));
  known.insert("scenario");
  known.insert("description");
  for (const auto& kv : root) {
    const std::string key(kv.first.str());
    const int line = static_cast<int>(kv.first.source().begin.line);
    if (key == "description") {
      if (!kv.second.is_string()) throw ParseError(file, line, "description must be a string");
      continue;
    }
    if (known.count(key) == 0) {
      throw ParseError(file, line,
                       "unknown table or key '" + key + "'" + Suggest(key, known) +
                           " (expected [[room]], [[corridor]], [[dynamic]], [[barn]], [[sdf]], [[map]], [[scenario]], "
                           "description)");
    }
    const toml::array* arr = kv.second.as_array();
    if (arr == nullptr || !arr->is_array_of_tables()) {
      throw ParseError(file, line, "'" + key + "' must be an array of tables: write [[" + key + "]]");
    }
    for (const toml::node& e : *arr) entries.push_back({LineOf(e), key, e.as_table()});
  }
  std::stable_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) { return a.line < b.line; });
  std::vector<Scenario> out;
  MapCache maps;
  int explicit_count = 0;
  for (const Entry& e : entries) {
    if (e.kind == "scenario") {
      LoadExplicit(*e.table, file, lo, explicit_count++, &out);
      continue;
    }
    Reader p(*e.table, e.kind, file);
    if (e.kind == "room") LoadGenerated<RoomOptions>(p, lo, ReadRoom, GenerateRoom, &out);
    else if (e.kind == "corridor") LoadGenerated<CorridorOptions>(p, lo, ReadCorridor, GenerateCorridor, &out);
    else if (e.kind == "dynamic") LoadGenerated<DynamicOptions>(p, lo, ReadDynamic, GenerateDynamic, &out);
    else if (e.kind == "barn") LoadBarn(p, lo, base_dir, &out);
    else if (e.kind == "sdf") LoadSdf(p, lo, base_dir, &out);
    else LoadMap(p, lo, base_dir, &maps, &out);
  }
  if (out.empty()) throw ParseError(file, 0, "the set defines no scenario (add [[room]], [[barn]], [[scenario]], ...)");
  ShareStaticScenes(&out);  // one grid per distinct large map, shared by its scenarios and every thread
  AttachPriorMapCaches(out);
  return out;
}

std::vector<Scenario> LoadScenarioSet(const std::string& spec, const LoadOptions& lo) {
  CheckLoadOptions(lo);
  const std::size_t colon = spec.find(':');
  if (colon != std::string::npos) {
    const std::string kind = spec.substr(0, colon);
    for (const char* k : kKinds) {
      if (kind == k) {
        std::vector<Scenario> out = LoadShorthand(spec, kind, spec.substr(colon + 1), lo);
        AttachPriorMapCaches(out);
        return out;
      }
    }
    // Not a known kind: a path with a colon, or a typo.
    std::error_code ec;
    if (!fs::exists(Resolve(spec, lo.base_dir), ec)) {
      std::set<std::string> kinds(std::begin(kKinds), std::end(kKinds));
      throw ParseError(spec, 0,
                       "unknown scenario set kind '" + kind + "'" + Suggest(kind, kinds) +
                           " (expected room:, corridor:, dynamic:, barn:, sdf:, map: or a set .toml file)");
    }
  }
  for (const char* k : kKinds) {
    if (spec == k) {
      std::vector<Scenario> out = LoadShorthand(spec, spec, "", lo);
      AttachPriorMapCaches(out);
      return out;
    }
  }
  const std::string path = Resolve(spec, lo.base_dir);
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw ParseError(spec, 0, "cannot open scenario set file (expected a .toml file or a shorthand such as room:count=10,seed=1)");
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return ParseScenarioSetToml(ss.str(), path, lo);
}

}  // namespace flctune::sim
