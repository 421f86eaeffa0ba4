// PIController: the discrete PI law, anti-windup by back-calculation, bumpless reset.
#include "stabilis/runtime/pi_controller.hpp"
#include "stabilis/runtime/cascade_inner_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace stabilis::runtime {
namespace {

PIParams UnitPiParams() {
  PIParams p;
  p.kp = 2;
  p.ki = 5;
  p.kt = 2.5;  // ki / kp
  p.sample_period = 0.001;
  p.u_min = -1;
  p.u_max = 1;
  return p;
}

TEST(PIController, UnsaturatedLawIsProportionalPlusForwardEulerIntegral) {
  PIController c(UnitPiParams());
  double integral = 0;
  for (int k = 0; k < 50; ++k) {
    const double e = 0.1 * std::sin(0.3 * k);
    const double u = c.update(e, 0.0);
    EXPECT_NEAR(u, 2 * e + integral, 1e-15);
    integral += 0.001 * 5 * e;
  }
  EXPECT_EQ(c.faults(), kFaultNone);
}

// A first-order plant y' = −y + u asked for more than it can give (|u| ≤ 1 holds y ≤ 1), then
// for a reachable 0.5. Without back-calculation the integrator has wound up to ≈ 50 and keeps
// u at its limit for ~20 s after the reference drops; with it, the loop responds at once.
int SaturatedSamplesAfterDrop(double kt) {
  PIParams p = UnitPiParams();
  p.kt = kt;
  PIController c(p);
  double y = 0;
  const double ts = p.sample_period;
  for (int k = 0; k < 5000; ++k) y += ts * (-y + c.update(3.0, y));
  int saturated = 0;
  for (int k = 0; k < 5000; ++k) {
    const double u = c.update(0.5, y);
    saturated += u == p.u_max;
    y += ts * (-y + u);
  }
  return saturated;
}

TEST(PIController, BackCalculationPreventsWindup) {
  EXPECT_LT(SaturatedSamplesAfterDrop(2.5), 10);
  EXPECT_EQ(SaturatedSamplesAfterDrop(0.0), 5000);  // the windup this guards against is real
}

TEST(PIController, ResetIsBumpless) {
  PIController c(UnitPiParams());
  for (int k = 0; k < 10; ++k) c.update(0.4, 0.1);
  c.reset(-0.35, 0.5, 0.2);
  EXPECT_NEAR(c.update(0.5, 0.2), -0.35, 1e-15);
}

TEST(PIController, NonFiniteInputsHoldAndFreeze) {
  PIController c(UnitPiParams());
  const double u0 = c.update(0.2, 0.0);
  const double i0 = c.integral();
  unsigned f = 0;
  EXPECT_EQ(c.update(std::numeric_limits<double>::quiet_NaN(), 0.0, &f), u0);
  EXPECT_EQ(f, kFaultNonFiniteInput);
  EXPECT_EQ(c.update(0.0, std::numeric_limits<double>::infinity(), &f), u0);
  EXPECT_EQ(c.integral(), i0);
}

TEST(PIController, RejectsBadParameters) {
  PIParams p = UnitPiParams();
  p.sample_period = 0;
  EXPECT_FALSE(IsValid(p));
  p = UnitPiParams();
  p.u_min = 2;
  EXPECT_FALSE(IsValid(p));
  PIController c(p);
  unsigned f = 0;
  EXPECT_EQ(c.update(1, 0, &f), 0.0);
  EXPECT_EQ(f, kFaultBadParameters);
}

// The cascade's inner loop (cascade_inner_loop.hpp) on ẋ₁ = −x₁ + 2u (an inner state with gain 2;
// x₀ is an outer state): f_I = −x₁, g_I = 2.
struct FirstOrderInner {
  static constexpr int kStates = 2, kInputs = 1;
  static void Evaluate(const double* x, double* out) {
    out[0] = -x[1];
    out[1] = 2;
  }
};

TEST(CascadeInnerLoop, DecouplesAndClipsWithoutWindup) {
  BasicCascadeInnerParams<1> p;
  p.inputs = 1;
  p.states = 2;
  p.inner_state[0] = 1;
  p.kp[0] = 10;
  p.ki[0] = 100;
  p.sample_period = 1e-3;
  CascadeInnerLoop<FirstOrderInner> free_loop(p);
  p.u_limit[0] = 1;
  CascadeInnerLoop<FirstOrderInner> limited(p);
  ASSERT_TRUE(free_loop.valid() && limited.valid());
  const double x[2] = {0, 0.5};
  double u[1];
  // Unlimited: ν = kp e + Ts·0 (first sample), u = (ν − f_I)/g_I = (10·0.5 + 0.5)/2.
  const double r[1] = {1.0};
  EXPECT_EQ(free_loop.update(r, x, u), kFaultNone);
  EXPECT_DOUBLE_EQ(u[0], (10 * 0.5 + 0.5) / 2);
  // A large reference saturates the limited loop: |u| = 1 and kFaultSaturated at every sample,
  // and the PI does not integrate meanwhile (conditional integration): its integrator stays 0,
  // where integrating e = 99.5 for 1 s would have reached ki·e·t = 9950.
  const double big[1] = {100.0};
  for (int k = 0; k < 1000; ++k) {
    EXPECT_EQ(limited.update(big, x, u), kFaultSaturated);
    EXPECT_EQ(u[0], 1.0);
  }
  EXPECT_EQ(limited.pi(0).integral(), 0.0);
  // Back to a reachable reference: the command is the unsaturated law at once (a wound-up
  // integrator would hold u at the limit): e = 0.05, ν = kp·e + Ts·0 = 0.5, u = (0.5 + 0.5)/2.
  const double near[1] = {0.55};
  EXPECT_EQ(limited.update(near, x, u), kFaultNone);
  EXPECT_DOUBLE_EQ(u[0], 0.5);
}

}  // namespace
}  // namespace stabilis::runtime
