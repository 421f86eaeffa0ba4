// Tests of pole placement on hard spectra: poles repeated up to and beyond rank B, the
// Schur-method fallback with its Jordan structure, the closed-loop characteristic polynomial
// (well conditioned even where a Jordan block's poles are not), the unstable-request warning
// data, and that the eigenvector path for distinct poles is unchanged.
//
// Tolerances. With s = ‖A‖_F + ‖B‖_F ‖K‖_F the scale of the rounding errors in A − B K (a
// backward error E of size ~ε s):
//  * a semisimple pole moves by at most κ(X) ‖E‖ (Bauer–Fike);
//  * a pole of a k×k Jordan block moves by ~ (‖E‖ c^(k−1))^(1/k) with c the size of the
//    coupling in the block (≤ s): we allow 10 (ε s)^(1/k) s^(1−1/k), i.e. a relative error
//    of 10 ε^(1/k) — ~1.5e-7 for k = 2, ~6e-5 for k = 3 (measured: 0.01–0.06 of it);
//  * the characteristic polynomial coefficient of z^(n−j) is a sum of j×j principal minors, so
//    it moves by ≲ C(n, j) j ‖A_C‖^(j−1) ‖E‖: we allow 100 ε s n 2ⁿ max(1, ‖A_C‖₂)^(n−1)
//    relative to max_j |ĉ_j| — still ≲ 1e-9 on the systems below.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <limits>
#include <random>
#include <string>

#include "stabilis/design/pole_placement.hpp"

namespace stabilis::design::repeated_pole_test {
namespace {

using Cx = std::complex<double>;
constexpr double kMachineEps = std::numeric_limits<double>::epsilon();

// The 4-state, 2-input system of scipy's place_poles tests (test_real, test_complex; KNV 1985
// example 1): A, B as given there.
void ScipySystem(Eigen::MatrixXd* A, Eigen::MatrixXd* B) {
  A->resize(4, 4);
  B->resize(4, 2);
  *A << 1.380, -0.2077, 6.715, -5.676, -0.5814, -4.290, 0, 0.6750, 1.067, 4.273, -6.654, 5.893,
      0.0480, 4.273, 1.343, -2.104;
  *B << 0, 5.679, 1.136, 1.136, 0, 0, -3.146, 0;
}

void GaussianSystem(int n, int m, unsigned seed, Eigen::MatrixXd* A, Eigen::MatrixXd* B) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  *A = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return normal(rng); });
  *B = Eigen::MatrixXd::NullaryExpr(n, m, [&] { return normal(rng); });
}

Eigen::VectorXcd Poles(std::initializer_list<Cx> values) {
  Eigen::VectorXcd p(static_cast<Eigen::Index>(values.size()));
  Eigen::Index k = 0;
  for (const Cx& v : values) p(k++) = v;
  return p;
}

double RoundingScale(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& K) {
  return A.norm() + B.norm() * K.norm();
}

// Monic characteristic polynomial from roots, highest power first.
Eigen::VectorXcd MonicFromRoots(const Eigen::VectorXcd& roots) {
  Eigen::VectorXcd c = Eigen::VectorXcd::Zero(roots.size() + 1);
  c(0) = 1.0;
  for (Eigen::Index k = 0; k < roots.size(); ++k)
    for (Eigen::Index j = k + 1; j >= 1; --j) c(j) -= roots(k) * c(j - 1);
  return c;
}

// The char-poly error recomputed independently, and checked against the tolerance above.
double ExpectCharPolyClose(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                           const PolePlacementResult& r) {
  const Eigen::Index n = A.rows();
  const Eigen::MatrixXd A_C = A - B * r.K;
  const Eigen::VectorXcd c =
      MonicFromRoots(Eigen::EigenSolver<Eigen::MatrixXd>(A_C, false).eigenvalues());
  const Eigen::VectorXcd c_hat = MonicFromRoots(r.requested);
  const double error = (c - c_hat).cwiseAbs().maxCoeff() / c_hat.cwiseAbs().maxCoeff();
  const double norm_AC = Eigen::JacobiSVD<Eigen::MatrixXd>(A_C).singularValues()(0);
  const double tolerance = 100 * kMachineEps * RoundingScale(A, B, r.K) * static_cast<double>(n) *
                           std::pow(2.0, static_cast<double>(n)) *
                           std::pow(std::max(1.0, norm_AC), static_cast<double>(n - 1)) /
                           c_hat.cwiseAbs().maxCoeff();
  EXPECT_LE(error, tolerance);
  EXPECT_NEAR(r.char_poly_relative_error, error, 0.5 * error + 1e-13);
  return error;
}

