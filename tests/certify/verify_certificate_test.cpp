// Property tests of the independent certificate verifier.
//
// Honest certificates are produced by this file's own shifted-Lyapunov solver (complex Schur
// Bartels–Stewart, cross-checked by a Kronecker solve; the project's solver is deliberately not
// used), with claims slightly inside the values computed in floating point:
//   r_lo = λ̂_min(1 − 1e-8) − e_R,  r_hi = λ̂_max(1 + 1e-8) + e_R,  φ_lo = φ̂(1 − 1e-8) − e_φ,
// where e_R, e_φ are generous data-scaled estimates of this file's own floating-point error.
// Perturbed certificates are made false by margins far above those errors. The verifier must
// verify every honest certificate it can prove, never disprove one, and never verify a false one.
#include "stabilis/certify/verify_certificate.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <random>
#include <sstream>
#include <unsupported/Eigen/KroneckerProduct>

namespace stabilis::certify::verify {
namespace {

constexpr double kU = std::numeric_limits<double>::epsilon() / 2.0;
// The honest claims are computed in x87 extended precision (64-bit significand) where available.
constexpr long double kULong = std::numeric_limits<long double>::epsilon() / 2.0L;
using Rng = std::mt19937_64;
using MatrixXld = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;

// ---- the test's own solver ------------------------------------------------------------------

// Solves A_CᵀR + R A_C + ψR = −S, i.e. FᵀR + RF = −S with F = A_C + ψ/2·I, via F = U T Uᴴ
// (complex Schur) and the triangular equation Tᴴ X + X T = −Uᴴ S U solved entry by entry.
Eigen::MatrixXd SolveShiftedLyapunov(const Eigen::MatrixXd& A, double psi,
                                     const Eigen::MatrixXd& S) {
  const int n = static_cast<int>(A.rows());
  const Eigen::MatrixXd F = A + 0.5 * psi * Eigen::MatrixXd::Identity(n, n);
  Eigen::ComplexSchur<Eigen::MatrixXd> schur(F);
  const Eigen::MatrixXcd& T = schur.matrixT();
  const Eigen::MatrixXcd& U = schur.matrixU();
  const Eigen::MatrixXcd C = U.adjoint() * S.cast<std::complex<double>>() * U;
  Eigen::MatrixXcd X = Eigen::MatrixXcd::Zero(n, n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      std::complex<double> rhs = -C(i, j);
      for (int k = 0; k < i; ++k) rhs -= std::conj(T(k, i)) * X(k, j);
      for (int k = 0; k < j; ++k) rhs -= X(i, k) * T(k, j);
      X(i, j) = rhs / (std::conj(T(i, i)) + T(j, j));
    }
  }
  const Eigen::MatrixXd R = (U * X * U.adjoint()).real();
  return 0.5 * (R + R.transpose());  // exactly symmetric as stored
}

Eigen::MatrixXd Residual(const Eigen::MatrixXd& A, double psi, const Eigen::MatrixXd& R) {
  const Eigen::MatrixXd s = -(A.transpose() * R + R * A + psi * R);
  return 0.5 * (s + s.transpose());
}

double SpectralAbscissa(const Eigen::MatrixXd& A) {
  return Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues().real().maxCoeff();
}

TEST(TestSolver, AgreesWithKroneckerSolve) {
  Rng rng(1);
  std::normal_distribution<double> normal;
  for (int n : {1, 3, 6}) {
    Eigen::MatrixXd A(n, n);
    for (int i = 0; i < n * n; ++i) A(i) = normal(rng);
    A -= (SpectralAbscissa(A) + 1.0) * Eigen::MatrixXd::Identity(n, n);
    const double psi = 0.5;
    const Eigen::MatrixXd S = Eigen::MatrixXd::Identity(n, n);
    const Eigen::MatrixXd R = SolveShiftedLyapunov(A, psi, S);
    // vec(FᵀR + RF) = (I ⊗ Fᵀ + Fᵀ ⊗ I) vec R.
    const Eigen::MatrixXd F = A + 0.5 * psi * Eigen::MatrixXd::Identity(n, n);
    const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
    const Eigen::MatrixXd K =
        Eigen::kroneckerProduct(I, F.transpose()) + Eigen::kroneckerProduct(F.transpose(), I);
    const Eigen::VectorXd r =
        K.fullPivLu().solve(-Eigen::Map<const Eigen::VectorXd>(S.data(), n * n));
    const Eigen::MatrixXd R_kron = Eigen::Map<const Eigen::MatrixXd>(r.data(), n, n);
    EXPECT_LE((R - R_kron).norm(), 1e-10 * R.norm()) << "n = " << n;
    EXPECT_LE((Residual(A, psi, R) - S).norm(), 1e-12 * (1 + A.norm() * R.norm()));
  }
}

// ---- random closed loops ---------------------------------------------------------------------

enum class Kind { kGeneric, kNearBoundary, kIllConditioned, kNonNormal, kDecimal };
constexpr const char* kKindNames[] = {"generic", "near-boundary", "ill-conditioned", "non-normal",
                                      "decimal"};

struct Loop {
  Kind kind = Kind::kGeneric;
  Eigen::MatrixXd A;                   // A_C as doubles (what the solver sees)
  std::optional<ExactMatrix> A_exact;  // A_C as exact decimals (kDecimal)
  MatrixXld A_long;                    // A_C in extended precision (from the decimals for kDecimal)
  double psi = 0.0;
  long double psi_long = 0.0L;
  std::optional<GiNaC::numeric> psi_exact;
  double psi_max = 0.0;  // −2·spectral abscissa (floating estimate)
};

Eigen::MatrixXd RandomGaussian(int n, Rng& rng) {
  std::normal_distribution<double> normal;
  Eigen::MatrixXd g(n, n);
  for (int i = 0; i < n * n; ++i) g(i) = normal(rng);
  return g;
}

Eigen::MatrixXd RandomOrthogonal(int n, Rng& rng) {
  return Eigen::HouseholderQR<Eigen::MatrixXd>(RandomGaussian(n, rng)).householderQ();
}

std::string Decimal(double x, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*e", digits, x);
  return buffer;
}

Loop RandomLoop(Kind kind, int n, Rng& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  Loop loop;
  loop.kind = kind;
  Eigen::MatrixXd A;
  switch (kind) {
    case Kind::kGeneric:
    case Kind::kNearBoundary:
    case Kind::kDecimal:
      A = RandomGaussian(n, rng) / std::sqrt(static_cast<double>(n));
      break;
    case Kind::kIllConditioned: {
      // V D V⁻¹ with cond(V) up to 1e4 and a real stable diagonal D.
      const Eigen::VectorXd sv =
          (Eigen::VectorXd::LinSpaced(n, 0.0, 4.0 * unit(rng)).array() * std::log(10.0))
              .exp()
              .matrix();
      const Eigen::MatrixXd V =
          RandomOrthogonal(n, rng) * sv.asDiagonal() * RandomOrthogonal(n, rng);
      Eigen::VectorXd d(n);
      for (int i = 0; i < n; ++i) d(i) = -std::pow(10.0, 2.0 * unit(rng) - 1.0);
      A = V * d.asDiagonal() * V.inverse();
      break;
    }
    case Kind::kNonNormal: {
      // Q (−a I + N) Qᵀ with a strictly upper triangular N, ‖N‖_F up to ~7a (transient growth
      // of e^{A t}, hence κ(R), grows like ‖N‖ⁿ; larger N give R no double can hold).
      Eigen::MatrixXd N = RandomGaussian(n, rng).triangularView<Eigen::StrictlyUpper>();
      const double a = 0.5 + unit(rng);
      const Eigen::MatrixXd Q = RandomOrthogonal(n, rng);
      A = Q * (-a * I + (10.0 * a * unit(rng) / n) * N) * Q.transpose();
      break;
    }
  }
  // Scale over six decades; generic-type matrices are then shifted to a stable abscissa.
  A *= std::pow(10.0, 3.0 * unit(rng) - 1.5);
  if (kind == Kind::kGeneric || kind == Kind::kNearBoundary || kind == Kind::kDecimal) {
    A -= (SpectralAbscissa(A) + (0.05 + unit(rng)) * A.norm() / std::sqrt(static_cast<double>(n))) *
         I;
  }
  if (kind == Kind::kDecimal) {
    // A_C from 7-significant-digit decimals, exact; the solver sees their nearest doubles.
    std::vector<std::vector<std::string>> rows(n, std::vector<std::string>(n));
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) rows[i][j] = Decimal(A(i, j), 6);
    }
    loop.A_exact = ExactMatrix::FromDecimal(rows);
    A = loop.A_exact->ToDoubleApproximation();
    loop.A_long.resize(n, n);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) loop.A_long(i, j) = std::strtold(rows[i][j].c_str(), nullptr);
    }
  } else {
    loop.A_long = A.cast<long double>();
  }
  loop.A = A;
  loop.psi_max = -2.0 * SpectralAbscissa(A);
  if (kind == Kind::kNearBoundary) {
    // Spectral abscissa of A_C within 1e-6 (relative to the spectrum's scale) of −ψ/2.
    const double gap = (1e-7 + 9e-7 * unit(rng)) * loop.psi_max;
    loop.psi = loop.psi_max - 2.0 * gap;
  } else {
    loop.psi = loop.psi_max * (0.05 + 0.9 * unit(rng));
  }
  if (kind == Kind::kDecimal) {
    const std::string text = Decimal(loop.psi, 4);
    loop.psi_exact = ExactFromDecimal(text);
    loop.psi = loop.psi_exact->to_double();
    loop.psi_long = std::strtold(text.c_str(), nullptr);
  } else {
    loop.psi_long = loop.psi;
  }
  return loop;
}

