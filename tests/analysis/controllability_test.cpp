#include "stabilis/analysis/controllability.hpp"
#include "stabilis/linalg/dense.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "stabilis/model/error.hpp"

namespace stabilis::analysis {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

Eigen::MatrixXd RandomMatrix(int rows, int cols, std::mt19937& rng) {
  std::normal_distribution<double> normal;
  Eigen::MatrixXd M(rows, cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) M(i, j) = normal(rng);
  return M;
}

Eigen::MatrixXd RandomOrthogonal(int n, std::mt19937& rng) {
  return Eigen::HouseholderQR<Eigen::MatrixXd>(RandomMatrix(n, n, rng)).householderQ();
}

// Fuel cell input matrix (Rubio 2018 sec. 5.1, A = 0), from the physical constants.
Eigen::MatrixXd FuelCellB() {
  const double Rm = 8.3144, Tm = 353, VA = 6.495, VC = 12.96, Nm = 35, Fm = 96485, Ac = 136.7;
  const double Kr = Nm / (4 * Fm);
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(3, 3);
  B(0, 0) = Rm * Tm / VA;
  B(0, 2) = -Rm * Tm / VA * 2 * Kr * Ac;
  B(1, 1) = Rm * Tm / VC;
  B(1, 2) = -Rm * Tm / VC * Kr * Ac;
  B(2, 2) = Rm * Tm / VC * 2 * Kr * Ac;
  return B;
}

// Cylindrical manipulator linearisation (Rubio 2018 sec. 5.2): three double integrators.
struct Manipulator {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(6, 6);
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(6, 3);
  Manipulator() {
    const double J13 = 0.04624 + 0.02545 + 0.03616, m2 = 0.34, m3 = 0.34;
    A(0, 1) = A(2, 3) = A(4, 5) = 1;
    B(1, 0) = 1 / J13;
    B(3, 1) = 1 / (m2 + 4 * m3);
    B(5, 2) = 1 / m3;
  }
};

// The invariants of the staircase form, whatever the pair: Q orthogonal, the form is Qᵀ(A, B)Q
// up to the discarded entries, the zero pattern is exact, every sub-diagonal block has full row
// rank above the tolerance, and the indices are the conjugate partition of the block sizes.
void ExpectValidStaircase(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const StaircaseForm& f) {
  const int n = static_cast<int>(A.rows());
  const double scale = std::hypot(A.norm(), B.norm());
  const double roundoff = 50 * n * kEps * scale;
  ASSERT_EQ(f.Q.rows(), n);
  ASSERT_EQ(f.Q.cols(), n);
  EXPECT_LE((f.Q.transpose() * f.Q - Eigen::MatrixXd::Identity(n, n)).norm(), 50 * n * kEps);
  const double residual = std::hypot((f.Q.transpose() * A * f.Q - f.A_tilde).norm(),
                                     (f.Q.transpose() * B - f.B_tilde).norm());
  EXPECT_LE(residual, f.discarded_norm + roundoff);
  EXPECT_LE(f.largest_discarded_singular_value, f.tolerance);
  EXPECT_GT(f.tolerance, 0);

  // Block sizes: positive, non-increasing, summing to n_c; indices are their conjugate.
  int sum = 0;
  for (std::size_t j = 0; j < f.block_sizes.size(); ++j) {
    EXPECT_GT(f.block_sizes[j], 0);
    if (j > 0) {
      EXPECT_LE(f.block_sizes[j], f.block_sizes[j - 1]);
    }
    sum += f.block_sizes[j];
  }
  EXPECT_EQ(sum, f.controllable_dimension);
  int index_sum = 0;
  for (std::size_t i = 0; i < f.controllability_indices.size(); ++i) {
    const int expected = static_cast<int>(std::count_if(f.block_sizes.begin(), f.block_sizes.end(),
                                                        [i](int r) { return r >= static_cast<int>(i) + 1; }));
    EXPECT_EQ(f.controllability_indices[i], expected);
    index_sum += f.controllability_indices[i];
  }
  EXPECT_EQ(index_sum, f.controllable_dimension);
  EXPECT_EQ(f.controllability_indices.size(), f.block_sizes.empty() ? 0u : static_cast<std::size_t>(f.block_sizes[0]));

  // Zero pattern: B_tilde below r_1, A_tilde below each sub-diagonal block, A_uc decoupled.
  const int r1 = f.block_sizes.empty() ? 0 : f.block_sizes[0];
  EXPECT_TRUE((f.B_tilde.bottomRows(n - r1).array() == 0).all());
  int start = 0;
  for (std::size_t j = 0; j < f.block_sizes.size(); ++j) {
    const int r = f.block_sizes[j];
    const int next = j + 1 < f.block_sizes.size() ? f.block_sizes[j + 1] : 0;
    const int below = start + r + next;
    if (below < n) {
      EXPECT_TRUE((f.A_tilde.block(below, start, n - below, r).array() == 0).all()) << j;
    }
    // Full row rank of the block the next step compressed (B_1 for j = 0 is checked via r_1).
    if (next > 0) {
      const Eigen::MatrixXd sub = f.A_tilde.block(start + r, start, next, r);
      const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(sub).singularValues();
      EXPECT_GT(sv(next - 1), f.tolerance) << "sub-diagonal block " << j;
    }
    start += r;
  }
  if (r1 > 0) {
    const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(f.B_tilde.topRows(r1)).singularValues();
    EXPECT_GT(sv(r1 - 1), f.tolerance);
  }
  EXPECT_EQ(f.uncontrollable_eigenvalues.size(), n - f.controllable_dimension);
}

TEST(ControllabilityTest, UncontrollableModeIsFoundByAllThreeTests) {
  // ẋ1 = −x1 + x2 + u, ẋ2 = −2 x2: the input never reaches x2; the mode −2 is uncontrollable.
  Eigen::MatrixXd A(2, 2), B(2, 1);
  A << -1, 1, 0, -2;
  B << 1, 0;
  const ControllabilityReport r = AnalyzeControllability(A, B);
  EXPECT_EQ(r.kalman.rank, 1);
  EXPECT_EQ(r.staircase.controllable_dimension, 1);
  EXPECT_FALSE(r.controllable);
  EXPECT_FALSE(r.tests_disagree);
  ExpectValidStaircase(A, B, r.staircase);
  ASSERT_EQ(r.staircase.uncontrollable_eigenvalues.size(), 1);
  EXPECT_NEAR(std::abs(r.staircase.uncontrollable_eigenvalues(0) - (-2.0)), 0, 10 * kEps * A.norm());
  // PBH: [A + 2I, B] loses rank exactly.
  EXPECT_LE(r.pbh.margin, 10 * kEps * A.norm());
  EXPECT_NEAR(std::abs(r.pbh.worst_eigenvalue - (-2.0)), 0, 10 * kEps * A.norm());
  EXPECT_LE(r.pbh.distance_estimate, r.pbh.margin);
  EXPECT_NE(r.Summary().find("controllable: NO"), std::string::npos) << r.Summary();
  EXPECT_NE(r.Summary().find("uncontrollable modes: -2"), std::string::npos) << r.Summary();
}

TEST(ControllabilityTest, HiddenUncontrollableSubsystemInRotatedCoordinates) {
  // (A, B) = T ([A11 A12; 0 A22], [B1; 0]) Tᵀ with (A11, B1) controllable (random, n_c = 4) and
  // T a random orthogonal matrix: n_c = 4 and the uncontrollable modes are eig(A22).
  std::mt19937 rng(2026);
  const int nc = 4, nu = 3, m = 2, n = nc + nu;
  Eigen::MatrixXd Ab = RandomMatrix(n, n, rng);
  Ab.bottomLeftCorner(nu, nc).setZero();
  Eigen::MatrixXd Bb = Eigen::MatrixXd::Zero(n, m);
  Bb.topRows(nc) = RandomMatrix(nc, m, rng);
  const Eigen::MatrixXd T = RandomOrthogonal(n, rng);
  const Eigen::MatrixXd A = T * Ab * T.transpose(), B = T * Bb;

  const ControllabilityReport r = AnalyzeControllability(A, B);
  EXPECT_EQ(r.staircase.controllable_dimension, nc);
  EXPECT_EQ(r.kalman.rank, nc);
  EXPECT_FALSE(r.controllable);
  ExpectValidStaircase(A, B, r.staircase);
  EXPECT_EQ(r.staircase.block_sizes, (std::vector<int>{2, 2}));

  // Uncontrollable modes equal eig(A22) (compared as sorted spectra; tolerance scaled by ‖A‖
  // and a generous eigenvalue condition number for a random 3×3 block).
  const Eigen::VectorXcd expected = ComputeSpectrum(Ab.bottomRightCorner(nu, nu)).Eigenvalues();
  const Eigen::VectorXcd& found = r.staircase.uncontrollable_eigenvalues;
  ASSERT_EQ(found.size(), nu);
  for (int i = 0; i < nu; ++i) EXPECT_LE(std::abs(found(i) - expected(i)), 1e4 * kEps * A.norm()) << i;
  // PBH margin vanishes (up to roundoff) at an uncontrollable eigenvalue.
  EXPECT_LE(r.pbh.margin, 1e3 * kEps * A.norm());
}

TEST(ControllabilityTest, NearlyUncontrollablePairKalmanFailsStaircaseDoesNot) {
  // Two stiff modes at 1000 and 1001, input weight ε = 1e-11 on the second. The pair is
  // controllable at distance ≈ ε/√2, an order above the staircase tolerance
  // max(n,m)·eps·‖[A B]‖_F ≈ 6e-13; but ℂ = [B AB] has σ_min/σ_max ≈ ε/‖A‖² ≈ 1e-17, below the
  // Kalman threshold max(n, nm)·eps ≈ 4.4e-16 (and below its roundoff): Kalman says rank 1.
  const double epsilon = 1e-11;
  Eigen::MatrixXd A(2, 2), B(2, 1);
  A << 1000, 0, 0, 1001;
  B << 1, epsilon;
  const ControllabilityReport r = AnalyzeControllability(A, B);
  EXPECT_EQ(r.kalman.rank, 1);
  EXPECT_EQ(r.staircase.controllable_dimension, 2);
  EXPECT_TRUE(r.controllable);
  EXPECT_TRUE(r.tests_disagree);
  ExpectValidStaircase(A, B, r.staircase);
  EXPECT_EQ(r.staircase.controllability_indices, (std::vector<int>{2}));
  // The staircase decision has a margin: the kept singular value is well above the tolerance.
  EXPECT_GT(r.staircase.smallest_retained_singular_value, 10 * r.staircase.tolerance);
  // PBH: the margin is of the order of ε (σ_min([A − 1001 I, B]) ≈ ε/√2) and bounds d from above.
  EXPECT_GT(r.pbh.margin, 0.1 * epsilon);
  EXPECT_LT(r.pbh.margin, 10 * epsilon);
  EXPECT_NEAR(r.pbh.worst_eigenvalue.real(), 1001, 1e-9);
  const std::string summary = r.Summary();
  EXPECT_NE(summary.find("disagree"), std::string::npos) << summary;
  EXPECT_NE(summary.find("controllable: yes"), std::string::npos) << summary;
}

TEST(ControllabilityTest, VandermondeKalmanMatrixLosesRankStaircaseKeepsIt) {
  // Paige's classic: A = diag(−1, …, −15), B = ones. ℂ is a column-scaled Vandermonde matrix
  // (σ_min/σ_max below eps), so the Kalman rank drops well below n; the pair is nevertheless
  // far from uncontrollable (PBH margin ≈ 0.47 on data of norm ≈ 35).
  const int n = 15;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) A(i, i) = -(i + 1);
  const Eigen::MatrixXd B = Eigen::MatrixXd::Ones(n, 1);
  const ControllabilityReport r = AnalyzeControllability(A, B);
  EXPECT_LT(r.kalman.rank, n);
  EXPECT_EQ(r.staircase.controllable_dimension, n);
  EXPECT_TRUE(r.controllable);
  EXPECT_TRUE(r.tests_disagree);
  ExpectValidStaircase(A, B, r.staircase);
  EXPECT_EQ(r.staircase.controllability_indices, (std::vector<int>{n}));
  EXPECT_GT(r.pbh.margin, 0.1);
  EXPECT_GT(r.staircase.smallest_retained_singular_value, 1e10 * r.staircase.tolerance);
}

