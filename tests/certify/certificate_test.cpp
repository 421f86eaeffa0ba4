#include "stabilis/certify/certificate.hpp"

#include <gtest/gtest.h>

#include <random>

#include "stabilis/model/error.hpp"

namespace stabilis::certify {
namespace {

Eigen::MatrixXd RandomSpd(int n, std::mt19937& rng, double spread) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd X(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) X(i, j) = g(rng);
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(X);
  const Eigen::MatrixXd Q = qr.householderQ();
  Eigen::VectorXd d(n);
  for (int i = 0; i < n; ++i) d(i) = std::pow(spread, static_cast<double>(i) / std::max(1, n - 1));
  return Q * d.asDiagonal() * Q.transpose();
}

// A random Hurwitz matrix: −(SPD) + skew part, spectral abscissa ≤ −min eigenvalue of the SPD part.
Eigen::MatrixXd RandomStable(int n, std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd W(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) W(i, j) = g(rng);
  return -RandomSpd(n, rng, 10.0) - 0.5 * Eigen::MatrixXd::Identity(n, n) + (W - W.transpose());
}

// φ = λ_min(S R⁻¹), computed the safe way in the test: R = V Λ Vᵀ, R^(−½) S R^(−½) symmetric.
TEST(CertificateTest, PhiIsSmallestEigenvalueOfSRinvOnRandomSpdPairs) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 1 + trial % 7;
    const Eigen::MatrixXd R = RandomSpd(n, rng, 1e3);
    const Eigen::MatrixXd S = RandomSpd(n, rng, 50.0);
    const Certificate c = ComputeCertificateNumbers(R, S, 0.3);
    ASSERT_TRUE(c.certified) << c.message;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> er(R);
    const Eigen::MatrixXd R_inv_half =
        er.eigenvectors() * er.eigenvalues().cwiseSqrt().cwiseInverse().asDiagonal() * er.eigenvectors().transpose();
    const Eigen::MatrixXd T = R_inv_half * S * R_inv_half;
    const double phi_ref = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (T + T.transpose())).eigenvalues()(0);
    EXPECT_NEAR(c.phi, phi_ref, 1e-10 * S.norm() / er.eigenvalues()(0)) << "n = " << n;
    // The defining property: eᵀSe ≥ φ eᵀRe for every e, with equality along some direction.
    std::normal_distribution<double> g(0.0, 1.0);
    for (int s = 0; s < 50; ++s) {
      Eigen::VectorXd e(n);
      for (int k = 0; k < n; ++k) e(k) = g(rng);
      EXPECT_GE(e.dot(S * e), c.phi * e.dot(R * e) * (1.0 - 1e-10));
    }
    EXPECT_GE(c.mu, 1.0);
    EXPECT_NEAR(c.mu, er.eigenvalues()(n - 1) / er.eigenvalues()(0), 1e-10 * c.mu);
    EXPECT_NEAR(c.lambda_min_R, er.eigenvalues()(0), 1e-12 * er.eigenvalues()(n - 1));
  }
}

