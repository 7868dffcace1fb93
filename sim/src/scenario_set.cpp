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

// Levenshtein distance, for "did you mean" on typos.
std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string Suggest(const std::string& key, const std::set<std::string>& known) {
  std::string best;
  std::size_t best_d = 4;
  for (const std::string& k : known) {
    const std::size_t d = EditDistance(key, k);
    if (d < best_d) {
      best_d = d;
      best = k;
    }
  }
  return best.empty() ? std::string() : "; did you mean '" + best + "'?";
}

std::string Join(const std::set<std::string>& keys) {
  std::string out;
  for (const std::string& k : keys) out += (out.empty() ? "" : ", ") + k;
  return out;
}

// One key's value, from TOML (typed) or a shorthand (raw text).
struct Param {
  enum class Kind { kInt, kFloat, kBool, kString, kArray, kRaw, kOther };
  Kind kind = Kind::kOther;
  double number = 0.0;
  long long integer = 0;
  bool boolean = false;
  std::string text;             // kString, kRaw; type name for kOther
  std::vector<double> array;    // kArray of numbers
  bool array_ok = true;         // false when an array holds non-numbers
  int line = 0;
};

const char* KindName(Param::Kind k) {
  switch (k) {
    case Param::Kind::kInt: return "an integer";
    case Param::Kind::kFloat: return "a float";
    case Param::Kind::kBool: return "a boolean";
    case Param::Kind::kString: return "a string";
    case Param::Kind::kArray: return "an array";
    case Param::Kind::kRaw: return "text";
    case Param::Kind::kOther: return "a table";
  }
  return "?";
}

// Typed access to the keys of one table or shorthand; records every key
// asked for, so Finish() can reject the others as typos.
class Params {
 public:
  Params(std::string file, std::string context, int line) : file_(std::move(file)), context_(std::move(context)), line_(line) {}

  void Add(const std::string& key, Param p) { values_[key] = std::move(p); }
  int line() const { return line_; }
  const std::string& file() const { return file_; }

  [[noreturn]] void Fail(int line, const std::string& message) const { throw ParseError(file_, line, message); }
  [[noreturn]] void FailKey(const std::string& key, const std::string& message) const {
    auto it = values_.find(key);
    Fail(it != values_.end() ? it->second.line : line_, message);
  }

  bool Contains(const std::string& key) const { return values_.count(key) != 0; }
  bool Has(const std::string& key) {
    known_.insert(key);
    return values_.count(key) != 0;
  }