TEST(ControllabilityTest, MimoIndicesSurviveSimilarityInputChangeAndFeedback) {
  // Brunovsky form with chains of length 3, 2, 1 (κ = [3, 2, 1], block sizes [3, 2, 1]); the
  // indices are invariant under x → Tx, u → Gu and state feedback A → A + BF.
  const int n = 6, m = 3;
  Eigen::MatrixXd Ab = Eigen::MatrixXd::Zero(n, n), Bb = Eigen::MatrixXd::Zero(n, m);
  Ab(0, 1) = Ab(1, 2) = 1;  // chain 1: x0 ← x1 ← x2 ← u0
  Ab(3, 4) = 1;             // chain 2: x3 ← x4 ← u1
  Bb(2, 0) = 1;
  Bb(4, 1) = 1;
  Bb(5, 2) = 1;             // chain 3: x5 ← u2
  std::mt19937 rng(5);
  const Eigen::MatrixXd F = RandomMatrix(m, n, rng);
  const Eigen::MatrixXd G = RandomMatrix(m, m, rng) + 3 * Eigen::MatrixXd::Identity(m, m);
  const Eigen::MatrixXd T = RandomMatrix(n, n, rng) + 4 * Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd Tinv = T.inverse();
  const Eigen::MatrixXd A = T * (Ab + Bb * F) * Tinv, B = T * Bb * G;

  const ControllabilityReport r = AnalyzeControllability(A, B);
  EXPECT_TRUE(r.controllable);
  EXPECT_EQ(r.kalman.rank, n);
  EXPECT_FALSE(r.tests_disagree);
  EXPECT_EQ(r.staircase.block_sizes, (std::vector<int>{3, 2, 1}));
  EXPECT_EQ(r.staircase.controllability_indices, (std::vector<int>{3, 2, 1}));
  ExpectValidStaircase(A, B, r.staircase);

  // A redundant input (u3 = u1 + u2) adds no index: rank B = 3 still gives three indices.
  Eigen::MatrixXd B4(n, m + 1);
  B4 << B, B.col(0) + B.col(1);
  const StaircaseForm f4 = ComputeStaircaseForm(A, B4);
  EXPECT_EQ(f4.controllability_indices, (std::vector<int>{3, 2, 1}));
  ExpectValidStaircase(A, B4, f4);
}

