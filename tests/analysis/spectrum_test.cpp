#include "stabilis/analysis/spectrum.hpp"
#include "stabilis/linalg/dense.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <limits>
#include <random>

#include "stabilis/model/error.hpp"

namespace stabilis::analysis {
namespace {

constexpr double kMachineEps = std::numeric_limits<double>::epsilon();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Real block-diagonal matrix: one 1×1 block per real value, one 2×2 block [σ ω; −ω σ]
// (eigenvalues σ ± iω) per complex value with ω > 0.
Eigen::MatrixXd BlockDiagonal(const std::vector<std::complex<double>>& values) {
  int n = 0;
  for (const auto& v : values) n += v.imag() == 0 ? 1 : 2;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  int k = 0;
  for (const auto& v : values) {
    if (v.imag() == 0) {
      A(k, k) = v.real();
      k += 1;
    } else {
      A.block(k, k, 2, 2) << v.real(), v.imag(), -v.imag(), v.real();
      k += 2;
    }
  }
  return A;
}

Eigen::MatrixXd RandomOrthogonal(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd G(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) G(i, j) = normal(rng);
  return Eigen::HouseholderQR<Eigen::MatrixXd>(G).householderQ();
}

// Checks the documented order: Re ascending (ties up to `tie`), |Im| ascending within a tie,
// conjugate pairs adjacent, +Im first.
void ExpectDocumentedOrder(const Spectrum& s, double tie) {
  for (std::size_t i = 0; i + 1 < s.modes.size(); ++i) {
    const auto a = s.modes[i].eigenvalue, b = s.modes[i + 1].eigenvalue;
    EXPECT_LE(a.real(), b.real() + tie) << "at " << i;
    if (std::abs(a.real() - b.real()) <= tie) {
      EXPECT_LE(std::abs(a.imag()), std::abs(b.imag())) << "at " << i;
    }
  }
  for (std::size_t i = 0; i < s.modes.size(); ++i) {
    const auto z = s.modes[i].eigenvalue;
    if (z.imag() > 0) {
      ASSERT_LT(i + 1, s.modes.size());
      EXPECT_EQ(s.modes[i + 1].eigenvalue, std::conj(z)) << "pair at " << i << " not adjacent/exact";
    } else if (z.imag() < 0) {
      ASSERT_GT(i, 0u);
      EXPECT_EQ(s.modes[i - 1].eigenvalue, std::conj(z));
    }
  }
}

TEST(SpectrumTest, RecoversEigenvaluesOfRotatedBlockDiagonalMatrixInDocumentedOrder) {
  const std::vector<std::complex<double>> values = {{-3, 0}, {-0.5, 2}, {0.25, 0}, {-0.5, 0.5}, {-10, 0}, {-1, 4}};
  const Eigen::MatrixXd D = BlockDiagonal(values);
  const Eigen::MatrixXd T = RandomOrthogonal(static_cast<int>(D.rows()), 7);
  const Eigen::MatrixXd A = T * D * T.transpose();

  const Spectrum s = ComputeSpectrum(A);
  ASSERT_EQ(s.info, SpectrumInfo::kSuccess);
  ASSERT_EQ(s.modes.size(), 9u);
  ExpectDocumentedOrder(s, SpectrumTieTolerance(A));

  // Orthogonal similarity: eigenvalues are well conditioned (normal D), error ≲ n·eps·‖A‖.
  const double tol = 100 * kMachineEps * A.norm();
  const std::vector<std::complex<double>> expected = {{-10, 0}, {-3, 0},    {-1, 4},      {-1, -4},   {-0.5, 0.5},
                                                      {-0.5, -0.5}, {-0.5, 2}, {-0.5, -2}, {0.25, 0}};
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_LE(std::abs(s.modes[i].eigenvalue - expected[i]), tol) << "mode " << i << " = " << s.modes[i].eigenvalue;
  }
  EXPECT_NEAR(s.spectral_abscissa, 0.25, tol);
  EXPECT_FALSE(s.IsHurwitz());
  EXPECT_EQ(s.Eigenvalues().size(), 9);
  EXPECT_EQ(s.Eigenvalues()(2), s.modes[2].eigenvalue);
}

TEST(SpectrumTest, TiesInRealPartAreOrderedByImaginaryMagnitude) {
  // Exact real parts (no similarity), so the tie-breaking rule is what decides the order.
  const Spectrum s = ComputeSpectrum(BlockDiagonal({{-1, 2}, {-1, 0}, {-1, 1}}));
  ASSERT_EQ(s.modes.size(), 5u);
  ExpectDocumentedOrder(s, 0.0);
  // Real parts are exact (DGEEV keeps a 2×2 block's pair exactly conjugate); imaginary parts
  // may be off by an ulp after balancing.
  const std::complex<double> expected[] = {{-1, 0}, {-1, 1}, {-1, -1}, {-1, 2}, {-1, -2}};
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(s.modes[i].eigenvalue.real(), -1) << i;
    EXPECT_LE(std::abs(s.modes[i].eigenvalue - expected[i]), 10 * kMachineEps) << i << ": " << s.modes[i].eigenvalue;
  }
  EXPECT_TRUE(s.IsHurwitz());
}

