// Rodas4 and ExponentialRK4 allocate nothing while they integrate (STYLE.md habit 8): every
// global operator new of this test binary is counted, and Integrate must not move the count.
#include <gtest/gtest.h>

#include "common/allocation_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

#include "stabilis/sim/exponential.hpp"
#include "stabilis/sim/rosenbrock.hpp"

namespace stabilis::sim {
namespace {

// A stiff Van der Pol oscillator (μ = 100): many accepted and rejected steps.
class VanDerPol final : public RosenbrockSystem {
 public:
  bool Rhs(const double* y, double* dy) override {
    dy[0] = y[1];
    dy[1] = 100 * (1 - y[0] * y[0]) * y[1] - y[0];
    return true;
  }
  void Jacobian(const double* y, Eigen::MatrixXd& J) override {
    J(0, 0) = 0;
    J(0, 1) = 1;
    J(1, 0) = -200 * y[0] * y[1] - 1;
    J(1, 1) = 100 * (1 - y[0] * y[0]);
  }
};

TEST(Rodas4Allocations, IntegrateNeverAllocates) {
  VanDerPol s;
  RosenbrockOptions o;
  o.rtol = 1e-6;
  o.atol = Eigen::VectorXd::Constant(2, 1e-8);
  Rodas4 rodas(2, o);
  double y[2] = {2, 0}, h = 0, t = 0;
  const long before = g_allocations.load();
  for (int k = 1; k <= 100; ++k) ASSERT_EQ(rodas.Integrate(s, t, 3.0 * k, y, &h, &t), Rodas4::Status::kOk);
  EXPECT_EQ(g_allocations.load(), before);
  EXPECT_GT(rodas.stats().steps, 1000);
  EXPECT_GT(rodas.stats().rejected, 0);
}

TEST(ExponentialRK4Allocations, IntegrateNeverAllocates) {
  // Refreshes of L, φ-cache misses, rejections and the squared deviation all happen here.
  VanDerPol s;
  RosenbrockOptions o;
  o.rtol = 1e-6;
  o.atol = Eigen::VectorXd::Constant(2, 1e-8);
  ExponentialRK4 method(2, o);
  method.IntegrateSquaredDeviation(Eigen::Vector2d(0.1, 0), 1e-8);
  double y[2] = {2, 0}, h = 0, t = 0;
  const long before = g_allocations.load();
  for (int k = 1; k <= 100; ++k) {
    ASSERT_EQ(method.Integrate(s, t, 3.0 * k, y, &h, &t), ExponentialRK4::Status::kOk);
  }
  EXPECT_EQ(g_allocations.load(), before);
  EXPECT_GT(method.stats().steps, 1000);
  EXPECT_GT(method.stats().rejected, 0);
  EXPECT_GT(method.stats().refreshes, 10);
  EXPECT_GT(method.stats().phi_evaluations, method.stats().refreshes);
}

}  // namespace
}  // namespace stabilis::sim
