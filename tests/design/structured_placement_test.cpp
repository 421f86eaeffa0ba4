// Tests for structured (main-state) eigenvalue placement (lib/stabilis/design/structured_placement.hpp).
#include "stabilis/design/structured_placement.hpp"
#include "stabilis/linalg/dense.hpp"

#include <algorithm>
#include <complex>
#include <vector>

#include <gtest/gtest.h>

#include "common/paper_plants.hpp"

#include "stabilis/model/error.hpp"

namespace stabilis::design {
namespace {

using Complex = std::complex<double>;

using testing_data::FuelCell;
using testing_data::FuelCellMask;
using testing_data::Manipulator;
using testing_data::ManipulatorMask;
using testing_data::PaperFuelCellK;
using testing_data::PaperManipulatorK;

Eigen::VectorXcd Spectrum(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& K) {
  return Eigen::EigenSolver<Eigen::MatrixXd>(A - B * K, false).eigenvalues();
}

double MaxRelativeError(const Eigen::VectorXcd& achieved, const Eigen::VectorXcd& requested) {
  const Eigen::VectorXcd matched = MatchPoles(achieved, requested);
  double worst = 0;
  for (Eigen::Index j = 0; j < requested.size(); ++j)
    worst = std::max(worst, std::abs(matched(j) - requested(j)) / std::abs(requested(j)));
  return worst;
}

double NearestSolution(const StructuredPlacementResult& r, const Eigen::MatrixXd& K) {
  double best = 1e300;
  for (const auto& s : r.solutions) best = std::min(best, (s - K).norm() / K.norm());
  return best;
}

// The paper's printed manipulator spectrum (§5.2.2).
Eigen::VectorXcd PrintedManipulatorSpectrum() {
  Eigen::VectorXcd p(6);
  p << -0.96949, -1853.2, -1763.9, -293.12, Complex(-1.0175, 2.8835e-2), Complex(-1.0175, -2.8835e-2);
  return p;
}

TEST(StructuredPlacementTest, FuelCellSpectrumOfPaperGainsGivesBackTheGains) {
  Eigen::MatrixXd A, B;
  FuelCell(&A, &B);
  const Eigen::MatrixXd K = PaperFuelCellK();
  const Eigen::VectorXcd poles = Spectrum(A, B, K);  // −451.88…, −452.92…, −56.15…
  StructuredPlacementOptions options;
  options.multistarts = 64;
  const StructuredPlacementResult r = PlaceStructured(A, B, FuelCellMask(), poles, options);
  ASSERT_TRUE(r.reachable) << r.message;
  EXPECT_LE(r.max_relative_pole_error, 1e-12);
  EXPECT_LE(r.residual_max, options.reachable_tolerance);
  // With a diagonal mask the spectrum is {−B_ii k_i}: each of the 3! pairings is an exact
  // solution, so the paper's K is one of them, not "the" answer.
  EXPECT_LE(NearestSolution(r, K), 1e-9) << r.message;
  // A − BK is triangular: solved block by block, exhaustively over the 3! pairings.
  EXPECT_TRUE(r.decomposed);
  EXPECT_EQ(r.distinct_solutions, 6);
  for (const auto& S : r.solutions) {
    EXPECT_TRUE(RespectsMask(S, FuelCellMask()));
    EXPECT_LE(MaxRelativeError(Spectrum(A, B, S), poles), 1e-11);
  }
  // A reference inside the paper gains' basin selects them.
  options.reference_K = Eigen::MatrixXd(K * 1.0001);
  const StructuredPlacementResult near = PlaceStructured(A, B, FuelCellMask(), poles, options);
  ASSERT_TRUE(near.reachable);
  EXPECT_LE((near.K - K).norm() / K.norm(), 1e-9) << near.K;
  // The swapped pairing of −451.88 and −452.92 is selected by a reference next to it.
  Eigen::MatrixXd swapped = K;
  swapped(0, 0) = 452.92 / B(0, 0);
  swapped(1, 1) = 451.88 / B(1, 1);
  options.reference_K = swapped;
  const StructuredPlacementResult other = PlaceStructured(A, B, FuelCellMask(), poles, options);
  ASSERT_TRUE(other.reachable);
  EXPECT_GT((other.K - K).norm() / K.norm(), 1e-4);
  EXPECT_LE(MaxRelativeError(Spectrum(A, B, other.K), poles), 1e-11);
}

TEST(StructuredPlacementTest, ManipulatorSpectrumOfPaperGainsGivesBackTheGains) {
  Eigen::MatrixXd A, B;
  Manipulator(&A, &B);
  const Eigen::MatrixXd K = PaperManipulatorK();
  const Eigen::VectorXcd poles = Spectrum(A, B, K);  // spread −1.0005 … −1853.4
  ASSERT_GT(poles.cwiseAbs().maxCoeff() / poles.cwiseAbs().minCoeff(), 1e3);
  StructuredPlacementOptions options;
  options.multistarts = 64;
  const StructuredPlacementResult r = PlaceStructured(A, B, ManipulatorMask(), poles, options);
  ASSERT_TRUE(r.reachable) << r.message;
  EXPECT_LE(NearestSolution(r, K), 1e-9) << r.message;
  // Three decoupled double integrators, six distinct real poles: any two poles per block are
  // reachable, so all 6!/2³ = 90 pairings are exact solutions; the short per-block multistart
  // finds most of them (not guaranteed all).
  EXPECT_TRUE(r.decomposed);
  EXPECT_GE(r.distinct_solutions, 2);
  EXPECT_LE(r.distinct_solutions, 90);
  // Every exact solution reproduces the spectrum to the reachability tolerance (poles −1.00054 and
  // −1.00057 of different blocks are 3e-5 apart, so r ≈ relative error only to within that gap).
  for (const auto& S : r.solutions) EXPECT_LE(MaxRelativeError(Spectrum(A, B, S), poles), options.reachable_tolerance);
  options.reference_K = Eigen::MatrixXd(K * (1 + 1e-7));
  const StructuredPlacementResult near = PlaceStructured(A, B, ManipulatorMask(), poles, options);
  ASSERT_TRUE(near.reachable);
  EXPECT_LE((near.K - K).norm() / K.norm(), 1e-9);
  EXPECT_TRUE(RespectsMask(near.K, ManipulatorMask()));
}

TEST(StructuredPlacementTest, PaperPrintedManipulatorSpectrumIsNotTheSpectrumOfItsGains) {
  Eigen::MatrixXd A, B;
  Manipulator(&A, &B);
  const Eigen::MatrixXd K = PaperManipulatorK();
  const Eigen::VectorXcd printed = PrintedManipulatorSpectrum();
  const Eigen::VectorXcd actual = Spectrum(A, B, K);
  // Each block is s² + (k/b)s + k/b: roots −1853.4, −1.0005 (u1), −293.12, −1.0034 (u2),
  // −1763.7, −1.0006 (u3), all real; the paper prints −1853.2, −1763.9, −0.96949 and a complex
  // pair — far beyond rounding to five digits.
  EXPECT_LE(actual.imag().cwiseAbs().maxCoeff(), 1e-9 * actual.cwiseAbs().maxCoeff());
  EXPECT_GT(printed.imag().cwiseAbs().maxCoeff(), 0.02);
  EXPECT_GT(MaxRelativeError(actual, printed), 1e-2);
  EXPECT_NEAR(MatchPoles(actual, printed)(1).real(), -1853.4, 0.05);

  // The printed spectrum is reachable with the mask, but only by gains far from the paper's:
  // the complex pair needs one block with both poles near −1 (gains of order 1/b).
  StructuredPlacementOptions options;
  options.multistarts = 64;
  options.reference_K = K;
  const StructuredPlacementResult r = PlaceStructured(A, B, ManipulatorMask(), printed, options);
  ASSERT_TRUE(r.reachable) << r.message;
  EXPECT_LE(MaxRelativeError(r.achieved, printed), 1e-9);
  EXPECT_GT(NearestSolution(r, K), 0.5);
  // The complex pair shares a block (3 choices), the four real poles fill the other two (6 ways).
  EXPECT_GE(r.distinct_solutions, 1);
  EXPECT_LE(r.distinct_solutions, 18);
  EXPECT_TRUE(RespectsMask(r.K, ManipulatorMask()));
}

TEST(StructuredPlacementTest, ComplexSpectrumIsUnreachableWithDiagonalFuelCellMask) {
  Eigen::MatrixXd A, B;
  FuelCell(&A, &B);
  Eigen::VectorXcd poles(3);
  poles << Complex(-100, 50), Complex(-100, -50), -56;
  const StructuredPlacementOptions options;
  const StructuredPlacementResult r = PlaceStructured(A, B, FuelCellMask(), poles, options);
  EXPECT_FALSE(r.reachable);
  EXPECT_GT(r.residual_max, options.reachable_tolerance);
  EXPECT_GT(r.max_relative_pole_error, 1e-3);
  EXPECT_NE(r.message.find("NOT reachable"), std::string::npos) << r.message;
  EXPECT_TRUE(r.solutions.empty());
  // A − BK is upper triangular for a diagonal K: the closest achieved spectrum is real, and it
  // is the spectrum of the returned K.
  EXPECT_TRUE(RespectsMask(r.K, FuelCellMask()));
  EXPECT_LE(r.achieved.imag().cwiseAbs().maxCoeff(), 1e-9 * r.achieved.cwiseAbs().maxCoeff());
  EXPECT_LE(MaxRelativeError(Spectrum(A, B, r.K), r.achieved), 1e-12);
  EXPECT_EQ(r.requested, poles);
}

TEST(StructuredPlacementTest, VelocityOnlyManipulatorMaskCannotMoveTheOriginPoles) {
  Eigen::MatrixXd A, B;
  Manipulator(&A, &B);
  const GainMask velocity_only = MaskFromLists(3, 6, {{1}, {3}, {5}});
  Eigen::VectorXcd poles(6);
  poles << -1, -2, -3, -4, -5, -6;
  const StructuredPlacementResult r = PlaceStructured(A, B, velocity_only, poles);
  EXPECT_FALSE(r.reachable) << r.message;
  // Each block is s(s + b k): three poles stay at 0 whatever the gains.
  int at_origin = 0;
  for (Eigen::Index i = 0; i < r.achieved.size(); ++i) at_origin += std::abs(r.achieved(i)) < 1e-12 ? 1 : 0;
  EXPECT_EQ(at_origin, 3);
}

TEST(StructuredPlacementTest, RepeatedPoleUsesTaylorResidualsAndSatisfiesCayleyHamilton) {
  Eigen::MatrixXd A, B;
  FuelCell(&A, &B);
  const Eigen::VectorXcd poles = Eigen::VectorXcd::Constant(3, Complex(-50, 0));
  const StructuredPlacementResult r = PlaceStructured(A, B, FullMask(3, 3), poles);
  ASSERT_TRUE(r.reachable) << r.message;
  // p(s) = (s + 50)³  ⟺  (A_C + 50 I)³ = 0 (Cayley–Hamilton), checked relative to the data.
  const Eigen::MatrixXd shifted = A - B * r.K + 50 * Eigen::MatrixXd::Identity(3, 3);
  const double scale = std::pow(shifted.norm() + 50, 3);
  EXPECT_LE((shifted * shifted * shifted).norm(), 1e-7 * scale);
  // A triple eigenvalue of a non-derogatory matrix is perturbed by O(ε^{1/3}): the eigen-solver
  // error is large although the characteristic polynomial is right.
  EXPECT_LE(r.max_relative_pole_error, 1e-2);
}

TEST(StructuredPlacementTest, ComplexPairsOnManipulatorBlocks) {
  Eigen::MatrixXd A, B;
  Manipulator(&A, &B);
  Eigen::VectorXcd poles(6);
  poles << Complex(-2, 1), Complex(-2, -1), Complex(-30, 20), Complex(-30, -20), -10, -400;
  const StructuredPlacementResult r = PlaceStructured(A, B, ManipulatorMask(), poles);
  ASSERT_TRUE(r.reachable) << r.message;
  EXPECT_LE(MaxRelativeError(Spectrum(A, B, r.K), poles), 1e-9);
  EXPECT_LE(MaxRelativeError(r.achieved, poles), 1e-9);
  EXPECT_LE(r.distinct_solutions, 6);  // each pair or the real couple in each block: 3!
}

TEST(StructuredPlacementTest, SameSeedSameResult) {
  Eigen::MatrixXd A, B;
  Manipulator(&A, &B);
  const Eigen::VectorXcd poles = Spectrum(A, B, PaperManipulatorK());
  StructuredPlacementOptions options;
  options.seed = 42;
  const auto a = PlaceStructured(A, B, ManipulatorMask(), poles, options);
  const auto b = PlaceStructured(A, B, ManipulatorMask(), poles, options);
  EXPECT_EQ(a.K, b.K);
  EXPECT_GT(a.starts_used, 0);
}

TEST(StructuredPlacementTest, BadInputThrowsAndOptionsNameTheField) {
  Eigen::MatrixXd A, B;
  FuelCell(&A, &B);
  Eigen::VectorXcd not_closed(3);
  not_closed << Complex(-1, 1), -2, -3;
  EXPECT_THROW(PlaceStructured(A, B, FuelCellMask(), not_closed), InputError);
  EXPECT_THROW(PlaceStructured(A, B, FuelCellMask(), Eigen::VectorXcd::Constant(2, -1.0)), InputError);
  EXPECT_THROW(PlaceStructured(A, B, FullMask(2, 3), Eigen::VectorXcd::Constant(3, -1.0)), InputError);
  EXPECT_THROW(PlaceStructured(A, B, GainMask::Constant(3, 3, false), Eigen::VectorXcd::Constant(3, -1.0)), InputError);
  StructuredPlacementOptions options;
  options.multistarts = 0;
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("multistarts"), std::string::npos);
  EXPECT_THROW(PlaceStructured(A, B, FuelCellMask(), Eigen::VectorXcd::Constant(3, -1.0), options), InputError);
  options = {};
  options.reachable_tolerance = 2;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("reachable_tolerance"), std::string::npos);
  EXPECT_TRUE(StructuredPlacementOptions{}.IsValid(&error));
}

}  // namespace
}  // namespace stabilis::design
