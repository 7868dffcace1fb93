// flctune.scenarios, flctune.Scenarios and flctune.evaluate.
#include <pybind11/stl.h>

#include <memory>

#include "bindings.hpp"
#include "controller.hpp"
#include "flctune/apps/sim_setup.hpp"

namespace flctune::python {

void BindEvaluation(py::module_& m) {
  py::class_<Scenarios>(m, "Scenarios", "A scenario set (flctune.scenarios).")
      .def_property_readonly("spec", [](const Scenarios& s) { return s.spec; })
      .def_property_readonly("names",
                             [](const Scenarios& s) {
                               std::vector<std::string> names;
                               for (const sim::Scenario& sc : s.scenarios) names.push_back(sc.name);
                               return names;
                             })
      .def("__len__", [](const Scenarios& s) { return s.scenarios.size(); });

  m.def(
      "scenarios",
      [](const std::string& spec, const std::string& robot) {
        auto s = std::make_unique<Scenarios>();
        s->spec = spec;
        s->robot_path = robot;
        s->scenarios = apps::LoadScenariosFor(spec, apps::LoadRobotOrDefault(robot));
        return s;
      },
      py::arg("spec"), py::arg("robot") = "",
      "A scenario set: a TOML file (configs/scenarios) or a shorthand such as 'room:count=20,seed=1'.");

  m.def(
      "evaluate",
      [](const Controller& c, const Scenarios& s, std::uint64_t seed, int threads, bool noise) {
        // The set as the controller's robot sees it (its radius shapes the reachability check).
        std::vector<sim::Scenario> scenarios =
            s.robot_path == c.robot_path ? s.scenarios : apps::LoadScenariosFor(s.spec, c.robot);
        std::string text;
        {
          py::gil_scoped_release release;
          const apps::SimSetup setup = apps::MakeSimSetup(c.robot, c.file, std::move(scenarios));
          sim::BatchOptions b = apps::BatchOptionsFor(setup, seed, noise);
          b.threads = threads;
          const auto results = sim::RunBatch({setup.factory}, setup.scenarios, setup.config.robot, setup.config.sensor, b);
          text = apps::EvaluationJson(setup, c.file.path, s.spec, seed, noise, results).dump();
        }
        return FromJson(text);
      },
      py::arg("controller"), py::arg("scenarios"), py::arg("seed") = 1, py::arg("threads") = 0, py::arg("noise") = true,
      "Run the controller on every scenario (as `flctune eval`, OpenMP over episodes, the GIL released).\n"
      "Returns the dict of `flctune eval --json`: controller, scenarios, robot, seed, sensor_noise,\n"
      "aggregates {episodes, success_rate, ...} and episodes [{index, name, outcome, time_s, ...}].");
}

}  // namespace flctune::python