// ---- honest claims and perturbations ---------------------------------------------------------

struct Honest {
  CertificateClaim claim;
  double lambda_min = 0.0, lambda_max = 0.0, phi = 0.0;  // floating estimates
  double err_R = 0.0, err_phi = 0.0;                     // their error estimates
  bool ok = false;  // false if this file cannot produce a claim it knows to be honest
};

Honest MakeHonest(const Loop& loop, Rng& rng) {
  const int n = static_cast<int>(loop.A.rows());
  Honest h;
  // S: identity or a random well-conditioned SPD matrix.
  Eigen::MatrixXd S = Eigen::MatrixXd::Identity(n, n);
  if (rng() % 2 == 0) {
    const Eigen::MatrixXd G = RandomGaussian(n, rng);
    S = G * G.transpose() / n + Eigen::MatrixXd::Identity(n, n);
  }
  const Eigen::MatrixXd R = SolveShiftedLyapunov(loop.A, loop.psi, S);
  // λ(R) and φ = λ_min(S′, R) of the stored R, in extended precision.
  const MatrixXld R_long = R.cast<long double>();
  const Eigen::SelfAdjointEigenSolver<MatrixXld> eig(R_long, Eigen::EigenvaluesOnly);
  h.lambda_min = static_cast<double>(eig.eigenvalues()(0));
  h.lambda_max = static_cast<double>(eig.eigenvalues()(n - 1));
  if (!(h.lambda_min > 0.0)) return h;
  MatrixXld Sp =
      -(loop.A_long.transpose() * R_long + R_long * loop.A_long + loop.psi_long * R_long);
  Sp = (0.5L * (Sp + Sp.transpose())).eval();
  Eigen::GeneralizedSelfAdjointEigenSolver<MatrixXld> pencil(Sp, R_long, Eigen::EigenvaluesOnly);
  if (pencil.info() != Eigen::Success) return h;
  h.phi = static_cast<double>(pencil.eigenvalues()(0));
  const long double nd = n;
  const long double norm_R = R_long.norm(), norm_A = loop.A_long.norm();
  // Eigenvalues of R: backward error ≲ n·u‖R‖. φ: residual error ≲ n·u·(2‖A‖‖R‖ + ψ‖R‖) and
  // eigensolver error ≲ n·u·(‖S′‖ + φ‖R‖), divided by λ_min(R) for the pencil; the decimal
  // data carry one more rounding of A (strtold). Frobenius norms and a factor 10 for generosity;
  // a double rounding of each result is added.
  h.err_R = static_cast<double>(10.0L * nd * kULong * norm_R) + 2.0 * kU * h.lambda_max;
  h.err_phi = static_cast<double>(10.0L * nd * kULong *
                                  (3.0L * norm_A * norm_R + loop.psi_long * norm_R + Sp.norm() +
                                   std::abs(static_cast<long double>(h.phi)) * norm_R) /
                                  static_cast<long double>(h.lambda_min)) +
              2.0 * kU * std::abs(h.phi);
  CertificateClaim& c = h.claim;
  c.psi = loop.psi;
  c.psi_exact = loop.psi_exact;
  c.R = R;
  c.r_lo = h.lambda_min * (1 - 1e-8) - h.err_R;
  c.r_hi = h.lambda_max * (1 + 1e-8) + h.err_R;
  c.phi_lo = h.phi * (1 - 1e-8) - h.err_phi;
  if (!(c.r_lo > 0.0) || !(c.phi_lo > 0.0)) return h;
  c.mu = c.r_hi / c.r_lo * (1 + 1e-12);
  c.delta_bar = 0.01 * (1 + static_cast<double>(rng() % 100));
  c.eps = c.r_hi * *c.delta_bar * *c.delta_bar / (c.psi * c.r_lo * c.phi_lo) * (1 + 1e-12);
  h.ok = true;
  return h;
}

