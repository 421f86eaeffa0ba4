#include "stabilis/certify/region.hpp"

#include <gtest/gtest.h>

#include <random>

#include "certify/certificate_fixtures.hpp"
#include "stabilis/certify/certificate.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::certify {
namespace {

using testing::FuelCellF;
using testing::FuelCellModel;

ClosedLoopModel ScalarModel(const GiNaC::ex& f, const GiNaC::symbol& x, double a_c) {
  ClosedLoopModel model;
  model.f = {f};
  model.x = {x};
  model.x_star = Eigen::VectorXd::Zero(1);
  model.u_star = Eigen::VectorXd(0);
  model.K = Eigen::MatrixXd(0, 1);
  model.A_C = Eigen::MatrixXd::Constant(1, 1, a_c);
  return model;
}

// Uniform samples of the ellipsoid surface {eᵀRe = c}.
std::vector<Eigen::VectorXd> EllipsoidSurface(const Eigen::MatrixXd& R, double c, int count, std::mt19937& rng) {
  const Eigen::MatrixXd L = Eigen::LLT<Eigen::MatrixXd>(R).matrixL();
  const Eigen::MatrixXd map = L.transpose().triangularView<Eigen::Upper>().solve(
      Eigen::MatrixXd::Identity(R.rows(), R.rows()));
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Eigen::VectorXd> points;
  for (int s = 0; s < count; ++s) {
    Eigen::VectorXd w(R.rows());
    for (int k = 0; k < R.rows(); ++k) w(k) = g(rng);
    points.push_back(std::sqrt(c) * map * w.normalized());
  }
  return points;
}

// ẋ = −x + x²: δ(e) = e², R = 1/(2 − ψ), φ = 2 − ψ, so the largest invariant level is c = ψ exactly.
TEST(RegionTest, ScalarQuadraticHasTheHandComputedRegion) {
  GiNaC::symbol x("x");
  const ClosedLoopModel model = ScalarModel(-x + GiNaC::pow(x, 2), x, -1.0);
  for (double psi : {0.25, 1.0, 1.75}) {
    const double R = 1.0 / (2.0 - psi), phi = 2.0 - psi;
    const RemainderBounder bounder(model, Eigen::MatrixXd::Constant(1, 1, R));
    // The Taylor bound is exact here: sup |e²| over |e| ≤ √(c/R) is c/R.
    EXPECT_NEAR(bounder.Prove(0.3).value, 0.3 / R, 1e-9);
    EXPECT_GE(bounder.Prove(0.3).value, 0.3 / R);
    EXPECT_NEAR(bounder.Estimate(0.3).value, 0.3 / R, 1e-12);
    const RegionResult proof =
        FindLargestRegion([&](double c) { return bounder.Prove(c); }, phi, psi, R, R);
    ASSERT_TRUE(proof.found) << proof.detail;
    EXPECT_NEAR(proof.largest_c, psi, 1e-7 * psi);
    EXPECT_LE(proof.largest_c, psi);
    EXPECT_DOUBLE_EQ(proof.region_c, proof.largest_c * (1 - RegionOptions{}.level_backoff));  // the claim
    EXPECT_FALSE(proof.limited_by_search);
    // Just inside and just outside the region the inequality holds and fails.
    const double eta_in = R * std::pow(bounder.Prove(0.99 * psi).value, 2) / psi;
    const double eta_out = R * std::pow(bounder.Prove(1.01 * psi).value, 2) / psi;
    EXPECT_LT(eta_in, phi * 0.99 * psi);
    EXPECT_GT(eta_out, phi * 1.01 * psi);
  }
}

// The certified region is really invariant for the plant, and the true basin (x < 1) bounds it.
TEST(RegionTest, ScalarTrajectoriesStayInTheCertifiedRegion) {
  GiNaC::symbol x("x");
  const ClosedLoopModel model = ScalarModel(-x + GiNaC::pow(x, 2), x, -1.0);
  CertificateOptions options;
  options.psi = 1.0;
  options.estimate = false;
  const Certificate c = CertifyClosedLoop(model, options);
  ASSERT_TRUE(c.certified);
  const double radius = std::sqrt(c.region_c / c.R(0, 0));
  EXPECT_NEAR(radius, std::sqrt(1 - RegionOptions{}.level_backoff), 1e-6);  // the claim, below the largest
  EXPECT_LT(radius, 1.0);  // x = 1 is an equilibrium: no certificate may include it
  for (double x0 : {-radius, 0.999 * radius, 0.5}) {
    double e = x0, t = 0.0;
    const double h = 1e-3;
    for (int step = 0; step < 5000; ++step) {
      auto f = [](double v) { return -v + v * v; };
      const double k1 = f(e), k2 = f(e + 0.5 * h * k1), k3 = f(e + 0.5 * h * k2), k4 = f(e + h * k3);
      e += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      t += h;
      EXPECT_LE(c.R(0, 0) * e * e, c.region_c * (1 + 1e-9));
      EXPECT_LE(e * e, c.Envelope(t, x0 * x0) * (1 + 1e-9));
    }
  }
}

// A state disturbance |d| ≤ 0.1 (ψ = 1, R = φ = 1): (c + d)² < c holds for c in (y₋, y₊).
TEST(RegionTest, StateDisturbanceGivesABandOfLevels) {
  GiNaC::symbol x("x");
  ClosedLoopModel model = ScalarModel(-x + GiNaC::pow(x, 2), x, -1.0);
  const double d = 0.1;
  model.state_bound = d;
  CertificateOptions options;
  options.psi = 1.0;
  options.estimate = false;
  const Certificate c = CertifyClosedLoop(model, options);
  ASSERT_TRUE(c.certified) << c.message;
  const double y_plus = ((1 - 2 * d) + std::sqrt(1 - 4 * d)) / 2, y_minus = ((1 - 2 * d) - std::sqrt(1 - 4 * d)) / 2;
  EXPECT_NEAR(c.region_c_proof, y_plus, 1e-6);
  EXPECT_LE(c.region_c_proof, y_plus);
  EXPECT_LT(c.region_c, c.region_c_proof);
  EXPECT_GE(c.attracting_c, y_minus * (1 - 1e-9));  // the chain cannot pass the lower fixed point
  EXPECT_LE(c.attracting_c, y_minus * 1.01);
  EXPECT_NEAR(c.eps_attracting, std::pow(c.attracting_c + d, 2), 1e-6);
  // Stored numbers are rounded outward by the relative margin 1e-9.
  EXPECT_GE(c.ultimate_c, c.eta / c.phi);
  EXPECT_LE(c.ultimate_c, c.eta / c.phi * (1 + 2e-9));
}

// The fuel cell is bilinear in (x, u): the remainder is a homogeneous quadratic, the Hessian constant,
// so δ̄(c) = γ c and the exact largest level is c* = φ ψ / (λ_max(R) γ²), γ = max ‖r(e)‖ on eᵀRe = 1.
TEST(RegionTest, FuelCellRegionMatchesTheExactQuadraticBound) {
  const ClosedLoopModel model = FuelCellModel();
  const Eigen::MatrixXd S = Eigen::MatrixXd::Identity(3, 3);
  const double psi_max = -2.0 * Eigen::EigenSolver<Eigen::MatrixXd>(model.A_C, false).eigenvalues().real().maxCoeff();
  CertificateOptions options;
  options.psi = 0.5 * psi_max;
  options.estimate_options.max_evaluations = 2000;
  const Certificate c = CertifyClosedLoop(model, S, options);
  ASSERT_TRUE(c.certified) << c.message;
  EXPECT_EQ(c.bound, Certificate::Bound::kIntervalProof);
  const RemainderBounder bounder(model, c.R);

  // Independent γ: dense samples of the unit ellipsoid surface with the plain-C++ right-hand side.
  std::mt19937 rng(1);
  double gamma = 0.0;
  for (const Eigen::VectorXd& e : EllipsoidSurface(c.R, 1.0, 200000, rng)) {
    const Eigen::Vector3d r = FuelCellF(e, -model.K * e) - model.A_C * e;
    gamma = std::max(gamma, r.norm());
    // The compiled remainder agrees with the hand-written one.
    if (rng() % 1000 == 0) {
      EXPECT_LE((bounder.Remainder(e) - r).norm(), 1e-12 * (1 + r.norm()));
    }
  }
  const double c_exact = c.phi * c.psi / (c.lambda_max_R * gamma * gamma);
  EXPECT_NEAR(c.region_c_estimate / c_exact, 1.0, 1e-3);
  EXPECT_LE(c.region_c, c.region_c_estimate * (1 + 1e-9));  // the proof never beats the truth
  EXPECT_GT(c.region_c, 0.3 * c_exact);                     // and is not loose by more than ~sqrt(n)²
  std::cout << "fuel cell psi = " << c.psi << ": exact c* = " << c_exact << ", estimate " << c.region_c_estimate
            << ", interval proof " << c.region_c << " (ratio " << c.region_c / c_exact << "), ball radius "
            << c.region_radius << "\n";
  // δ̄ is linear in c for a homogeneous quadratic remainder.
  EXPECT_NEAR(bounder.Prove(8.0).value / bounder.Prove(2.0).value, 4.0, 1e-9);
  EXPECT_NEAR(bounder.Estimate(8.0).value / bounder.Estimate(2.0).value, 4.0, 1e-3);
}

// Proof ≥ every sampled ‖δ‖ (with an input disturbance) and ≥ the estimate, on a bilinear and on a
// transcendental, non-equilibrium plant.
TEST(RegionTest, ProofBoundsSampledDisturbedRemainders) {
  std::mt19937 rng(9);
  ClosedLoopModel fuel = FuelCellModel();
  fuel.input_bound = 0.2;
  fuel.state_bound = 0.05;
  const Certificate cf = ComputeLinearCertificate(fuel.A_C, Eigen::MatrixXd::Identity(3, 3), 40.0, 0.0);
  ASSERT_TRUE(cf.certified);
  const RemainderBounder fuel_bounder(fuel, cf.R);
  for (double level : {1e2, 1e4, 1e6}) {
    const DeltaBound proof = fuel_bounder.Prove(level);
    ASSERT_TRUE(proof.bounded) << proof.detail;
    const DeltaBound estimate = fuel_bounder.Estimate(level);
    EXPECT_LE(estimate.value, proof.value * (1 + 1e-12));
    std::normal_distribution<double> g(0.0, 1.0);
    for (const Eigen::VectorXd& e : EllipsoidSurface(cf.R, level, 2000, rng)) {
      Eigen::Vector3d du, dx;
      for (int k = 0; k < 3; ++k) du(k) = g(rng), dx(k) = g(rng);
      du = du.normalized() * fuel.input_bound;
      dx = dx.normalized() * fuel.state_bound;
      const Eigen::Vector3d u = -fuel.K * e;
      const Eigen::Vector3d delta = FuelCellF(e, u + du) + dx - fuel.A_C * e;
      EXPECT_LE(delta.norm(), proof.value);
      EXPECT_LE(delta.norm(), estimate.value * (1 + 1e-9));  // the estimate maximises the worst case
    }
  }

  // Damped pendulum about x* = (0.1, 0): ẋ1 = x2, ẋ2 = −sin x1 − x2 + u, u = −[1 1] e.
  GiNaC::symbol x1("x1"), x2("x2"), u("u");
  ClosedLoopModel pendulum;
  pendulum.f = {x2, -GiNaC::sin(x1) - x2 + u};
  pendulum.x = {x1, x2};
  pendulum.u = {u};
  pendulum.x_star = Eigen::Vector2d(0.1, 0.0);
  pendulum.u_star = Eigen::VectorXd::Zero(1);
  pendulum.K = Eigen::RowVector2d(1.0, 1.0);
  pendulum.A_C.resize(2, 2);
  pendulum.A_C << 0.0, 1.0, -std::cos(0.1) - 1.0, -2.0;
  pendulum.input_bound = 0.1;
  const Certificate cp = ComputeLinearCertificate(pendulum.A_C, Eigen::MatrixXd::Identity(2, 2), 0.5, 0.0);
  ASSERT_TRUE(cp.certified);
  const RemainderBounder pb(pendulum, cp.R);
  for (double level : {1e-3, 1e-1, 1.0, 10.0}) {
    const DeltaBound proof = pb.Prove(level);
    ASSERT_TRUE(proof.bounded);
    EXPECT_GE(proof.value, std::sin(0.1));  // the non-equilibrium constant f(x*, u*) is included
    for (const Eigen::VectorXd& e : EllipsoidSurface(cp.R, level, 2000, rng)) {
      const double uu = -(pendulum.K * e)(0) + (rng() % 2 ? 0.1 : -0.1);
      const Eigen::Vector2d x = pendulum.x_star + e;
      const Eigen::Vector2d delta = Eigen::Vector2d(x(1), -std::sin(x(0)) - x(1) + uu) - pendulum.A_C * e;
      EXPECT_LE(delta.norm(), proof.value);
    }
    EXPECT_LE(pb.Estimate(level).value, proof.value * (1 + 1e-12));
  }
}

// The designer's twin of VerifyRemainder.AnInputsCurvatureIsWeighedByTheLawsReach: ẋ1 = −x1 + x2 +
// u³, ẋ2 = −x2 + u, u = −(x1 − x2), R long along e1 = e2. sup ‖δ‖ over Ω_c is reach³ (reach =
// √(c kᵀR⁻¹k)); bound (d) in z over the law's reach gives 3 reach³, where the box's image of u
// (10× the reach here) or the norms of e would give hundreds of times that.
TEST(RegionTest, AnInputsCurvatureIsWeighedByTheLawsReach) {
  GiNaC::symbol x1("x1"), x2("x2"), u("u");
  ClosedLoopModel model;
  model.f = {-x1 + x2 + GiNaC::pow(u, 3), -x2 + u};
  model.x = {x1, x2};
  model.u = {u};
  model.x_star = Eigen::Vector2d::Zero();
  model.u_star = Eigen::VectorXd::Zero(1);
  model.K = Eigen::RowVector2d(1.0, -1.0);
  model.A_C.resize(2, 2);
  model.A_C << -1.0, 1.0, -1.0, 0.0;
  Eigen::MatrixXd R(2, 2);
  R << 1, -0.98, -0.98, 1;
  const RemainderBounder bounder(model, R);
  const double k_Rinv_k = (model.K * R.inverse() * model.K.transpose())(0, 0);
  for (double level : {1e-4, 1e-2, 1.0}) {
    const double reach = std::sqrt(level * k_Rinv_k);
    const double truth = reach * reach * reach;
    const DeltaBound proof = bounder.Prove(level);
    ASSERT_TRUE(proof.bounded) << proof.detail;
    EXPECT_GE(proof.value, truth * (1 - 1e-9)) << level;
    EXPECT_LE(proof.value, 3 * truth * (1 + 1e-6)) << level << ": " << proof.detail;
    EXPECT_NEAR(bounder.GainReach(level)(0), reach, 1e-9 * reach);
  }
}

// A pole at x = 1/2 inside the box makes the enclosure unbounded: the proof fails there honestly and
// the region stays inside |e| < 1/2.
TEST(RegionTest, PoleInsideTheBoxFailsTheProofHonestly) {
  GiNaC::symbol x("x");
  const ClosedLoopModel model = ScalarModel(-x + GiNaC::pow(x, 2) / (1 - 2 * x), x, -1.0);
  const Eigen::MatrixXd R = Eigen::MatrixXd::Constant(1, 1, 1.0);  // ψ = 1
  const RemainderBounder bounder(model, R);
  const DeltaBound beyond = bounder.Prove(0.3);  // |e| ≤ 0.548 reaches the pole
  EXPECT_FALSE(beyond.bounded);
  EXPECT_NE(beyond.detail.find("unbounded"), std::string::npos);
  CertificateOptions options;
  options.psi = 1.0;
  options.estimate = false;
  const Certificate c = CertifyClosedLoop(model, options);
  ASSERT_TRUE(c.certified) << c.message;
  EXPECT_LT(std::sqrt(c.region_c / c.R(0, 0)), 0.5);
  // Every level the proof certified is really invariant: check η(c) < φc with sampled sup |δ|.
  const double e_max = std::sqrt(c.region_c / c.R(0, 0));
  double sup = 0.0;
  for (double e = -e_max; e <= e_max; e += e_max / 5000) sup = std::max(sup, std::abs(e * e / (1 - 2 * e)));
  EXPECT_LT(c.R(0, 0) * sup * sup / c.psi, c.phi * c.region_c);
}

TEST(RegionTest, InvalidModelsAndOptionsThrow) {
  GiNaC::symbol x("x"), y("y");
  ClosedLoopModel model = ScalarModel(-x, x, -1.0);
  model.K = Eigen::MatrixXd(1, 1);
  EXPECT_THROW(model.Validate(), PreconditionError);
  model = ScalarModel(-x + y, x, -1.0);  // y is not a state or input
  EXPECT_THROW(RemainderBounder(model, Eigen::MatrixXd::Identity(1, 1)), InputError);
  model = ScalarModel(-x, x, -1.0);
  model.state_bound = -1.0;
  EXPECT_THROW(model.Validate(), PreconditionError);
  model.state_bound = 0.0;
  EXPECT_THROW(RemainderBounder(model, -Eigen::MatrixXd::Identity(1, 1)), PreconditionError);
  RegionOptions options;
  options.grid_factor = 1.0;
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("grid_factor"), std::string::npos);
  EstimateOptions estimate;
  estimate.safety_factor = 0.5;
  EXPECT_FALSE(estimate.IsValid(&error));
  EXPECT_NE(error.find("safety_factor"), std::string::npos);
}

// A linear plant with a given constant disturbance and no remainder: δ̄ constant, so every level above
// η/φ is invariant and the region is limited only by the scanned range.
TEST(RegionTest, LinearPlantIsLimitedOnlyByTheSearchRange) {
  GiNaC::symbol x("x");
  ClosedLoopModel model = ScalarModel(-2 * x, x, -2.0);
  model.state_bound = 1.0;
  CertificateOptions options;
  options.psi = 1.0;
  options.estimate = false;
  const Certificate c = CertifyClosedLoop(model, options);
  ASSERT_TRUE(c.certified);
  EXPECT_NE(c.message.find("scanned range"), std::string::npos);
  // R = 1/3, φ = 3, η = R·1/ψ = 1/3: ultimate level η/φ = 1/9, and the chain descends to it.
  EXPECT_NEAR(c.attracting_c, 1.0 / 9.0, 1e-3);
  // ε there = η/(λ_min φ) = 1/3, rounded outward by the margin 1e-9 in λ_min, λ_max, φ and ε.
  EXPECT_GE(c.eps_attracting, 1.0 / 3.0);
  EXPECT_LE(c.eps_attracting, 1.0 / 3.0 * (1 + 6e-9));
}

}  // namespace
}  // namespace stabilis::certify
