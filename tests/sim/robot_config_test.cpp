// Robot config TOML: the committed configs load, bad input gives file:line.
#include "flctune/sim/robot_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace flctune::sim {
namespace {

std::string ErrorOf(const std::string& text) {
  try {
    ParseRobotConfigToml(text, "r.toml");
  } catch (const ParseError& e) {
    return e.what();
  }
  return "no error";
}

TEST(RobotConfig, CommittedConfigsLoad) {
  const std::string dir = std::string(FLCTUNE_SOURCE_DIR) + "/configs/robots/";
  const RobotConfig tb2 = LoadRobotConfig(dir + "turtlebot2.toml");
  EXPECT_EQ(tb2.name, "turtlebot2");
  EXPECT_DOUBLE_EQ(tb2.robot.radius_m, 0.178);
  EXPECT_NEAR(tb2.robot.max_w_radps, 3.141592653589793, 1e-12);
  EXPECT_DOUBLE_EQ(tb2.sensor.mount_x_m, -0.087);
  EXPECT_NEAR(tb2.world.physics_dt_s, 1.0 / 60.0, 1e-15);
  const RobotConfig far = LoadRobotConfig(dir + "turtlebot2_far_mode.toml");
  EXPECT_DOUBLE_EQ(far.sensor.min_range_m, 0.8);
  EXPECT_DOUBLE_EQ(far.sensor.max_range_m, 4.0);
  const RobotConfig lidar = LoadRobotConfig(dir + "turtlebot3_lidar.toml");
  EXPECT_EQ(lidar.sensor.kind, SensorDef::Kind::kLidar);
  EXPECT_EQ(lidar.sensor.num_rays, 360);
}

TEST(RobotConfig, EmptyIsTheDefaults) {
  const RobotConfig c = ParseRobotConfigToml("", "empty.toml");
  EXPECT_DOUBLE_EQ(c.robot.max_v_mps, RobotDef{}.max_v_mps);
  EXPECT_EQ(c.sensor.num_rays, 20);
}

TEST(RobotConfig, LocatedErrors) {
  EXPECT_EQ(ErrorOf("[robot]\nradius_m = 0.2\nradius = 0.3\n"),
            "r.toml:3: unknown key 'robot.radius' (did you mean 'robot.radius_m'?)");
  EXPECT_EQ(ErrorOf("[robot]\n\nmax_v_mps = \"fast\"\n"), "r.toml:3: robot.max_v_mps: expected a number, found a string");
  EXPECT_EQ(ErrorOf("[sensor]\nnum_rays = 2.5\n"), "r.toml:2: sensor.num_rays: expected an integer, found a float");
  EXPECT_EQ(ErrorOf("[sensor]\nmin_range_m = 0.4\nmax_range_m = 0.1\n"),
            "r.toml:3: sensor.max_range_m: SensorDef::max_range_m = 0.1; must be > min_range_m and <= 100");
  EXPECT_EQ(ErrorOf("[robot]\nmass_kg = -1\n"), "r.toml:2: robot.mass_kg: RobotDef::mass_kg = -1; must be in (0, 10000)");
  EXPECT_EQ(ErrorOf("[world]\nvelocity_iterations = 8\nphysics_dt_s = 0.0222\n")
                .rfind("r.toml:3: world.physics_dt_s: EpisodeOptions::world.physics_dt_s", 0),
            0u);
  EXPECT_EQ(ErrorOf("[sensor]\nkind = \"sonar\"\n"), "r.toml:2: sensor.kind: 'sonar' is not one of \"depth_camera\", \"lidar\"");
  EXPECT_EQ(ErrorOf("[robt]\n"), "r.toml:1: unknown key 'robt' (did you mean 'robot'?)");
  EXPECT_EQ(ErrorOf("[robot\n").rfind("r.toml:1:", 0), 0u);  // TOML syntax
  EXPECT_THROW(LoadRobotConfig("/nonexistent/robot.toml"), ParseError);
}

// The keys robot files used before the one schema (issue 16) are refused
// with the new key, never read with a guessed unit.
TEST(RobotConfig, OldSpellingsNameTheNewKey) {
  EXPECT_EQ(ErrorOf("[robot]\nmax_w_degps = 180\n"),
            "r.toml:2: 'robot.max_w_degps' is an old spelling (did you mean 'robot.max_w_radps' (rad/s: 180 deg/s = "
            "3.141592653589793)?)");
  EXPECT_NE(ErrorOf("[sensor]\nfov_deg = 58.5\n").find("r.toml:2: 'sensor.fov_deg' is an old spelling (did you mean 'sensor.fov_rad'"),
            std::string::npos);
  EXPECT_NE(ErrorOf("[sensor]\nsubsector_span_deg = 30\n").find("did you mean 'sensor.subsector_span_rad'"), std::string::npos);
  EXPECT_NE(ErrorOf("[world]\nhz = 60\n").find("r.toml:2: 'world.hz' is an old spelling (did you mean 'world.physics_dt_s'"),
            std::string::npos);
  EXPECT_NE(ErrorOf("\n[physics]\nhz = 60\n").find("r.toml:2: [physics] is an old spelling (did you mean [world]?"),
            std::string::npos);
  EXPECT_EQ(ErrorOf("[sensor]\npreset = \"lidar\"\n"),
            "r.toml:2: sensor.preset: 'lidar' is an old spelling (did you mean \"lidar360\"?)");
}

// Every field of the four tables set to a value other than its default:
// write -> parse gives the same structs (compared through the writer, field
// by field), and writing again gives the same bytes.
TEST(RobotConfig, EveryFieldNonDefaultRoundTrips) {
  RobotConfig c;
  c.robot.radius_m = 0.25;
  c.robot.wheel_separation_m = 0.31;
  c.robot.wheel_radius_m = 0.05;
  c.robot.mass_kg = 7.5;
  c.robot.max_v_mps = 0.55;
  c.robot.max_w_radps = 2.0;
  c.robot.max_accel_mps2 = 0.75;
  c.robot.max_alpha_radps2 = 1.5;
  c.robot.max_wheel_mps = 0.6;
  c.sensor_preset = "far";
  c.sensor.kind = SensorDef::Kind::kLidar;
  c.sensor.fov_rad = 1.5;
  c.sensor.num_rays = 40;
  c.sensor.mount_x_m = 0.01;
  c.sensor.rate_hz = 20.0;
  c.sensor.min_range_m = 0.2;
  c.sensor.max_range_m = 5.5;
  c.sensor.noise_constant_m = 0.003;
  c.sensor.noise_quadratic_per_m = 2e-3;
  c.sensor.subsector_span_rad = 1.25;
  c.world.physics_dt_s = 0.0125;  // 4 steps per 1/20 s
  c.world.velocity_iterations = 6;
  c.world.position_iterations = 2;
  c.world.contact_gate_m = 0.0;
  c.world.static_fixture_reach_m = 2.5;
  c.odometry.drift = true;
  c.odometry.wheel_scale_sigma = 0.02;
  c.odometry.wheel_speed_sigma = 0.1;
  const RobotConfig defaults;
  auto every_field_differs = [](const auto& schema, const auto& value, const auto& def) {
    for (const auto& f : schema.fields) EXPECT_NE(f.write(value), f.write(def)) << schema.table << "." << f.key;
  };
  every_field_differs(RobotSchema(), c.robot, defaults.robot);
  every_field_differs(SensorSchema(), c.sensor, defaults.sensor);
  every_field_differs(WorldSchema(), c.world, defaults.world);
  every_field_differs(OdometrySchema(), c.odometry, defaults.odometry);

  std::ostringstream text;
  WriteRobotTables(text, c);
  const RobotConfig back = ParseRobotConfigToml(text.str(), "written.toml");
  std::ostringstream again;
  WriteRobotTables(again, back);
  EXPECT_EQ(again.str(), text.str());
  EXPECT_EQ(back.sensor_preset, "far");
  EXPECT_EQ(back.world.contact_gate_m, 0.0);
  EXPECT_EQ(back.sensor.subsector_span_rad, 1.25);
  EXPECT_TRUE(back.odometry.drift);
}

// The Validate() of each def is its table's: one rule per field.
TEST(RobotConfig, ValidateIsTheTable) {
  RobotDef r;
  r.radius_m = 3.0;
  EXPECT_EQ(Validate(r).value_or(""), "RobotDef::radius_m = 3; must be in (0, 2]");
  SensorDef s;
  s.subsector_span_rad = 2.0;
  EXPECT_EQ(Validate(s).value_or(""), "SensorDef::subsector_span_rad = 2; must be in (0, fov_rad]");
  WorldDef w;
  w.static_fixture_reach_m = 0.5;
  EXPECT_EQ(Validate(w).value_or(""), "WorldDef::static_fixture_reach_m = 0.5; must be in [1, 100] or <= 0");
  OdometryDef o;
  o.wheel_speed_sigma = 2.0;
  EXPECT_EQ(Validate(o).value_or(""), "OdometryDef::wheel_speed_sigma = 2; must be in [0, 1]");
}

// configs/robots/README.md holds the reference the field tables generate.
TEST(RobotConfig, ReferenceDocsAreTheTables) {
  std::ifstream in(std::string(FLCTUNE_SOURCE_DIR) + "/configs/robots/README.md");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string doc = ss.str();
  const std::string begin = "<!-- schema: generated from the field tables (sim/src/robot_config.cpp) -->\n";
  const std::string end = "<!-- /schema -->";
  const std::size_t a = doc.find(begin), b = doc.find(end);
  ASSERT_NE(a, std::string::npos);
  ASSERT_NE(b, std::string::npos);
  EXPECT_EQ(doc.substr(a + begin.size(), b - a - begin.size()), RobotConfigReference())
      << "configs/robots/README.md is stale; between the markers it should read:\n"
      << RobotConfigReference();
}

}  // namespace
}  // namespace flctune::sim