TEST(ControllabilityTest, FuelCellHasRankThree) {
  // Rubio 2018 sec. 5.1.1: A = 0, so ℂ = [B 0 0] and rank ℂ = rank B = 3.
  const Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3, 3), B = FuelCellB();
  EXPECT_NEAR(B(0, 0), 451.88, 0.01);
  EXPECT_NEAR(B(0, 2), -11.2, 0.01);
  EXPECT_NEAR(B(1, 2), -2.8075, 1e-4);
  EXPECT_NEAR(B(2, 2), 5.615, 1e-3);
  const ControllabilityReport r = AnalyzeControllability(A, B);
  EXPECT_EQ(r.kalman.rank, 3);
  EXPECT_EQ(r.staircase.controllable_dimension, 3);
  EXPECT_EQ(r.staircase.block_sizes, (std::vector<int>{3}));
  EXPECT_EQ(r.staircase.controllability_indices, (std::vector<int>{1, 1, 1}));
  EXPECT_TRUE(r.controllable);
  EXPECT_FALSE(r.tests_disagree);
  ExpectValidStaircase(A, B, r.staircase);
  // Only eigenvalue 0: the margin is σ_min(B), and for A = 0 it is the exact distance, since
  // σ_min([−λI, B])² = |λ|² + σ_min(B)² — refinement cannot go lower.
  const double smin_B = Eigen::JacobiSVD<Eigen::MatrixXd>(B).singularValues()(2);
  EXPECT_NEAR(r.pbh.margin, smin_B, 1e-12 * B.norm());
  EXPECT_EQ(r.pbh.worst_eigenvalue, std::complex<double>(0, 0));
  EXPECT_GE(r.pbh.distance_estimate, smin_B * (1 - 1e-12));
  // ℂ = [B 0 0] has exactly the singular values of B.
  const Eigen::VectorXd sv_B = Eigen::JacobiSVD<Eigen::MatrixXd>(B).singularValues();
  ASSERT_EQ(r.kalman.singular_values.size(), 3);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r.kalman.singular_values(i), sv_B(i), 1e-13 * sv_B(0)) << i;
}

