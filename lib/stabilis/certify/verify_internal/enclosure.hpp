// Interval enclosures of the shifted matrices the verifier needs, computed in floating point
// with outward rounding (verify_internal/directed.hpp), and their midpoint–radius form.
#pragma once

#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify::verify::internal {

// lo ≤ X ≤ hi entrywise for the exact matrix X.
struct IntervalMatrix {
  Eigen::MatrixXd lo;
  Eigen::MatrixXd hi;
};

// mid symmetric (if lo, hi are) and radius ≥ |X − mid| for every X in [lo, hi].
struct MidRad {
  Eigen::MatrixXd mid;
  Eigen::MatrixXd radius;
};
MidRad ToMidRad(const IntervalMatrix& x);

// sign·R + shift·I for a point matrix R and a point shift (sign = ±1).
IntervalMatrix EncloseSignedShift(const Eigen::MatrixXd& R, double sign, double shift);

// S′ − phi·R with S′ = −(A_CᵀR + R A_C + ψR), for A_C ∈ [A_lo, A_hi], ψ ∈ [psi_lo, psi_hi] and
// point R (symmetric) and phi. The result is exactly symmetric: entry (i, j) and (j, i) are
// computed by the same operations on the same operands.
IntervalMatrix EncloseShiftedLyapunovResidual(const Eigen::MatrixXd& A_lo,
                                              const Eigen::MatrixXd& A_hi, const Eigen::MatrixXd& R,
                                              double psi_lo, double psi_hi, double phi);

}  // namespace stabilis::certify::verify::internal
