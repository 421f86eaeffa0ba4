// Rodas4: a one-step, L-stable, stiffly accurate Rosenbrock method of order 4 with an
// embedded order-3 solution for error control (Hairer & Wanner, "Solving Ordinary
// Differential Equations II", 2nd ed., §IV.7, Table 7.2; coefficients as in Hairer's rodas.f,
// METH = 1), for the autonomous system
//
//   ẏ = F(y),   y ∈ ℝᴺ,   J = ∂F/∂y   (exact, from the caller).
//
// One step of size h from y₀ (Hairer–Wanner (7.25), the form without matrix products): with
// W = I/(hγ) − J(y₀) factorised once (LU with partial pivoting),
//
//   W u₁ = F(y₀),
//   W uᵢ = F(y₀ + Σ_{j<i} a_ij u_j) + Σ_{j<i} (c_ij / h) u_j,     i = 2, …, 6,
//   ŷ₁ = y₀ + Σ_{j≤4} a_5j u_j + u₅       (order 3, the argument of stage 6),
//   y₁ = ŷ₁ + u₆                           (order 4),
//
// so the local error estimate is y₁ − ŷ₁ = u₆: 6 evaluations of F, one of J, one LU and six
// triangular solves per step (about N³/3 + 6·2N² flops besides F and J). The argument of
// stage 6 equals the row a_6j = (a_5j, 1), which makes both solutions stiffly accurate and the
// method L-stable: a stiff mode λ with h λ → −∞ is damped to zero, not to ±1 as by the
// trapezoidal rule, so large steps over fast transients stay correct.
//
// Error control: err = √( (1/N) Σ (u₆,ᵢ / sᵢ)² ), sᵢ = atolᵢ + rtol · max(|y₀,ᵢ|, |y₁,ᵢ|); a
// step is accepted when err ≤ 1. The next step is h · min(6, max(0.2, 0.9 err^(−1/4))),
// limited by Gustafsson's predictive controller after an accepted step (Hairer & Wanner
// §IV.8, (8.21); as in rodas.f) and not enlarged right after a rejection.
//
// Stops: Integrate advances exactly to t_end, however the step size compares with the
// remaining interval (the last step is clipped; a remainder below two steps is split in two
// equal ones rather than leaving a sliver). The step size it proposes is returned in *h and is
// meant to be passed to the next call: a one-step method has no history to lose at a
// discontinuity of F between calls, so the run keeps its step size across breakpoints. A
// clipped step does not shrink the proposal below what the error of that step supports.
//
// Allocation: every vector and the LU are sized at construction; Integrate allocates nothing.
#pragma once

#include <string>

#include "stabilis/linalg/dense.hpp"

namespace stabilis::sim {

// The right-hand side F of ẏ = F(y) and its Jacobian, as the integrator sees them.
class RosenbrockSystem {
 public:
  virtual ~RosenbrockSystem() = default;
  // dy = F(y). Returns false when F is not finite at y: the step is rejected and retried with
  // h/4 (as a recoverable failure of the right-hand side in CVODE).
  virtual bool Rhs(const double* y, double* dy) = 0;
  // J = ∂F/∂y at y, N×N (J is sized by the caller).
  virtual void Jacobian(const double* y, Eigen::MatrixXd& J) = 0;
};

struct RosenbrockOptions {
  double rtol = 1e-8;    // relative tolerance
  Eigen::VectorXd atol;  // absolute tolerance per component, > 0 (N entries)
  long max_steps = 1000000;  // accepted + rejected steps over the integrator's lifetime
  // Names the first broken field, its value and the bound. size: N.
  bool IsValid(int size, std::string* error) const;
  // √((1/N) Σ (eᵢ/sᵢ)²), sᵢ = atolᵢ + rtol · max(|y₀ᵢ|, |y₁ᵢ|): a step is accepted at ≤ 1.
  double ErrorNorm(const double* y0, const double* y1, const double* e) const;
};

struct RosenbrockStats {
  long steps = 0;                 // accepted
  long rejected = 0;              // error test failures and non-finite F
  long rhs_evaluations = 0;
  long jacobian_evaluations = 0;  // one per accepted step (a rejected step reuses J(y₀))
  long factorizations = 0;        // LUs of W: one per step tried
};

class Rodas4 {
 public:
  enum class Status { kOk, kStepSizeUnderflow, kTooManySteps, kRhsNotFinite };

  // @throws PreconditionError when the options are invalid for size N.
  Rodas4(int size, const RosenbrockOptions& options);

  // Advances y (N values) from t to t_end > t. *h: the step to try first (≤ 0: estimated
  // from F(y)); on return, the step proposed for the continuation. On a failure y and *t_reached
  // hold the last accepted point.
  Status Integrate(RosenbrockSystem& system, double t, double t_end, double* y, double* h, double* t_reached);

  const RosenbrockStats& stats() const { return stats_; }
  static std::string StatusToString(Status status);

  // The method's coefficients (Hairer's rodas.f METH = 1), public for the order tests.
  static constexpr double kGamma = 0.25;

 private:
  void Solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) const;
  double InitialStep(RosenbrockSystem& system, const double* y, double span);

  int n_;
  RosenbrockOptions o_;
  RosenbrockStats stats_;
  // Gustafsson controller memory: the last accepted step and its error.
  double h_accepted_ = 0, err_accepted_ = 0;
  bool have_accepted_ = false;
  Eigen::MatrixXd J_, W_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
  Eigen::VectorXd f0_, stage_, rhs_, y_new_;
  Eigen::VectorXd u_[6];
};

}  // namespace stabilis::sim
