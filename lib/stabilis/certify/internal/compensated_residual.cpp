#include "stabilis/certify/internal/compensated_residual.hpp"
#include "stabilis/certify/internal/double_double.hpp"

#include <cmath>
#include <vector>

namespace stabilis::certify::internal {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;

// Double-double accumulator: (hi, lo) += a·b exactly up to the final O(u²) compensation error.
inline void AccumulateProduct(double a, double a_hi, double a_lo, double b, double b_hi, double b_lo,
                              double* hi, double* lo) {
  const double p = a * b;
  const double e = ((a_hi * b_hi - p) + a_hi * b_lo + a_lo * b_hi) + a_lo * b_lo;
  double s, q;
  TwoSum(*hi, p, &s, &q);
  *hi = s;
  *lo += q + e;
}

}  // namespace

MatrixXd CompensatedLyapunovResidual(const MatrixXd& A, const MatrixXd& R, const MatrixXd& S, double psi) {
  const Index n = A.rows();
  const MatrixXd At = A.transpose();  // column k of Aᵀ (row k of A) is contiguous
  MatrixXd R_hi(n, n), R_lo(n, n);
  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i < n; ++i) Split(R(i, j), &R_hi(i, j), &R_lo(i, j));
  MatrixXd F_hi = MatrixXd::Zero(n, n), F_lo = MatrixXd::Zero(n, n);
  AccumulateCompensatedProduct(At, R, &F_hi, &F_lo);  // F = Aᵀ R, the n³ part
  // E(i, j) = F(i, j) + F(j, i) + ψ R(i, j) + S(i, j), each term exact or double-double.
  double psi_hi, psi_lo;
  Split(psi, &psi_hi, &psi_lo);
  MatrixXd E(n, n);
  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i <= j; ++i) {
      double hi = F_hi(i, j), lo = F_lo(i, j) + F_lo(j, i);
      double s, q;
      TwoSum(hi, F_hi(j, i), &s, &q);
      hi = s;
      lo += q;
      AccumulateProduct(psi, psi_hi, psi_lo, R(i, j), R_hi(i, j), R_lo(i, j), &hi, &lo);
      TwoSum(hi, S(i, j), &s, &q);
      E(i, j) = E(j, i) = s + (lo + q);
    }
  return E;
}

}  // namespace stabilis::certify::internal
