// The sampled homotopy controller (runtime/homotopy_controller.hpp) on hand-written models:
// the exact discretisation of the companion and λ chains, the path through the fold, the
// landing for r_max = 2, the restart when plain FL leaves its bounds, and the failure paths.
// (The exported models of the seed's problems are tested in tests/homotopy_runtime.)
#include "stabilis/runtime/homotopy_controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "runtime/fold_model.hpp"
#include "stabilis/runtime/state_feedback.hpp"  // kUnlimited

namespace stabilis::runtime {
namespace {

using test_models::FoldModel;


// A double integrator x1' = x2, x2' = u, y = x1 (r = 2), by hand from homotopy_system.hpp:
// A = [1, y − η], B = 2 λ̇ (x2 − η̇), H⁽⁰⁾ = (1 − λ)η + λ x1, H⁽¹⁾ = (1 − λ)η̇ + λ x2 + λ̇ (x1 − η).
struct DoubleIntegratorModel {
  static constexpr int kStates = 2, kInputs = 1, kCompanion = 2, kRMax = 2;
  static constexpr int kRelativeDegree[1] = {2};
  static void Evaluate(const double* in, double* out) noexcept {
    const double x1 = in[0], x2 = in[1], eta = in[2], eta_d = in[3], l = in[4], l_d = in[5];
    out[0] = 1;
    out[1] = x1 - eta;
    out[2] = 2 * l_d * (x2 - eta_d);
    out[3] = (1 - l) * eta + l * x1;
    out[4] = (1 - l) * eta_d + l * x2 + l_d * (x1 - eta);
  }
};

// A model whose A loses rank at x = 0 (A = [x, x]) and whose functions are infinite at x = 2.
struct DegenerateModel {
  static constexpr int kStates = 1, kInputs = 1, kCompanion = 1, kRMax = 1;
  static constexpr int kRelativeDegree[1] = {1};
  static void Evaluate(const double* in, double* out) noexcept {
    const double x = in[0];
    out[0] = x;
    out[1] = x;
    out[2] = x == 2 ? HUGE_VAL : 0.0;  // B
    out[3] = 0;
  }
};

TEST(HomotopyController, RankDeficientAHoldsTheCommandWithKFaultSingular) {
  HomotopyController<DegenerateModel> c({1.0, {1.0}, {kUnlimited}, 1e-3, 1.0});
  double x[1] = {1}, u[1];
  ASSERT_EQ(c.update(x, u), kFaultNone);
  const double held = u[0];
  x[0] = 0;  // A = [0, 0]: condition (12) fails, τ undefined
  EXPECT_EQ(c.update(x, u), kFaultSingular);
  EXPECT_EQ(std::memcmp(&u[0], &held, sizeof held), 0);
  x[0] = 2;  // B not finite
  EXPECT_EQ(c.update(x, u), kFaultNonFiniteCommand);
  EXPECT_EQ(std::memcmp(&u[0], &held, sizeof held), 0);
  EXPECT_EQ(c.faults(), kFaultSingular | kFaultNonFiniteCommand);
}

// The law (13) is not clipped, but a command above u_max is never silent (issue #17: a loop ran
// at |u| = 89 > u_max = 50 with no bit set). Here B = 0 and v = 0: [u; w] = α τ, |u| = α/√2.
TEST(HomotopyController, ACommandAboveItsLimitRaisesKFaultOverLimit) {
  HomotopyController<DegenerateModel> c({1.0, {1.0}, {0.5}, 1e-3, 1.0});
  double x[1] = {1}, u[1];
  EXPECT_EQ(c.update(x, u), kFaultOverLimit);
  EXPECT_NEAR(std::fabs(u[0]), std::sqrt(0.5), 1e-12);  // sent as computed
  EXPECT_EQ(c.update(x, u) & kFaultOverLimit, kFaultOverLimit);
  EXPECT_EQ(c.over_limit_inputs(), InputBit(0));
  EXPECT_EQ(c.over_limit_samples(), 2u);
  EXPECT_TRUE(c.faults() & kFaultOverLimit);
  c.clear_faults();
  EXPECT_EQ(c.over_limit_inputs(), 0u);
  EXPECT_EQ(c.over_limit_samples(), 0u);

  HomotopyController<DegenerateModel> roomy({1.0, {1.0}, {kUnlimited}, 1e-3, 1.0});
  EXPECT_EQ(roomy.update(x, u), kFaultNone);
  EXPECT_EQ(roomy.over_limit_samples(), 0u);
}

HomotopyControllerParams<FoldModel> FoldParams(double Ts) { return {1.0, {1.0}, {10.0}, Ts, 2.0}; }

TEST(HomotopyController, ChainsAreAdvancedExactlyWithTheHeldCommand) {
  HomotopyControllerParams<DoubleIntegratorModel> p{4.0, {4.0, 4.0}, {kUnlimited}, 0.01, 1.0};
  HomotopyController<DoubleIntegratorModel> c(p);
  const double x[2] = {1, 0};
  double u[1];
  ASSERT_EQ(c.update(x, u), kFaultNone);
  const double Ts = 0.01, w = c.command()[1];
  // z'' = u, Λ'' = w from rest: z = (u Ts²/2, u Ts), Λ = (w Ts²/2, w Ts).
  EXPECT_DOUBLE_EQ(c.z()[0], u[0] * Ts * Ts / 2);
  EXPECT_DOUBLE_EQ(c.z()[1], u[0] * Ts);
  EXPECT_DOUBLE_EQ(c.Lambda()[0], w * Ts * Ts / 2);
  EXPECT_DOUBLE_EQ(c.Lambda()[1], w * Ts);
  EXPECT_GT(w, 0);  // λ leaves 0 upward (τ oriented)
}

TEST(HomotopyController, FoldPassesTheSingularityAndLands) {
  HomotopyController<FoldModel> c(FoldParams(1e-3));
  double x[1] = {1}, u[1];
  bool passed_fold = false;
  for (long k = 0; k < 20000; ++k) {
    ASSERT_EQ(c.update(x, u), kFaultNone) << "k = " << k;
    ASSERT_GE(c.lambda(), 0);
    x[0] += u[0] * 1e-3;
    passed_fold = passed_fold || x[0] < -1 / std::sqrt(3.0);
  }
  EXPECT_TRUE(passed_fold);
  EXPECT_EQ(c.mode(), HomotopyMode::kPlain);
  EXPECT_EQ(c.lambda(), 1.0);
  EXPECT_EQ(c.arrivals(), 1);
  EXPECT_NEAR(x[0], -1.324717957244746, 1e-9);
  // The landing lasted 2^(3/4) T₀ (≤ 1/α), as the continuous planner's choice for r = 1.
  EXPECT_GT(c.landing_duration(), 0);
  EXPECT_LE(c.landing_duration(), 1.0);
}

// The outer integral term (a PI outer loop): the fold with a constant input disturbance d
// (ẋ = u + d) gives ẏ = v + h'(x) d, so the P loop keeps y = h'(x) d / c₀ and the PI loop
// (s² + c₀ s + k_I) removes it, with k_I ξ = h'(x) d at rest.
TEST(HomotopyController, OuterIntegralRemovesTheOffsetOfAConstantDisturbance) {
  const double d = 0.05;
  struct End {
    double x, y, integral;
  };
  auto run = [d](double ki) {
    auto p = FoldParams(1e-3);
    p.outer_integral_gain = ki;
    HomotopyController<FoldModel> c(p);
    double x[1] = {1}, u[1];
    for (long k = 0; k < 40000; ++k) {
      EXPECT_EQ(c.update(x, u), kFaultNone) << "k = " << k;
      x[0] += (u[0] + d) * 1e-3;
    }
    EXPECT_EQ(c.mode(), HomotopyMode::kPlain);
    return End{x[0], x[0] * (x[0] * x[0] - 1) + 1, c.integral()[0]};
  };
  const double c0 = FoldParams(1e-3).outer_gain[0];
  const End p = run(0), pi = run(1.0);
  const double slope_p = 3 * p.x * p.x - 1, slope_pi = 3 * pi.x * pi.x - 1;
  EXPECT_NEAR(p.y, slope_p * d / c0, 0.01 * slope_p * d / c0);  // P: the offset (Euler, Ts)
  EXPECT_EQ(p.integral, 0.0);
  EXPECT_LT(std::fabs(pi.y), 1e-6);                                 // PI: none
  EXPECT_NEAR(pi.integral * 1.0, slope_pi * d, 1e-3 * slope_pi * d);  // k_I ξ = h'(x) d
  auto bad = FoldParams(1e-3);
  bad.outer_integral_gain = -1;
  EXPECT_FALSE(IsValid(bad));
}

TEST(HomotopyController, DoubleIntegratorLandsWithRmaxTwo) {
  HomotopyControllerParams<DoubleIntegratorModel> p{4.0, {4.0, 4.0}, {kUnlimited}, 1e-3, 1.0};
  HomotopyController<DoubleIntegratorModel> c(p);
  double x[2] = {1, 0}, u[1];
  const double Ts = 1e-3;
  for (long k = 0; k < 20000; ++k) {
    ASSERT_EQ(c.update(x, u), kFaultNone) << "k = " << k;
    const double x1 = x[0], x2 = x[1];  // exact ZOH of the double integrator
    x[0] = x1 + x2 * Ts + u[0] * Ts * Ts / 2;
    x[1] = x2 + u[0] * Ts;
  }
  EXPECT_EQ(c.mode(), HomotopyMode::kPlain);
  EXPECT_EQ(c.Lambda()[0], 1.0);
  EXPECT_EQ(c.Lambda()[1], 0.0);
  EXPECT_LT(std::fabs(x[0]), 1e-6);  // y = x1 → 0 under the outer loop s² + 4s + 4
}

TEST(HomotopyController, NonFiniteMeasurementHoldsTheCommand) {
  HomotopyController<FoldModel> c(FoldParams(1e-3));
  double x[1] = {1}, u[1];
  ASSERT_EQ(c.update(x, u), kFaultNone);
  const double held = u[0];
  const double lambda_before = c.lambda();
  for (double bad : {std::nan(""), HUGE_VAL, -HUGE_VAL}) {
    x[0] = bad;
    EXPECT_EQ(c.update(x, u), kFaultNonFiniteInput);
    EXPECT_EQ(std::memcmp(&u[0], &held, sizeof held), 0);
  }
  EXPECT_GT(c.lambda(), lambda_before);  // the internal states advance with the held command
  EXPECT_EQ(c.faults(), kFaultNonFiniteInput);
  c.clear_faults();
  EXPECT_EQ(c.faults(), kFaultNone);
}

TEST(HomotopyController, RejectsBadParameters) {
  auto p = FoldParams(1e-3);
  EXPECT_TRUE(IsValid(p));
  auto bad = p;
  bad.alpha = 0;
  EXPECT_FALSE(IsValid(bad));
  bad = p;
  bad.sample_period = std::nan("");
  EXPECT_FALSE(IsValid(bad));
  bad = p;
  bad.leave_conditioning = bad.enter_conditioning;
  EXPECT_FALSE(IsValid(bad));
  bad = p;
  bad.u_max[0] = 0;
  EXPECT_FALSE(IsValid(bad));
  HomotopyController<FoldModel> c(bad);
  double x[1] = {1}, u[1] = {7};
  EXPECT_EQ(c.update(x, u), kFaultBadParameters);
  EXPECT_EQ(u[0], 0.0);
}

TEST(HomotopyController, PlainLawBeyondUMaxRestartsTheContinuation) {
  auto p = FoldParams(1e-3);
  HomotopyController<FoldModel> c(p);
  double x[1] = {1}, u[1];
  for (long k = 0; k < 5000; ++k) {
    c.update(x, u);
    x[0] += u[0] * 1e-3;
  }
  ASSERT_EQ(c.mode(), HomotopyMode::kPlain);
  // A measurement near the fold where the plain law needs |u| = y/h'(x) = 0.615/0.0443 ≈ 13.9
  // > u_max = 10 while c(A(x)) = 0.022 is still acceptable: the controller restarts at λ = 0
  // (rule 4) instead of commanding it.
  x[0] = 0.59;
  ASSERT_EQ(c.update(x, u), kFaultNone);
  EXPECT_EQ(c.mode(), HomotopyMode::kHomotopy);
  EXPECT_EQ(c.restarts(), 1);
  EXPECT_LE(std::fabs(u[0]), 1.0 + 1e-12);  // the homotopy law's |u| is about α = 1 here
}

// Runs the fold's closed loop (ẋ = u, Ts = 1 ms) until the controller is in `mode`, at most
// `limit` samples; returns the samples taken (limit + 1 when it never got there).
long RunFoldUntil(HomotopyController<FoldModel>& c, double (&x)[1], HomotopyMode mode, long limit) {
  double u[1];
  for (long k = 0; k < limit; ++k) {
    if (c.mode() == mode) return k;
    c.update(x, u);
    x[0] += u[0] * 1e-3;
  }
  return c.mode() == mode ? limit : limit + 1;
}

// One sample that abandons a landing: near the fold the plain law needs |u| ≈ 13.9 > u_max = 10.
void AbandonLanding(HomotopyController<FoldModel>& c) {
  const double bad[1] = {0.59};
  double u[1];
  ASSERT_EQ(c.mode(), HomotopyMode::kLanding);
  c.update(bad, u);
  ASSERT_EQ(c.mode(), HomotopyMode::kHomotopy);
}

TEST(HomotopyController, AbandonedLandingIsRetriedAfterTheDelayDoubledEachTime) {
  auto p = FoldParams(1e-3);
  p.landing_retry_delay = 5e-3;  // 5 samples, then 10
  HomotopyController<FoldModel> c(p);
  double x[1] = {1};
  ASSERT_LT(RunFoldUntil(c, x, HomotopyMode::kLanding, 20000), 20000);
  const double lambda = c.lambda();
  EXPECT_GT(lambda, 0.97);
  AbandonLanding(c);
  EXPECT_EQ(c.switches(), 2);  // the landing's start and its abandonment
  // λ is still in the band and moving toward 1, x where the plain law is fine: the landing is
  // tried again at the first sample 5 ms after the abandonment, not before.
  EXPECT_EQ(RunFoldUntil(c, x, HomotopyMode::kLanding, 100), 5);
  AbandonLanding(c);
  EXPECT_EQ(RunFoldUntil(c, x, HomotopyMode::kLanding, 100), 10);  // the second one: 2 × 5 ms
  // An arrival renews it: after the landing completes, a restart and a new approach wait
  // only the single delay again (tested through the counters: one arrival, no more waits).
  ASSERT_LT(RunFoldUntil(c, x, HomotopyMode::kPlain, 5000), 5000);
  EXPECT_EQ(c.arrivals(), 1);
  EXPECT_EQ(c.switches(), 6);
  EXPECT_EQ(c.faults() & kFaultTooManySwitches, 0u);
}

TEST(HomotopyController, NoLandingAfterMaxSwitches) {
  auto p = FoldParams(1e-3);
  p.max_switches = 3;  // landing, arrival, restart: then no landing any more
  HomotopyController<FoldModel> c(p);
  double x[1] = {1}, u[1];
  ASSERT_LT(RunFoldUntil(c, x, HomotopyMode::kPlain, 20000), 20000);
  x[0] = 0.59;  // the plain law beyond u_max: rule 4's restart
  c.update(x, u);
  ASSERT_EQ(c.mode(), HomotopyMode::kHomotopy);
  ASSERT_EQ(c.switches(), 3);
  c.clear_faults();
  // The new continuation from x = 0.59 comes back to λ ≈ 1 (it did in 2.7 s from x = 1) but
  // may not land: it stays on the homotopy law and says why.
  EXPECT_EQ(RunFoldUntil(c, x, HomotopyMode::kLanding, 20000), 20001);
  EXPECT_EQ(c.arrivals(), 1);
  EXPECT_NE(c.faults() & kFaultTooManySwitches, 0u);
  EXPECT_GT(c.lambda(), 0.9);
  // reset() renews the budget.
  c.reset();
  EXPECT_EQ(c.switches(), 0);
  x[0] = 1;
  EXPECT_LT(RunFoldUntil(c, x, HomotopyMode::kPlain, 20000), 20000);
}

TEST(HomotopyConditioning, MatchesSingularValuesOfSmallMatrices) {
  const double M1[1][1] = {{-0.5}};
  EXPECT_DOUBLE_EQ(internal::Conditioning(M1, 2.0), 0.25);
  const double M2[2][2] = {{3, 0}, {0, 0.5}};  // σ = 3, 0.5
  EXPECT_NEAR(internal::Conditioning(M2, 1.0), 0.5 / 3, 1e-15);
  const double R[2][2] = {{1, 2}, {3, 4}};  // σ² = 15 ± √221
  const double expected = std::sqrt((15 - std::sqrt(221.0)) / (15 + std::sqrt(221.0)));
  EXPECT_NEAR(internal::Conditioning(R, 1.0), expected, 1e-14);
  const double S[2][2] = {{1, 2}, {2, 4}};
  EXPECT_LT(internal::Conditioning(S, 1.0), 1e-7);
}

}  // namespace
}  // namespace stabilis::runtime