struct Perturbation {
  std::string name;
  CertificateClaim claim;
  std::string must_fail;  // the check that must not pass
};

std::vector<Perturbation> Perturb(const Loop& loop, const Honest& h) {
  std::vector<Perturbation> out;
  const int n = static_cast<int>(loop.A.rows());
  const CertificateClaim& c = h.claim;
  {  // R nudged along e_k e_kᵀ so that S′ is indefinite. S′(R + c·e_k e_kᵀ) = S′ + c·L with
     // L = −(w e_kᵀ + e_k wᵀ), w = A_Cᵀe_k + ψ/2·e_k, whose eigenvalues are −(w_k ± ‖w‖). By Weyl,
     // λ_min(S′ + cL) ≤ ‖S′‖ + c·λ_min(L) < −‖S′‖ for c = 2‖S′‖/|λ_min(L)| (2 covers rounding).
    const Eigen::MatrixXd Sp = Residual(loop.A, loop.psi, c.R);
    const int k = n / 2;
    const Eigen::VectorXd w =
        loop.A.row(k).transpose() + 0.5 * loop.psi * Eigen::VectorXd::Unit(n, k);
    const double lambda_plus = -(w(k) + w.norm());  // λ_min(L)
    const double lambda_minus = w(k) - w.norm();    // λ_min(−L)
    const double t = lambda_plus < lambda_minus ? 1.0 : -1.0;
    const double lam = std::min(lambda_plus, lambda_minus);
    if (lam < 0.0) {
      Perturbation p{"R nudged (S' indefinite)", c, "S' > 0"};
      p.claim.R(k, k) += t * 2.0 * Sp.norm() / -lam;
      out.push_back(p);
    }
  }
  {  // ψ raised past ψ_max: A_C + ψ/2·I has an eigenvalue in the closed right half-plane.
    Perturbation p{"psi past psi_max", c, "S' > 0"};
    p.claim.psi_exact.reset();
    p.claim.psi = loop.psi_max + 1e-6 * (std::abs(loop.psi_max) + loop.A.norm());
    out.push_back(p);
  }
  {
    Perturbation p{"r_lo overstated", c, "lambda_min(R) >= r_lo"};
    p.claim.r_lo = h.lambda_min * (1 + 1e-6) + h.err_R;
    out.push_back(p);
  }
  {
    Perturbation p{"r_hi understated", c, "lambda_max(R) <= r_hi"};
    p.claim.r_hi = h.lambda_max * (1 - 1e-6) - h.err_R;
    out.push_back(p);
  }
  {
    Perturbation p{"phi_lo overstated", c, "phi >= phi_lo"};
    p.claim.phi_lo = h.phi * (1 + 1e-6) + h.err_phi;
    out.push_back(p);
  }
  {
    Perturbation p{"mu overstated", c, "mu <= claimed"};
    p.claim.mu = c.r_hi / c.r_lo * (1 - 1e-6);
    out.push_back(p);
  }
  {
    Perturbation p{"eps overstated", c, "eps <= claimed"};
    p.claim.eps = *c.eps * (1 - 1e-6);
    out.push_back(p);
  }
  if (n > 1) {
    Perturbation p{"R not symmetric", c, "R symmetric"};
    p.claim.R(0, n - 1) =
        std::nextafter(p.claim.R(0, n - 1), std::numeric_limits<double>::infinity());
    out.push_back(p);
  }
  return out;
}

