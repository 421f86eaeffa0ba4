// Small systems with known solutions for the one-step integrators' tests (rosenbrock_test.cpp,
// exponential_test.cpp), and their tolerance helper.
#pragma once

#include <cmath>

#include "stabilis/linalg/dense.hpp"
#include "stabilis/sim/rosenbrock.hpp"

namespace stabilis::sim::test_systems {

// A smooth nonlinear system with a closed form: y₁ = 1/(1+t), y₂ = e^{−t}/(1+t)², from y(0) = (1,
// 1):
//   ẏ₁ = −y₁²,   ẏ₂ = −(2 y₁ + 1) y₂.
class Nonlinear final : public RosenbrockSystem {
 public:
  bool Rhs(const double* y, double* dy) override {
    dy[0] = -y[0] * y[0];
    dy[1] = -(2 * y[0] + 1) * y[1];
    return true;
  }
  void Jacobian(const double* y, Eigen::MatrixXd& J) override {
    J << -2 * y[0], 0, -2 * y[1], -(2 * y[0] + 1);
  }
  static Eigen::Vector2d Exact(double t) {
    return {1 / (1 + t), std::exp(-t) / ((1 + t) * (1 + t))};
  }
};

// ẏ = y²: blows up at t = 1 from y(0) = 1.
class BlowUp final : public RosenbrockSystem {
 public:
  bool Rhs(const double* y, double* dy) override {
    dy[0] = y[0] * y[0];
    return std::isfinite(dy[0]);
  }
  void Jacobian(const double* y, Eigen::MatrixXd& J) override { J(0, 0) = 2 * y[0]; }
};

inline RosenbrockOptions Tolerances(int n, double rtol, double atol) {
  RosenbrockOptions o;
  o.rtol = rtol;
  o.atol = Eigen::VectorXd::Constant(n, atol);
  return o;
}

}  // namespace stabilis::sim::test_systems
