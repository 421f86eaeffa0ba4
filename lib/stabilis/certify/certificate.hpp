// Certificate numbers of uniform ultimate boundedness (Rubio 2018, Theorem 1, eqs. (15)–(27)),
// with the region on which they hold for the nonlinear plant.
//
// Names follow the paper: A_C = A − B K (n×n), S ≻ 0 and ψ > 0 chosen, R the solution of the
// shifted Lyapunov equation (15)  A_Cᵀ R + R A_C + ψ R = −S  (lyapunov.hpp), e = x − x* the error.
//
// Lemma (the paper's (20)–(21), with Young's inequality made explicit). Let ė = A_C e + δ and
// L = eᵀRe. Then
//   L̇ = eᵀ(A_CᵀR + RA_C)e + 2eᵀRδ = −eᵀSe − ψL + 2eᵀRδ
//      ≤ −eᵀSe − ψL + ψL + δᵀRδ/ψ          (Young: 2aᵀRb ≤ ψ aᵀRa + bᵀRb/ψ, R ≻ 0)
//      ≤ −φ L + η,
// with φ = λ_min(S, R) = min_e eᵀSe / eᵀRe, the smallest eigenvalue of the symmetric-definite
// pencil S v = λ R v (= λ_min(S R⁻¹), computed as a generalised symmetric eigenproblem through the
// Cholesky factor of R, never from S R⁻¹), and η ≥ δᵀRδ/ψ:
//   * norm form (default):  η = λ_max(R) δ̄²/ψ for ‖δ‖₂ ≤ δ̄;
//   * quadratic form (the paper's δᵀRδ/ψ, δ̄ a vector of componentwise bounds |δ_i| ≤ δ̄_i):
//     η = δ̄ᵀ|R|δ̄/ψ with |R| the entrywise absolute value — the rigorous version of the paper's
//     δ̄ᵀRδ̄/ψ (equal to it when R ≥ 0 entrywise).
// Comparison (Grönwall) gives L(t) ≤ e^(−φt) L(0) + η/φ, and with λ_min(R)‖e‖² ≤ L ≤ λ_max(R)‖e‖²
//   ‖e(t)‖² ≤ μ e^(−φt) ‖e(0)‖² + ε,   μ = λ_max(R)/λ_min(R) ≥ 1,   ε = η/(λ_min(R) φ)   (16), (27).
// For the nonlinear plant δ̄ holds only on a region; see region.hpp: the envelope holds for
// e(0) ∈ Ω_c = {eᵀRe ≤ c} with η = η(c), and trajectories enter {eᵀRe ≤ η/φ} (ultimate_c).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "stabilis/certify/decrease_record.hpp"
#include "stabilis/certify/lyapunov.hpp"
#include "stabilis/certify/region.hpp"
#include "stabilis/certify/robust_record.hpp"
#include "stabilis/certify/shape_record.hpp"
#include "stabilis/certify/verify_certificate.hpp"
#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify {

// How η is formed from the disturbance bound.
enum class EtaForm {
  kNorm,       // η = λ_max(R) δ̄²/ψ, δ̄ ≥ ‖δ‖₂
  kQuadratic,  // η = δ̄ᵀ|R|δ̄/ψ, δ̄_i ≥ |δ_i| (the paper's δᵀRδ/ψ)
};
std::string EtaFormToString(EtaForm form);
bool StringToEtaForm(const std::string& text, EtaForm* form);

