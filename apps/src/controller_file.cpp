#include "flctune/apps/controller_file.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "flctune/control/fuzzy_controller.hpp"
#include "flctune/core/formats.hpp"
#include "flctune/sim/dwa.hpp"
#include "flctune/base/toml_reader.hpp"

namespace flctune::apps {

namespace fs = std::filesystem;
using namespace base::toml_reader;

namespace {

constexpr double kDeg = 3.141592653589793 / 180.0;

// The TOML key of an options field, for the line of a Validate() message
// ("PerceptionOptions::memory_s = -1; ..." names `memory_s`).
std::string FieldOf(const std::string& message) {
  const std::size_t eq = message.find(" = ");
  const std::size_t colons = message.rfind("::", eq);
  if (eq == std::string::npos || colons == std::string::npos) return "";
  return message.substr(colons + 2, eq - colons - 2);
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParseError(path, 0, "cannot open the controller file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void ReadPerception(Reader& root, const std::string& file, sim::PerceptionOptions& o) {
  const toml::table* t = root.Table("perception");
  if (!t) return;
  Reader r(*t, "perception", file);
  r.Double("memory_s", o.memory_s);
  r.Double("memory_range_m", o.memory_range_m);
  r.Double("memory_cell_m", o.memory_cell_m);
  r.Double("clear_margin_m", o.clear_margin_m);
  r.Double("clear_width_m", o.clear_width_m);
  r.Double("clear_nan_beyond_m", o.clear_nan_beyond_m);
  r.Int("capacity", o.capacity);
  std::string sectors;
  if (r.String("sectors", sectors)) {
    if (sectors != "sensor" && sectors != "custom") r.Fail("sectors", "= \"" + sectors + "\"; expected \"sensor\" or \"custom\"");
    o.custom_sectors = sectors == "custom";
  }
  double deg = 0.0;
  const char* angle_keys[] = {"center_deg", "outer_deg", "obstacle_deg"};
  double* angle_fields[] = {&o.center_half_rad, &o.side_outer_rad, &o.obstacle_half_rad};
  for (int k = 0; k < 3; ++k) {
    if (r.Double(angle_keys[k], deg)) {
      if (!o.custom_sectors) r.Fail(angle_keys[k], "needs sectors = \"custom\" (the sensor's own sectors have fixed angles)");
      *angle_fields[k] = deg * kDeg;
    }
  }
  if (r.Double("obstacle_band_m", o.obstacle_band_m) && !o.custom_sectors) {
    r.Fail("obstacle_band_m", "needs sectors = \"custom\"");
  }
  if (auto e = sim::Validate(o)) {
    static const std::map<std::string, std::string> keys = {
        {"center_half_rad", "center_deg"}, {"side_outer_rad", "outer_deg"}, {"obstacle_half_rad", "obstacle_deg"}};
    std::string key = FieldOf(*e);
    if (keys.count(key)) key = keys.at(key);
    r.Fail(key, *e);
  }
  r.Finish();
}

int ReadGuidance(Reader& root, const std::string& file, sim::GuidanceOptions& o) {
  const toml::table* t = root.Table("guidance");
  if (!t) return 0;
  Reader r(*t, "guidance", file);
  std::string mode;
  int mode_line = 0;
  if (r.String("mode", mode)) {
    mode_line = r.Line("mode");
    try {
      o.mode = sim::GuidanceModeFromString(mode);
    } catch (const std::invalid_argument& e) {
      r.Fail("mode", e.what());
    }
  }
  r.Double("lookahead_m", o.lookahead_m);
  r.Bool("observe_in_map_mode", o.observe_in_map_mode);
  r.Double("update_period_s", o.update_period_s);
  r.Double("replan_distance_m", o.replan_distance_m);
  r.Double("replan_lookahead_m", o.replan_lookahead_m);
  r.Double("min_replan_interval_s", o.min_replan_interval_s);
  r.Double("stuck_s", o.stuck_s);
  r.Double("online_margin_m", o.online_margin_m);
  r.Double("clear_nan_beyond_m", o.clear_nan_beyond_m);
  r.Double("resolution_m", o.planner.resolution_m);
  r.Double("margin_m", o.planner.margin_m);
  r.Double("cost_radius_m", o.planner.cost_radius_m);
  r.Double("cost_weight", o.planner.cost_weight);
  r.Double("heuristic_weight", o.planner.heuristic_weight);
  r.Double("escape_m", o.planner.escape_m);
  if (auto e = sim::Validate(o)) r.Fail(FieldOf(*e), *e);
  r.Finish();
  return mode_line ? mode_line : r.TableLine();
}

// [dwa]: every key of sim::DwaOptions under its own name (read and written
// from this one list).
struct DwaDoubleKey {
  const char* key;
  double sim::DwaOptions::*field;
};
constexpr DwaDoubleKey kDwaDoubles[] = {
    {"sim_time_s", &sim::DwaOptions::sim_time_s},
    {"sim_period_s", &sim::DwaOptions::sim_period_s},
    {"sim_granularity_m", &sim::DwaOptions::sim_granularity_m},
    {"angular_sim_granularity_rad", &sim::DwaOptions::angular_sim_granularity_rad},
    {"min_trans_vel_mps", &sim::DwaOptions::min_trans_vel_mps},
    {"min_rot_vel_radps", &sim::DwaOptions::min_rot_vel_radps},
    {"path_distance_bias", &sim::DwaOptions::path_distance_bias},
    {"goal_distance_bias", &sim::DwaOptions::goal_distance_bias},
    {"occdist_scale", &sim::DwaOptions::occdist_scale},
    {"forward_point_distance_m", &sim::DwaOptions::forward_point_distance_m},
    {"xy_goal_tolerance_m", &sim::DwaOptions::xy_goal_tolerance_m},
    {"footprint_padding_m", &sim::DwaOptions::footprint_padding_m},
    {"costmap_resolution_m", &sim::DwaOptions::costmap_resolution_m},
    {"inflation_radius_m", &sim::DwaOptions::inflation_radius_m},
    {"cost_scaling_factor", &sim::DwaOptions::cost_scaling_factor},
    {"local_costmap_m", &sim::DwaOptions::local_costmap_m},
    {"rotate_after_s", &sim::DwaOptions::rotate_after_s},
    {"rotate_vel_radps", &sim::DwaOptions::rotate_vel_radps},
};
struct DwaIntKey {
  const char* key;
  int sim::DwaOptions::*field;
};
constexpr DwaIntKey kDwaInts[] = {{"vx_samples", &sim::DwaOptions::vx_samples},
                                  {"vth_samples", &sim::DwaOptions::vth_samples}};

sim::DwaOptions ReadDwa(const toml::table& t, const std::string& file) {
  sim::DwaOptions o;
  Reader r(t, "dwa", file);
  for (const DwaDoubleKey& k : kDwaDoubles) r.Double(k.key, o.*k.field);
  for (const DwaIntKey& k : kDwaInts) r.Int(k.key, o.*k.field);
  if (auto e = sim::Validate(o)) r.Fail(FieldOf(*e), *e);
  r.Finish();
  return o;
}

}  // namespace

bool IsControllerToml(const std::string& path) { return fs::path(path).extension() == ".toml"; }

ControllerFile ParseControllerToml(const std::string& text, const std::string& file) {
  toml::table root;
  try {
    root = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    throw ParseError(file, static_cast<int>(e.source().begin.line), std::string(e.description()));
  }
  ControllerFile c;
  c.path = file;
  Reader r(root, "", file);
  r.String("description", c.description);
  std::string rules;
  const bool has_rules = r.String("rules", rules);
  if (const toml::table* dwa = r.Table("dwa")) {
    if (has_rules) r.Fail("rules", "a DWA controller ([dwa]) has no rule set; remove `rules` or `[dwa]`");
    c.dwa = ReadDwa(*dwa, file);
    c.dwa_line = r.Line("dwa");
  } else if (!has_rules) {
    throw ParseError(file, 1, "rules: missing (the rule set this controller runs, e.g. \"paper_handmade.fll\"; "
                              "or a [dwa] table for the DWA baseline)");
  } else {
    fs::path p(rules);
    if (p.is_relative()) p = fs::path(file).parent_path() / p;
    c.rules_path = p.lexically_normal().string();
    if (c.rules_path == c.path) r.Fail("rules", "names the controller file itself");
    if (IsControllerToml(c.rules_path)) r.Fail("rules", "must be a rule set (.fll, .fis, .fcl, .json), not a controller TOML");
    std::error_code ec;
    if (!fs::is_regular_file(c.rules_path, ec)) r.Fail("rules", "rule set file '" + c.rules_path + "' does not exist");
    try {
      c.rules = core::ReadRuleSetFile(c.rules_path);
    } catch (const std::exception& e) {
      r.Fail("rules", e.what());
    }
  }
  ReadPerception(r, file, c.pipeline.perception);
  c.mode_line = ReadGuidance(r, file, c.pipeline.guidance);
  if (c.dwa && !(c.pipeline.perception.memory_s > 0.0)) {
    throw ParseError(file, c.dwa_line,
                     "dwa: the DWA builds its costmap from the obstacle memory: [perception] memory_s must be > 0");
  }
  r.Finish();
  return c;
}

ControllerFile LoadControllerFile(const std::string& path) {
  if (IsControllerToml(path)) return ParseControllerToml(ReadText(path), path);
  ControllerFile c;
  c.path = path;
  c.rules_path = path;
  c.rules = core::ReadRuleSetFile(path);
  return c;
}

std::string WriteControllerToml(const std::string& description, const std::string& rules_ref,
                                const sim::PipelineOptions& pipeline, const std::optional<sim::DwaOptions>& dwa) {
  const sim::PerceptionOptions& p = pipeline.perception;
  const sim::GuidanceOptions& g = pipeline.guidance;
  std::ostringstream o;
  o << "# A flctune controller (apps/include/flctune/apps/controller_file.hpp): a rule set\n"
       "# (or the DWA baseline) and the navigation pipeline around it. Every key is written.\n";
  o << "description = " << Quote(description) << "\n";
  if (dwa) {
    o << "\n[dwa]\n";
    for (const DwaDoubleKey& k : kDwaDoubles) o << k.key << " = " << F((*dwa).*k.field) << "\n";
    for (const DwaIntKey& k : kDwaInts) o << k.key << " = " << (*dwa).*k.field << "\n";
  } else {
    o << "rules = " << Quote(rules_ref) << "\n";
  }
  o << "\n[perception]\n";
  o << "memory_s = " << F(p.memory_s) << "\nmemory_range_m = " << F(p.memory_range_m)
    << "\nmemory_cell_m = " << F(p.memory_cell_m) << "\nclear_margin_m = " << F(p.clear_margin_m)
    << "\nclear_width_m = " << F(p.clear_width_m) << "\nclear_nan_beyond_m = " << F(p.clear_nan_beyond_m)
    << "\ncapacity = " << p.capacity << "\nsectors = " << Quote(p.custom_sectors ? "custom" : "sensor") << "\n";
  if (p.custom_sectors) {
    o << "center_deg = " << F(p.center_half_rad / kDeg) << "\nouter_deg = " << F(p.side_outer_rad / kDeg)
      << "\nobstacle_deg = " << F(p.obstacle_half_rad / kDeg) << "\nobstacle_band_m = " << F(p.obstacle_band_m) << "\n";
  }
  o << "\n[guidance]\nmode = " << Quote(sim::ToString(g.mode)) << "\nlookahead_m = " << F(g.lookahead_m)
    << "\nobserve_in_map_mode = " << B(g.observe_in_map_mode) << "\nupdate_period_s = " << F(g.update_period_s)
    << "\nreplan_distance_m = " << F(g.replan_distance_m) << "\nreplan_lookahead_m = " << F(g.replan_lookahead_m)
    << "\nmin_replan_interval_s = " << F(g.min_replan_interval_s) << "\nstuck_s = " << F(g.stuck_s)
    << "\nonline_margin_m = " << F(g.online_margin_m) << "\nclear_nan_beyond_m = " << F(g.clear_nan_beyond_m)
    << "\nresolution_m = " << F(g.planner.resolution_m) << "\nmargin_m = " << F(g.planner.margin_m)
    << "\ncost_radius_m = " << F(g.planner.cost_radius_m) << "\ncost_weight = " << F(g.planner.cost_weight)
    << "\nheuristic_weight = " << F(g.planner.heuristic_weight) << "\nescape_m = " << F(g.planner.escape_m) << "\n";
  return o.str();
}

sim::PipelineOptions PipelineForRobot(sim::PipelineOptions pipeline, const sim::RobotDef& robot) {
  pipeline.guidance.planner.robot_radius_m = robot.radius_m;
  return pipeline;
}

sim::ControllerFactory MakeControllerFactory(std::shared_ptr<const core::NavigationController> rules,
                                             const sim::PipelineOptions& pipeline, const sim::RobotDef& robot,
                                             const sim::SensorDef& sensor) {
  return sim::MakePipelineFactory(control::MakeFuzzyControllerFactory(std::move(rules)), PipelineForRobot(pipeline, robot),
                                  sensor);
}

sim::ControllerFactory MakeDwaControllerFactory(const sim::DwaOptions& dwa, const sim::PipelineOptions& pipeline,
                                                const sim::RobotDef& robot, const sim::SensorDef& sensor) {
  return sim::MakeDwaFactory(dwa, PipelineForRobot(pipeline, robot), robot, sensor);
}

std::shared_ptr<const core::NavigationController> MakeNavigationController(const ControllerFile& c,
                                                                          const sim::RobotConfig& robot) {
  if (c.dwa) throw std::invalid_argument(c.path + ": a DWA controller ([dwa]) has no rule set");
  try {
    return std::make_shared<const core::NavigationController>(
        c.rules, control::NavigationOptionsFor(robot.robot, robot.sensor, c.pipeline.perception));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(c.rules_path + ": " + e.what());
  }
}

sim::ControllerFactory MakeControllerFactory(const ControllerFile& c, const sim::RobotConfig& robot) {
  if (c.dwa) {
    try {
      return MakeDwaControllerFactory(*c.dwa, c.pipeline, robot.robot, robot.sensor);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(c.path + ": " + e.what());
    }
  }
  return MakeControllerFactory(MakeNavigationController(c, robot), c.pipeline, robot.robot, robot.sensor);
}

void CheckControllerOnScenarios(const ControllerFile& c, const std::vector<sim::Scenario>& scenarios,
                                const sim::RobotDef& robot) {
  const sim::PipelineOptions p = PipelineForRobot(c.pipeline, robot);
  for (const sim::Scenario& s : scenarios) {
    if (auto e = sim::CheckGuidance(s, p.guidance)) throw ParseError(c.path, c.mode_line, "guidance.mode: " + *e);
  }
}

}  // namespace flctune::apps
