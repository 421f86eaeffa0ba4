// Zero-order-hold discretisation of the linearised loop (issue 22): the embedded controller reads
// x at t_k = k Tₛ and holds u = u* − K (x(t_k) − x*) until t_{k+1}. For the linearisation
// ė = A e + B v with v held, one period maps e_k to
//
//     e_{k+1} = Φ e_k,    Φ = e^(A Tₛ) − Γ B K,    Γ = ∫₀^Tₛ e^(A s) ds,
//
// computed exactly (to rounding) from one matrix exponential of the augmented matrix
// exp([A B; 0 0] Tₛ) = [e^(ATₛ) ΓB; 0 I] (Van Loan, IEEE TAC 23 (1978) 395–404), by Eigen's
// scaling and squaring with a [13/13] Padé approximant (Higham, SIAM J. Matrix Anal. Appl. 26
// (2005) 1179–1193). No Γ⁻¹ or A⁻¹ is formed, so a singular A (an integrator) is fine.
#pragma once

#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify {

struct ZeroOrderHold {
  double sample_period = 0.0;  // Tₛ > 0, s
  Eigen::MatrixXd Ad;          // e^(A Tₛ), n×n
  Eigen::MatrixXd Bd;          // Γ B = ∫₀^Tₛ e^(A s) ds B, n×m
  Eigen::MatrixXd Phi;         // Ad − Bd K, n×n: the sampled closed loop at the sample instants
};

// @throws PreconditionError for mismatched sizes, a non-finite entry or Tₛ ≤ 0.
ZeroOrderHold DiscretizeZeroOrderHold(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& K,
                                      double sample_period);

}  // namespace stabilis::certify
