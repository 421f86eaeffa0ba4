// The landing polynomial of λ (our rule at λ = 1, landing_profile.hpp): end conditions,
// monotonicity, and the refusals.
#include "stabilis/homotopy/landing_profile.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace stabilis::homotopy {
namespace {

void ExpectLands(const Eigen::VectorXd& Lambda, double w0) {
  const LandingProfile p = LandingProfile::Plan(Lambda, w0);
  ASSERT_TRUE(p.ok()) << p.message();
  const int r = static_cast<int>(Lambda.size());
  const double T = p.duration();
  EXPECT_GT(T, 0);
  for (int l = 0; l < r; ++l) EXPECT_NEAR(p.Value(0, l), Lambda(l), 1e-12) << "l = " << l;
  EXPECT_NEAR(p.Value(0, r), w0, 1e-12 * std::max(1.0, std::fabs(w0)));
  EXPECT_NEAR(p.Value(T, 0), 1.0, 1e-12);
  for (int l = 1; l <= r; ++l) {
    EXPECT_NEAR(p.Value(T, l), 0.0, 1e-9 * std::max(1.0, std::fabs(w0))) << "l = " << l;
  }
  // Monotone toward 1, never beyond it; max |p^(r)| as reported.
  const double gap = 1 - Lambda(0);
  double max_w = 0;
  for (int i = 0; i <= 1000; ++i) {
    const double s = T * i / 1000.0;
    EXPECT_GE(gap * p.Value(s, 1), -1e-12) << "s = " << s;
    EXPECT_LE(std::fabs(1 - p.Value(s, 0)), std::fabs(gap) + 1e-12);
    max_w = std::max(max_w, std::fabs(p.Value(s, r)));
  }
  EXPECT_NEAR(max_w, p.max_input(), 1e-2 * p.max_input());
}

TEST(LandingProfile, FirstOrderChainLandsWithoutAcceleratingAtTheStart) {
  Eigen::VectorXd L(1);
  L << 0.98;
  ExpectLands(L, 0.5);
  const LandingProfile p = LandingProfile::Plan(L, 0.5);
  // r = 1: every T ≥ 1.5 |1 − λ₀|/|w₀| keeps max |w| = |w₀|; the first candidate is 2^(3/4) T₀.
  EXPECT_NEAR(p.duration(), std::pow(2.0, 0.75) * 0.02 / 0.5, 1e-12);
  EXPECT_NEAR(p.max_input(), 0.5, 1e-9);
}

TEST(LandingProfile, SecondAndThirdOrderChainsLandAtRest) {
  Eigen::VectorXd L2(2);
  L2 << 0.97, 0.8;
  ExpectLands(L2, -3.0);
  ExpectLands(L2, 5.0);
  Eigen::VectorXd L3(3);
  L3 << 0.99, 0.2, -0.5;
  ExpectLands(L3, 1.0);
}

TEST(LandingProfile, LandsFromAboveOne) {
  Eigen::VectorXd L(2);
  L << 1.015, -0.3;
  ExpectLands(L, 0.0);
}

TEST(LandingProfile, RefusesWhenLambdaMovesAwayFromOne) {
  Eigen::VectorXd L(1);
  L << 0.99;
  EXPECT_FALSE(LandingProfile::Plan(L, -0.1).ok());
  EXPECT_FALSE(LandingProfile::Plan(L, 0.0).ok());
  Eigen::VectorXd L2(2);
  L2 << 0.99, -0.1;
  const LandingProfile p = LandingProfile::Plan(L2, 10.0);
  EXPECT_FALSE(p.ok());
  EXPECT_NE(p.message().find("not moving toward 1"), std::string::npos);
  EXPECT_TRUE(std::isnan(p.Value(0, 0)));
}

}  // namespace
}  // namespace stabilis::homotopy