TEST(CertificateTest, EpsAndEtaFollowTheFormulas) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 2 + trial % 5;
    const Eigen::MatrixXd A_C = RandomStable(n, rng);
    const Eigen::MatrixXd S = RandomSpd(n, rng, 5.0);
    const double psi_max =
        -2.0 * Eigen::EigenSolver<Eigen::MatrixXd>(A_C, false).eigenvalues().real().maxCoeff();
    const double psi = 0.4 * psi_max;
    const double delta_bar = 0.7;
    const Certificate c = ComputeLinearCertificate(A_C, S, psi, delta_bar);
    ASSERT_TRUE(c.certified) << c.message;
    EXPECT_EQ(c.bound, Certificate::Bound::kGiven);
    EXPECT_NEAR(c.psi_max, psi_max, 1e-8 * psi_max);
    // R solves (15), is SPD; the numbers are the formulas of the lemma.
    const Eigen::MatrixXd residual = A_C.transpose() * c.R + c.R * A_C + psi * c.R + S;
    EXPECT_LE(residual.norm(), 1e-10 * ((2 * A_C.norm() + psi) * c.R.norm() + S.norm()));
    EXPECT_GT(c.lambda_min_R, 0.0);
    const double eta = c.lambda_max_R * delta_bar * delta_bar / psi;
    EXPECT_NEAR(c.eta, eta, 1e-12 * eta);
    EXPECT_NEAR(c.eps, eta / (c.lambda_min_R * c.phi), 1e-12 * c.eps);
    EXPECT_NEAR(c.ultimate_c, eta / c.phi, 1e-12 * c.ultimate_c);
    EXPECT_TRUE(std::isinf(c.region_c));
    // Quadratic (paper's) form: η = δ̄ᵀ|R|δ̄/ψ bounds δᵀRδ/ψ over the box |δ_i| ≤ δ̄_i.
    Eigen::VectorXd box = Eigen::VectorXd::LinSpaced(n, 0.1, 1.0);
    const Certificate q = ComputeLinearCertificate(A_C, S, psi, box, EtaForm::kQuadratic);
    ASSERT_TRUE(q.certified);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int s = 0; s < 200; ++s) {
      Eigen::VectorXd d(n);
      for (int k = 0; k < n; ++k) d(k) = box(k) * u(rng);
      EXPECT_LE(d.dot(q.R * d) / psi, q.eta * (1.0 + 1e-12));
    }
    // ... and it is never larger than the norm form with δ̄ = ‖box‖.
    const Certificate nf = ComputeLinearCertificate(A_C, S, psi, box, EtaForm::kNorm);
    EXPECT_LE(q.eta, nf.eta * (1.0 + 1e-12) * std::sqrt(static_cast<double>(n)));
  }
}

// The lemma pointwise: L̇ = 2eᵀR(A_C e + δ) ≤ −φL + η for every e and every ‖δ‖ ≤ δ̄.
TEST(CertificateTest, LyapunovDerivativeInequalityHoldsPointwise) {
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    const int n = 3 + trial % 3;
    const Eigen::MatrixXd A_C = RandomStable(n, rng);
    const Eigen::MatrixXd S = Eigen::MatrixXd::Identity(n, n);
    const double psi_max = -2.0 * Eigen::EigenSolver<Eigen::MatrixXd>(A_C, false).eigenvalues().real().maxCoeff();
    const double delta_bar = 2.0;
    const Certificate c = ComputeLinearCertificate(A_C, S, 0.6 * psi_max, delta_bar);
    ASSERT_TRUE(c.certified);
    for (int s = 0; s < 500; ++s) {
      Eigen::VectorXd e(n), d(n);
      for (int k = 0; k < n; ++k) e(k) = g(rng) * std::pow(10.0, s % 5 - 2), d(k) = g(rng);
      // Half the samples use the worst disturbance direction Re/‖Re‖.
      d = (s % 2 == 0 ? Eigen::VectorXd(c.R * e) : d).normalized() * delta_bar;
      const double L = e.dot(c.R * e);
      const double L_dot = 2.0 * e.dot(c.R * (A_C * e + d));
      EXPECT_LE(L_dot, -c.phi * L + c.eta + 1e-10 * (std::abs(L_dot) + c.phi * L + c.eta));
    }
  }
}

Eigen::VectorXd Rk4Step(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& x,
                        double h) {
  const Eigen::VectorXd k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2), k4 = f(x + h * k3);
  return x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
}

