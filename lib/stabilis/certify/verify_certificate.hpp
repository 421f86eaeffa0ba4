// The independent verifier of a stability certificate (`stabilis verify`).
//
// A certificate (Rubio 2018, eqs. (15)–(20), corrected in DESIGN.md) for the closed loop
// ė = A_C e + δ, A_C = A − BK ∈ ℝ^{n×n}, consists of a stored symmetric R ∈ F^{n×n}, the shift
// ψ > 0 and the numbers it reports. A floating-point R never solves A_CᵀR + RA_C + ψR = −S
// exactly, so the verifier proves what the *stored* R certifies, with
//
//   S′ := −(A_CᵀR + R A_C + ψR)                                                    (the S of R)
//
// and reduces every reported number to a definiteness statement of a shifted matrix:
//
//   r_lo ≤ λ_min(R)        ⟸  R − r_lo·I ⪰ 0,  r_lo > 0   (so R ≻ 0)
//   λ_max(R) ≤ r_hi        ⟸  r_hi·I − R ⪰ 0
//   S′ ≻ 0                                              (so V = eᵀRe decays at rate ≥ ψ)
//   φ_lo ≤ φ = λ_min(S′, R) ⟸  S′ − φ_lo·R ⪰ 0,  φ_lo > 0
//   μ = λ_max/λ_min ≤ r_hi / r_lo                       ≤ claimed μ
//   ε = η/(λ_min φ), η = λ_max δ̄²/ψ (norm form ‖δ‖ ≤ δ̄) ≤ r_hi δ̄² / (ψ r_lo φ_lo) ≤ claimed ε
//
// The last two comparisons are made in exact rational arithmetic on the stored doubles (and on
// ψ, exact when given as a decimal); the printed bounds are those rationals rounded upward
// (an exact enclosure by adjacent doubles, verify_internal/rational.hpp). A claim smaller than
// what is proven is REFUTED as "overstated".
//
// The definiteness statements are proven by verify_definiteness.hpp: exact LDLᵀ on the exact
// data when n ≤ VerifyOptions::exact_max_n, otherwise rigorous floating point on an interval
// enclosure of the shifted matrix (each product and sum enclosed by rounding outward with
// std::nextafter) followed by Rump's shifted-Cholesky criterion. The verifier shares no code
// with the design path (it includes no solver of lib/certify or lib/design).
//
// Verdict: VERIFIED (exact | rigorous) when every check is proven; REFUTED when some check is
// disproven, NOT PROVEN when none is but some could not be proven — a certificate that cannot be
// proven is never reported as verified. Exit code 0 / 1. This file is the linear half; the whole
// design (operating point, δ̄, region, chain) is verify_design.hpp.
#pragma once

#include <ginac/numeric.h>

#include <optional>
#include <string>
#include <vector>

#include "stabilis/certify/verify_definiteness.hpp"
#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify::verify {

// The numbers a certificate reports, as stored (e.g. in design.json).
struct CertificateClaim {
  double psi = 0.0;  // shift ψ > 0 of A_CᵀR + RA_C + ψR = −S
  std::optional<GiNaC::numeric>
      psi_exact;                    // ψ as an exact rational (from a decimal); overrides psi
  Eigen::MatrixXd R;                // n × n, must be exactly symmetric
  double r_lo = 0.0;                // claimed lower bound of λ_min(R), > 0
  double r_hi = 0.0;                // claimed upper bound of λ_max(R)
  double phi_lo = 0.0;              // claimed lower bound of φ = λ_min(S′, R), > 0
  std::optional<double> mu;         // claimed μ (an upper bound of λ_max/λ_min)
  std::optional<double> delta_bar;  // δ̄ with ‖δ‖ ≤ δ̄ (norm form); needed for eps
  std::optional<double> eps;        // claimed ultimate bound ε
};

struct VerifyOptions {
  enum class MethodChoice { kAuto, kExact, kRigorous };
  MethodChoice method = MethodChoice::kAuto;  // kAuto: exact when n ≤ exact_max_n
  // Largest n for the exact path under kAuto. Measured (Release, a loaded 2-core machine, all
  // checks of one certificate, dense random data): exact 1 ms at n = 12, 15 ms at n = 16,
  // 20–32 ms at n = 20, 60 ms at n = 24, 140 ms at n = 30, 0.9 s at n = 50; rigorous 0.5 ms at
  // n = 12, 1.4 ms at n = 20, ~10 ms at n = 50. n ≤ 20 keeps the exact path under 50 ms.
  int exact_max_n = 20;
  // Robust certificates (a spec whose parameters carry ranges, verify_design.hpp): the most
  // parameter sub-boxes the proof of the linear part over the box P may examine (each costs one
  // ball evaluation of [A B](p) and one Rump test); when they run out without a disproof the
  // check is NOT PROVEN. Must be >= 1.
  int robust_max_boxes = 4096;
  // Sub-boxes of the box around Ω_c the direct decrease proof examines at most (each one
  // Dual<Ball> evaluation of ∂f/∂z and one Rump test, more at the Jacobian's vertices). Must be >= 1.
  int decrease_max_boxes = 40000;
  // Sub-boxes of the shell proof beyond the Jacobian condition's level (certificate.decrease.inner_c
  // > 0; each one Dual<Ball> and one second-order jet evaluation of f, about 100 µs on the
  // cart-pole) in up to four states, doubled for each state beyond four up to
  // decrease_shell_max_boxes_ceiling (the sub-boxes cover a sphere of dimension n − 1): twice the
  // designer's own caps per level (DecreaseRegionOptions::shell_max_boxes and its ceiling). The
  // verifier takes 1.0–1.15x the designer's sub-boxes on the bundled shells (bench_decrease).
  // Both must be >= 1.
  int decrease_shell_max_boxes = 8000;
  int decrease_shell_max_boxes_ceiling = 32000;
  // The shell proof's budget for n states: decrease_shell_max_boxes · 2^(n − 4) for n > 4, at most
  // the ceiling (never below decrease_shell_max_boxes).
  int DecreaseShellBoxesFor(int n) const;
  // The document's linear part and its direct decrease claim only, not the region, remainder
  // and chain of the certificate: for the designer, which adds a decrease record to a document
  // whose other claims the verifier has proven already. `stabilis verify` never sets it.
  bool decrease_only = false;