const CheckResult* FindCheck(const VerificationReport& r, const std::string& name) {
  for (const CheckResult& c : r.checks) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

VerificationReport Verify(const Loop& loop, const CertificateClaim& claim,
                          const VerifyOptions& options = {}) {
  if (loop.A_exact) return VerifyCertificate(*loop.A_exact, claim, options);
  return VerifyCertificate(loop.A, claim, options);
}

// ---- the property test -----------------------------------------------------------------------

struct Tally {
  int skipped_by_kind[5] = {0, 0, 0, 0, 0};
  int unproven_by_kind[5] = {0, 0, 0, 0, 0};
  int loops = 0, skipped = 0, verified = 0, unproven = 0, disproven_honest = 0;
  int perturbed = 0, perturbed_verified = 0, perturbed_disproven = 0;
};

void RunProperty(int count, int n_min, int n_max, std::uint64_t seed, Tally* t,
                 std::vector<std::string>* failures) {
  Rng rng(seed);
  std::uniform_int_distribution<int> size(n_min, n_max);
  for (int trial = 0; trial < count; ++trial) {
    const Kind kind = static_cast<Kind>(trial % 5);
    const int n = size(rng);
    const Loop loop = RandomLoop(kind, n, rng);
    const Honest h = MakeHonest(loop, rng);
    if (!h.ok) {
      ++t->skipped;
      ++t->skipped_by_kind[static_cast<int>(kind)];
      continue;
    }
    ++t->loops;
    const VerificationReport honest = Verify(loop, h.claim);
    bool any_disproven = false, any_unproven = false;
    for (const CheckResult& c : honest.checks) {
      any_disproven |= c.outcome == Outcome::kDisproven;
      any_unproven |= c.outcome == Outcome::kUnproven;
    }
    if (honest.verified()) {
      ++t->verified;
    } else if (any_disproven) {
      ++t->disproven_honest;
      std::ostringstream text;
      text << kKindNames[static_cast<int>(kind)] << " n=" << n << " trial " << trial << ": "
           << honest.BriefReport();
      failures->push_back(text.str());
    } else if (any_unproven) {
      ++t->unproven;
      ++t->unproven_by_kind[static_cast<int>(kind)];
    }
    EXPECT_TRUE(honest.verified() || any_unproven || any_disproven);
    EXPECT_EQ(honest.method, n <= VerifyOptions{}.exact_max_n ? Method::kExact : Method::kRigorous);
    for (const Perturbation& p : Perturb(loop, h)) {
      ++t->perturbed;
      const VerificationReport r = Verify(loop, p.claim);
      if (r.verified()) {
        ++t->perturbed_verified;
        failures->push_back(std::string(kKindNames[static_cast<int>(kind)]) + " n=" +
                            std::to_string(n) + ": perturbation '" + p.name + "' was VERIFIED");
        continue;
      }
      const CheckResult* target = FindCheck(r, p.must_fail);
      ASSERT_NE(target, nullptr) << p.name;
      EXPECT_FALSE(target->passed()) << p.name << " n=" << n << ": " << target->detail;
      EXPECT_FALSE(r.first_failure.empty());
      if (target->outcome == Outcome::kDisproven) ++t->perturbed_disproven;
      // Exact arithmetic decides: a false claim is disproven, never left open.
      if (r.method == Method::kExact) {
        EXPECT_EQ(target->outcome, Outcome::kDisproven) << p.name << ": " << target->detail;
      }
    }
  }
}

void Print(const char* what, const Tally& t) {
  std::printf(
      "[ %s ] loops %d (skipped %d) honest: verified %d, unproven %d, disproven %d | perturbed %d: "
      "verified %d, disproven %d\n",
      what, t.loops, t.skipped, t.verified, t.unproven, t.disproven_honest, t.perturbed,
      t.perturbed_verified, t.perturbed_disproven);
  std::printf("[ %s ] skipped by kind:", what);
  for (int k = 0; k < 5; ++k) std::printf(" %s %d", kKindNames[k], t.skipped_by_kind[k]);
  std::printf("; honestly unproven by kind:");
  for (int k = 0; k < 5; ++k) std::printf(" %s %d", kKindNames[k], t.unproven_by_kind[k]);
  std::printf("\n");
}

TEST(VerifyCertificateProperty, ExactPathOnThousandsOfSmallLoops) {
  Tally t;
  std::vector<std::string> failures;
  RunProperty(2000, 1, 12, 20261212, &t, &failures);
  RunProperty(40, 13, VerifyOptions{}.exact_max_n, 4242, &t, &failures);
  Print("exact n<=20", t);
  for (size_t i = 0; i < std::min<size_t>(failures.size(), 10); ++i) ADD_FAILURE() << failures[i];
  EXPECT_EQ(t.perturbed_verified, 0);
  EXPECT_EQ(t.disproven_honest, 0);
  EXPECT_EQ(t.unproven, 0);  // exact arithmetic always decides
  EXPECT_EQ(t.verified, t.loops);
  // Loops for which this file cannot compute an honest claim (κ(R) ≳ 1e12) are skipped; few.
  EXPECT_GE(t.loops, 2040 * 85 / 100);
  EXPECT_GE(t.perturbed, 7 * t.loops);
}

TEST(VerifyCertificateProperty, RigorousPathUpToFifty) {
  Tally t;
  std::vector<std::string> failures;
  RunProperty(80, VerifyOptions{}.exact_max_n + 1, 50, 777, &t, &failures);
  Print("rigorous 21<=n<=50", t);
  for (size_t i = 0; i < std::min<size_t>(failures.size(), 10); ++i) ADD_FAILURE() << failures[i];
  EXPECT_EQ(t.perturbed_verified, 0);
  EXPECT_EQ(t.disproven_honest, 0);
  EXPECT_GE(t.loops, 60);
  // At a 1e-8 relative margin a certificate is provable in double precision only when the
  // margin exceeds ~n²·u·κ; generic and decimal loops always are, the hard kinds mostly.
  EXPECT_EQ(t.unproven_by_kind[static_cast<int>(Kind::kGeneric)], 0);
  EXPECT_EQ(t.unproven_by_kind[static_cast<int>(Kind::kDecimal)], 0);
  EXPECT_LE(t.unproven, t.loops / 3);
}

// On small loops the rigorous path is compared with exact arithmetic on the same claims: it may
// leave a claim open, but must never verify what exact arithmetic refutes.
TEST(VerifyCertificateProperty, RigorousNeverVerifiesWhatExactRefutes) {
  Rng rng(99);
  std::uniform_int_distribution<int> size(2, 8);
  VerifyOptions exact, rigorous;
  exact.method = VerifyOptions::MethodChoice::kExact;
  rigorous.method = VerifyOptions::MethodChoice::kRigorous;
  int compared = 0, agreed = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Loop loop = RandomLoop(static_cast<Kind>(trial % 5), size(rng), rng);
    const Honest h = MakeHonest(loop, rng);
    if (!h.ok) continue;
    std::vector<CertificateClaim> claims{h.claim};
    for (const Perturbation& p : Perturb(loop, h)) claims.push_back(p.claim);
    for (const CertificateClaim& claim : claims) {
      const VerificationReport e = Verify(loop, claim, exact);
      const VerificationReport r = Verify(loop, claim, rigorous);
      EXPECT_EQ(r.method, Method::kRigorous);
      ++compared;
      if (r.verified()) {
        EXPECT_TRUE(e.verified()) << "rigorous verified a claim exact arithmetic refutes";
      }
      if (r.verified() == e.verified()) ++agreed;
    }
  }
  EXPECT_GT(compared, 2000);
  EXPECT_GE(agreed, compared * 95 / 100);
}

