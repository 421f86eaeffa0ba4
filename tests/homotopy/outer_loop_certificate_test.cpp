// The outer loop's certificate (homotopy/outer_loop_certificate.hpp): the companion matrix of
// the gains, the certificate of every bundled homotopy problem re-proven exactly, and the bound
// ‖ζ(t)‖² ≤ μ e^{−φt} ‖ζ(0)‖² checked along the continuous closed loop's recorded H, where
// Theorem 1's claim 1 (H^(r) = v) is what makes it hold.
#include "stabilis/homotopy/outer_loop_certificate.hpp"

#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <memory>

#include "homotopy_fixtures.hpp"
#include "stabilis/homotopy/homotopy_problem.hpp"
#include "stabilis/homotopy/homotopy_simulation.hpp"
#include "stabilis/model/spec.hpp"

namespace stabilis::homotopy {
namespace {

HomotopyProblem Load(const std::string& name) {
  return LoadHomotopyProblem(model::ReadPlantSpec(testing::ProblemPath(name)));
}

TEST(OuterLoopCertificate, CompanionBlocksOfTheGains) {
  const Eigen::MatrixXd A = OuterLoopMatrix({2, 1}, {400, 40});
  ASSERT_EQ(A.rows(), 3);
  Eigen::MatrixXd expected(3, 3);
  expected << 0, 1, 0, -400, -40, 0, 0, 0, -400;
  EXPECT_EQ(A, expected);
  // s² + 40 s + 400 = (s + 20)²: a double eigenvalue at −20, and −400 for the r = 1 block.
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(A).eigenvalues();
  for (int i = 0; i < 3; ++i) EXPECT_LT(ev(i).real(), -19.99);
}

TEST(OuterLoopCertificate, PiBlocksCarryTheIntegralFirst) {
  // ζ = (ξ, H): ξ' = H, H' = −k_I ξ − c₀ H; r = 2: (ξ, H, Ḣ) with s³ + c₁s² + c₀s + k_I.
  Eigen::MatrixXd expected(5, 5);
  expected << 0, 1, 0, 0, 0,  //
      0, 0, 1, 0, 0,          //
      -3, -4, -2, 0, 0,       //
      0, 0, 0, 0, 1,          //
      0, 0, 0, -3, -4;
  EXPECT_EQ(OuterLoopMatrix({2, 1}, {4, 2}, 3), expected);
}

TEST(OuterLoopCertificate, EveryBundledProblemIsCertifiedAndVerifiedExactly) {
  for (const char* name : {"fold_scalar", "mimo_example", "induction_motor", "induction_motor_cascade"}) {
    const HomotopyProblem p = Load(name);
    const OuterLoopCertificate c = CertifyOuterLoop(p);
    ASSERT_TRUE(c.certified()) << name << ": " << c.BriefReport();
    EXPECT_EQ(c.verification.method, certify::verify::Method::kExact) << name;
    const certify::Certificate& k = c.certificate;
    const int n = static_cast<int>(c.A_C.rows());
    // R symmetric positive definite, S′ = −(A_CᵀR + RA_C + ψR) ⪰ φ R, μ = λ_max/λ_min ≥ 1.
    EXPECT_EQ(k.R, k.R.transpose()) << name;
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(k.R).eigenvalues().minCoeff(), 0) << name;
    const Eigen::MatrixXd S = -(c.A_C.transpose() * k.R + k.R * c.A_C + k.psi * k.R);
    EXPECT_GE(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(S - k.phi * k.R).eigenvalues().minCoeff(),
              -1e-12 * S.norm())
        << name;
    EXPECT_GE(k.mu, 1.0) << name;
    EXPECT_GT(k.phi, 0) << name;
    EXPECT_EQ(k.eps, 0) << name;
    // The bound on the exact flow of the loop from random ζ(0).
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::VectorXd z0 = Eigen::VectorXd::Random(n);
      for (double t : {0.0, 0.01, 0.1, 1.0}) {
        const Eigen::VectorXd z = (c.A_C * t).exp() * z0;
        EXPECT_LE(z.squaredNorm(), k.Envelope(t, z0.squaredNorm()) * (1 + 1e-12)) << name << " t = " << t;
      }
    }
  }
}

