// Certificate of the sampled controller that the runtime runs (issue 22): the plant ẋ = f(x, u)
// in continuous time, the law u = u* − K (x(t_k) − x*) computed at t_k = k Tₛ and held (zero-order
// hold) until t_{k+1}, with the spec's disturbances.
//
// Notation: e = x − x*, v = u − u*, A = ∂f/∂x and B = ∂f/∂u at (x*, u*), Φ = e^(ATₛ) − ΓBK the
// zero-order-hold closed loop (zoh.hpp), R the solution of the shifted Stein equation
// Φᵀ R Φ − e^(−ψTₛ) R = −S (stein.hpp; S = I), ‖e‖_R = √(eᵀRe), Ω_c = {eᵀRe ≤ c}.
//
// One period. With v_k = −K e_k held and d_u, d_x the input and state disturbances,
//   ė = A e + B v_k + ζ(t),   ζ = f(x* + e, u* + v_k + d_u) − A e − B v_k + d_x   (f(x*, u*) included),
// so by variation of constants
//   e_{k+1} = Φ e_k + w_k,   w_k = ∫₀^Tₛ e^(A(Tₛ−s)) ζ(s) ds,   ‖w_k‖₂ ≤ g ζ̄,
//   g = ∫₀^Tₛ e^(νs) ds = (e^(νTₛ) − 1)/ν ≥ ∫₀^Tₛ ‖e^(As)‖₂ ds   for ν ≥ μ₂(A) = λ_max((A + Aᵀ)/2)
// (the logarithmic norm: ‖e^(As)‖₂ ≤ e^(νs)), ζ̄ ≥ sup ‖ζ‖₂ over every state the trajectory visits
// during the hold. Those states are enclosed a priori: if the box E = B_c ⊕ [−r, r] (B_c the
// bounding box of Ω_c) satisfies Tₛ (sup_E |f_k(x* + e, u* + v + d_u)| + d̄_x) ≤ r_k for every k,
// with v over {|v_j| ≤ √(c k_jᵀR⁻¹k_j)}, then e(t) ∈ e_k + [−r, r] ⊂ E for t ∈ [kTₛ, (k+1)Tₛ]
// (a trajectory leaving e_k + [−r, r] first would have moved less than Tₛ·sup|ė| ≤ r). On E × V
// Taylor's theorem with the Lagrange remainder in z = (e, v + d_u) gives
//   ζ̄(c) = ‖f(x*, u*)‖ + ‖B‖_F d̄_u + (Σ_i (½ wᵀ H̄_i w)²)^½ + d̄_x,
// w the half-widths of the box E × (V ⊕ d_u), H̄_i the interval magnitudes of ∂²f_i/∂z_a∂z_b there.
//
// Invariance at the samples. With ρ ≥ ‖Φ‖_R = λ_max(ΦᵀRΦ, R)^½ (ρ² ≤ e^(−ψTₛ) − λ_min(S, R) < 1)
// and β(c) = √λ_max(R) g ζ̄(c), the triangle inequality in the R-norm gives, for e_k ∈ Ω_c,
//   ‖e_{k+1}‖_R ≤ ρ ‖e_k‖_R + β(c),
// so Ω_c is invariant at the sample instants when β(c) < (1 − ρ)√c, and ‖e_k‖_R → at most
// β(c)/(1 − ρ): U(c) = (β(c)/(1 − ρ))² is the level approached. Chain: levels
// c_0 = region_c > c_1 > … > c_N with c_{j+1} > U(c_j); each is invariant (U is increasing, so
// U(c_{j+1}) ≤ U(c_j) < c_{j+1}), and from Ω_{c_j}, s_k = ‖e_k‖_R satisfies
// s_k − √U_j ≤ ρ^k (s_0 − √U_j), so Ω_{c_{j+1}} is reached within
// k_j = ⌈ln((√c_{j+1} − √U_j)/(√c_j − √U_j))/ln ρ⌉ samples. Between samples |e(t) − e_k| ≤ r
// componentwise, so after finite_time = Tₛ Σ k_j every |e_k(t)| stays below final_box_k =
// √(c_N (R⁻¹)_kk) + r_k(c_N), for all t, not only at the samples.
//
// Parameter ranges (issue 23; model.robust()). Φ, R, ρ, ν and g stay those of the nominal A, B;
// the plant f(x, u; p) of every p in the box P departs from them inside ζ:
//   ζ = f(z*; p) + (∂f/∂z(z*; p) − [A B]) w + B d_u + (Lagrange remainder in z) + d_x,
// so ζ̄ takes ‖f(x*, u*; p)‖, the first-order departure Σ_a |∂f_i/∂z_a(z*; P) − [A B]_ia| w_a and
// the Hessians over E × (V ⊕ d_u) × P, and the a-priori enclosure sup |f| over the same box. The
// argument above then holds for each fixed p ∈ P (and for p varying in P in time, since every bound
// holds pointwise). The departure is first order in w: it does not vanish with the level, so ranges
// certify only while √λ_max g·‖ΔJ‖ stays below 1 − ρ.
//
// The largest certified Tₛ is found by bisection on the certifying function above (ψ = ψ_max/2 at
// every Tₛ); it is the largest period this method certifies, not a property of the plant.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "stabilis/certify/region.hpp"
#include "stabilis/certify/verify_certificate.hpp"
#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify {

