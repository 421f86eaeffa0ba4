// An exponential Runge–Kutta integrator with a frozen linear part, for stiff closed loops
// that are driven by piecewise-constant signals (held noise, a sampled controller):
//
//   ẏ = F(y) = L y + N(y),   L = J(y_L) = ∂F/∂y at a recent point y_L (kept while it serves),
//
// with the linear part L treated exactly (matrix φ-functions) and the remainder N explicitly.
// On a linear loop with constant forcing (ẏ = A y + b on a hold) and L = A the step is exact
// for any step size, however stiff A is: the fast modes that make Rodas4 (rosenbrock.hpp) take
// a dozen steps per 1 ms hold of the seeds' noise cost nothing here, and the steps are set by
// the nonlinearity alone.
//
// Method: Hochbruck & Ostermann's five-stage scheme of stiff order 4 ("Explicit exponential
// Runge–Kutta methods for semilinear parabolic problems", SIAM J. Numer. Anal. 43 (2005)
// 1069–1090; the "hochost4" of Berland, Skaflestad & Wright's EXPINT package), nodes
// c = (0, ½, ½, 1, ½), in increment form with Z = hL, φ_{k,½} = φ_k(Z/2), φ_k = φ_k(Z),
// F₀ = F(y₀) and D_i = N(U_i) − N(y₀) = F(U_i) − F₀ − L(U_i − y₀):
//
//   U₂ = y₀ + (h/2) φ_{1,½} F₀
//   U₃ = U₂ + h φ_{2,½} D₂
//   U₄ = y₀ + h φ₁ F₀ + h φ₂ (D₂ + D₃)
//   U₅ = U₂ + h a₅₂ (D₂ + D₃) + h a₅₄ D₄,
//        a₅₂ = ½φ_{2,½} − φ₃ + ¼φ₂ − ½φ_{3,½},  a₅₄ = ¼φ_{2,½} − a₅₂
//   y₁ = y₀ + h φ₁ F₀ + h (4φ₃ − φ₂) D₄ + h (4φ₂ − 8φ₃) D₅
//
// The stiff order conditions hold for any L, so the order is 4 whether L is fresh or stale;
// what a stale L costs is a larger remainder N, which the error estimate sees.
//
// Error estimate: with the sixth stage U₆ = y₁ (D₆ from F(y₁), which is the next step's F₀),
// ŷ₁ = y₀ + h φ₁ F₀ + h (4φ₃ − φ₂) D₆ + h (4φ₂ − 8φ₃) D₅ satisfies the stiff conditions of
// order 3 (stages 5 and 6 have no internal defect ψ₂), so
//
//   e = y₁ − ŷ₁ = h (4φ₃ − φ₂)(D₄ − D₆) = O(h⁴),
//
// the pair being 4(3) as Rodas4's; the norm and the acceptance err ≤ 1 are Rodas4's.
//
// Linear part and step sizes: L is refreshed (one Jacobian and one evaluation of the
// φ-functions) when a step fails with a stale L (a failure with a fresh L halves the step), and
// when a step too short to finish the interval finds h‖J(y₁) − L‖₁ > 0.05 (one Jacobian to
// check; the φ's only if it is taken): a run that settles near an operating point keeps one L.
// The steps of one Integrate call are equal divisions of [t, t_end] by powers of two (doubled
// or halved as the error allows), so a run of equal holds uses the same few step sizes, and
// the φ-matrices of each (L, h) are kept in a small cache: in the seeds' noisy runs nearly
// every 1 ms hold is one step that costs six evaluations of F and about fifteen N×N
// matrix–vector products, and no factorisation. A step whose length differs from a cached
// one by less than kSameStep (the rounding of breakpoint times k·T_hold) uses that entry; the
// error that adds is below kSameStep of the step's increment.
//
// φ-functions (φ₀ = exp, φ_k(z) = Σ_j z^j/(j+k)!): scaling and modified squaring (Skaflestad
// & Wright, Appl. Numer. Math. 59 (2009)): X = Z/2^s with ‖X‖₁ ≤ ½ and s ≥ 1, φ₅(X) by its
// Taylor polynomial of degree 11 (truncation below 1e-16 relative), φ₄ … φ₀ by
// φ_k = X φ_{k+1} + I/k!, then s doublings
//
//   φ_k(2X) = 2^{−k} ( φ₀(X) φ_k(X) + Σ_{j=1..k} φ_j(X)/(k−j)! ),
//
// the last one passing through Z/2, which gives the half-step matrices for free: 6s + 16
// products of N×N matrices (s = 3 for the manipulator's 1 ms holds; 4 µs at N = 6).
//
// The squared deviation I = ∫ ‖y(τ) − c‖² dτ (the closed loop's ISE, Rubio 2018 eq. (58)) is
// optional and is not a component of the ODE: appended as q̇ = ‖y − c‖² it would be integrated by
// the stages' quadrature, which cannot see the fast transient a stiff mode makes within a step
// that the exponential step jumps over exactly (on ẏ = Ay + b with A's modes at −1, −1000 and
// h = 10 ms that quadrature is 2e-4 off, and no step is rejected even at rtol 1e-10). Instead, along the
// exponential-Euler path y_E(τ) = y₀ + τ φ₁(τL) F₀, exact for the linear part,
//
//   ∫₀ʰ ‖y_E − c‖² dτ = h ‖z₀‖² + 2 z₀ᵀ h² φ₂ F₀ + F₀ᵀ h³ G F₀,   z₀ = y₀ − c,
//   G = ∫₀¹ W(θ)ᵀ W(θ) dθ,  W(θ) = θ φ₁(θZ)        (EulerPathGramian, cached with the φ's),
//
// plus the step's departure from that path, r(τ) = y(τ) − y_E(τ), which is smooth where y_E
// carries the fast modes: r(0) = 0, r'(0) = 0 (both paths start with slope F₀), r(h) = y₁ − y_E(h)
// and r(h/2) from the method's dense output (weights θ^{k−1}φ_k(θZ) in place of φ_k(Z), order 3)
// fix the cubic r = β s² + γ s³, s = τ/h, and
//
//   ∫₀ʰ ‖y − c‖² = ∫‖y_E − c‖² + 2 βᵀ ∫s² z_E + 2 γᵀ ∫s³ z_E + h (‖β‖²/5 + βᵀγ/3 + ‖γ‖²/7),
//   ∫₀ʰ s² z_E = h/3 z₀ + h²(φ₂ − 2φ₃ + 2φ₄) F₀,   ∫₀ʰ s³ z_E = h/4 z₀ + h²(φ₂ − 3φ₃ + 6φ₄ − 6φ₅) F₀.
//
// The increment's error estimate is the difference to the quadratic model r = s² R (which
// ignores r(h/2)), weighed against atol_I + rtol·|ΔI| (the increment, not the integral, so that
// the integral's global error stays within about rtol of it); it joins the step's error norm as
// one more component. On the seeds' noisy manipulator run the ISE so integrated is within
// 1.5e-10 of a CVODE rtol 1e-12 reference at rtol 1e-8; with the linear model r = s R and the
// whole correction as the estimate it needed 1.6 steps per hold instead of 1.1.
//
// Allocation: all storage is sized at construction (and by IntegrateSquaredDeviation);
// Integrate allocates nothing.
#pragma once

