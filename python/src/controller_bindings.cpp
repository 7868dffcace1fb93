// flctune.load and flctune.Controller.
#include <pybind11/stl.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <stdexcept>

#include "bindings.hpp"
#include "controller.hpp"
#include "flctune/apps/export_c.hpp"
#include "flctune/apps/infer.hpp"
#include "flctune/apps/sim_setup.hpp"
#include "flctune/base/atomic_file.hpp"
#include "flctune/core/formats.hpp"
#include "flctune/core/membership.hpp"

namespace flctune::python {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<std::string> InputNames(const Controller& c) {
  std::vector<std::string> names;
  for (const core::InputVariable& v : c.file.rules.inputs) names.push_back(v.name);
  return names;
}
std::vector<std::string> OutputNames(const Controller& c) {
  std::vector<std::string> names;
  for (const core::OutputVariable& v : c.file.rules.outputs) names.push_back(v.name);
  return names;
}

// A dict of scalars or equally long 1-D sequences, in `names` order, as
// rows; *scalar: every value was a scalar.
std::vector<double> DictRows(const py::dict& d, const std::vector<std::string>& names, const std::string& what,
                             std::size_t* rows, bool* scalar) {
  std::string missing;
  for (const std::string& n : names) {
    if (!d.contains(n)) missing += (missing.empty() ? "" : ", ") + n;
  }
  if (!missing.empty()) throw std::invalid_argument(what + ": missing keys: " + missing);
  std::vector<py::array_t<double, py::array::c_style | py::array::forcecast>> columns;
  *rows = 1;
  *scalar = true;
  bool sized = false;
  for (const std::string& n : names) {
    auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(d[n.c_str()]);
    if (!a) throw std::invalid_argument(what + ": '" + n + "' is not a number or a sequence of numbers");
    if (a.ndim() > 1) throw std::invalid_argument(what + ": '" + n + "' must be a scalar or 1-D");
    if (a.ndim() == 1) {
      *scalar = false;
      const std::size_t len = static_cast<std::size_t>(a.shape(0));
      if (sized && len != *rows) {
        throw std::invalid_argument(what + ": '" + n + "' has " + std::to_string(len) + " values, others " +
                                    std::to_string(*rows));
      }
      *rows = len;
      sized = true;
    }
    columns.push_back(a);
  }
  std::vector<double> out(*rows * names.size());
  for (std::size_t j = 0; j < names.size(); ++j) {
    const double* p = columns[j].data();
    for (std::size_t r = 0; r < *rows; ++r) out[r * names.size() + j] = columns[j].ndim() == 0 ? p[0] : p[r];
  }
  return out;
}

py::object Infer(const Controller& c, const py::object& x) {
  const std::vector<std::string> in = InputNames(c), out = OutputNames(c);
  std::size_t rows = 0;
  std::vector<double> data;
  bool as_dict = py::isinstance<py::dict>(x), one = false;
  if (as_dict) {
    data = DictRows(x.cast<py::dict>(), in, "infer", &rows, &one);
  } else {
    data = Rows(py::array::ensure(x), in.size(), "infer", &rows, &one);
  }
  std::vector<double> y;
  {
    py::gil_scoped_release release;
    y = apps::InferRows(c.file.rules, data.data(), rows);
  }
  if (as_dict) {
    py::dict result;
    for (std::size_t j = 0; j < out.size(); ++j) {
      if (one) {
        result[out[j].c_str()] = y[j];
        continue;
      }
      py::array_t<double> col(static_cast<py::ssize_t>(rows));
      for (std::size_t r = 0; r < rows; ++r) col.mutable_data()[r] = y[r * out.size() + j];
      result[out[j].c_str()] = col;
    }
    return result;
  }
  if (one) {
    py::array_t<double> row(static_cast<py::ssize_t>(out.size()));
    std::copy(y.begin(), y.end(), row.mutable_data());
    return row;
  }
  py::array_t<double> result({static_cast<py::ssize_t>(rows), static_cast<py::ssize_t>(out.size())});
  std::copy(y.begin(), y.end(), result.mutable_data());
  return result;
}

const std::vector<std::string>& ObservationKeys() { return core::NavigationSchema::InputNames(); }

py::dict Command(Controller& c, const py::dict& observation) {
  if (!c.navigation) throw std::invalid_argument("command: " + c.navigation_error);
  std::size_t rows = 0;
  bool one = false;
  const std::vector<double> data = DictRows(observation, ObservationKeys(), "command", &rows, &one);
  static const char* const kOut[] = {"v", "w", "tracking_v", "tracking_w", "avoid_v", "avoid_w", "fusion"};
  std::vector<double> y(rows * 7);
  for (std::size_t r = 0; r < rows; ++r) {
    const double* d = data.data() + r * 6;
    const core::NavigationInputs in{d[0], d[1], d[2], d[3], d[4], d[5]};
    const core::NavigationOutputs o = c.navigation->Evaluate(in, *c.scratch);
    const double values[] = {o.v_mps, o.w_radps, o.tracking_v, o.tracking_w, o.avoid_v, o.avoid_w, o.fusion};
    std::copy(values, values + 7, y.begin() + static_cast<std::ptrdiff_t>(r * 7));
  }
  py::dict result;
  for (std::size_t j = 0; j < 7; ++j) {
    if (one) {
      result[kOut[j]] = y[j];
      continue;
    }
    py::array_t<double> col(static_cast<py::ssize_t>(rows));
    for (std::size_t r = 0; r < rows; ++r) col.mutable_data()[r] = y[r * 7 + j];
    result[kOut[j]] = col;
  }
  return result;
}

void Export(const Controller& c, const std::string& path, const std::string& format, const std::string& name) {
  if (format == "c") {
    apps::WriteCExport(c.file, c.robot, path, name.empty() ? apps::DefaultCName(c.file.path.empty() ? path : c.file.path) : name);
    return;
  }
  if (format == "toml") {
    // The rule set next to the TOML (same stem, .fll), named relatively.
    const std::filesystem::path p(path);
    const std::filesystem::path rules = std::filesystem::path(path).replace_extension(".fll");
    WriteFileAtomic(rules.string(), core::WriteRuleSet(c.file.rules, core::RuleSetFormat::kFll));
    WriteFileAtomic(path, apps::WriteControllerToml(c.file.description, rules.filename().string(), c.file.pipeline));
    return;
  }
  const auto f = core::RuleSetFormatFromString(format);
  if (!f) throw std::invalid_argument("export: format '" + format + "': expected fll, fis, fcl, json, toml or c");
  WriteFileAtomic(path, core::WriteRuleSet(c.file.rules, *f));
}

const core::InputVariable& InputNamed(const Controller& c, const std::string& variable) {
  const int i = c.file.rules.FindInput(variable);
  if (i < 0) throw std::invalid_argument("no input variable '" + variable + "'");
  return c.file.rules.inputs[static_cast<std::size_t>(i)];
}

py::array_t<double> MembershipOf(const Controller& c, const std::string& variable, const std::string& term,
                                 const py::array_t<double, py::array::c_style | py::array::forcecast>& x) {
  const core::InputVariable& v = InputNamed(c, variable);
  for (const core::Term& t : v.terms) {
    if (t.name != term) continue;
    py::array_t<double> out(x.request().shape);
    const double* in = x.data();
    double* y = out.mutable_data();
    for (py::ssize_t i = 0; i < x.size(); ++i) {
      y[i] = core::Membership(t.kind, t.parameters.data(), static_cast<int>(t.parameters.size()), t.height, in[i]);
    }
    return out;
  }
  throw std::invalid_argument("input '" + variable + "' has no term '" + term + "'");
}

}  // namespace

