// Tests of the shifted Stein solver Φᵀ R Φ − γ R = −S, γ = e^(−ψTₛ) (certify/stein.hpp) and its
// triangular kernels. Properties only: scaled residuals computed here independently, exact
// symmetry, definiteness, agreement with a Kronecker solve, the existence verdict against a
// spectral radius known by construction, and the failure paths.
#include "stabilis/certify/stein.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <ostream>
#include <random>
#include <string>

#include "stabilis/certify/internal/stein_residual.hpp"
#include "stabilis/certify/internal/triangular_stein.hpp"
#include "stabilis/linalg/dense.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::certify {
namespace stein_test {  // the test executable compiles in unity batches beside lyapunov_test.cpp
namespace {

using Eigen::MatrixXd;

MatrixXd Gaussian(int rows, int cols, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  MatrixXd M(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) M(i, j) = normal(rng);
  return M;
}

MatrixXd RandomOrthogonal(int n, std::mt19937_64& rng) {
  Eigen::HouseholderQR<MatrixXd> qr(Gaussian(n, n, rng));
  return qr.householderQ() * MatrixXd::Identity(n, n);
}

MatrixXd RandomPositiveDefinite(int n, std::mt19937_64& rng) {
  const MatrixXd G = Gaussian(n, n, rng);
  MatrixXd S = G * G.transpose() / n + MatrixXd::Identity(n, n);
  return 0.5 * (S + S.transpose());
}

// Upper quasi-triangular T with spectral radius exactly `rho`: real eigenvalues and complex pairs
// r e^{±iθ} (2×2 blocks [r cos θ, r sin θ s; −r sin θ / s, r cos θ], s ≠ 1 so not normal) of
// moduli in [0.3 rho, rho], the first one of modulus rho; strictly upper part Gaussian × skew / √n.
MatrixXd QuasiTriangular(int n, double rho, double skew, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  MatrixXd T = MatrixXd::Zero(n, n);
  for (int k = 0; k < n;) {
    const double r = k == 0 ? rho : rho * (0.3 + 0.7 * uniform(rng));
    if (k + 1 < n && uniform(rng) < 0.6) {
      const double theta = 0.2 + 2.7 * uniform(rng), s = 0.5 + uniform(rng);
      T(k, k) = T(k + 1, k + 1) = r * std::cos(theta);
      T(k, k + 1) = r * std::sin(theta) * s;
      T(k + 1, k) = -r * std::sin(theta) / s;
      k += 2;
    } else {
      T(k, k) = uniform(rng) < 0.5 ? r : -r;
      k += 1;
    }
  }
  const MatrixXd G = Gaussian(n, n, rng);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < j; ++i)
      if (T(i + 1, i) == 0.0 || j > i + 1) T(i, j) += skew * G(i, j) / std::sqrt(double(n));
  return T;
}

// Φ = Q T Qᵀ with ρ(Φ) = rho by construction (up to the rounding of the similarity).
MatrixXd StablePhi(int n, double rho, double skew, unsigned seed) {
  std::mt19937_64 rng(seed);
  const MatrixXd T = QuasiTriangular(n, rho, skew, rng);
  const MatrixXd Q = RandomOrthogonal(n, rng);
  return Q * T * Q.transpose();
}

// The test's own residual, from plain Eigen products.
double Residual(const MatrixXd& Phi, const MatrixXd& R, const MatrixXd& S, double gamma) {
  const MatrixXd E = Phi.transpose() * R * Phi - gamma * R + S;
  return E.norm() / ((Phi.squaredNorm() + gamma) * R.norm() + S.norm());
}

// (Φᵀ ⊗ Φᵀ − γ I) vec R = −vec S by full-pivoting LU.
MatrixXd KroneckerStein(const MatrixXd& Phi, const MatrixXd& S, double gamma) {
  const int n = static_cast<int>(Phi.rows());
  MatrixXd K(n * n, n * n);
  for (int j = 0; j < n; ++j)
    for (int l = 0; l < n; ++l)
      K.block(j * n, l * n, n, n) = Phi(l, j) * Phi.transpose();  // block (j, l) = Φᵀ(j, l) Φᵀ
  K.diagonal().array() -= gamma;
  const Eigen::VectorXd s = Eigen::Map<const Eigen::VectorXd>(S.data(), n * n);
  const Eigen::VectorXd r = K.fullPivLu().solve(-s);
  return Eigen::Map<const MatrixXd>(r.data(), n, n);
}

bool PositiveDefinite(const MatrixXd& R) {
  return Eigen::LLT<MatrixXd>(R).info() == Eigen::Success;
}

struct Case {
  int n;
  bool lapack;
  int block_size;
  double skew;
};
void PrintTo(const Case& c, std::ostream* os) {
  *os << "n = " << c.n << (c.lapack ? ", LAPACK" : ", Eigen") << ", leaf " << c.block_size
      << ", skew " << c.skew;
}

class SteinRandom : public ::testing::TestWithParam<Case> {};

TEST_P(SteinRandom, ResidualSymmetryDefiniteness) {
  const Case c = GetParam();
  const MatrixXd Phi = StablePhi(c.n, 0.95, c.skew, 7000u + static_cast<unsigned>(c.n));
  std::mt19937_64 rng(11u + static_cast<unsigned>(c.n));
  const MatrixXd S = RandomPositiveDefinite(c.n, rng);
  SteinOptions options;
  options.lapack_min_n = c.lapack ? 1 : 100000;
  options.block_size = c.block_size;
  const double psi = 0.3, Ts = 0.05;  // √γ = e^(−0.0075) ≈ 0.9925 > 0.95
  const SteinSolution sol = SolveShiftedStein(Phi, S, psi, Ts, options);
  ASSERT_TRUE(sol.ok()) << sol.message;
  EXPECT_DOUBLE_EQ(sol.gamma, std::exp(-psi * Ts));
  EXPECT_NEAR(sol.spectral_radius, 0.95, 1e-10);
  EXPECT_NEAR(sol.psi_max, -2.0 * std::log(0.95) / Ts, 1e-8);
  EXPECT_TRUE(sol.R == sol.R.transpose()) << "R is not exactly symmetric";
  EXPECT_LE(Residual(Phi, sol.R, S, sol.gamma), 1e-14);
  EXPECT_LE(sol.scaled_residual, 1e-14);
  // The reported figure is a residual of this R, not a constant: within rounding of ours.
  EXPECT_NEAR(sol.scaled_residual, Residual(Phi, sol.R, S, sol.gamma), 1e-15);
  EXPECT_TRUE(PositiveDefinite(sol.R));
  EXPECT_TRUE(sol.message.empty());
}

// The prefix starts with Stein so that --gtest_filter='Stein*' selects these too.
INSTANTIATE_TEST_SUITE_P(SteinSizes, SteinRandom,
                         ::testing::Values(Case{5, false, 48, 1.0}, Case{5, true, 4, 1.0},
                                           Case{40, false, 48, 1.0}, Case{40, false, 5, 3.0},
                                           Case{40, true, 6, 1.0}, Case{100, true, 48, 1.0},
                                           Case{100, false, 16, 1.0}, Case{100, true, 8, 5.0},
                                           Case{200, true, 48, 1.0}, Case{200, true, 48, 2.0},
                                           Case{200, true, 12, 2.0}),
                         [](const auto& info) {
                           return "n" + std::to_string(info.param.n) +
                                  (info.param.lapack ? "_lapack" : "_eigen") + "_leaf" +
                                  std::to_string(info.param.block_size) + "_skew" +
                                  std::to_string(static_cast<int>(info.param.skew));
                         });

TEST(SteinSolver, AgreesWithKronecker) {
  for (int n : {1, 2, 3, 5, 8}) {
    for (bool lapack : {false, true}) {
      const MatrixXd Phi = StablePhi(n, 0.9, 1.0, 100u + static_cast<unsigned>(n));
      std::mt19937_64 rng(5u);
      const MatrixXd S = RandomPositiveDefinite(n, rng);
      SteinOptions options;
      options.lapack_min_n = lapack ? 1 : 1000;
      options.block_size = 4;
      const SteinSolution sol = SolveShiftedStein(Phi, S, 0.5, 0.1, options);
      ASSERT_TRUE(sol.ok()) << sol.message;
      const MatrixXd R_kron = KroneckerStein(Phi, S, sol.gamma);
      EXPECT_LE((sol.R - R_kron).norm(), 1e-12 * R_kron.norm())
          << "n = " << n << " lapack = " << lapack;
    }
  }
}

TEST(SteinSolver, EigenAndLapackPathsAgree) {
  const MatrixXd Phi = StablePhi(60, 0.97, 2.0, 31u);
  std::mt19937_64 rng(3u);
  const MatrixXd S = RandomPositiveDefinite(60, rng);
  SteinOptions eigen_path, lapack_path;
  eigen_path.lapack_min_n = 1000;
  lapack_path.lapack_min_n = 1;
  lapack_path.block_size = 7;
  const SteinSolution a = SolveShiftedStein(Phi, S, 0.1, 0.2, eigen_path);
  const SteinSolution b = SolveShiftedStein(Phi, S, 0.1, 0.2, lapack_path);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_LE((a.R - b.R).norm(), 1e-11 * b.R.norm());
}

TEST(SteinSolver, PsiZeroIsThePlainSteinEquation) {
  const MatrixXd Phi = StablePhi(8, 0.8, 1.0, 77u);
  std::mt19937_64 rng(8u);
  const MatrixXd S = RandomPositiveDefinite(8, rng);
  const SteinSolution sol = SolveShiftedStein(Phi, S, 0.0, 0.01);
  ASSERT_TRUE(sol.ok()) << sol.message;
  EXPECT_EQ(sol.gamma, 1.0);
  const MatrixXd E = Phi.transpose() * sol.R * Phi - sol.R + S;
  EXPECT_LE(E.norm(), 1e-14 * (Phi.squaredNorm() + 1.0) * sol.R.norm());
  EXPECT_LE((sol.R - KroneckerStein(Phi, S, 1.0)).norm(), 1e-12 * sol.R.norm());
}

TEST(SteinSolver, ShiftIsTheScaledPlainEquation) {
  // Φᵀ R Φ − γ R = −S  ⇔  Φ̃ᵀ R Φ̃ − R = −S/γ,  Φ̃ = Φ/√γ.
  const MatrixXd Phi = StablePhi(30, 0.9, 1.0, 91u);
  std::mt19937_64 rng(9u);
  const MatrixXd S = RandomPositiveDefinite(30, rng);
  const SteinSolution shifted = SolveShiftedStein(Phi, S, 1.5, 0.1);
  ASSERT_TRUE(shifted.ok()) << shifted.message;
  const SteinSolution plain =
      SolveShiftedStein(Phi / std::sqrt(shifted.gamma), S / shifted.gamma, 0.0, 0.1);
  ASSERT_TRUE(plain.ok()) << plain.message;
  EXPECT_LE((shifted.R - plain.R).norm(), 1e-12 * plain.R.norm());
}

TEST(SteinSolver, NoSolutionReportsPsiMax) {
  const double rho = 0.9, Ts = 0.1;
  const double psi_max = -2.0 * std::log(rho) / Ts;  // ≈ 2.107
  const MatrixXd Phi = StablePhi(12, rho, 1.0, 5u);
  const MatrixXd S = MatrixXd::Identity(12, 12);
  const SteinSolution above = SolveShiftedStein(Phi, S, psi_max * 1.001, Ts);
  EXPECT_EQ(above.status, SteinSolution::Status::kNoSolution);
  EXPECT_EQ(above.R.size(), 0);
  EXPECT_NEAR(above.psi_max, psi_max, 1e-9 * psi_max);
  EXPECT_NEAR(above.spectral_radius, rho, 1e-12);
  EXPECT_NE(above.message.find("psi_max"), std::string::npos) << above.message;
  EXPECT_EQ(SteinStatusToString(above.status), "no_solution");
  const SteinSolution below = SolveShiftedStein(Phi, S, psi_max * 0.999, Ts);
  EXPECT_TRUE(below.ok()) << below.message;
  EXPECT_NEAR(below.psi_max, psi_max, 1e-9 * psi_max);
  EXPECT_TRUE(PositiveDefinite(below.R));

  // An unstable loop: no ψ ≥ 0 at all, psi_max < 0.
  const SteinSolution unstable =
      SolveShiftedStein(StablePhi(6, 1.05, 1.0, 6u), MatrixXd::Identity(6, 6), 0.0, Ts);
  EXPECT_EQ(unstable.status, SteinSolution::Status::kNoSolution);
  EXPECT_NEAR(unstable.psi_max, -2.0 * std::log(1.05) / Ts, 1e-9);
  EXPECT_LT(unstable.psi_max, 0.0);
}

TEST(SteinSolver, DeadbeatLoop) {
  // Φ = 0: ρ = 0, psi_max = +∞, R = S/γ.
  const MatrixXd S = MatrixXd::Identity(4, 4) * 2.0;
  const SteinSolution sol = SolveShiftedStein(MatrixXd::Zero(4, 4), S, 3.0, 0.5);
  ASSERT_TRUE(sol.ok()) << sol.message;
  EXPECT_EQ(sol.spectral_radius, 0.0);
  EXPECT_TRUE(std::isinf(sol.psi_max) && sol.psi_max > 0.0);
  EXPECT_LE((sol.R - S / sol.gamma).norm(), 1e-14 * sol.R.norm());
}

TEST(SteinSolver, DefectiveTripleEigenvalue) {
  // A 3×3 Jordan block at 0.8 (triple, defective) beside a complex pair and a real eigenvalue.
  MatrixXd T = MatrixXd::Zero(6, 6);
  T.topLeftCorner(3, 3) << 0.8, 1.0, 0.0, 0.0, 0.8, 1.0, 0.0, 0.0, 0.8;
  T.block(3, 3, 2, 2) << 0.3, 0.6, -0.5, 0.3;
  T(5, 5) = -0.7;
  T(0, 4) = 0.4;
  T(2, 5) = -1.1;
  std::mt19937_64 rng(17u);
  const MatrixXd Q = RandomOrthogonal(6, rng);
  const MatrixXd Phi = Q * T * Q.transpose();
  const MatrixXd S = RandomPositiveDefinite(6, rng);
  for (bool lapack : {false, true}) {
    SteinOptions options;
    options.lapack_min_n = lapack ? 1 : 1000;
    options.block_size = 4;
    const SteinSolution sol = SolveShiftedStein(Phi, S, 0.2, 0.1, options);
    ASSERT_TRUE(sol.ok()) << sol.message;
    // The computed eigenvalues of the Jordan block split by ~u^(1/3) ≈ 6e-6.
    EXPECT_NEAR(sol.spectral_radius, 0.8, 1e-4);
    EXPECT_LE(Residual(Phi, sol.R, S, sol.gamma), 1e-14);
    EXPECT_LE((sol.R - KroneckerStein(Phi, S, sol.gamma)).norm(), 1e-10 * sol.R.norm());
    EXPECT_TRUE(PositiveDefinite(sol.R));
  }
}

TEST(SteinSolver, GammaCloseToRhoSquared) {
  // √γ − ρ ≈ 5e-9·ρ: λλ̄ = ρ² within 1e-8 of γ, condition ≈ 1e8, still solvable.
  const double rho = 0.99, Ts = 0.1;
  const double psi = -2.0 * std::log(rho * (1.0 + 5e-9)) / Ts;
  for (int n : {8, 120}) {
    const MatrixXd Phi = StablePhi(n, rho, 1.0, 4242u + static_cast<unsigned>(n));
    std::mt19937_64 rng(21u);
    const MatrixXd S = RandomPositiveDefinite(n, rng);
    const SteinSolution sol = SolveShiftedStein(Phi, S, psi, Ts);
    ASSERT_TRUE(sol.ok()) << sol.message;
    EXPECT_LT(sol.spectral_radius, std::sqrt(sol.gamma));
    EXPECT_LE(Residual(Phi, sol.R, S, sol.gamma), 1e-14);
    EXPECT_TRUE(PositiveDefinite(sol.R));
    if (n <= 8) {
      const MatrixXd R_kron = KroneckerStein(Phi, S, sol.gamma);
      EXPECT_LE((sol.R - R_kron).norm(), 1e-5 * R_kron.norm());  // condition ≈ 1e8 × u
    }
  }
}

TEST(SteinSolver, BadInputThrowsWithFunctionName) {
  const MatrixXd I3 = MatrixXd::Identity(3, 3);
  const MatrixXd Phi = 0.5 * I3;
  auto expect_error = [](auto&& call, const std::string& fragment) {
    try {
      call();
      ADD_FAILURE() << "no PreconditionError for " << fragment;
    } catch (const PreconditionError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("SolveShiftedStein:", 0), 0u) << e.what();
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expect_error([&] { SolveShiftedStein(MatrixXd::Zero(3, 2), I3, 0.1, 0.1); }, "square");
  expect_error([&] { SolveShiftedStein(MatrixXd(), MatrixXd(), 0.1, 0.1); }, "non-empty");
  expect_error([&] { SolveShiftedStein(Phi, MatrixXd::Identity(2, 2), 0.1, 0.1); },
               "S must be 3x3");
  MatrixXd bad = Phi;
  bad(1, 2) = std::numeric_limits<double>::quiet_NaN();
  expect_error([&] { SolveShiftedStein(bad, I3, 0.1, 0.1); }, "Phi has a non-finite");
  MatrixXd bad_s = I3;
  bad_s(0, 0) = std::numeric_limits<double>::infinity();
  expect_error([&] { SolveShiftedStein(Phi, bad_s, 0.1, 0.1); }, "S has a non-finite");
  MatrixXd asym = I3;
  asym(0, 1) = 1e-6;
  expect_error([&] { SolveShiftedStein(Phi, asym, 0.1, 0.1); }, "symmetric");
  expect_error([&] { SolveShiftedStein(Phi, I3, 0.1, 0.0); }, "sample_period");
  expect_error([&] { SolveShiftedStein(Phi, I3, 0.1, -1.0); }, "sample_period");
  expect_error([&] { SolveShiftedStein(Phi, I3, 0.1, std::numeric_limits<double>::infinity()); },
               "sample_period");
  expect_error([&] { SolveShiftedStein(Phi, I3, -0.1, 0.1); }, "psi");
  expect_error([&] { SolveShiftedStein(Phi, I3, std::numeric_limits<double>::quiet_NaN(), 0.1); },
               "psi");
  SteinOptions options;
  options.block_size = 2;
  expect_error([&] { SolveShiftedStein(Phi, I3, 0.1, 0.1, options); }, "block_size");

  // Asymmetry at rounding level is accepted (S symmetrized).
  MatrixXd rounded = I3;
  rounded(0, 1) = 1e-17;
  const SteinSolution sol = SolveShiftedStein(Phi, rounded, 0.1, 0.1);
  EXPECT_TRUE(sol.ok()) << sol.message;
  EXPECT_TRUE(sol.R == sol.R.transpose());
}

TEST(SteinSolver, OptionsValidation) {
  std::string error;
  EXPECT_TRUE(SteinOptions{}.IsValid(&error));
  SteinOptions options;
  options.refine_above = 0.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("refine_above"), std::string::npos);
  options = {};
  options.lapack_min_n = 0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("lapack_min_n"), std::string::npos);
}

