// Tests of robust pole placement: achieved poles within a tolerance scaled by the eigenvector
// conditioning (Bauer–Fike), the reported figures against independent recomputation,
// monotone |det X|, repeated poles, and every refusal path.
#include "stabilis/design/pole_placement.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <limits>
#include <random>
#include <string>

namespace stabilis::design {
namespace {

using Complex = std::complex<double>;
constexpr double kEps = std::numeric_limits<double>::epsilon();

struct System {
  Eigen::MatrixXd A, B;
  Eigen::VectorXcd poles;
};

// Gaussian (A, B) (controllable with probability one) and poles: `num_pairs` conjugate pairs
// with real part in [−5, −0.5] and imaginary part in [0.5, 5], the rest real in [−5, −0.5].
System RandomSystem(int n, int m, int num_pairs, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(0.5, 5.0);
  System s;
  s.A = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return normal(rng); });
  s.B = Eigen::MatrixXd::NullaryExpr(n, m, [&] { return normal(rng); });
  s.poles.resize(n);
  int k = 0;
  for (int p = 0; p < num_pairs; ++p) {
    const Complex lambda(-uniform(rng), uniform(rng));
    s.poles(k++) = lambda;
    s.poles(k++) = std::conj(lambda);
  }
  while (k < n) s.poles(k++) = -uniform(rng);
  return s;
}

// Bauer–Fike: a backward error E of A − B K moves each pole by at most κ₂(X)‖E‖₂, and E is
// a rounding-level multiple of ‖A‖ + ‖B‖‖K‖. Measured on the cases below, the worst error is
// 0.7 × ε κ (‖A‖_F + ‖B‖_F ‖K‖_F) at n = 3 and 0.004 × that at n = 50; 10 leaves a margin
// that still fails a gain off by a relative 1e-13 on a well-conditioned problem.
double PoleTolerance(const System& s, const PolePlacementResult& r) {
  return 10.0 * kEps * r.eigenvector_condition * (s.A.norm() + s.B.norm() * r.K.norm());
}

// Independent check of every pole, of the reported error figure, and of κ(X) and |det X|
// recomputed from the eigenvectors of A − B K (unique up to scale for distinct poles).
void ExpectPlaced(const System& s, const PolePlacementResult& r, bool distinct_poles) {
  const Eigen::Index n = s.A.rows();
  ASSERT_TRUE(r.success) << r.message;
  ASSERT_EQ(r.K.rows(), s.B.cols());
  ASSERT_EQ(r.K.cols(), n);
  ASSERT_TRUE(r.K.allFinite());
  const Eigen::MatrixXd A_C = s.A - s.B * r.K;
  const double tolerance = PoleTolerance(s, r);
  Eigen::EigenSolver<Eigen::MatrixXd> eig(A_C);
  const Eigen::VectorXcd lambda = eig.eigenvalues();
  // Every requested pole has an eigenvalue of A − B K within the tolerance (and back).
  for (Eigen::Index k = 0; k < n; ++k) {
    EXPECT_LE((lambda.array() - s.poles(k)).abs().minCoeff(), tolerance)
        << "requested " << s.poles(k);
    EXPECT_LE((s.poles.array() - lambda(k)).abs().minCoeff(), tolerance)
        << "achieved " << lambda(k);
    EXPECT_LE(std::abs(r.achieved(k) - s.poles(k)), tolerance) << "matched pole " << k;
  }
  double max_rel = 0;
  const double scale = s.poles.cwiseAbs().maxCoeff();
  for (Eigen::Index k = 0; k < n; ++k) {
    max_rel = std::max(max_rel, std::abs(r.achieved(k) - s.poles(k)) /
                                    std::max(std::abs(s.poles(k)), std::sqrt(kEps) * scale));
  }
  EXPECT_NEAR(r.max_relative_pole_error, max_rel, 1e-12 + 1e-9 * max_rel);
  EXPECT_GE(r.eigenvector_condition, 1.0 - 1e-12);
  EXPECT_GT(r.abs_det_X, 0.0);
  EXPECT_LE(r.abs_det_X, 1.0 + 1e-12);  // Hadamard, unit columns
  if (distinct_poles) {
    Eigen::MatrixXcd V = eig.eigenvectors();
    V.colwise().normalize();
    const Eigen::VectorXd sigma = Eigen::JacobiSVD<Eigen::MatrixXcd>(V).singularValues();
    const double kappa = sigma(0) / sigma(n - 1);
    EXPECT_NEAR(r.eigenvector_condition, kappa, 1e-6 * kappa * r.eigenvector_condition);
    EXPECT_NEAR(r.abs_det_X, std::abs(V.determinant()),
                1e-6 * r.eigenvector_condition * r.abs_det_X);
  }
}