std::vector<double> Rows(const py::array& any, std::size_t columns, const std::string& what, std::size_t* rows,
                         bool* one_row) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(any);
  if (!a) throw std::invalid_argument(what + ": expected a numpy array of numbers");
  if (a.ndim() == 1) {
    *one_row = true;
    *rows = 1;
  } else if (a.ndim() == 2) {
    *one_row = false;
    *rows = static_cast<std::size_t>(a.shape(0));
  } else {
    throw std::invalid_argument(what + ": expected a 1-D row or a 2-D batch, found " + std::to_string(a.ndim()) + " dimensions");
  }
  const std::size_t found = static_cast<std::size_t>(a.shape(a.ndim() - 1));
  if (found != columns) {
    throw std::invalid_argument(what + ": expected " + std::to_string(columns) + " columns, found " + std::to_string(found));
  }
  return std::vector<double>(a.data(), a.data() + *rows * columns);
}

py::object FromJson(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

void BindController(py::module_& m) {
  py::class_<Controller>(m, "Controller",
                         "A rule set or controller file (flctune.load) or a decoded genome (Campaign.decode).")
      .def_property_readonly("path", [](const Controller& c) { return c.file.path; })
      .def_property_readonly("rules_path", [](const Controller& c) { return c.file.rules_path; })
      .def_property_readonly("description", [](const Controller& c) { return c.file.description; })
      .def_property_readonly("input_names", &InputNames, "the engine's inputs, in infer's column order")
      .def_property_readonly("output_names", &OutputNames, "the engine's outputs, in infer's column order")
      .def_property_readonly("has_pipeline", [](const Controller& c) { return !c.file.pipeline.identity(); },
                             "perception or guidance stages are on (evaluate runs them; command does not)")
      .def("infer", &Infer, py::arg("x"),
           "Evaluate the rule set (as `flctune infer`): x is a 2-D array (rows x inputs), one 1-D row, or a\n"
           "dict of input name -> scalar or 1-D array. Rows run in order (lock-previous carries over).\n"
           "Returns an array (rows x outputs), a 1-D row, or a dict of output name -> values.")
      .def("command", &Command, py::arg("observation"),
           "One navigation step of NavigationController (NaN policy with its blind-spot memory, fusion,\n"
           "limits): observation is a dict with goal_distance, goal_heading, sector_left, sector_center,\n"
           "sector_right, obstacle_distance (scalars, or 1-D arrays = consecutive steps). NaN = invalid\n"
           "reading. Returns a dict v, w, tracking_v, tracking_w, avoid_v, avoid_w, fusion. The memory\n"
           "persists between calls; reset() starts a new episode. Perception/guidance stages are not run.")
      .def("terms", [](const Controller& c, const std::string& variable) {
             std::vector<std::string> names;
             for (const core::Term& t : InputNamed(c, variable).terms) names.push_back(t.name);
             return names;
           }, py::arg("variable"), "The term names of an input variable.")
      .def("input_range", [](const Controller& c, const std::string& variable) {
             const core::InputVariable& v = InputNamed(c, variable);
             return py::make_tuple(v.minimum, v.maximum);
           }, py::arg("variable"), "(minimum, maximum) of an input variable.")
      .def("membership", &MembershipOf, py::arg("variable"), py::arg("term"), py::arg("x"),
           "The membership degree of each x in a term of an input variable (core/membership.hpp).")
      .def("reset", [](Controller& c) { if (c.scratch) c.scratch->Reset(); }, "Forget command()'s memory (a new episode).")
      .def("export", &Export, py::arg("path"), py::arg("format") = "fll", py::arg("name") = "",
           "Write the controller: format fll, fis, fcl, json (the rule set), toml (controller TOML + its\n"
           ".fll next to it) or c (path is a directory: NAME.h, NAME.c as `flctune export --format c`).");

  m.def(
      "load",
      [](const std::string& path, const std::string& robot) {
        return std::make_unique<Controller>(apps::LoadControllerFile(path), apps::LoadRobotOrDefault(robot), robot);
      },
      py::arg("path"), py::arg("robot") = "",
      "Load a rule set (.fll, .fis, .fcl, .json) or controller TOML; robot: a robot TOML (default TurtleBot2).");
}

}  // namespace flctune::python
