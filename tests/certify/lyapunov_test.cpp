// Tests of the shifted Lyapunov solvers: Bartels–Stewart (Eigen and LAPACK backends) and the
// Kronecker/UMFPACK cross-check. Properties only: scaled residuals, exact symmetry, definiteness,
// agreement between independent solvers within a condition-scaled tolerance, and the failure paths.
#include "stabilis/certify/lyapunov.hpp"
#include "stabilis/linalg/dense.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "stabilis/certify/kronecker_lyapunov.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::certify {
namespace {

using Eigen::MatrixXd;
constexpr double kEps = std::numeric_limits<double>::epsilon();

double Abscissa(const MatrixXd& A) { return A.eigenvalues().real().maxCoeff(); }

// Random non-normal matrix with spectral abscissa exactly `abscissa` (up to eigenvalue rounding):
// Gaussian entries / sqrt(n) plus a strictly upper triangular part of weight `skew`, shifted.
MatrixXd RandomWithAbscissa(int n, double abscissa, unsigned seed, double skew = 1.0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  MatrixXd M(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) M(i, j) = normal(rng) / std::sqrt(double(n)) + (i < j ? skew * normal(rng) / n : 0.0);
  M.diagonal().array() -= Abscissa(M) - abscissa;
  return M;
}

MatrixXd RandomSpd(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  MatrixXd G(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) G(i, j) = normal(rng);
  MatrixXd S = G * G.transpose() / n + 0.1 * MatrixXd::Identity(n, n);
  return 0.5 * (S + S.transpose());
}

bool IsPositiveDefinite(const MatrixXd& R) {
  Eigen::LLT<MatrixXd> llt(R);
  return llt.info() == Eigen::Success;
}

double RelativeDifference(const MatrixXd& X, const MatrixXd& Y) { return (X - Y).norm() / X.norm(); }

LyapunovOptions WithMethod(LyapunovMethod method) {
  LyapunovOptions options;
  options.method = method;
  return options;
}

// --- Bartels–Stewart -------------------------------------------------------------------------

class LyapunovSizes : public ::testing::TestWithParam<int> {};

TEST_P(LyapunovSizes, ResidualSymmetryDefinitenessBothBackends) {
  const int n = GetParam();
  const double psi = 0.3;
  const MatrixXd A = RandomWithAbscissa(n, -0.4, 100 + n);
  for (const MatrixXd& S : {MatrixXd(MatrixXd::Identity(n, n)), RandomSpd(n, 7 + n)}) {
    for (LyapunovMethod method : {LyapunovMethod::kEigen, LyapunovMethod::kLapack}) {
      SCOPED_TRACE("n = " + std::to_string(n) + ", method " + LyapunovMethodToString(method));
      const LyapunovSolution sol = SolveShiftedLyapunov(A, S, psi, WithMethod(method));
      ASSERT_EQ(sol.status, LyapunovSolution::Status::kOk) << sol.message;
      EXPECT_EQ(sol.info(), 0);
      EXPECT_EQ(sol.method_used, method);
      ASSERT_EQ(sol.R.rows(), n);
      EXPECT_TRUE(sol.R == sol.R.transpose());  // symmetrised exactly
      EXPECT_LE(sol.scaled_residual, 1e-14);
      EXPECT_NEAR(sol.scaled_residual, ScaledLyapunovResidual(A, sol.R, S, psi), 1e-16);
      EXPECT_TRUE(IsPositiveDefinite(sol.R));  // S ≻ 0 and Re λ < −ψ/2
      EXPECT_NEAR(sol.psi_max, 0.8, 1e-10);
      EXPECT_NEAR(sol.spectral_abscissa, -0.4, 1e-10);
      EXPECT_GT(sol.sep_estimate, 0.0);
      EXPECT_GE(sol.condition_estimate, 1.0);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(N, LyapunovSizes, ::testing::Values(1, 2, 3, 5, 10, 31, 32, 33, 64, 100, 300));

TEST(Lyapunov, BackendsAgreeWithinConditionScaledTolerance) {
  for (int n : {8, 40, 150}) {
    const MatrixXd A = RandomWithAbscissa(n, -0.2, 11 * n, 3.0);
    const MatrixXd S = RandomSpd(n, 5);
    const LyapunovSolution e = SolveShiftedLyapunov(A, S, 0.1, WithMethod(LyapunovMethod::kEigen));
    const LyapunovSolution l = SolveShiftedLyapunov(A, S, 0.1, WithMethod(LyapunovMethod::kLapack));
    ASSERT_TRUE(e.ok() && l.ok()) << e.message << l.message;
    const double tol = 100.0 * kEps * std::max(e.condition_estimate, l.condition_estimate);
    EXPECT_LE(RelativeDifference(e.R, l.R), tol) << "n = " << n;
  }
}

TEST(Lyapunov, RecursionBlockSizeDoesNotChangeTheSolution) {
  // Many 2×2 blocks (complex pairs), so the recursive splits must step around them.
  const int n = 150;
  MatrixXd A = RandomWithAbscissa(n, -0.3, 3);
  MatrixXd W = MatrixXd::Random(n, n);
  A += 2.0 * (W - W.transpose());
  A.diagonal().array() -= Abscissa(A) + 0.3;
  const MatrixXd S = MatrixXd::Identity(n, n);
  LyapunovOptions small = WithMethod(LyapunovMethod::kLapack), large = small;
  small.block_size = 4;
  large.block_size = 200;  // a single unblocked sweep
  const LyapunovSolution a = SolveShiftedLyapunov(A, S, 0.0, small);
  const LyapunovSolution b = SolveShiftedLyapunov(A, S, 0.0, large);
  ASSERT_TRUE(a.ok() && b.ok()) << a.message << b.message;
  EXPECT_LE(a.scaled_residual, 1e-14);
  EXPECT_LE(b.scaled_residual, 1e-14);
  EXPECT_LE(RelativeDifference(a.R, b.R), 100.0 * kEps * a.condition_estimate);
}

TEST(Lyapunov, ScalarEquationHasClosedForm) {
  // a r + r a + ψ r = −s  ⇒  r = −s / (2a + ψ).
  const MatrixXd A = MatrixXd::Constant(1, 1, -1.5), S = MatrixXd::Constant(1, 1, 2.0);
  const LyapunovSolution sol = SolveShiftedLyapunov(A, S, 0.5);
  ASSERT_TRUE(sol.ok());
  EXPECT_NEAR(sol.R(0, 0), 2.0 / 2.5, 4 * kEps);
  EXPECT_DOUBLE_EQ(sol.psi_max, 3.0);
}

TEST(Lyapunov, PsiTooLargeReportsNoSolutionAndPsiMax) {
  const int n = 50;
  const MatrixXd A = RandomWithAbscissa(n, -0.25, 17);
  for (LyapunovMethod method : {LyapunovMethod::kEigen, LyapunovMethod::kLapack}) {
    const LyapunovSolution sol = SolveShiftedLyapunov(A, MatrixXd::Identity(n, n), 0.6, WithMethod(method));
    EXPECT_EQ(sol.status, LyapunovSolution::Status::kNoSolution);
    EXPECT_EQ(sol.info(), 1);
    EXPECT_EQ(sol.R.size(), 0);
    EXPECT_NEAR(sol.psi_max, 0.5, 1e-10);
    EXPECT_NE(sol.message.find("largest admissible psi"), std::string::npos) << sol.message;
    // Just below psi_max it is solvable.
    EXPECT_TRUE(SolveShiftedLyapunov(A, MatrixXd::Identity(n, n), 0.49, WithMethod(method)).ok());
  }
}

TEST(Lyapunov, ZeroEigenvalueAdmitsNoCertificate) {
  // The paper's "Re λ ≤ 0 suffices" is wrong: λ = 0 gives no solution even for ψ = 0.
  MatrixXd A(2, 2);
  A << 0.0, 1.0, 0.0, -1.0;
  const LyapunovSolution sol = SolveShiftedLyapunov(A, MatrixXd::Identity(2, 2), 0.0);
  EXPECT_EQ(sol.status, LyapunovSolution::Status::kNoSolution);
  EXPECT_NEAR(sol.psi_max, 0.0, 1e-15);
  EXPECT_NE(sol.message.find("not Hurwitz"), std::string::npos) << sol.message;
}

TEST(Lyapunov, NearBoundaryIsSolvedWithLargeConditionFigure) {
  const double psi = 0.4;
  for (int n : {6, 120}) {
    const MatrixXd A = RandomWithAbscissa(n, -0.5 * psi - 1e-6, 23 + n);
    const LyapunovSolution sol = SolveShiftedLyapunov(A, MatrixXd::Identity(n, n), psi);
    ASSERT_EQ(sol.status, LyapunovSolution::Status::kOk) << sol.message;
    EXPECT_LE(sol.scaled_residual, 1e-14);
    EXPECT_LT(sol.sep_estimate, 1e-4);
    EXPECT_GT(sol.condition_estimate, 1e4);
    EXPECT_NEAR(sol.psi_max, psi + 2e-6, 1e-9);
    // A well-separated problem of the same size has a far smaller condition figure.
    const LyapunovSolution easy =
        SolveShiftedLyapunov(RandomWithAbscissa(n, -0.5 * psi - 0.5, 23 + n), MatrixXd::Identity(n, n), psi);
    EXPECT_LT(easy.condition_estimate * 100.0, sol.condition_estimate);
  }
}

TEST(Lyapunov, SepEstimateTracksTheKroneckerSingularValue) {
  // sep in the 2-norm is σ_min(K); the 1-norm estimate of the Schur-basis operator is within a
  // factor of a few n of it.
  for (int n : {4, 7}) {
    const MatrixXd A = RandomWithAbscissa(n, -0.1, 31 + n, 2.0);
    const LyapunovSolution sol = SolveShiftedLyapunov(A, MatrixXd::Identity(n, n), 0.05);
    ASSERT_TRUE(sol.ok());
    const MatrixXd K(LyapunovKroneckerMatrix(A.sparseView(), 0.05));
    Eigen::JacobiSVD<MatrixXd> svd(K);
    const double sigma_min = svd.singularValues().minCoeff();
    EXPECT_GT(sol.sep_estimate, sigma_min / (10.0 * n));
    EXPECT_LT(sol.sep_estimate, sigma_min * 10.0 * n);
  }
}

double TwoNorm(const MatrixXd& M) { return M.jacobiSvd().singularValues()(0); }

// sep₂ = 1 / λ_max(H), H the solution for S = I: the identity attains the norm of the inverse
// operator, every other symmetric S obeys ‖R‖₂ ≤ ‖S‖₂ / sep, and sep ≤ 2|Re λ̃| with equality for a
// normal matrix. Orders 5 and 40 take the dense eigenvalue route, 120 the Lanczos one.
TEST(Lyapunov, SepIsTheExactTwoNormSeparationOverSymmetricMatrices) {
  LyapunovOptions unbalanced;
  unbalanced.balance = false;
  const double psi = 0.2;
  for (int n : {5, 40, 120}) {
    SCOPED_TRACE("n = " + std::to_string(n));
    const MatrixXd A = RandomWithAbscissa(n, -0.3, 50 + n, 3.0);
    const LyapunovSolution identity = SolveShiftedLyapunov(A, MatrixXd::Identity(n, n), psi, unbalanced);
    ASSERT_TRUE(identity.ok()) << identity.message;
    EXPECT_NEAR(TwoNorm(identity.R) * identity.sep_estimate, 1.0, 1e-9);
    std::mt19937_64 rng(n);
    std::normal_distribution<double> normal(0.0, 1.0);
    for (int trial = 0; trial < 3; ++trial) {
      MatrixXd G(n, n);
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) G(i, j) = normal(rng);
      const MatrixXd S = G + G.transpose();  // indefinite
      const LyapunovSolution sol = SolveShiftedLyapunov(A, S, psi, unbalanced);
      ASSERT_TRUE(sol.ok()) << sol.message;
      EXPECT_EQ(sol.sep_estimate, identity.sep_estimate);  // a property of the operator alone
      EXPECT_LE(TwoNorm(sol.R), TwoNorm(S) / sol.sep_estimate * (1.0 + 1e-9));
    }
    const Eigen::VectorXcd lambda = A.eigenvalues();
    EXPECT_LE(identity.sep_estimate, 2.0 * (lambda.real().array() + 0.5 * psi).abs().minCoeff() * (1.0 + 1e-9));
    EXPECT_LE(identity.condition_estimate,
              2.0 * TwoNorm(A + 0.5 * psi * MatrixXd::Identity(n, n)) / identity.sep_estimate * (1.0 + 1e-9));
    // A normal matrix with the same abscissa: sep = 2 |Re λ̃|_min exactly.
    const MatrixXd symmetric = 0.5 * (A + A.transpose());
    const Eigen::VectorXd mu = Eigen::SelfAdjointEigenSolver<MatrixXd>(symmetric).eigenvalues();
    const LyapunovSolution normal_sol =
        SolveShiftedLyapunov(symmetric, MatrixXd::Identity(n, n), 2.0 * (-mu.maxCoeff()) - 0.1, unbalanced);
    ASSERT_TRUE(normal_sol.ok()) << normal_sol.message;
    EXPECT_NEAR(normal_sol.sep_estimate, 0.1, 1e-9);
  }
}

TEST(KroneckerLyapunov, SepAgreesWithTheSchurSolversOwn) {
  LyapunovOptions unbalanced;
  unbalanced.balance = false;
  for (int n : {3, 9, 24}) {
    const MatrixXd A = RandomWithAbscissa(n, -0.25, 70 + n, 2.0);
    const MatrixXd S = RandomSpd(n, 80 + n);
    const LyapunovSolution kron = SolveShiftedLyapunovKronecker(A, S, 0.1);
    const LyapunovSolution bs = SolveShiftedLyapunov(A, S, 0.1, unbalanced);
    ASSERT_TRUE(kron.ok() && bs.ok());
    EXPECT_NEAR(kron.sep_estimate / bs.sep_estimate, 1.0, 1e-10) << "n = " << n;
    EXPECT_NEAR(kron.condition_estimate / bs.condition_estimate, 1.0, 1e-10) << "n = " << n;
  }
}

TEST(Lyapunov, SepEstimateCanBeSwitchedOff) {
  LyapunovOptions options;
  options.estimate_sep = false;
  const LyapunovSolution sol = SolveShiftedLyapunov(RandomWithAbscissa(40, -1.0, 2), MatrixXd::Identity(40, 40), 0.1,
                                                    options);
  ASSERT_TRUE(sol.ok());
  EXPECT_TRUE(std::isnan(sol.sep_estimate));
  EXPECT_LE(sol.scaled_residual, 1e-14);
}

TEST(Lyapunov, ResidualOfAWrongSolutionIsLarge) {
  const int n = 5;
  const MatrixXd A = RandomWithAbscissa(n, -1.0, 1), S = MatrixXd::Identity(n, n);
  EXPECT_DOUBLE_EQ(ScaledLyapunovResidual(A, MatrixXd::Zero(n, n), S, 0.1), 1.0);
  LyapunovSolution sol = SolveShiftedLyapunov(A, S, 0.1);
  ASSERT_TRUE(sol.ok());
  sol.R(0, 1) += 1e-3;  // also exercises the non-symmetric path
  EXPECT_GT(ScaledLyapunovResidual(A, sol.R, S, 0.1), 1e-5);
}

TEST(Lyapunov, BadInputThrowsWithFunctionName) {
  const MatrixXd I3 = MatrixXd::Identity(3, 3);
  auto expect_input_error = [](auto&& call, const std::string& fragment) {
    try {
      call();
      ADD_FAILURE() << "no PreconditionError for " << fragment;
    } catch (const PreconditionError& e) {
      EXPECT_NE(std::string(e.what()).find("SolveShiftedLyapunov"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expect_input_error([&] { SolveShiftedLyapunov(MatrixXd::Zero(3, 2), I3, 0.1); }, "square");
  expect_input_error([&] { SolveShiftedLyapunov(-I3, MatrixXd::Identity(2, 2), 0.1); }, "S must be 3x3");
  MatrixXd asym = I3;
  asym(0, 1) = 1.0;
  expect_input_error([&] { SolveShiftedLyapunov(-I3, asym, 0.1); }, "symmetric");
  MatrixXd nan = -I3;
  nan(1, 1) = std::nan("");
  expect_input_error([&] { SolveShiftedLyapunov(nan, I3, 0.1); }, "non-finite");
  expect_input_error([&] { SolveShiftedLyapunov(-I3, I3, INFINITY); }, "psi");
  LyapunovOptions bad;
  bad.block_size = 2;
  expect_input_error([&] { SolveShiftedLyapunov(-I3, I3, 0.1, bad); }, "block_size = 2");
  expect_input_error([&] { SolveShiftedLyapunovKronecker(MatrixXd::Zero(2, 3), I3, 0.1); }, "square");
}

TEST(Lyapunov, OptionsAndEnumStrings) {
  std::string error;
  LyapunovOptions options;
  EXPECT_TRUE(options.IsValid(&error));
  options.max_condition = -1.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("max_condition"), std::string::npos);
  for (LyapunovMethod m : {LyapunovMethod::kAuto, LyapunovMethod::kEigen, LyapunovMethod::kLapack}) {
    LyapunovMethod parsed = LyapunovMethod::kAuto;
    EXPECT_TRUE(StringToLyapunovMethod(LyapunovMethodToString(m), &parsed));
    EXPECT_EQ(parsed, m);
  }
  LyapunovMethod untouched = LyapunovMethod::kEigen;
  EXPECT_FALSE(StringToLyapunovMethod("schur", &untouched));
  EXPECT_EQ(untouched, LyapunovMethod::kEigen);
  EXPECT_EQ(LyapunovStatusToString(LyapunovSolution::Status::kNoSolution), "no_solution");
  // kAuto picks the backend by size.
  EXPECT_EQ(SolveShiftedLyapunov(-MatrixXd::Identity(4, 4), MatrixXd::Identity(4, 4), 0.0).method_used,
            LyapunovMethod::kEigen);
  EXPECT_EQ(SolveShiftedLyapunov(-MatrixXd::Identity(40, 40), MatrixXd::Identity(40, 40), 0.0).method_used,
            LyapunovMethod::kLapack);
}

// --- Kronecker cross-check -------------------------------------------------------------------

TEST(KroneckerLyapunov, MatrixActsAsTheLyapunovOperator) {
  const int n = 6;
  const MatrixXd A = MatrixXd::Random(n, n), R = MatrixXd::Random(n, n);
  const double psi = 0.7;
  const Eigen::SparseMatrix<double> K = LyapunovKroneckerMatrix(A.sparseView(), psi);
  ASSERT_EQ(K.rows(), n * n);
  const Eigen::VectorXd kr = K * Eigen::Map<const Eigen::VectorXd>(R.data(), n * n);
  const MatrixXd expected = A.transpose() * R + R * A + psi * R;
  EXPECT_LE((Eigen::Map<const MatrixXd>(kr.data(), n, n) - expected).norm(), 10 * kEps * expected.norm());
}

TEST(KroneckerLyapunov, CrossChecksBartelsStewart) {
  for (int n : {1, 2, 4, 7, 15, 30}) {
    const MatrixXd A = RandomWithAbscissa(n, -0.3, 41 + n, 2.0);
    const MatrixXd S = RandomSpd(n, 3 + n);
    const LyapunovSolution kron = SolveShiftedLyapunovKronecker(A, S, 0.2);
    ASSERT_EQ(kron.status, LyapunovSolution::Status::kOk) << kron.message;
    EXPECT_LE(kron.scaled_residual, 1e-14);
    EXPECT_TRUE(IsPositiveDefinite(kron.R));
    EXPECT_NEAR(kron.psi_max, 0.6, 1e-10);
    for (LyapunovMethod method : {LyapunovMethod::kEigen, LyapunovMethod::kLapack}) {
      const LyapunovSolution bs = SolveShiftedLyapunov(A, S, 0.2, WithMethod(method));
      ASSERT_TRUE(bs.ok());
      const double tol = 100.0 * kEps * std::max(kron.condition_estimate, bs.condition_estimate);
      EXPECT_LE(RelativeDifference(kron.R, bs.R), tol) << "n = " << n;
      // The two sep figures measure the same operator in different norms and bases.
      EXPECT_GT(bs.sep_estimate, kron.sep_estimate / (10.0 * n));
      EXPECT_LT(bs.sep_estimate, kron.sep_estimate * 10.0 * n);
    }
  }
}

TEST(KroneckerLyapunov, SparseTridiagonalProblem) {
  const int n = 60;  // 3600 unknowns, but only ~3n non-zeros in A_C
  Eigen::SparseMatrix<double> A(n, n);
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i) {
    t.emplace_back(i, i, -2.0);
    if (i + 1 < n) t.emplace_back(i, i + 1, 1.0), t.emplace_back(i + 1, i, 0.8);
  }
  A.setFromTriplets(t.begin(), t.end());
  const MatrixXd S = MatrixXd::Identity(n, n);
  const LyapunovSolution kron = SolveShiftedLyapunovKronecker(A, S, 0.2);
  ASSERT_TRUE(kron.ok()) << kron.message;
  const LyapunovSolution bs = SolveShiftedLyapunov(MatrixXd(A), S, 0.2);
  ASSERT_TRUE(bs.ok()) << bs.message;
  EXPECT_LE(RelativeDifference(kron.R, bs.R), 100.0 * kEps * kron.condition_estimate);
}

TEST(KroneckerLyapunov, FailurePaths) {
  const MatrixXd A = RandomWithAbscissa(10, -0.1, 9);
  const LyapunovSolution none = SolveShiftedLyapunovKronecker(A, MatrixXd::Identity(10, 10), 0.3);
  EXPECT_EQ(none.status, LyapunovSolution::Status::kNoSolution);
  EXPECT_NEAR(none.psi_max, 0.2, 1e-10);
  KroneckerLyapunovOptions options;
  options.max_unknowns = 50;
  const LyapunovSolution big = SolveShiftedLyapunovKronecker(A, MatrixXd::Identity(10, 10), 0.1, options);
  EXPECT_EQ(big.status, LyapunovSolution::Status::kFailed);
  EXPECT_NE(big.message.find("max_unknowns"), std::string::npos);
}

}  // namespace
}  // namespace stabilis::certify