// ---- single cases --------------------------------------------------------------------------

Loop FuelCellLikeLoop() {
  // A diagonal closed loop like the fuel-cell example (main-state feedback, 3 states).
  Loop loop;
  loop.A = Eigen::Vector3d(-2.0, -3.5, -1.25).asDiagonal();
  loop.A(0, 1) = 0.5;
  loop.A_long = loop.A.cast<long double>();
  loop.psi = 0.5;
  loop.psi_long = 0.5L;
  loop.psi_max = 2.5;
  return loop;
}

TEST(VerifyCertificate, HonestCertificateReportsProvenBounds) {
  Rng rng(5);
  const Loop loop = FuelCellLikeLoop();
  const Honest h = MakeHonest(loop, rng);
  ASSERT_TRUE(h.ok);
  const VerificationReport r = VerifyCertificate(loop.A, h.claim);
  ASSERT_TRUE(r.verified()) << r.FullReport();
  EXPECT_EQ(r.ExitCode(), 0);
  EXPECT_EQ(r.BriefReport(), "VERIFIED (exact)");
  EXPECT_TRUE(r.first_failure.empty());
  // The printed μ bound is r_hi/r_lo rounded up, hence ≥ the floating quotient and ≤ claimed μ.
  EXPECT_GE(r.bounds.mu_upper, h.claim.r_hi / h.claim.r_lo * (1 - 4 * kU));
  EXPECT_LE(r.bounds.mu_upper, *h.claim.mu);
  ASSERT_TRUE(r.bounds.eps_upper.has_value());
  EXPECT_LE(*r.bounds.eps_upper, *h.claim.eps);
  for (const CheckResult& c : r.checks) EXPECT_TRUE(c.passed()) << c.name;
  EXPECT_NE(r.FullReport().find("phi >= phi_lo"), std::string::npos);

  VerifyOptions rigorous;
  rigorous.method = VerifyOptions::MethodChoice::kRigorous;
  const VerificationReport rr = VerifyCertificate(loop.A, h.claim, rigorous);
  EXPECT_TRUE(rr.verified()) << rr.FullReport();
  EXPECT_EQ(rr.BriefReport(), "VERIFIED (rigorous)");
}

