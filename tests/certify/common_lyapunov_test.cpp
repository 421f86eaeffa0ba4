// The semidefinite programs of the common Lyapunov search (common_lyapunov.hpp), checked against
// what is known without an SDP solver: closed forms (a normal stable matrix has R = I, condition
// 1), the Shorten–Narendra criterion for a common quadratic Lyapunov function of two 2×2 Hurwitz
// matrices, and a brute-force grid over 2×2 R. Every R returned is checked on the LMIs themselves.
#include "stabilis/certify/common_lyapunov.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "stabilis/model/error.hpp"

namespace stabilis::certify {
namespace {

// λ_min of −(AᵀR + RA + sR).
double LmiLowest(const Eigen::MatrixXd& A, const Eigen::MatrixXd& R, double shift) {
  const Eigen::MatrixXd S = -(A.transpose() * R + R * A + shift * R);
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (S + S.transpose())).eigenvalues()(0);
}

double CommonAbscissa(const Eigen::MatrixXd& A) {
  return Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues().real().maxCoeff();
}

TEST(CommonLyapunovSdp, OneStableMatrixHasASlackAndTheLmisHold) {
  Eigen::MatrixXd A(3, 3);
  A << -1, 2, 0, 0, -3, 1, 1, 0, -2;
  ASSERT_LT(CommonAbscissa(A), 0);
  const LyapunovLmiSolution s = MaximiseLyapunovSlack({A}, 0.1, 1e4);
  ASSERT_TRUE(s.solved) << s.status;
  EXPECT_GT(s.objective, 0);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(s.R).eigenvalues()(0), 1 - 1e-6);
  EXPECT_GT(LmiLowest(A, s.R, 0.1), 0);
}

TEST(CommonLyapunovSdp, AnUnstableMatrixHasNoSlack) {
  Eigen::MatrixXd A(2, 2);
  A << 0.5, 1, 0, -1;  // eigenvalue +0.5: no R ≻ 0 with AᵀR + RA ≺ 0
  const LyapunovLmiSolution s = MaximiseLyapunovSlack({A}, 1e-3, 1e4);
  EXPECT_LE(s.objective, 1e-9) << s.status;
}

TEST(CommonLyapunovSdp, ANormalStableMatrixIsBestConditionedByTheIdentity) {
  // A = −2I + skew: AᵀI + IA = −4I, so R = I solves every shift below 4 with condition 1.
  Eigen::MatrixXd A(3, 3);
  A << -2, 1, -3, -1, -2, 0.5, 3, -0.5, -2;
  const LyapunovLmiSolution s = MinimiseLyapunovCondition({A}, 2.0);
  ASSERT_TRUE(s.solved) << s.status;
  EXPECT_NEAR(s.objective, 1.0, 1e-4);
  const Eigen::VectorXd eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(s.R).eigenvalues();
  EXPECT_LT(eig(2) / eig(0), 1 + 1e-4);
}

// Shorten & Narendra (IEEE TAC 44, 1999): two 2×2 Hurwitz A1, A2 have a common quadratic Lyapunov
// function iff A1 + γA2 and A1 + γA2⁻¹ are Hurwitz for every γ > 0. Checked on a fine grid of γ
// (log-spaced, 1e-4 … 1e4); the margin says how far from the boundary the pair is.
double ShortenNarendraMargin(const Eigen::Matrix2d& A1, const Eigen::Matrix2d& A2) {
  double worst = -std::numeric_limits<double>::infinity();
  const Eigen::Matrix2d A2_inv = A2.inverse();
  for (int k = 0; k <= 4000; ++k) {
    const double g = std::pow(10.0, -4 + 8.0 * k / 4000);
    worst = std::max(worst, CommonAbscissa((A1 + g * A2) / (1 + g)));
    worst = std::max(worst, CommonAbscissa((A1 + g * A2_inv) / (1 + g)));
  }
  return worst;  // < 0: a common quadratic Lyapunov function exists
}

