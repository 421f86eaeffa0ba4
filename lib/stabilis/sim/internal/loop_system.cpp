#include "stabilis/sim/internal/loop_system.hpp"

#include <algorithm>
#include <cmath>

namespace stabilis::sim::internal {

LoopSystem::LoopSystem(const model::Tape& f, const model::Tape& jac, Controller& controller, int n, int m,
                       const double* x_star)
    : u_held(m, 0.0),
      u(m, 0.0),
      f_(&f),
      jac_(&jac),
      controller_(&controller),
      n_(n),
      m_(m),
      sampled_(controller.sample_period() > 0),
      x_star_(x_star),
      in_(n + m, 0.0),
      out_(jac.num_outputs(), 0.0),
      work_f_(f.workspace_size(), 0.0),
      work_j_(jac.workspace_size(), 0.0),
      dudx_(static_cast<size_t>(m) * n, 0.0),
      row_major_(static_cast<size_t>(n + 1) * (n + 1), 0.0) {}

void LoopSystem::Inputs(const double* x) {
  std::copy(x, x + n_, in_.begin());
  if (sampled_) {
    std::copy(u_held.begin(), u_held.end(), u.begin());
  } else {
    faults |= controller_->Update(x, u.data());
  }
  for (int j = 0; j < m_; ++j) in_[n_ + j] = u[j] + (d_u ? d_u[j] : 0.0);
}

bool LoopSystem::Rhs(const double* y, double* dy) {
  Inputs(y);
  f_->Evaluate(in_.data(), dy, work_f_.data());
  double q = 0;
  for (int i = 0; i < n_; ++i) {
    if (d_x) dy[i] += d_x[i];
    const double e = y[i] - x_star_[i];
    q += e * e;
  }
  dy[n_] = q;
  for (int i = 0; i <= n_; ++i) {
    if (!std::isfinite(dy[i])) return false;
  }
  return true;
}

const double* LoopSystem::JacobianRowMajor(const double* y) {
  const int n = n_, m = m_, N = n + 1;
  double* J = row_major_.data();
  Inputs(y);
  jac_->Evaluate(in_.data(), out_.data(), work_j_.data());
  const double* dfdx = out_.data();
  const double* dfdu = out_.data() + static_cast<size_t>(n) * n;
  if (!sampled_) controller_->Jacobian(y, dudx_.data());
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < n; ++k) {
      double v = dfdx[i * n + k];
      if (!sampled_) {
        for (int j = 0; j < m; ++j) v += dfdu[i * m + j] * dudx_[j * n + k];
      }
      J[i * N + k] = v;
    }
    J[i * N + n] = 0;
  }
  for (int k = 0; k < n; ++k) J[n * N + k] = 2 * (y[k] - x_star_[k]);
  J[n * N + n] = 0;
  return J;
}

void LoopSystem::Jacobian(const double* y, Eigen::MatrixXd& J) {
  const double* row_major = JacobianRowMajor(y);
  const int N = n_ + 1;
  for (int i = 0; i < N; ++i)
    for (int k = 0; k < N; ++k) J(i, k) = row_major[static_cast<size_t>(i) * N + k];
}

void LoopSystem::Jacobian(double, const double* y, double* J) {
  const double* row_major = JacobianRowMajor(y);
  const int N = n_ + 1;
  for (int i = 0; i < N; ++i)
    for (int k = 0; k < N; ++k) J[static_cast<size_t>(k) * N + i] = row_major[static_cast<size_t>(i) * N + k];
}

}  // namespace stabilis::sim::internal