TEST(ControllabilityTest, ManipulatorHasRankSixAndIndicesTwoTwoTwo) {
  // Rubio 2018 sec. 5.2.1: rank ℂ = 6; each input drives a double integrator.
  const Manipulator p;
  const ControllabilityReport r = AnalyzeControllability(p.A, p.B);
  EXPECT_EQ(r.kalman.rank, 6);
  EXPECT_EQ(r.staircase.controllable_dimension, 6);
  EXPECT_EQ(r.staircase.block_sizes, (std::vector<int>{3, 3}));
  EXPECT_EQ(r.staircase.controllability_indices, (std::vector<int>{2, 2, 2}));
  EXPECT_TRUE(r.controllable);
  EXPECT_FALSE(r.tests_disagree);
  ExpectValidStaircase(p.A, p.B, r.staircase);
  // At λ = 0 each row of [A B] has one non-zero entry in its own column, so the singular values
  // are {1, 1, 1, 1/J13, 1/(m2+4m3), 1/m3} and the margin is 1/(m2 + 4 m3) = 1/1.7.
  EXPECT_NEAR(r.pbh.margin, 1 / 1.7, 1e-14);
  EXPECT_EQ(r.pbh.worst_eigenvalue, std::complex<double>(0, 0));
  EXPECT_NE(r.Summary().find("controllability indices [2, 2, 2]"), std::string::npos) << r.Summary();
}

