// Tests of the definiteness proofs: exact rational LDLᵀ and Rump-style rigorous Cholesky.
// The central property is soundness: the rigorous path never proves what exact arithmetic on
// the same doubles disproves, including matrices a few ulps from singular.
#include "stabilis/certify/verify_definiteness.hpp"

#include <ginac/ginac.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace stabilis::certify::verify {
namespace {

constexpr double kUnitRoundoff = std::numeric_limits<double>::epsilon() / 2.0;

Eigen::MatrixXd RandomOrthogonalMatrix(int n, std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  Eigen::MatrixXd g(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) g(i, j) = normal(rng);
  }
  return Eigen::HouseholderQR<Eigen::MatrixXd>(g).householderQ();
}

// Q·diag(eigenvalues)·Qᵀ rounded to doubles and made exactly symmetric.
Eigen::MatrixXd SymmetricWithSpectrum(const Eigen::VectorXd& eigenvalues, std::mt19937_64& rng) {
  const int n = static_cast<int>(eigenvalues.size());
  const Eigen::MatrixXd q = RandomOrthogonalMatrix(n, rng);
  Eigen::MatrixXd a = q * eigenvalues.asDiagonal() * q.transpose();
  return Eigen::MatrixXd(0.5 * (a + a.transpose()));
}

Eigen::MatrixXd Zero(int n) { return Eigen::MatrixXd::Zero(n, n); }

TEST(ExactNumbers, DoublesAreConvertedWithoutRounding) {
  // 0.1 as a double is 3602879701896397 / 2^55, not 1/10.
  EXPECT_EQ(ExactFromDouble(0.1), GiNaC::numeric("3602879701896397/36028797018963968"));
  EXPECT_NE(ExactFromDouble(0.1), GiNaC::numeric(1, 10));
  EXPECT_EQ(ExactFromDouble(-0.75), GiNaC::numeric(-3, 4));
  EXPECT_EQ(ExactFromDouble(std::numeric_limits<double>::denorm_min()),
            GiNaC::pow(GiNaC::numeric(2), GiNaC::numeric(-1074)));
  EXPECT_THROW(ExactFromDouble(std::nan("")), PreconditionError);
}

TEST(ExactNumbers, DecimalsAreExact) {
  EXPECT_EQ(ExactFromDecimal("0.1"), GiNaC::numeric(1, 10));
  EXPECT_EQ(ExactFromDecimal("-2.5e-3"), GiNaC::numeric(-1, 400));
  EXPECT_EQ(ExactFromDecimal(" 12 "), GiNaC::numeric(12));
  EXPECT_EQ(ExactFromDecimal("1E2"), GiNaC::numeric(100));
  EXPECT_THROW(ExactFromDecimal("0.1x"), InputError);
  EXPECT_THROW(ExactFromDecimal("e3"), InputError);
  EXPECT_THROW(ExactFromDecimal("1e"), InputError);
  try {
    ExactFromDecimal("abc", SourcePosition{"spec.yaml", 3, 7});
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().line, 3);
    EXPECT_NE(std::string(e.what()).find("spec.yaml:3:7"), std::string::npos);
  }
}

TEST(ExactNumbers, MethodAndOutcomeStrings) {
  for (Method m : {Method::kExact, Method::kRigorous}) {
    Method parsed = m == Method::kExact ? Method::kRigorous : Method::kExact;
    EXPECT_TRUE(StringToMethod(MethodToString(m), &parsed));
    EXPECT_EQ(parsed, m);
  }
  Method unchanged = Method::kExact;
  EXPECT_FALSE(StringToMethod("approximate", &unchanged));
  EXPECT_EQ(unchanged, Method::kExact);
  EXPECT_EQ(OutcomeToString(Outcome::kDisproven), "refuted");
  EXPECT_EQ(OutcomeToString(Outcome::kUnproven), "not proven");
}