TEST(SpectrumTest, RealPartsEqualUpToRoundoffCountAsTied) {
  // −0.5 ± 2i and (−0.5 + 4 ulp) ± 0.5i: an exact sort would put the ±2i pair first; with the
  // roundoff tie the smaller |Im| comes first, as for exactly equal real parts.
  const double nudged = -0.5 + 4 * kMachineEps * 0.5;
  ASSERT_NE(nudged, -0.5);
  const Eigen::MatrixXd A = BlockDiagonal({{-0.5, 2}, {nudged, 0.5}});
  ASSERT_LT(std::abs(nudged + 0.5), SpectrumTieTolerance(A));
  const Spectrum s = ComputeSpectrum(A);
  ASSERT_EQ(s.modes.size(), 4u);
  ExpectDocumentedOrder(s, SpectrumTieTolerance(A));
  EXPECT_NEAR(s.modes[0].eigenvalue.imag(), 0.5, 10 * kMachineEps);
  EXPECT_NEAR(s.modes[1].eigenvalue.imag(), -0.5, 10 * kMachineEps);
  EXPECT_NEAR(s.modes[2].eigenvalue.imag(), 2, 10 * kMachineEps);
  EXPECT_NEAR(s.modes[3].eigenvalue.imag(), -2, 10 * kMachineEps);
}

TEST(SpectrumTest, ModeNumbersOfSecondOrderSection) {
  // ẍ + 2ζω_n ẋ + ω_n² x = 0 in companion form: λ = −ζω_n ± iω_n√(1 − ζ²).
  const double zeta = 0.3, wn = 5.0;
  Eigen::MatrixXd A(2, 2);
  A << 0, 1, -wn * wn, -2 * zeta * wn;
  const Spectrum s = ComputeSpectrum(A);
  ASSERT_EQ(s.modes.size(), 2u);
  const double tol = 100 * kMachineEps;
  for (const Mode& mode : s.modes) {
    EXPECT_NEAR(mode.damping_ratio, zeta, tol);
    EXPECT_NEAR(mode.natural_frequency, wn, tol * wn);
    EXPECT_NEAR(mode.time_constant, 1 / (zeta * wn), tol / (zeta * wn));
  }
  EXPECT_GT(s.modes[0].eigenvalue.imag(), 0);
  EXPECT_NEAR(s.modes[0].eigenvalue.imag(), wn * std::sqrt(1 - zeta * zeta), tol * wn);
  EXPECT_NEAR(s.spectral_abscissa, -zeta * wn, tol * wn);
}

TEST(SpectrumTest, MarginalAndUnstableModes) {
  const Mode zero = MakeMode({0, 0});
  EXPECT_EQ(zero.damping_ratio, 0);
  EXPECT_EQ(zero.time_constant, kInf);
  EXPECT_EQ(zero.natural_frequency, 0);

  const Mode oscillator = MakeMode({0, 3});
  EXPECT_EQ(oscillator.damping_ratio, 0);
  EXPECT_EQ(oscillator.time_constant, kInf);
  EXPECT_EQ(oscillator.natural_frequency, 3);

  const Mode unstable = MakeMode({2, 0});
  EXPECT_EQ(unstable.damping_ratio, -1);
  EXPECT_EQ(unstable.time_constant, 0.5);

  const Mode stable_real = MakeMode({-4, 0});
  EXPECT_EQ(stable_real.damping_ratio, 1);
  EXPECT_EQ(stable_real.time_constant, 0.25);
}

