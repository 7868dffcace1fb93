// flctune.scenarios, flctune.Scenarios and flctune.evaluate.
#include <pybind11/stl.h>

#include <memory>
#include <string>

#include "bindings.hpp"
#include "controller.hpp"
#include "flctune/apps/sim_setup.hpp"

namespace flctune::python {
namespace {

py::tuple XY(const sim::Vec2& v) { return py::make_tuple(v.x_m, v.y_m); }

// One scenario's geometry, for plots (metres, radians; obstacles at their start position).
py::dict ScenarioDict(const sim::Scenario& s) {
  py::dict d;
  d["name"] = s.name;
  d["start"] = py::make_tuple(s.start.x_m, s.start.y_m, s.start.yaw_rad);
  d["goal"] = XY(s.goal);
  d["min_corner"] = XY(s.min_corner);
  d["max_corner"] = XY(s.max_corner);
  d["timeout_s"] = s.timeout_s;
  py::list obstacles;
  for (const sim::Obstacle& o : s.obstacles) {
    py::dict e;
    e["moving"] = o.moving();
    switch (o.shape) {
      case sim::Obstacle::Shape::kBox:
        e["shape"] = "box";
        e["center"] = py::make_tuple(o.pose.x_m, o.pose.y_m);
        e["yaw_rad"] = o.pose.yaw_rad;
        e["half_size"] = py::make_tuple(o.half_width_m, o.half_height_m);
        break;
      case sim::Obstacle::Shape::kCircle:
        e["shape"] = "circle";
        e["center"] = py::make_tuple(o.pose.x_m, o.pose.y_m);
        e["radius_m"] = o.radius_m;
        break;
      case sim::Obstacle::Shape::kSegment:
        e["shape"] = "segment";
        e["a"] = XY(o.a);
        e["b"] = XY(o.b);
        break;
    }
    obstacles.append(e);
  }
  d["obstacles"] = obstacles;
  return d;
}

}  // namespace

void BindEvaluation(py::module_& m) {
  py::class_<Scenarios>(m, "Scenarios", "A scenario set (flctune.scenarios).")
      .def_property_readonly("spec", [](const Scenarios& s) { return s.spec; })
      .def_property_readonly("names",
                             [](const Scenarios& s) {
                               std::vector<std::string> names;
                               for (const sim::Scenario& sc : s.scenarios) names.push_back(sc.name);
                               return names;
                             })
      .def("__len__", [](const Scenarios& s) { return s.scenarios.size(); })
      .def(
          "__getitem__",
          [](const Scenarios& s, long long i) {
            const long long n = static_cast<long long>(s.scenarios.size());
            if (i < 0) i += n;
            if (i < 0 || i >= n) throw py::index_error("scenario index out of range (the set has " + std::to_string(n) + ")");
            return ScenarioDict(s.scenarios[static_cast<std::size_t>(i)]);
          },
          py::arg("index"),
          "Scenario i as a dict: name, start (x, y, yaw), goal, min_corner, max_corner, timeout_s, obstacles\n"
          "[{shape: box|circle|segment, center, yaw_rad, half_size | radius_m | a, b; moving}].");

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