// Every requested pole has an eigenvalue of A − B K within the tolerance for a Jordan block of
// size `block` (1: Bauer–Fike with κ(X)); returns the largest error relative to max(1, |λ|).
double ExpectPolesClose(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                        const PolePlacementResult& r, int block) {
  const double s = RoundingScale(A, B, r.K);
  const double tolerance =
      block == 1 ? 10 * kMachineEps * r.eigenvector_condition * s
                 : 10 * std::pow(kMachineEps * s, 1.0 / block) * std::pow(s, 1.0 - 1.0 / block);
  const Eigen::VectorXcd lambda =
      Eigen::EigenSolver<Eigen::MatrixXd>(A - B * r.K, false).eigenvalues();
  double worst = 0;
  for (Eigen::Index k = 0; k < r.requested.size(); ++k) {
    const double error = (lambda.array() - r.requested(k)).abs().minCoeff();
    EXPECT_LE(error, tolerance) << "requested " << r.requested(k);
    EXPECT_LE(std::abs(r.achieved(k) - r.requested(k)), tolerance) << "matched pole " << k;
    worst = std::max(worst, error / std::max(1.0, std::abs(r.requested(k))));
  }
  return worst;
}

const RepeatedPoleStructure* FindRepeated(const PolePlacementResult& r, Cx pole) {
  for (const RepeatedPoleStructure& p : r.repeated_poles)
    if (std::abs(p.pole - pole) == 0.0) return &p;
  return nullptr;
}

TEST(RepeatedPolePlacementTest, ScipySystemDoublePolesUpToRankBStayOnTheEigenvectorPath) {
  // Multiplicity 2 = rank B: S(−2) and S(−3) are 2-dimensional and X = [S(−2) S(−3)] is
  // nonsingular, so a diagonalisable closed loop exists and the eigenvector method finds it.
  // (scipy's test_real places (2, 2, 3, 3) on this system; both signs are checked.)
  Eigen::MatrixXd A, B;
  ScipySystem(&A, &B);
  for (const Eigen::VectorXcd& poles : {Poles({-2, -2, -3, -3}), Poles({2, 2, 3, 3})}) {
    const PolePlacementResult r = PlacePoles(A, B, poles);
    SCOPED_TRACE(r.BriefReport());
    ASSERT_TRUE(r.success);
    EXPECT_EQ(r.path, PlacementPath::kEigenvectors);
    EXPECT_TRUE(r.fallback_reason.empty());
    EXPECT_FALSE(r.defective);
    EXPECT_LT(r.eigenvector_condition, 1e3);
    ASSERT_EQ(r.repeated_poles.size(), 2u);
    for (const RepeatedPoleStructure& p : r.repeated_poles) {
      EXPECT_EQ(p.algebraic_multiplicity, 2);
      EXPECT_EQ(p.geometric_multiplicity, 2) << p.pole;
      EXPECT_EQ(p.jordan_block_sizes, (std::vector<int>{1, 1}));
    }
    ExpectPolesClose(A, B, r, 1);
    ExpectCharPolyClose(A, B, r);
    EXPECT_EQ(r.unstable_requested.size(), poles(0).real() > 0 ? 4u : 0u);
  }
}

