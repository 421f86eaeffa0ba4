// What the triangular Lyapunov and Stein kernels share about a quasi-triangular T (a real Schur
// form: 1×1 blocks and 2×2 blocks where T(k+1, k) ≠ 0): its block structure, where to split it,
// and the small systems of its blocks (internal).
#pragma once

#include <vector>

#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify::internal {

// The first index of every diagonal block of T, closed by n.
std::vector<Eigen::Index> QuasiTriangularBlockStarts(const Eigen::Ref<const Eigen::MatrixXd>& T);

// A split of order n near n/2 that does not cut a 2×2 block of T. @pre n ≥ 2.
Eigen::Index QuasiTriangularSplit(const Eigen::Ref<const Eigen::MatrixXd>& T);

// Solves K y = f for a square K of order m ≤ 4 by Gaussian elimination with complete pivoting
// (K and f are overwritten). Pivots below smin = max(u·max|K|, tiny) are replaced by smin (as
// LAPACK's dlasy2 does); returns whether that happened.
bool SolveSmallSystem(int m, double K[4][4], double f[4], double y[4]);

}  // namespace stabilis::certify::internal
