#include "flctune/sim/robot_config.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "flctune/sim/episode.hpp"

namespace flctune::sim {
namespace {

using base::Above;
using base::AtLeast;
using base::AtMostR;
using base::Between;
using base::Choice;
using base::Flag;
using base::Integer;
using base::Number;
using base::toml_reader::Reader;

constexpr double kPi = 3.141592653589793;

// The sensor presets, by the name a [sensor] preset key gives.
const std::vector<std::pair<std::string, SensorDef (*)()>>& Presets() {
  static const std::vector<std::pair<std::string, SensorDef (*)()>> presets = {
      {"near", DepthCameraNearMode}, {"far", DepthCameraFarMode}, {"lidar360", Lidar360}};
  return presets;
}

void ReadSensorTable(Reader& root, RobotConfig& cfg, const std::string& file) {
  const toml::table* t = root.Table("sensor");
  if (!t) return;
  Reader r(*t, "sensor", file);
  std::string preset;
  if (r.String("preset", preset)) {
    bool found = false;
    for (const auto& [name, make] : Presets()) {
      if (name == preset) cfg.sensor = make(), found = true;
    }
    if (!found && preset == "lidar") r.Fail("preset", "'lidar' is an old spelling (did you mean \"lidar360\"?)");
    if (!found) r.Fail("preset", "'" + preset + "' is not a preset (\"near\", \"far\", \"lidar360\")");
    cfg.sensor_preset = preset;
  }
  SensorSchema().ReadKeys(r, cfg.sensor);
  // A narrower field of view without an explicit span: keep the sub-sectors inside it.
  if (!t->contains("subsector_span_rad") && cfg.sensor.subsector_span_rad > cfg.sensor.fov_rad) {
    cfg.sensor.subsector_span_rad = cfg.sensor.fov_rad;
  }
  SensorSchema().Check(r, cfg.sensor);
  r.Finish();
}


}  // namespace

const base::Schema<RobotDef>& RobotSchema() {
  using R = RobotDef;
  static const base::Schema<RobotDef> s{
      "robot",
      "RobotDef",
      {Number<R>("radius_m", &R::radius_m, "m", Above(0).AtMost(2), "collision disc radius"),
       Number<R>("wheel_separation_m", &R::wheel_separation_m, "m", Above(0).AtMost(2),
                 "distance between the wheel contact points"),
       Number<R>("wheel_radius_m", &R::wheel_radius_m, "m", Above(0).AtMost(1), "for wheel angular speeds only"),
       Number<R>("mass_kg", &R::mass_kg, "kg", Above(0).Below(1e4), "base mass (+ payload), the Box2D body mass"),
       Number<R>("max_v_mps", &R::max_v_mps, "m/s", Above(0).AtMost(20), "forward speed limit, also the per-wheel speed limit"),
       Number<R>("max_w_radps", &R::max_w_radps, "rad/s", Above(0).AtMost(50), "yaw rate limit (3.141592653589793 = 180 deg/s)"),
       Number<R>("max_accel_mps2", &R::max_accel_mps2, "m/s^2", Above(0), "acceleration limit (velocity smoother)"),
       Number<R>("max_alpha_radps2", &R::max_alpha_radps2, "rad/s^2", Above(0), "yaw acceleration limit (velocity smoother)"),
       Number<R>("max_wheel_mps", &R::max_wheel_mps, "m/s", AtMostR(20), "per-wheel speed limit; <= 0: max_v_mps")},
      {{"max_w_degps", "'robot.max_w_radps' (rad/s: 180 deg/s = 3.141592653589793)"}}};
  return s;
}

const base::Schema<SensorDef>& SensorSchema() {
  using S = SensorDef;
  static const base::Schema<SensorDef> s{
      "sensor",
      "SensorDef",
      {Choice<S, S::Kind>("kind", &S::kind, {{"depth_camera", S::Kind::kDepthCamera}, {"lidar", S::Kind::kLidar}},
                          "depth_camera: range noise from depth noise; lidar: noise on the range"),
       Number<S>("fov_rad", &S::fov_rad, "rad", Above(0).AtMost(2 * kPi + 1e-12), "field of view (1.0210176124166828 = 58.5 deg)"),
       Integer<S>("num_rays", &S::num_rays, Between(1, 4096), "rays across the field of view"),
       Number<S>("mount_x_m", &S::mount_x_m, "m", Between(-1, 1), "optical centre along the base heading"),
       Number<S>("rate_hz", &S::rate_hz, "Hz", Above(0).AtMost(1000), "readings (= control steps) per second"),
       Number<S>("min_range_m", &S::min_range_m, "m", AtLeast(0), "closer is the blind spot (NaN)"),
       Number<S>(
           "max_range_m", &S::max_range_m, "m", "> min_range_m and <= 100",
           [](const S& d) { return d.max_range_m > d.min_range_m && d.max_range_m <= 100.0; }, "farthest reading"),
       Number<S>("noise_constant_m", &S::noise_constant_m, "m", AtLeast(0), "sigma = constant + quadratic z^2"),
       Number<S>("noise_quadratic_per_m", &S::noise_quadratic_per_m, "1/m", AtLeast(0), "the quadratic noise factor"),
       Number<S>(
           "subsector_span_rad", &S::subsector_span_rad, "rad", "in (0, fov_rad]",
           [](const S& d) { return d.subsector_span_rad > 0.0 && d.subsector_span_rad <= d.fov_rad + 1e-12; },
           "window of the 20 sub-sectors, centred on the heading")},
      {{"fov_deg", "'sensor.fov_rad' (radians: 58.5 deg = 1.0210176124166828)"},
       {"subsector_span_deg", "'sensor.subsector_span_rad' (radians)"}}};
  return s;
}

const base::Schema<WorldDef>& WorldSchema() {
  using W = WorldDef;
  static const base::Schema<WorldDef> s{
      "world",
      "WorldDef",
      {Number<W>("physics_dt_s", &W::physics_dt_s, "s", Above(0).AtMost(0.1),
                 "Box2D fixed step; must divide 1 / sensor.rate_hz (0.016666666666666666 = 60 Hz)"),
       Integer<W>("velocity_iterations", &W::velocity_iterations, Between(1, 100), "Box2D solver iterations"),
       Integer<W>("position_iterations", &W::position_iterations, Between(1, 100), "Box2D solver iterations"),
       Number<W>("contact_gate_m", &W::contact_gate_m, "m", AtMostR(10),
                 "step Box2D only within this distance of an obstacle; <= 0: every step (world.hpp)"),
       Number<W>(
           "static_fixture_reach_m", &W::static_fixture_reach_m, "m", "in [1, 100] or <= 0",
           [](const W& d) {
             return d.static_fixture_reach_m <= 0.0 || (d.static_fixture_reach_m >= 1.0 && d.static_fixture_reach_m <= 100.0);
           },
           "large scenes: static fixtures within this reach; <= 0: all at construction")},
      {{"hz", "'world.physics_dt_s' (seconds: hz = 60 is 0.016666666666666666)"}}};
  return s;
}

const base::Schema<OdometryDef>& OdometrySchema() {
  using O = OdometryDef;
  static const base::Schema<OdometryDef> s{
      "odometry",
      "OdometryDef",
      {Flag<O>("drift", &O::drift, "false: the controller gets the true pose; true: the drift model (odometry.hpp)"),
       Number<O>("wheel_scale_sigma", &O::wheel_scale_sigma, "-", Between(0, 0.5), "per-episode wheel scale error"),
       Number<O>("wheel_speed_sigma", &O::wheel_speed_sigma, "-", Between(0, 1), "per-step relative speed noise")},
      {}};
  return s;
}

void ReadRobotTables(Reader& root, RobotConfig& cfg, const std::string& file) {
  if (const toml::node* old = root.Node("physics")) {
    throw ParseError(file, base::toml_reader::LineOf(*old),
                     "[physics] is an old spelling (did you mean [world]? hz = 60 is physics_dt_s = 0.016666666666666666)");
  }
  base::ReadTable(root, RobotSchema(), cfg.robot);
  ReadSensorTable(root, cfg, file);
  base::ReadTable(root, WorldSchema(), cfg.world);
  base::ReadTable(root, OdometrySchema(), cfg.odometry);
  EpisodeOptions eo;
  eo.world = cfg.world;
  if (auto err = Validate(eo, cfg.sensor)) {
    const toml::table* w = root.Table("world");
    const int line = w ? Reader(*w, "world", file).Line("physics_dt_s") : root.Line("sensor");
    throw ParseError(file, line, "world.physics_dt_s: " + *err);
  }
}

void WriteRobotTables(std::ostream& o, const RobotConfig& cfg) {
  base::WriteTable(o, RobotSchema(), cfg.robot);
  o << "\n[sensor]\n";
  if (!cfg.sensor_preset.empty()) o << "preset = " << base::toml_reader::Quote(cfg.sensor_preset) << "\n";
  SensorSchema().Write(o, cfg.sensor);
  base::WriteTable(o, WorldSchema(), cfg.world);
  base::WriteTable(o, OdometrySchema(), cfg.odometry);
}

std::string RobotConfigReference() {
  std::string out = "### `[robot]` (sim/robot.hpp RobotDef)\n\n" + RobotSchema().Reference(RobotDef{});
  out += "\n### `[sensor]` (sim/sensor.hpp SensorDef)\n\n";
  out += "`preset` = `\"near\"` (the defaults below) | `\"far\"` | `\"lidar360\"` is applied first; the keys below "
         "override it.\n\n";
  out += SensorSchema().Reference(SensorDef{});
  out += "\n### `[world]` (sim/world.hpp WorldDef)\n\n" + WorldSchema().Reference(WorldDef{});
  out += "\n### `[odometry]` (sim/odometry.hpp OdometryDef)\n\n" + OdometrySchema().Reference(OdometryDef{});
  return out;
}

RobotConfig ParseRobotConfigToml(const std::string& text, const std::string& file) {
  const toml::table root = base::toml_reader::ParseToml(text, file);
  Reader r(root, "", file);
  RobotConfig cfg;
  r.String("name", cfg.name);
  ReadRobotTables(r, cfg, file);
  r.Finish();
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
