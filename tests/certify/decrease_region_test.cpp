// The direct decrease proof of a region (certify/decrease_region.hpp, issue 21) where it is known
// in closed form, against the Rubio route on the same R, and its refusals.
#include "stabilis/certify/decrease_region.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "stabilis/certify/certificate.hpp"
#include "certify/certificate_fixtures.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::certify {
namespace {

// ẋ = x² + u under u = −k x (x* = u* = 0), A_C = −k.
using testing::QuadraticModel;

// J(e) = 2e − k and R = r, so N(e) = −r(2(2e − k) + θ + φ′) ≥ 0 exactly for e ≤ (2k − θ − φ′)/4,
// with θ = φ′ here (no disturbance): the proven level is r((2k − 2φ′)/4)², approached from below.
TEST(DecreaseRegion, ReachesTheLevelOfTheJacobianConditionInClosedForm) {
  const double k = 3, psi = 1;
  CertificateOptions options;
  options.psi = psi;
  const Certificate c = CertifyClosedLoop(QuadraticModel(k), options);
  ASSERT_TRUE(c.certified) << c.message;
  const std::optional<DecreaseRecord> d = FindDecreaseRegion(QuadraticModel(k), c);
  ASSERT_TRUE(d.has_value());
  const double r = c.R(0, 0), rate = d->rate;
  EXPECT_NEAR(rate, 0.1 * c.phi, 1e-8 * c.phi);
  EXPECT_EQ(d->young_weight, rate);
  const double e_max = (2 * k - 2 * rate) / 4, exact = r * e_max * e_max;
  EXPECT_LE(d->region_c, exact * (1 + 1e-9)) << "never beyond the exact level";
  EXPECT_GE(d->region_c, exact * 0.9) << d->limited_by;
  // Here the Rubio route reaches further (c < ψφr, e < √5): V̇/V = 2(e − k) averages the Jacobian
  // 2e − k over [0, e], and the pointwise condition loses that factor 2 in e. The direct route wins
  // where the remainder's bound, not its average, is the loss (the cart-pole, tests/cli).
  EXPECT_LT(d->region_c, c.region_c);
  EXPECT_NE(d->limited_by.find("Jacobian condition fails"), std::string::npos) << d->limited_by;
  // No disturbance and an exact equilibrium: only the enclosures' outward rounding is left.
  EXPECT_LT(d->disturbance_bound, 1e-100);
  EXPECT_LT(d->ultimate_c, 1e-100);
  EXPECT_NEAR(d->region_radius, std::sqrt(d->region_c / c.lambda_max_R), 1e-8 * d->region_radius);
}

// An input disturbance d_u enters w through ∂f/∂u = 1: w̄ = δ, η = r δ²/ψ, and the level must
// exceed η/φ′; the ultimate level is η/φ′.
TEST(DecreaseRegion, TheDisturbanceSetsTheUltimateLevel) {
  const double k = 3, psi = 1, delta = 0.05;
  CertificateOptions options;
  options.psi = psi;
  const Certificate c = CertifyClosedLoop(QuadraticModel(k, delta), options);
  const std::optional<DecreaseRecord> d = FindDecreaseRegion(QuadraticModel(k, delta), c);
  ASSERT_TRUE(d.has_value());
  ASSERT_GT(d->region_c, 0) << d->limited_by;
  EXPECT_GE(d->disturbance_bound, delta);
  EXPECT_LE(d->disturbance_bound, delta * 1.02);
  EXPECT_GE(d->eta, c.lambda_max_R * delta * delta / d->young_weight);
  EXPECT_NEAR(d->ultimate_c, d->eta / d->rate, 1e-8 * d->ultimate_c);
  EXPECT_LT(d->ultimate_c, d->region_c);
  EXPECT_NEAR(d->eps, d->eta / (c.lambda_min_R * d->rate), 1e-8 * d->eps);
}

// A disturbance too large for any level: η ≥ φ′c wherever the Jacobian condition holds.
TEST(DecreaseRegion, ALargeDisturbanceLeavesNoLevelAndSaysWhy) {
  const double k = 3, psi = 1, delta = 3;
  CertificateOptions options;
  options.psi = psi;
  const Certificate c = CertifyClosedLoop(QuadraticModel(k, delta), options);
  ASSERT_GT(c.R.size(), 0);
  const std::optional<DecreaseRecord> d = FindDecreaseRegion(QuadraticModel(k, delta), c);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->region_c, 0.0);
  EXPECT_FALSE(d->limited_by.empty());
}

TEST(DecreaseRegion, RefusesWhatItCannotProveAndBadOptions) {
  Certificate none;
  EXPECT_FALSE(FindDecreaseRegion(QuadraticModel(3), none).has_value()) << "no R";
  CertificateOptions options;
  options.psi = 1;
  const Certificate c = CertifyClosedLoop(QuadraticModel(3), options);
  DecreaseRegionOptions bad;
  bad.rate_fraction = 1.5;
  EXPECT_THROW(FindDecreaseRegion(QuadraticModel(3), c, bad), PreconditionError);
}

}  // namespace
}  // namespace stabilis::certify
