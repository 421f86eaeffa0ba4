// Tests of the pieces behind the Schur-method fallback: the rank-based Jordan structure on
// matrices whose structure is known exactly (including the [2, 2] / [3, 1] case that the first
// rank cannot tell apart), and the failure status of the Schur placement itself.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <vector>

#include "stabilis/design/internal/jordan_structure.hpp"
#include "stabilis/design/internal/schur_placement.hpp"
#include "stabilis/linalg/dense.hpp"

namespace stabilis::design::internal::schur_internal_test {
namespace {

// diag of Jordan blocks J_k(λ) (real λ), hidden by a fixed orthogonal similarity.
Eigen::MatrixXd JordanMatrix(const std::vector<int>& sizes, double lambda, double coupling) {
  int n = 0;
  for (int s : sizes) n += s;
  Eigen::MatrixXd J = lambda * Eigen::MatrixXd::Identity(n, n);
  int start = 0;
  for (int s : sizes) {
    for (int i = 0; i + 1 < s; ++i) J(start + i, start + i + 1) = coupling;
    start += s;
  }
  Eigen::MatrixXd M(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) M(i, j) = std::cos(2.0 + 5.0 * i - 3.0 * j * j);
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(M).householderQ();
  return Q * J * Q.transpose();
}

TEST(JordanStructureTest, BlockSizesFromRanksOfPowers) {
  struct Case {
    std::vector<int> sizes;
    int geometric;
  };
  const Case cases[] = {{{1, 1, 1}, 3}, {{3}, 1},    {{2, 1}, 2},
                        {{2, 2}, 2},    {{3, 1}, 2}, {{2, 2, 1}, 3}};
  for (const Case& c : cases) {
    int n = 0;
    for (int s : c.sizes) n += s;
    const Eigen::MatrixXd M = JordanMatrix(c.sizes, -1.5, 0.8);
    const double tolerance = std::sqrt(2.2e-16) * M.norm();
    const JordanStructure j = MeasureJordanStructure(M, -1.5, n, tolerance);
    EXPECT_EQ(j.geometric_multiplicity, c.geometric);
    EXPECT_EQ(j.block_sizes, c.sizes);
  }
}

TEST(JordanStructureTest, ComplexEigenvalueOfARealMatrix) {
  // [C I; 0 C] with C = [a b; −b a]: a ± ib each with one 2×2 Jordan block.
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(4, 4);
  const Eigen::Matrix2d C = (Eigen::Matrix2d() << -1, 2, -2, -1).finished();
  M.topLeftCorner(2, 2) = C;
  M.bottomRightCorner(2, 2) = C;
  M.topRightCorner(2, 2) = Eigen::Matrix2d::Identity();
  const JordanStructure j = MeasureJordanStructure(M, {-1.0, 2.0}, 2, 1e-8);
  EXPECT_EQ(j.geometric_multiplicity, 1);
  EXPECT_EQ(j.block_sizes, std::vector<int>{2});
}

TEST(SchurPlacementTest, UncontrollableModeWithoutAPoleOfItsKindIsAFailureStatus) {
  // A real uncontrollable mode 0.7 but only a conjugate pair requested: reported, not thrown.
  Eigen::MatrixXd A(2, 2), B(2, 1);
  A << -1, 0, 0, 0.7;
  B << 1, 0;
  const SchurPlacement r = SchurPlacePoles(A, B, {}, {std::complex<double>(-1, 1)}, 1e-10);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.K.size(), 0);
  EXPECT_NE(r.message.find("uncontrollable mode 0.7"), std::string::npos) << r.message;
}

TEST(SchurPlacementTest, PlacesAPairOnTwoRealOpenLoopEigenvalues) {
  // The lone-real case: two real open-loop eigenvalues must take one conjugate pair.
  Eigen::MatrixXd A(2, 2), B(2, 1);
  A << 1, 0.5, 0, 2;
  B << 0.3, 1;
  const std::complex<double> lambda(-1, 3);
  const SchurPlacement r = SchurPlacePoles(A, B, {}, {lambda}, 1e-10);
  ASSERT_TRUE(r.success) << r.message;
  const Eigen::MatrixXd A_C = A - B * r.K;
  EXPECT_NEAR(A_C.trace(), 2 * lambda.real(), 1e-12);
  EXPECT_NEAR(A_C.determinant(), std::norm(lambda), 1e-12);
}

}  // namespace
}  // namespace stabilis::design::internal::schur_internal_test
