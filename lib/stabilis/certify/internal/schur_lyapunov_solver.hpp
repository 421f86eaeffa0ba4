// Bartels–Stewart on a computed real Schur form (internal): the factorisation is kept so that the
// refinement steps and the sep estimate of lyapunov.hpp reuse it.
//
// With A = Q T Qᵀ and T̃ = T + ψ/2 I, Aᵀ X + X A + ψ X = −C becomes T̃ᵀ Y + Y T̃ = −Qᵀ C Q,
// X = Q Y Qᵀ. Solve() costs ≈ 8 n³ flops (4 n³ for Qᵀ C Q, n³ triangular, 3 n³ for Q Y Qᵀ), the
// factorisation ≈ 25 n³.
#pragma once

#include "stabilis/certify/internal/real_schur.hpp"
#include "stabilis/certify/internal/triangular_lyapunov.hpp"
#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify::internal {

class SchurLyapunovSolver {
 public:
  // Real Schur form of A by LAPACK (`use_lapack`, which also selects the blocked triangular
  // solver and BLAS products) or Eigen.
  SchurLyapunovSolver(const Eigen::MatrixXd& A, double psi, bool use_lapack, int block_size);

  int info() const { return schur_.info; }  // 0, or the Schur iteration did not converge
  const Eigen::VectorXd& real_parts() const { return schur_.wr; }  // eigenvalues of A (not shifted)
  const Eigen::VectorXd& imag_parts() const { return schur_.wi; }
  const Eigen::MatrixXd& shifted_T() const { return schur_.T; }  // T̃ = T + ψ/2 I

  // X solving Aᵀ X + X A + ψ X = −scale·C (C symmetric; exactly symmetric X). `status` gets the
  // triangular solver's scale and perturbation flag; X is already divided by the scale.
  Eigen::MatrixXd Solve(const Eigen::MatrixXd& C, TriangularSolveStatus* status) const;

  // sep₂(T̃ᵀ, −T̃) = min over symmetric X of ‖T̃ᵀX + XT̃‖₂ / ‖X‖₂ = 1 / λ_max(H), H solving
  // T̃ᵀH + HT̃ = −I (Hewer & Kenney, SIAM J. Control Optim. 26(2), 1988): one triangular solve
  // and a Lanczos run, exact up to rounding and the Lanczos tolerance. condition = 2‖T̃‖₂ / sep₂
  // bounds the 2-norm condition ‖Ω‖₂‖Ω⁻¹‖₂ of Ω(X) = T̃ᵀX + XT̃ on symmetric X.
  void ComputeSep(double* sep, double* condition) const;

 private:
  RealSchurForm schur_;
  bool use_lapack_;
  int block_size_;
};

}  // namespace stabilis::certify::internal
