// The direct decrease proof of a region (issue 21): V̇ ≤ −φ′V + η on Ω_c from the Jacobian of the
// closed loop over Ω_c, without squaring the remainder.
//
// Notation as region.hpp: z* = (x*, u*), M = [I; −K], e = x − x*, R ≻ 0 and ψ of the certificate,
// L = V = eᵀRe, f_cl(e, d) = f(z* + Me + (0, d_u)) + d_x, and J(e) = ∂f/∂z(z* + Me)·M the Jacobian of
// the closed loop at e. Split
//   f_cl(e, d) = [f(z* + Me) − f(z*)] + w(e, d),   w = f(z*) + [f(z* + Me + (0, d_u)) − f(z* + Me)] + d_x.
// Ω_c is convex and contains 0, so f(z* + Me) − f(z*) = J̄(e) e with J̄(e) = ∫₀¹ J(te) dt, an average
// of Jacobians at points of Ω_c.
// Claim (D): for every e ∈ Ω_c,  N(e) = −(J(e)ᵀR + RJ(e) + (θ + φ′)R) ⪰ 0,  θ > 0.
// Then N is ⪰ 0 for J̄(e) too (the condition is linear in J and the cone is convex), so on Ω_c
//   V̇ = 2eᵀR J̄(e) e + 2eᵀRw ≤ −(θ + φ′)V + 2eᵀRw ≤ −φ′V + λ_max(R) w̄²/θ = −φ′V + η
// (Young with the weight θ: 2eᵀRw ≤ θV + wᵀRw/θ), with w̄ ≥ ‖w‖ over Ω_c and admissible d
// (RemainderBounder::DisturbanceBound). With η < φ′c, Ω_c is invariant and
// L(t) ≤ e^(−φ′t) L(0) + η/φ′: the claim shape of the certificate (μ, φ′, ultimate level η/φ′,
// ε′ = η/(λ_min(R) φ′), region c), with the remainder inside the Jacobian instead of in η.
// Compared with the Rubio route (certificate.hpp), nothing of the nonlinearity is squared: at
// e = 0, N(0) = S′ − φ′R with S′ = −(A_CᵀR + RA_C + ψR), positive semidefinite for every φ′ ≤ φ, and
// the region ends where the Jacobian stops satisfying the Lyapunov inequality with this R. The
// weight θ trades the two: θ = φ′ asks least of the Jacobian (the plant without disturbances,
// where w is the residual's rounding), θ = ψ (the certificate's own choice) least of η.
//
// Proof (the designer's): DecideRobustLinear (robust_certificate.hpp) over the box around Ω_c,
// with the state error e in the role of the uncertain parameters — the model f(x + e, u − Ke) over
// (x, u, e), whose Jacobian in z at z* is J(e) — sub-boxes that miss Ω_c discarded (a lower bound
// of eᵀRe over a box [m − h, m + h]: mᵀRm − 2|Rm|ᵀh, as tᵀRt ≥ 0), the interval, centred and
// entry-vertex forms on the others. When ∂f/∂z depends on only k < n components of z (the symbols
// that occur in it), the box is of those components v = Pe instead (P the rows of M = [I; −K] for
// them), over the image of Ω_c, {v : vᵀ(PR⁻¹Pᵀ)⁻¹v ≤ c}: the cart-pole's Jacobian depends on θ,
// θ' and F only, a spring chain's on the positions. The level is searched by doubling and
// bisection in log c.
// The claim is re-proven by the independent verifier with its own enclosures (verify_design.hpp).
//
// Beyond the level where (D) stops, a model about a fixed z* (nominal, or over its parameter box)
// is taken further by the shell proof (decrease_shell.hpp): V̇ itself bounded on
// inner_c ≤ eᵀRe ≤ c, the same inequality V̇ ≤ −φ′V + η with the cross term kept whole. On the
// cart-pole (D) stops at c = 3.59, 0.156 of the falsification level 23.0; the shell reaches 12.6,
// 0.55 of it (17.6 with twice the sub-boxes per level).

