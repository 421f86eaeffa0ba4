#include "stabilis/certify/internal/stein_residual.hpp"
#include "stabilis/certify/internal/double_double.hpp"

#include <cmath>

namespace stabilis::certify::internal {
namespace {

// Stein-prefixed helpers: compensated_residual.cpp's anonymous ones live in this namespace too and
// may share a unity batch with this file (the kernels are double_double.hpp's).
using Eigen::Index;
using Eigen::MatrixXd;

// (hi, lo) = M B in double-double.
void SteinCompensatedProduct(const MatrixXd& M, const MatrixXd& B, MatrixXd* F_hi, MatrixXd* F_lo) {
  F_hi->setZero(M.rows(), B.cols());
  F_lo->setZero(M.rows(), B.cols());
  AccumulateCompensatedProduct(M, B, F_hi, F_lo);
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
