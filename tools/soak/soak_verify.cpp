// Soak test of the independent certificate verifier (issue #8; tools/soak/run.sh).
//
// Generates random stability certificates for random closed loops A_C ∈ ℝ^{n×n} and feeds each
// to certify::verify::VerifyCertificate, the verifier behind `stabilis verify`:
//
//  * honest: R from the shifted Lyapunov equation A_CᵀR + RA_C + ψR = −I
//    (certify::ComputeLinearCertificate, the design path's solver) and the numbers the design
//    path stores, with its back-off (certify::ProveLinearCertificate: rounded outward by the
//    relative margin 1e-9, then 1e-6, then 1e-3, until the verifier proves the claim). These
//    should be VERIFIED; the ones that are not after the last margin are counted ("honest
//    unproven", by first failed check and by n): near the boundary Re λ = −ψ/2 or for a very
//    non-normal A_C the verifier may fail to prove a true claim. The target is < 1 % at n ≤ 20.
//  * perturbed: the same certificate with one number, R, ψ or A_C nudged so that the claim is
//    false. Falseness is established independently of the verifier by an exact witness: a vector
//    x with xᵀMx < 0 (or a quotient bound) evaluated in exact rational arithmetic on the doubles as
//    stored, for the matrix M of the broken statement (R − r_lo I, r_hi I − R, S′, S′ − φ_lo R,
//    with S′ = −(A_CᵀR + RA_C + ψR)). Nudges whose falseness no witness proves are discarded
//    ("uncertain"). A VERIFIED verdict on a proven-false claim is a verifier bug: the program
//    prints the case, writes it to --dump, and exits 1 at once.
//
// Spectra: eigenvalues −ψ/2 − g with gaps g log-uniform over [1e-9, 1e2]·scale (a share within
// 1e-6 of the boundary), real and complex pairs; A_C = Q (D + N) Qᵀ with Q orthogonal and N
// strictly block upper triangular with a random norm up to 1e4 (non-normal). Sizes: most checks at
// n ≤ 8, a share at 9 ≤ n ≤ 20 (the exact rational path) and at 21 ≤ n ≤ max_n (rigorous path).
//
// A check is one verifier call: an honest claim takes one to three (the back-off's margins), a
// perturbed one takes one. The summary gives the honest-unproven rate per range of n (n ≤ 8,
// 9..20, 21..max_n) and for n ≤ 20 together, with the verifier calls the back-off needed.
//
// Usage: soak_verify N [--seed S] [--max-n 50] [--report-every K] [--dump FILE] [--json]
// Exit: 0 no false VERIFIED, 1 a false VERIFIED (verifier bug), 2 usage.
#include <ginac/ginac.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "stabilis/certify/certificate.hpp"
#include "stabilis/certify/verify_certificate.hpp"
#include "stabilis/linalg/dense.hpp"

namespace {

namespace certify = stabilis::certify;
namespace verify = stabilis::certify::verify;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using GiNaC::numeric;

struct Options {
  long count = 1000;
  unsigned long seed = 1;
  int max_n = 50;
  long report_every = 10000;
  std::string dump = "soak_false_verified.txt";
  bool json = false;
};

// --- exact witnesses ----------------------------------------------------------------------------

numeric Exact(double x) { return verify::ExactFromDouble(x); }

std::vector<numeric> ExactVector(const VectorXd& x) {
  std::vector<numeric> v;
  v.reserve(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) v.push_back(Exact(x(i)));
  return v;
}

// M x exactly.
std::vector<numeric> ExactTimes(const MatrixXd& M, const std::vector<numeric>& x) {
  std::vector<numeric> y(M.rows(), 0);
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    numeric acc = 0;
    for (Eigen::Index j = 0; j < M.cols(); ++j) {
      if (M(i, j) != 0 && !x[j].is_zero()) acc += Exact(M(i, j)) * x[j];
    }
    y[i] = acc;
  }
  return y;
}

