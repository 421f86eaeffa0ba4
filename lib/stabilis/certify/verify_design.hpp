// The independent verifier of a whole design (`stabilis verify DESIGN.json --spec SPEC`):
// everything a certificate asserts about the nonlinear plant, recomputed from the spec and the
// stored gains K alone (DESIGN.md, "The verifier trusts nothing but the spec and K").
//
// What it takes from the design document: the claim — the numbers to prove (ψ, R, λ bounds, φ,
// μ, δ̄, η, ε, the level c and the chain of levels below it, the finite time, the radii) — and
// the controller it is about: K, x*, u* and the limits the embedded controller enforces.
// Everything else is recomputed or compared against the spec:
//
//  consistency   the spec's hash; x* and u* are the spec's operating point (explicit points to the
//                nearest double, trim points in their fixed components); the stored residual,
//                A, B and A_C agree with the verifier's own; K obeys the spec's gains and mask;
//                the limits and the uncertainty are the spec's.
//  linear        A_C = A − BK with A, B differentiated by the verifier (forward mode over exact
//                rationals on the spec's expression tree, verify_internal/jets.hpp; never GiNaC's
//                diff or the design path's tape); R ≻ 0, S′ = −(A_CᵀR + RA_C + ψR) ≻ 0, φ and
//                μ by exact LDLᵀ or Rump's criterion (verify_certificate.hpp). When A, B are not
//                rational (sin x* with x* ≠ 0), A_C is the stored matrix and the difference to the
//                true linearisation is carried into δ̄.
//  robust        when the spec's parameters carry ranges (model/spec.hpp), the box P of all ranges
//                is the spec's (never the document's), and the stored claim must hold for every
//                p ∈ P with the same fields: (L) N(p) = −(A_C(p)ᵀR + RA_C(p) + ψR) − φR ≻ 0 with
//                A_C(p) = A(p) − B(p)K at the stored z* (the nominal linear checks above stay at
//                the nominal p), proven by subdividing P — a ball enclosure of [A B] over each
//                sub-box and Rump's criterion, bisection along the relatively widest parameter,
//                worst first, up to VerifyOptions::robust_max_boxes sub-boxes — and refuted by an
//                exact test at a sub-box's vertex (verify_internal/robust_checks.cpp); (N) δ̄(c) ≥
//                sup ‖δ(e, d; p)‖ over Ω_c, the disturbances and p ∈ P, where
//                δ(e, d; p) = f(z* + Me + (0, d_u); p) + d_x − A_C(p)e has no linear mismatch by
//                construction but carries the offset f(z*; p) (z* is an equilibrium at the
//                nominal p only). The region and the chain use that δ̄(c) as below. The sampled
//                certificate keeps the nominal Φ; with ranges its hold's enclosure and ζ̄ are
//                taken over the spec's box, ζ̄ with the departure |∂f/∂z(z*; P) − [A B]| w.
//                The moving form (certificate.robust.equilibrium, certify/moving_equilibrium.hpp)
//                is about e = x − x_e(p) instead: Krawczyk's test in ball arithmetic first proves
//                that for every p ∈ P the loop has one equilibrium x_e(p) in x* + the stored box,
//                and that the stored displacement bounds ‖x_e − x*‖; (L) is then proven with
//                [A B] over the box of z_e(p) (no centred form and no vertex disproof: z_e(p) is
//                known only as a box), and (N) about z_e(p), over that box, without the offset.
//  nonlinear     δ̄ ≥ sup ‖δ‖ over Ω_c = {eᵀRe ≤ c} with the spec's disturbances, by the
//                verifier's own enclosure (verify_internal/remainder_prover.hpp, Arb balls);
//                ‖f(x*, u*)‖ ≤ δ̄ (a non-equilibrium must be covered); u* − Ke within the
//                input bounds on Ω_c (so the embedded controller never clips there).
//  region        on the stored numbers, in exact rational arithmetic: η ≥ λ_max δ̄²/ψ,
//                η < φ c (Ω_c invariant), ε ≥ η/(λ_min φ), radius² λ_max ≤ c, η/φ ≤ ultimate_c,
//                stay_radius² λ_min ≥ c.
//  chain         every link c_j → c_{j+1} of the stored descent has η(c_j) < φ c_{j+1} with the
//                verifier's δ̄(c_j), so Ω_{attracting_c} is reached within
//                T = Σ ln((c_j − η_j/φ)/(c_{j+1} − η_j/φ))/φ ≤ finite_time (ball arithmetic);
//                the final radius, box and ε there.
//  decrease      (certificate.decrease, certify/decrease_region.hpp) the stored numbers exactly,
//                w̄ by the prover, and −(J(e)ᵀR + RJ(e) + (θ + φ′)R) ≻ 0 on Ω_c by the verifier's
//                own subdivision (verify_internal/decrease_checks.cpp); with ranges for every
//                p ∈ P as well (the parameters subdivided with the states, f over (x, u, p)), and
//                in the moving form about the proven box of z_e(p).
//
// Verdict (VerificationReport): VERIFIED only when every check is proven; REFUTED when one is
// false (an exact comparison, an exact definiteness test, or a point of Ω_c where ‖δ‖ exceeds
// δ̄); NOT PROVEN when nothing is false but something could not be proven — including a claim
// whose δ̄ is an optimised `estimate`; NOT CERTIFIED when the document claims no region.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "stabilis/certify/certificate.hpp"
#include "stabilis/certify/sampled_certificate.hpp"
#include "stabilis/certify/verify_certificate.hpp"
#include "stabilis/linalg/dense.hpp"
#include "stabilis/model/spec.hpp"

