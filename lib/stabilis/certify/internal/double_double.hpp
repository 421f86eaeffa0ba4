// Error-free transformations of double-double arithmetic shared by the compensated residuals of
// the Lyapunov and Stein solvers (internal): Veltkamp's split, Knuth's TwoSum, and the n³ kernel
// F += M B with every product and sum compensated.
#pragma once

#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify::internal {

// Veltkamp split a = hi + lo with hi holding the leading 26 bits (exact products hi·hi').
inline constexpr double kVeltkampSplitter = 134217729.0;  // 2^27 + 1

inline void Split(double a, double* hi, double* lo) {
  const double c = kVeltkampSplitter * a;
  *hi = c - (c - a);
  *lo = a - *hi;
}

// Knuth's TwoSum: s + e = a + b exactly.
inline void TwoSum(double a, double b, double* s, double* e) {
  *s = a + b;
  const double bb = *s - a;
  *e = (a - (*s - bb)) + (b - bb);
}

// (F_hi, F_lo) += M B in double-double (F_hi, F_lo of M's rows × B's columns): every product
// exact (FMA on x86-64 with AVX2 and FMA, Dekker's split otherwise), every sum compensated.
void AccumulateCompensatedProduct(const Eigen::MatrixXd& M, const Eigen::MatrixXd& B, Eigen::MatrixXd* F_hi,
                                  Eigen::MatrixXd* F_lo);

}  // namespace stabilis::certify::internal