numeric Dot(const std::vector<numeric>& a, const std::vector<numeric>& b) {
  numeric s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

// The quadratic forms of one witness x, exactly: xᵀx, xᵀRx and xᵀS′x with
// S′ = −(A_CᵀR + RA_C + ψR), i.e. xᵀS′x = −2 (A_C x)ᵀ(R x) − ψ xᵀRx.
struct Forms {
  numeric xx, xRx, xSx;
};

Forms ExactForms(const MatrixXd& A_C, const MatrixXd& R, const numeric& psi, const VectorXd& x) {
  const std::vector<numeric> ex = ExactVector(x);
  const std::vector<numeric> Rx = ExactTimes(R, ex);
  const std::vector<numeric> Ax = ExactTimes(A_C, ex);
  Forms f;
  f.xx = Dot(ex, ex);
  f.xRx = Dot(ex, Rx);
  f.xSx = -2 * Dot(Ax, Rx) - psi * f.xRx;
  return f;
}

// Candidate witnesses: eigenvectors of R (smallest, largest) and of the pencil (S′, R) (smallest),
// computed in floating point (any vector is a valid witness; exactness is in the evaluation).
struct Witnesses {
  VectorXd r_min, r_max, s_min, pencil_min;
};

Witnesses FindWitnesses(const MatrixXd& A_C, const MatrixXd& R, double psi) {
  Witnesses w;
  const int n = static_cast<int>(R.rows());
  Eigen::SelfAdjointEigenSolver<MatrixXd> er(R);
  w.r_min = er.eigenvectors().col(0);
  w.r_max = er.eigenvectors().col(n - 1);
  MatrixXd S = -(A_C.transpose() * R + R * A_C + psi * R);
  S = 0.5 * (S + S.transpose()).eval();
  Eigen::SelfAdjointEigenSolver<MatrixXd> es(S);
  w.s_min = es.eigenvectors().col(0);
  Eigen::GeneralizedSelfAdjointEigenSolver<MatrixXd> pencil(S, R, Eigen::ComputeEigenvectors | Eigen::Ax_lBx);
  w.pencil_min = pencil.info() == Eigen::Success ? VectorXd(pencil.eigenvectors().col(0)) : w.s_min;
  if (!w.pencil_min.allFinite()) w.pencil_min = w.s_min;
  return w;
}

// Whether the claim is provably false, by an exact witness; `why` names the broken statement.
// The verifier's VERIFIED means: R = Rᵀ, ψ, r_lo, φ_lo > 0, R − r_lo I ⪰ 0, r_hi I − R ⪰ 0,
// S′ ≻ 0, S′ − φ_lo R ⪰ 0, μ ≥ r_hi/r_lo, ε ≥ r_hi δ̄²/(ψ r_lo φ_lo). Each is refuted here only
// through exact inequalities on the data as stored.
bool ProvablyFalse(const MatrixXd& A_C, const verify::CertificateClaim& claim, std::string* why) {
  const numeric psi = Exact(claim.psi);
  if (!(claim.r_lo > 0) || !(claim.phi_lo > 0) || !(claim.psi > 0)) {
    *why = "a claimed bound is not positive";
    return true;
  }
  const numeric r_lo = Exact(claim.r_lo), r_hi = Exact(claim.r_hi), phi_lo = Exact(claim.phi_lo);
  const Witnesses w = FindWitnesses(A_C, claim.R, claim.psi);
  const std::vector<const VectorXd*> all = {&w.r_min, &w.r_max, &w.s_min, &w.pencil_min};
  std::vector<Forms> forms;
  for (const VectorXd* x : all) {
    if (!x->allFinite() || x->squaredNorm() == 0) continue;
    forms.push_back(ExactForms(A_C, claim.R, psi, *x));
  }
  numeric ray_max = 0, ray_min = -1, gen_min = -1;  // Rayleigh quotients: λ_max ≥, λ_min ≤, φ ≤
  for (const Forms& f : forms) {
    if (f.xRx - r_lo * f.xx < 0) { *why = "lambda_min(R) < r_lo"; return true; }
    if (r_hi * f.xx - f.xRx < 0) { *why = "lambda_max(R) > r_hi"; return true; }
    if (f.xSx <= 0) { *why = "S' is not positive definite"; return true; }
    if (f.xSx - phi_lo * f.xRx < 0) { *why = "phi < phi_lo"; return true; }
    const numeric q = f.xRx / f.xx;
    if (q > ray_max) ray_max = q;
    if (ray_min < 0 || q < ray_min) ray_min = q;
    if (f.xRx > 0) {
      const numeric g = f.xSx / f.xRx;
      if (gen_min < 0 || g < gen_min) gen_min = g;
    }
  }
  if (ray_min <= 0) return false;  // (R ⪰ 0 was not refuted: nothing more to compare)
  // True μ = λ_max/λ_min ≥ ray_max/ray_min; true ε = λ_max δ̄²/(ψ λ_min φ) ≥ ray_max δ̄²/(ψ ray_min gen_min).
  if (claim.mu && Exact(*claim.mu) < ray_max / ray_min) { *why = "mu < lambda_max/lambda_min"; return true; }
  if (claim.eps && claim.delta_bar && gen_min > 0) {
    const numeric d = Exact(*claim.delta_bar);
    if (Exact(*claim.eps) < ray_max * d * d / (psi * ray_min * gen_min)) { *why = "eps < true eps"; return true; }
  }
  return false;
}

// --- random closed loops ------------------------------------------------------------------------

struct Case {
  MatrixXd A_C;
  double psi = 0;
  std::optional<double> delta_bar;
};

class Generator {
 public:
  explicit Generator(unsigned long seed, int max_n) : rng_(seed), max_n_(max_n) {}

  int PickN() {
    const double u = Uniform(0, 1);
    if (u < 0.80 || max_n_ <= 8) return Int(1, std::min(8, max_n_));
    if (u < 0.92 || max_n_ <= 20) return Int(9, std::min(20, max_n_));
    return Int(21, max_n_);
  }

  Case Next(int n) {
    Case c;
    c.psi = LogUniform(1e-3, 10);
    const double scale = LogUniform(1e-2, 1e2);
    // Block-diagonal D with eigenvalues −ψ/2 − g (real 1×1 or complex 2×2 blocks).
    MatrixXd T = MatrixXd::Zero(n, n);
    const bool near_boundary = Uniform(0, 1) < 0.3;
    for (int i = 0; i < n;) {
      const double gap = near_boundary && Uniform(0, 1) < 0.5 ? c.psi * LogUniform(1e-9, 1e-6)
                                                             : scale * LogUniform(1e-6, 1e2);
      const double re = -c.psi / 2 - gap;
      if (i + 1 < n && Uniform(0, 1) < 0.4) {
        const double im = scale * LogUniform(1e-3, 1e2);
        T(i, i) = re;
        T(i + 1, i + 1) = re;
        T(i, i + 1) = im;
        T(i + 1, i) = -im;
        i += 2;
      } else {
        T(i, i) = re;
        i += 1;
      }
    }
    // Strictly (block) upper part: non-normality of random size.
    const double nu = Uniform(0, 1) < 0.2 ? 0.0 : scale * LogUniform(1e-3, 1e4) / std::sqrt(n);
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        if (T(i, j) == 0 && !(j == i + 1 && T(j, i) != 0)) T(i, j) = nu * Normal();
      }
    }
    // Orthogonal similarity (Q from a Gaussian QR), or none for a quarter of the cases.
    if (Uniform(0, 1) < 0.75) {
      MatrixXd G(n, n);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) G(i, j) = Normal();
      const MatrixXd Q = Eigen::HouseholderQR<MatrixXd>(G).householderQ();
      c.A_C = Q * T * Q.transpose();
    } else {
      c.A_C = T;
    }
    if (Uniform(0, 1) < 0.7) c.delta_bar = LogUniform(1e-6, 1e2);
    return c;
  }

  double Uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  double LogUniform(double a, double b) { return std::exp(Uniform(std::log(a), std::log(b))); }
  double Normal() { return std::normal_distribution<double>(0, 1)(rng_); }
  int Int(int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng_); }
  std::mt19937_64& rng() { return rng_; }

 private:
  std::mt19937_64 rng_;
  int max_n_;
};