namespace stabilis::certify::verify {

// The certificate section of a claim (design.json `certificate`; lib/stabilis/report/
// design_json.md says what each field means).
struct ClaimedCertificate {
  std::string status;  // "certified", "no_region", ...
  bool certified = false;
  double psi = 0;
  Eigen::MatrixXd R;
  double lambda_min_R = 0, lambda_max_R = 0, mu = 0, phi = 0;
  double eta = 0, eps = 0, delta_bar = 0;
  std::string eta_form = "norm";
  std::string bound;  // "interval_proof", "estimate", "given"
  // region
  double c = 0, radius = 0, ultimate_c = 0, attracting_c = 0, c_proof = 0;
  std::vector<double> chain;  // descending levels from c to attracting_c (empty: no chain)
  std::optional<double> finite_time;          // T to reach Ω_attracting_c from Ω_c
  std::optional<double> stay_radius;          // ‖e(t)‖ ≤ stay_radius for e(0) ∈ Ω_c
  std::optional<double> final_radius;         // ‖e‖ ≤ final_radius on Ω_attracting_c
  std::optional<double> attracting_delta_bar;  // δ̄ on Ω_attracting_c
  std::optional<double> eps_attracting;       // the ultimate bound on ‖e‖² once there
  std::vector<double> final_box;              // |e_k| ≤ final_box[k] on Ω_attracting_c
  // The direct decrease proof (certificate.decrease; certify/decrease_region.hpp), with the R,
  // λ bounds and μ above: for every e in Ω_c, −(J(e)ᵀR + RJ(e) + (θ + φ′)R) ⪰ 0, with
  // η ≥ λ_max(R) w̄²/θ, w̄ ≥ the residual and disturbance terms over Ω_c, η < φ′c, ultimate_c ≥ η/φ′,
  // eps ≥ η/(λ_min(R) φ′), radius ≤ √(c/λ_max(R)).
  struct Decrease {
    double phi = 0, theta = 0, c = 0, radius = 0, w_bar = 0, eta = 0, ultimate_c = 0, eps = 0;
    // > 0: the Jacobian condition on Ω_inner_c and the shell inner_c ≤ eᵀRe ≤ c by V̇ itself
    // (certify/decrease_shell.hpp); 0: the Jacobian condition on the whole Ω_c.
    double inner_c = 0;
  };
  std::optional<Decrease> decrease;
  // The moving form of a robust claim (certificate.robust.equilibrium; certify/moving_equilibrium.hpp):
  // for every p in the box the closed loop has one equilibrium x_e(p) with x_e(p) − x* in
  // [lower, upper] and ‖x_e(p) − x*‖₂ ≤ displacement, and the certificate (Ω_c, δ̄, ε) is about
  // e = x − x_e(p).
  struct Equilibrium {
    std::vector<double> lower, upper;
    double displacement = 0;
  };
  std::optional<Equilibrium> equilibrium;
};

// The sampled certificate of a claim (design.json `sampled_certificate`, issue 22; the
// mathematics is in certify/sampled_certificate.hpp): the zero-order-hold loop at Tₛ.
struct ClaimedSampledCertificate {
  std::string status;
  bool certified = false;
  double sample_period = 0, psi = 0;
  Eigen::MatrixXd R;
  double lambda_min_R = 0, lambda_max_R = 0, mu = 0;
  double contraction = 0;  // ρ ≥ ‖Φ‖_R
  double log_norm = 0;     // ν ≥ μ₂(A)
  double hold_gain = 0;    // g ≥ ∫₀^Tₛ e^(νs) ds
  double zeta_bar = 0;     // ζ̄ over the hold from Ω_c
  std::vector<double> excursion;  // r: |e(t) − e_k| ≤ r during a hold from Ω_c
  double c = 0, radius = 0, attracting_c = 0, ultimate_c = 0, finite_time = 0;
  std::vector<double> chain;      // c, …, attracting_c
  std::vector<std::vector<double>> chain_excursion;  // r at each level of the chain
  std::vector<double> final_box;  // |e_k(t)| after finite_time, for all t
};

// What a design document claims (design.json; names as there).
struct DesignClaim {
  std::string source;  // the document's path, for messages
  std::string spec_sha256;         // spec.sha256: the file's hash
  std::string spec_design_sha256;  // spec.design_sha256; empty in older documents (then spec_sha256 is compared)
  std::vector<std::string> states, inputs;
  Eigen::VectorXd x_star, u_star;
  std::optional<Eigen::VectorXd> residual;  // operating_point.residual
  Eigen::MatrixXd A, B, K, A_C;
  std::string structure, mode;               // controller.structure, .mode
  std::vector<std::vector<bool>> mask;       // m rows of n
  bool has_limits = false;
  Eigen::VectorXd u_min, u_max, rate_limit;  // m each
  double sample_period = 0;
  bool has_uncertainty = false;
  double input_norm = 0, state_norm = 0;
  std::vector<double> input, state;  // per-channel bounds, or empty
  std::optional<ClaimedCertificate> certificate;
  std::optional<ClaimedSampledCertificate> sampled;
};

struct DesignVerification {
  VerificationReport report;
  bool exact_data = false;        // A and B at (x*, u*) are exact rationals
  double residual_norm = 0;       // ‖f(x*, u*)‖ (with ranges: its sup over P), proven upper bound
  std::optional<double> delta_bar_proven;  // the verifier's δ̄(c), when a region was checked
  std::optional<double> finite_time_proven;
  // Robust claims only (the spec has parameter ranges): the parameter sub-boxes the linear part
  // over P was proven on (the leaves of the subdivision), or, when it was not proven, how many
  // sub-boxes were examined.
  std::optional<int> robust_boxes;
  // A decrease claim with a shell (certificate.decrease.inner_c > 0): the sub-boxes the verifier's
  // shell proof examined, proven or not (bench_decrease sets them beside the designer's).
  std::optional<int> decrease_shell_boxes;
};

// Verifies `claim` against `spec`. @throws InputError when the claim's sizes do not fit the
// spec (nothing to compare) or an option is invalid; every other problem is a check.
DesignVerification VerifyDesign(const model::PlantSpec& spec, const DesignClaim& claim,
                                const VerifyOptions& options = {});

// The verifier's own δ̄(c) for a design in progress (CertificateOptions::independent_bound): the
// enclosure VerifyDesign will check the stored δ̄ against, for the spec, x*, u*, K and the
// designer's A_C (used only where A, B are not rational) — over the box of the spec's parameter
// ranges when it has any, as VerifyDesign. A moving form's claim passes the designer's box of
// x_e(p) − x* (`shift_lower`, `shift_upper`, n each), which VerifyDesign proves before it bounds
// δ about x_e(p) over it. @throws InputError as VerifyDesign.
IndependentBoundFactory IndependentRemainderBound(const model::PlantSpec& spec, const Eigen::VectorXd& x_star,
                                                  const Eigen::VectorXd& u_star, const Eigen::MatrixXd& K,
                                                  const Eigen::MatrixXd& A_C, const Eigen::VectorXd& shift_lower = {},
                                                  const Eigen::VectorXd& shift_upper = {});

// The verifier's own ζ̄ over a hold of `sample_period` s for a sampled design in progress
// (SampledCertificateOptions::independent_hold). @throws InputError as VerifyDesign.
IndependentHoldBoundFactory IndependentHoldBound(const model::PlantSpec& spec, const Eigen::VectorXd& x_star,
                                                 const Eigen::VectorXd& u_star, const Eigen::MatrixXd& K,
                                                 const Eigen::MatrixXd& A_C, double sample_period);

}  // namespace stabilis::certify::verify
