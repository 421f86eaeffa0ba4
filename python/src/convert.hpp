// Conversions between Python objects and the library's types, with the errors a numpy user
// expects: TypeError for a wrong dtype (complex where real is needed, objects, strings),
// ValueError for a wrong shape or non-finite entries, both naming the argument.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <nlohmann/json.hpp>

#include <string>

#include "stabilis/linalg/dense.hpp"

namespace stabilis::python {

namespace py = pybind11;

// A real 2-D array (ints and floats of any width, converted to float64). A 1-D array is taken
// as a column only when `allow_vector` is set. @throws TypeError, ValueError.
Eigen::MatrixXd ToMatrix(const py::handle& object, const char* name, bool allow_vector = false);
// A real square matrix.
Eigen::MatrixXd ToSquareMatrix(const py::handle& object, const char* name);
// A real 1-D array (a scalar is a vector of length 1).
Eigen::VectorXd ToVector(const py::handle& object, const char* name);
// A 1-D array of real or complex numbers (e.g. poles).
Eigen::VectorXcd ToComplexVector(const py::handle& object, const char* name);

// Arrays out (copies owned by numpy).
py::array_t<double> ToNumpy(const Eigen::MatrixXd& matrix);
py::array_t<double> ToNumpy(const Eigen::VectorXd& vector);
py::array_t<std::complex<double>> ToNumpy(const Eigen::VectorXcd& vector);
// samples × width, row-major, from a flat vector.
py::array_t<double> RowsToNumpy(const std::vector<double>& values, size_t width);

// A JSON value as plain Python objects (dict, list, float, int, str, bool, None).
py::object ToPython(const nlohmann::json& value);

}  // namespace stabilis::python
