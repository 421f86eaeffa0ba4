// Closed-loop simulation of ẋ = f(x, u + d_u(t)) + d_x(t) with u from a Controller
// (lib/stabilis/sim/controller.hpp). Both integrators are fed the exact Jacobian from the
// symbolic model:
//
//   continuous controller   J = ∂f/∂x + ∂f/∂u · ∂u/∂x      (u evaluated in every f evaluation)
//   sampled controller      J = ∂f/∂x                       (u held between samples, ZOH)
//
// The state is augmented by q̇ = ‖x − x*‖², so q(T) = ∫₀ᵀ ‖e‖² dt is integrated to the same
// tolerance as x and the paper's RMSE (Rubio 2018 eq. (58)), RMSE = √(q(T)/T), needs no
// quadrature of samples.
//
// Discontinuities: every controller sample and every disturbance hold boundary is a
// breakpoint; the integration stops exactly there, and between breakpoints the right-hand
// side is smooth (u and the disturbances are held constant, or u is a smooth law of x).
//
// Integrators (SimulationOptions::integrator):
//   kCvode       SUNDIALS CVODE (BDF, Newton with the dense direct solver). At a breakpoint
//                the BDF history is wrong, so it restarts (CVodeReInit, last step size as the
//                first) at order 1: with the seeds' noise held 1 ms that is 10⁴ restarts per
//                10 s and most of the cost (tens of steps per hold at rtol 1e-8).
//                Outputs are CVODE's dense output on the grid.
//   kRosenbrock  Rodas4 (rosenbrock.hpp; Hairer & Wanner §IV.7): one-step, L-stable, order 4,
//                one LU per step. Having no history, it crosses a breakpoint with its step
//                size intact; its steps are clipped to land on breakpoints and on the output
//                grid, so outputs are solution points, not interpolants.
//   kExponential ExpRK4 (exponential.hpp; Hochbruck & Ostermann's exponential Runge–Kutta of
//                stiff order 4): the linear part L (the exact Jacobian, kept while it serves)
//                is integrated exactly, so a held segment of a nearly linear loop is one step
//                however stiff the loop; no LU. Lands on breakpoints and output times as
//                Rodas4. q is not an ODE component here: ∫‖x − x*‖² is integrated exactly
//                along each step's linear flow (the stages' quadrature cannot see the fast
//                transient inside a step the exponential jumps over).
//   kAuto        (default) exponential when the run has breakpoints (a sampled controller or
//                an active disturbance), CVODE otherwise: on a smooth run CVODE's variable
//                order takes fewer, cheaper steps (tools/bench/bench_sim.cpp has the figures:
//                on the seeds' noisy manipulator run ExpRK4 is 16× faster than Rodas4 at rtol
//                1e-8, its RMSE within 1.5e-10 of a tight reference, Rodas4's within 1.3e-11).
// At a sample instant the recorded command is the one computed from x at that instant.
//
// A ClosedLoopSimulator compiles the model once (tapes of f, ∂f/∂x, ∂f/∂u) and is shared
// read-only by threads; each Run creates its own integrator memory and workspace.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "stabilis/linalg/dense.hpp"
#include "stabilis/model/plant_model.hpp"
#include "stabilis/model/tape.hpp"
#include "stabilis/sim/controller.hpp"
#include "stabilis/sim/disturbance.hpp"

namespace stabilis::sim {

enum class Integrator { kAuto, kCvode, kRosenbrock, kExponential };
// "auto", "cvode", "rosenbrock", "exponential"
std::string IntegratorToString(Integrator integrator);
bool StringToIntegrator(const std::string& text, Integrator* integrator);
// One line naming the method, for reports ("SUNDIALS CVODE BDF ...", "Rodas4 ...").
std::string DescribeIntegrator(Integrator resolved);

struct SimulationOptions {
  double t_final = 1.0;       // s
  double output_step = 1e-3;  // s, grid of the recorded trajectory
  double rtol = 1e-8;         // relative tolerance of the integrator
  double atol = 1e-10;        // absolute tolerance (states; q uses atol·max(1, T))
  Integrator integrator = Integrator::kAuto;  // see the header comment
  DisturbanceChannel input;   // d_u: m amplitudes (empty: none)
  DisturbanceChannel state;   // d_x: n amplitudes (empty: none)
  long max_steps = 1000000;   // total integrator steps before giving up
  double divergence_norm = 1e12;  // ‖x‖ above this ends the run as diverged
  std::string time_unit = "s";    // the unit of t (the spec's time_unit) in the run's messages only
  bool record = true;         // keep the trajectory (off for Monte Carlo statistics)
  // Names the first broken field, its value and the bound. n, m: the plant's sizes.
  bool IsValid(int n, int m, std::string* error) const;
  // kAuto resolved for a controller with sample period ts (0: continuous).
  Integrator Resolve(double ts) const;
};

struct Trajectory {
  int n = 0, m = 0;
  std::vector<double> t;
  std::vector<double> x;  // samples × n, row-major
  std::vector<double> u;  // samples × m: the controller's command (before d_u)
  size_t size() const { return t.size(); }
  double X(size_t k, int i) const { return x[k * n + i]; }
  double U(size_t k, int j) const { return u[k * m + j]; }
};

struct SimulationStats {
  long steps = 0, rhs_evaluations = 0, jacobian_evaluations = 0;  // steps: accepted
  // Rosenbrock: one Jacobian per accepted step, one LU per step tried (steps + failures).
  long error_test_failures = 0;  // rejected steps (Rosenbrock: also non-finite right-hand sides)
  long segments = 0;  // integrations between breakpoints
  // CVODE's own warnings (e.g. "t + h = t on the next step"): caught, not printed on stderr; the
  // first is kept. Its errors end up in the run's message instead.
  long solver_warnings = 0;
  std::string first_solver_warning;
};

struct SimulationResult {
  enum class Status { kOk, kDiverged, kSolverFailure };
  Status status = Status::kOk;
  std::string message;
  double t_end = 0;        // where the run stopped (t_final when kOk)
  Eigen::VectorXd x_end;
  double ise = 0;          // ∫₀^t_end ‖x − x*‖² dt
  double rmse = 0;         // √(ise / t_end)   (Rubio 2018 eq. (58))
  double max_abs_u = 0;    // over the recorded samples (or all updates when not recording)
  unsigned controller_faults = 0;
  Integrator integrator = Integrator::kCvode;  // the one used (never kAuto)
  SimulationStats stats;
  Trajectory trajectory;
};
std::string SimulationStatusToString(SimulationResult::Status status);

class ClosedLoopSimulator {
 public:
  // x_star is the point the error e = x − x* (RMSE, metrics) is measured from.
  ClosedLoopSimulator(const model::PlantModel& model, const Eigen::VectorXd& x_star);

  int n() const { return n_; }
  int m() const { return m_; }
  const Eigen::VectorXd& x_star() const { return x_star_; }
  // One run from x0 with the disturbance realisation of `seed`. The controller is Reset()
  // first. Thread-safe on a shared simulator with distinct controllers.
  // @throws PreconditionError when the options are invalid or sizes do not match.
  SimulationResult Run(Controller& controller, const Eigen::VectorXd& x0, const SimulationOptions& options,
                       std::uint64_t seed) const;

 private:
  int n_, m_;
  Eigen::VectorXd x_star_;
  model::Tape f_tape_;    // (x, u) → f
  model::Tape jac_tape_;  // (x, u) → [∂f/∂x row-major, ∂f/∂u row-major]
};

}  // namespace stabilis::sim
