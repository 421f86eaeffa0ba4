// HomotopyLaw<M> (seed 2, eq. (13)): oriented kernel vector and least-norm term from one QR.
#include "stabilis/linalg/dense.hpp"
#include "stabilis/runtime/homotopy_law.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace stabilis::runtime {
namespace {

template <int M>
void CheckRandom(std::mt19937_64& rng) {
  std::normal_distribution<double> d;
  double A[M][M + 1], B[M], v[M];
  Eigen::Matrix<double, M, M + 1> Ae;
  for (int i = 0; i < M; ++i) {
    for (int j = 0; j < M + 1; ++j) Ae(i, j) = A[i][j] = d(rng);
    B[i] = d(rng);
    v[i] = d(rng);
  }
  const double alpha = 3.5;
  HomotopyLawOutput<M> out{};
  ASSERT_EQ(HomotopyLaw<M>(A, B, v, alpha, out), kFaultNone);
  Eigen::Matrix<double, M + 1, 1> tau, w;
  for (int i = 0; i < M + 1; ++i) {
    tau(i) = out.tau[i];
    w(i) = out.w[i];
  }
  const double scale = Ae.norm();
  EXPECT_LT((Ae * tau).norm(), 1e-14 * scale);       // A τ = 0
  EXPECT_NEAR(tau.norm(), 1.0, 1e-15 * (M + 1));      // ‖τ‖ = 1
  Eigen::Matrix<double, M + 1, M + 1> stacked;
  stacked.template topRows<M>() = Ae;
  stacked.row(M) = tau.transpose();
  EXPECT_GT(stacked.determinant(), 0);                // det([A; τᵀ]) > 0
  Eigen::Matrix<double, M, 1> rhs;
  for (int i = 0; i < M; ++i) rhs(i) = v[i] - B[i];
  EXPECT_LT((Ae * w - rhs).norm(), 1e-13 * (scale * w.norm() + rhs.norm()));  // H^(r) = v
  // The non-kernel part is the least-norm solution: orthogonal to τ, equal to pinv(A)(v − B).
  const Eigen::Matrix<double, M + 1, 1> least = Ae.completeOrthogonalDecomposition().solve(rhs);
  EXPECT_LT((w - alpha * tau - least).norm(), 1e-13 * (1 + least.norm()));
}

TEST(HomotopyLaw, OrientedKernelAndLeastNormTermForRandomMatrices) {
  std::mt19937_64 rng(2024);
  for (int trial = 0; trial < 200; ++trial) {
    CheckRandom<1>(rng);
    CheckRandom<2>(rng);
    CheckRandom<3>(rng);
  }
}

TEST(HomotopyLaw, ScalarCaseHasTheClosedForm) {
  // A = [a b]: ker A is spanned by (−b, a) and det([a b; −b a]) = a² + b² > 0.
  const double A[1][2] = {{3, -4}}, B[1] = {0}, v[1] = {0};
  HomotopyLawOutput<1> out;
  ASSERT_EQ(HomotopyLaw<1>(A, B, v, 1.0, out), kFaultNone);
  EXPECT_NEAR(out.tau[0], 0.8, 1e-16);
  EXPECT_NEAR(out.tau[1], 0.6, 1e-16);
}

// Along A(s) = [cos s, sin s] the kernel direction turns smoothly through the points where
// either entry (a "left block" of A) vanishes: τ must never jump, as an unoriented null
// vector would.
TEST(HomotopyLaw, OrientationIsContinuousThroughFolds) {
  double previous[2] = {0, 0};
  for (int k = 0; k <= 4000; ++k) {
    const double s = -7.0 + 14.0 * k / 4000;
    const double A[1][2] = {{std::cos(s), std::sin(s)}}, B[1] = {0}, v[1] = {0};
    HomotopyLawOutput<1> out;
    ASSERT_EQ(HomotopyLaw<1>(A, B, v, 1.0, out), kFaultNone);
    if (k > 0) {
      EXPECT_LT(std::hypot(out.tau[0] - previous[0], out.tau[1] - previous[1]), 0.01);
    }
    previous[0] = out.tau[0];
    previous[1] = out.tau[1];
  }
}

TEST(HomotopyLaw, RankDeficientMatrixIsASingularFault) {
  const double zero[1][2] = {{0, 0}}, B[1] = {1}, v[1] = {0};
  HomotopyLawOutput<1> out{};
  out.w[0] = 42;
  EXPECT_EQ(HomotopyLaw<1>(zero, B, v, 1.0, out), kFaultSingular);
  EXPECT_EQ(out.w[0], 42);  // untouched: the caller holds its command
  const double parallel[2][3] = {{1, 2, 3}, {2, 4, 6}}, B2[2] = {0, 0}, v2[2] = {1, 1};
  HomotopyLawOutput<2> out2{};
  EXPECT_EQ(HomotopyLaw<2>(parallel, B2, v2, 1.0, out2), kFaultSingular);
}

TEST(HomotopyLaw, NonFiniteDataAreRejected) {
  const double A[1][2] = {{1, std::nan("")}}, B[1] = {0}, v[1] = {0};
  HomotopyLawOutput<1> out{};
  EXPECT_EQ(HomotopyLaw<1>(A, B, v, 1.0, out), kFaultNonFiniteInput);
}

}  // namespace
}  // namespace stabilis::runtime