struct Certificate {
  enum class Bound {
    kGiven,          // δ̄ supplied by the caller (ComputeLinearCertificate)
    kEstimate,       // δ̄(c) from global optimisation: an estimate, not a proof
    kIntervalProof,  // δ̄(c) from interval enclosures of the second derivatives: a proof
  };
  enum class Status {
    kCertified,      // all numbers valid and a region (or the given δ̄) certifies; with a prover
                     // (CertificateOptions::prove), the independent verifier proved the claim
    kNoRegion,       // R, μ, φ valid, but η(c) ≥ φ c on every scanned level
    kEstimateOnly,   // only the optimised estimate of δ̄ finds a region: nothing is proven
    kNotProvable,    // a region was found but the verifier could not prove it at working precision
    kNoSolution,     // no positive definite R: some Re λ(A_C) ≥ −ψ/2, or ψ ≤ 0; see psi_max
    kNumericalFailure,  // R or S not numerically positive definite, Lyapunov solve failed
  };

  Eigen::MatrixXd R, S;          // n×n
  std::string S_rule;            // how S was chosen, for people (certificate_spec.hpp DescribeS); "" unknown
  double psi = 0.0;              // shift ψ of (15)
  double psi_max = 0.0;          // −2 × spectral abscissa of A_C (ψ must be below)
  double mu = 0.0;               // λ_max(R)/λ_min(R)
  double phi = 0.0;              // λ_min(S, R)
  double eta = 0.0;              // η at region_c (or for the given δ̄)
  double eps = 0.0;              // η/(λ_min(R) φ): the level bound ε_c (texts say eps_c)
  double lambda_min_R = 0.0, lambda_max_R = 0.0;
  double region_c = 0.0;         // Ω_c = {eᵀRe ≤ c}; +inf for a given global δ̄
  double region_radius = 0.0;    // √(region_c/λ_max(R)): the largest ball ‖e‖ ≤ r inside Ω_c
  double ultimate_c = 0.0;       // η/φ: trajectories from Ω_c enter {eᵀRe ≤ ultimate_c}
  double attracting_c = 0.0;     // level reached in finite time from Ω_c (region.hpp chain argument)
  double eps_attracting = 0.0;  // η(attracting_c)/(λ_min(R) φ): envelope once inside Ω_attracting,
                                // the finite-time bound ε_T (texts say eps_T)
  double attracting_delta_bar = 0.0;  // δ̄(attracting_c)
  std::vector<double> chain;     // the descent's levels, region_c first, attracting_c last
  double finite_time = 0.0;      // s: every trajectory from Ω_c is inside Ω_attracting_c after it
  double stay_radius = 0.0;      // √(region_c/λ_min(R)): ‖e(t)‖ stays below it from Ω_c
  double final_radius = 0.0;     // √(attracting_c/λ_min(R)): ‖e‖ once inside Ω_attracting_c
  Eigen::VectorXd final_box;     // √(attracting_c (R⁻¹)_kk): |e_k| there, in each state's unit
  double delta_bar = 0.0;        // δ̄ at region_c (or the given one; ‖δ̄‖ for the quadratic form)
  double region_c_proof = 0.0;   // largest level proved by intervals (0: none)
  double region_c_estimate = 0.0;  // largest level by the optimised estimate (0: none / not run)
  // The falsification level of this R (falsification.hpp; informational, sampled, not proven):
  // the smallest level above ultimate_c found with V̇ ≥ 0 under an admissible disturbance, 0 when none was
  // found up to falsification_scanned_to (0 too: not run). A sound certificate has region_c < it.
  double falsification_c = 0.0;
  double falsification_scanned_to = 0.0;
  // kNoRegion after a scan: the smallest η(c)/(φ c) over the scanned levels (≥ 1: no level
  // holds) and the level c where it occurred (region.hpp, RegionResult); 0 when not recorded.
  double min_eta_ratio = 0.0;
  double min_eta_ratio_c = 0.0;
  double lyapunov_residual = 0.0;  // scaled residual of (15)
  EtaForm eta_form = EtaForm::kNorm;
  Bound bound = Bound::kGiven;
  Status status = Status::kNumericalFailure;
  std::string proof;             // how δ̄ was bounded, term by term
  bool certified = false;
  std::string message;           // one line for people
  std::string verification;      // the independent verifier's verdict on the stored claim (with a prover)
  // The robust form (a model with uncertain parameters): φ is then φ_P over the box and δ̄ the
  // bound over it (robust_certificate.hpp); empty for a nominal certificate.
  std::optional<RobustRecord> robust;
  // `certificate.S: optimize`: the shapes tried and the one chosen (shape_search.hpp).
  std::optional<ShapeSearch> shape_search;
  // The direct decrease proof of a region with the same R (decrease_region.hpp): its own rate φ′,
  // level and ultimate bound; empty when not attempted (a robust model, no R).
  std::optional<DecreaseRecord> decrease;