TEST(PolePlacementTest, KnvExampleOne) {
  // KNV 1985 §4 example 1 (also scipy's place_poles docstring): n = 4, m = 2, real poles.
  System s;
  s.A.resize(4, 4);
  s.A << 1.380, -0.2077, 6.715, -5.676, -0.5814, -4.290, 0, 0.6750, 1.067, 4.273, -6.654, 5.893,
      0.0480, 4.273, 1.343, -2.104;
  s.B.resize(4, 2);
  s.B << 0, 5.679, 1.136, 1.136, 0, 0, -3.146, 0;
  s.poles.resize(4);
  s.poles << -0.2, -0.5, -5.0566, -8.6659;
  for (PolePlacementMethod method : {PolePlacementMethod::kTitsYang, PolePlacementMethod::kKnv0}) {
    PolePlacementOptions options;
    options.method = method;
    const PolePlacementResult r = PlacePoles(s.A, s.B, s.poles, options);
    SCOPED_TRACE(r.BriefReport());
    ExpectPlaced(s, r, true);
    EXPECT_TRUE(r.converged);
    EXPECT_GE(r.abs_det_X, r.initial_abs_det_X * (1 - 1e-12));
    EXPECT_LT(r.eigenvector_condition, 100.0);  // the robust solution is well conditioned
  }
}

TEST(PolePlacementTest, ComplexPolesScipyExample) {
  // scipy's place_poles complex example: A is nilpotent, B selects states 3 and 4.
  System s;
  s.A = Eigen::MatrixXd::Zero(4, 4);
  s.A(0, 1) = 7.0 / 3.0;
  s.A(1, 3) = 7.0 / 9.0;
  s.B = Eigen::MatrixXd::Zero(4, 2);
  s.B(2, 0) = 1;
  s.B(3, 1) = 1;
  s.poles.resize(4);
  s.poles << Complex(-1.0 / 3, 0), Complex(-2.0 / 3, 1.0 / 3), Complex(-1.0, 0),
      Complex(-2.0 / 3, -1.0 / 3);
  const PolePlacementResult r = PlacePoles(s.A, s.B, s.poles);
  SCOPED_TRACE(r.BriefReport());
  ExpectPlaced(s, r, true);
  // `requested` keeps the caller's order; `achieved` is matched to it.
  EXPECT_EQ(r.requested, s.poles);
}

struct RandomCase {
  int n, m, pairs;
};

class RandomPlacementTest : public ::testing::TestWithParam<RandomCase> {};

