// StateFeedback<N, M>: the law, limits, the non-finite guard and bumpless reset.
#include "stabilis/runtime/state_feedback.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace stabilis::runtime {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

StateFeedbackParams<3, 2> Params() {
  StateFeedbackParams<3, 2> p{};
  const double K[2][3] = {{1.5, -2, 0.25}, {0, 3, -1}};
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 3; ++j) p.K[i][j] = K[i][j];
  p.x_star[0] = 1; p.x_star[1] = -2; p.x_star[2] = 0.5;
  p.u_star[0] = 0.3; p.u_star[1] = -0.7;
  for (int i = 0; i < 2; ++i) {
    p.u_min[i] = -kInf;
    p.u_max[i] = kInf;
    p.rate_limit[i] = kInf;
  }
  p.sample_period = 0;
  return p;
}

TEST(StateFeedback, ComputesTheLawAboutTheOperatingPoint) {
  const auto p = Params();
  StateFeedback<3, 2> c(p);
  ASSERT_TRUE(c.valid());
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> d(-10, 10);
  for (int trial = 0; trial < 100; ++trial) {
    double x[3], u[2];
    for (double& xi : x) xi = d(rng);
    EXPECT_EQ(c.update(x, u), kFaultNone);
    for (int i = 0; i < 2; ++i) {
      double expected = p.u_star[i];
      for (int j = 0; j < 3; ++j) expected -= p.K[i][j] * (x[j] - p.x_star[j]);
      EXPECT_NEAR(u[i], expected, 1e-15 * (1 + std::fabs(expected)));
    }
  }
  double x_star[3] = {p.x_star[0], p.x_star[1], p.x_star[2]}, u[2];
  c.update(x_star, u);
  EXPECT_EQ(u[0], p.u_star[0]);  // exactly u* at x*
  EXPECT_EQ(u[1], p.u_star[1]);
}

TEST(StateFeedback, SaturatesEachInputAndSaysSo) {
  auto p = Params();
  p.u_min[0] = -1; p.u_max[0] = 1;
  p.u_min[1] = 0;  p.u_max[1] = 0.5;
  StateFeedback<3, 2> c(p);
  double x[3] = {100, 0, 0}, u[2];
  const unsigned f = c.update(x, u);
  EXPECT_TRUE(f & kFaultSaturated);
  EXPECT_EQ(u[0], -1);   // 0.3 − 1.5·99 clipped
  EXPECT_EQ(u[1], 0);    // −0.7 − (3·2 + 0.5) = −7.2 clipped to [0, 0.5]
  EXPECT_TRUE(c.faults() & kFaultSaturated);
  c.clear_faults();
  EXPECT_EQ(c.faults(), kFaultNone);
}

// A loop held at its limits is never silent: which inputs were clipped, and how often.
TEST(StateFeedback, SaturationSaysWhichInputsAndHowOften) {
  auto p = Params();
  p.u_min[1] = -1; p.u_max[1] = 1;  // input 0 unlimited
  StateFeedback<3, 2> c(p);
  double u[2];
  const double far[3] = {1, 10, 0.5};  // u1 = −0.7 − 3·12 clipped to −1; u0 unclipped
  const double home[3] = {1, -2, 0.5};
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(c.update(far, u), kFaultSaturated);
    EXPECT_EQ(u[1], -1);
  }
  EXPECT_EQ(c.update(home, u), kFaultNone);  // x*: u* inside the limits
  EXPECT_EQ(c.saturated_inputs(), InputBit(1));
  EXPECT_EQ(c.saturated_samples(), 3u);
  EXPECT_TRUE(c.faults() & kFaultSaturated);
  c.clear_faults();
  EXPECT_EQ(c.saturated_inputs(), 0u);
  EXPECT_EQ(c.saturated_samples(), 0u);

  // The run-time-size form reports the same mask per step.
  const StateFeedbackView view{&p.K[0][0], p.x_star, p.u_star, p.u_min, p.u_max, p.rate_limit, 0.0, 3, 2};
  double last[2] = {p.u_star[0], p.u_star[1]};
  unsigned clipped = 99;
  EXPECT_EQ(StateFeedbackStep(view, far, last, u, &clipped), kFaultSaturated);
  EXPECT_EQ(clipped, InputBit(1));
  EXPECT_EQ(StateFeedbackStep(view, home, last, u, &clipped), kFaultNone);
  EXPECT_EQ(clipped, 0u);
}

TEST(StateFeedback, RateLimitsPerSample) {
  auto p = Params();
  p.sample_period = 0.01;
  p.rate_limit[0] = 10;  // ≤ 0.1 per sample
  StateFeedback<3, 2> c(p);
  double x[3] = {0, -2, 0.5}, u[2];  // e = (−1, 0, 0): target u0 = 0.3 + 1.5 = 1.8
  double previous = 0.3;
  int steps = 0;
  while (steps < 100) {
    const unsigned f = c.update(x, u);
    EXPECT_LE(std::fabs(u[0] - previous), 0.1 + 1e-15);
    previous = u[0];
    ++steps;
    if (!(f & kFaultRateLimited)) break;
  }
  EXPECT_GE(steps, 15);  // 1.5 / 0.1 steps to reach the target (16 when rounding leaves a sliver)
  EXPECT_LE(steps, 16);
  EXPECT_NEAR(u[0], 1.8, 1e-12);
}

