// Tests of the controllability warning data: the nearly-uncontrollable flag (distance to
// uncontrollability below √u‖[A B]‖_F) and the exact zeros of the uncontrollable block.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <limits>
#include <string>

#include "stabilis/analysis/controllability.hpp"
#include "stabilis/linalg/dense.hpp"

namespace stabilis::analysis::controllability_warnings_test {
namespace {

// A random orthogonal Q (QR of a fixed matrix): hides structure from the sparsity.
Eigen::MatrixXd FixedRotation(int n) {
  Eigen::MatrixXd M(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) M(i, j) = std::sin(1.0 + 3.0 * i + 7.0 * j * j);
  return Eigen::HouseholderQR<Eigen::MatrixXd>(M).householderQ();
}

TEST(ControllabilityWarningsTest, WeakInputCouplingIsFlaggedNearlyUncontrollable) {
  // Two stable modes, the second driven through 1e-10: controllable for the staircase
  // (tolerance ~1e-15) but a perturbation of size ~1e-10 makes it uncontrollable.
  Eigen::MatrixXd A(2, 2), B(2, 1);
  A << -1, 0, 0, -2;
  B << 1, 1e-10;
  const ControllabilityReport r = AnalyzeControllability(A, B);
  EXPECT_TRUE(r.controllable);
  EXPECT_TRUE(r.nearly_uncontrollable);
  EXPECT_EQ(r.distance_measure, DistanceMeasure::kPbhDistanceEstimate);
  const double pair_norm = std::hypot(A.norm(), B.norm());
  EXPECT_DOUBLE_EQ(r.distance_threshold,
                   std::sqrt(0.5 * std::numeric_limits<double>::epsilon()) * pair_norm);
  EXPECT_LE(r.distance_to_uncontrollability, 1e-10);  // σ_min([A + 2I, B]) ≤ |b₂|
  EXPECT_GT(r.distance_to_uncontrollability, 0.0);
  EXPECT_NE(r.Summary().find("nearly uncontrollable"), std::string::npos) << r.Summary();
  EXPECT_STREQ(ToString(r.distance_measure), "pbh_distance_estimate");
}

TEST(ControllabilityWarningsTest, WellControllablePairIsNotFlagged) {
  Eigen::MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, -2, -3;
  B << 0, 1;
  const ControllabilityReport r = AnalyzeControllability(A, B);
  EXPECT_TRUE(r.controllable);
  EXPECT_FALSE(r.nearly_uncontrollable);
  EXPECT_GT(r.distance_to_uncontrollability, 0.1);
  EXPECT_EQ(r.Summary().find("nearly uncontrollable"), std::string::npos);
}

TEST(ControllabilityWarningsTest, UncontrollablePairIsNotFlaggedAsNearly) {
  Eigen::MatrixXd A(2, 2), B(2, 1);
  A << -1, 0, 0, -2;
  B << 1, 0;
  const ControllabilityReport r = AnalyzeControllability(A, B);
  EXPECT_FALSE(r.controllable);
  EXPECT_FALSE(r.nearly_uncontrollable);  // the verdict already says more
}

TEST(ControllabilityWarningsTest, ZeroUncontrollableModesAreExactZeros) {
  // ẋ₁ = x₂ + x₃, ẋ₂ = u, ẋ₃ = 0, ẋ₄ = 0 (two undriven constant states, one feeding the driven
  // part), in rotated coordinates: the uncontrollable block is exactly zero, and the rotations
  // leave rounding-level entries in it. The reported modes must be exact zeros.
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(4, 4), B = Eigen::MatrixXd::Zero(4, 1);
  A(0, 1) = 1;
  A(0, 2) = 1;
  B(1, 0) = 1;
  const Eigen::MatrixXd Q = FixedRotation(4);
  A = Q * A * Q.transpose();
  B = Q * B;
  const StaircaseForm s = ComputeStaircaseForm(A, B);
  ASSERT_EQ(s.controllable_dimension, 2);
  ASSERT_EQ(s.uncontrollable_eigenvalues.size(), 2);
  for (Eigen::Index i = 0; i < 2; ++i) {
    EXPECT_EQ(s.uncontrollable_eigenvalues(i).real(), 0.0);
    EXPECT_EQ(s.uncontrollable_eigenvalues(i).imag(), 0.0);
    EXPECT_FALSE(std::signbit(s.uncontrollable_eigenvalues(i).real()));
  }
  EXPECT_TRUE((s.A_tilde.bottomRightCorner(2, 2).array() == 0.0).all()) << s.A_tilde;
  EXPECT_LE(s.discarded_norm, 4 * s.tolerance);
  // Still a similarity up to the recorded backward error.
  EXPECT_LE((s.Q.transpose() * A * s.Q - s.A_tilde).norm(), s.discarded_norm + 1e-14);
  const ControllabilityReport r = AnalyzeControllability(A, B);
  EXPECT_NE(r.Summary().find("uncontrollable modes: 0, 0\n"), std::string::npos) << r.Summary();
}

TEST(ControllabilityWarningsTest, NonZeroUncontrollableModesAreKept) {
  // A genuine uncontrollable mode at 1e-9 (far above the tolerance) is not rounded to zero.
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3, 3), B = Eigen::MatrixXd::Zero(3, 1);
  A(0, 1) = 1;
  A(2, 2) = 1e-9;
  B(1, 0) = 1;
  const Eigen::MatrixXd Q = FixedRotation(3);
  const StaircaseForm s = ComputeStaircaseForm(Q * A * Q.transpose(), Q * B);
  ASSERT_EQ(s.uncontrollable_eigenvalues.size(), 1);
  EXPECT_NEAR(s.uncontrollable_eigenvalues(0).real(), 1e-9, 1e-15);
}

}  // namespace
}  // namespace stabilis::analysis::controllability_warnings_test
