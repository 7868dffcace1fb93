// `flctune export CONTROLLER --format c -o DIR` and the Python module's
// Controller.export(DIR, "c"): NAME.h and NAME.c (core/export_c.hpp) for a
// controller file.
//
// What is exported: the rule set (NAME_infer, NAME_infer_r) and, when the
// rule set has the navigation schema, NAME_command: the NaN policy, fusion
// and limits of core::NavigationController with the NavigationOptions of
// the robot (control::NavigationOptionsFor), after the controller's perception
// and guidance stages (control/export_c_stages.hpp: the obstacle memory and
// custom sectors bit for bit; guidance follows a path given with each
// observation, the C code does not plan). Refused with a message: the DWA
// baseline, and stages on a rule set without the navigation schema.
#pragma once

#include <string>
#include <vector>

#include "flctune/apps/controller_file.hpp"
#include "flctune/sim/robot_config.hpp"

namespace flctune::apps {

struct CExportResult {
  std::vector<std::string> files;  // DIR/NAME.h, DIR/NAME.c
  bool has_command = false;        // NAME_command written (navigation schema present)
};

// The default NAME: the controller file's stem, non-identifier characters
// replaced by _ (a leading digit gets a _ in front).
std::string DefaultCName(const std::string& controller_path);

// Writes DIR/NAME.h and DIR/NAME.c (each atomically; DIR is created).
// Throws std::invalid_argument "CONTROLLER: C export: ..." for what is not
// supported, std::runtime_error for I/O errors.
CExportResult WriteCExport(const ControllerFile& controller, const sim::RobotConfig& robot, const std::string& dir,
                           const std::string& name);

}  // namespace flctune::apps