TEST(ExactLdlt, HilbertMatrixIsProvenAndItsShiftDisproven) {
  // H_8 is positive definite with λ_min ≈ 1.11e-10 and condition number ≈ 1.5e10.
  const int n = 8;
  ExactMatrix h(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) h(i, j) = GiNaC::numeric(1, i + j + 1);
  }
  const DefinitenessResult pd = ProvePositiveDefiniteExact(h);
  EXPECT_TRUE(pd.proven()) << pd.detail;
  EXPECT_EQ(pd.method, Method::kExact);
  ExactMatrix shifted = h;
  for (int i = 0; i < n; ++i)
    shifted(i, i) = shifted(i, i) - GiNaC::numeric(2, 10000000000);  // 2e-10 > λ_min
  const DefinitenessResult not_pd = ProvePositiveSemidefiniteExact(shifted);
  EXPECT_EQ(not_pd.outcome, Outcome::kDisproven) << not_pd.detail;
  EXPECT_GE(not_pd.failed_pivot, 0);
  ExactMatrix slightly = h;
  for (int i = 0; i < n; ++i)
    slightly(i, i) = slightly(i, i) - GiNaC::numeric(1, 10000000000);  // 1e-10 < λ_min
  EXPECT_TRUE(ProvePositiveDefiniteExact(slightly).proven());
}

TEST(ExactLdlt, SemidefiniteZeroPivotRule) {
  // v vᵀ with v = (1, 2, 0, 3): rank one, PSD but not PD.
  const int v[] = {1, 2, 0, 3};
  ExactMatrix a(4, 4);
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) a(i, j) = v[i] * v[j];
  }
  EXPECT_TRUE(ProvePositiveSemidefiniteExact(a).proven());
  EXPECT_EQ(ProvePositiveDefiniteExact(a).outcome, Outcome::kDisproven);
  // [0 1; 1 1] has a zero diagonal with a nonzero row: indefinite.
  ExactMatrix b(2, 2);
  b(0, 1) = b(1, 0) = b(1, 1) = 1;
  EXPECT_EQ(ProvePositiveSemidefiniteExact(b).outcome, Outcome::kDisproven);
  EXPECT_TRUE(ProvePositiveSemidefiniteExact(ExactMatrix(3, 3)).proven());
  EXPECT_EQ(ProvePositiveDefiniteExact(ExactMatrix(3, 3)).outcome, Outcome::kDisproven);
}

TEST(ExactLdlt, RejectsBadInput) {
  ExactMatrix rect(2, 3);
  EXPECT_THROW(ProvePositiveDefiniteExact(rect), PreconditionError);
  ExactMatrix asym(2, 2);
  asym(0, 1) = 1;
  EXPECT_THROW(ProvePositiveSemidefiniteExact(asym), PreconditionError);
  ExactMatrix flt(1, 1);
  flt(0, 0) = GiNaC::numeric(0.5);  // a floating-point numeric, not a rational
  EXPECT_THROW(ProvePositiveDefiniteExact(flt), PreconditionError);
  EXPECT_THROW(ExactMatrix::FromDecimal({{"1", "2"}, {"3"}}), InputError);
}

TEST(RigorousCholesky, ProvesWellConditionedAndReportsALowerBound) {
  std::mt19937_64 rng(7);
  for (int n : {1, 2, 5, 20, 60}) {
    Eigen::VectorXd lambda = Eigen::VectorXd::LinSpaced(n, 1e-6, 10.0);
    const Eigen::MatrixXd a = SymmetricWithSpectrum(lambda, rng);
    const DefinitenessResult r = ProvePositiveDefiniteRigorous(a, Zero(n));
    ASSERT_TRUE(r.proven()) << "n = " << n << ": " << r.detail;
    EXPECT_EQ(r.method, Method::kRigorous);
    // The proven bound is a lower bound of the (floating) smallest eigenvalue, and not a silly one.
    const double computed = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(a).eigenvalues()(0);
    EXPECT_LE(r.lambda_min_lower_bound, computed + 100 * n * kUnitRoundoff * 10.0);
    EXPECT_GE(r.lambda_min_lower_bound, 0.0);
  }
}

