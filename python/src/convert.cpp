#include "convert.hpp"

#include <fmt/core.h>

#include <cmath>
#include <complex>

namespace stabilis::python {
namespace {

// numpy.asarray without the attribute lookups (PyArray_FromAny).
py::array AsArray(const py::handle& object, const char* name) {
  py::array array = py::array::ensure(object);
  if (!array) {
    throw py::value_error(fmt::format("{} cannot be read as an array (type {}; a ragged nested list?)", name,
                                      std::string(py::str(py::type::handle_of(object).attr("__name__")))));
  }
  return array;
}

// 'b' bool, 'i'/'u' integers, 'f' floats, 'c' complex, anything else is not a number.
char Kind(const py::array& array) { return array.dtype().kind(); }

void RequireReal(const py::array& array, const char* name) {
  const char kind = Kind(array);
  if (kind == 'i' || kind == 'u' || kind == 'f') return;
  const std::string dtype = py::str(array.dtype());
  if (kind == 'c') {
    throw py::type_error(fmt::format("{} must be real, got a complex array (dtype {}); pass its real part "
                                     "explicitly if that is what you mean",
                                     name, dtype));
  }
  throw py::type_error(fmt::format("{} must be an array of real numbers, got dtype {}", name, dtype));
}

void RequireFinite(const double* data, py::ssize_t size, const char* name) {
  for (py::ssize_t k = 0; k < size; ++k) {
    if (!std::isfinite(data[k])) {
      throw py::value_error(fmt::format("{} has a non-finite entry ({}) at flat index {}", name, data[k], k));
    }
  }
}

std::string Shape(const py::array& array) {
  std::string text = "(";
  for (py::ssize_t d = 0; d < array.ndim(); ++d) {
    text += std::to_string(array.shape(d));
    if (array.ndim() == 1 || d + 1 < array.ndim()) text += ",";
    if (d + 1 < array.ndim()) text += " ";
  }
  return text + ")";
}

}  // namespace

Eigen::MatrixXd ToMatrix(const py::handle& object, const char* name, bool allow_vector) {
  const py::array raw = AsArray(object, name);
  RequireReal(raw, name);
  if (raw.ndim() != 2 && !(allow_vector && raw.ndim() == 1)) {
    throw py::value_error(fmt::format("{} must be a 2-D array{}, got shape {}", name,
                                      allow_vector ? " (or 1-D, taken as a column)" : "", Shape(raw)));
  }
  const auto array = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(raw);
  const py::ssize_t rows = array.shape(0);
  const py::ssize_t cols = array.ndim() == 2 ? array.shape(1) : 1;
  RequireFinite(array.data(), array.size(), name);
  Eigen::MatrixXd out(rows, cols);
  for (py::ssize_t i = 0; i < rows; ++i)
    for (py::ssize_t j = 0; j < cols; ++j) out(i, j) = array.data()[i * cols + j];
  return out;
}

Eigen::MatrixXd ToSquareMatrix(const py::handle& object, const char* name) {
  Eigen::MatrixXd out = ToMatrix(object, name);
  if (out.rows() != out.cols() || out.rows() == 0) {
    throw py::value_error(fmt::format("{} must be square and non-empty, got shape ({}, {})", name, out.rows(), out.cols()));
  }
  return out;
}

Eigen::VectorXd ToVector(const py::handle& object, const char* name) {
  const py::array raw = AsArray(object, name);
  RequireReal(raw, name);
  if (raw.ndim() > 1) throw py::value_error(fmt::format("{} must be 1-D, got shape {}", name, Shape(raw)));
  const auto array = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(raw);
  RequireFinite(array.data(), array.size(), name);
  return Eigen::Map<const Eigen::VectorXd>(array.data(), array.size());
}

Eigen::VectorXcd ToComplexVector(const py::handle& object, const char* name) {
  const py::array raw = AsArray(object, name);
  const char kind = Kind(raw);
  if (kind != 'i' && kind != 'u' && kind != 'f' && kind != 'c') {
    throw py::type_error(fmt::format("{} must be an array of real or complex numbers, got dtype {}", name,
                                     std::string(py::str(raw.dtype()))));
  }
  if (raw.ndim() > 1) throw py::value_error(fmt::format("{} must be 1-D, got shape {}", name, Shape(raw)));
  const auto array = py::array_t<std::complex<double>, py::array::c_style | py::array::forcecast>::ensure(raw);
  Eigen::VectorXcd out(array.size());
  for (py::ssize_t k = 0; k < array.size(); ++k) {
    out(k) = array.data()[k];
    if (!std::isfinite(out(k).real()) || !std::isfinite(out(k).imag())) {
      throw py::value_error(fmt::format("{} has a non-finite entry at index {}", name, k));
    }
  }
  return out;
}

py::array_t<double> ToNumpy(const Eigen::MatrixXd& matrix) {
  py::array_t<double> out({matrix.rows(), matrix.cols()});
  auto view = out.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < matrix.rows(); ++i)
    for (Eigen::Index j = 0; j < matrix.cols(); ++j) view(i, j) = matrix(i, j);
  return out;
}

py::array_t<double> ToNumpy(const Eigen::VectorXd& vector) {
  py::array_t<double> out(vector.size());
  std::copy(vector.data(), vector.data() + vector.size(), out.mutable_data());
  return out;
}

py::array_t<std::complex<double>> ToNumpy(const Eigen::VectorXcd& vector) {
  py::array_t<std::complex<double>> out(vector.size());
  std::copy(vector.data(), vector.data() + vector.size(), out.mutable_data());
  return out;
}

py::array_t<double> RowsToNumpy(const std::vector<double>& values, size_t width) {
  const size_t rows = width == 0 ? 0 : values.size() / width;
  py::array_t<double> out({static_cast<py::ssize_t>(rows), static_cast<py::ssize_t>(width)});
  std::copy(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(rows * width), out.mutable_data());
  return out;
}

py::object ToPython(const nlohmann::json& value) {
  switch (value.type()) {
    case nlohmann::json::value_t::null: return py::none();
    case nlohmann::json::value_t::boolean: return py::bool_(value.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(value.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(value.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float: return py::float_(value.get<double>());
    case nlohmann::json::value_t::string: return py::str(value.get<std::string>());
    case nlohmann::json::value_t::array: {
      py::list list;
      for (const auto& item : value) list.append(ToPython(item));
      return list;
    }
    case nlohmann::json::value_t::object: {
      py::dict dict;
      for (auto it = value.begin(); it != value.end(); ++it) dict[py::str(it.key())] = ToPython(it.value());
      return dict;
    }
    default: return py::none();  // binary / discarded: never in Stabilis's documents
  }
}

}  // namespace stabilis::python