TEST(VerifyCertificate, ZeroEigenvalueAdmitsNoCertificate) {
  // Re λ = 0 (the paper's "Re λ ≤ 0 suffices" is wrong): no ψ > 0 and R ≻ 0 give S′ ≻ 0.
  Eigen::MatrixXd A = Eigen::Matrix2d::Zero();
  A(1, 1) = -1.0;
  CertificateClaim c;
  c.psi = 1e-3;
  c.R = Eigen::Matrix2d::Identity();
  c.r_lo = 0.5;
  c.r_hi = 2.0;
  c.phi_lo = 1e-6;
  const VerificationReport r = VerifyCertificate(A, c);
  EXPECT_FALSE(r.verified());
  EXPECT_EQ(r.ExitCode(), 1);
  EXPECT_EQ(r.first_failure.rfind("S' > 0", 0), 0u) << r.first_failure;
  EXPECT_EQ(FindCheck(r, "S' > 0")->outcome, Outcome::kDisproven);
}

TEST(VerifyCertificate, MalformedClaimsAreRefutedNotVerified) {
  const Loop loop = FuelCellLikeLoop();
  Rng rng(3);
  const CertificateClaim good = MakeHonest(loop, rng).claim;
  auto refuted_by = [&](CertificateClaim c, const std::string& check) {
    const VerificationReport r = VerifyCertificate(loop.A, c);
    EXPECT_FALSE(r.verified());
    EXPECT_EQ(r.first_failure.rfind(check, 0), 0u) << r.first_failure;
  };
  CertificateClaim c = good;
  c.psi = -0.1;
  refuted_by(c, "psi > 0");
  c = good;
  c.r_lo = 0.0;
  refuted_by(c, "r_lo > 0");
  c = good;
  c.phi_lo = -1.0;
  refuted_by(c, "phi_lo > 0");
  c = good;
  c.R(1, 1) = std::nan("");
  refuted_by(c, "finite input");
  c = good;
  c.delta_bar.reset();
  refuted_by(c, "eps <= claimed");  // ε claimed without δ̄ cannot be proven
  // Exact ψ (a decimal) is used instead of the double when given.
  c = good;
  c.psi_exact = ExactFromDecimal("0.5");
  EXPECT_TRUE(VerifyCertificate(loop.A, c).verified());
}