TEST(SteinSolver, RefinementKeepsOrImprovesTheResidual) {
  const MatrixXd Phi = StablePhi(50, 0.995, 8.0, 55u);  // strongly non-normal
  std::mt19937_64 rng(2u);
  const MatrixXd S = RandomPositiveDefinite(50, rng);
  SteinOptions never, always;
  never.max_refinement_steps = 0;
  always.refine_above = 1e-300;  // refine until a correction no longer helps
  const SteinSolution a = SolveShiftedStein(Phi, S, 0.0, 1.0, never);
  const SteinSolution b = SolveShiftedStein(Phi, S, 0.0, 1.0, always);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a.refinement_steps, 0);
  EXPECT_LE(b.scaled_residual, a.scaled_residual);
  EXPECT_LE(Residual(Phi, b.R, S, b.gamma), 1e-14);
  EXPECT_TRUE(b.R == b.R.transpose());
}

TEST(SteinKernel, CompensatedResidualMatchesQuadPrecision) {
  const int n = 20;
  const MatrixXd Phi = StablePhi(n, 0.9, 2.0, 12u);
  std::mt19937_64 rng(13u);
  const MatrixXd S = RandomPositiveDefinite(n, rng);
  const double gamma = 0.97;
  const SteinSolution sol = SolveShiftedStein(Phi, S, -std::log(gamma), 1.0);
  ASSERT_TRUE(sol.ok());
  const MatrixXd E = internal::CompensatedSteinResidual(Phi, sol.R, S, sol.gamma);
  // Reference in binary128 (GCC's __float128).
  double err2 = 0.0, ref2 = 0.0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      __float128 sum =
          static_cast<__float128>(S(i, j)) - static_cast<__float128>(sol.gamma) * sol.R(i, j);
      for (int k = 0; k < n; ++k)
        for (int l = 0; l < n; ++l)
          sum +=
              static_cast<__float128>(Phi(k, i)) * sol.R(k, l) * static_cast<__float128>(Phi(l, j));
      const double ref = static_cast<double>(sum);
      err2 += (E(i, j) - ref) * (E(i, j) - ref);
      ref2 += ref * ref;
    }
  ASSERT_GT(ref2, 0.0);
  EXPECT_LE(std::sqrt(err2), 1e-6 * std::sqrt(ref2));
  EXPECT_TRUE(E == E.transpose());
}

