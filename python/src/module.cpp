// The `flctune` Python module (pybind11). Every function calls the apps/core/
// sim functions the CLI calls (apps/sim_setup.hpp, apps/infer.hpp,
// apps/export_c.hpp, apps/campaign.hpp), so Python and the CLI agree bit for
// bit; the long calls (evaluate, costs, run) release the GIL. Errors:
// flctune::ParseError -> flctune.ParseError (a ValueError with .file, .line,
// .message; str() is "file:line: message"), std::invalid_argument ->
// ValueError, other std::exception -> RuntimeError.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "flctune/base/error.hpp"

namespace py = pybind11;

PYBIND11_MODULE(flctune, m) {
  m.doc() = "flctune: tune fuzzy logic controllers for mobile-robot navigation (load, infer, evaluate, campaigns)";
  static py::exception<flctune::ParseError> parse_error(m, "ParseError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const flctune::ParseError& e) {
      py::object instance = py::handle(parse_error.ptr())(e.what());
      instance.attr("file") = e.file();
      instance.attr("line") = e.line();
      instance.attr("message") = e.message();
      PyErr_SetObject(parse_error.ptr(), instance.ptr());
    }
  });
  flctune::python::BindController(m);
  flctune::python::BindEvaluation(m);
  flctune::python::BindCampaign(m);
}