TEST(OuterLoopCertificate, HoldsAlongTheContinuousClosedLoop) {
  // The motor with the voltage model (r = (2, 2): two companion blocks) and the MIMO example:
  // ζ = (H_j^(k)) as the simulator records it, from the first sample on; no restart happens in
  // these runs (a restart sets z = 0, Λ = 0 and so jumps H). Theorem 1's start z(0) = 0 gives
  // H(0) = η(0) = 0 and H ≡ 0, a trivial case: these runs start the companion at z(0) = 0.5·1,
  // so H(0) = z(0) and the loop has something to do.
  for (const char* name : {"mimo_example", "induction_motor"}) {
    const HomotopyProblem p = Load(name);
    const OuterLoopCertificate c = CertifyOuterLoop(p);
    ASSERT_TRUE(c.certified()) << c.BriefReport();
    HomotopySimulator simulator(p.model, p.fl, p.settings.y_ref);
    HomotopyRunOptions o = RunOptionsFromSpec(p);
    o.t_final = std::string(name) == "mimo_example" ? 0.2 : 0.5;
    o.z0 = Eigen::VectorXd::Constant(simulator.nz(), 0.5);
    const HomotopyRunResult run = simulator.Run(o);
    ASSERT_FALSE(run.samples.empty());
    ASSERT_EQ(run.restarts_at_zero, 0) << name;
    const Eigen::VectorXd& z0 = run.samples.front().control.H;
    ASSERT_EQ(z0.size(), c.A_C.rows());
    ASSERT_GT(z0.norm(), 0.1) << name;
    double worst = 0;  // max of ‖ζ(t)‖² / envelope(t)
    for (const HomotopySample& s : run.samples) {
      if (!s.control.H.allFinite()) continue;
      const double bound = c.certificate.Envelope(s.t - run.samples.front().t, z0.squaredNorm());
      worst = std::max(worst, s.control.H.squaredNorm() / bound);
    }
    // H^(r) = v holds to the integration's accuracy (rtol 1e-9), so the bound holds up to it.
    EXPECT_LE(worst, 1 + 1e-6) << name << ": " << run.BriefReport();
    std::printf("[measured] %s: max ‖ζ‖² / (μ e^(−φt) ‖ζ0‖²) = %.6f over %zu samples; %s\n", name, worst,
                run.samples.size(), c.BriefReport().c_str());
  }
}

TEST(OuterLoopCertificate, PiOuterLoopHoldsAlongTheContinuousClosedLoop) {
  // The fold with k_I = 0.2 (s² + s + 0.2: roots −0.28, −0.72): ζ = (ξ, H), ξ(0) = 0 and
  // H(0) = z(0) = 0.5; the simulator now integrates ξ' = H^(0) and feeds −k_I ξ into v.
  HomotopyProblem p = Load("fold_scalar");
  p.settings.outer_integral_gain = 0.2;
  const OuterLoopCertificate c = CertifyOuterLoop(p);
  ASSERT_TRUE(c.certified()) << c.BriefReport();
  ASSERT_EQ(c.A_C.rows(), 2);
  HomotopySimulator simulator(p.model, p.fl, p.settings.y_ref);
  HomotopyRunOptions o = RunOptionsFromSpec(p);
  ASSERT_EQ(o.controller.outer_integral_gain, 0.2);
  o.t_final = 6;
  o.z0 = Eigen::VectorXd::Constant(1, 0.5);
  const HomotopyRunResult run = simulator.Run(o);
  ASSERT_FALSE(run.samples.empty());
  ASSERT_EQ(run.restarts_at_zero, 0) << run.BriefReport();
  auto zeta = [](const HomotopySample& s) {
    Eigen::Vector2d z(s.xi(0), s.control.H(0));
    return z;
  };
  ASSERT_EQ(run.samples.front().xi.size(), 1);
  const Eigen::Vector2d z0 = zeta(run.samples.front());
  double worst = 0, xi_moved = 0, off_flow = 0;
  for (const HomotopySample& s : run.samples) {
    if (!s.control.H.allFinite()) continue;
    worst = std::max(worst, zeta(s).squaredNorm() / c.certificate.Envelope(s.t, z0.squaredNorm()));
    xi_moved = std::max(xi_moved, std::fabs(s.xi(0)));
    // Theorem 1's claim 1 with the PI loop: ζ follows the linear flow e^{A_C t} ζ(0) exactly.
    off_flow = std::max(off_flow, (zeta(s) - (c.A_C * s.t).exp() * z0).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(xi_moved, 0.1);  // the integral did something
  EXPECT_LT(off_flow, 1e-6) << "ζ leaves the flow of the certified loop";
  EXPECT_LE(worst, 1 + 1e-6) << run.BriefReport();
  std::printf("[measured] fold with k_I = 0.2: max ‖ζ‖² / envelope = %.6f; %s; %s\n", worst,
              c.BriefReport().c_str(), run.BriefReport().c_str());
}

}  // namespace
}  // namespace stabilis::homotopy