TEST(RepeatedPolePlacementTest, ScipyTestErrorsSystemNeedsTheSchurPath) {
  // scipy's test_errors system: ẋ₁ = 7x₂, ẋ₂ = 7/3 x₄, ẋ₃ = u₁ + 3u₂, ẋ₄ = 2u₂. Multiplicity
  // 2 ≤ rank B = 2, yet the controllability indices are (3, 1), and by Rosenbrock's theorem the
  // largest closed-loop invariant factor has degree ≥ 3: no diagonalisable A − B K has the
  // spectrum (−2, −2, −3, −3). The eigenvector matrix is singular (this was the user report:
  // "eigenvector matrix is numerically singular", K = NaN); the Schur path places it.
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(4, 4), B(4, 2);
  A(0, 1) = 7;
  A(1, 3) = 7.0 / 3.0;
  B << 0, 0, 0, 0, 1, 3, 0, 2;
  const PolePlacementResult r = PlacePoles(A, B, Poles({-2, -2, -3, -3}));
  SCOPED_TRACE(r.BriefReport());
  ASSERT_TRUE(r.success);
  ASSERT_TRUE(r.K.allFinite());
  EXPECT_EQ(r.path, PlacementPath::kSchur);
  EXPECT_NE(r.fallback_reason.find("singular"), std::string::npos) << r.fallback_reason;
  EXPECT_TRUE(r.defective);
  EXPECT_TRUE(std::isinf(r.eigenvector_condition));
  ASSERT_EQ(r.repeated_poles.size(), 2u);
  int blocks = 0, largest = 1;
  for (const RepeatedPoleStructure& p : r.repeated_poles) {
    EXPECT_EQ(p.algebraic_multiplicity, 2);
    blocks += p.geometric_multiplicity;
    if (!p.jordan_block_sizes.empty()) largest = std::max(largest, p.jordan_block_sizes.front());
  }
  EXPECT_LE(blocks, 3);  // Rosenbrock: not both poles semisimple
  EXPECT_EQ(largest, 2);
  ExpectPolesClose(A, B, r, 2);
  ExpectCharPolyClose(A, B, r);
  // Distinct poles on the same system stay on the eigenvector path.
  const PolePlacementResult distinct = PlacePoles(A, B, Poles({-1, -2, -3, -4}));
  EXPECT_EQ(distinct.path, PlacementPath::kEigenvectors);
  ExpectPolesClose(A, B, distinct, 1);
}

TEST(RepeatedPolePlacementTest, ScipySystemQuadruplePoleNeedsJordanBlocks) {
  // (−2, −2, −2, −2) on the 2-input system: multiplicity 4 > rank B = 2 (scipy refuses it).
  // At most rank B = 2 Jordan blocks, so A − B K is defective.
  Eigen::MatrixXd A, B;
  ScipySystem(&A, &B);
  const PolePlacementResult r = PlacePoles(A, B, Poles({-2, -2, -2, -2}));
  SCOPED_TRACE(r.BriefReport());
  ASSERT_TRUE(r.success);
  EXPECT_EQ(r.path, PlacementPath::kSchur);
  EXPECT_NE(r.fallback_reason.find("rank(B) = 2"), std::string::npos) << r.fallback_reason;
  EXPECT_TRUE(r.defective);
  EXPECT_TRUE(std::isinf(r.eigenvector_condition));
  ASSERT_EQ(r.repeated_poles.size(), 1u);
  const RepeatedPoleStructure& p = r.repeated_poles[0];
  EXPECT_EQ(p.algebraic_multiplicity, 4);
  EXPECT_GE(p.geometric_multiplicity, 1);
  EXPECT_LE(p.geometric_multiplicity, 2);
  if (!p.jordan_block_sizes.empty()) {
    int total = 0;
    for (int size : p.jordan_block_sizes) total += size;
    EXPECT_EQ(total, 4);
  }
  const int largest = p.jordan_block_sizes.empty() ? 4 : p.jordan_block_sizes.front();
  ExpectPolesClose(A, B, r, largest);
  ExpectCharPolyClose(A, B, r);
}

TEST(RepeatedPolePlacementTest, ScipySystemTriplePoleBeyondRankB) {
  Eigen::MatrixXd A, B;
  ScipySystem(&A, &B);
  const PolePlacementResult r = PlacePoles(A, B, Poles({-2, -2, -2, -3}));
  SCOPED_TRACE(r.BriefReport());
  ASSERT_TRUE(r.success);
  EXPECT_EQ(r.path, PlacementPath::kSchur);
  const RepeatedPoleStructure* p = FindRepeated(r, -2.0);
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->algebraic_multiplicity, 3);
  EXPECT_LE(p->geometric_multiplicity, 2);
  EXPECT_TRUE(r.defective);
  ExpectPolesClose(A, B, r, p->jordan_block_sizes.empty() ? 3 : p->jordan_block_sizes.front());
  ExpectCharPolyClose(A, B, r);
}

