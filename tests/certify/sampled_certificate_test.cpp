// The zero-order-hold discretisation and the sampled certificate (issue 22): closed forms of Φ,
// and the certificate's claims checked against simulations of the sampled nonlinear loop.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "certify/certificate_fixtures.hpp"
#include "stabilis/certify/sampled_certificate.hpp"
#include "stabilis/certify/zoh.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::certify {
namespace {

using testing::FuelCellF;
using testing::FuelCellModel;

TEST(ZeroOrderHold, ScalarPlantHasItsClosedForm) {
  const double a = -3.0, b = 2.0, k = 5.0, T = 0.07;
  const ZeroOrderHold z = DiscretizeZeroOrderHold(Eigen::MatrixXd::Constant(1, 1, a), Eigen::MatrixXd::Constant(1, 1, b),
                                                  Eigen::MatrixXd::Constant(1, 1, k), T);
  const double ad = std::exp(a * T), bd = std::expm1(a * T) / a * b;
  EXPECT_NEAR(z.Ad(0, 0), ad, 1e-15);
  EXPECT_NEAR(z.Bd(0, 0), bd, 1e-15 * std::abs(bd));
  EXPECT_NEAR(z.Phi(0, 0), ad - bd * k, 1e-15);
}

TEST(ZeroOrderHold, DoubleIntegratorNeedsNoInverse) {
  Eigen::MatrixXd A(2, 2), B(2, 1), K(1, 2);
  A << 0, 1, 0, 0;
  B << 0, 1;
  K << 4, 3;
  const double T = 0.01;
  const ZeroOrderHold z = DiscretizeZeroOrderHold(A, B, K, T);
  Eigen::MatrixXd Ad(2, 2), Bd(2, 1);
  Ad << 1, T, 0, 1;
  Bd << T * T / 2, T;
  EXPECT_LE((z.Ad - Ad).norm(), 1e-16);
  EXPECT_LE((z.Bd - Bd).norm(), 1e-17);
  EXPECT_LE((z.Phi - (Ad - Bd * K)).norm(), 1e-15);
}

TEST(ZeroOrderHold, RejectsBadInput) {
  const Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2, 2), B = Eigen::MatrixXd::Zero(2, 1);
  EXPECT_THROW(DiscretizeZeroOrderHold(A, B, Eigen::MatrixXd::Zero(2, 2), 0.1), PreconditionError);
  EXPECT_THROW(DiscretizeZeroOrderHold(A, B, Eigen::MatrixXd::Zero(1, 2), 0.0), PreconditionError);
  EXPECT_THROW(DiscretizeZeroOrderHold(A, B, Eigen::MatrixXd::Zero(1, 2), std::nan("")), PreconditionError);
}

// ẋ = u, u = −k x held: Φ = 1 − Tₛ k, stable iff Tₛ < 2/k. Linear and undisturbed, every level
// is invariant, so the largest certified period is 2/k up to the bisection's tolerance.
TEST(SampledCertificate, LargestPeriodOfAnIntegratorIsTwoOverK) {
  GiNaC::symbol x("x"), u("u");
  ClosedLoopModel m;
  m.x = {x};
  m.u = {u};
  m.f = {GiNaC::ex(u)};
  m.x_star = Eigen::VectorXd::Zero(1);
  m.u_star = Eigen::VectorXd::Zero(1);
  const double k = 8.0;
  m.K = Eigen::MatrixXd::Constant(1, 1, k);
  m.A_C = -m.K;
  SampledCertificateOptions options;
  options.region.radius_max = 10;
  const SampledCertificate s =
      CertifySampledLoop(m, Eigen::MatrixXd::Zero(1, 1), Eigen::MatrixXd::Ones(1, 1), 0.01, options);
  ASSERT_EQ(s.status, SampledCertificate::Status::kCertified) << s.message;
  EXPECT_NEAR(s.Phi(0, 0), 1 - 0.01 * k, 1e-15);
  EXPECT_NEAR(s.contraction, std::abs(1 - 0.01 * k), 1e-6);
  EXPECT_NEAR(s.largest_sample_period, 2 / k, 1e-3 * 2 / k);
  EXPECT_LT(s.largest_sample_period, 2 / k);
  // Beyond 2/k the held loop diverges: no certificate.
  const SampledCertificate beyond =
      CertifySampledLoop(m, Eigen::MatrixXd::Zero(1, 1), Eigen::MatrixXd::Ones(1, 1), 2.01 / k, options);
  EXPECT_EQ(beyond.status, SampledCertificate::Status::kNoSolution) << beyond.message;
  EXPECT_FALSE(beyond.certified);
}

