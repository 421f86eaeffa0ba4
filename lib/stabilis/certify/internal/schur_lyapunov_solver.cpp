#include "stabilis/certify/internal/schur_lyapunov_solver.hpp"

#include <cblas.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "stabilis/certify/internal/lyapunov_common.hpp"
#include "stabilis/certify/internal/norm1_estimate.hpp"

namespace stabilis::certify::internal {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;

blasint I(Index i) { return static_cast<blasint>(i); }

// Triangular solve Tᵀ X + X T = scale·C on the upper triangle of C, by the chosen kernel.
TriangularSolveStatus SolveTriangular(const MatrixXd& T, Eigen::Ref<MatrixXd> C, bool blocked, int block_size) {
  return blocked ? SolveTriangularLyapunovRecursive(T, C, block_size) : SolveTriangularLyapunovUnblocked(T, C);
}

// 1-norm of the symmetric matrix whose `upper` (or lower) triangle V holds (LAPACK dlansy '1').
double SymmetricOneNorm(const MatrixXd& V, bool upper) {
  const Index n = V.rows();
  Eigen::VectorXd col(n);
  col.setZero();
  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i < n; ++i) {
      const bool in_triangle = upper ? i <= j : i >= j;
      if (!in_triangle) continue;
      col(j) += std::abs(V(i, j));
      if (i != j) col(i) += std::abs(V(i, j));
    }
  return col.maxCoeff();
}

}  // namespace

SchurLyapunovSolver::SchurLyapunovSolver(const MatrixXd& A, double psi, bool use_lapack, int block_size)
    : schur_(ComputeRealSchur(A, use_lapack)), use_lapack_(use_lapack), block_size_(block_size) {
  if (schur_.info == 0) schur_.T.diagonal().array() += 0.5 * psi;  // Schur form of Ã = A + ψ/2 I
}

MatrixXd SchurLyapunovSolver::Solve(const MatrixXd& C, TriangularSolveStatus* status) const {
  const MatrixXd& T = schur_.T;
  const MatrixXd& Q = schur_.Q;
  const Index n = T.rows();
  // 1. Y ← −Qᵀ C Q (only its upper triangle is read by the triangular solvers).
  MatrixXd X(n, n);
  if (IsIdentity(C)) {
    X = -MatrixXd::Identity(n, n);
  } else if (use_lapack_) {
    MatrixXd CQ(n, n);
    cblas_dsymm(CblasColMajor, CblasLeft, CblasUpper, I(n), I(n), 1.0, C.data(), I(n), Q.data(), I(n), 0.0,
                CQ.data(), I(n));
    cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, I(n), I(n), I(n), -1.0, Q.data(), I(n), CQ.data(), I(n),
                0.0, X.data(), I(n));
  } else {
    X.noalias() = -(Q.transpose() * (C * Q));
  }

  // 2. T̃ᵀ Y + Y T̃ = scale · (−Qᵀ C Q).
  *status = SolveTriangular(T, X, use_lapack_, block_size_);

  // 3. X = Q Y Qᵀ. With Y = U + Uᵀ, U the upper triangle of Y with halved diagonal:
  //    X = (Q U) Qᵀ + Q (Q U)ᵀ, one dtrmm and one dsyr2k.
  MatrixXd R(n, n);
  if (use_lapack_) {
    X.diagonal() *= 0.5;
    MatrixXd QU = Q;
    cblas_dtrmm(CblasColMajor, CblasRight, CblasUpper, CblasNoTrans, CblasNonUnit, I(n), I(n), 1.0, X.data(),
                I(n), QU.data(), I(n));
    cblas_dsyr2k(CblasColMajor, CblasUpper, CblasNoTrans, I(n), I(n), 1.0, QU.data(), I(n), Q.data(), I(n), 0.0,
                 R.data(), I(n));
    MirrorUpperToLower(R);
  } else {
    MirrorUpperToLower(X);
    R.noalias() = Q * X * Q.transpose();
    R = (0.5 * (R + R.transpose())).eval();
  }
  if (status->scale != 1.0) R /= status->scale;
  return R;
}

// Each product symmetrizes the estimator's vector from its heavier triangle (as SB03MD) and applies
// Ω⁻¹ (or its adjoint X ↦ solution of T̃X + XT̃ᵀ = V, computed on the reversed matrix U = P T̃ᵀ P,
// which is again quasi-triangular: P T̃ P = Uᵀ).
void SchurLyapunovSolver::EstimateSep(double* sep, double* condition) const {
  const MatrixXd& T = schur_.T;
  const Index n = T.rows();
  const MatrixXd U = T.transpose().reverse();
  double scale = 1.0;
  MatrixXd work(n, n);
  auto apply = [&](Eigen::Ref<Eigen::VectorXd> x, bool transpose) {
    Eigen::Map<MatrixXd> V(x.data(), n, n);
    const bool upper = SymmetricOneNorm(V, true) >= SymmetricOneNorm(V, false);
    if (upper) {
      work = V;
    } else {
      work = V.transpose();  // the lower triangle becomes the upper one
    }
    MirrorUpperToLower(work);
    if (transpose) work = work.reverse().eval();  // P V P
    const TriangularSolveStatus st = SolveTriangular(transpose ? U : T, work, use_lapack_, block_size_);
    scale = std::min(scale, st.scale);
    MirrorUpperToLower(work);
    if (transpose) {
      V = work.reverse();
    } else {
      V = work;
    }
  };
  const double est = EstimateOneNorm(static_cast<int>(n * n), apply);
  const double t_norm = T.cwiseAbs().colwise().sum().maxCoeff();
  *sep = est > 0.0 ? scale / est : std::numeric_limits<double>::infinity();
  *condition = 2.0 * t_norm * est / scale;
}

}  // namespace stabilis::certify::internal
