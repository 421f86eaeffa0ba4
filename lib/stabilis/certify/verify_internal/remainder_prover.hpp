// The verifier's own bound of the remainder δ over a level set Ω_c — independent of the
// designer's (certify/region.hpp): its own expression tree, its own derivatives (jets.hpp), Arb
// balls instead of Boost.Interval, and its own reduction of the Hessians to the ellipsoid.
//
// Closed loop (DESIGN.md): z = (x, u), z* = (x*, u*), M = [I; −K], e = x − x*, the law
// u = u* − K e, and the error dynamics ė = A_C e + δ with A_C the matrix the Lyapunov part is
// proven for (the exact A − BK when it is rational, see verify_design.cpp) and
//   δ(e, d_u, d_x) = r(e) + [f(z* + Me + (0, d_u)) − f(z* + Me)] + d_x,   r(e) = f(z* + Me) − A_C e.
// Bound (Taylor with the Lagrange remainder per component along [0, e] ⊂ Ω_c, which is convex):
//   r_i(e) = f_i(z*) + D_i e + ½ eᵀ G_i(ξ_i) e,   D = ∂f/∂z(z*)·M − A_C,
// G_i(ξ) the Hessian of e ↦ f_i(z* + Me), enclosed over the box B_c = {|e_k| ≤ √(c (R⁻¹)_kk)} ⊇ Ω_c
// by second-order forward mode over balls (Taylor2<Ball>). On Ω_c:
//   ‖r(e)‖ ≤ ‖f(z*)‖ + ‖|D|‖_F √(c / r_lo) + ½ c ‖(t_1, …, t_n)‖,
// where t_i ≥ sup{|eᵀGe| / eᵀRe : G ∈ [G_i]} is the smaller of
//   (a) ‖|G_i|‖_F / r_lo (entrywise magnitudes), and
//   (b) a t for which t R − [G_i] ≻ 0 and t R + [G_i] ≻ 0 are proven (Rump's criterion,
//       verify_definiteness.hpp, on the enclosure of t R ∓ G_i), tried from the floating-point
//       max |λ(mid G_i, R)| + ‖rad G_i‖_F / λ_min(R) upward.
// Disturbances: ‖f(z + (0, d_u)) − f(z)‖ ≤ ‖∂f/∂u‖₂ ‖d_u‖ over the box widened by the input bound
// (Dual<Ball>), with ‖·‖₂ ≤ min(‖|B|‖_F, √(‖|B|‖₁ ‖|B|‖_∞)); the state disturbance adds its norm
// bound. Every sum and product is a ball operation and the result is its upper end.
//
// Robust mode (the spec's parameters carry ranges; constructed with a ParameterBox): the bound
// holds for every p in the box P at once. With A_C(p) = ∂f/∂z(z*; p)·M the mismatch D is
// identically zero by construction, so
//   r_i(e; p) = f_i(z*; p) + ½ eᵀ G_i(ξ_i; p) e,
// with f(z*; p) — a constant offset, non-zero away from the nominal p when z* is an equilibrium
// only there — enclosed over P by one ball evaluation, the Hessians over B_c × P (the parameters
// enter the jets as ball constants with zero derivatives) and ∂f/∂u over the widened box × P.
// The witnesses stay at the nominal p (a point of P): their values are ≤ sup over P as well.
//
// Lower bounds (for disproofs): ‖δ‖ evaluated in ball arithmetic at points e proven to lie in
// Ω_c (principal axes, coordinate extremes, seeded random points on ∂Ω_c) with worst-case
// admissible disturbances at each; any such value is ≤ sup ‖δ‖.
#pragma once

#include <string>
#include <vector>

#include "stabilis/certify/verify_internal/ball.hpp"
#include "stabilis/certify/verify_internal/expression_tree.hpp"
#include "stabilis/certify/verify_internal/real.hpp"
#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify::verify::internal {

// The disturbance bounds of the spec: ‖d_u‖₂ ≤ input_norm (or |d_u,j| ≤ input[j] when given per
// channel), likewise for d_x. The doubles are the spec's decimals rounded to nearest; bounds use
// the next double up, witnesses the next one down.
struct DisturbanceBounds {
  double input_norm = 0, state_norm = 0;
  std::vector<double> input, state;  // per channel, or empty
};

// f(z*) and ∂f/∂z(z*) = [A B], exact where the data are rational.
struct PointLinearization {
  std::vector<Real> f0;               // n
  std::vector<std::vector<Real>> J;   // n rows of n + m
};
PointLinearization LinearizeAt(const ExpressionTree& f, const std::vector<Real>& z_star);

struct DeltaEnclosure {
  double value = 0;      // upper bound of sup ‖δ‖ over Ω_c (+inf when not bounded)
  bool bounded = false;
  std::string detail;    // the terms, or which enclosure was unbounded
};

// The parameter box of robust mode: f over (x, u, p) and P, one ball per parameter (p in the
// order of f's variables after x, u).
//
// The moving form (certify/moving_equilibrium.hpp): with `centre` (n + m balls) proven to hold
// z_e(p) = (x_e(p), u* − K(x_e(p) − x*)) for every p ∈ P (LoopUnderTest::ZCentre), the
// bounds are about e = x − x_e(p): the box of z over Ω_c is centred on it instead of z*, and δ
// has no constant term (f(z_e(p); p) = 0). The witnesses, which are about x*, are then not used.
struct ParameterBox {
  const ExpressionTree* f = nullptr;  // n outputs over n + m + box.size() variables
  std::vector<Ball> box;
  std::vector<Ball> centre;           // the moving form only (else empty)
};