TEST(ControllabilityTest, DistanceRefinementImprovesOnEigenvaluesAndMatchesGrid) {
  // For the manipulator the PBH function is smallest away from the eigenvalue 0: for the chain
  // [−λ 1 0; 0 −λ b] with b = 1/1.7 it dips below b near λ ≈ ±0.38.
  const Manipulator p;
  const PbhMargin pbh = ComputePbhMargin(p.A, p.B);
  ASSERT_TRUE(pbh.refined);
  EXPECT_LT(pbh.distance_estimate, pbh.margin - 0.01);
  EXPECT_NEAR(pbh.distance_estimate, PbhSmallestSingularValue(p.A, p.B, pbh.distance_minimizer), 1e-15);
  // A brute-force grid over the box of admissible minimisers finds nothing clearly lower.
  double grid_min = std::numeric_limits<double>::infinity();
  for (int i = -100; i <= 100; ++i) {
    for (int j = 0; j <= 40; ++j) {
      grid_min = std::min(grid_min, PbhSmallestSingularValue(p.A, p.B, {0.02 * i, 0.02 * j}));
    }
  }
  EXPECT_LE(pbh.distance_estimate, grid_min + 1e-9);

  ControllabilityOptions no_refine;
  no_refine.refine_distance = false;
  const PbhMargin plain = ComputePbhMargin(p.A, p.B, no_refine);
  EXPECT_FALSE(plain.refined);
  EXPECT_EQ(plain.distance_estimate, plain.margin);
  EXPECT_EQ(plain.margin, pbh.margin);
}

TEST(ControllabilityTest, VerdictsAreInvariantUnderScalingOfTheData) {
  // Every tolerance is relative to the data, so (sA, sB) gets the same answers for any s > 0.
  const Manipulator p;
  for (double s : {1e-9, 1e-3, 1.0, 1e4, 1e10}) {
    const ControllabilityReport r = AnalyzeControllability(s * p.A, s * p.B);
    EXPECT_EQ(r.kalman.rank, 6) << s;
    EXPECT_EQ(r.staircase.controllability_indices, (std::vector<int>{2, 2, 2})) << s;
    EXPECT_NEAR(r.pbh.margin / s, 1 / 1.7, 1e-12) << s;
  }
  Eigen::MatrixXd A(2, 2), B(2, 1);
  A << -1, 1, 0, -2;
  B << 1, 0;
  for (double s : {1e-9, 1e9}) {
    EXPECT_EQ(AnalyzeControllability(s * A, s * B).staircase.controllable_dimension, 1) << s;
  }
}