TEST_P(RandomPlacementTest, PlacesPolesAndImprovesConditioning) {
  const RandomCase c = GetParam();
  const unsigned seeds = c.n >= 35 ? 1 : 3;  // the large cases dominate the run time
  for (unsigned seed = 1; seed <= seeds; ++seed) {
    const System s = RandomSystem(c.n, c.m, c.pairs, 1000 * c.n + seed);
    for (PolePlacementMethod method :
         {PolePlacementMethod::kTitsYang, PolePlacementMethod::kKnv0}) {
      PolePlacementOptions options;
      options.method = method;
      const PolePlacementResult r = PlacePoles(s.A, s.B, s.poles, options);
      SCOPED_TRACE(r.BriefReport());
      ExpectPlaced(s, r, true);
      // Each update maximises |det X| over the columns it changes: never a decrease.
      EXPECT_GE(r.abs_det_X, r.initial_abs_det_X * (1 - 1e-9));
      EXPECT_LE(r.iterations, options.max_iterations);
      if (c.m > 1 && c.m < c.n) {
        EXPECT_GE(r.iterations, 1);
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Sizes, RandomPlacementTest,
                         ::testing::Values(RandomCase{2, 1, 1}, RandomCase{3, 2, 0},
                                           RandomCase{5, 1, 2}, RandomCase{6, 3, 2},
                                           RandomCase{7, 3, 3}, RandomCase{10, 4, 0},
                                           RandomCase{12, 12, 3}, RandomCase{20, 5, 5},
                                           RandomCase{35, 7, 10}, RandomCase{50, 10, 12},
                                           RandomCase{50, 10, 25}));

TEST(PolePlacementTest, OptimisationBeatsTheStartingEigenvectors) {
  // With room to optimise (m = 5), the sweeps must improve the random start noticeably.
  const System s = RandomSystem(20, 5, 4, 77);
  PolePlacementOptions one_start;
  one_start.num_starts = 1;
  PolePlacementOptions no_sweeps = one_start;
  no_sweeps.max_iterations = 0;
  const PolePlacementResult start = PlacePoles(s.A, s.B, s.poles, no_sweeps);
  const PolePlacementResult tuned = PlacePoles(s.A, s.B, s.poles, one_start);
  const PolePlacementResult best = PlacePoles(s.A, s.B, s.poles);  // three starts
  ExpectPlaced(s, best, true);
  EXPECT_GE(best.abs_det_X, tuned.abs_det_X * (1 - 1e-12));  // start 0 is among the three
  ExpectPlaced(s, start, true);
  ExpectPlaced(s, tuned, true);
  EXPECT_EQ(start.iterations, 0);
  EXPECT_DOUBLE_EQ(start.abs_det_X, start.initial_abs_det_X);
  EXPECT_NEAR(tuned.initial_abs_det_X, start.abs_det_X, 1e-9 * start.abs_det_X);
  EXPECT_GT(tuned.abs_det_X, 10.0 * start.abs_det_X);
  EXPECT_LT(tuned.eigenvector_condition, start.eigenvector_condition);
}

TEST(PolePlacementTest, StartsOnThreadsGiveOneGainEveryCall) {
  // From n = 16 the three starts run on threads of their own and are picked in order: whichever
  // thread finishes first, the gain is the same to the bit.
  const System s = RandomSystem(24, 4, 5, 91);
  const PolePlacementResult first = PlacePoles(s.A, s.B, s.poles);
  ExpectPlaced(s, first, true);
  for (int call = 0; call < 5; ++call) {
    const PolePlacementResult again = PlacePoles(s.A, s.B, s.poles);
    EXPECT_TRUE(again.K == first.K) << "call " << call;
    EXPECT_EQ(again.iterations, first.iterations);
  }
}

TEST(PolePlacementTest, RepeatedPolesUpToRankB) {
  System s = RandomSystem(6, 3, 0, 5);
  s.poles.resize(6);
  s.poles << -1, -1, -1, -2, -2, -3;  // multiplicity 3 = rank B
  const PolePlacementResult r = PlacePoles(s.A, s.B, s.poles);
  SCOPED_TRACE(r.BriefReport());
  ExpectPlaced(s, r, false);
  // A − B K is diagonalisable with independent eigenvectors for the triple pole, so the
  // rank of (A_C + I) is exactly 3: the pole is semisimple, not a Jordan block.
  const Eigen::MatrixXd A_C = s.A - s.B * r.K;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A_C + Eigen::MatrixXd::Identity(6, 6));
  const Eigen::VectorXd sigma = svd.singularValues();
  EXPECT_LT(sigma(3), 1e3 * kEps * r.eigenvector_condition * sigma(0));
  EXPECT_GT(sigma(2), 1e-3 * sigma(0));
  EXPECT_LT(r.eigenvector_condition, 1e4);
}

TEST(PolePlacementTest, RepeatedComplexPairs) {
  System s = RandomSystem(6, 2, 0, 9);
  const Complex lambda(-1.0, 2.0);
  s.poles << lambda, std::conj(lambda), lambda, std::conj(lambda), -3, -4;
  const PolePlacementResult r = PlacePoles(s.A, s.B, s.poles);
  SCOPED_TRACE(r.BriefReport());
  ExpectPlaced(s, r, false);
}

TEST(PolePlacementTest, FullRankBIsExactAndUnitary) {
  const System s = RandomSystem(5, 5, 2, 3);
  const PolePlacementResult r = PlacePoles(s.A, s.B, s.poles);
  ExpectPlaced(s, r, true);
  EXPECT_NEAR(r.eigenvector_condition, 1.0, 1e-12);
  EXPECT_NEAR(r.abs_det_X, 1.0, 1e-12);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_TRUE(r.converged);
}

TEST(PolePlacementTest, RankDeficientBUsesItsRank) {
  // Three inputs but the third is the sum of the first two: rank B = 2.
  System s = RandomSystem(6, 3, 1, 21);
  s.B.col(2) = s.B.col(0) + s.B.col(1);
  const PolePlacementResult r = PlacePoles(s.A, s.B, s.poles);
  ExpectPlaced(s, r, true);
  // The eigenvector method can repeat a pole only rank B = 2 times, not m = 3 times: a triple
  // pole goes to the Schur path (tests/design/pole_placement_repeated_test.cpp).
  s.poles << -1, -1, -1, -2, Complex(-1, 1), Complex(-1, -1);
  const PolePlacementResult triple = PlacePoles(s.A, s.B, s.poles);
  EXPECT_TRUE(triple.success);
  EXPECT_EQ(triple.path, PlacementPath::kSchur);
  EXPECT_NE(triple.fallback_reason.find("rank(B) = 2"), std::string::npos)
      << triple.fallback_reason;
}

// (A, B) with an uncontrollable mode at 0.7: the third state is neither driven nor coupled.
System UncontrollableSystem() {
  System s = RandomSystem(4, 2, 0, 11);
  s.A.row(2).setZero();
  s.A.col(2).setZero();
  s.A(2, 2) = 0.7;
  s.B.row(2).setZero();
  // Mix the states orthogonally so that the mode is not visible in the sparsity.
  const Eigen::MatrixXd T =
      Eigen::HouseholderQR<Eigen::MatrixXd>(RandomSystem(4, 1, 0, 12).A).householderQ();
  s.A = T * s.A * T.transpose();
  s.B = T * s.B;
  s.poles.resize(4);
  s.poles << -1, -2, -3, -4;
  return s;
}

TEST(PolePlacementTest, UncontrollableModeIsRefusedAndNamed) {
  const System s = UncontrollableSystem();
  try {
    PlacePoles(s.A, s.B, s.poles);
    FAIL() << "an uncontrollable mode that is not requested must be refused";
  } catch (const UncontrollableModeError& e) {
    ASSERT_EQ(e.modes().size(), 1);
    EXPECT_NEAR(e.modes()(0).real(), 0.7, 1e-10);
    EXPECT_NEAR(e.modes()(0).imag(), 0.0, 1e-10);
    EXPECT_EQ(std::string(e.what()).rfind("PlacePoles:", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find("0.7"), std::string::npos) << e.what();
  }
  // It is also a std::invalid_argument for callers that do not care which mode.
  EXPECT_THROW(PlacePoles(s.A, s.B, s.poles), std::invalid_argument);
}

TEST(PolePlacementTest, UncontrollableModeThatIsRequestedIsKept) {
  System s = UncontrollableSystem();
  s.poles << -1, 0.7, -3, -4;
  const PolePlacementResult r = PlacePoles(s.A, s.B, s.poles);
  SCOPED_TRACE(r.BriefReport());
  ExpectPlaced(s, r, true);
}

void ExpectInvalid(const System& s, const std::string& fragment,
                   const PolePlacementOptions& options = {}) {
  try {
    PlacePoles(s.A, s.B, s.poles, options);
    FAIL() << "expected std::invalid_argument containing '" << fragment << "'";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("PlacePoles:", 0), 0u) << what;
    EXPECT_NE(what.find(fragment), std::string::npos) << what;
  }
}

TEST(PolePlacementTest, BadRequestsThrow) {
  const System good = RandomSystem(4, 2, 1, 8);
  System s = good;
  s.poles(0) = Complex(-1, 1);  // its conjugate is missing
  s.poles(1) = Complex(-2, 0);
  ExpectInvalid(s, "conjugate");
  s = good;
  s.poles.conservativeResize(3);
  ExpectInvalid(s, "4 poles expected");
  s = good;
  s.A.conservativeResize(4, 3);
  ExpectInvalid(s, "square");
  s = good;
  s.B.conservativeResize(3, 2);
  ExpectInvalid(s, "B must be 4xm");
  s = good;
  s.A(1, 1) = std::numeric_limits<double>::quiet_NaN();
  ExpectInvalid(s, "non-finite");
  s = good;
  s.B.setZero();
  ExpectInvalid(s, "rank 0");
  PolePlacementOptions options;
  options.tolerance = 1.5;
  ExpectInvalid(good, "tolerance", options);
}

TEST(PolePlacementOptionsTest, ValidationNamesTheField) {
  PolePlacementOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error));
  options.max_iterations = -1;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("max_iterations"), std::string::npos);
  options = {};
  options.rank_tolerance = 0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("rank_tolerance"), std::string::npos);
  options = {};
  options.num_starts = 0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("num_starts"), std::string::npos);
  options = {};
  options.mode_match_tolerance = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(options.IsValid(nullptr));
}

TEST(PolePlacementOptionsTest, MethodStringsRoundTrip) {
  for (PolePlacementMethod method : {PolePlacementMethod::kTitsYang, PolePlacementMethod::kKnv0}) {
    PolePlacementMethod parsed = method == PolePlacementMethod::kKnv0
                                     ? PolePlacementMethod::kTitsYang
                                     : PolePlacementMethod::kKnv0;
    EXPECT_TRUE(StringToPolePlacementMethod(ToString(method), &parsed));
    EXPECT_EQ(parsed, method);
  }
  PolePlacementMethod parsed = PolePlacementMethod::kKnv0;
  EXPECT_TRUE(StringToPolePlacementMethod("YT", &parsed));
  EXPECT_EQ(parsed, PolePlacementMethod::kTitsYang);
  EXPECT_FALSE(StringToPolePlacementMethod("ackermann", &parsed));
}

}  // namespace
}  // namespace stabilis::design
