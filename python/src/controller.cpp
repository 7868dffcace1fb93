#include "controller.hpp"

#include <stdexcept>
#include <utility>

namespace flctune::python {

Controller::Controller(apps::ControllerFile f, sim::RobotConfig r, std::string rp)
    : file(std::move(f)), robot(std::move(r)), robot_path(std::move(rp)) {
  try {
    navigation = apps::MakeNavigationController(file, robot);
    scratch = std::make_unique<core::NavigationScratch>(navigation->MakeScratch());
  } catch (const std::invalid_argument& e) {
    navigation_error = e.what();  // infer and export still work
  }
}

}  // namespace flctune::python
