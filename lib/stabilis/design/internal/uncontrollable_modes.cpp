#include "stabilis/design/internal/uncontrollable_modes.hpp"

#include <algorithm>
#include <cassert>

namespace stabilis::design::internal {

ControllableSplit SplitControllable(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                    double relative_tolerance) {
  assert(A.rows() == A.cols() && B.rows() == A.rows());
  const Eigen::Index n = A.rows();
  const double scale = std::max(A.norm(), B.norm());
  const double tolerance = relative_tolerance * scale;
  ControllableSplit split;
  split.T = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd A_rest = A;  // the block not yet shown to be controllable
  Eigen::MatrixXd B_rest = B;  // what drives it
  while (A_rest.rows() > 0) {
    const Eigen::Index n_rest = A_rest.rows();
    int rank = 0;
    Eigen::MatrixXd U;
    if (B_rest.cols() > 0 && scale > 0.0) {
      Eigen::JacobiSVD<Eigen::MatrixXd> svd(B_rest, Eigen::ComputeFullU);
      const Eigen::VectorXd& sigma = svd.singularValues();
      while (rank < sigma.size() && sigma(rank) > tolerance) ++rank;
      U = svd.matrixU();
    }
    if (rank == 0) break;  // nothing reaches A_rest: all its modes are stuck
    split.T.rightCols(n_rest) = (split.T.rightCols(n_rest) * U).eval();
    if (rank == n_rest) {  // the last block is reached: controllable
      A_rest.resize(0, 0);
      break;
    }
    // Uᵀ B_rest = [Σ Vᵀ; 0]; the new rows reached are the first `rank` coordinates.
    const Eigen::MatrixXd A_t = U.transpose() * A_rest * U;
    const Eigen::Index rest = n_rest - rank;
    B_rest = A_t.bottomLeftCorner(rest, rank);
    A_rest = A_t.bottomRightCorner(rest, rest);
  }
  split.controllable_dimension = n - A_rest.rows();
  split.A_u = std::move(A_rest);
  return split;
}

Eigen::VectorXcd UncontrollableModes(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                     double relative_tolerance) {
  const ControllableSplit split = SplitControllable(A, B, relative_tolerance);
  if (split.A_u.rows() == 0) return {};
  Eigen::EigenSolver<Eigen::MatrixXd> eig(split.A_u, /*computeEigenvectors=*/false);
  return eig.eigenvalues();
}

}  // namespace stabilis::design::internal
