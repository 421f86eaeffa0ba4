// Residual of the shifted Lyapunov equation in twice the working precision (internal), for
// iterative refinement.
//
//     E = Aᵀ R + R A + ψ R + S,    R = Rᵀ, S = Sᵀ (n×n),
//
// computed as if in double-double and rounded once: every product is split exactly (TwoProduct:
// one fused multiply-add where the CPU has FMA — chosen at run time, the library is built for
// baseline x86-64 — else Dekker's product with Veltkamp splitting) and every sum is compensated (Knuth's TwoSum), i.e. the Dot2 algorithm of Ogita, Rump &
// Oishi (SIAM J. Sci. Comput. 26(6), 2005). Error: |Ê − E| ≤ u|E| + γ_{2n+2}² (|A|ᵀ|R| + |R||A| +
// |ψR| + |S|), u = 2⁻⁵³ — the residual of a computed R is then accurate even when it is 1e-16 of
// its terms, which a double residual is not; this is what lets refinement reduce the forward
// error of an ill-conditioned solve below condition × u (Higham, Accuracy and Stability, §12.1).
// Cost: n³ double-double multiply-adds (≈ 10 n³ flops with FMA, vectorized four-wide; ≈ 20 n³
// two-wide without), a fraction of the Schur decomposition; it runs only when the solver refines.
// Entries beyond ~1e300 overflow the splitting (not an issue for balanced data).
#pragma once

#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify::internal {

// Returns E = AᵀR + RA + ψR + S (symmetric) for square A and symmetric R, S of its size. Only
// R's symmetry is used (R A = (Aᵀ R)ᵀ); the caller guarantees R and S are exactly symmetric.
Eigen::MatrixXd CompensatedLyapunovResidual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& R,
                                            const Eigen::MatrixXd& S, double psi);

}  // namespace stabilis::certify::internal