TEST(RepeatedPolePlacementTest, SingleInputDoubleAndTriplePolesAreOneJordanBlock) {
  // Single input: every pole is non-derogatory (one Jordan block of full size), whatever the
  // method; the Schur path must produce exactly that.
  struct Case {
    int n;
    Eigen::VectorXcd poles;
    Cx repeated;
    int multiplicity;
  };
  const Case cases[] = {
      {2, Poles({-1, -1}), -1.0, 2},
      {3, Poles({-2, -2, -2}), -2.0, 3},
      {4, Poles({-1, -1, -3, -0.5}), -1.0, 2},
      {5, Poles({-1.5, -1.5, -1.5, -4, -5}), -1.5, 3},
  };
  unsigned seed = 40;
  for (const Case& c : cases) {
    Eigen::MatrixXd A, B;
    GaussianSystem(c.n, 1, seed++, &A, &B);
    const PolePlacementResult r = PlacePoles(A, B, c.poles);
    SCOPED_TRACE("n = " + std::to_string(c.n) + ": " + r.BriefReport());
    ASSERT_TRUE(r.success);
    EXPECT_EQ(r.path, PlacementPath::kSchur);
    EXPECT_TRUE(r.defective);
    EXPECT_TRUE(std::isinf(r.eigenvector_condition));
    EXPECT_EQ(r.abs_det_X, 0.0);
    const RepeatedPoleStructure* p = FindRepeated(r, c.repeated);
    ASSERT_NE(p, nullptr);
    EXPECT_EQ(p->algebraic_multiplicity, c.multiplicity);
    EXPECT_EQ(p->geometric_multiplicity, 1);
    EXPECT_EQ(p->jordan_block_sizes, std::vector<int>{c.multiplicity});
    EXPECT_GT(r.jordan_rank_tolerance, 0.0);
    ExpectPolesClose(A, B, r, c.multiplicity);
    ExpectCharPolyClose(A, B, r);
  }
}

TEST(RepeatedPolePlacementTest, DoubleIntegratorWithDoublePoleMatchesTheClosedForm) {
  // ẍ = u with poles (−1, −1): the unique K is [1 2] (s² + 2s + 1).
  Eigen::MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  const PolePlacementResult r = PlacePoles(A, B, Poles({-1, -1}));
  SCOPED_TRACE(r.BriefReport());
  ASSERT_TRUE(r.success);
  EXPECT_NEAR(r.K(0, 0), 1.0, 1e-14);
  EXPECT_NEAR(r.K(0, 1), 2.0, 1e-14);
  ASSERT_EQ(r.repeated_poles.size(), 1u);
  EXPECT_EQ(r.repeated_poles[0].geometric_multiplicity, 1);
}

TEST(RepeatedPolePlacementTest, RepeatedComplexPairBeyondRankB) {
  // One input, the pair −1 ± 2i twice (and a real pole): a 2×2 Jordan block for each of λ, λ̄.
  Eigen::MatrixXd A, B;
  GaussianSystem(5, 1, 77, &A, &B);
  const Cx lambda(-1.0, 2.0);
  const PolePlacementResult r =
      PlacePoles(A, B, Poles({lambda, std::conj(lambda), -3.0, lambda, std::conj(lambda)}));
  SCOPED_TRACE(r.BriefReport());
  ASSERT_TRUE(r.success);
  EXPECT_EQ(r.path, PlacementPath::kSchur);
  const RepeatedPoleStructure* p = FindRepeated(r, lambda);
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->algebraic_multiplicity, 2);
  EXPECT_EQ(p->geometric_multiplicity, 1);
  EXPECT_EQ(p->jordan_block_sizes, std::vector<int>{2});
  EXPECT_TRUE(r.defective);
  ExpectPolesClose(A, B, r, 2);
  ExpectCharPolyClose(A, B, r);
}

TEST(RepeatedPolePlacementTest, RepeatedComplexPairUpToRankBIsSemisimple) {
  Eigen::MatrixXd A, B;
  GaussianSystem(6, 2, 9, &A, &B);
  const Cx lambda(-1.0, 2.0);
  const PolePlacementResult r =
      PlacePoles(A, B, Poles({lambda, std::conj(lambda), lambda, std::conj(lambda), -3, -4}));
  SCOPED_TRACE(r.BriefReport());
  ASSERT_TRUE(r.success);
  EXPECT_EQ(r.path, PlacementPath::kEigenvectors);
  EXPECT_FALSE(r.defective);
  const RepeatedPoleStructure* p = FindRepeated(r, lambda);
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->geometric_multiplicity, 2);
  ExpectPolesClose(A, B, r, 1);
  ExpectCharPolyClose(A, B, r);
}

