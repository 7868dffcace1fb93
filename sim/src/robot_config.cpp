#include "flctune/sim/robot_config.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <toml++/toml.h>

#include "flctune/sim/episode.hpp"

namespace flctune::sim {
namespace {

constexpr double kDeg = 3.141592653589793 / 180.0;

int LineOf(const toml::node& n) { return static_cast<int>(n.source().begin.line); }

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  double Number(const toml::node& n, const std::string& key) const {
    if (auto v = n.value<double>()) {
      if (std::isfinite(*v)) return *v;
    }
    throw ParseError(file_, LineOf(n), "'" + key + "' must be a finite number");
  }
  int Integer(const toml::node& n, const std::string& key) const {
    if (n.is_integer()) {
      const auto v = n.value<std::int64_t>();
      if (v && *v >= -1000000 && *v <= 1000000) return static_cast<int>(*v);
    }
    throw ParseError(file_, LineOf(n), "'" + key + "' must be an integer");
  }
  std::string String(const toml::node& n, const std::string& key) const {
    if (auto v = n.value<std::string>()) return *v;
    throw ParseError(file_, LineOf(n), "'" + key + "' must be a string");
  }
  [[noreturn]] void Unknown(const toml::node& n, const std::string& table, const std::string& key,
                            const char* known) const {
    throw ParseError(file_, LineOf(n), "unknown key '" + key + "' in [" + table + "] (known: " + known + ")");
  }
  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

// The Validate() message names "Def::field"; report it at that field's line.
[[noreturn]] void ThrowAt(const std::string& file, const std::string& msg, const std::map<std::string, int>& lines,
                          int fallback) {
  int line = fallback;
  for (const auto& [field, l] : lines) {
    if (msg.find("::" + field + " ") != std::string::npos || msg.find("." + field + " ") != std::string::npos) line = l;
  }
  throw ParseError(file, line, msg);
}

}  // namespace

RobotConfig ParseRobotConfigToml(const std::string& text, const std::string& file) {
  toml::table root;
  try {
    root = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    throw ParseError(file, static_cast<int>(e.source().begin.line), std::string(e.description()));
  }
  const Reader rd(file);
  RobotConfig cfg;
  std::map<std::string, int> lines;  // field name (as Validate spells it) -> line
  int robot_line = 1, sensor_line = 1, physics_line = 1, odometry_line = 1;

  for (auto&& [k, node] : root) {
    const std::string key(k.str());
    if (key == "name") {
      cfg.name = rd.String(node, key);
    } else if (key == "robot" || key == "sensor" || key == "physics" || key == "odometry") {
      if (!node.is_table()) throw ParseError(file, LineOf(node), "'" + key + "' must be a table [" + key + "]");
    } else {
      throw ParseError(file, LineOf(node),
                       "unknown key or table '" + key + "' (known: name, [robot], [sensor], [physics], [odometry])");
    }
  }

  if (const toml::table* t = root["robot"].as_table()) {
    robot_line = LineOf(*t);
    RobotDef& r = cfg.robot;
    for (auto&& [k, node] : *t) {
      const std::string key(k.str());
      lines[key == "max_w_degps" ? "max_w_radps" : key] = LineOf(node);
      if (key == "radius_m") r.radius_m = rd.Number(node, key);
      else if (key == "wheel_separation_m") r.wheel_separation_m = rd.Number(node, key);
      else if (key == "wheel_radius_m") r.wheel_radius_m = rd.Number(node, key);
      else if (key == "mass_kg") r.mass_kg = rd.Number(node, key);
      else if (key == "max_v_mps") r.max_v_mps = rd.Number(node, key);
      else if (key == "max_w_degps") r.max_w_radps = rd.Number(node, key) * kDeg;
      else if (key == "max_accel_mps2") r.max_accel_mps2 = rd.Number(node, key);
      else if (key == "max_alpha_radps2") r.max_alpha_radps2 = rd.Number(node, key);
      else if (key == "max_wheel_mps") r.max_wheel_mps = rd.Number(node, key);
      else rd.Unknown(node, "robot", key,
                      "radius_m, wheel_separation_m, wheel_radius_m, mass_kg, max_v_mps, max_w_degps, "
                      "max_accel_mps2, max_alpha_radps2, max_wheel_mps");
    }
  }
  if (const toml::table* t = root["sensor"].as_table()) {
    sensor_line = LineOf(*t);
    SensorDef& s = cfg.sensor;
    if (const toml::node* p = t->get("preset")) {
      const std::string preset = rd.String(*p, "preset");
      if (preset == "near") s = DepthCameraNearMode();
      else if (preset == "far") s = DepthCameraFarMode();
      else if (preset == "lidar360") s = Lidar360();
      else throw ParseError(file, LineOf(*p), "preset = '" + preset + "'; must be \"near\", \"far\" or \"lidar360\"");
    }
    for (auto&& [k, node] : *t) {
      const std::string key(k.str());
      std::string field = key;
      if (key == "fov_deg") field = "fov_rad";
      if (key == "subsector_span_deg") field = "subsector_span_rad";
      lines[field] = LineOf(node);
      if (key == "preset") continue;
      if (key == "kind") {
        const std::string kind = rd.String(node, key);
        if (kind == "depth_camera") s.kind = SensorDef::Kind::kDepthCamera;
        else if (kind == "lidar") s.kind = SensorDef::Kind::kLidar;
        else throw ParseError(file, LineOf(node), "kind = '" + kind + "'; must be \"depth_camera\" or \"lidar\"");
      } else if (key == "fov_deg") s.fov_rad = rd.Number(node, key) * kDeg;
      else if (key == "num_rays") s.num_rays = rd.Integer(node, key);
      else if (key == "mount_x_m") s.mount_x_m = rd.Number(node, key);
      else if (key == "rate_hz") s.rate_hz = rd.Number(node, key);
      else if (key == "min_range_m") s.min_range_m = rd.Number(node, key);
      else if (key == "max_range_m") s.max_range_m = rd.Number(node, key);
      else if (key == "noise_constant_m") s.noise_constant_m = rd.Number(node, key);
      else if (key == "noise_quadratic_per_m") s.noise_quadratic_per_m = rd.Number(node, key);
      else if (key == "subsector_span_deg") s.subsector_span_rad = rd.Number(node, key) * kDeg;
      else rd.Unknown(node, "sensor", key,
                      "preset, kind, fov_deg, num_rays, mount_x_m, rate_hz, min_range_m, max_range_m, "
                      "noise_constant_m, noise_quadratic_per_m, subsector_span_deg");
    }
    // A narrower FOV without an explicit span: keep the sub-sectors inside the FOV.
    if (t->get("subsector_span_deg") == nullptr && s.subsector_span_rad > s.fov_rad) s.subsector_span_rad = s.fov_rad;
  }
  if (const toml::table* t = root["physics"].as_table()) {
    physics_line = LineOf(*t);
    WorldDef& w = cfg.world;
    for (auto&& [k, node] : *t) {
      const std::string key(k.str());
      lines[key == "hz" ? "physics_dt_s" : key] = LineOf(node);
      if (key == "hz") {
        const double hz = rd.Number(node, key);
        if (!(hz >= 10.0 && hz <= 10000.0)) throw ParseError(file, LineOf(node), "hz must be in [10, 10000]");
        w.physics_dt_s = 1.0 / hz;
      } else if (key == "contact_gate_m") w.contact_gate_m = rd.Number(node, key);
      else if (key == "velocity_iterations") w.velocity_iterations = rd.Integer(node, key);
      else if (key == "position_iterations") w.position_iterations = rd.Integer(node, key);
      else rd.Unknown(node, "physics", key, "hz, contact_gate_m, velocity_iterations, position_iterations");
    }
  }

  if (const toml::table* t = root["odometry"].as_table()) {
    odometry_line = LineOf(*t);
    OdometryDef& o = cfg.odometry;
    for (auto&& [k, node] : *t) {
      const std::string key(k.str());
      lines[key] = LineOf(node);
      if (key == "drift") {
        if (!node.is_boolean()) throw ParseError(file, LineOf(node), "drift must be true or false");
        o.drift = node.value_or(false);
      } else if (key == "wheel_scale_sigma") o.wheel_scale_sigma = rd.Number(node, key);
      else if (key == "wheel_speed_sigma") o.wheel_speed_sigma = rd.Number(node, key);
      else rd.Unknown(node, "odometry", key, "drift, wheel_scale_sigma, wheel_speed_sigma");
    }
  }

  if (auto err = Validate(cfg.odometry)) ThrowAt(file, *err, lines, odometry_line);
  if (auto err = Validate(cfg.robot)) ThrowAt(file, *err, lines, robot_line);
  if (auto err = Validate(cfg.sensor)) ThrowAt(file, *err, lines, sensor_line);
  EpisodeOptions eo;
  eo.world = cfg.world;
  if (auto err = Validate(eo, cfg.sensor)) ThrowAt(file, *err, lines, physics_line);
  return cfg;
}

RobotConfig LoadRobotConfig(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParseError(path, 0, "cannot open robot config");
  std::ostringstream os;
  os << in.rdbuf();
  return ParseRobotConfigToml(os.str(), path);
}

}  // namespace flctune::sim