#include <array>
#include <string>

#include "stabilis/linalg/dense.hpp"
#include "stabilis/sim/rosenbrock.hpp"

namespace stabilis::sim {

// φ₀(Z) = e^Z, φ₁ … φ₅ at Z and φ₁ … φ₃ at Z/2 (the matrices the step and the squared
// deviation need), from one scaling-and-squaring chain. Z: N×N. Allocates nothing. Compute
// returns the number of doublings s.
class PhiFunctions {
 public:
  static constexpr int kMaxPhi = 5;
  static constexpr int kHalfPhi = 3;
  explicit PhiFunctions(int n);
  int Compute(const Eigen::MatrixXd& Z);
  const Eigen::MatrixXd& phi(int k) const { return phi_[k]; }        // φ_k(Z), k = 0 … 5
  const Eigen::MatrixXd& half(int k) const { return half_[k - 1]; }  // φ_k(Z/2), k = 1 … 3

 private:
  Eigen::MatrixXd x_;
  std::array<Eigen::MatrixXd, kMaxPhi + 1> phi_, products_;
  std::array<Eigen::MatrixXd, kHalfPhi> half_;
};

// G = ∫₀¹ W(θ)ᵀ W(θ) dθ with W(θ) = θ φ₁(θZ) (N×N, symmetric positive semidefinite), and the
// same integral over [0, ½]: the bottom-right block of the Gramian ∫ e^{θĀᵀ} Ē e^{θĀ} dθ of
// Ā = [Z I; 0 0], Ē = diag(I, 0), whose e^{θĀ} = [e^{θZ} W(θ); 0 I]. Computed at θ₀ = 2^−m
// with θ₀‖Ā‖₁ ≤ 1/8 by the Taylor series Σ θ₀^{k+1}/(k+1)! ℒᵏ(Ē), ℒ(Y) = ĀᵀY + YĀ (15 terms),
// then m doublings G(2θ) = G(θ) + E(θ)ᵀ G(θ) E(θ) (Van Loan's integral by squaring, which stays
// stable where his block exponential with e^{−Āᵀθ} overflows for a stiff Z), all in N×N blocks:
// about 2·15 + 11 + 8m products of N×N matrices. Allocates nothing.
struct EulerPathGramian {
  Eigen::MatrixXd gram, half_gram;  // over θ ∈ [0, 1] and [0, ½]
  explicit EulerPathGramian(int n);
  void Compute(const Eigen::MatrixXd& Z);

