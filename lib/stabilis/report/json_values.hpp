// JSON encodings shared by every document Stabilis writes (check output, design.json, ...).
//
// Doubles are written by nlohmann_json with max_digits10 significant digits, so they read back
// to the same bits ("floats that round-trip exactly"). Non-finite values have no JSON form:
// they are written as the strings "inf", "-inf", "nan" and read back as such.
// Matrices are arrays of rows; complex vectors arrays of [re, im] pairs.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "stabilis/linalg/dense.hpp"

namespace stabilis::report {

nlohmann::json DoubleToJson(double value);
double DoubleFromJson(const nlohmann::json& value);  // @throws std::invalid_argument
nlohmann::json MatrixToJson(const Eigen::MatrixXd& M);
Eigen::MatrixXd MatrixFromJson(const nlohmann::json& rows);  // @throws std::invalid_argument
nlohmann::json VectorToJson(const Eigen::VectorXd& v);
Eigen::VectorXd VectorFromJson(const nlohmann::json& v);
nlohmann::json ComplexVectorToJson(const Eigen::VectorXcd& v);
Eigen::VectorXcd ComplexVectorFromJson(const nlohmann::json& v);

// Readers' errors name the file and the field: "design.json field 'certificate.R': missing".
// @throws InputError at {path, 0, 0}.
[[noreturn]] void BadField(const std::string& path, const std::string& field, const std::string& what);
// object[key], where `where` is the JSON path of `object` ("certificate."). @throws InputError
// (BadField "missing") when object is not an object or has no such key.
const nlohmann::json& RequiredField(const nlohmann::json& object, const std::string& key, const std::string& path,
                                    const std::string& where);

}  // namespace stabilis::report
