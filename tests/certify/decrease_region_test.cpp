// The direct decrease proof of a region (certify/decrease_region.hpp, issue 21) where it is known
// in closed form, against the Rubio route on the same R, and its refusals.
#include "stabilis/certify/decrease_region.hpp"
#include "stabilis/certify/decrease_shell.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "stabilis/certify/certificate.hpp"
#include "stabilis/certify/moving_equilibrium.hpp"
#include "certify/certificate_fixtures.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::certify {
namespace {

// ẋ = x² + u under u = −k x (x* = u* = 0), A_C = −k.
using testing::QuadraticModel;

// J(e) = 2e − k and R = r, so N(e) = −r(2(2e − k) + θ + φ′) ≥ 0 exactly for e ≤ (2k − θ − φ′)/4,
// with θ = φ′ here (no disturbance): the Jacobian condition's level is r((k − φ′)/2)². Beyond it
// the shell proof (decrease_shell.hpp) bounds V̇ itself: h(e) = 2re·e² + (2φ′ − 2k)re² ≤ 0 exactly
// for e ≤ k − φ′ (and every e < 0), so the proven level is r(k − φ′)², four times the Jacobian
// condition's and the exact limit of V̇ ≤ −φ′V; both approached from below.
TEST(DecreaseRegion, ReachesTheExactLimitsOfTheJacobianConditionAndOfTheShellInClosedForm) {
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
  const double jacobian = r * std::pow((k - rate) / 2, 2), shell = r * std::pow(k - rate, 2);
  EXPECT_LE(d->inner_c, jacobian * (1 + 1e-9)) << "never beyond the exact level";
  EXPECT_GE(d->inner_c, jacobian * 0.9);
  EXPECT_LE(d->region_c, shell * (1 + 1e-9)) << "never beyond the exact level";
  EXPECT_GE(d->region_c, shell * 0.9) << d->limited_by;
  EXPECT_GT(d->shell_boxes, 0);
  // The Rubio route stops at c < ψφr (e < √5): the shell, which keeps the cross term whole, passes it.
  EXPECT_GT(d->region_c, c.region_c);
  EXPECT_NE(d->limited_by.find("V' > -phi' V + eta at a point of the shell"), std::string::npos) << d->limited_by;
  // No disturbance and an exact equilibrium: only the enclosures' outward rounding is left.
  EXPECT_LT(d->disturbance_bound, 1e-100);
  EXPECT_LT(d->ultimate_c, 1e-100);
  EXPECT_NEAR(d->region_radius, std::sqrt(d->region_c / c.lambda_max_R), 1e-8 * d->region_radius);

  // Without the shell the record stops at the Jacobian condition's level.
  DecreaseRegionOptions no_shell;
  no_shell.shell_max_boxes = 0;
  const std::optional<DecreaseRecord> j = FindDecreaseRegion(QuadraticModel(k), c, no_shell);
  ASSERT_TRUE(j.has_value());
  EXPECT_EQ(j->inner_c, 0.0);
  EXPECT_EQ(j->region_c, d->inner_c);
  EXPECT_NE(j->limited_by.find("Jacobian condition fails"), std::string::npos) << j->limited_by;
}

// The shell prover alone on ẋ = x² + u: h(e) ≤ 0 holds exactly up to e = k − κ/2 (and for every
// e < 0), so a shell ending below it is proven and one ending beyond it is refuted, never proven.
TEST(DecreaseShell, ProvesBelowTheExactLimitAndRefutesBeyondIt) {
  const double k = 3, r = 2, kappa = 0.5;
  const Eigen::MatrixXd R = Eigen::MatrixXd::Constant(1, 1, r);
  const ShellDecreaseProver prover(QuadraticModel(k), R);
  const double limit = r * std::pow(k - kappa / 2, 2);
  const ShellDecision below = prover.Decide(0.1 * limit, 0.98 * limit, kappa, 20000);
  EXPECT_TRUE(below.proven);
  EXPECT_FALSE(below.refuted);
  EXPECT_LE(below.worst_value, 0.0);
  const ShellDecision beyond = prover.Decide(0.1 * limit, 1.02 * limit, kappa, 20000);
  EXPECT_FALSE(beyond.proven);
  EXPECT_TRUE(beyond.refuted);
  EXPECT_THROW(prover.Decide(limit, 0.5 * limit, kappa, 10), PreconditionError);
}

// The robust twin: ẋ = a x² + u for every a in [0.5, 2] (nominal 1), A_C(a) = −k for every a. The
// worst a is 2 on both sides: the Jacobian condition holds exactly for e ≤ (k − φ′)/4 and h(e; a) =
// 2rae·e² + (2φ′ − 2k)re² ≤ 0 for e ≤ (k − φ′)/2, so the levels are a quarter of the nominal ones.
// The shell is subdivided in a too (the claim is for every a of the box); a shell proven at the
// nominal a alone would pass the robust limit, which the test forbids.
TEST(DecreaseRegion, TheShellOverAParameterRangeReachesTheWorstParametersExactLimit) {
  const double k = 3, psi = 1;
  ClosedLoopModel model = QuadraticModel(k);
  static const GiNaC::symbol a("a");
  model.f_uncertain = {a * GiNaC::pow(model.x[0], 2) + model.u[0]};
  model.parameters.names = {"a"};
  model.parameters.symbols = {a};
  model.parameters.nominal = Eigen::VectorXd::Constant(1, 1.0);
  model.parameters.lower = Eigen::VectorXd::Constant(1, 0.5);
  model.parameters.upper = Eigen::VectorXd::Constant(1, 2.0);
  ASSERT_TRUE(model.robust());
  CertificateOptions options;
  options.psi = psi;
  const Certificate c = CertifyClosedLoop(model, options);
  ASSERT_TRUE(c.certified) << c.message;
  const std::optional<DecreaseRecord> d = FindDecreaseRegion(model, c);
  ASSERT_TRUE(d.has_value());
  const double r = c.R(0, 0), rate = d->rate;
  const double jacobian = r * std::pow((k - rate) / 4, 2), shell = r * std::pow((k - rate) / 2, 2);
  EXPECT_LE(d->inner_c, jacobian * (1 + 1e-9)) << "never beyond the exact level for a = 2";
  EXPECT_GE(d->inner_c, jacobian * 0.9);
  EXPECT_LE(d->region_c, shell * (1 + 1e-9)) << "never beyond the exact level for a = 2";
  EXPECT_GE(d->region_c, shell * 0.9) << d->limited_by;
  EXPECT_GT(d->shell_boxes, 0);

  // The prover alone: below the limit for a = 2 proven, beyond it refuted (at the box's vertex a = 2,
  // although the nominal a = 1 holds there).
  const double kappa = 0.5, limit = r * std::pow((k - kappa / 2) / 2, 2);
  const ShellDecreaseProver prover(model, c.R);
  const ShellDecision below = prover.Decide(0.1 * limit, 0.98 * limit, kappa, 20000);
  EXPECT_TRUE(below.proven);
  const ShellDecision beyond = prover.Decide(0.1 * limit, 1.02 * limit, kappa, 20000);
  EXPECT_FALSE(beyond.proven);
  EXPECT_TRUE(beyond.refuted);
  const ShellDecision nominal = ShellDecreaseProver(QuadraticModel(k), c.R).Decide(0.1 * limit, 1.02 * limit, kappa, 20000);
  EXPECT_TRUE(nominal.proven) << "a = 1 alone holds up to four times the level";
}

// The shell in the moving form: ẋ = x² + u + b, b ∈ [−1/2, 1/2] (nominal 0), u = −k x. The loop
// rests at x_e(b) = (k − √(k² − 4b))/2, not at x* = 0; about it, g(e) = f(x_e + e) − f(x_e) =
// (2x_e − k)e + e², so h(e; b) = 2re²(2x_e + e − k + κ/2) ≤ 0 exactly for e ≤ k − κ/2 − 2x_e(b),
// and the Jacobian condition −r(2(2(x_e + e) − k) + κ) ≥ 0 for e ≤ (k − κ/2)/2 − x_e. With θ = φ′
// (κ = 2φ′) both limits are worst at b = 1/2, and the shell's is four times the Jacobian
// condition's level, or more. The prover takes the shift over Krawczyk's box [ξ_lo, ξ_hi] ⊇ the
// range of x_e(b), so its level lies between the limit at ξ_hi and the one at x_e(1/2).
TEST(DecreaseRegion, TheShellInTheMovingFormReachesTheLimitAboutTheWorstEquilibrium) {
  const double k = 3, psi = 1, half = 0.5;
  ClosedLoopModel model = QuadraticModel(k);
  static const GiNaC::symbol b("b");
  model.f_uncertain = {GiNaC::pow(model.x[0], 2) + model.u[0] + b};
  model.parameters.names = {"b"};
  model.parameters.symbols = {b};
  model.parameters.nominal = Eigen::VectorXd::Constant(1, 0.0);
  model.parameters.lower = Eigen::VectorXd::Constant(1, -half);
  model.parameters.upper = Eigen::VectorXd::Constant(1, half);
  const std::optional<ClosedLoopModel> moving = MovingFormOf(model);
  ASSERT_TRUE(moving.has_value());
  const EquilibriumEnclosure shift = EncloseEquilibrium(*moving, moving->parameters);
  ASSERT_TRUE(shift.enclosed) << shift.detail;
  const double x_e = (k - std::sqrt(k * k - 4 * half)) / 2, xi_hi = shift.upper(0);
  ASSERT_GE(xi_hi, x_e);
  CertificateOptions options;
  options.psi = psi;
  const Certificate c = CertifyClosedLoop(*moving, options);
  ASSERT_TRUE(c.certified) << c.message;
  const std::optional<DecreaseRecord> d = FindDecreaseRegion(*moving, c);
  ASSERT_TRUE(d.has_value());
  const double r = c.R(0, 0), rate = d->rate;
  const auto shell_limit = [&](double xi) { return r * std::pow(k - rate - 2 * xi, 2); };
  EXPECT_GT(d->inner_c, 0.0) << d->limited_by;
  EXPECT_LE(d->inner_c, r * std::pow((k - rate) / 2 - x_e, 2) * (1 + 1e-9)) << "never beyond the exact level";
  EXPECT_GT(d->shell_boxes, 0);
  EXPECT_LE(d->region_c, shell_limit(x_e) * (1 + 1e-9)) << "never beyond the exact level for b = 1/2";
  EXPECT_GE(d->region_c, 0.9 * shell_limit(xi_hi)) << d->limited_by;
  EXPECT_GE(d->region_c, 4 * d->inner_c * 0.9);

  // The prover alone: proven below the limit at ξ_hi, refuted beyond the one at x_e(1/2). The fixed
  // form's shell (about x* = 0, g = e² − ke whatever b) goes on to e = k − κ/2: the shift matters.
  const double kappa = 0.5;
  const auto limit = [&](double xi) { return r * std::pow(k - kappa / 2 - 2 * xi, 2); };
  const ShellDecreaseProver prover(WithTheShiftAsParameters(*moving, shift), c.R);
  EXPECT_TRUE(prover.Decide(0.1 * limit(xi_hi), 0.98 * limit(xi_hi), kappa, 20000).proven);
  const ShellDecision beyond = prover.Decide(0.1 * limit(xi_hi), 1.02 * limit(x_e), kappa, 20000);
  EXPECT_FALSE(beyond.proven);
  const ShellDecision fixed = ShellDecreaseProver(model, c.R).Decide(0.1 * limit(xi_hi), 1.02 * limit(x_e), kappa, 20000);
  EXPECT_TRUE(fixed.proven);
}

// ẋ1 = x1² + u (u = −k x1) beside five linear states ẋi = −xi, R = I: along the linear states the
// bound's parts vanish to rounding, so the split rule alone would cut the sub-boxes through the
// origin ever thinner in x1 (never proven there, h(0) = 0) while they stay as wide as the sphere
// in the others, never inside the inner ball. A box that holds the origin is cut along its
// widest coordinate instead, and the thin shell below h's limit e1 < k − κ/2 is proven within a
// small budget.
TEST(DecreaseShell, SubBoxesThroughTheOriginAreCutAlongTheirWidestCoordinate) {
  const int n = 6;
  const double k = 3, kappa = 0.5;
  std::vector<GiNaC::symbol> x;
  for (int i = 0; i < n; ++i) x.emplace_back("x" + std::to_string(i + 1));
  const GiNaC::symbol u("u");
  ClosedLoopModel model;
  model.f.push_back(GiNaC::pow(x[0], 2) + u);
  for (int i = 1; i < n; ++i) model.f.push_back(-x[i]);
  model.x = x;
  model.u = {u};
  model.x_star = Eigen::VectorXd::Zero(n);
  model.u_star = Eigen::VectorXd::Zero(1);
  model.K = Eigen::MatrixXd::Zero(1, n);
  model.K(0, 0) = k;
  model.A_C = -Eigen::MatrixXd::Identity(n, n);
  model.A_C(0, 0) = -k;
  const ShellDecreaseProver prover(model, Eigen::MatrixXd::Identity(n, n));
  const double limit = std::pow(k - kappa / 2, 2);  // h ≤ 0 for e1 ≤ k − κ/2 whatever the others
  const ShellDecision thin = prover.Decide(0.2 * limit, 0.3 * limit, kappa, 3000);
  EXPECT_TRUE(thin.proven) << thin.boxes << " sub-boxes";
  EXPECT_GT(thin.discarded, 0) << "boxes about the origin end inside the inner ball";
  const ShellDecision beyond = prover.Decide(0.2 * limit, 1.05 * limit, kappa, 3000);
  EXPECT_FALSE(beyond.proven);

  // The level search: a first shell (twice the inner level) that runs out of sub-boxes without a
  // refutation is followed by one thinner shell (√2 times), and no more when that one runs out too.
  // Here the thinner shell costs about as much as the first, so 400 sub-boxes prove neither, and
  // 800 reach 4x the inner level.
  CertificateOptions options;
  options.psi = 1;
  const Certificate c = CertifyClosedLoop(model, options);
  ASSERT_TRUE(c.certified) << c.message;
  DecreaseRegionOptions no_shell, small, enough;
  no_shell.shell_max_boxes = 0;
  small.shell_max_boxes = small.shell_max_boxes_ceiling = 400;
  enough.shell_max_boxes = enough.shell_max_boxes_ceiling = 800;
  const std::optional<DecreaseRecord> jacobian = FindDecreaseRegion(model, c, no_shell);
  const std::optional<DecreaseRecord> starved = FindDecreaseRegion(model, c, small);
  const std::optional<DecreaseRecord> fed = FindDecreaseRegion(model, c, enough);
  ASSERT_TRUE(jacobian && starved && fed);
  EXPECT_EQ(starved->region_c, jacobian->region_c);
  EXPECT_EQ(starved->inner_c, 0.0);
  EXPECT_EQ(starved->levels, jacobian->levels + 2) << starved->limited_by;
  char thinner[64];
  std::snprintf(thinner, sizeof thinner, "<= e'Re <= %.6g: not proven within 400", std::sqrt(2.0) * jacobian->region_c);
  EXPECT_NE(starved->limited_by.find(thinner), std::string::npos) << starved->limited_by;
  EXPECT_EQ(fed->inner_c, jacobian->region_c);
  EXPECT_GT(fed->region_c, 3.9 * fed->inner_c) << fed->limited_by;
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
