#include "flctune/apps/export_c.hpp"

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "flctune/base/atomic_file.hpp"
#include "flctune/control/export_c_stages.hpp"
#include "flctune/control/fuzzy_controller.hpp"
#include "flctune/core/export_c.hpp"

namespace flctune::apps {

std::string DefaultCName(const std::string& controller_path) {
  std::string name = std::filesystem::path(controller_path).stem().string();
  for (char& c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    if (!ok) c = '_';
  }
  if (name.empty() || (name[0] >= '0' && name[0] <= '9')) name = "_" + name;
  return name.substr(0, 64);
}

CExportResult WriteCExport(const ControllerFile& controller, const sim::RobotConfig& robot, const std::string& dir,
                           const std::string& name) {
  const std::string who = controller.path.empty() ? controller.rules_path : controller.path;
  if (controller.is_dwa()) {
    throw std::invalid_argument(who + ": C export: not supported: the DWA baseline ([dwa]: not a rule set)");
  }
  CExportResult result;
  core::CSource source;
  try {
    bool schema = true;
    try {
      core::NavigationSchema::Resolve(controller.rules);
    } catch (const std::invalid_argument& e) {
      if (!controller.pipeline.identity()) {  // the stages feed NAME_command, which needs the schema
        throw std::invalid_argument(std::string("C export: the perception and guidance stages need a navigation rule set: ") +
                                    e.what());
      }
      schema = false;  // not a navigation rule set: the engine alone
    }
    source = schema ? core::ExportC(controller.rules,
                                    control::NavigationOptionsFor(robot.robot, robot.sensor, controller.pipeline.perception),
                                    name, controller.rules_path,
                                    control::PipelineCStages(controller.pipeline, robot.sensor, name))
                    : core::ExportC(controller.rules, name, controller.rules_path);
    result.has_command = schema;
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(who + ": " + e.what());
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create the directory: " + ec.message());
  const std::string base = (std::filesystem::path(dir) / name).string();
  WriteFileAtomic(base + ".h", source.header);
  WriteFileAtomic(base + ".c", source.source);
  result.files = {base + ".h", base + ".c"};
  return result;
}

}  // namespace flctune::apps