struct SampledCertificate {
  enum class Status {
    kCertified,         // a region was found and (with a prover) the verifier proved the claim
    kNoRegion,          // R and ρ < 1 valid, but β(c) ≥ (1 − ρ)√c on every scanned level
    kNotProvable,       // a region was found but the verifier did not prove it
    kNoSolution,        // ρ(Φ) ≥ e^(−ψTₛ/2): no R ≻ 0 (the sampled loop is not stable enough)
    kNumericalFailure,  // the Stein solve failed or R is not numerically positive definite
  };

  double sample_period = 0.0;  // Tₛ, s
  Eigen::MatrixXd Phi;         // the zero-order-hold closed loop (designer's, not a claim)
  Eigen::MatrixXd R;           // Stein solution with S = I
  double psi = 0.0, psi_max = 0.0;  // the shift and its bound −2 ln ρ(Φ)/Tₛ
  double spectral_radius = 0.0;     // ρ(Φ)
  double lambda_min_R = 0.0, lambda_max_R = 0.0, mu = 0.0;
  double contraction = 0.0;    // ρ ≥ ‖Φ‖_R, < 1
  double log_norm = 0.0;       // ν ≥ μ₂(A)
  double hold_gain = 0.0;      // g ≥ ∫₀^Tₛ e^(νs) ds
  double region_c = 0.0;       // Ω_c invariant at the samples
  double radius = 0.0;         // √(c/λ_max(R)): the ball inside Ω_c
  double zeta_bar = 0.0;       // ζ̄(region_c)
  Eigen::VectorXd excursion;   // r(region_c): |e(t) − e_k| ≤ r during a hold from Ω_c
  std::vector<double> chain;   // region_c, …, attracting_c
  std::vector<Eigen::VectorXd> chain_excursion;  // r at each level of the chain (the first is `excursion`)
  double attracting_c = 0.0;   // c_N
  double ultimate_c = 0.0;     // U(c_N): limsup of e_kᵀ R e_k
  double finite_time = 0.0;    // s: inside Ω_attracting_c (at the samples) after it
  Eigen::VectorXd final_box;   // |e_k(t)| below it for all t after finite_time
  double largest_sample_period = 0.0;  // the bisection's largest certified Tₛ (0: not run)
  Status status = Status::kNumericalFailure;
  bool certified = false;
  std::string message;         // one line for people
  std::string verification;    // the verifier's verdict on the stored claim (with a prover)
};
std::string SampledStatusToString(SampledCertificate::Status status);
bool StringToSampledStatus(const std::string& text, SampledCertificate::Status* out);  // the inverse

// The verifier's own ζ̄ over a hold from Ω_c with excursion r, and whether r encloses the hold by
// its enclosure of f (+inf / false when not bounded): the designer claims the larger ζ̄ and an r
// both accept, as the continuous certificate does with δ̄ (certificate.hpp).
using HoldBoundFunction = std::function<std::pair<double, bool>(double c, const std::vector<double>& excursion)>;
using IndependentHoldBoundFactory = std::function<HoldBoundFunction(const Eigen::MatrixXd& R, double lambda_min_R)>;

// Runs the independent verifier on a sampled certificate as it would be written.
using SampledCertificateProver = std::function<verify::VerificationReport(const SampledCertificate&)>;

struct SampledCertificateOptions {
  double psi = 0.0;               // ψ ≥ 0 of the Stein equation; 0 means ψ_max/2
  RegionOptions region;           // scan range and bisection steps (level_cap, radius_min/max)
  double relative_margin = 1e-9;  // stored ρ, ν, g, ζ̄ raised and λ_min(R) lowered by it
  int chain_steps = 80;           // at most this many links
  double chain_stop = 1e-3;       // below half the region level, a link shorter than this fraction ends the chain
  bool largest_period = true;     // bisect for the largest certified Tₛ
  int period_bisection_steps = 30;
  IndependentHoldBoundFactory independent_hold;  // the verifier's ζ̄ (see HoldBoundFunction)
  SampledCertificateProver prove;  // when set: certified only if it says VERIFIED
  int prove_attempts = 3;          // margins ×1000 per failed attempt
  std::string time_unit = "s";     // the unit of t and Tₛ in `message` (the spec's time_unit)
};

// The certificate of the sampled loop at Tₛ. `A`, `B` are the exact linearisation at (x*, u*).
// @throws PreconditionError for bad sizes or Tₛ ≤ 0.
SampledCertificate CertifySampledLoop(const ClosedLoopModel& model, const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                      double sample_period, const SampledCertificateOptions& options = {});

}  // namespace stabilis::certify
