// τ of eq. (14) from signed maximal minors, σ_min, the pseudo-inverse term and the law (13).
#include "stabilis/homotopy/kernel_direction.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "homotopy_fixtures.hpp"
#include "stabilis/homotopy/homotopy_system.hpp"

namespace stabilis::homotopy {
namespace {

// The three conditions of eq. (14), with the residual scaled by ‖A‖.
void ExpectOrientedKernel(const Eigen::MatrixXd& A, const KernelDirection& d) {
  ASSERT_EQ(d.status, KernelStatus::kOk) << A;
  const int m = static_cast<int>(A.rows());
  EXPECT_LE((A * d.tau).norm(), 1e-12 * A.norm()) << A;
  EXPECT_NEAR(d.tau.norm(), 1.0, 1e-14);
  Eigen::MatrixXd bordered(m + 1, m + 1);
  bordered << A, d.tau.transpose();
  EXPECT_GT(bordered.determinant(), 0) << A;
  EXPECT_GT(d.sigma_min, 0);
}

TEST(KernelDirection, SignConventionGivesDetEqualToNormSquared) {
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  for (int m = 1; m <= 5; ++m) {
    Eigen::MatrixXd A(m, m + 1);
    for (int i = 0; i < A.size(); ++i) A.data()[i] = normal(rng);
    const Eigen::VectorXd t = SignedMaximalMinors(A);
    Eigen::MatrixXd bordered(m + 1, m + 1);
    bordered << A, t.transpose();
    EXPECT_NEAR(bordered.determinant(), t.squaredNorm(), 1e-12 * t.squaredNorm()) << "m = " << m;
    EXPECT_LE((A * t).norm(), 1e-12 * A.norm() * t.norm()) << "m = " << m;
  }
}

// Eqs. (16)-(17): at t = 0, A = [I, y(0)] and τ = (−y(0), 1)/N with the positive sign.
TEST(KernelDirection, ReproducesThePapersInitialDirection) {
  const Eigen::Vector2d y0(0.7, -1.3);
  Eigen::MatrixXd A(2, 3);
  A << Eigen::Matrix2d::Identity(), y0;
  const KernelDirection d = ComputeKernelDirection(A);
  Eigen::Vector3d expected(-y0(0), -y0(1), 1);
  expected /= expected.norm();
  EXPECT_LE((d.tau - expected).norm(), 1e-15);
  ExpectOrientedKernel(A, d);
}

// Random (x, z, Λ) of the MIMO example and the motor: eq. (14) holds wherever rank A = m.
void ExpectOrientedKernelAtRandomPoints(const char* name, double x_scale) {
  auto p = testing::LoadProblem(name);
  HomotopySystem hs(p.model, p.fl);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(-1, 1), lambda(0, 1);
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::VectorXd x(hs.n()), z(hs.nz()), L(hs.r_max());
    for (int k = 0; k < hs.n(); ++k) x(k) = x_scale * unit(rng);
    for (int k = 0; k < hs.nz(); ++k) z(k) = unit(rng);
    L(0) = lambda(rng);
    for (int l = 1; l < hs.r_max(); ++l) L(l) = unit(rng);
    Eigen::MatrixXd A;
    Eigen::VectorXd B;
    hs.Evaluate(x, z, L, &A, &B);
    ExpectOrientedKernel(A, ComputeKernelDirection(A));
  }
}

TEST(KernelDirection, OrientedAtRandomPointsOfTheMimoExample) {
  ExpectOrientedKernelAtRandomPoints("mimo_example", 1.5);
}
TEST(KernelDirection, OrientedAtRandomPointsOfTheMotor) {
  ExpectOrientedKernelAtRandomPoints("induction_motor", 2.0);
}

// Along a path through the fold of Sec. 2 (λ = 0.9, η = 0, x from 0.2 to 0.9), A =
// [λ h'(x) + 1 − λ, h(x) − η] has its first entry change sign at x = √(8/27): a limit point of
// the continuation curve. τ stays continuous (its λ̇ component changes sign smoothly, so the
// controller turns back), whereas the first two conditions of (14) leave the sign open: an
// SVD null vector is only defined up to sign, and orienting it by det[A; vᵀ] reproduces τ.
TEST(KernelDirection, ContinuousThroughTheFoldWhereAnSvdNullVectorIsUnoriented) {
  auto p = testing::LoadProblem("fold_scalar");
  HomotopySystem hs(p.model, p.fl);
  const int steps = 701;
  Eigen::VectorXd previous_tau, previous_svd;
  int lambda_sign_changes = 0, svd_flips = 0;
  for (int s = 0; s < steps; ++s) {
    const double x = 0.2 + 0.7 * s / (steps - 1);
    Eigen::MatrixXd A;
    Eigen::VectorXd B;
    hs.Evaluate(Eigen::VectorXd::Constant(1, x), Eigen::VectorXd::Zero(1),
                Eigen::VectorXd::Constant(1, 0.9), &A, &B);
    const KernelDirection d = ComputeKernelDirection(A);
    ExpectOrientedKernel(A, d);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
    const Eigen::VectorXd v = svd.matrixV().col(1);
    EXPECT_NEAR(std::abs(v.dot(d.tau)), 1.0, 1e-12);
    Eigen::Matrix2d bordered;
    bordered << A, v.transpose();
    const Eigen::VectorXd oriented = bordered.determinant() > 0 ? v : Eigen::VectorXd(-v);
    EXPECT_LE((oriented - d.tau).norm(), 1e-12);
    if (s > 0) {
      EXPECT_LE((d.tau - previous_tau).norm(), 0.01) << "jump at x = " << x;  // step 1e-3
      if ((d.tau(1) > 0) != (previous_tau(1) > 0)) ++lambda_sign_changes;
      if (v.dot(previous_svd) < 0) ++svd_flips;
    }
    previous_tau = d.tau;
    previous_svd = v;
  }
  EXPECT_EQ(lambda_sign_changes, 1);  // the limit point is crossed once
  RecordProperty("svd_null_vector_flips", svd_flips);
}

TEST(KernelDirection, RankDeficientAndNonFiniteMatricesAreStatuses) {
  Eigen::MatrixXd A(2, 3);
  A << 1, 2, 3, 2, 4, 6;
  const KernelDirection d = ComputeKernelDirection(A);
  EXPECT_EQ(d.status, KernelStatus::kRankDeficient);
  EXPECT_TRUE(d.tau.array().isNaN().all());
  EXPECT_EQ(ComputeKernelDirection(Eigen::MatrixXd::Zero(1, 2)).status,
            KernelStatus::kRankDeficient);
  A(0, 0) = std::nan("");
  EXPECT_EQ(ComputeKernelDirection(A).status, KernelStatus::kNonFinite);
  const HomotopyControlResult r = HomotopyControl(
      Eigen::MatrixXd::Zero(1, 2), Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1), 1.0);
  EXPECT_EQ(r.status, KernelStatus::kRankDeficient);
  EXPECT_TRUE(r.control.array().isNaN().all());
}

