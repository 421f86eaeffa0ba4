// Real Schur decomposition A = Q T Qᵀ behind the Lyapunov solvers (internal).
//
// T is upper quasi-triangular: 1×1 blocks carry real eigenvalues, 2×2 blocks complex pairs.
// Two backends: LAPACK `dgees` (through LAPACKE; OpenBLAS-threaded, blocked Hessenberg
// reduction and multishift QR with aggressive early deflation; T in Schur canonical form, as
// LAPACK's dtrsyl requires) and Eigen's `RealSchur` (no BLAS; meant for small n). Cost ≈ 25 n³ flops.
#pragma once

#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify::internal {

struct RealSchurForm {
  Eigen::MatrixXd T;   // n×n upper quasi-triangular
  Eigen::MatrixXd Q;   // n×n orthogonal Schur vectors, A = Q T Qᵀ
  Eigen::VectorXd wr;  // real parts of the eigenvalues, in the order of T's diagonal
  Eigen::VectorXd wi;  // imaginary parts
  bool lapack = false; // which backend produced it
  int info = 0;        // 0 success; > 0 the QR iteration did not converge
};

// Computes the real Schur form of the square matrix A with LAPACK (`use_lapack`) or Eigen.
RealSchurForm ComputeRealSchur(const Eigen::MatrixXd& A, bool use_lapack);

// Real parts (trace / 2 of each 2×2 block) and imaginary parts of the eigenvalues of a
// quasi-triangular T. Works for Schur forms that are not in canonical form (Eigen's).
void QuasiTriangularEigenvalues(const Eigen::MatrixXd& T, Eigen::VectorXd* wr, Eigen::VectorXd* wi);

}  // namespace stabilis::certify::internal