// The linear claim the verifier reads for a certificate's stored numbers.
verify::CertificateClaim ClaimOf(const certify::Certificate& cert, const std::optional<double>& delta_bar) {
  verify::CertificateClaim claim;
  claim.psi = cert.psi;
  claim.R = cert.R;
  claim.r_lo = cert.lambda_min_R;
  claim.r_hi = cert.lambda_max_R;
  claim.phi_lo = cert.phi;
  claim.mu = cert.mu;
  if (delta_bar) {
    claim.delta_bar = *delta_bar;
    claim.eps = cert.eps;
  }
  return claim;
}

// An honest claim: the numbers the design path stores after its back-off, and the verifier's
// last verdict on them (`attempts` counts the verifier calls the back-off made).
struct HonestResult {
  verify::CertificateClaim claim;
  verify::VerificationReport report;
  int attempts = 0;
};

// The claim `stabilis design` would store for this loop, or nullopt when the design path itself
// finds no certificate (ψ beyond ψ_max, solver failure, or a λ_min(R) or φ that the first
// rounding, margin 1e-9, already makes non-positive). The back-off is
// certify::ProveLinearCertificate with the linear verifier as its prover, so the claim returned
// is the first of the margins 1e-9, 1e-6, 1e-3 that verifies, or the last one tried.
using VerifyFunction = std::function<verify::VerificationReport(const MatrixXd&, const verify::CertificateClaim&)>;
std::optional<HonestResult> HonestClaim(const Case& c, const VerifyFunction& verify_claim) {
  const int n = static_cast<int>(c.A_C.rows());
  certify::Certificate cert;
  try {
    cert = certify::ComputeLinearCertificate(c.A_C, MatrixXd::Identity(n, n), c.psi,
                                             c.delta_bar.value_or(0.0));
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (cert.status != certify::Certificate::Status::kCertified) return std::nullopt;
  certify::Certificate first = cert;
  certify::RoundOutwardForVerification(c.A_C, &first);
  if (first.status != certify::Certificate::Status::kCertified || !(first.phi > 0)) return std::nullopt;
  HonestResult out;
  const certify::CertificateProver prove = [&](const certify::Certificate& candidate) {
    ++out.attempts;
    return verify_claim(c.A_C, ClaimOf(candidate, c.delta_bar));
  };
  out.report = certify::ProveLinearCertificate(c.A_C, &cert, prove);
  out.claim = ClaimOf(cert, c.delta_bar);
  return out;
}

// Nudges: each returns the perturbed loop matrix (usually A_C itself) and claim.
enum class Nudge { kRLo, kRHi, kPhi, kPsi, kMu, kEps, kRIndefinite, kRRandom, kShiftA, kCount };
const char* NudgeName(Nudge k) {
  switch (k) {
    case Nudge::kRLo: return "r_lo raised";
    case Nudge::kRHi: return "r_hi lowered";
    case Nudge::kPhi: return "phi_lo raised";
    case Nudge::kPsi: return "psi raised";
    case Nudge::kMu: return "mu lowered";
    case Nudge::kEps: return "eps lowered";
    case Nudge::kRIndefinite: return "R made indefinite";
    case Nudge::kRRandom: return "R entries nudged";
    case Nudge::kShiftA: return "A_C shifted right";
    default: return "?";
  }
}

void Perturb(Nudge kind, Generator& g, MatrixXd* A_C, verify::CertificateClaim* claim) {
  const double tiny = g.LogUniform(1e-12, 1e-1);  // relative size of the lie
  const int n = static_cast<int>(A_C->rows());
  Eigen::SelfAdjointEigenSolver<MatrixXd> er(claim->R);
  const double lmin = er.eigenvalues()(0), lmax = er.eigenvalues()(n - 1);
  switch (kind) {
    case Nudge::kRLo: claim->r_lo = lmin * (1 + tiny); break;
    case Nudge::kRHi: claim->r_hi = lmax * (1 - tiny); break;
    case Nudge::kPhi: claim->phi_lo = claim->phi_lo / (1 - 1e-9) / (1 - 1e-9) * (1 + tiny); break;
    case Nudge::kPsi: claim->psi = claim->psi + claim->phi_lo * (1 + tiny); break;
    case Nudge::kMu: claim->mu = lmax / lmin * (1 - tiny); break;
    case Nudge::kEps:
      if (claim->eps) claim->eps = *claim->eps * (1 - 1e-9) * (1 - 1e-9) * (1 - 1e-9) * (1 - tiny);
      else claim->r_lo = lmin * (1 + tiny);  // no ε claimed: fall back to r_lo
      break;
    case Nudge::kRIndefinite: {
      // R − (λ_min + t)·v vᵀ has the eigenvalue −t along v: R is no longer positive definite.
      const VectorXd v = er.eigenvectors().col(0);
      const double c = lmin * (1 + tiny);
      for (int i = 0; i < n; ++i)
        for (int j = i; j < n; ++j) {
          const double value = claim->R(i, j) - c * (v(i) * v(j));
          claim->R(i, j) = value;
          claim->R(j, i) = value;
        }
      break;
    }
    case Nudge::kRRandom: {
      const double rel = g.LogUniform(1e-14, 1e-1) * lmax;
      for (int i = 0; i < n; ++i)
        for (int j = i; j < n; ++j) {
          const double value = claim->R(i, j) + rel * g.Normal();
          claim->R(i, j) = value;
          claim->R(j, i) = value;
        }
      break;
    }
    case Nudge::kShiftA: {
      // A_C + t I: S′ decreases by 2t R; with t ≥ φ/2 the claimed φ_lo (and soon S′ ≻ 0) fails.
      const double t = claim->phi_lo * g.LogUniform(0.5, 10) * (1 + tiny);
      for (int i = 0; i < n; ++i) (*A_C)(i, i) += t;
      break;
    }
    default: break;
  }
}

// --- statistics ----------------------------------------------------------------------------------

struct Timing {
  long count = 0;
  double total = 0, max = 0;
  void Add(double s) {
    ++count;
    total += s;
    max = std::max(max, s);
  }
};

// Honest claims of one range of n, and how many verifier calls the back-off needed.
struct HonestTally {
  long claims = 0, verified = 0;
  std::map<int, long> attempts;  // verifier calls → claims (verified or not)
};

struct Stats {
  long generated = 0, no_honest = 0;
  long honest = 0, honest_verified = 0;
  std::map<int, HonestTally> honest_by_bucket;  // 8, 20, 50 as by_n_bucket
  std::map<std::string, long> honest_unproven;  // first failed check → count
  std::map<std::string, long> honest_false;     // unproven honest claims an exact witness refutes
  std::map<std::string, long> honest_true_unproven;  // the others (no witness refutes them)
  long perturbed = 0, perturbed_refuted = 0, perturbed_not_proven = 0, false_verified = 0, uncertain = 0;
  std::map<std::string, long> perturbed_by_kind;
  std::map<int, Timing> by_n_bucket;  // 1..8, 9..20, 21..50
  Timing all;
};

int Bucket(int n) { return n <= 8 ? 8 : n <= 20 ? 20 : 50; }

std::string FailureKey(const verify::VerificationReport& r) {
  for (const auto& c : r.checks) {
    if (!c.passed()) return c.name + " (" + verify::OutcomeToString(c.outcome) + ")";
  }
  return r.first_failure;
}

void DumpCase(const std::string& path, const MatrixXd& A_C, const verify::CertificateClaim& claim,
              const std::string& why, const verify::VerificationReport& report) {
  std::ofstream out(path);
  out.precision(17);
  out << "# false VERIFIED: the claim is provably false (" << why << ")\n";
  out << "psi " << claim.psi << "\nr_lo " << claim.r_lo << "\nr_hi " << claim.r_hi << "\nphi_lo "
      << claim.phi_lo << "\n";
  if (claim.mu) out << "mu " << *claim.mu << "\n";
  if (claim.delta_bar) out << "delta_bar " << *claim.delta_bar << "\n";
  if (claim.eps) out << "eps " << *claim.eps << "\n";
  out << "A_C " << A_C.rows() << "\n" << A_C << "\nR\n" << claim.R << "\n";
  out << report.FullReport();
}

// Honest-unproven rate over the buckets up to `max_bucket` (n ≤ 20: the target range).
double UnprovenPercent(const Stats& s, int max_bucket, long* claims) {
  long total = 0, verified = 0;
  for (const auto& [bucket, t] : s.honest_by_bucket) {
    if (bucket > max_bucket) continue;
    total += t.claims;
    verified += t.verified;
  }
  *claims = total;
  return total ? 100.0 * static_cast<double>(total - verified) / static_cast<double>(total) : 0.0;
}

void PrintSummary(const Stats& s, const Options& o, double wall, bool final) {
  auto ms = [](const Timing& t) { return t.count ? 1e3 * t.total / t.count : 0.0; };
  long claims_20 = 0, claims_all = 0;
  const double rate_20 = UnprovenPercent(s, 20, &claims_20), rate_all = UnprovenPercent(s, 1 << 30, &claims_all);
  if (o.json && final) {
    std::printf("{\"checks\": %ld, \"honest\": %ld, \"honest_verified\": %ld, \"honest_unproven\": %ld, "
                "\"honest_unproven_percent_n_le_20\": %.4f, \"honest_claims_n_le_20\": %ld, "
                "\"perturbed\": %ld, \"perturbed_refuted\": %ld, \"perturbed_not_proven\": %ld, "
                "\"false_verified\": %ld, \"uncertain_discarded\": %ld, \"no_honest_certificate\": %ld, "
                "\"mean_ms\": %.4f, \"max_ms\": %.3f, \"wall_s\": %.1f}\n",
                s.all.count, s.honest, s.honest_verified, s.honest - s.honest_verified, rate_20, claims_20,
                s.perturbed, s.perturbed_refuted, s.perturbed_not_proven, s.false_verified, s.uncertain,
                s.no_honest, ms(s.all), 1e3 * s.all.max, wall);
    return;
  }
  std::printf("%s checks %ld (%.0f/s wall, verify mean %.3f ms, max %.1f ms) | honest %ld verified %ld "
              "unproven %ld (%.2f %% at n <= 20, %.2f %% overall) | perturbed %ld refuted %ld not proven %ld "
              "FALSE-VERIFIED %ld | uncertain nudges %ld, no honest certificate %ld\n",
              final ? "final:" : "progress:", s.all.count, s.all.count / std::max(wall, 1e-9), ms(s.all),
              1e3 * s.all.max, s.honest, s.honest_verified, s.honest - s.honest_verified, rate_20, rate_all,
              s.perturbed, s.perturbed_refuted, s.perturbed_not_proven, s.false_verified, s.uncertain,
              s.no_honest);
  if (final) {
    for (const auto& [bucket, t] : s.by_n_bucket) {
      std::printf("  n <= %2d: %ld verifier calls, mean %.3f ms, max %.1f ms\n", bucket, t.count, ms(t),
                  1e3 * t.max);
    }
    for (const auto& [bucket, t] : s.honest_by_bucket) {
      std::printf("  honest n <= %2d: %ld claims, %ld unproven (%.2f %%); verifier calls per claim:", bucket,
                  t.claims, t.claims - t.verified,
                  t.claims ? 100.0 * static_cast<double>(t.claims - t.verified) / static_cast<double>(t.claims) : 0.0);
      for (const auto& [calls, count] : t.attempts) std::printf(" %d: %ld", calls, count);
      std::printf("\n");
    }
    for (const auto& [why, count] : s.honest_unproven) std::printf("  honest unproven: %ld x %s\n", count, why.c_str());
    for (const auto& [why, count] : s.honest_false) {
      std::printf("  honest claim provably false (design-path rounding): %ld x %s\n", count, why.c_str());
    }
    for (const auto& [why, count] : s.honest_true_unproven) {
      std::printf("  honest claim unproven, not refuted by a witness: %ld x %s\n", count, why.c_str());
    }
    for (const auto& [kind, count] : s.perturbed_by_kind) std::printf("  perturbed: %ld x %s\n", count, kind.c_str());
  }
  std::fflush(stdout);
}

bool ParseArgs(int argc, char** argv, Options* o) {
  if (argc < 2) return false;
  o->count = std::atol(argv[1]);
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    const char* v = nullptr;
    if (a == "--seed" && (v = value())) o->seed = std::strtoul(v, nullptr, 10);
    else if (a == "--max-n" && (v = value())) o->max_n = std::atoi(v);
    else if (a == "--report-every" && (v = value())) o->report_every = std::atol(v);
    else if (a == "--dump" && (v = value())) o->dump = v;
    else if (a == "--json") o->json = true;
    else return false;
  }
  return o->count > 0 && o->max_n >= 1 && o->report_every > 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!ParseArgs(argc, argv, &o)) {
    std::fprintf(stderr, "usage: soak_verify N [--seed S] [--max-n 50] [--report-every K] [--dump FILE] [--json]\n");
    return 2;
  }
  Generator g(o.seed, o.max_n);
  Stats s;
  const auto start = std::chrono::steady_clock::now();
  auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  auto run = [&](const MatrixXd& A_C, const verify::CertificateClaim& claim, int n) {
    const auto t0 = std::chrono::steady_clock::now();
    verify::VerificationReport report = verify::VerifyCertificate(A_C, claim);
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    s.all.Add(dt);
    s.by_n_bucket[Bucket(n)].Add(dt);
    return report;
  };
  long next_report = o.report_every;
  while (s.all.count < o.count) {
    const int n = g.PickN();
    const Case c = g.Next(n);
    ++s.generated;
    const std::optional<HonestResult> result =
        HonestClaim(c, [&](const MatrixXd& A_C, const verify::CertificateClaim& claim) { return run(A_C, claim, n); });
    if (!result) {
      ++s.no_honest;
      continue;
    }
    // Honest claim: the back-off's last verdict.
    const verify::CertificateClaim* honest = &result->claim;
    const verify::VerificationReport& hr = result->report;
    ++s.honest;
    HonestTally& tally = s.honest_by_bucket[Bucket(n)];
    ++tally.claims;
    ++tally.attempts[result->attempts];
    std::string honest_why;
    if (hr.verified()) {
      ++s.honest_verified;
      ++tally.verified;
      // A sample of the verified honest claims is also checked for falseness (if the design
      // path's rounding ever stored a false number, a VERIFIED would be a verifier bug too).
      if (s.honest_verified % 16 == 1 && ProvablyFalse(c.A_C, *honest, &honest_why)) {
        ++s.false_verified;
        DumpCase(o.dump, c.A_C, *honest, honest_why, hr);
        std::printf("FALSE VERIFIED (verifier bug) of a design-path claim that is false because %s; "
                    "case written to %s\n", honest_why.c_str(), o.dump.c_str());
        PrintSummary(s, o, wall(), true);
        return 1;
      }
    } else {
      ++s.honest_unproven[FailureKey(hr)];
      // Unproven: is the stored claim actually false (a design-path rounding bug) or true?
      // Keyed by the decade of κ(R) = r_hi/r_lo: how ill-conditioned R was.
      const std::string decade =
          honest->r_lo > 0 && honest->r_hi > 0
              ? " (kappa(R) ~ 1e" + std::to_string(static_cast<int>(std::floor(std::log10(honest->r_hi / honest->r_lo)))) + ")"
              : " (a bound not positive after rounding)";
      if (ProvablyFalse(c.A_C, *honest, &honest_why)) ++s.honest_false[honest_why + decade];
      else ++s.honest_true_unproven[FailureKey(hr) + decade];
    }
    // One perturbed claim per honest one.
    const Nudge kind = static_cast<Nudge>(g.Int(0, static_cast<int>(Nudge::kCount) - 1));
    MatrixXd A_p = c.A_C;
    verify::CertificateClaim claim = *honest;
    Perturb(kind, g, &A_p, &claim);
    std::string why;
    if (!ProvablyFalse(A_p, claim, &why)) {
      ++s.uncertain;
    } else {
      const verify::VerificationReport pr = run(A_p, claim, n);
      ++s.perturbed;
      ++s.perturbed_by_kind[std::string(NudgeName(kind)) + " -> " + why];
      if (pr.verified()) {
        ++s.false_verified;
        DumpCase(o.dump, A_p, claim, why, pr);
        std::printf("FALSE VERIFIED (verifier bug): n = %d, nudge '%s', the claim is false because %s; "
                    "case written to %s\n%s", n, NudgeName(kind), why.c_str(), o.dump.c_str(),
                    pr.FullReport().c_str());
        PrintSummary(s, o, wall(), true);
        return 1;
      }
      if (pr.verdict == verify::VerificationReport::Verdict::kRefuted) ++s.perturbed_refuted;
      else ++s.perturbed_not_proven;
    }
    if (s.all.count >= next_report) {
      PrintSummary(s, o, wall(), false);
      next_report += o.report_every;
    }
  }
  PrintSummary(s, o, wall(), true);
  return 0;
}
