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

// F(:, j) += Aᵀ(:, k) R(k, j) over k, for every j: the n³ part. The inner loop runs over i with
// independent accumulators, so it vectorizes without reassociating anything. Two builds of it:
// with FMA the product error is one fused multiply-add (TwoProduct), without it Dekker's split.
template <bool kFma>
__attribute__((always_inline)) inline void AccumulateAtR(const MatrixXd& At, const MatrixXd& At_hi,
                                                         const MatrixXd& At_lo, const MatrixXd& R,
                                                         const MatrixXd& R_hi, const MatrixXd& R_lo, MatrixXd* F_hi,
                                                         MatrixXd* F_lo) {
  const Index n = At.rows();
  for (Index j = 0; j < n; ++j) {
    double* __restrict hi = F_hi->col(j).data();
    double* __restrict lo = F_lo->col(j).data();
    for (Index k = 0; k < n; ++k) {
      const double b = R(k, j);
      if (b == 0.0) continue;
      const double* __restrict a = At.col(k).data();
      if constexpr (kFma) {
        for (Index i = 0; i < n; ++i) {
          const double p = a[i] * b;
          const double e = __builtin_fma(a[i], b, -p);
          const double s = hi[i] + p;
          const double bb = s - hi[i];
          lo[i] += ((hi[i] - (s - bb)) + (p - bb)) + e;
          hi[i] = s;
        }
      } else {
        const double b_hi = R_hi(k, j), b_lo = R_lo(k, j);
        const double* __restrict a_hi = At_hi.col(k).data();
        const double* __restrict a_lo = At_lo.col(k).data();
        for (Index i = 0; i < n; ++i) AccumulateProduct(a[i], a_hi[i], a_lo[i], b, b_hi, b_lo, &hi[i], &lo[i]);
      }
    }
  }
}

#if defined(__x86_64__) && defined(__GNUC__)
__attribute__((target("avx2,fma"))) void AccumulateAtRFma(const MatrixXd& At, const MatrixXd& R, MatrixXd* F_hi,
                                                          MatrixXd* F_lo) {
  AccumulateAtR<true>(At, At, At, R, R, R, F_hi, F_lo);
}
bool HasFma() { return __builtin_cpu_supports("fma") && __builtin_cpu_supports("avx2"); }
#else
void AccumulateAtRFma(const MatrixXd&, const MatrixXd&, MatrixXd*, MatrixXd*) {}
bool HasFma() { return false; }
#endif

}  // namespace

MatrixXd CompensatedLyapunovResidual(const MatrixXd& A, const MatrixXd& R, const MatrixXd& S, double psi) {
  const Index n = A.rows();
  const MatrixXd At = A.transpose();  // column k of Aᵀ (row k of A) is contiguous
  MatrixXd R_hi(n, n), R_lo(n, n);
  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i < n; ++i) Split(R(i, j), &R_hi(i, j), &R_lo(i, j));
  MatrixXd F_hi = MatrixXd::Zero(n, n), F_lo = MatrixXd::Zero(n, n);
  if (HasFma()) {
    AccumulateAtRFma(At, R, &F_hi, &F_lo);
  } else {
    MatrixXd At_hi(n, n), At_lo(n, n);
    for (Index j = 0; j < n; ++j)
      for (Index i = 0; i < n; ++i) Split(At(i, j), &At_hi(i, j), &At_lo(i, j));
    AccumulateAtR<false>(At, At_hi, At_lo, R, R_hi, R_lo, &F_hi, &F_lo);
  }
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
