#include "stabilis/certify/internal/schur_lyapunov_solver.hpp"

#include <cblas.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "stabilis/certify/internal/lyapunov_common.hpp"
#include "stabilis/certify/internal/symmetric_lanczos.hpp"

namespace stabilis::certify::internal {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;

blasint I(Index i) { return static_cast<blasint>(i); }

// Triangular solve Tᵀ X + X T = scale·C on the upper triangle of C, by the chosen kernel.
TriangularSolveStatus SolveTriangular(const MatrixXd& T, Eigen::Ref<MatrixXd> C, bool blocked, int block_size) {
  return blocked ? SolveTriangularLyapunovRecursive(T, C, block_size) : SolveTriangularLyapunovUnblocked(T, C);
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

// sep₂ by Hewer & Kenney's identity: −Ω⁻¹ is a positive map, so over symmetric C with ‖C‖₂ ≤ 1
// (−I ⪯ C ⪯ I) the solutions satisfy −H ⪯ Ω⁻¹(−C) ⪯ H with H = Ω⁻¹(−I) ≻ 0, and
// ‖Ω⁻¹‖₂ = ‖H‖₂ = λ_max(H) exactly. One triangular solve and a Lanczos run; ‖T̃‖₂ by Lanczos on T̃ᵀT̃.
void SchurLyapunovSolver::ComputeSep(double* sep, double* condition) const {
  const MatrixXd& T = schur_.T;
  const Index n = T.rows();
  MatrixXd H = -MatrixXd::Identity(n, n);
  const TriangularSolveStatus st = SolveTriangular(T, H, use_lapack_, block_size_);  // H = scale · Ω⁻¹(−I)
  const double h_norm = LargestEigenvalueOfUpper(H) / st.scale;
  const double t_norm = SpectralNorm(T);
  *sep = h_norm > 0.0 && std::isfinite(h_norm) ? 1.0 / h_norm : 0.0;
  *condition = 2.0 * t_norm * h_norm;
}

}  // namespace stabilis::certify::internal
