// Hard inputs for the shifted Lyapunov solver (issue 16): graded matrices in both grading
// directions, strongly non-normal −I + N, eigenvalues near the boundary Re λ = −ψ/2 (λ_i + λ_j + ψ
// → 0), badly scaled data, and S symmetric only to rounding. Accuracy is measured against a
// reference computed here in Arb ball arithmetic (rigorous Gaussian elimination on the Kronecker
// system at 128–1024 bits, escalated until the enclosure is tight), so the reference shares nothing
// with the solver under test. Tolerances are condition × u bounds or, for refined solutions, a few u
// (what refinement with double-double residuals is designed to reach).
#include <arb_mat.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "stabilis/analysis/spectrum.hpp"
#include "stabilis/certify/certificate.hpp"
#include "stabilis/certify/kronecker_lyapunov.hpp"
#include "stabilis/certify/lyapunov.hpp"
#include "stabilis/linalg/dense.hpp"
#include "stabilis/model/error.hpp"

// A named namespace around the anonymous one: tests/certify is one unity translation unit in the
// sanitizer build, and these helpers must not meet lyapunov_test.cpp's.
namespace stabilis::certify::lyapunov_hard_cases {
namespace {

using Eigen::MatrixXd;
using Status = LyapunovSolution::Status;
constexpr double kU = std::numeric_limits<double>::epsilon() / 2.0;

// R solving AᵀR + RA + ψR = −S, from (I ⊗ Aᵀ + Aᵀ ⊗ I + ψI) vec R = −vec S in Arb; the Kronecker
// matrix is lower triangular when A is upper triangular (then solved by substitution). Returns
// false if no precision up to 1024 bits gives an enclosure with radius ≤ 1e-20 ‖R‖_max.
bool ArbLyapunovReference(const MatrixXd& A, const MatrixXd& S, double psi, MatrixXd* R) {
  const slong n = A.rows(), N = n * n;
  const bool upper_triangular = A.triangularView<Eigen::StrictlyLower>().toDenseMatrix().isZero(0.0);
  for (slong prec = 128; prec <= 1024; prec *= 2) {
    arb_mat_t K, b, x;
    arb_t term;
    arb_mat_init(K, N, N);
    arb_mat_init(b, N, 1);
    arb_mat_init(x, N, 1);
    arb_init(term);
    auto add = [&](slong row, slong col, double v) {
      arb_set_d(term, v);  // exact: every double is a point ball
      arb_add(arb_mat_entry(K, row, col), arb_mat_entry(K, row, col), term, prec);
    };
    for (slong j = 0; j < n; ++j)
      for (slong i = 0; i < n; ++i) {
        const slong row = i + n * j;  // equation (i, j): Σ_k A(k,i) R(k,j) + R(i,k) A(k,j) + ψ R(i,j)
        for (slong k = 0; k < n; ++k) {
          if (A(k, i) != 0.0) add(row, k + n * j, A(k, i));
          if (A(k, j) != 0.0) add(row, i + n * k, A(k, j));
        }
        add(row, row, psi);
        arb_set_d(arb_mat_entry(b, row, 0), -S(i, j));
      }
    const int solved = upper_triangular ? (arb_mat_solve_tril(x, K, b, 0, prec), 1) : arb_mat_solve(x, K, b, prec);
    bool tight = solved != 0;
    MatrixXd mid(n, n);
    double radius = 0.0;
    for (slong j = 0; j < n && tight; ++j)
      for (slong i = 0; i < n; ++i) {
        arb_srcptr e = arb_mat_entry(x, i + n * j, 0);
        if (!arb_is_finite(e)) tight = false;
        mid(i, j) = arf_get_d(arb_midref(e), ARF_RND_NEAR);
        radius = std::max(radius, mag_get_d(arb_radref(e)));
      }
    arb_clear(term);
    arb_mat_clear(K);
    arb_mat_clear(b);
    arb_mat_clear(x);
    if (tight && radius <= 1e-20 * mid.cwiseAbs().maxCoeff()) {
      *R = mid;
      return true;
    }
  }
  return false;
}

double ForwardError(const MatrixXd& R, const MatrixXd& reference) { return (R - reference).norm() / reference.norm(); }

// Gaussian / sqrt(n), shifted to spectral abscissa `abscissa`.
MatrixXd RandomStable(int n, double abscissa, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  MatrixXd M(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) M(i, j) = normal(rng) / std::sqrt(double(n));
  M.diagonal().array() -= M.eigenvalues().real().maxCoeff() - abscissa;
  return M;
}

// A = D A0 D⁻¹, D = logspace(−k, k, n) (reversed: logspace(k, −k, n)), A0 with abscissa −0.5: the
// graded matrices of issue 16 (entries spanning 10^{4k}, the spectrum that of A0).
MatrixXd Graded(int n, double k, unsigned seed, bool reversed) {
  Eigen::VectorXd d(n);
  for (int i = 0; i < n; ++i) d(i) = std::pow(10.0, -k + 2.0 * k * i / (n - 1));
  if (reversed) d.reverseInPlace();
  return d.asDiagonal() * RandomStable(n, -0.5, seed) * d.cwiseInverse().asDiagonal();
}

// −I + N, N strictly upper triangular with entries 10^{U(2, 4)}: every eigenvalue −1, far from any
// boundary, yet sep is astronomically small (non-normality).
MatrixXd MinusIdentityPlusNilpotent(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> exponent(2.0, 4.0);
  MatrixXd A = -MatrixXd::Identity(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < j; ++i) A(i, j) = std::pow(10.0, exponent(rng));
  return A;
}

// Q T Qᵀ with T upper triangular, diagonal −1, −2, … except T(0,0) = −ψ/2 − gap/2, so the smallest
// operator eigenvalue is |2 λ_0 + ψ| = gap.
MatrixXd NearBoundary(int n, double psi, double gap, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  MatrixXd G(n, n), T = MatrixXd::Zero(n, n);
  for (int i = 0; i < n * n; ++i) G.data()[i] = normal(rng);
  const MatrixXd Q = Eigen::HouseholderQR<MatrixXd>(G).householderQ();
  for (int j = 0; j < n; ++j) {
    T(j, j) = -1.0 - j;
    for (int i = 0; i < j; ++i) T(i, j) = normal(rng);
  }
  T(0, 0) = -0.5 * psi - 0.5 * gap;
  return Q * T * Q.transpose();
}

LyapunovOptions PreIssue16() {  // the solver as it was: no balancing, no refinement
  LyapunovOptions options;
  options.balance = false;
  options.refinement = LyapunovRefinement::kNever;
  return options;
}

bool HasText(const std::string& text, const std::string& fragment) { return text.find(fragment) != std::string::npos; }

// --- graded ----------------------------------------------------------------------------------

TEST(LyapunovHardCases, GradedStableMatricesAreNeverCalledUnstable) {
  // Before balancing, 16 of 20 k = 6 forward-graded n = 10 matrices got no_solution (psi_max ≈ −100).
  int cases = 0;
  for (int n : {10, 30, 60})
    for (double k : {5.0, 6.0})
      for (bool reversed : {false, true})
        for (unsigned seed = 1; seed <= 5; ++seed) {
          const MatrixXd A = Graded(n, k, seed, reversed);
          const LyapunovSolution sol = SolveShiftedLyapunov(A, MatrixXd::Identity(n, n), 0.5);
          SCOPED_TRACE(::testing::Message() << "n = " << n << ", k = " << k << ", reversed = " << reversed
                                            << ", seed = " << seed << ": " << sol.BriefReport());
          ASSERT_NE(sol.status, Status::kNoSolution);
          EXPECT_TRUE(sol.usable());
          EXPECT_TRUE(sol.balanced);
          // The balanced eigenvalues are accurate: the abscissa is A0's −0.5, and it is what
          // analysis::ComputeSpectrum (LAPACK dgeev, also balanced) reports.
          EXPECT_NEAR(sol.spectral_abscissa, -0.5, 1e-9);
          EXPECT_NEAR(sol.spectral_abscissa, analysis::ComputeSpectrum(A).spectral_abscissa, 1e-9);
          EXPECT_LE(sol.eigenvalue_tolerance, 1e-12);
          EXPECT_LE(sol.scaled_residual, 1e-14);
          ++cases;
        }
  EXPECT_EQ(cases, 60);
}

TEST(LyapunovHardCases, GradedSolutionsAreAccurateInBothDirections) {
  // Issue 16: unbalanced, forward grading lost ~1e-11 (scipy 1e-14) and reversed grading lost the
  // other way. Balanced, both directions must be within 10x of scipy's 1e-14 and within the
  // condition × u bound of the balanced equation; refined, within a few u.
  const int n = 8;
  double worst = 0.0, worst_refined = 0.0;
  for (double k : {5.0, 6.0})
    for (bool reversed : {false, true})
      for (unsigned seed = 1; seed <= 3; ++seed) {
        const MatrixXd A = Graded(n, k, seed, reversed), S = MatrixXd::Identity(n, n);
        MatrixXd reference;
        ASSERT_TRUE(ArbLyapunovReference(A, S, 0.0, &reference));
        const LyapunovSolution sol = SolveShiftedLyapunov(A, S, 0.0);
        SCOPED_TRACE(::testing::Message() << "k = " << k << ", reversed = " << reversed << ", seed = " << seed
                                          << ": " << sol.BriefReport());
        ASSERT_EQ(sol.status, Status::kOk);
        const double error = ForwardError(sol.R, reference);
        EXPECT_LE(error, 1e-13);
        EXPECT_LE(error, 8.0 * n * kU * sol.condition_estimate);
        worst = std::max(worst, error);

        LyapunovOptions always;
        always.refinement = LyapunovRefinement::kAlways;
        const LyapunovSolution refined = SolveShiftedLyapunov(A, S, 0.0, always);
        ASSERT_EQ(refined.status, Status::kOk);
        EXPECT_GE(refined.refinement_steps, 1);
        const double refined_error = ForwardError(refined.R, reference);
        EXPECT_LE(refined_error, 4.0 * kU);
        EXPECT_LE(refined_error, 10.0 * refined.forward_error_estimate);  // the estimate is not optimistic
        worst_refined = std::max(worst_refined, refined_error);
      }
  RecordProperty("worst_forward_error", std::to_string(worst));
  RecordProperty("worst_refined_forward_error", std::to_string(worst_refined));
}

TEST(LyapunovHardCases, UnbalancedSolverMisjudgesGradedMatrices) {
  // The reason for balancing, kept as a regression figure: without it the Schur form's
  // eigenvalues of a k = 6 graded matrix are off by ~u‖A‖ and some are called unstable.
  int unstable = 0;
  for (unsigned seed = 1; seed <= 10; ++seed)
    unstable += SolveShiftedLyapunov(Graded(10, 6.0, seed, false), MatrixXd::Identity(10, 10), 0.0, PreIssue16())
                    .status == Status::kNoSolution;
  EXPECT_GE(unstable, 1);
}

TEST(LyapunovHardCases, CertificatePathGetsTheBalancedVerdict) {
  // A design whose spectrum says −0.5 gets a certificate for ψ = 0.9 < 1 = −2α, not no_solution.
  const MatrixXd A = Graded(10, 6.0, 2, false);
  const double alpha = analysis::ComputeSpectrum(A).spectral_abscissa;
  const Certificate certificate = ComputeLinearCertificate(A, MatrixXd::Identity(10, 10), 0.9, 0.0);
  EXPECT_NE(certificate.status, Certificate::Status::kNoSolution) << certificate.message;
  EXPECT_NEAR(certificate.psi_max, -2.0 * alpha, 1e-9);
  // The Kronecker cross-check decides on balanced eigenvalues too.
  EXPECT_NE(SolveShiftedLyapunovKronecker(A, MatrixXd::Identity(10, 10), 0.9).status, Status::kNoSolution);
}

// --- non-normal ------------------------------------------------------------------------------

TEST(LyapunovHardCases, NonNormalMinusIdentityPlusNilpotentIsSolvedAndNamed) {
  // Condition estimates of 1e50–1e120 although every eigenvalue is −1: the old solver withheld R
  // (and blamed an eigenvalue near −ψ/2). Refined, R is accurate to a few u (scipy/Octave: 3e-16).
  for (int n : {10, 20}) {
    const MatrixXd A = MinusIdentityPlusNilpotent(n, 7 + n), S = MatrixXd::Identity(n, n);
    MatrixXd reference;
    ASSERT_TRUE(ArbLyapunovReference(A, S, 0.0, &reference));
    const LyapunovSolution sol = SolveShiftedLyapunov(A, S, 0.0);
    SCOPED_TRACE(sol.BriefReport());
    EXPECT_EQ(sol.status, Status::kIllConditioned);
    EXPECT_GT(sol.condition_estimate, 1e12);
    EXPECT_TRUE(sol.accurate);
    EXPECT_TRUE(sol.usable());
    EXPECT_GE(sol.refinement_steps, 1);
    EXPECT_LE(ForwardError(sol.R, reference), 4.0 * kU);
    EXPECT_LE(sol.forward_error_estimate, 1e-15);
    EXPECT_TRUE(HasText(sol.message, "forward error <~"));
    EXPECT_TRUE(HasText(sol.message, "far from normal"));
    EXPECT_FALSE(HasText(sol.message, "near the boundary"));
    EXPECT_NEAR(sol.spectral_abscissa, -1.0, 1e-14);

    // Without refinement the only estimate is condition × residual, which cannot vouch for R.
    const LyapunovSolution unrefined = SolveShiftedLyapunov(A, S, 0.0, PreIssue16());
    EXPECT_EQ(unrefined.status, Status::kIllConditioned);
    EXPECT_FALSE(unrefined.usable());
    EXPECT_TRUE(HasText(unrefined.message, "not refined"));
  }
}

// --- nearly singular: λ_i + λ_j + ψ → 0 --------------------------------------------------------

TEST(LyapunovHardCases, NearBoundaryEigenvalueIsRefinedAndNamed) {
  const int n = 8;
  const double psi = 0.1;
  for (double gap : {1e-4, 1e-8, 1e-11}) {
    const MatrixXd A = NearBoundary(n, psi, gap, 5), S = MatrixXd::Identity(n, n);
    MatrixXd reference;
    ASSERT_TRUE(ArbLyapunovReference(A, S, psi, &reference));
    const LyapunovSolution sol = SolveShiftedLyapunov(A, S, psi);
    SCOPED_TRACE(::testing::Message() << "gap = " << gap << ": " << sol.BriefReport());
    ASSERT_NE(sol.status, Status::kNoSolution);
    EXPECT_GT(sol.condition_estimate, 0.1 / gap);
    const double error = ForwardError(sol.R, reference);
    EXPECT_LE(error, 8.0 * n * kU * sol.condition_estimate);  // the a-priori bound
    if (gap <= 1e-8) {
      EXPECT_GE(sol.refinement_steps, 1);  // cond × residual > refine_above
      EXPECT_LE(error, 8.0 * kU);          // what refinement actually reaches
    } else if (sol.refinement_steps == 0) {  // gap 1e-4: cond 2.6e5, the first solve is accurate enough
      EXPECT_LE(sol.forward_error_estimate, LyapunovOptions{}.refine_above);
      EXPECT_LE(error, sol.forward_error_estimate);
    }
    EXPECT_LE(error, 10.0 * sol.forward_error_estimate);
    EXPECT_NEAR(sol.psi_max, psi + gap, 1e-6 * gap + 1e-14);
    if (sol.status == Status::kIllConditioned) {
      EXPECT_TRUE(HasText(sol.message, "near the boundary")) << sol.message;
      EXPECT_FALSE(HasText(sol.message, "far from normal")) << sol.message;
      EXPECT_TRUE(sol.usable());
    }
  }
  // ψ beyond the boundary by less than the rounding tolerance: no solution, and the message says
  // the verdict is within rounding.
  const MatrixXd A = NearBoundary(n, psi, 0.0, 5);
  const LyapunovSolution at = SolveShiftedLyapunov(A, MatrixXd::Identity(n, n), psi + 1e-16);
  if (at.status == Status::kNoSolution) {
    EXPECT_TRUE(HasText(at.message, "within the eigenvalue rounding tolerance")) << at.message;
  }
}

// --- badly scaled ----------------------------------------------------------------------------

TEST(LyapunovHardCases, BadlyScaledDataKeepRelativeAccuracy) {
  const int n = 8;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  MatrixXd G(n, n);
  for (int i = 0; i < n * n; ++i) G.data()[i] = normal(rng);
  Eigen::VectorXd d(n);
  for (int i = 0; i < n; ++i) d(i) = std::pow(10.0, -8.0 + 16.0 * i / (n - 1));
  MatrixXd S_wide = d.asDiagonal() * (G * G.transpose() + MatrixXd::Identity(n, n)) * d.asDiagonal();
  S_wide = (0.5 * (S_wide + S_wide.transpose())).eval();
  const MatrixXd A = RandomStable(n, -1.0, 3);
  struct Case {
    const char* name;
    MatrixXd A, S;
    double psi;
  };
  for (const Case& c : {Case{"S spanning 1e-16..1e16", A, S_wide, 0.2}, Case{"A x 1e8", 1e8 * A, MatrixXd::Identity(n, n), 0.0},
                        Case{"A x 1e-8, S x 1e-30", 1e-8 * A, 1e-30 * MatrixXd::Identity(n, n), 0.0},
                        Case{"graded A and wide S", Graded(n, 4.0, 9, true), S_wide, 0.0}}) {
    MatrixXd reference;
    ASSERT_TRUE(ArbLyapunovReference(c.A, c.S, c.psi, &reference)) << c.name;
    const LyapunovSolution sol = SolveShiftedLyapunov(c.A, c.S, c.psi);
    SCOPED_TRACE(::testing::Message() << c.name << ": " << sol.BriefReport());
    ASSERT_TRUE(sol.usable());
    const double error = ForwardError(sol.R, reference);
    EXPECT_LE(error, 8.0 * n * kU * std::max(1.0, sol.condition_estimate));
    EXPECT_LE(error, 10.0 * sol.forward_error_estimate);
  }
}

// --- S symmetric to rounding; S not definite ----------------------------------------------------

TEST(LyapunovHardCases, SymmetricToRoundingIsSymmetrizedAndSaysSo) {
  const int n = 6;
  const MatrixXd A = RandomStable(n, -1.0, 4);
  MatrixXd S = MatrixXd::Identity(n, n);
  S(0, 1) = 0.3;
  S(1, 0) = std::nextafter(0.3, 1.0);  // one ulp apart: relative asymmetry ≈ 4e-17·sqrt(2)/‖S‖
  const LyapunovSolution sol = SolveShiftedLyapunov(A, S, 0.1);
  ASSERT_TRUE(sol.ok()) << sol.message;
  EXPECT_GT(sol.s_asymmetry, 0.0);
  EXPECT_LE(sol.s_asymmetry, LyapunovSymmetryTolerance(n));
  EXPECT_TRUE(HasText(sol.note, "symmetrized")) << sol.note;
  const MatrixXd S_sym = 0.5 * (S + S.transpose());
  const LyapunovSolution reference = SolveShiftedLyapunov(A, S_sym, 0.1);
  EXPECT_EQ(sol.R, reference.R);  // the same solve as on (S + Sᵀ)/2
  EXPECT_TRUE(reference.note.empty());

  // 1e-10 is not rounding: refused, with the number.
  MatrixXd far = S;
  far(1, 0) = 0.3 + 1e-10;
  try {
    SolveShiftedLyapunov(A, far, 0.1);
    ADD_FAILURE() << "an S asymmetric by 1e-10 was accepted";
  } catch (const PreconditionError& e) {
    EXPECT_TRUE(HasText(e.what(), "S must be symmetric")) << e.what();
    EXPECT_TRUE(HasText(e.what(), "e-11")) << e.what();  // ‖S − Sᵀ‖_F / ‖S‖_F ≈ 5.7e-11
  }
}

TEST(LyapunovHardCases, NegativeAndIndefiniteSAreSolvedWithoutDefiniteness) {
  const int n = 5;
  const MatrixXd A = RandomStable(n, -1.0, 6);
  const LyapunovSolution pos = SolveShiftedLyapunov(A, MatrixXd::Identity(n, n), 0.2);
  const LyapunovSolution neg = SolveShiftedLyapunov(A, -MatrixXd::Identity(n, n), 0.2);
  ASSERT_TRUE(pos.ok() && neg.ok());
  EXPECT_LE((neg.R + pos.R).norm(), 8.0 * kU * pos.R.norm() * pos.condition_estimate);
  EXPECT_NE(Eigen::LLT<MatrixXd>(neg.R).info(), Eigen::Success);
  MatrixXd indefinite = MatrixXd::Identity(n, n);
  indefinite(n - 1, n - 1) = -1.0;
  const LyapunovSolution ind = SolveShiftedLyapunov(A, indefinite, 0.2);
  ASSERT_TRUE(ind.ok()) << ind.message;
  EXPECT_LE(ind.scaled_residual, 1e-14);
}

// --- cost guard --------------------------------------------------------------------------------

TEST(LyapunovHardCases, WellConditionedSolvesAreNotRefined) {
  // The default solve costs what it did: refinement runs only when cond × residual asks for it.
  for (int n : {5, 40, 100}) {
    const LyapunovSolution sol = SolveShiftedLyapunov(RandomStable(n, -0.5, 40 + n), MatrixXd::Identity(n, n), 0.2);
    ASSERT_TRUE(sol.ok()) << sol.message;
    EXPECT_EQ(sol.refinement_steps, 0) << sol.BriefReport();
    EXPECT_LE(sol.forward_error_estimate, 1e-12);
  }
}

}  // namespace
}  // namespace stabilis::certify::lyapunov_hard_cases