  // ‖e(t)‖² bound: μ e^(−φt) ‖e0‖² + ε (valid for e0 ∈ Ω_c).
  double Envelope(double t, double e0_squared_norm) const;
  std::string BriefReport() const;
};
std::string CertificateBoundToString(Certificate::Bound bound);
std::string CertificateStatusToString(Certificate::Status status);
// The inverses; false (and *out untouched) for any other text.
bool StringToCertificateBound(const std::string& text, Certificate::Bound* out);
bool StringToCertificateStatus(const std::string& text, Certificate::Status* out);

// The verifier's own δ̄(c) for the stored R and its stored λ_min(R) lower bound (the design
// stage builds it from the spec: verify_design.hpp, IndependentRemainderBound).
using IndependentBoundFactory = std::function<DeltaBoundFunction(const Eigen::MatrixXd& R, double lambda_min_R)>;
// Runs the independent verifier on a certificate as it would be written (the design stage
// builds the document and calls verify::VerifyDesign).
using CertificateProver = std::function<verify::VerificationReport(const Certificate& certificate)>;

struct CertificateOptions {
  double psi = 0.0;              // ψ; 0 means ψ_max/2 (half the admissible range)
  EtaForm eta_form = EtaForm::kNorm;  // models support kNorm only
  bool interval_proof = true;    // try the interval proof of δ̄(c)
  bool estimate = true;          // also compute the optimised estimate (used if the proof fails)
  LyapunovOptions lyapunov;      // for the solve of (15)
  RegionOptions region;          // level scan
  EstimateOptions estimate_options;  // NLopt budget
  // Relative margin by which the stored λ_min(R), φ are lowered and λ_max(R), η, ε raised, and
  // the region inequalities kept strict, so that the verifier proves them on the stored doubles.
  double relative_margin = 1e-9;
  // With both set, the interval proof's δ̄(c) is max(designer's, verifier's) (a claim is as sound
  // as the sounder of two independent enclosures, and the verifier accepts it), and the finished
  // claim is handed to `prove`: when it does not verify, the margins grow a thousandfold and the
  // region is searched again (at most `prove_attempts` times); a claim that never verifies is
  // kNotProvable. `certified` then means: the independent verifier said VERIFIED.
  IndependentBoundFactory independent_bound;
  CertificateProver prove;
  int prove_attempts = 4;
  std::string time_unit = "s";  // the unit of t in `message` (the spec's time_unit); no number changes
  // A robust model whose R (from S) is not proven over the box, or proves no region there, gets a
  // semidefinite search for a common R (common_lyapunov.hpp); S becomes the one that R solves, and
  // ψ, when it was not given (psi = 0), is chosen with the decay the search asks.
  enum class CommonSearch { kOff, kWhenLinearFails, kWhenNotCertified };
  CommonSearch common_lyapunov = CommonSearch::kWhenNotCertified;
  int common_cutting_rounds = 6;  // CommonLyapunovOptions::cutting_rounds of that search (≥ 0)
  RobustLinearOptions robust_linear;  // the branch and bound of φ_P over the box (robust models)

  bool IsValid(std::string* error) const;
};

// μ, φ, λ(R) from a given R (and S), with η = 0 (no disturbance): the "numbers" part shared by all
// certificates. Status kNumericalFailure when R or S is not numerically positive definite.
// @throws InputError for mismatched or non-square sizes.
Certificate ComputeCertificateNumbers(const Eigen::MatrixXd& R, const Eigen::MatrixXd& S, double psi);

