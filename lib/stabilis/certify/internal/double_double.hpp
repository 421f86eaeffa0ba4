// Error-free transformations of double-double arithmetic shared by the compensated residuals of
// the Lyapunov and Stein solvers (internal): Veltkamp's split and Knuth's TwoSum.
#pragma once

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

}  // namespace stabilis::certify::internal
