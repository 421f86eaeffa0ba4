// A matrix file of either format the CLI accepts, chosen by the file name's extension
// (case-insensitive): ".mtx" Matrix Market (matrix_market.hpp), ".npy" NumPy (npy.hpp).
#pragma once

#include <string>
#include <string_view>

#include "stabilis/linalg/dense.hpp"

namespace stabilis::model {

// Reads `path` as Matrix Market (.mtx) or NumPy (.npy; a 1-D array is read as a column).
// @throws stabilis::InputError for a bad file, and at {path, 0, 0} naming both accepted formats
//         for any other extension.
Eigen::MatrixXd ReadMatrixFile(const std::string& path);

// The bytes to write M to `path`: NumPy when the name ends in ".npy", Matrix Market otherwise
// (`comment` goes on its '%' lines; .npy has no place for it). @throws PreconditionError if M has
// a non-finite entry.
std::string FormatMatrixFile(const std::string& path, const Eigen::MatrixXd& M,
                             std::string_view comment = {});

}  // namespace stabilis::model