// The fuel cell under a 1 ms hold with input and state disturbances: every simulated sampled run
// from the boundary of Ω_c stays in Ω_c at the samples, and is inside final_box at every
// intermediate instant after finite_time.
TEST(SampledCertificate, FuelCellRunsStayInsideTheProvenSets) {
  ClosedLoopModel m = FuelCellModel(Eigen::Vector3d(1, 2, 10));
  m.input_bound = 0.2;
  m.state_bound = 5.0;
  Eigen::Matrix3d B = -m.A_C * m.K.inverse();
  const double Ts = 1e-3;
  const SampledCertificate s = CertifySampledLoop(m, Eigen::Matrix3d::Zero(), B, Ts);
  ASSERT_EQ(s.status, SampledCertificate::Status::kCertified) << s.message;
  ASSERT_GT(s.region_c, s.attracting_c);
  ASSERT_GE(s.attracting_c, s.ultimate_c);
  EXPECT_LT(s.contraction, 1.0);
  EXPECT_GT(s.largest_sample_period, Ts);

  const Eigen::Matrix3d R = s.R;
  const Eigen::LLT<Eigen::Matrix3d> llt(R);
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit(-1, 1);
  const int substeps = 50;
  const double h = Ts / substeps;
  double worst_box = 0, worst_level = 0;  // the largest fraction of final_box and of region_c reached
  for (int run = 0; run < 20; ++run) {
    Eigen::Vector3d e(normal(rng), normal(rng), normal(rng));
    e *= std::sqrt(s.region_c / e.dot(R * e)) * (1 - 1e-9);  // on ∂Ω_c
    const int samples = static_cast<int>(std::ceil(s.finite_time / Ts)) + 40;
    for (int k = 0; k < samples; ++k) {
      Eigen::Vector3d du(unit(rng), unit(rng), unit(rng)), dx(unit(rng), unit(rng), unit(rng));
      du *= 0.2 / std::sqrt(3.0);
      dx *= 5.0 / std::sqrt(3.0);
      const Eigen::Vector3d u = -m.K * e + du;
      auto rhs = [&](const Eigen::Vector3d& y) -> Eigen::Vector3d { return FuelCellF(y, u) + dx; };
      for (int j = 0; j < substeps; ++j) {  // classical RK4 over the hold
        const Eigen::Vector3d k1 = rhs(e), k2 = rhs(e + h / 2 * k1), k3 = rhs(e + h / 2 * k2), k4 = rhs(e + h * k3);
        e += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
        if ((k + 1) * Ts > s.finite_time + Ts) {
          for (int i = 0; i < 3; ++i) {
            ASSERT_LE(std::abs(e(i)), s.final_box(i)) << "run " << run << " sample " << k;
            worst_box = std::max(worst_box, std::abs(e(i)) / s.final_box(i));
          }
        }
      }
      ASSERT_LE(e.dot(R * e), s.region_c * (1 + 1e-9)) << "run " << run << " left Omega_c at sample " << k + 1;
      if (k > 0) worst_level = std::max(worst_level, e.dot(R * e) / s.region_c);
      if ((k + 1) * Ts >= s.finite_time) {
        ASSERT_LE(e.dot(R * e), s.attracting_c * (1 + 1e-9)) << "run " << run << " sample " << k + 1;
      }
    }
  }
  // How tight the proven sets are against these runs (figures for the note).
  ::testing::Test::RecordProperty("worst_fraction_of_final_box", std::to_string(worst_box));
  std::printf("sampled fuel cell: runs reach %.3g of final_box and %.3g of region_c after the first sample\n", worst_box,
              worst_level);
  EXPECT_GT(worst_box, 2e-3) << "the proven box is more than 500x what the runs reach";
}

TEST(SampledCertificate, ATooLongHoldIsNotCertified) {
  ClosedLoopModel m = FuelCellModel(Eigen::Vector3d(1, 2, 10));
  const Eigen::Matrix3d B = -m.A_C * m.K.inverse();
  SampledCertificateOptions options;
  options.largest_period = false;
  // The fastest closed-loop pole is about −450/s: a 10 ms hold makes Φ unstable.
  const SampledCertificate s = CertifySampledLoop(m, Eigen::Matrix3d::Zero(), B, 1e-2, options);
  EXPECT_EQ(s.status, SampledCertificate::Status::kNoSolution) << s.message;
  EXPECT_GE(s.spectral_radius, 1.0);
  EXPECT_FALSE(s.certified);
  EXPECT_THROW(CertifySampledLoop(m, Eigen::Matrix3d::Zero(), B, -1.0, options), PreconditionError);
}

}  // namespace
}  // namespace stabilis::certify