TEST(SpectrumTest, ManipulatorOpenLoopIsMarginal) {
  // Three double integrators (Rubio 2018 sec. 5.2 linearisation): every eigenvalue is 0.
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(6, 6);
  A(0, 1) = A(2, 3) = A(4, 5) = 1;
  const Spectrum s = ComputeSpectrum(A);
  ASSERT_EQ(s.modes.size(), 6u);
  for (const Mode& mode : s.modes) EXPECT_EQ(mode.eigenvalue, std::complex<double>(0, 0));
  EXPECT_EQ(s.spectral_abscissa, 0);
  EXPECT_FALSE(s.IsHurwitz());  // no ψ > 0 admits a certificate for A_C = A
}

TEST(SpectrumTest, EigenvaluesAreBackwardStableOnRandomMatrices) {
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  for (int n : {1, 3, 8, 20}) {
    Eigen::MatrixXd A(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) A(i, j) = normal(rng);
    const Spectrum s = ComputeSpectrum(A);
    ASSERT_EQ(s.info, SpectrumInfo::kSuccess);
    ASSERT_EQ(s.modes.size(), static_cast<std::size_t>(n));
    ExpectDocumentedOrder(s, SpectrumTieTolerance(A));
    // Each λ makes A − λI singular up to roundoff: σ_min(A − λI) ≲ n·eps·‖A‖_F.
    std::complex<double> trace = 0;
    for (const Mode& mode : s.modes) {
      Eigen::MatrixXcd M = A.cast<std::complex<double>>();
      M.diagonal().array() -= mode.eigenvalue;
      const double smin = Eigen::JacobiSVD<Eigen::MatrixXcd>(M).singularValues()(n - 1);
      EXPECT_LE(smin, 10 * n * kMachineEps * A.norm()) << "n = " << n << ", lambda = " << mode.eigenvalue;
      trace += mode.eigenvalue;
    }
    EXPECT_NEAR(trace.real(), A.trace(), 10 * n * kMachineEps * A.norm());
    EXPECT_NEAR(trace.imag(), 0, 10 * n * kMachineEps * A.norm());
  }
}

TEST(SpectrumTest, BalancingKeepsRelativeAccuracyOnBadlyScaledMatrix) {
  // A = D M D⁻¹ has the eigenvalues of M. Entries span 20 decades; an unbalanced QR would only
  // give an absolute error ≈ eps·‖A‖ ≈ 1e-6, balancing recovers M's accuracy.
  Eigen::MatrixXd M(3, 3);
  M << -2, 1, 0.5, 0.3, -1, 0.2, 0.1, 0.4, -3;
  const Eigen::Vector3d d(1, 1e5, 1e-5);
  const Eigen::MatrixXd A = d.asDiagonal() * M * d.cwiseInverse().asDiagonal();
  const Spectrum reference = ComputeSpectrum(M);
  const Spectrum s = ComputeSpectrum(A);
  ASSERT_EQ(s.modes.size(), 3u);
  ASSERT_GT(A.norm(), 1e9);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_LE(std::abs(s.modes[i].eigenvalue - reference.modes[i].eigenvalue), 1e3 * kMachineEps * M.norm()) << i;
  }
}

TEST(SpectrumTest, RejectsBadInput) {
  EXPECT_THROW(ComputeSpectrum(Eigen::MatrixXd(0, 0)), InputError);
  EXPECT_THROW(ComputeSpectrum(Eigen::MatrixXd::Zero(2, 3)), InputError);
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(2, 2);
  A(1, 0) = std::numeric_limits<double>::quiet_NaN();
  try {
    ComputeSpectrum(A);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.message().rfind("ComputeSpectrum:", 0), 0u) << e.message();
    EXPECT_NE(e.message().find("non-finite"), std::string::npos) << e.message();
  }
}

TEST(SpectrumTest, InfoToString) {
  EXPECT_EQ(SpectrumInfoToString(SpectrumInfo::kSuccess), "success");
  EXPECT_EQ(SpectrumInfoToString(SpectrumInfo::kNoConvergence), "no_convergence");
}

}  // namespace
}  // namespace stabilis::analysis