  // False with a message naming the field when an option is out of range.
  bool IsValid(std::string* error) const;
};

// Which part of a claim a check is about (the design path backs off by stage, see
// certificate.hpp; reports group by it).
enum class Stage {
  kInput,        // well-formed numbers and sizes
  kConsistency,  // the document against the spec: hash, operating point, gains, limits, uncertainty
  kLinear,       // R, S′, φ, μ: the Lyapunov algebra
  kNonlinear,    // δ̄ over the region: remainder, disturbances, residual, limits on the region
  kRegion,       // η, ε, the level c and the inequalities on the stored numbers
  kChain,        // the finite-time descent to the attracting level
  kSampled,      // the sampled (zero-order-hold) certificate at the controller's Tₛ
};
std::string StageToString(Stage stage);

struct CheckResult {
  std::string name;  // e.g. "phi >= phi_lo"
  Outcome outcome = Outcome::kUnproven;
  std::string detail;  // how it was decided
  Stage stage = Stage::kLinear;
  // The design.json fields the check reads (e.g. "certificate.phi"): a false check names what
  // to look at.
  std::vector<std::string> fields;
  bool passed() const { return outcome == Outcome::kProven; }
};

// The bounds a VERIFIED report proves (all upward/downward rounded as their direction needs).
struct ProvenBounds {
  double r_lo = 0.0;                // λ_min(R) ≥ r_lo
  double r_hi = 0.0;                // λ_max(R) ≤ r_hi
  double phi_lo = 0.0;              // φ ≥ phi_lo
  double mu_upper = 0.0;            // μ ≤ mu_upper (r_hi / r_lo rounded up)
  std::optional<double> eps_upper;  // ε ≤ eps_upper when δ̄ was given
};

struct VerificationReport {
  enum class Verdict {
    kVerified,      // every check proven
    kRefuted,       // some check provably false
    kNotProven,     // nothing false, but some check could not be proven
    kNotCertified,  // the document claims no certificate (and nothing it states is false)
  };
  Verdict verdict = Verdict::kRefuted;
  Method method = Method::kExact;   // how the definiteness checks were proven
  std::vector<CheckResult> checks;  // in the order they were made
  // "name: detail" of the check the verdict rests on (the first disproven one, else the first
  // unproven one); empty if verified.
  std::string first_failure;
  std::vector<std::string> first_failure_fields;  // that check's fields
  Stage first_failure_stage = Stage::kInput;
  std::vector<std::string> notes;   // what the claim does not cover (printed, no effect on the verdict)
  ProvenBounds bounds;              // meaningful only when verified

  bool verified() const { return verdict == Verdict::kVerified; }
  int ExitCode() const { return verified() ? 0 : 1; }
  // Adds a check (keeps first_failure current; call Conclude() after the last one).
  void Add(CheckResult check);
  // Sets the verdict from the checks: REFUTED if any is disproven, else NOT PROVEN if any is
  // unproven, else VERIFIED; `claims_certificate` false turns the last two into NOT CERTIFIED.
  void Conclude(bool claims_certificate = true);
  // "VERIFIED (exact)", "REFUTED: <failure>", "NOT PROVEN: <failure>", "NOT CERTIFIED: ...".
  std::string BriefReport() const;
  // One line per check.
  std::string FullReport() const;

 private:
  Outcome first_failure_outcome_ = Outcome::kProven;
};
// "VERIFIED", "REFUTED", "NOT PROVEN", "NOT CERTIFIED".
std::string VerdictToString(VerificationReport::Verdict verdict);

// Verifies `claim` for the closed-loop matrix A_C given exactly (rational entries, e.g. from
// exact decimal spec parameters). @throws InputError if A_C is not square and rational, R is not
// n × n, or the options are invalid. Numerical trouble is never thrown: it is a failed check.
VerificationReport VerifyCertificate(const ExactMatrix& A_C, const CertificateClaim& claim,
                                     const VerifyOptions& options = {});
// The same for A_C given as doubles (taken as the exact dyadic rationals they are).
VerificationReport VerifyCertificate(const Eigen::MatrixXd& A_C, const CertificateClaim& claim,
                                     const VerifyOptions& options = {});

}  // namespace stabilis::certify::verify
