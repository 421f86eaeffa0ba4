// The falsification level (certify/falsification.hpp, issue 21) on plants where it is known in
// closed form, and its refusals.
#include "stabilis/certify/falsification.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "certify/certificate_fixtures.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::certify {
namespace {

// ẋ = x² + u under u = −k x (x* = u* = 0): V = r e², V̇ = 2 r e²(e − k) ≥ 0 exactly for e ≥ k,
// so the first level with V̇ ≥ 0 is c_f = r k² (the points e = ±√(c/r) are both sampled).
using testing::QuadraticModel;

TEST(Falsification, FindsTheLevelWhereTheDecreaseEndsInClosedForm) {
  const double k = 3, r = 0.5;
  const Eigen::MatrixXd R = Eigen::MatrixXd::Constant(1, 1, r);
  const FalsificationBound f = FalsifyRegion(QuadraticModel(k), R, 0.0, 0.1);
  ASSERT_TRUE(f.found) << f.method;
  EXPECT_NEAR(f.level / (r * k * k), 1.0, 1e-3) << f.method;
  EXPECT_GE(f.level, r * k * k) << "never below the true level: each failing sample is a witness";
  EXPECT_GE(f.witness_vdot, 0.0);
  EXPECT_NEAR(r * f.witness(0) * f.witness(0), f.level, 1e-9 * f.level) << "the witness is on the level";
  EXPECT_FALSE(f.contradicts_certificate);
  EXPECT_GT(f.evaluations, 1000);
}

// A thin wedge: in six states, ẋ = A x + v (vᵀx)³ with A = −1000(I − vvᵀ) − vvᵀ/2 symmetric and
// v = (1, …, 1)/√6, R = I. On |x|² = c, V̇ = 2xᵀAx + 2(vᵀx)⁴ is ≥ 0 exactly from c = 1/2 on, at
// x = ±√c v, and only within an angle of about √(c/2000) of ±v there, which random points miss
// (their angle to v is near 90°) and which none of R's axes (the unit vectors) is near. The
// ascent preconditioned by V̇'s quadratic part (curvatures 1 and 2,000) climbs into it.
TEST(Falsification, TheAscentFindsAThinWedgeThatSamplingMisses) {
  const int n = 6;
  std::vector<GiNaC::symbol> x;
  for (int i = 0; i < n; ++i) x.emplace_back("x" + std::to_string(i + 1));
  const GiNaC::symbol u("u");
  const Eigen::VectorXd v = Eigen::VectorXd::Constant(n, 1.0 / std::sqrt(6.0));
  const Eigen::MatrixXd A = -1000.0 * (Eigen::MatrixXd::Identity(n, n) - v * v.transpose()) - 0.5 * v * v.transpose();
  GiNaC::ex along = 0;
  for (int i = 0; i < n; ++i) along += x[i] / GiNaC::sqrt(GiNaC::numeric(6));
  ClosedLoopModel model;
  for (int i = 0; i < n; ++i) {
    GiNaC::ex fi = GiNaC::pow(along, 3) / GiNaC::sqrt(GiNaC::numeric(6));
    for (int j = 0; j < n; ++j) fi += GiNaC::numeric(A(i, j)) * x[j];
    model.f.push_back(fi);
  }
  model.x = x;
  model.u = {u};
  model.x_star = Eigen::VectorXd::Zero(n);
  model.u_star = Eigen::VectorXd::Zero(1);
  model.K = Eigen::MatrixXd::Zero(1, n);
  model.A_C = A;
  const Eigen::MatrixXd R = Eigen::MatrixXd::Identity(n, n);
  const FalsificationBound f = FalsifyRegion(model, R, 0.0, 1e-3);
  ASSERT_TRUE(f.found) << f.method;
  EXPECT_GE(f.level, 0.5) << "never below the true level";
  EXPECT_LE(f.level, 0.5 * 1.01) << f.method;
  EXPECT_GE(f.witness_vdot, 0.0);
  EXPECT_NEAR(std::abs(v.dot(f.witness)) / f.witness.norm(), 1.0, 1e-3) << "the witness lies in the wedge";
  FalsificationOptions sampling_only;
  sampling_only.polish_starts = 0;
  const FalsificationBound s = FalsifyRegion(model, R, 0.0, 1e-3, sampling_only);
  EXPECT_TRUE(!s.found || s.level > 50 * f.level) << "sampling alone (44.3): " << s.method;
}

// With |d_u| ≤ δ the worst input disturbance is +δ·sign(e): V̇ = 2 r e (e² − k e + δ) ≥ 0 for
// e ≥ (k − √(k² − 4δ))/2 (and below the ultimate level); above the ultimate level the decrease
// ends at e = (k + √(k² − 4δ))/2, earlier than without it.
TEST(Falsification, TheWorstInputDisturbanceMovesTheLevelDown) {
  const double k = 3, r = 0.5, delta = 1;
  const Eigen::MatrixXd R = Eigen::MatrixXd::Constant(1, 1, r);
  const double e_low = (k - std::sqrt(k * k - 4 * delta)) / 2, e_high = (k + std::sqrt(k * k - 4 * delta)) / 2;
  const double ultimate = r * e_low * e_low * 1.01;  // just above the band where V̇ ≥ 0 near 0
  const FalsificationBound f = FalsifyRegion(QuadraticModel(k, delta), R, ultimate, ultimate * 1.5);
  ASSERT_TRUE(f.found) << f.method;
  EXPECT_NEAR(f.level / (r * e_high * e_high), 1.0, 1e-3) << f.method;
  EXPECT_LT(f.level, r * k * k);
}

// A certificate that claims beyond the level is contradicted.
TEST(Falsification, AClaimBeyondTheLevelIsContradicted) {
  const Eigen::MatrixXd R = Eigen::MatrixXd::Constant(1, 1, 0.5);
  const FalsificationBound f = FalsifyRegion(QuadraticModel(3), R, 0.0, 100.0);
  ASSERT_TRUE(f.found);
  EXPECT_TRUE(f.contradicts_certificate) << "c_f = " << f.level << " < the claimed 100";
}

// ẋ = −x − x³: V̇ < 0 everywhere, so nothing is found up to max_ratio · c.
TEST(Falsification, AGloballyDecreasingLoopHasNoLevel) {
  static const GiNaC::symbol x("x");
  ClosedLoopModel model;
  model.f = {-x - GiNaC::pow(x, 3)};
  model.x = {x};
  model.x_star = Eigen::VectorXd::Zero(1);
  model.u_star = Eigen::VectorXd(0);
  model.K = Eigen::MatrixXd(0, 1);
  model.A_C = Eigen::MatrixXd::Constant(1, 1, -1);
  const FalsificationBound f = FalsifyRegion(model, Eigen::MatrixXd::Identity(1, 1), 0.0, 1.0);
  EXPECT_FALSE(f.found) << f.method;
  EXPECT_GE(f.scanned_to, 1e8);
}

TEST(Falsification, BadInputIsAPreconditionError) {
  const ClosedLoopModel model = QuadraticModel(3);
  const Eigen::MatrixXd R = Eigen::MatrixXd::Constant(1, 1, 0.5);
  EXPECT_THROW(FalsifyRegion(model, Eigen::MatrixXd::Constant(1, 1, -1), 0.0, 1.0), PreconditionError);
  EXPECT_THROW(FalsifyRegion(model, Eigen::MatrixXd::Identity(2, 2), 0.0, 1.0), PreconditionError);
  EXPECT_THROW(FalsifyRegion(model, R, 2.0, 1.0), PreconditionError) << "ultimate level above the region";
  FalsificationOptions o;
  o.growth = 1;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("growth"), std::string::npos);
  EXPECT_THROW(FalsifyRegion(model, R, 0.0, 1.0, o), PreconditionError);
}

}  // namespace
}  // namespace stabilis::certify