TEST(RepeatedPolePlacementTest, MixedRealAndComplexOnTheSchurPath) {
  // Three inputs of rank two, a real pole three times and a pair: the real pole forces the
  // Schur path, which must also place the pair and the pair-into-real-block cases.
  Eigen::MatrixXd A, B;
  GaussianSystem(7, 3, 5, &A, &B);
  B.col(2) = B.col(0) - 2 * B.col(1);
  const Cx mu(-0.5, 1.5);
  const PolePlacementResult r = PlacePoles(A, B, Poles({-1, -1, -1, mu, std::conj(mu), -2, -6}));
  SCOPED_TRACE(r.BriefReport());
  ASSERT_TRUE(r.success);
  EXPECT_EQ(r.path, PlacementPath::kSchur);
  const RepeatedPoleStructure* p = FindRepeated(r, -1.0);
  ASSERT_NE(p, nullptr);
  EXPECT_LE(p->geometric_multiplicity, 2);
  ExpectPolesClose(A, B, r, 3);
  ExpectCharPolyClose(A, B, r);
}

TEST(RepeatedPolePlacementTest, SchurPathKeepsARequestedUncontrollableMode) {
  // An uncontrollable mode at 0.7 that is requested, and a double pole on one input.
  Eigen::MatrixXd A, B;
  GaussianSystem(4, 1, 11, &A, &B);
  A.row(2).setZero();
  A.col(2).setZero();
  A(2, 2) = 0.7;
  B(2, 0) = 0;
  const Eigen::MatrixXd T =
      Eigen::HouseholderQR<Eigen::MatrixXd>(Eigen::MatrixXd::Random(4, 4)).householderQ();
  A = T * A * T.transpose();
  B = T * B;
  const PolePlacementResult r = PlacePoles(A, B, Poles({-1, -1, 0.7, -3}));
  SCOPED_TRACE(r.BriefReport());
  ASSERT_TRUE(r.success);
  EXPECT_EQ(r.path, PlacementPath::kSchur);
  ExpectPolesClose(A, B, r, 2);
  ExpectCharPolyClose(A, B, r);
  ASSERT_EQ(r.unstable_requested.size(), 1u);
  EXPECT_EQ(r.unstable_requested[0], Cx(0.7, 0.0));
}

TEST(RepeatedPolePlacementTest, UnstableRequestIsListed) {
  Eigen::MatrixXd A, B;
  ScipySystem(&A, &B);
  const PolePlacementResult r = PlacePoles(A, B, Poles({Cx(0.0, 1.0), Cx(0.0, -1.0), -1.0, 2.0}));
  ASSERT_TRUE(r.success);
  ASSERT_EQ(r.unstable_requested.size(), 3u);  // Re = 0 counts: not asymptotically stable
  EXPECT_TRUE(PlacePoles(A, B, Poles({-1, -2, -3, -4})).unstable_requested.empty());
}

// Regression values: K from the eigenvector path as it was before the Schur fallback existed
// (commit 5bb9646), printed with 17 digits. Distinct poles never take the new code.
TEST(RepeatedPolePlacementTest, DistinctPolePathIsUnchanged) {
  Eigen::MatrixXd A, B;
  ScipySystem(&A, &B);
  const PolePlacementResult r = PlacePoles(A, B, Poles({-1, -2, -3, -4}));
  Eigen::MatrixXd K_before(2, 4);
  K_before << 0.31669560431726657, -0.3225252043992487, -1.275850718736923, 1.0983795834975465,
      0.40890373730153678, -0.14812810057623199, 1.1345264002583375, -0.82027278893734035;
  EXPECT_EQ(r.path, PlacementPath::kEigenvectors);
  EXPECT_TRUE(r.repeated_poles.empty());
  EXPECT_FALSE(r.defective);
  EXPECT_LE((r.K - K_before).norm(), 1e-12 * K_before.norm()) << r.K;
}

}  // namespace
}  // namespace stabilis::design::repeated_pole_test