TEST(SteinKernel, RectangularDiscreteSylvesterAgainstKronecker) {
  // Aᵀ X B − γ X = F with A 19×19, B 11×11, leaf 4: both split directions of the recursion.
  std::mt19937_64 rng(99u);
  const MatrixXd A = QuasiTriangular(19, 0.9, 1.0, rng), B = QuasiTriangular(11, 0.8, 1.0, rng);
  const MatrixXd F = Gaussian(19, 11, rng);
  const double gamma = 0.95;
  MatrixXd X = F;
  internal::SolveTriangularDiscreteSylvester(A, B, X, gamma, 4);
  // vec(Aᵀ X B) = (Bᵀ ⊗ Aᵀ) vec X.
  MatrixXd K(19 * 11, 19 * 11);
  for (int q = 0; q < 11; ++q)
    for (int qq = 0; qq < 11; ++qq) K.block(q * 19, qq * 19, 19, 19) = B(qq, q) * A.transpose();
  K.diagonal().array() -= gamma;
  const Eigen::VectorXd x =
      K.fullPivLu().solve(Eigen::Map<const Eigen::VectorXd>(F.data(), F.size()));
  EXPECT_LE((Eigen::Map<const Eigen::VectorXd>(X.data(), X.size()) - x).norm(), 1e-12 * x.norm());
  EXPECT_LE((A.transpose() * X * B - gamma * X - F).norm(), 1e-13 * F.norm());
}

TEST(SteinKernel, RecursiveMatchesUnblocked) {
  std::mt19937_64 rng(4u);
  const MatrixXd T = QuasiTriangular(37, 0.9, 2.0, rng);
  MatrixXd F = RandomPositiveDefinite(37, rng);
  MatrixXd X1 = F, X2 = F;
  internal::SolveTriangularSteinUnblocked(T, X1, 0.9);
  internal::SolveTriangularSteinRecursive(T, X2, 0.9, 4);
  const MatrixXd U1 = X1.triangularView<Eigen::Upper>(), U2 = X2.triangularView<Eigen::Upper>();
  EXPECT_LE((U1 - U2).norm(), 1e-12 * U1.norm());
  MatrixXd X = U1;
  X.triangularView<Eigen::StrictlyLower>() = U1.transpose();
  EXPECT_LE((T.transpose() * X * T - 0.9 * X - F).norm(),
            1e-14 * ((T.squaredNorm() + 0.9) * X.norm() + F.norm()));
}

}  // namespace
}  // namespace stein_test
}  // namespace stabilis::certify
