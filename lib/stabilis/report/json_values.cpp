#include "stabilis/report/json_values.hpp"

#include "stabilis/model/error.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace stabilis::report {

nlohmann::json DoubleToJson(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  return value;
}

double DoubleFromJson(const nlohmann::json& value) {
  if (value.is_number()) return value.get<double>();
  if (value.is_string()) {
    const auto& s = value.get_ref<const std::string&>();
    if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
    if (s == "inf") return std::numeric_limits<double>::infinity();
    if (s == "-inf") return -std::numeric_limits<double>::infinity();
  }
  // A structured value is named, not dumped: dump() recurses once per level of nesting, and a
  // deeply nested array overflowed the stack (see tools/fuzz/RESULTS.md).
  throw std::invalid_argument("expected a number, found " +
                              (value.is_structured() ? std::string("an ") + value.type_name()
                                                     : value.dump()));
}

nlohmann::json MatrixToJson(const Eigen::MatrixXd& M) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index j = 0; j < M.cols(); ++j) row.push_back(DoubleToJson(M(i, j)));
    rows.push_back(std::move(row));
  }
  return rows;
}

Eigen::MatrixXd MatrixFromJson(const nlohmann::json& rows) {
  if (!rows.is_array()) throw std::invalid_argument("expected a matrix (array of rows)");
  const size_t r = rows.size();
  const size_t c = r == 0 ? 0 : (rows[0].is_array() ? rows[0].size() : 0);
  // Every row is checked before M is allocated: a long first row and many short ones would
  // otherwise allocate r*c doubles from about 2(r + c) bytes (see tools/fuzz/RESULTS.md).
  for (size_t i = 0; i < r; ++i) {
    if (!rows[i].is_array() || rows[i].size() != c) {
      throw std::invalid_argument("matrix row " + std::to_string(i + 1) + " has the wrong length");
    }
  }
  Eigen::MatrixXd M(r, c);
  for (size_t i = 0; i < r; ++i) {
    for (size_t j = 0; j < c; ++j) M(i, j) = DoubleFromJson(rows[i][j]);
  }
  return M;
}

nlohmann::json VectorToJson(const Eigen::VectorXd& v) {
  nlohmann::json out = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(DoubleToJson(v(i)));
  return out;
}

Eigen::VectorXd VectorFromJson(const nlohmann::json& v) {
  if (!v.is_array()) throw std::invalid_argument("expected a vector (array)");
  Eigen::VectorXd out(v.size());
  for (size_t i = 0; i < v.size(); ++i) out(i) = DoubleFromJson(v[i]);
  return out;
}

nlohmann::json ComplexVectorToJson(const Eigen::VectorXcd& v) {
  nlohmann::json out = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    out.push_back({DoubleToJson(v(i).real()), DoubleToJson(v(i).imag())});
  }
  return out;
}

Eigen::VectorXcd ComplexVectorFromJson(const nlohmann::json& v) {
  if (!v.is_array()) throw std::invalid_argument("expected a complex vector");
  Eigen::VectorXcd out(v.size());
  for (size_t i = 0; i < v.size(); ++i) {
    if (!v[i].is_array() || v[i].size() != 2) {
      throw std::invalid_argument("complex entries are [re, im] pairs");
    }
    out(i) = {DoubleFromJson(v[i][0]), DoubleFromJson(v[i][1])};
  }
  return out;
}

void BadField(const std::string& path, const std::string& field, const std::string& what) {
  throw InputError({path, 0, 0}, "design.json field '" + field + "': " + what);
}

const nlohmann::json& RequiredField(const nlohmann::json& object, const std::string& key, const std::string& path,
                                    const std::string& where) {
  if (!object.is_object() || !object.contains(key)) BadField(path, where + key, "missing");
  return object.at(key);
}

}  // namespace stabilis::report
