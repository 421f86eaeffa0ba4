// The runtime landing planner (runtime/landing_plan.hpp) against the continuous one
// (homotopy/landing_profile.hpp) on random chains: the same duration and the same profile up
// to rounding, so the sampled controller lands the way the simulated one does.
#include "stabilis/runtime/landing_plan.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "stabilis/homotopy/landing_profile.hpp"

namespace stabilis::homotopy {
namespace {

template <int R>
void ExpectSamePlans(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> gap(1e-3, 0.05), speed(0.05, 5), any(-3, 3);
  int ok = 0;
  for (int trial = 0; trial < 300; ++trial) {
    double Lambda[R];
    Eigen::VectorXd L(R);
    Lambda[0] = 1 - gap(rng);
    for (int l = 1; l < R; ++l) Lambda[l] = l == 1 ? speed(rng) : any(rng);
    const double w0 = R == 1 ? speed(rng) : any(rng);
    const double T_max = trial % 3 == 0 ? std::numeric_limits<double>::infinity()
                                        : std::uniform_real_distribution<double>(0.002, 0.2)(rng);
    for (int l = 0; l < R; ++l) L(l) = Lambda[l];
    const LandingProfile reference = LandingProfile::Plan(L, w0, T_max);
    const runtime::LandingPlan<R> plan = runtime::PlanLanding<R>(Lambda, w0, T_max);
    ASSERT_EQ(plan.ok, reference.ok()) << "r = " << R << ", trial " << trial;
    if (!plan.ok) continue;
    ++ok;
    EXPECT_EQ(plan.T, reference.duration()) << "r = " << R << ", trial " << trial;
    EXPECT_NEAR(plan.max_w, reference.max_input(), 1e-9 * reference.max_input());
    for (int i = 0; i <= 10; ++i) {
      const double s = plan.T * i / 10;
      for (int k = 0; k <= R; ++k) {
        // Rounding scale of p^(k): Σ_j |a_j| j!/(j−k)! / T^k (the terms Horner's rule adds).
        double scale = 0;
        for (int j = k; j < 2 * R + 2; ++j) {
          scale += std::fabs(plan.a[j]) * runtime::internal::FallingFactorial(j, k);
        }
        scale /= std::pow(plan.T, k);
        const double expected = reference.Value(s, k);
        EXPECT_NEAR(plan.Value(s, k), expected, 1e-9 * (1 + std::fabs(expected)) + 1e-12 * scale)
            << "r = " << R << ", s = " << s << ", k = " << k;
      }
    }
    EXPECT_EQ(plan.Value(plan.T, 0), plan.Value(2 * plan.T, 0));  // at rest beyond T
  }
  EXPECT_GT(ok, 100) << "r = " << R;  // most random chains have a monotone landing
}

TEST(HomotopyRuntimeLanding, PlansTheContinuousPlannersProfile) {
  std::mt19937_64 rng(42);
  ExpectSamePlans<1>(rng);
  ExpectSamePlans<2>(rng);
  ExpectSamePlans<3>(rng);
}

TEST(HomotopyRuntimeLanding, RefusesWhenLambdaMovesAwayFromOne) {
  const double Lambda[2] = {0.99, -0.5};
  EXPECT_FALSE(runtime::PlanLanding<2>(Lambda, 0.0, 1.0).ok);
  const double nan_chain[1] = {std::nan("")};
  EXPECT_FALSE(runtime::PlanLanding<1>(nan_chain, 1.0, 1.0).ok);
}

}  // namespace
}  // namespace stabilis::homotopy
