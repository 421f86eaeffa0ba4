// The (A, B) pair of the matrix-level commands (`stabilis place`, `stabilis ctrb`).
#include <fmt/core.h>

#include "cli.hpp"
#include "stabilis/model/error.hpp"
#include "stabilis/model/matrix_file.hpp"

namespace stabilis::cli {

MatrixPair ReadMatrixPair(const std::string& a_path, const std::string& b_path) {
  MatrixPair pair{model::ReadMatrixFile(a_path), model::ReadMatrixFile(b_path)};
  const Eigen::MatrixXd& A = pair.A;
  const Eigen::MatrixXd& B = pair.B;
  if (A.rows() != A.cols() || A.rows() == 0)
    throw InputError({a_path, 0, 0},
                     fmt::format("A must be square and non-empty, is {}×{}", A.rows(), A.cols()));
  if (B.rows() != A.rows() || B.cols() == 0)
    throw InputError(
        {b_path, 0, 0},
        fmt::format("B must have {} rows (as A is {}×{}) and at least one column, is {}×{}",
                    A.rows(), A.rows(), A.rows(), B.rows(), B.cols()));
  return pair;
}

}  // namespace stabilis::cli