 private:
  Eigen::MatrixXd x_, p_, w_, g11_, g12_, a_, b_, c_, t1_, t2_, t3_;
};

struct ExponentialStats {
  long steps = 0;     // accepted
  long rejected = 0;  // error test failures (also with a stale L) and non-finite F
  long rhs_evaluations = 0;
  long jacobian_evaluations = 0;  // J(y): at refreshes of L and to check L's drift
  long refreshes = 0;             // times L was replaced
  long phi_evaluations = 0;       // φ-function chains computed (cache misses)
};

class ExponentialRK4 {
 public:
  using Status = Rodas4::Status;  // the same outcomes as Rodas4's

  // Tolerances, atol per component and the step budget as for Rodas4.
  // @throws PreconditionError when the options are invalid for size N.
  ExponentialRK4(int size, const RosenbrockOptions& options);

  // From now on also integrate I = ∫‖y − center‖² dτ (see the header comment); atol: the
  // absolute tolerance of each step's increment, > 0. @throws PreconditionError on sizes.
  void IntegrateSquaredDeviation(const Eigen::VectorXd& center, double atol);
  double squared_deviation() const { return ise_; }

  // Advances y (N values) from t to t_end > t. *h: the step to try first (≤ 0: t_end − t); on
  // return, the step proposed for the continuation. On a failure y and *t_reached hold the last
  // accepted point.
  Status Integrate(RosenbrockSystem& system, double t, double t_end, double* y, double* h,
                   double* t_reached);

  const ExponentialStats& stats() const { return stats_; }
  static std::string StatusToString(Status status) { return Rodas4::StatusToString(status); }

  static constexpr double kSameStep = 1e-11;  // relative step-length match of a cache entry
  static constexpr int kCacheEntries = 3;

 private:
  // The step's matrices for one (L, h), all multiplied by h.
  struct StepMatrices {
    double h = 0;
    long l_version = -1;
    long last_use = 0;
    Eigen::MatrixXd half_phi1;  // (h/2) φ_{1,½}
    Eigen::MatrixXd a32;        // h φ_{2,½}
    Eigen::MatrixXd phi1;       // h φ₁
    Eigen::MatrixXd phi2;       // h φ₂
    Eigen::MatrixXd a52, a54;   // h a₅₂, h a₅₄
    Eigen::MatrixXd b4, b5;     // h (4φ₃ − φ₂), h (4φ₂ − 8φ₃)
    // Squared deviation only: h³ G; h²(φ₂ − 2φ₃ + 2φ₄) and h²(φ₂ − 3φ₃ + 6φ₄ − 6φ₅), which are
    // ∫₀ʰ (τ/h)² v dτ and ∫₀ʰ (τ/h)³ v dτ per unit F₀ (v = τφ₁(τL)F₀); the dense output's
    // weights at θ = ½ of D₄ and D₅, (h/2)(φ_{3,½} − ½φ_{2,½}) and h(φ_{2,½} − φ_{3,½}).
    Eigen::MatrixXd gram, moment2, moment3, dense4, dense5;
  };
  const StepMatrices& Matrices(double h);
  void RefreshLinearPart(RosenbrockSystem& system, const double* y);
  // One step of size h from y0_ (F(y0_) in f0_); y1 in y_new_, F(y1) in f_new_, the squared
  // deviation's increment in *increment. Returns the error norm (infinity when F is not finite
  // at a stage).
  double Step(RosenbrockSystem& system, double h, double* increment);
  // The squared deviation's increment over the step just taken (y0_, f0_, ye_ = y_E(h),
  // y_new_, D₄, D₅ in d4_, d5_); adds its error to *err.
  double SquaredDeviation(const StepMatrices& m, double h, double* err);
  // D = F(U) − F₀ − L (U − y₀) in d, from F(U) in fu.
  void Remainder(const Eigen::VectorXd& u, const Eigen::VectorXd& fu, Eigen::VectorXd& d);

  int n_;
  RosenbrockOptions o_;
  ExponentialStats stats_;
  Eigen::MatrixXd L_, J_, Z_;
  long l_version_ = 0;    // 0: no L yet
  bool l_fresh_ = false;  // L = J(y₀) at the current point
  long uses_ = 0;
  std::array<StepMatrices, kCacheEntries> cache_;
  PhiFunctions phi_;
  bool ise_on_ = false;
  double ise_ = 0, ise_atol_ = 0;
  Eigen::VectorXd center_;
  EulerPathGramian gramian_;
  Eigen::VectorXd y0_, f0_, y_new_, f_new_, u_, fu_, d2_, d3_, d23_, d4_, d5_, d6_, ye_, tmp_;
};

}  // namespace stabilis::sim