TEST(ControllabilityTest, UserToleranceTurnsNearlyUncontrollableIntoUncontrollable) {
  // With ρ = 1e-6 the ε = 1e-11 coupling is below the threshold: the staircase drops it, the
  // form is exact for data within discarded_norm ≤ tolerance, and mode 1001 is reported.
  Eigen::MatrixXd A(2, 2), B(2, 1);
  A << 1000, 0, 0, 1001;
  B << 1, 1e-11;
  ControllabilityOptions options;
  options.rank_tolerance = 1e-6;
  const ControllabilityReport r = AnalyzeControllability(A, B, options);
  EXPECT_EQ(r.staircase.controllable_dimension, 1);
  EXPECT_FALSE(r.controllable);
  EXPECT_NEAR(r.staircase.tolerance, 1e-6 * std::hypot(A.norm(), B.norm()), 1e-18);
  EXPECT_LE(r.staircase.discarded_norm, r.staircase.tolerance);
  EXPECT_GT(r.staircase.discarded_norm, 0);
  ExpectValidStaircase(A, B, r.staircase);
  ASSERT_EQ(r.staircase.uncontrollable_eigenvalues.size(), 1);
  EXPECT_NEAR(r.staircase.uncontrollable_eigenvalues(0).real(), 1001, 1e-6);
  EXPECT_EQ(r.kalman.rank, 1);
  EXPECT_NEAR(r.kalman.tolerance, 1e-6 * r.kalman.singular_values(0), 1e-18);
}

TEST(ControllabilityTest, OptionsValidation) {
  ControllabilityOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error));
  EXPECT_TRUE(options.IsValid(nullptr));

  options.rank_tolerance = -1;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("ControllabilityOptions::rank_tolerance = -1"), std::string::npos) << error;
  EXPECT_FALSE(options.IsValid(nullptr));

  options = {};
  options.max_refine_evaluations = 0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("max_refine_evaluations = 0"), std::string::npos) << error;

  options = {};
  options.max_refine_starts = -2;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("max_refine_starts = -2"), std::string::npos) << error;

  options = {};
  options.refine_relative_step = 0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("refine_relative_step"), std::string::npos) << error;

  options = {};
  options.rank_tolerance = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(options.IsValid(&error));

  options.rank_tolerance = -1;
  try {
    AnalyzeControllability(Eigen::MatrixXd::Zero(2, 2), Eigen::MatrixXd::Ones(2, 1), options);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.message().rfind("AnalyzeControllability: ControllabilityOptions::rank_tolerance", 0), 0u)
        << e.message();
  }
}

TEST(ControllabilityTest, RejectsBadDimensionsAndNonFiniteData) {
  const Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3, 3);
  EXPECT_THROW(AnalyzeControllability(Eigen::MatrixXd::Zero(3, 2), Eigen::MatrixXd::Ones(3, 1)), InputError);
  EXPECT_THROW(AnalyzeControllability(Eigen::MatrixXd(0, 0), Eigen::MatrixXd(0, 1)), InputError);
  EXPECT_THROW(AnalyzeControllability(A, Eigen::MatrixXd::Ones(2, 1)), InputError);
  EXPECT_THROW(AnalyzeControllability(A, Eigen::MatrixXd(3, 0)), InputError);
  Eigen::MatrixXd B = Eigen::MatrixXd::Ones(3, 1);
  B(1, 0) = std::numeric_limits<double>::infinity();
  try {
    KalmanRank(A, B);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.message().rfind("KalmanRank:", 0), 0u) << e.message();
    EXPECT_NE(e.message().find("B has a non-finite"), std::string::npos) << e.message();
  }
  try {
    ComputeStaircaseForm(A, Eigen::MatrixXd::Ones(4, 2));
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(e.message().find("expected B with 3 rows"), std::string::npos) << e.message();
    EXPECT_NE(e.message().find("found 4x2"), std::string::npos) << e.message();
  }
}

}  // namespace
}  // namespace stabilis::analysis
