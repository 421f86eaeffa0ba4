// Rodas4 on its own (rosenbrock.hpp): a stiff linear system against its matrix exponential,
// the observed order with fixed steps, the error estimate's order, landing on stops, and the
// failure statuses. Allocation: rosenbrock_allocation_test.cpp.
#include "stabilis/sim/rosenbrock.hpp"

#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <limits>

#include "sim/one_step_systems.hpp"

namespace stabilis::sim {
namespace {

using test_systems::Nonlinear;
using test_systems::Tolerances;

// ẏ = A y with eigenvalues −1, −10, −1000 (non-normal).
class LinearSystem final : public RosenbrockSystem {
 public:
  Eigen::Matrix3d A{{-1, 20, 0}, {0, -10, 5}, {3, 0, -1000}};
  bool Rhs(const double* y, double* dy) override {
    Eigen::Map<Eigen::Vector3d> out(dy);
    out = A * Eigen::Map<const Eigen::Vector3d>(y);
    return true;
  }
  void Jacobian(const double*, Eigen::MatrixXd& J) override { J = A; }
};

TEST(Rodas4, StiffLinearSystemWithinTheTolerance) {
  LinearSystem s;
  const Eigen::Vector3d y0(1, -2, 3);
  for (double rtol : {1e-4, 1e-6, 1e-8, 1e-10}) {
    Rodas4 rodas(3, Tolerances(3, rtol, rtol * 1e-2));
    Eigen::Vector3d y = y0;
    double h = 0, t = 0, worst = 0;
    for (int k = 1; k <= 20; ++k) {  // stops every 0.1 s, step size carried across them
      ASSERT_EQ(rodas.Integrate(s, t, 0.1 * k, y.data(), &h, &t), Rodas4::Status::kOk);
      ASSERT_EQ(t, 0.1 * k);  // lands exactly
      const Eigen::Vector3d exact = (s.A * t).exp() * y0;
      worst = std::max(worst, (y - exact).cwiseAbs().maxCoeff() / (rtol * y0.norm()));
    }
    // Global error in units of rtol·‖y₀‖: local control at the tolerance, accumulated over
    // O(10²) steps of a contracting flow.
    EXPECT_LT(worst, 20) << "rtol " << rtol;
    EXPECT_GT(rodas.stats().steps, 0);
    EXPECT_EQ(rodas.stats().jacobian_evaluations, rodas.stats().steps);  // a rejected step reuses J(y₀)
    EXPECT_EQ(rodas.stats().factorizations, rodas.stats().steps + rodas.stats().rejected);
  }
}

// Fixed steps: a tolerance no step can fail and a proposal longer than every interval, so each
// call takes exactly one step of h = t_end − t.
Eigen::Vector2d FixedSteps(double h, int steps) {
  Nonlinear s;
  Rodas4 rodas(2, Tolerances(2, 0.5, 1e6));
  Eigen::Vector2d y(1, 1);
  double t = 0;
  for (int k = 0; k < steps; ++k) {
    double proposal = 1e9;
    EXPECT_EQ(rodas.Integrate(s, t, (k + 1) * h, y.data(), &proposal, &t), Rodas4::Status::kOk);
  }
  EXPECT_EQ(rodas.stats().steps, steps);
  return y;
}

TEST(Rodas4, ObservedOrderIsFour) {
  const double T = 1;
  double previous = 0;
  for (int steps : {8, 16, 32, 64}) {
    const double err = (FixedSteps(T / steps, steps) - Nonlinear::Exact(T)).norm();
    if (previous > 0) {
      const double order = std::log2(previous / err);
      EXPECT_NEAR(order, 4.0, 0.3) << steps << " steps: errors " << previous << " -> " << err;
    }
    previous = err;
  }
}

TEST(Rodas4, LocalErrorEstimateIsOfOrderFour) {
  // u₆ = y₁ − ŷ₁ estimates the local error of the order-3 solution: O(h⁴). Measured through
  // the controller: dividing rtol by 16 = 2⁴ should double the number of steps.
  Nonlinear s;
  long steps[2];
  int i = 0;
  for (double rtol : {1e-6, 1e-6 / 16}) {
    Rodas4 rodas(2, Tolerances(2, rtol, 1e-14));
    Eigen::Vector2d y(1, 1);
    double h = 0, t = 0;
    ASSERT_EQ(rodas.Integrate(s, 0, 20, y.data(), &h, &t), Rodas4::Status::kOk);
    steps[i++] = rodas.stats().steps;
  }
  EXPECT_NEAR(static_cast<double>(steps[1]) / steps[0], 2.0, 0.3) << steps[0] << " -> " << steps[1];
}

TEST(Rodas4, InvalidOptionsNameTheField) {
  RosenbrockOptions o = Tolerances(2, 1e-8, 1e-10);
  o.atol(1) = 0;
  std::string error;
  EXPECT_FALSE(o.IsValid(2, &error));
  EXPECT_NE(error.find("atol[1]"), std::string::npos) << error;
  EXPECT_THROW(Rodas4(2, o), std::invalid_argument);
  EXPECT_FALSE(Tolerances(3, 1e-8, 1e-10).IsValid(2, &error));
  EXPECT_NE(error.find("3 entries"), std::string::npos) << error;
}

}  // namespace
}  // namespace stabilis::sim