class RemainderProver {
 public:
  // f: n outputs over (x, u); z_star = (x*, u*) and K (m × n) as stored (exact doubles); A_C the
  // exact matrix of the linear part (n × n); R the stored symmetric R and r_lo > 0 a proven
  // lower bound of λ_min(R).
  RemainderProver(const ExpressionTree& f, const std::vector<Real>& z_star, const Eigen::MatrixXd& K,
                  const std::vector<std::vector<Real>>& A_C, const Eigen::MatrixXd& R, double r_lo,
                  const DisturbanceBounds& disturbances);
  // Robust mode: as above, the bounds over every p in `parameters.box`; A_C is then only used for
  // the witnesses (at the nominal p, where f is `f`). @pre parameters.f has n + m + box.size()
  // variables and outlives the prover.
  RemainderProver(const ExpressionTree& f, const std::vector<Real>& z_star, const Eigen::MatrixXd& K,
                  const std::vector<std::vector<Real>>& A_C, const Eigen::MatrixXd& R, double r_lo,
                  const DisturbanceBounds& disturbances, const ParameterBox& parameters);

  // A proven upper bound of sup ‖δ‖ over Ω_c and admissible disturbances.
  DeltaEnclosure Bound(double c) const;
  // A proven upper bound of the terms of δ that do not vanish with e: ‖f(z*)‖ + the input and
  // state disturbance terms over Ω_c (the direct decrease proof's w̄).
  DeltaEnclosure DisturbanceBound(double c) const;
  // A proven lower bound of that supremum (≥ 0), from `random_points` seeded points plus the
  // deterministic ones (2n principal axes and 2n coordinate extremes of Ω_c).
  double WitnessLowerBound(double c, int random_points = 24, unsigned seed = 1) const;
  // Rigorous upper bounds of √(c (R⁻¹)_kk): the half-widths of the box around Ω_c.
  std::vector<double> BoxHalfWidths(double c) const;
  // A proven upper bound of sup_{Ω_c} |k_jᵀ e| = √(c k_jᵀ R⁻¹ k_j) for row j of K.
  double GainReach(int j, double c) const;
  // ‖f(x*, u*)‖₂, proven upper bound (robust mode: of sup over p in P of ‖f(x*, u*; p)‖₂).
  double ResidualNormUpper() const { return f0_norm_upper_; }
  bool linear_part_exact() const { return mismatch_zero_; }
  bool robust() const { return robust_; }
  bool moving() const { return moving_; }
  // The law's command at the centre of the bounds: u*_j, or u*_j − k_jᵀ·shift in the moving form.
  Ball LawCentre(int j) const { return centre_[static_cast<std::size_t>(n_ + j)]; }
  // The box of z over Ω_c: x* + B_c and u* − K·B_c intersected with the law's reach.
  std::vector<Ball> BoxValues(double c) const;
  // gᵀR⁻¹g enclosed, for n balls g (Ball::Unbounded() when R⁻¹ could not be enclosed).
  Ball RInverseForm(const std::vector<Ball>& g) const;

 private:
  // ‖∂f/∂u‖₂ ‖d_u‖ over `values` widened by the input bound (+inf when unbounded).
  double InputTerm(const std::vector<Ball>& values) const;
  // ‖δ‖ at one point of Ω_c with the worst of a few admissible disturbances (lower bound).
  double PointLowerBound(const Eigen::VectorXd& e) const;
  // Scales e into Ω_c provably (eᵀRe ≤ c in ball arithmetic); false if that fails.
  bool ScaleInto(double c, Eigen::VectorXd* e) const;
  // f at z (n + m jets or balls) for every p in P in robust mode, at the nominal p otherwise.
  template <typename T>
  std::vector<T> EvaluateOverBox(std::vector<T> z, const T& like) const;

  const ExpressionTree& f_;
  int n_ = 0, m_ = 0;
  std::vector<Ball> z_star_;
  std::vector<Ball> centre_;          // z*, or Z_e in the moving form
  bool moving_ = false;               // centred on the moving form's box of z_e(p)
  Eigen::MatrixXd K_, R_;
  std::vector<std::vector<Real>> A_C_;
  double r_lo_ = 0;
  double lambda_min_estimate_ = 0;  // floating point, for starting values only
  DisturbanceBounds disturbances_;
  double input_norm_upper_ = 0, state_norm_upper_ = 0;
  std::vector<Ball> r_inverse_;      // R⁻¹, row-major, enclosed
  bool r_inverse_ok_ = false;
  double f0_norm_upper_ = 0;
  double constant_upper_ = 0;        // the constant term of the bounds: f0_norm_upper_, 0 in the moving form
  double mismatch_frobenius_ = 0;    // ‖|D|‖_F upper bound
  bool mismatch_zero_ = false;       // D = 0 exactly
  bool robust_ = false;              // bounds over the parameter box
  ParameterBox parameters_;          // robust mode only
};

}  // namespace stabilis::certify::verify::internal