TEST(PseudoInverseTerm, IsTheLeastNormSolution) {
  std::mt19937 rng(13);
  std::normal_distribution<double> normal;
  for (int m = 1; m <= 4; ++m) {
    Eigen::MatrixXd A(m, m + 1);
    for (int i = 0; i < A.size(); ++i) A.data()[i] = normal(rng);
    Eigen::VectorXd b(m);
    for (int i = 0; i < m; ++i) b(i) = normal(rng);
    const Eigen::VectorXd p = PseudoInverseTerm(A, b);
    // Reference only (well-conditioned random A): Aᵀ(AAᵀ)⁻¹ b.
    const Eigen::VectorXd reference = A.transpose() * (A * A.transpose()).ldlt().solve(b);
    EXPECT_LE((p - reference).norm(), 1e-12 * reference.norm()) << "m = " << m;
    EXPECT_LE((A * p - b).norm(), 1e-12 * A.norm() * p.norm());
    // Least norm ⟺ p ⊥ ker A = span τ.
    EXPECT_LE(std::abs(p.dot(ComputeKernelDirection(A).tau)), 1e-12 * p.norm());
  }
}

TEST(PseudoInverseTerm, RankDeficientMatrixGivesTheMinimumNormLeastSquaresSolution) {
  Eigen::MatrixXd A(2, 3);
  A << 1, 2, 3, 2, 4, 6;  // rank 1
  const Eigen::Vector2d b(1, 0);
  const Eigen::VectorXd p = PseudoInverseTerm(A, b);
  const Eigen::VectorXd reference =
      A.jacobiSvd(Eigen::ComputeThinU | Eigen::ComputeThinV).solve(b);  // SVD pseudo-inverse
  EXPECT_LE((p - reference).norm(), 1e-12 * reference.norm());
}

// Eq. (18): the law (13) makes H^(r) = A [u; λ^(r)] + B equal v, whatever α is.
TEST(HomotopyControl, LinearizesTheHomotopySystem) {
  auto p = testing::LoadProblem("induction_motor");
  HomotopySystem hs(p.model, p.fl);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> unit(-1, 1);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::VectorXd x(4), z(4), L(2), v(2);
    x << 50 * unit(rng), 0.5 * unit(rng), 2 * unit(rng), 2 * unit(rng);
    for (int k = 0; k < 4; ++k) z(k) = unit(rng);
    L << 0.5 + 0.5 * unit(rng), unit(rng);
    v << 10 * unit(rng), 10 * unit(rng);
    const double alpha = 20 * (1.5 + unit(rng));
    Eigen::MatrixXd A;
    Eigen::VectorXd B;
    hs.Evaluate(x, z, L, &A, &B);
    const HomotopyControlResult r = HomotopyControl(A, B, v, alpha);
    ASSERT_EQ(r.status, KernelStatus::kOk);
    const double scale = A.norm() * r.control.norm() + B.norm() + v.norm();
    EXPECT_LE((A * r.control + B - v).norm(), 1e-12 * scale);
    EXPECT_LE((r.control - r.particular - alpha * r.kernel.tau).norm(), 1e-12 * r.control.norm());
  }
}

// Theorem 1, statement 0, for the fold at x(0) = 1: B = 0, v = 0 give [u; λ̇] = α(−1, 1)/√2,
// so λ leaves 0 upwards.
TEST(HomotopyControl, LeavesTheStartingPointWithIncreasingLambda) {
  auto p = testing::LoadProblem("fold_scalar");
  HomotopySystem hs(p.model, p.fl);
  Eigen::MatrixXd A;
  Eigen::VectorXd B;
  hs.Evaluate(Eigen::VectorXd::Constant(1, 1.0), Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1),
              &A, &B);
  const double alpha = 3;
  const HomotopyControlResult r = HomotopyControl(A, B, Eigen::VectorXd::Zero(1), alpha);
  ASSERT_EQ(r.status, KernelStatus::kOk);
  EXPECT_NEAR(r.control(0), -alpha / std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(r.control(1), alpha / std::sqrt(2.0), 1e-15);
}

}  // namespace
}  // namespace stabilis::homotopy