// ‖e(t)‖² ≤ μ e^(−φt)‖e0‖² + ε along simulated trajectories of ė = A_C e + δ(t, e), ‖δ‖ ≤ δ̄, with
// the adversarial δ = δ̄ Re/‖Re‖ (maximises L̇) and a rotating one.
TEST(CertificateTest, EnvelopeBoundsSimulatedTrajectories) {
  std::mt19937 rng(17);
  for (int trial = 0; trial < 6; ++trial) {
    const int n = 2 + trial % 4;
    const Eigen::MatrixXd A_C = RandomStable(n, rng);
    const double psi_max = -2.0 * Eigen::EigenSolver<Eigen::MatrixXd>(A_C, false).eigenvalues().real().maxCoeff();
    const double delta_bar = 0.5;
    const Certificate c = ComputeLinearCertificate(A_C, Eigen::MatrixXd::Identity(n, n), 0.5 * psi_max, delta_bar);
    ASSERT_TRUE(c.certified);
    for (int mode = 0; mode < 2; ++mode) {
      Eigen::VectorXd e = Eigen::VectorXd::LinSpaced(n, 3.0, -2.0);
      const double e0 = e.squaredNorm();
      const double h = 0.002 / std::max(1.0, A_C.norm() / 10.0);
      double t = 0.0;
      double worst = 0.0;  // max of ‖e‖² / envelope
      for (int step = 0; step < 5000; ++step) {
        auto f = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
          Eigen::VectorXd d(n);
          if (mode == 0) {
            d = c.R * x;
            d = d.norm() > 0 ? Eigen::VectorXd(d.normalized() * delta_bar) : Eigen::VectorXd::Zero(n);
          } else {
            for (int k = 0; k < n; ++k) d(k) = std::sin(3.0 * t + k);
            d = d.normalized() * delta_bar;
          }
          return A_C * x + d;
        };
        e = Rk4Step(f, e, h);
        t += h;
        worst = std::max(worst, e.squaredNorm() / c.Envelope(t, e0));
      }
      EXPECT_LE(worst, 1.0 + 1e-6) << "mode " << mode;
      EXPECT_GT(worst, 0.0);
    }
  }
}

TEST(CertificateTest, ZeroEigenvalueOrTooLargePsiGivesNoSolution) {
  Eigen::MatrixXd A_C(2, 2);
  A_C << 0.0, 1.0, 0.0, -2.0;  // eigenvalues 0, −2: the paper's "Re λ ≤ 0" case
  const Certificate zero = ComputeLinearCertificate(A_C, Eigen::MatrixXd::Identity(2, 2), 0.1, 1.0);
  EXPECT_FALSE(zero.certified);
  EXPECT_EQ(zero.status, Certificate::Status::kNoSolution);
  EXPECT_FALSE(zero.message.empty());

  A_C << -1.0, 1.0, 0.0, -3.0;  // ψ_max = 2
  const Certificate big = ComputeLinearCertificate(A_C, Eigen::MatrixXd::Identity(2, 2), 2.5, 1.0);
  EXPECT_EQ(big.status, Certificate::Status::kNoSolution);
  EXPECT_NEAR(big.psi_max, 2.0, 1e-12);
  const Certificate ok = ComputeLinearCertificate(A_C, Eigen::MatrixXd::Identity(2, 2), 1.9, 1.0);
  EXPECT_TRUE(ok.certified);
}

TEST(CertificateTest, NonPositiveDefiniteInputsAreReported) {
  Eigen::MatrixXd R = Eigen::MatrixXd::Identity(2, 2);
  R(1, 1) = -1.0;
  const Certificate c = ComputeCertificateNumbers(R, Eigen::MatrixXd::Identity(2, 2), 0.1);
  EXPECT_EQ(c.status, Certificate::Status::kNumericalFailure);
  EXPECT_FALSE(c.certified);
  const Certificate s = ComputeCertificateNumbers(Eigen::MatrixXd::Identity(2, 2), -Eigen::MatrixXd::Identity(2, 2), 0.1);
  EXPECT_EQ(s.status, Certificate::Status::kNumericalFailure);
}

TEST(CertificateTest, BadInputThrows) {
  const Eigen::MatrixXd A = -Eigen::MatrixXd::Identity(2, 2);
  EXPECT_THROW(ComputeLinearCertificate(A, Eigen::MatrixXd::Identity(3, 3), 0.1, 1.0), PreconditionError);
  EXPECT_THROW(ComputeLinearCertificate(A, Eigen::MatrixXd::Identity(2, 2), 0.1, -1.0), PreconditionError);
  EXPECT_THROW(ComputeLinearCertificate(A, Eigen::MatrixXd::Identity(2, 2), 0.0, 1.0), PreconditionError);
  EXPECT_THROW(ComputeCertificateNumbers(Eigen::MatrixXd(2, 3), Eigen::MatrixXd::Identity(2, 2), 0.1), PreconditionError);
  CertificateOptions options;
  options.interval_proof = options.estimate = false;
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("interval_proof"), std::string::npos);
  std::string text;
  EtaForm form = EtaForm::kNorm;
  EXPECT_TRUE(StringToEtaForm(EtaFormToString(EtaForm::kQuadratic), &form));
  EXPECT_EQ(form, EtaForm::kQuadratic);
  EXPECT_FALSE(StringToEtaForm("paper", &form));
}