  bool Double(const std::string& key, double* out) {
    if (!Has(key)) return false;
    const Param& p = values_[key];
    if (p.kind == Param::Kind::kInt || p.kind == Param::Kind::kFloat) {
      *out = p.number;
    } else if (p.kind == Param::Kind::kRaw) {
      char* end = nullptr;
      *out = std::strtod(p.text.c_str(), &end);
      if (p.text.empty() || *end != '\0') FailKey(key, key + " = '" + p.text + "': not a number");
    } else {
      FailKey(key, "key '" + key + "' in " + context_ + " must be a number, found " + KindName(p.kind));
    }
    if (!std::isfinite(*out)) FailKey(key, key + " = " + std::to_string(*out) + ": not a finite number");
    return true;
  }
  bool Int(const std::string& key, long long* out) {
    if (!Has(key)) return false;
    const Param& p = values_[key];
    if (p.kind == Param::Kind::kInt) {
      *out = p.integer;
    } else if (p.kind == Param::Kind::kRaw) {
      char* end = nullptr;
      errno = 0;
      *out = std::strtoll(p.text.c_str(), &end, 10);
      if (p.text.empty() || *end != '\0' || errno != 0) FailKey(key, key + " = '" + p.text + "': not an integer");
    } else {
      FailKey(key, "key '" + key + "' in " + context_ + " must be an integer, found " + KindName(p.kind));
    }
    return true;
  }
  bool IntIn(const std::string& key, int* out, long long lo, long long hi) {
    long long v = 0;
    if (!Int(key, &v)) return false;
    if (v < lo || v > hi) {
      FailKey(key, key + " = " + std::to_string(v) + "; must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    *out = static_cast<int>(v);
    return true;
  }
  bool Bool(const std::string& key, bool* out) {
    if (!Has(key)) return false;
    const Param& p = values_[key];
    if (p.kind == Param::Kind::kBool) {
      *out = p.boolean;
    } else if (p.kind == Param::Kind::kRaw && (p.text == "true" || p.text == "1")) {
      *out = true;
    } else if (p.kind == Param::Kind::kRaw && (p.text == "false" || p.text == "0")) {
      *out = false;
    } else {
      FailKey(key, "key '" + key + "' in " + context_ + " must be a boolean (true/false), found " +
                       (p.kind == Param::Kind::kRaw ? "'" + p.text + "'" : std::string(KindName(p.kind))));
    }
    return true;
  }
  bool String(const std::string& key, std::string* out) {
    if (!Has(key)) return false;
    const Param& p = values_[key];
    if (p.kind != Param::Kind::kString && p.kind != Param::Kind::kRaw) {
      FailKey(key, "key '" + key + "' in " + context_ + " must be a string, found " + KindName(p.kind));
    }
    *out = p.text;
    return true;
  }
  // An array of `lo`..`hi` finite numbers.
  bool Numbers(const std::string& key, std::vector<double>* out, std::size_t lo, std::size_t hi) {
    if (!Has(key)) return false;
    const Param& p = values_[key];
    if (p.kind != Param::Kind::kArray || !p.array_ok) {
      FailKey(key, "key '" + key + "' in " + context_ + " must be an array of numbers, found " + KindName(p.kind));
    }
    if (p.array.size() < lo || p.array.size() > hi) {
      FailKey(key, "key '" + key + "' must hold " + (lo == hi ? std::to_string(lo) : std::to_string(lo) + " to " + std::to_string(hi)) +
                       " numbers, found " + std::to_string(p.array.size()));
    }
    for (double v : p.array) {
      if (!std::isfinite(v)) FailKey(key, "key '" + key + "' holds a value that is not finite");
    }
    *out = p.array;
    return true;
  }
  // Marks keys handled elsewhere (e.g. sub-tables) as known.
  void Known(const std::string& key) { known_.insert(key); }

  void Finish() const {
    for (const auto& kv : values_) {
      if (known_.count(kv.first) == 0) {
        Fail(kv.second.line, "unknown key '" + kv.first + "' in " + context_ + Suggest(kv.first, known_) +
                                 " (known keys: " + Join(known_) + ")");
      }
    }
  }

 private:
  std::string file_, context_;
  int line_;
  std::map<std::string, Param> values_;
  std::set<std::string> known_;
};

int LineOf(const toml::node& n) { return static_cast<int>(n.source().begin.line); }

Param FromToml(const toml::node& n) {
  Param p;
  p.line = LineOf(n);
  if (n.is_integer()) {
    p.kind = Param::Kind::kInt;
    p.integer = n.as_integer()->get();
    p.number = static_cast<double>(p.integer);
  } else if (n.is_floating_point()) {
    p.kind = Param::Kind::kFloat;
    p.number = n.as_floating_point()->get();
  } else if (n.is_boolean()) {
    p.kind = Param::Kind::kBool;
    p.boolean = n.as_boolean()->get();
  } else if (n.is_string()) {
    p.kind = Param::Kind::kString;
    p.text = n.as_string()->get();
  } else if (n.is_array()) {
    p.kind = Param::Kind::kArray;
    for (const toml::node& e : *n.as_array()) {
      if (e.is_integer()) p.array.push_back(static_cast<double>(e.as_integer()->get()));
      else if (e.is_floating_point()) p.array.push_back(e.as_floating_point()->get());
      else p.array_ok = false;
    }
  } else {
    p.kind = Param::Kind::kOther;
  }
  return p;
}

Params TomlParams(const toml::table& t, const std::string& file, const std::string& context) {
  Params p(file, context, LineOf(t));
  for (const auto& kv : t) {
    Param v = FromToml(kv.second);
    v.line = static_cast<int>(kv.first.source().begin.line);
    if (v.line == 0) v.line = LineOf(kv.second);
    p.Add(std::string(kv.first.str()), std::move(v));
  }
  return p;
}

// --- option tables -------------------------------------------------------

void ReadCommon(Params& p, const LoadOptions& lo, GeneratorCommon* c) {
  c->grid.robot_radius_m = lo.robot_radius_m;
  c->grid.resolution_m = lo.resolution_m;
  p.IntIn("max_attempts", &c->max_attempts, 1, 10000);
  p.Double("goal_tolerance_m", &c->goal_tolerance_m);
  p.Double("timeout_s", &c->timeout_s);
  p.Double("start_goal_clearance_m", &c->start_goal_clearance_m);
}

void ReadRoom(Params& p, const LoadOptions& lo, RoomOptions* o) {
  ReadCommon(p, lo, &o->common);
  p.Double("width_m", &o->width_m);
  p.Double("height_m", &o->height_m);
  p.IntIn("obstacle_count", &o->obstacle_count, 0, 2000);
  p.Double("box_fraction", &o->box_fraction);
  p.Double("min_size_m", &o->min_size_m);
  p.Double("max_size_m", &o->max_size_m);
  p.Double("wall_thickness_m", &o->wall_thickness_m);
  p.Double("wall_clearance_m", &o->wall_clearance_m);
  p.Double("min_start_goal_distance_m", &o->min_start_goal_distance_m);
  p.Double("start_yaw_jitter_rad", &o->start_yaw_jitter_rad);
}

void ReadCorridor(Params& p, const LoadOptions& lo, CorridorOptions* o) {
  ReadCommon(p, lo, &o->common);
  p.IntIn("segments", &o->segments, 1, 20);
  p.Double("min_length_m", &o->min_length_m);
  p.Double("max_length_m", &o->max_length_m);
  p.Double("min_width_m", &o->min_width_m);
  p.Double("max_width_m", &o->max_width_m);
  p.Double("wall_thickness_m", &o->wall_thickness_m);
  p.Double("door_probability", &o->door_probability);
  p.Double("door_width_m", &o->door_width_m);
  p.IntIn("side_rooms", &o->side_rooms, 0, 20);
  p.Double("room_size_m", &o->room_size_m);
  p.IntIn("clutter_count", &o->clutter_count, 0, 100);
  p.Double("clutter_size_m", &o->clutter_size_m);
}

void ReadDynamic(Params& p, const LoadOptions& lo, DynamicOptions* o) {
  ReadRoom(p, lo, &o->room);
  p.IntIn("moving_count", &o->moving_count, 0, 200);
  p.Double("moving_box_fraction", &o->moving_box_fraction);
  p.Double("min_moving_size_m", &o->min_moving_size_m);
  p.Double("max_moving_size_m", &o->max_moving_size_m);
  p.Double("min_speed_mps", &o->min_speed_mps);
  p.Double("max_speed_mps", &o->max_speed_mps);
  p.IntIn("max_waypoints", &o->max_waypoints, 2, 20);
  p.Double("loop_probability", &o->loop_probability);
}

struct Batch {
  long long count = 10, seed = 1, first = 0;
};

Batch ReadBatch(Params& p) {
  Batch b;
  if (p.Int("count", &b.count) && (b.count < 1 || b.count > 100000)) {
    p.FailKey("count", "count = " + std::to_string(b.count) + "; must be in [1, 100000]");
  }
  if (p.Int("seed", &b.seed) && b.seed < 0) p.FailKey("seed", "seed = " + std::to_string(b.seed) + "; must be >= 0");
  if (p.Int("first", &b.first) && b.first < 0) p.FailKey("first", "first = " + std::to_string(b.first) + "; must be >= 0");
  return b;
}

std::string Resolve(const std::string& path, const std::string& base_dir) {
  const fs::path p(path);
  if (p.is_absolute() || base_dir.empty()) return path;
  return (fs::path(base_dir) / p).lexically_normal().string();
}

// Runs `make` and relabels its failures with the table's location.
template <typename F>
auto Located(const Params& p, F&& make) -> decltype(make()) {
  try {
    return make();
  } catch (const ParseError&) {
    throw;
  } catch (const std::exception& e) {
    p.Fail(p.line(), e.what());
  }
}

void Finalise(const Params& p, const LoadOptions& lo, Scenario& sc) {
  GridOptions g;
  g.robot_radius_m = lo.robot_radius_m;
  g.resolution_m = lo.resolution_m;
  Located(p, [&] {
    ComputeShortestPath(sc, g);
    return 0;
  });
}

template <typename Options, typename Read, typename Gen>
void LoadGenerated(Params& p, const LoadOptions& lo, Read read, Gen gen, std::vector<Scenario>* out) {
  Options o;
  read(p, lo, &o);
  const Batch b = ReadBatch(p);
  p.Finish();
  if (auto e = Validate(o)) p.Fail(p.line(), *e);
  for (long long i = 0; i < b.count; ++i) {
    out->push_back(Located(p, [&] {
      return gen(o, static_cast<std::uint64_t>(b.seed), static_cast<std::uint64_t>(b.first + i));
    }));
  }
}

void ReadStartGoal(Params& p, Pose2* start, Vec2* goal) {
  std::vector<double> v;
  bool have_start = false, have_goal = false;
  if (p.Numbers("start", &v, 2, 3)) {
    *start = {v[0], v[1], v.size() > 2 ? v[2] : 0.0};
    have_start = true;
  }
  if (p.Numbers("goal", &v, 2, 2)) {
    *goal = {v[0], v[1]};
    have_goal = true;
  }
  const bool sx = p.Double("start_x", &start->x_m), sy = p.Double("start_y", &start->y_m);
  p.Double("start_yaw", &start->yaw_rad);
  const bool gx = p.Double("goal_x", &goal->x_m), gy = p.Double("goal_y", &goal->y_m);
  have_start = have_start || (sx && sy);
  have_goal = have_goal || (gx && gy);
  if (!have_start || !have_goal) {
    p.Fail(p.line(), "a start and a goal are required: start = [x, y, yaw] and goal = [x, y] (TOML) or "
                     "start_x=..,start_y=..,goal_x=..,goal_y=.. (shorthand)");
  }
}

void LoadBarn(Params& p, const LoadOptions& lo, const std::string& base_dir, std::vector<Scenario>* out) {
  std::string path;
  if (!p.String("path", &path)) p.Fail(p.line(), "barn needs a path (a world file or a folder of world_N.world)");
  long long first = 0, count = -1;
  if (p.Int("first", &first) && first < 0) p.FailKey("first", "first = " + std::to_string(first) + "; must be >= 0");
  if (p.Int("count", &count) && count < 1) p.FailKey("count", "count = " + std::to_string(count) + "; must be >= 1");
  BarnProtocol proto;
  p.Double("goal_tolerance_m", &proto.goal_tolerance_m);
  p.Double("timeout_s", &proto.timeout_s);
  p.Finish();
  path = Resolve(path, base_dir);
  std::vector<std::string> files;
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    for (std::string& f : BarnWorldFiles(path)) {
      const std::string stem = fs::path(f).stem().string();  // world_N
      if (std::stoll(stem.substr(6)) >= first) files.push_back(std::move(f));
    }
    if (count > 0 && static_cast<long long>(files.size()) > count) files.resize(static_cast<std::size_t>(count));
    if (files.empty()) p.Fail(p.line(), "no BARN world with number >= " + std::to_string(first) + " in " + path);
  } else if (fs::exists(path, ec)) {
    files.push_back(path);
  } else {
    p.Fail(p.line(), "barn path '" + path + "' does not exist");
  }
  for (const std::string& f : files) {
    Scenario sc = BarnScenario(f, proto);
    sc.map_known = false;  // the challenge gives no map
    Finalise(p, lo, sc);
    out->push_back(std::move(sc));
  }
}

void LoadSdf(Params& p, const LoadOptions& lo, const std::string& base_dir, std::vector<Scenario>* out) {
  std::string path, name;
  if (!p.String("path", &path)) p.Fail(p.line(), "sdf needs a path to a world file");
  Pose2 start;
  Vec2 goal;
  ReadStartGoal(p, &start, &goal);
  double margin = 1.0;
  SdfImportOptions so;
  p.Double("margin_m", &margin);
  p.Double("ignore_above_m", &so.ignore_above_m);
  p.Bool("use_state_poses", &so.use_state_poses);
  Scenario defaults;
  p.Double("goal_tolerance_m", &defaults.goal_tolerance_m);
  p.Double("timeout_s", &defaults.timeout_s);
  p.String("name", &name);
  p.Finish();
  if (!(margin >= 0.0)) p.FailKey("margin_m", "margin_m must be >= 0");
  if (auto e = Validate(so)) p.FailKey("ignore_above_m", *e);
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

void LoadSampledMap(Params& p, const LoadOptions& lo, const std::string& path, const std::string& base_dir,
                    MapCache* maps, std::vector<Scenario>* out) {
  MapSamplingOptions so;
  so.grid.robot_radius_m = lo.robot_radius_m;
  so.grid.resolution_m = lo.resolution_m;
  const Batch b = ReadBatch(p);
  so.seed = static_cast<std::uint64_t>(b.seed);
  p.Double("clearance_m", &so.clearance_m);
  p.Double("min_path_m", &so.min_path_m);
  p.Double("max_path_m", &so.max_path_m);
  p.Double("goal_tolerance_m", &so.goal_tolerance_m);
  if (p.Double("timeout_s", &so.timeout_s) && !(so.timeout_s > 0.0)) {
    p.FailKey("timeout_s", "timeout_s must be > 0 (omit it for max(60, 4 * shortest path / 0.3 m/s))");
  }
  p.IntIn("max_attempts", &so.max_attempts, 1, 10000);
  MapImportOptions mo;
  p.Bool("unknown_is_occupied", &mo.unknown_is_occupied);
  p.String("name", &so.name);
  p.Finish();
  if (auto e = Validate(so)) p.Fail(p.line(), *e);
  const std::string resolved = Resolve(path, base_dir);
  std::shared_ptr<const ImportedMap>& m = (*maps)[{resolved, mo.unknown_is_occupied}];
  if (m == nullptr) m = std::make_shared<const ImportedMap>(ImportMap(resolved, mo));  // once for all `count` scenarios
  std::vector<Scenario> s = Located(p, [&] {
    return SampleMapScenarios(*m, resolved, so, static_cast<std::uint64_t>(b.first), static_cast<std::uint64_t>(b.count));
  });
  for (Scenario& sc : s) out->push_back(std::move(sc));
}

void LoadMap(Params& p, const LoadOptions& lo, const std::string& base_dir, MapCache* maps,
             std::vector<Scenario>* out) {
  std::string path, name;
  if (!p.String("path", &path)) p.Fail(p.line(), "map needs a path to a map_server YAML file");
  if (std::none_of(std::begin(kMapStartGoalKeys), std::end(kMapStartGoalKeys), [&](const char* k) { return p.Contains(k); })) {
    return LoadSampledMap(p, lo, path, base_dir, maps, out);
  }
  for (const char* k : kMapSamplingKeys) {
    if (p.Contains(k)) {
      p.FailKey(k, std::string("'") + k + "' samples start/goal pairs; give either start and goal (one scenario) or " +
                       "count/seed without them (sampling)");
    }
  }
  Pose2 start;
  Vec2 goal;
  ReadStartGoal(p, &start, &goal);
  MapImportOptions mo;
  p.Bool("unknown_is_occupied", &mo.unknown_is_occupied);
  Scenario sc;
  p.Double("goal_tolerance_m", &sc.goal_tolerance_m);
  p.Double("timeout_s", &sc.timeout_s);
  p.String("name", &name);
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
  Params p(file, "[[scenario.obstacle]]", LineOf(t));
  for (const auto& kv : t) {
    Param v = FromToml(kv.second);
    v.line = LineOf(kv.second);
    p.Add(std::string(kv.first.str()), std::move(v));
  }
  Obstacle o;
  std::string shape;
  if (!p.String("shape", &shape)) p.Fail(p.line(), "obstacle needs shape = \"box\", \"circle\" or \"segment\"");
  std::vector<double> v;
  if (shape == "box" || shape == "circle") {
    o.shape = shape == "box" ? Obstacle::Shape::kBox : Obstacle::Shape::kCircle;
    if (!p.Numbers("pose", &v, 2, 3)) p.Fail(p.line(), shape + " needs pose = [x, y] or [x, y, yaw]");
    o.pose = {v[0], v[1], v.size() > 2 ? v[2] : 0.0};
    if (shape == "box") {
      if (!p.Numbers("size_m", &v, 2, 2)) p.Fail(p.line(), "box needs size_m = [width, height]");
      if (!(v[0] > 0.0 && v[1] > 0.0)) p.FailKey("size_m", "size_m: both sizes must be > 0");
      o.half_width_m = 0.5 * v[0];
      o.half_height_m = 0.5 * v[1];
    } else {
      if (!p.Double("radius_m", &o.radius_m)) p.Fail(p.line(), "circle needs radius_m");
      if (!(o.radius_m > 0.0)) p.FailKey("radius_m", "radius_m = " + std::to_string(o.radius_m) + "; must be > 0");
    }
  } else if (shape == "segment") {
    o.shape = Obstacle::Shape::kSegment;
    if (!p.Numbers("a", &v, 2, 2)) p.Fail(p.line(), "segment needs a = [x, y]");
    o.a = {v[0], v[1]};
    if (!p.Numbers("b", &v, 2, 2)) p.Fail(p.line(), "segment needs b = [x, y]");
    o.b = {v[0], v[1]};
  } else {
    p.FailKey("shape", "shape = \"" + shape + "\"; expected \"box\", \"circle\" or \"segment\"");
  }
  p.Known("waypoints");
  if (const toml::node* w = t.get("waypoints")) {
    const toml::array* arr = w->as_array();
    if (arr == nullptr) p.Fail(LineOf(*w), "waypoints must be an array of [x, y] pairs");
    for (const toml::node& e : *arr) {
      const toml::array* pt = e.as_array();
      const auto x = pt != nullptr && pt->size() == 2 ? (*pt)[0].value<double>() : std::nullopt;
      const auto y = pt != nullptr && pt->size() == 2 ? (*pt)[1].value<double>() : std::nullopt;
      if (!x || !y || !std::isfinite(*x) || !std::isfinite(*y)) p.Fail(LineOf(e), "waypoints: each entry must be [x, y] numbers");
      o.waypoints.push_back({*x, *y});
    }
    if (o.waypoints.size() < 2) p.Fail(LineOf(*w), "waypoints: need at least 2 points");
    if (o.shape == Obstacle::Shape::kSegment) p.Fail(LineOf(*w), "a segment cannot move");
  }
  p.Double("speed_mps", &o.speed_mps);
  p.Bool("loop", &o.loop);
  p.Finish();
  if (!o.waypoints.empty() && !(o.speed_mps > 0.0 && o.speed_mps <= 5.0)) {
    p.Fail(p.line(), "moving obstacle: speed_mps = " + std::to_string(o.speed_mps) + "; must be in (0, 5]");
  }
  if (!o.waypoints.empty()) o.pose = {o.waypoints[0].x_m, o.waypoints[0].y_m, o.pose.yaw_rad};
  return o;
}

void LoadExplicit(const toml::table& t, const std::string& file, const LoadOptions& lo, int ordinal,
                  std::vector<Scenario>* out) {
  Params p = TomlParams(t, file, "[[scenario]]");
  Scenario sc;
  sc.name = fs::path(file).stem().string() + "/" + std::to_string(ordinal);
  sc.source = file;
  p.String("name", &sc.name);
  ReadStartGoal(p, &sc.start, &sc.goal);
  p.Double("goal_tolerance_m", &sc.goal_tolerance_m);
  p.Double("timeout_s", &sc.timeout_s);
  if (!(sc.goal_tolerance_m > 0.0)) p.FailKey("goal_tolerance_m", "goal_tolerance_m must be > 0");
  if (!(sc.timeout_s > 0.0)) p.FailKey("timeout_s", "timeout_s must be > 0");
  p.Known("obstacle");
  if (const toml::node* obs = t.get("obstacle")) {
    const toml::array* arr = obs->as_array();
    if (arr == nullptr || !arr->is_array_of_tables()) {
      p.Fail(LineOf(*obs), "obstacle must be an array of tables: [[scenario.obstacle]]");
    }
    for (const toml::node& e : *arr) sc.obstacles.push_back(ReadObstacle(*e.as_table(), file));
  }
  std::vector<double> lo_v, hi_v;
  const bool have_lo = p.Numbers("min_corner", &lo_v, 2, 2), have_hi = p.Numbers("max_corner", &hi_v, 2, 2);
  p.Finish();
  Vec2 blo, bhi;
  Bounds(sc, &blo, &bhi);
  sc.min_corner = have_lo ? Vec2{lo_v[0], lo_v[1]} : Vec2{blo.x_m - 1.0, blo.y_m - 1.0};
  sc.max_corner = have_hi ? Vec2{hi_v[0], hi_v[1]} : Vec2{bhi.x_m + 1.0, bhi.y_m + 1.0};
  if (!(sc.min_corner.x_m < sc.max_corner.x_m && sc.min_corner.y_m < sc.max_corner.y_m)) {
    p.Fail(p.line(), "min_corner must be below and left of max_corner");
  }
  Finalise(p, lo, sc);
  out->push_back(std::move(sc));
}

// --- shorthand --------------------------------------------------------------

const char* const kKinds[] = {"room", "corridor", "dynamic", "barn", "sdf", "map"};

std::vector<Scenario> LoadShorthand(const std::string& spec, const std::string& kind, const std::string& rest,
                                    const LoadOptions& lo) {
  Params p(spec, kind + ":", 0);
  std::vector<std::string> items;
  {
    std::string item;
    std::istringstream in(rest);
    while (std::getline(in, item, ',')) items.push_back(item);
  }
  const bool has_path = kind == "barn" || kind == "sdf" || kind == "map";
  std::size_t i = 0;
  if (has_path) {
    if (items.empty() || items[0].empty() || items[0].find('=') != std::string::npos) {
      throw ParseError(spec, 0, kind + ": needs a path first, e.g. " + kind + ":PATH[,key=value...]");
    }
    Param v;
    v.kind = Param::Kind::kRaw;
    v.text = items[0];
    p.Add("path", v);
    i = 1;
  }
  for (; i < items.size(); ++i) {
    const std::string& it = items[i];
    const std::size_t eq = it.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw ParseError(spec, 0, "expected key=value, found '" + it + "'");
    }
    Param v;
    v.kind = Param::Kind::kRaw;
    v.text = it.substr(eq + 1);
    const std::string key = it.substr(0, eq);
    if (key == "path") throw ParseError(spec, 0, "the path comes first, not as path=");
    if (p.Contains(key)) throw ParseError(spec, 0, "key '" + key + "' given twice");
    p.Add(key, v);
  }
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
  toml::table root;
  try {
    root = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    throw ParseError(file, static_cast<int>(e.source().begin.line), std::string(e.description()));
  }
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
    Params p = TomlParams(*e.table, file, "[[" + e.kind + "]]");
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
