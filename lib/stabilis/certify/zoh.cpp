#include "stabilis/certify/zoh.hpp"

#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <string>

#include "stabilis/model/error.hpp"

namespace stabilis::certify {

ZeroOrderHold DiscretizeZeroOrderHold(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& K,
                                      double sample_period) {
  const Eigen::Index n = A.rows(), m = B.cols();
  if (A.cols() != n || B.rows() != n || K.rows() != m || K.cols() != n) {
    throw PreconditionError("zero-order hold: A must be n x n, B n x m and K m x n (got A " + std::to_string(A.rows()) +
                             "x" + std::to_string(A.cols()) + ", B " + std::to_string(B.rows()) + "x" +
                             std::to_string(B.cols()) + ", K " + std::to_string(K.rows()) + "x" +
                             std::to_string(K.cols()) + ")");
  }
  if (!(sample_period > 0) || !std::isfinite(sample_period)) {
    throw PreconditionError("zero-order hold: the sample period must be a finite number > 0 s");
  }
  if (!A.allFinite() || !B.allFinite() || !K.allFinite()) {
    throw PreconditionError("zero-order hold: A, B and K must be finite");
  }
  Eigen::MatrixXd augmented = Eigen::MatrixXd::Zero(n + m, n + m);
  augmented.topLeftCorner(n, n) = A * sample_period;
  augmented.topRightCorner(n, m) = B * sample_period;
  const Eigen::MatrixXd E = augmented.exp();
  ZeroOrderHold out;
  out.sample_period = sample_period;
  out.Ad = E.topLeftCorner(n, n);
  out.Bd = E.topRightCorner(n, m);
  out.Phi = out.Ad - out.Bd * K;
  return out;
}

}  // namespace stabilis::certify
