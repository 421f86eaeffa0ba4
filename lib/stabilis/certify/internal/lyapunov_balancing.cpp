#include "stabilis/certify/internal/lyapunov_balancing.hpp"

#include <lapacke.h>

#include <cmath>
#include <stdexcept>

namespace stabilis::certify::internal {

using Eigen::Index;
using Eigen::MatrixXd;

LyapunovBalancing LyapunovBalancing::Identity(const MatrixXd& A) {
  LyapunovBalancing b;
  b.A_b_ = A;
  const Index n = A.rows();
  b.p_.resize(static_cast<size_t>(n));
  for (Index i = 0; i < n; ++i) b.p_[static_cast<size_t>(i)] = i;
  b.d_ = Eigen::VectorXd::Ones(n);
  b.identity_ = true;
  return b;
}

LyapunovBalancing::LyapunovBalancing(const MatrixXd& A, bool scale) {
  const Index n = A.rows();
  const auto ln = static_cast<lapack_int>(n);
  A_b_ = A;
  lapack_int ilo = 1, ihi = ln;
  Eigen::VectorXd factors(n);
  const char job = scale ? 'B' : 'P';
  if (LAPACKE_dgebal(LAPACK_COL_MAJOR, job, ln, A_b_.data(), ln, &ilo, &ihi, factors.data()) != 0)
    throw std::logic_error("LyapunovBalancing: dgebal rejected its arguments");
  // V = P D, recovered from dgebal's encoding by back-transforming the identity (dgebak, side 'R':
  // x = V y for an eigenvector y of A_b) rather than by decoding the permutation list by hand.
  MatrixXd V = MatrixXd::Identity(n, n);
  if (LAPACKE_dgebak(LAPACK_COL_MAJOR, job, 'R', ln, ilo, ihi, factors.data(), ln, V.data(), ln) != 0)
    throw std::logic_error("LyapunovBalancing: dgebak rejected its arguments");
  p_.resize(static_cast<size_t>(n));
  d_.resize(n);
  identity_ = true;
  for (Index j = 0; j < n; ++j) {
    Index row = 0;
    V.col(j).cwiseAbs().maxCoeff(&row);
    p_[static_cast<size_t>(j)] = row;
    d_(j) = V(row, j);
    if (row != j || d_(j) != 1.0) identity_ = false;
  }
}

double LyapunovBalancing::max_scale_ratio() const { return d_.maxCoeff() / d_.minCoeff(); }

MatrixXd LyapunovBalancing::ToBalanced(const MatrixXd& S) const {
  if (identity_) return S;
  const Index n = S.rows();
  MatrixXd S_b(n, n);
  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i < n; ++i) S_b(i, j) = d_(i) * d_(j) * S(p_[static_cast<size_t>(i)], p_[static_cast<size_t>(j)]);
  return S_b;
}

MatrixXd LyapunovBalancing::FromBalanced(const MatrixXd& R_b) const {
  if (identity_) return R_b;
  const Index n = R_b.rows();
  MatrixXd R(n, n);
  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i < n; ++i)
      R(p_[static_cast<size_t>(i)], p_[static_cast<size_t>(j)]) = R_b(i, j) / d_(i) / d_(j);
  return R;
}

double LyapunovBalancing::OriginalNorm(const MatrixXd& M_b) const {
  if (identity_) return M_b.norm();
  // Scaled accumulation: entries can span far more than the double exponent range squared allows.
  double scale = 0.0, sum = 1.0;
  for (Index j = 0; j < M_b.cols(); ++j)
    for (Index i = 0; i < M_b.rows(); ++i) {
      const double v = std::abs(M_b(i, j) / d_(i) / d_(j));
      if (v == 0.0) continue;
      if (v > scale) {
        sum = 1.0 + sum * (scale / v) * (scale / v);
        scale = v;
      } else {
        sum += (v / scale) * (v / scale);
      }
    }
  return scale * std::sqrt(sum);
}

}  // namespace stabilis::certify::internal