// Sets η, ε, ultimate_c from the disturbance bound for the numbers in `certificate`.
void ApplyDisturbanceBound(double delta_bar, Certificate* certificate);  // norm form
void ApplyDisturbanceBound(const Eigen::VectorXd& delta_bound, EtaForm form, Certificate* certificate);

// Solves (15) and certifies the linear loop with a global disturbance bound ‖δ‖ ≤ δ̄ (norm form):
// region_c = +inf, bound kGiven. @throws InputError for bad sizes, negative δ̄ or invalid options.
Certificate ComputeLinearCertificate(const Eigen::MatrixXd& A_C, const Eigen::MatrixXd& S, double psi,
                                     double delta_bar, const LyapunovOptions& options = {});
// Same with componentwise bounds |δ_i| ≤ δ̄_i, η in `form`.
Certificate ComputeLinearCertificate(const Eigen::MatrixXd& A_C, const Eigen::MatrixXd& S, double psi,
                                     const Eigen::VectorXd& delta_bound, EtaForm form,
                                     const LyapunovOptions& options = {});

// Rounds the linear numbers outward so that an independent verifier can prove them
// (DESIGN.md: "the numbers printed are proven bounds"): φ is recomputed for the S′ =
// −(A_CᵀR + RA_C + ψR) that the stored R actually certifies (a floating-point R never solves
// (15) exactly) and the smaller of the two is kept; then λ_min(R) and φ are lowered, λ_max(R)
// raised by `relative_margin`, λ_min(R) and φ further by an absolute slack of 10·n·u times the
// norms the eigensolvers' errors scale with (so that ill-conditioned R, κ(R) ≳ 1e7, does not
// store a λ_min(R) the verifier can refute), and μ recomputed from them and rounded up. For a
// given global δ̄ (ComputeLinearCertificate) η and ε are recomputed and rounded up too; a region
// certificate (CertifyClosedLoop) does this itself before its region search. A λ_min(R) or φ
// that the slack makes non-positive ends as kNumericalFailure.
void RoundOutwardForVerification(const Eigen::MatrixXd& A_C, Certificate* certificate,
                                 double relative_margin = 1e-9);

// The linear numbers of a certificate as the verifier's claim (ψ, R, λ bounds, φ, μ; δ̄ and ε
// when a global δ̄ was given, kGiven).
verify::CertificateClaim LinearClaimOf(const Certificate& certificate);

// RoundOutwardForVerification followed by `prove`; while the verifier does not say VERIFIED, the
// margin grows a thousandfold (1e-9, 1e-6, 1e-3) from the unrounded numbers. Returns the last
// verification; `certificate` holds the numbers it was about (certified = false unless verified).
verify::VerificationReport ProveLinearCertificate(const Eigen::MatrixXd& A_C, Certificate* certificate,
                                                  const CertificateProver& prove);

// Certificate of the nonlinear closed loop with S = I: R from (15), its numbers rounded outward
// (RoundOutwardForVerification), δ̄(c) by interval proof and/or estimate, the largest invariant
// Ω_c found with those rounded numbers and strict margins (so that η(c) < φc holds for the
// doubles written, not only before rounding), the descent to the attracting level and the finite
// time it takes, and the radii. Rests on the proof when it certifies a region; a region found only
// by the estimate is reported as kEstimateOnly (not certified). See CertificateOptions::prove for
// the independent verification. @throws InputError for an invalid model or options.

Certificate CertifyClosedLoop(const ClosedLoopModel& model, const CertificateOptions& options = {});
// Same with a given S ≻ 0 (n×n).
Certificate CertifyClosedLoop(const ClosedLoopModel& model, const Eigen::MatrixXd& S,
                              const CertificateOptions& options = {});

}  // namespace stabilis::certify