// A sampled design's certificate holds at its period only (issue 22): a call that states another
// elapsed time is refused with kFaultWrongPeriod and the last command held.
TEST(StateFeedback, ACallAtAnotherPeriodIsRefused) {
  auto p = Params();
  p.sample_period = 0.01;
  StateFeedback<3, 2> c(p);
  double x[3] = {0, -2, 0.5}, u[2];
  EXPECT_EQ(c.update(x, u, 0.01), kFaultNone);
  EXPECT_NEAR(u[0], 1.8, 1e-12);
  const double held = u[0];
  double moved[3] = {2, -2, 0.5}, v[2];
  for (double elapsed : {0.02, 0.005, 0.0, -0.01, 0.0101, kNaN, kInf}) {
    EXPECT_EQ(c.update(moved, v, elapsed), kFaultWrongPeriod) << elapsed;
    EXPECT_EQ(v[0], held) << elapsed;
  }
  EXPECT_TRUE(c.faults() & kFaultWrongPeriod);
  EXPECT_EQ(c.update(moved, v, 0.01 * (1 + 5e-4)), kFaultNone);  // within the default tolerance
  EXPECT_NEAR(v[0], 0.3 - 1.5, 1e-12);
  EXPECT_EQ(c.update(moved, v, 0.0105, 0.1), kFaultNone);      // a wider tolerance the caller chose
  // A continuous design (sample_period = 0) has no period to check.
  StateFeedback<3, 2> continuous(Params());
  EXPECT_EQ(continuous.update(x, u, 0.37), kFaultNone);
}

TEST(StateFeedback, NonFiniteMeasurementHoldsTheLastCommand) {
  StateFeedback<3, 2> c(Params());
  double x[3] = {2, -1, 0}, u[2], held[2];
  c.update(x, held);
  for (double bad : {kNaN, kInf, -kInf}) {
    for (int j = 0; j < 3; ++j) {
      double y[3] = {2, -1, 0};
      y[j] = bad;
      const unsigned f = c.update(y, u);
      EXPECT_EQ(f, kFaultNonFiniteInput);
      EXPECT_EQ(u[0], held[0]);
      EXPECT_EQ(u[1], held[1]);
    }
  }
  EXPECT_TRUE(c.faults() & kFaultNonFiniteInput);
}

TEST(StateFeedback, OverflowingCommandIsHeldNotPropagated) {
  StateFeedback<3, 2> c(Params());
  double u[2];
  double huge[3] = {1e308, -1e308, 1e308};  // K·e overflows to ±inf (or inf − inf = NaN)
  const unsigned f = c.update(huge, u);
  EXPECT_EQ(f, kFaultNonFiniteCommand);
  EXPECT_TRUE(std::isfinite(u[0]) && std::isfinite(u[1]));
  EXPECT_EQ(u[0], 0.3);  // never updated: u* clipped
  EXPECT_EQ(u[1], -0.7);
}

TEST(StateFeedback, DenormalMeasurementsAreOrdinaryNumbers) {
  StateFeedback<3, 2> c(Params());
  const double tiny = std::numeric_limits<double>::denorm_min();
  double x[3] = {1 + tiny, -2 - tiny, 0.5}, u[2];
  EXPECT_EQ(c.update(x, u), kFaultNone);
  EXPECT_NEAR(u[0], 0.3, 1e-15);
}

TEST(StateFeedback, InvalidParametersNeverCommandAnything) {
  auto p = Params();
  p.K[1][2] = kNaN;
  StateFeedback<3, 2> c(p);
  EXPECT_FALSE(c.valid());
  double x[3] = {0, 0, 0}, u[2] = {5, 5};
  EXPECT_EQ(c.update(x, u), kFaultBadParameters);
  EXPECT_EQ(u[0], 0);
  EXPECT_EQ(u[1], 0);

  auto q = Params();
  q.rate_limit[0] = 1;  // a rate limit with Ts = 0 is meaningless
  EXPECT_FALSE(IsValid(q));
  auto r = Params();
  r.u_min[1] = 2;
  r.u_max[1] = 1;
  EXPECT_FALSE(IsValid(r));
}

TEST(StateFeedback, ResetIsBumplessUnderRateLimits) {
  auto p = Params();
  p.sample_period = 0.01;
  p.rate_limit[0] = p.rate_limit[1] = 1;  // 0.01 per sample
  StateFeedback<3, 2> c(p);
  const double from[2] = {0.25, -0.65};
  c.reset(from);
  double x[3] = {p.x_star[0], p.x_star[1], p.x_star[2]}, u[2];
  c.update(x, u);
  EXPECT_NEAR(u[0], 0.26, 1e-15);  // moves from the handed-over command, not from u*
  EXPECT_NEAR(u[1], -0.66, 1e-15);
}

}  // namespace
}  // namespace stabilis::runtime