// ẋ = −x + x² (no input): R = s/(2 − ψ), φ = 2 − ψ, δ = e², and the largest invariant level is
// c = ψ s exactly, i.e. |e| < √(ψ(2 − ψ)) (→ 1, the true basin boundary, at ψ = 1).
TEST(CertificateTest, CertifiesTheScalarExampleByIntervalProof) {
  GiNaC::symbol x("x");
  ClosedLoopModel model;
  model.f = {-x + GiNaC::pow(x, 2)};
  model.x = {x};
  model.x_star = Eigen::VectorXd::Zero(1);
  model.u_star = Eigen::VectorXd(0);
  model.K = Eigen::MatrixXd(0, 1);
  model.A_C = -Eigen::MatrixXd::Identity(1, 1);
  for (double psi : {0.5, 1.0, 1.5}) {
    CertificateOptions options;
    options.psi = psi;
    options.estimate_options.max_evaluations = 300;
    const Certificate c = CertifyClosedLoop(model, options);
    ASSERT_TRUE(c.certified) << c.message;
    EXPECT_EQ(c.bound, Certificate::Bound::kIntervalProof);
    EXPECT_NEAR(c.R(0, 0), 1.0 / (2.0 - psi), 1e-12);
    // Stored numbers are rounded outward by the relative margin 1e-9 (and never past the truth).
    EXPECT_LE(c.phi, 2.0 - psi);
    EXPECT_GE(c.phi, (2.0 - psi) * (1 - 2e-9));
    // The largest level is the hand-computed one; the claim sits RegionOptions::level_backoff
    // (1e-3) below it.
    EXPECT_NEAR(c.region_c_proof, psi * 1.0, 1e-6 * psi);
    EXPECT_NEAR(c.region_c, psi * (1 - 1e-3), 1e-6 * psi);
    EXPECT_NEAR(c.region_radius, std::sqrt(psi * (1 - 1e-3) * (2.0 - psi)), 1e-6);
    EXPECT_NEAR(c.region_c_estimate, psi, 1e-6 * psi);
    EXPECT_LE(c.region_c, psi);  // the proof never claims more than the truth
    EXPECT_LT(c.attracting_c, 1e-6 * c.region_c);  // asymptotic stability: the chain descends
    EXPECT_NE(c.proof.find("interval proof"), std::string::npos);
  }
  // Estimate only: labelled as such.
  CertificateOptions estimate_only;
  estimate_only.psi = 1.0;
  estimate_only.interval_proof = false;
  estimate_only.estimate_options.max_evaluations = 300;
  const Certificate e = CertifyClosedLoop(model, estimate_only);
  EXPECT_EQ(e.bound, Certificate::Bound::kEstimate);
  EXPECT_NE(e.proof.find("ESTIMATE"), std::string::npos);
  EXPECT_NEAR(e.region_c_estimate, 1.0, 1e-6);
  // An estimate proves nothing: no certificate rests on it.
  EXPECT_EQ(e.status, Certificate::Status::kEstimateOnly);
  EXPECT_FALSE(e.certified);
}

TEST(CertificateTest, UnstableModelHasNoCertificate) {
  GiNaC::symbol x("x");
  ClosedLoopModel model;
  model.f = {x + GiNaC::pow(x, 3)};
  model.x = {x};
  model.x_star = Eigen::VectorXd::Zero(1);
  model.u_star = Eigen::VectorXd(0);
  model.K = Eigen::MatrixXd(0, 1);
  model.A_C = Eigen::MatrixXd::Identity(1, 1);
  const Certificate c = CertifyClosedLoop(model);
  EXPECT_FALSE(c.certified);
  EXPECT_EQ(c.status, Certificate::Status::kNoSolution);
}

}  // namespace
}  // namespace stabilis::certify
