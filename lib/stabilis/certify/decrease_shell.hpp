// The shell extension of the direct decrease proof (issue 21): V̇ itself bounded on the band
// between the level where the Jacobian condition holds and a larger one.
//
// Notation as decrease_region.hpp: z* = (x*, u*), M = [I; −K], e = x − x*, R ≻ 0, V = eᵀRe,
// g(e) = f(z* + Me) − f(z*), κ = θ + φ′ (φ′ the decrease rate, θ the weight of Young's inequality on
// the residual and disturbance term w).
// Claim (S): for every e of the shell c₀ ≤ eᵀRe ≤ c,
//   h(e) = 2eᵀR g(e) + κ eᵀRe ≤ 0.
// There V̇ = 2eᵀR g(e) + 2eᵀRw ≤ −κV + θV + λ_max(R) w̄²/θ = −φ′V + η, the inequality claim (D)
// gives on Ω_{c₀} (decrease_region.hpp). So (D) on Ω_{c₀} and (S) give V̇ ≤ −φ′V + η on all of Ω_c,
// the certificate's claim shape unchanged, with the cross term 2eᵀR g(e) kept whole instead of
// bounded through the Jacobian along every ray: (D) asks that the Lyapunov inequality hold for
// J(e) at every point, (S) only that V decrease there. (S) cannot be proven near e = 0 (h and its
// enclosure's width both vanish there, at the orders 2 and 1), which is why the inner level c₀
// comes from (D).
//
// Proof (the designer's; the verifier re-proves (S) with its own enclosures,
// verify_internal/decrease_shell_checks.cpp): branch and bound in coordinates w with e = Tw,
// T = L⁻ᵀV (R = LLᵀ; V the eigenvectors of h's quadratic part L⁻¹(RJ₀ + J₀ᵀR)L⁻ᵀ in y = Lᵀe, J₀ the
// model's A_C, the closed-loop Jacobian at z* in floating point — any T is sound, this one makes that part diagonal,
// Σ λ′_k w_k² with λ′ = λ + κ). The shell in w is c₀ ≤ wᵀGw ≤ c, G = TᵀRT = I + Δ enclosed, so
// (1 − ‖Δ‖_F)|w|² ≤ wᵀGw ≤ (1 + ‖Δ‖_F)|w|². f along z = z* + MTw is differentiated in w exactly
// (GiNaC) and its first and second derivatives are enclosed over each sub-box in interval
// arithmetic (interval_eval.hpp): derivatives taken in w itself, not ∂f/∂z over the box of z
// multiplied by MT afterwards, which on the cart-pole took 18x the sub-boxes (85,000 against 4,747 for
// the shell 3.55 ≤ eᵀRe ≤ 14.1). With
// h = q + p, q(w) = Σ λ′_k w_k², p(w) = wᵀDw + 2wᵀP r(w), P = TᵀR, r = g − J₀Tw,
// D = Tᵀ(RJ₀ + J₀ᵀR + κR)T − diag(λ′) (rounding only), Taylor's theorem for p about the sub-box's
// centre m with the Hessian over the box,
//   ∇p(m) = 2Dm + 2P r(m) + 2ΔJ(m)ᵀPᵀm,   ∇²p(W) ⊆ 2D + 2(PΔJ(W) + ΔJ(W)ᵀPᵀ) + 2Σ_i (PᵀW)_i ∇²g_i(W),
// (ΔJ = ∂g/∂w − J₀T) gives
//   sup_W h ≤ p(m) + ½ Σ_{k≠l} |∇²p_kl| r_k r_l + Σ_k sup_{|t| ≤ r_k} [λ′_k(m_k + t)² + (∇p(m))_k t + ½ sup ∇²p_kk t²]:
// the first-order terms of q and p, which cancel along q's weak directions, meet per coordinate
// before any absolute value is taken. A sub-box is discarded when it misses the shell, proven
// when that bound is ≤ 0, and otherwise halved along the coordinate that carries the largest part
// of it, depth first. A level is refuted at once when h > 0 at a sampled point of the shell's
// outer boundary or at a sub-box's centre inside the shell (floating point: a refutation, not a
// proof).
// Cost per sub-box: one interval evaluation of f and ∂f/∂w at the centre and one of ∂f/∂w and
// ∂²f/∂w² over the box, O(n³) interval operations; the count grows steeply with n, hence a budget
// per level that doubles per state beyond four (DecreaseRegionOptions::ShellBoxesFor). The
// six-state manipulator: 7.2e-4 ≤ eᵀRe ≤ 0.0202 within 4,000 sub-boxes, ≤ 0.2095 within 16,000
// (the verifier's own jets take 1.0–1.15x as many). A spring chain of six states does not prove
// even 1.81 ≤ eᵀRe ≤ 1.2 · 1.81 within 64,000: the sub-boxes cover the whole sphere, whatever
// the shell's thickness.
// A robust model (parameter ranges, a fixed operating point) claims (S) for every p of the box,
// with g(e; p) = f(z* + Me; p) − f(z*; p) (the constant f(z*; p) stays in w, as in (D)): the
// parameters are subdivided with w, every enclosure above is taken over the parameter sub-box P,
// and the centre's value by the mean-value form in p about P's centre p_m,
//   g(w_m; p) ∈ g(w_m; p_m) + [∂f/∂p(z* + MTw_m; P) − ∂f/∂p(z*; P)](P − p_m),
// whose loss is of second order in P's width; a parameter's share of the bound, for the split, is
// |2(Re_m)ᵀ ∂g/∂p_j| r_j. The sampled refutation takes every other point at a vertex of the box.
// On fuel_cell_robust (three parameters at ±10 %) the shell takes the level from 0.035 to 0.53 of
// the falsification level. The moving form (e about x_e(p)) is the caller's: a robust model about z*
// whose parameters end with the shift ξ over Krawczyk's box, f(z* + Mξ + ·; p), so that
// g = f(z_e + Me; p) − f(z_e; p) for every z_e = z* + Mξ of the box, x_e(p) among them
// (WithTheShiftAsParameters, decrease_region.hpp). On manipulator_robust (six masses and inertias
// at ±20 %) it proves no shell within 64,000 sub-boxes per level, while with the shift alone (the
// ranges held at nominal) it proves as the nominal loop does: the ranges' width enters the
// enclosures of ∂g/∂w and of the Hessian over the parameter sub-box, far beyond the decrease margin
// near the inner level, so the sub-boxes must shrink relative to |w| itself. At ±5 % it takes the
// level from 5.4e-4 to 0.0127 within 16,000 (tools/bench/moving_shell.sh).
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "stabilis/certify/interval_eval.hpp"
#include "stabilis/certify/region.hpp"
#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify {

