// An ODE with optional root functions, as the CVODE driver (cvode_integrator.hpp) sees it:
//
//   ẏ = F(t, y),   y ∈ ℝᴺ,        g(t, y) ∈ ℝᵏ   (k ≥ 0 root functions, CVODE's g_i(t, y) = 0),
//
// with the Jacobian J = ∂F/∂y optional (without it CVODE forms difference quotients of F). The
// state-feedback closed loop (LoopSystem: exact Jacobian, no roots) and the homotopy simulator's
// loop (homotopy/internal/homotopy_loop.hpp: difference quotients, mode-switching roots)
// implement it, so one driver handles the tolerances, the step budget, the failure messages and
// the statistics of both.
#pragma once

namespace stabilis::sim::internal {

class OdeSystem {
 public:
  virtual ~OdeSystem() = default;

  // N, fixed over the system's lifetime.
  virtual int dimension() const = 0;
  // dy = F(t, y), N values each. False when F cannot be evaluated at (t, y) (a non-finite
  // component, a control law that failed there): a recoverable failure, CVODE retries the step
  // with a smaller size.
  virtual bool Rhs(double t, const double* y, double* dy) = 0;

  // Whether Jacobian is implemented. Without it CVODE forms J by difference quotients (N extra
  // evaluations of F per Jacobian, which CVODE counts apart from rhs_evaluations).
  virtual bool has_jacobian() const { return false; }
  // J = ∂F/∂y at (t, y): N×N, column-major (J[i + k·N] = ∂F_i/∂y_k). Called only when
  // has_jacobian().
  virtual void Jacobian(double /*t*/, const double* /*y*/, double* /*J*/) {}

  // k ≥ 0. May change when the caller restarts the integration (a mode switch): the driver
  // reads num_roots and RootDirections at construction and at every restart.
  virtual int num_roots() const { return 0; }
  // g = g(t, y), num_roots() values. False: the integration stops with a failure.
  virtual bool Roots(double /*t*/, const double* /*y*/, double* /*g*/) { return true; }
  // direction[i], num_roots() values: +1 reports only the zeros where g_i rises, −1 only those
  // where it falls, 0 both (the default).
  virtual void RootDirections(int* direction) const {
    for (int i = 0; i < num_roots(); ++i) direction[i] = 0;
  }
};

}  // namespace stabilis::sim::internal