TEST(CommonLyapunovSdp, AgreesWithShortenNarendraOnRandomPairs) {
  std::mt19937 gen(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  int exists = 0, not_exists = 0;
  for (int trial = 0; trial < 400 && (exists < 25 || not_exists < 25); ++trial) {
    Eigen::Matrix2d A1, A2;
    for (Eigen::Matrix2d* A : {&A1, &A2}) {
      do {
        *A << normal(gen), 3 * normal(gen), 3 * normal(gen), normal(gen);
      } while (!(CommonAbscissa(*A) < -0.05));
    }
    const double margin = ShortenNarendraMargin(A1, A2);
    if (std::abs(margin) < 0.02) continue;  // too close to the boundary for either side to decide
    const LyapunovLmiSolution s = MaximiseLyapunovSlack({A1, A2}, 1e-9, 1e6);
    ASSERT_TRUE(s.solved) << s.status;
    if (margin < 0) {
      ++exists;
      EXPECT_GT(s.objective, 0) << "pair " << trial << ": a common function exists (margin "
                                << margin << ")";
      EXPECT_GT(LmiLowest(A1, s.R, 0), 0);
      EXPECT_GT(LmiLowest(A2, s.R, 0), 0);
    } else {
      ++not_exists;
      EXPECT_LE(s.objective, 1e-9) << "pair " << trial << ": none exists (margin " << margin << ")";
    }
  }
  EXPECT_GE(exists, 10);
  EXPECT_GE(not_exists, 10);
}

// max over R = [[1, r], [r, q]] ≻ 0 of min_v λ_min(−(A_vᵀR + RA_v), R): the largest common shift,
// by a grid (a lower bound that converges to it).
double GridShiftMax(const std::vector<Eigen::MatrixXd>& A) {
  double best = -std::numeric_limits<double>::infinity();
  for (int i = 0; i <= 200; ++i) {
    for (int j = 0; j <= 300; ++j) {
      const double q = std::pow(10.0, -3 + 6.0 * j / 300);
      const double r = (-1 + 2.0 * i / 200) * std::sqrt(q);
      Eigen::Matrix2d R;
      R << 1, r, r, q;
      if (!(1 * q - r * r > 1e-12)) continue;
      double worst = std::numeric_limits<double>::infinity();
      for (const Eigen::MatrixXd& a : A) {
        const Eigen::MatrixXd N = -(a.transpose() * R + R * a);
        worst = std::min(worst, Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd>(
                                    N, Eigen::MatrixXd(R), Eigen::EigenvaluesOnly)
                                    .eigenvalues()(0));
      }
      best = std::max(best, worst);
    }
  }
  return best;
}

TEST(CommonLyapunovSdp, TheLargestFeasibleShiftMatchesAGrid) {
  // ẍ + ẋ + w x = 0 with w in [8, 12]: the vertices and the nominal w = 10.
  std::vector<Eigen::MatrixXd> A;
  for (double w : {10.0, 8.0, 12.0}) {
    Eigen::MatrixXd a(2, 2);
    a << 0, 1, -w, -1;
    A.push_back(a);
  }
  const double grid = GridShiftMax(A);
  ASSERT_GT(grid, 0.2);
  // Bisection of the slack's sign, as SearchCommonLyapunov does.
  double lo = 0, hi = -2 * CommonAbscissa(A[0]);
  for (int step = 0; step < 30; ++step) {
    const double mid = 0.5 * (lo + hi);
    (MaximiseLyapunovSlack(A, mid, 1e4).objective > 1e-9 ? lo : hi) = mid;
  }
  EXPECT_NEAR(lo, grid, 0.01 * grid) << "grid " << grid;
  EXPECT_GE(lo, grid - 1e-3 * grid);  // the grid is a lower bound
  // The best-conditioned R just below it satisfies every LMI.
  const LyapunovLmiSolution s = MinimiseLyapunovCondition(A, 0.9 * lo);
  ASSERT_TRUE(s.solved) << s.status;
  for (const Eigen::MatrixXd& a : A)
    EXPECT_GT(LmiLowest(a, s.R, 0.9 * lo), -1e-7 * s.R.norm() * a.norm());
}

TEST(CommonLyapunovSdp, RejectsBadInput) {
  EXPECT_THROW(MaximiseLyapunovSlack({}, 0.1, 10), PreconditionError);
  EXPECT_THROW(MaximiseLyapunovSlack({Eigen::MatrixXd::Identity(2, 3)}, 0.1, 10),
               PreconditionError);
  EXPECT_THROW(MaximiseLyapunovSlack({-Eigen::MatrixXd::Identity(2, 2)}, 0.1, 0.5),
               PreconditionError);
  EXPECT_THROW(MinimiseLyapunovCondition(
                   {-Eigen::MatrixXd::Identity(2, 2), -Eigen::MatrixXd::Identity(3, 3)}, 0.1),
               PreconditionError);
  CommonLyapunovOptions options;
  options.decay_fraction = 1.0;
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("decay_fraction"), std::string::npos);
}

}  // namespace
}  // namespace stabilis::certify
