#include "stabilis/certify/psi_tuning.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>

#include "certify/certificate_fixtures.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::certify {
namespace {

// Rubio 2018 Remark 2 says ε shrinks as ψ grows; the independent check says ε(ψ) has an interior
// minimum because R blows up as ψ → ψ_max. The fuel cell with K = diag(1, 2, 10), S = I, δ̄ = 1
// settles it: ε → ∞ at both ends, minimum inside.
TEST(PsiTuningTest, FuelCellEpsHasAnInteriorMinimumNotTheMonotoneDecreaseOfRemark2) {
  const ClosedLoopModel fuel = testing::FuelCellModel();
  const Eigen::MatrixXd S = Eigen::MatrixXd::Identity(3, 3);
  PsiTuningOptions options;
  options.curve_points = 80;
  const PsiTuningResult r = TunePsi(fuel.A_C, S, 1.0, options);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_TRUE(r.interior_minimum) << r.message;
  ASSERT_EQ(r.eps_curve.size(), 80u);
  // ψ_max = 2 · 20 c KrAc (the slowest closed-loop eigenvalue is −20 c KrAc).
  const testing::FuelCellData d;
  EXPECT_NEAR(r.psi_max, 40.0 * d.c().to_double() * d.KrAc().to_double(), 1e-9 * r.psi_max);
  EXPECT_GT(r.psi_best, 0.0);
  EXPECT_LT(r.psi_best, r.psi_max);
  // The refined optimum is no worse than every sample, and the samples rise on both sides.
  double curve_min = r.eps_curve.front().second;
  for (const auto& [psi, eps] : r.eps_curve) curve_min = std::min(curve_min, eps);
  EXPECT_LE(r.eps_best, curve_min * (1 + 1e-12));
  EXPECT_GT(r.eps_curve.front().second, 10 * r.eps_best);
  EXPECT_GT(r.eps_curve.back().second, 10 * r.eps_best);
  // Remark 2 is refuted: ε increases with ψ on the last part of the range.
  const auto& a = r.eps_curve[r.eps_curve.size() - 10];
  const auto& b = r.eps_curve.back();
  EXPECT_LT(a.first, b.first);
  EXPECT_LT(a.second, b.second);
  // Near ψ = 0 ε ~ 1/ψ (the part Remark 2 describes).
  const auto& p0 = r.eps_curve[0];
  const auto& p1 = r.eps_curve[1];
  EXPECT_NEAR(p0.second * p0.first / (p1.second * p1.first), 1.0, 0.05);
  // The reported optimum matches an independent certificate at that ψ.
  const Certificate check = ComputeLinearCertificate(fuel.A_C, S, r.psi_best, 1.0);
  EXPECT_NEAR(check.eps, r.eps_best, 1e-9 * r.eps_best);
  EXPECT_GT(r.evaluations, 80);
  std::cout << "fuel cell eps(psi), delta_bar = 1, psi_max = " << r.psi_max << ":\n";
  for (std::size_t k = 0; k < r.eps_curve.size(); k += 8) {
    std::cout << "  psi = " << r.eps_curve[k].first << "  eps = " << r.eps_curve[k].second << "\n";
  }
  std::cout << "  best psi = " << r.psi_best << " eps = " << r.eps_best << "\n";
}

// ẋ = −x + x²: the certified ball radius is √(ψ(2 − ψ)), maximal (= 1, the true basin) at ψ = 1.
TEST(PsiTuningTest, ScalarRegionIsMaximalAtPsiOne) {
  GiNaC::symbol x("x");
  ClosedLoopModel model;
  model.f = {-x + GiNaC::pow(x, 2)};
  model.x = {x};
  model.x_star = Eigen::VectorXd::Zero(1);
  model.u_star = Eigen::VectorXd(0);
  model.K = Eigen::MatrixXd(0, 1);
  model.A_C = -Eigen::MatrixXd::Identity(1, 1);
  CertificateOptions certificate_options;
  certificate_options.estimate = false;
  PsiTuningOptions options;
  options.objective = PsiObjective::kMaximizeRegion;
  options.curve_points = 21;
  const PsiTuningResult r = TunePsi(model, Eigen::MatrixXd::Identity(1, 1), certificate_options, options);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_NEAR(r.psi_max, 2.0, 1e-12);
  EXPECT_NEAR(r.psi_best, 1.0, 1e-3);
  // The claimed level is RegionOptions::level_backoff (1e-3) below the largest one: the radius is
  // √(1 − 1e-3) of the hand-computed √(ψ (2 − ψ)).
  const double backoff = 1 - RegionOptions{}.level_backoff;
  EXPECT_NEAR(r.eps_best, std::sqrt(backoff), 1e-6);
  EXPECT_LE(r.eps_best, 1.0);
  EXPECT_TRUE(r.interior_minimum);
  for (const auto& [psi, radius] : r.eps_curve) EXPECT_NEAR(radius, std::sqrt(psi * (2 - psi) * backoff), 1e-6);
  EXPECT_EQ(r.best.bound, Certificate::Bound::kIntervalProof);
}

TEST(PsiTuningTest, FailurePathsAreReported) {
  Eigen::MatrixXd A(2, 2);
  A << 0.0, 1.0, 0.0, -1.0;  // eigenvalue 0: no admissible ψ
  const PsiTuningResult r = TunePsi(A, Eigen::MatrixXd::Identity(2, 2), 1.0);
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.message.empty());
  const Eigen::MatrixXd stable = -Eigen::MatrixXd::Identity(2, 2);
  EXPECT_THROW(TunePsi(stable, Eigen::MatrixXd::Identity(2, 2), 0.0), PreconditionError);
  PsiTuningOptions region;
  region.objective = PsiObjective::kMaximizeRegion;
  EXPECT_THROW(TunePsi(stable, Eigen::MatrixXd::Identity(2, 2), 1.0, region), PreconditionError);
  PsiTuningOptions bad;
  bad.curve_points = 2;
  EXPECT_THROW(TunePsi(stable, Eigen::MatrixXd::Identity(2, 2), 1.0, bad), PreconditionError);
  PsiObjective objective = PsiObjective::kMinimizeEps;
  EXPECT_TRUE(StringToPsiObjective(PsiObjectiveToString(PsiObjective::kMaximizeRegion), &objective));
  EXPECT_EQ(objective, PsiObjective::kMaximizeRegion);
  EXPECT_FALSE(StringToPsiObjective("largest", &objective));
}

}  // namespace
}  // namespace stabilis::certify
