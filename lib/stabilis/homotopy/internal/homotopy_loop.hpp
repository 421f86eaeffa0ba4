// The continuous homotopy loop as the CVODE driver (sim/internal/cvode_integrator.hpp) sees it
// (homotopy_simulation.hpp for the model and the switching rules):
//
//   s = (x, z, Λ, ξ),   ẋ = f(x) + g(x) u,   (ż, Λ̇) by HomotopySystem::ControllerDerivative,
//   ξ̇_j = H_j^(0) (PI outer loop only),   [u; w] from the controller in the current mode,
//
// N = n + Σ r_j + r_max (+ m with ξ), no exact Jacobian (CVODE's difference quotients). The root
// functions depend on the mode (all reported where they fall, except the second of kHomotopy):
//   kHomotopy         λ,  λ − (1 − δ) (rising),  λ − (1 + δ): the landing band
//   kLanding, kPlain  c(A_u) − threshold,  u_max_i − |u_plain,i| for each bounded input
// The run (homotopy_run.hpp) changes `mode` only where it restarts the integration.
#pragma once

#include <vector>

#include "stabilis/homotopy/homotopy_simulation.hpp"
#include "stabilis/linalg/dense.hpp"
#include "stabilis/sim/internal/ode_system.hpp"

namespace stabilis::homotopy::internal {

class HomotopyLoop final : public sim::internal::OdeSystem {
 public:
  HomotopyLoop(HomotopyController& controller, const model::Tape& plant,
               const HomotopyRunOptions& options, int n_xi);

  // sim::internal::OdeSystem
  int dimension() const override { return n + nz + r_max + n_xi; }
  // False when the control law fails at s (last_failure says why) or ṡ is not finite.
  bool Rhs(double t, const double* s, double* ds) override;
  int num_roots() const override { return mode == ControlMode::kHomotopy ? 3 : 1 + m; }
  bool Roots(double t, const double* s, double* g) override;
  void RootDirections(int* direction) const override;

  // The controller at (t, s) in mode at_mode, into `eval` (x, z, L, xi, dy hold its inputs).
  void EvaluateAt(double t, const double* s, ControlMode at_mode);
  // The plain law (5) at the plant state of s, i.e. with Λ = (1, 0, …, 0), into `plain`: what
  // the controller would command at λ = 1 (the quantity u_max bounds, rules 2-4).
  void EvaluatePlainAt(double t, const double* s);
  // Largest |u_i| / u_max_i of an evaluation (0 without bounds, +inf for a failed one).
  double URatio(const ControlEvaluation& e) const;
  double URatio() const { return URatio(eval); }
  // The plant tape (f, g, h) at the plant state of s; the two accessors below read it.
  void EvaluatePlant(const double* s);
  // ẋ_k = f_k(x) + Σ_i g_ki(x) u_i with the first m entries of `control`.
  double PlantDerivative(int k, const Eigen::VectorXd& control) const;
  // h(x), m values (the outputs shifted to the set point).
  Eigen::Map<const Eigen::VectorXd> PlantOutput() const;

  HomotopyController* controller;
  const model::Tape* plant;
  const HomotopyRunOptions* options;
  int n = 0, m = 0, nz = 0, r_max = 0;
  int n_xi = 0;  // m with a PI outer loop (ξ after Λ in the state), else 0
  bool plain_only = false;
  ControlMode mode = ControlMode::kHomotopy;
  LandingProfile landing;
  double t_landing = 0;
  Eigen::VectorXd x, z, L, xi, dy, dx, u_max, z_dot, L_dot;  // dx: held state perturbation
  ControlEvaluation eval;
  ControlEvaluation plain;                          // EvaluatePlainAt's
  ControlStatus last_failure = ControlStatus::kOk;  // from the right-hand side, since last reset

 private:
  std::vector<double> plant_out_;  // f (n), g (n×m row-major), h (m)
  std::vector<double> plant_work_;
  std::vector<double> s_plain_;
};

}  // namespace stabilis::homotopy::internal