TEST(RigorousCholesky, RadiusIsHonoured) {
  const int n = 4;
  const Eigen::MatrixXd mid = Eigen::MatrixXd::Identity(n, n);
  EXPECT_TRUE(ProvePositiveDefiniteRigorous(mid, Eigen::MatrixXd::Constant(n, n, 0.2)).proven());
  // ‖E‖ can reach 1 (E = 0.25·ones has norm 1): mid − E·sign pattern may be singular. Not provable.
  EXPECT_FALSE(ProvePositiveDefiniteRigorous(mid, Eigen::MatrixXd::Constant(n, n, 0.25)).proven());
  // A radius of 2 on the diagonal contains −I as well as I: neither proven nor disproven.
  Eigen::MatrixXd big = Zero(n);
  big.diagonal().setConstant(2.0);
  EXPECT_EQ(ProvePositiveDefiniteRigorous(mid, big).outcome, Outcome::kUnproven);
  // Every matrix within 0.5 of −I is negative definite: disproven by a witness.
  Eigen::MatrixXd half = Zero(n);
  half.diagonal().setConstant(0.5);
  EXPECT_EQ(ProvePositiveDefiniteRigorous(-mid, half).outcome, Outcome::kDisproven);
}

TEST(RigorousCholesky, IndefiniteIsDisprovenAndNonFiniteUnproven) {
  std::mt19937_64 rng(11);
  Eigen::VectorXd lambda = Eigen::VectorXd::LinSpaced(30, -1e-3, 5.0);
  const DefinitenessResult r =
      ProvePositiveDefiniteRigorous(SymmetricWithSpectrum(lambda, rng), Zero(30));
  EXPECT_EQ(r.outcome, Outcome::kDisproven) << r.detail;
  Eigen::MatrixXd inf = Eigen::MatrixXd::Identity(3, 3);
  inf(1, 1) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ProvePositiveDefiniteRigorous(inf, Zero(3)).outcome, Outcome::kUnproven);
}

TEST(RigorousCholesky, RejectsBadInput) {
  Eigen::MatrixXd asym = Eigen::MatrixXd::Identity(3, 3);
  asym(0, 1) = 1e-300;
  EXPECT_THROW(ProvePositiveDefiniteRigorous(asym, Zero(3)), PreconditionError);
  EXPECT_THROW(ProvePositiveDefiniteRigorous(Eigen::MatrixXd::Identity(3, 3), Zero(2)), PreconditionError);
  EXPECT_THROW(
      ProvePositiveDefiniteRigorous(Eigen::MatrixXd::Identity(2, 2), -Eigen::MatrixXd::Ones(2, 2)),
      PreconditionError);
}

// Soundness against exact arithmetic on the same doubles, on matrices whose smallest
// eigenvalue is within a few hundred ulps of zero on either side: rigorous "proven" must imply
// exact "proven", rigorous "disproven" must imply exact "disproven".
TEST(RigorousCholesky, NeverDisagreesWithExactArithmeticNearSingularity) {
  std::mt19937_64 rng(2024);
  std::uniform_int_distribution<int> size(2, 10);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int proven = 0, disproven = 0, undecided = 0;
  for (int trial = 0; trial < 600; ++trial) {
    const int n = size(rng);
    const double scale = std::pow(10.0, 6.0 * unit(rng) - 3.0);
    Eigen::VectorXd lambda(n);
    for (int i = 0; i < n; ++i) lambda(i) = scale * (0.1 + unit(rng));
    // Smallest eigenvalue: ±(1 … 1e6)·n·u·scale, around the resolution of the rigorous test.
    const double tiny = scale * n * kUnitRoundoff * std::pow(10.0, 6.0 * unit(rng));
    lambda(0) = trial % 2 == 0 ? tiny : -tiny;
    const Eigen::MatrixXd a = SymmetricWithSpectrum(lambda, rng);
    const DefinitenessResult rigorous = ProvePositiveDefiniteRigorous(a, Zero(n));
    const DefinitenessResult exact = ProvePositiveDefiniteExact(ExactMatrix::FromDouble(a));
    if (rigorous.outcome == Outcome::kProven) {
      ++proven;
      EXPECT_TRUE(exact.proven()) << "trial " << trial
                                  << ": rigorous proved a matrix exact arithmetic disproves";
    } else if (rigorous.outcome == Outcome::kDisproven) {
      ++disproven;
      EXPECT_EQ(exact.outcome, Outcome::kDisproven) << "trial " << trial;
    } else {
      ++undecided;
    }
  }
  // The sample straddles the resolution, so all three outcomes must occur.
  EXPECT_GT(proven, 50);
  EXPECT_GT(disproven, 50);
  EXPECT_GT(undecided, 0);
}

}  // namespace
}  // namespace stabilis::certify::verify
