// The 1×1/2×2 block systems of the triangular Lyapunov and Stein kernels (internal).
#pragma once

namespace stabilis::certify::internal {

// Solves K y = f for a square K of order m ≤ 4 by Gaussian elimination with complete pivoting
// (K and f are overwritten). Pivots below smin = max(u·max|K|, tiny) are replaced by smin (as
// LAPACK's dlasy2 does); returns whether that happened.
bool SolveSmallSystem(int m, double K[4][4], double f[4], double y[4]);

}  // namespace stabilis::certify::internal
