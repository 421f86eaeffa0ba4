// The pieces of the extension module `stabilis._stabilis`, one function per file, called in this
// order by module.cpp (later pieces use the classes earlier ones registered).
#pragma once

#include <pybind11/pybind11.h>

#include "stabilis/analysis/controllability.hpp"

namespace stabilis::python {

namespace py = pybind11;

void BindMatrix(py::module_& m);    // place, lyap, shifted_lyap, ctrb, controllability
void BindProblem(py::module_& m);   // Problem, CheckReport
void BindDesign(py::module_& m);    // Design, design, verify, tune, export
void BindSimulate(py::module_& m);  // simulate (state feedback)
void BindHomotopy(py::module_& m);  // homotopy problems: analysis, scenarios

// The Kalman, staircase and PBH parts as nested dicts (numpy arrays for vectors).
py::dict ControllabilityReportToPython(const analysis::ControllabilityReport& report);

}  // namespace stabilis::python
