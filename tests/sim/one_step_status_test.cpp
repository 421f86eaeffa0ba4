// What both one-step integrators (Rodas4, rosenbrock.hpp; ExpRK4, exponential.hpp) report when
// they cannot finish: the same Status, with the state left finite.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/one_step_systems.hpp"
#include "stabilis/sim/exponential.hpp"
#include "stabilis/sim/rosenbrock.hpp"

namespace stabilis::sim {
namespace {

using test_systems::BlowUp;
using test_systems::Nonlinear;
using test_systems::Tolerances;

template <typename Method>
class OneStepIntegrator : public testing::Test {};
using Methods = testing::Types<Rodas4, ExponentialRK4>;
TYPED_TEST_SUITE(OneStepIntegrator, Methods);

TYPED_TEST(OneStepIntegrator, TooManyStepsIsAStatus) {
  Nonlinear s;
  RosenbrockOptions o = Tolerances(2, 1e-10, 1e-12);
  o.max_steps = 10;
  TypeParam method(2, o);
  Eigen::Vector2d y(1, 1);
  double h = 0, t = 0;
  EXPECT_EQ(method.Integrate(s, 0, 10, y.data(), &h, &t), TypeParam::Status::kTooManySteps);
  EXPECT_LT(t, 10);
  EXPECT_GT(t, 0);
  EXPECT_TRUE(y.allFinite());
}

TYPED_TEST(OneStepIntegrator, FiniteTimeBlowUpEndsInAFailureNotANumber) {
  BlowUp s;
  TypeParam method(1, Tolerances(1, 1e-8, 1e-10));
  double y = 1, h = 0, t = 0;
  const auto status = method.Integrate(s, 0, 2, &y, &h, &t);
  EXPECT_NE(status, TypeParam::Status::kOk) << TypeParam::StatusToString(status);
  EXPECT_LT(t, 1.0 + 1e-6);  // the numerical blow-up time is within the tolerance of 1
  EXPECT_GT(t, 0.99);
  EXPECT_TRUE(std::isfinite(y));
}

}  // namespace
}  // namespace stabilis::sim
