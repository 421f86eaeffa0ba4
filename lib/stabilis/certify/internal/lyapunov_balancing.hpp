// Balancing of the shifted Lyapunov equation (internal): an exact similarity that makes the Schur
// form of a graded A_C accurate.
//
// LAPACK dgebal (job 'B') finds a permutation P and a diagonal D of powers of 2 such that
// A_b = D⁻¹ Pᵀ A_C P D has rows and columns of comparable norm (Parlett–Reinsch). With V = P D,
// A_C = V A_b V⁻¹, and multiplying A_Cᵀ R + R A_C + ψR = −S by Vᵀ on the left and V on the right:
//
//     A_bᵀ R_b + R_b A_b + ψ R_b = −S_b,    R_b = Vᵀ R V = D Pᵀ R P D,   S_b = Vᵀ S V = D Pᵀ S P D,
//
// so R = V⁻ᵀ R_b V⁻¹ = P D⁻¹ R_b D⁻¹ Pᵀ. Entry-wise, with V(p_i, i) = d_i its only non-zeros:
// S_b(i, j) = d_i d_j S(p_i, p_j) and R(p_i, p_j) = R_b(i, j) / (d_i d_j). Every map is exact in
// floating point (powers of 2, barring over/underflow), so the balanced equation is the same
// equation: its residual maps back exactly, and the eigenvalues of A_b are those of A_C but
// computed with an error ∝ ‖A_b‖ instead of ‖A_C‖ (the reason analysis/spectrum balances too).
#pragma once

#include <vector>

#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify::internal {

class LyapunovBalancing {
 public:
  // Balances A (dgebal job 'B' with `scale`, else 'P': permutation only); Identity() skips it.
  LyapunovBalancing(const Eigen::MatrixXd& A, bool scale);
  static LyapunovBalancing Identity(const Eigen::MatrixXd& A);

  const Eigen::MatrixXd& balanced_A() const { return A_b_; }  // D⁻¹ Pᵀ A P D
  bool is_identity() const { return identity_; }              // P = D = I
  double max_scale_ratio() const;                              // max d_i / min d_i

  // S_b = Vᵀ S V and R = V⁻ᵀ R_b V⁻¹ (exact maps; O(n²)).
  Eigen::MatrixXd ToBalanced(const Eigen::MatrixXd& S) const;
  Eigen::MatrixXd FromBalanced(const Eigen::MatrixXd& R_b) const;
  // ‖V⁻ᵀ M_b V⁻¹‖_F without forming it.
  double OriginalNorm(const Eigen::MatrixXd& M_b) const;

 private:
  LyapunovBalancing() = default;
  Eigen::MatrixXd A_b_;
  std::vector<Eigen::Index> p_;  // V(p_[i], i) = d_[i]
  Eigen::VectorXd d_;
  bool identity_ = true;
};

}  // namespace stabilis::certify::internal