struct ShellDecision {
  bool proven = false;   // every sub-box meeting the shell has h ≤ 0
  bool refuted = false;  // h > 0 at a point of the shell (floating point)
  double worst_value = 0.0;  // the largest h(e)/eᵀRe seen at points of the shell (≤ 0 when proven)
  int boxes = 0;         // sub-boxes examined
  int discarded = 0;     // of them, missing the shell
};

class ShellDecreaseProver {
 public:
  // @pre the model has a fixed operating point (!moving_equilibrium; nominal or robust) and
  // validates; R n×n symmetric positive definite. @throws PreconditionError otherwise, InputError
  // from compiling unsupported expressions.
  ShellDecreaseProver(const ClosedLoopModel& model, const Eigen::MatrixXd& R);

  // Claim (S) on c₀ ≤ eᵀRe ≤ c with κ = θ + φ′ (for every p of the box), within max_boxes sub-boxes.
  // @pre 0 < c₀ < c, κ > 0, max_boxes ≥ 1.
  ShellDecision Decide(double inner_c, double c, double kappa, int max_boxes) const;

 private:
  struct BoxOutcome {
    bool refuted = false;
    double worst = -std::numeric_limits<double>::infinity();  // the largest h/|w|² at centres in the shell
  };
  // h at w for the parameters p (floating point).
  double ValueAt(const Eigen::VectorXd& w, const std::vector<double>& p, double kappa) const;
  // f(z*; p) then ∂f/∂p(z*; p) (n·n_p, row-major) enclosed over p.
  std::vector<Interval> StarAt(const std::vector<Interval>& p) const;
  // The bound of the file comment on one sub-box [lo, hi] of (w, p): true when h ≤ 0 is proven there.
  // `share` gets each coordinate's part of the bound above h(w_m), for the choice of the split.
  bool ProvenOn(const std::vector<double>& lo, const std::vector<double>& hi, double inner_c, double c, double kappa,
                BoxOutcome* outcome, std::vector<double>* share) const;

  int n_ = 0, m_ = 0, np_ = 0;      // np_: the uncertain parameters (0: the nominal model)
  Eigen::MatrixXd R_, T_;           // T = L⁻ᵀV: e = Tw
  Eigen::VectorXd lambda_;          // the eigenvalues of h's quadratic part in y = Lᵀe, without κ
  std::vector<GiNaC::symbol> w_;
  ExpressionProgram point_program_;  // (w, p) ↦ (f (n), ∂f/∂w (n·n), ∂f/∂p (n·n_p)) along z = z* + MTw
  ExpressionProgram box_program_;    // (w, p) ↦ (∂f/∂w (n·n), ∂²f/∂w² (n·n(n+1)/2, packed per i))
  ExpressionProgram star_program_;   // p ↦ (f(z*; p), ∂f/∂p(z*; p))
  std::vector<double> p_lower_, p_upper_, p_nominal_;  // the parameter box
  std::vector<Interval> P_, J0T_, G_, D0_;  // TᵀR, J₀T, TᵀRT, Tᵀ(RJ₀ + J₀ᵀR)T − diag(λ); n×n row-major
  double g_spread_ = 0.0;            // ‖TᵀRT − I‖_F, rounded up
};

}  // namespace stabilis::certify
