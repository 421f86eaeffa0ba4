// Residual of the shifted Stein equation in twice the working precision (internal), for the
// iterative refinement of stein.hpp:
//
//     E = Φᵀ R Φ − γ R + S,    R = Rᵀ, S = Sᵀ (n×n), γ > 0,
//
// computed as if in double-double and rounded once, the Stein twin of compensated_residual.hpp:
// G = R Φ is accumulated in double-double (TwoProduct by FMA where the CPU has it — chosen at run
// time — else Dekker/Veltkamp; Knuth's TwoSum; the Dot2 scheme of Ogita, Rump & Oishi, SIAM J. Sci.
// Comput. 26(6), 2005) and kept as G_hi + G_lo; then Φᵀ G_hi again in double-double and Φᵀ G_lo in
// double (it is u of the rest, so its rounding is O(u²)). Error ≈ u|E| + O(n u²)(|Φ|ᵀ|R||Φ| + γ|R|
// + |S|): accurate even when E is 1e-16 of its terms. Cost: 2n³ double-double multiply-adds (≈ 20
// n³ flops with FMA), run only when the solver refines.
#pragma once

#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify::internal {

// Returns E = ΦᵀRΦ − γR + S, exactly symmetric (upper triangle mirrored). The caller guarantees
// R and S are exactly symmetric.
Eigen::MatrixXd CompensatedSteinResidual(const Eigen::MatrixXd& Phi, const Eigen::MatrixXd& R,
                                         const Eigen::MatrixXd& S, double gamma);

}  // namespace stabilis::certify::internal
