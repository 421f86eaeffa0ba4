// The certificate of the homotopy controller's outer linear loop (Borisevich & Schullerus,
// Theorem 1 claim 1, with the shifted-Lyapunov machinery of lib/certify).
//
// Along the homotopy law (13) the blended output H = (1 − λ)η + λy obeys H_j^(r_j) = v_j exactly
// (Theorem 1, claim 1; the continuous simulator reports the residual of that identity), and the
// outer loop is v_j = −Σ_{k<r_j} c_k H_j^(k). So ζ = (H_1, …, H_1^(r_1−1), H_2, …) evolves as
//
//   ζ̇ = A_C ζ,   A_C = blockdiag(C(r_1), …, C(r_m)),   C(r) = companion of s^r + c_{r−1}s^{r−1} + … + c_0,
//
// the same closed loop in every mode (homotopy, landing, plain FL, where H = y − y_ref). With a
// PI outer loop (outer_integral_gain k_I > 0, v_j −= k_I ξ_j, ξ̇_j = H_j) each block also holds
// ξ_j, first: ζ_j = (ξ_j, H_j, …, H_j^(r_j−1)), companion of s^(r+1) + c_{r−1}s^r + … + c_0 s + k_I. Its
// certificate is the linear one of the certificate issue: R from A_CᵀR + RA_C + ψR = −S with
// S = I and ψ = ψ_max/2 unless given, μ = λ_max(R)/λ_min(R), φ = λ_min(S, R), no disturbance
// (δ̄ = 0, so ε = 0 and the region is all of ℝ^Σr): ‖ζ(t)‖² ≤ μ e^{−φt} ‖ζ(0)‖². The numbers are
// rounded outward (certify::RoundOutwardForVerification) and re-proven by the independent
// verifier in exact rational arithmetic on the doubles c_k the controller uses, for the A_C it
// rebuilds from the spec's gains (VerifyOuterLoop, also what `stabilis verify` runs on a homotopy
// design.json).
//
// What it does not say: anything about x (the zero dynamics and the path of λ are not part of
// this loop), or about the sampled controller, whose hold breaks H^(r) = v by O(Ts). A run can
// diverge while this certificate holds (the ball and beam: H^(r) = v holds along the law while
// x leaves), so every verdict of it is printed with OuterLoopCertificateScope() in the same line.
#pragma once

#include <string>
#include <vector>

#include "stabilis/certify/certificate.hpp"
#include "stabilis/certify/verify_certificate.hpp"
#include "stabilis/homotopy/homotopy_problem.hpp"
#include "stabilis/linalg/dense.hpp"

namespace stabilis::homotopy {

struct OuterLoopCertificate {
  Eigen::MatrixXd A_C;                              // Σr × Σr
  certify::Certificate certificate;                 // rounded outward
  certify::verify::VerificationReport verification;  // of the rounded numbers
  bool certified() const { return certificate.certified && verification.verified(); }
  // One line: the verdict, with OuterLoopCertificateScope() in it.
  std::string BriefReport() const;
};

// What the outer loop's certificate covers, as one clause to print beside its verdict: the ζ
// (output-error chain) dynamics only, not the state x nor the zero dynamics, so that VERIFIED is
// never read as "the runs are fine".
const char* OuterLoopCertificateScope();

// A_C of the outer loop: one companion block per output, coefficients c_0 … c_{r_j−1} (with
// k_I > 0: (k_I, c_0, …, c_{r_j−1}), one more state per output).
Eigen::MatrixXd OuterLoopMatrix(const std::vector<int>& relative_degrees, const std::vector<double>& outer_gain,
                                double integral_gain = 0);

// What a homotopy design.json states about its outer loop (section `certificate`, and the
// controller's gains and relative degrees it is about).
struct OuterLoopClaim {
  std::string source;                  // the document's path, for messages
  std::string spec_sha256;             // spec.sha256: the file's hash
  std::string spec_design_sha256;      // spec.design_sha256; empty in older documents (then spec_sha256 is compared)
  std::vector<int> relative_degrees;   // controller.relative_degrees
  std::vector<double> outer_gain;      // controller.outer_gain
  double outer_integral_gain = 0;      // controller.outer_integral_gain
  double alpha = 0;                    // controller.alpha_spec (α does not enter A_C)
  bool has_certificate = false;
  bool certified = false;
  std::string status;
  certify::verify::CertificateClaim numbers;  // ψ, R, λ bounds, φ, μ
};

// The independent check of `claim` against the spec alone: the hash, the controller's gains,
// integral gain and α against the spec's `homotopy` section, the relative degrees against the
// spec's plant (homotopy::LoadHomotopyProblem, the same derivation the law is built on), and the
// numbers proven for A_C rebuilt from the spec's gains (OuterLoopMatrix) — never the designer's
// matrix. NOT CERTIFIED when the document claims no certificate. @throws InputError when the
// spec has no homotopy section.
certify::verify::VerificationReport VerifyOuterLoop(const model::PlantSpec& spec, const OuterLoopClaim& claim);
// The same against a problem as loaded (or altered) in process: its settings stand in for the
// spec's `homotopy` section. `stabilis verify` uses the spec version.
certify::verify::VerificationReport VerifyOuterLoop(const HomotopyProblem& problem, const OuterLoopClaim& claim);

// The claim CertifyOuterLoop's result makes (for the document and for VerifyOuterLoop).
OuterLoopClaim ClaimOf(const HomotopyProblem& problem, const OuterLoopCertificate& certificate);

// psi ≤ 0: ψ_max/2. The numbers are rounded outward until VerifyOuterLoop proves the claim
// (certify::ProveLinearCertificate). @throws InputError (from certify) on bad sizes.
OuterLoopCertificate CertifyOuterLoop(const HomotopyProblem& problem, double psi = 0);

}  // namespace stabilis::homotopy
