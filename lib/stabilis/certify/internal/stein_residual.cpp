#include "stabilis/certify/internal/stein_residual.hpp"
#include "stabilis/certify/internal/double_double.hpp"

#include <cmath>

namespace stabilis::certify::internal {
namespace {

// Stein-prefixed helpers: compensated_residual.cpp's anonymous ones live in this namespace too and
// may share a unity batch with this file (Split and TwoSum are double_double.hpp's).
using Eigen::Index;
using Eigen::MatrixXd;

// (hi, lo) += M B in double-double, M and B n×n: F(:, j) += M(:, k) B(k, j) with independent
// accumulators over the contiguous column of M (vectorizes without reassociation).
template <bool kFma>
__attribute__((always_inline)) inline void SteinAccumulateProduct(const MatrixXd& M,
                                                                  const MatrixXd& M_hi,
                                                                  const MatrixXd& M_lo,
                                                                  const MatrixXd& B, MatrixXd* F_hi,
                                                                  MatrixXd* F_lo) {
  const Index n = M.rows(), inner = M.cols();
  for (Index j = 0; j < B.cols(); ++j) {
    double* __restrict hi = F_hi->col(j).data();
    double* __restrict lo = F_lo->col(j).data();
    for (Index k = 0; k < inner; ++k) {
      const double b = B(k, j);
      if (b == 0.0) continue;
      const double* __restrict a = M.col(k).data();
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
        double b_hi, b_lo;
        Split(b, &b_hi, &b_lo);
        const double* __restrict a_hi = M_hi.col(k).data();
        const double* __restrict a_lo = M_lo.col(k).data();
        for (Index i = 0; i < n; ++i) {
          const double p = a[i] * b;
          const double e =
              ((a_hi[i] * b_hi - p) + a_hi[i] * b_lo + a_lo[i] * b_hi) + a_lo[i] * b_lo;
          const double s = hi[i] + p;
          const double bb = s - hi[i];
          lo[i] += ((hi[i] - (s - bb)) + (p - bb)) + e;
          hi[i] = s;
        }
      }
    }
  }
}

#if defined(__x86_64__) && defined(__GNUC__)
__attribute__((target("avx2,fma"))) void SteinAccumulateProductFma(const MatrixXd& M,
                                                                   const MatrixXd& B,
                                                                   MatrixXd* F_hi, MatrixXd* F_lo) {
  SteinAccumulateProduct<true>(M, M, M, B, F_hi, F_lo);
}
bool SteinHasFma() { return __builtin_cpu_supports("fma") && __builtin_cpu_supports("avx2"); }
#else
void SteinAccumulateProductFma(const MatrixXd&, const MatrixXd&, MatrixXd*, MatrixXd*) {}
bool SteinHasFma() { return false; }
#endif

// (hi, lo) = M B in double-double.
void SteinCompensatedProduct(const MatrixXd& M, const MatrixXd& B, MatrixXd* F_hi, MatrixXd* F_lo) {
  F_hi->setZero(M.rows(), B.cols());
  F_lo->setZero(M.rows(), B.cols());
  if (SteinHasFma()) {
    SteinAccumulateProductFma(M, B, F_hi, F_lo);
    return;
  }
  MatrixXd M_hi(M.rows(), M.cols()), M_lo(M.rows(), M.cols());
  for (Index j = 0; j < M.cols(); ++j)
    for (Index i = 0; i < M.rows(); ++i) Split(M(i, j), &M_hi(i, j), &M_lo(i, j));
  SteinAccumulateProduct<false>(M, M_hi, M_lo, B, F_hi, F_lo);
}

}  // namespace

MatrixXd CompensatedSteinResidual(const MatrixXd& Phi, const MatrixXd& R, const MatrixXd& S,
                                  double gamma) {
  const Index n = Phi.rows();
  MatrixXd G_hi, G_lo, F_hi, F_lo;
  SteinCompensatedProduct(R, Phi, &G_hi, &G_lo);  // G = R Φ
  const MatrixXd Phi_t = Phi.transpose();
  SteinCompensatedProduct(Phi_t, G_hi, &F_hi, &F_lo);  // Φᵀ G_hi
  F_lo.noalias() += Phi_t * G_lo;                      // Φᵀ G_lo: O(u) of the rest
  double gamma_hi, gamma_lo;
  Split(gamma, &gamma_hi, &gamma_lo);
  MatrixXd E(n, n);
  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i <= j; ++i) {
      // −γ R(i, j) exactly as p + e (Dekker's product), then the compensated sums.
      const double r = R(i, j);
      double r_hi, r_lo;
      Split(r, &r_hi, &r_lo);
      const double p = -gamma * r;
      const double e =
          ((-gamma_hi * r_hi - p) - gamma_hi * r_lo - gamma_lo * r_hi) - gamma_lo * r_lo;
      double hi = F_hi(i, j), lo = F_lo(i, j) + e;
      double s, q;
      TwoSum(hi, p, &s, &q);
      hi = s;
      lo += q;
      TwoSum(hi, S(i, j), &s, &q);
      E(i, j) = E(j, i) = s + (lo + q);
    }
  return E;
}

}  // namespace stabilis::certify::internal
