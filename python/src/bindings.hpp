// The parts of the module (module.cpp), one file each.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

namespace flctune::python {

namespace py = pybind11;

void BindController(py::module_& m);  // load, Controller (controller_bindings.cpp)
void BindEvaluation(py::module_& m);  // scenarios, evaluate (evaluation_bindings.cpp)
void BindCampaign(py::module_& m);    // Campaign (campaign_bindings.cpp)

// A numpy batch (rows x columns, or one row) as row-major doubles; throws
// std::invalid_argument "WHAT: expected COLUMNS columns, found N".
std::vector<double> Rows(const py::array& a, std::size_t columns, const std::string& what, std::size_t* rows,
                         bool* one_row);

// A JSON text as Python objects (json.loads): exact for numbers, null -> None.
py::object FromJson(const std::string& text);

}  // namespace flctune::python