TEST(VerifyCertificate, RejectsBadShapesAndOptions) {
  const Loop loop = FuelCellLikeLoop();
  Rng rng(4);
  CertificateClaim c = MakeHonest(loop, rng).claim;
  EXPECT_THROW(VerifyCertificate(Eigen::MatrixXd::Identity(2, 2), c), PreconditionError);
  EXPECT_THROW(VerifyCertificate(Eigen::MatrixXd::Identity(3, 2), c), PreconditionError);
  VerifyOptions bad;
  bad.exact_max_n = -1;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("exact_max_n"), std::string::npos);
  EXPECT_THROW(VerifyCertificate(loop.A, c, bad), PreconditionError);
}

// The exact path's cost decides VerifyOptions::exact_max_n (target < 50 ms); this prints it and
// keeps n = 20 under 200 ms in Release (generous: the test machines are shared).
TEST(VerifyCertificate, ExactPathTiming) {
  Rng rng(8);
  for (int n : {4, 8, 12, 16, 20}) {
    const Loop loop = RandomLoop(Kind::kGeneric, n, rng);
    const Honest h = MakeHonest(loop, rng);
    ASSERT_TRUE(h.ok);
    VerifyOptions exact;
    exact.method = VerifyOptions::MethodChoice::kExact;
    VerifyOptions rigorous;
    rigorous.method = VerifyOptions::MethodChoice::kRigorous;
    auto t0 = std::chrono::steady_clock::now();
    const VerificationReport e = VerifyCertificate(loop.A, h.claim, exact);
    auto t1 = std::chrono::steady_clock::now();
    const VerificationReport r = VerifyCertificate(loop.A, h.claim, rigorous);
    auto t2 = std::chrono::steady_clock::now();
    const double ms_exact = std::chrono::duration<double, std::milli>(t1 - t0).count();
    const double ms_rigorous = std::chrono::duration<double, std::milli>(t2 - t1).count();
    std::printf("[ timing ] n = %2d exact %8.2f ms, rigorous %6.3f ms\n", n, ms_exact, ms_rigorous);
    EXPECT_TRUE(e.verified()) << e.FullReport();
    EXPECT_TRUE(r.verified()) << r.FullReport();
#ifdef NDEBUG
    if (n == 20) {
      EXPECT_LT(ms_exact, 200.0);
    }
#endif
  }
}

}  // namespace
}  // namespace stabilis::certify::verify