#pragma once

#include <optional>
#include <string>

#include "stabilis/certify/certificate.hpp"
#include "stabilis/certify/decrease_record.hpp"
#include "stabilis/certify/region.hpp"

namespace stabilis::certify {

struct DecreaseRegionOptions {
  double rate_fraction = 0.1;   // φ′ = rate_fraction · φ, in (0, 1)
  int max_boxes = 1500;         // sub-boxes per level at most
  int growth_steps = 30;        // doubling (or halving) steps of the level at most
  int bisection_steps = 6;      // on log c between the last level that holds and the first that fails
  double level_cap = std::numeric_limits<double>::infinity();  // no level above it is tried
  double relative_margin = 1e-9;  // η and the levels rounded by it, as the certificate's
  // The shell extension (decrease_shell.hpp) beyond the Jacobian condition's level (in the moving
  // form about z_e(p), the shift over Krawczyk's box as more parameters): sub-boxes per level at
  // most in up to four states (0: no shell), doubled for each state beyond four up to shell_max_boxes_ceiling (ShellBoxesFor),
  // and the bisection steps on log c after the doubling from that level. The sub-boxes cover a
  // sphere of dimension n − 1, so their number at a given resolution grows geometrically with n.
  // 4,000 keeps the cart-pole's `design` at 1.4 s (8,000: 1.9 s, and c/c_f 0.72 against 0.55);
  // the manipulator (six states) gets 16,000: c/c_f 0.79 against 0.076 at 4,000.
  int shell_max_boxes = 4000;
  int shell_max_boxes_ceiling = 16000;
  int shell_bisection_steps = 4;

  // The shell's sub-boxes per level for n states: shell_max_boxes · 2^(n − 4) for n > 4, at most
  // the ceiling (and never below shell_max_boxes).
  int ShellBoxesFor(int n) const;
  bool IsValid(std::string* error) const;
};

struct EquilibriumEnclosure;  // moving_equilibrium.hpp

// The moving form's loop as a robust model about z*: its parameters, then the shift ξ = x_e(p) − x*
// as n more over `shift` (widened to hold 0), f(z* + Mξ + ·; p), not moving. A claim proven for
// every (p, ξ) of that box holds about x_e(p) (ξ(p) is in it), for the shell prover
// (decrease_shell.hpp) and the Jacobian condition alike. @pre model.robust(), shift.enclosed.
ClosedLoopModel WithTheShiftAsParameters(const ClosedLoopModel& model, const EquilibriumEnclosure& shift);

// The largest level found with claim (D) and η < φ′c for the certificate's R, ψ, φ and λ(R) on
// `model`, with θ = φ′, and with θ = ψ too when the disturbance limited that search; std::nullopt
// for a certificate without R and positive φ, φ′ that rounds to 0, or a moving form whose
// equilibrium is not enclosed. region_c = 0 when no level holds (limited_by says why).
// A robust model: (D) for every p in the box too, J(e; p) = ∂f/∂z(z* + Me; p)·M, the parameters
// subdivided with the state coordinates, and w̄ with ‖f(x*, u*; p)‖ over the box. The moving form:
// e = x − x_e(p), J at z_e(p) + Me with z_e(p) ∈ Z_e (Krawczyk's box, not tied to p), w̄ without
// the constant term, and the shell's g = f(z_e + Me; p) − f(z_e; p) for every z_e ∈ Z_e.
// @throws PreconditionError for invalid options.
std::optional<DecreaseRecord> FindDecreaseRegion(const ClosedLoopModel& model, const Certificate& certificate,
                                                 const DecreaseRegionOptions& options = {});

// "V' <= -phi' V + eta on Omega_c, from the Jacobian over Omega_c": one line for people.
std::string DescribeDecreaseMethod();

}  // namespace stabilis::certify
