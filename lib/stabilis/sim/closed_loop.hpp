// Closed-loop simulation of ẋ = f(x, u + d_u(t)) + d_x(t) with u from a Controller
// (lib/stabilis/sim/controller.hpp), integrated by SUNDIALS CVODE (BDF, Newton iteration with
// the dense direct solver fed the exact Jacobian from the symbolic model):
//
//   continuous controller   J = ∂f/∂x + ∂f/∂u · ∂u/∂x      (u evaluated in every f evaluation)
//   sampled controller      J = ∂f/∂x                       (u held between samples, ZOH)
//
// The state is augmented by q̇ = ‖x − x*‖², so q(T) = ∫₀ᵀ ‖e‖² dt is integrated to the same
// tolerance as x and the paper's RMSE (Rubio 2018 eq. (58)), RMSE = √(q(T)/T), needs no
// quadrature of samples.
//
// Discontinuities: every controller sample and every disturbance hold boundary is a
// breakpoint; the integration stops exactly there (CVodeSetStopTime) and restarts
// (CVodeReInit) with the last step size as the first, since a BDF history across a jump in
// ẋ is wrong. Outputs are CVODE's dense output on a fixed grid; at a sample instant the
// recorded command is the one computed from x at that instant.
//
// A ClosedLoopSimulator compiles the model once (tapes of f, ∂f/∂x, ∂f/∂u) and is shared
// read-only by threads; each Run creates its own CVODE memory and workspace.
#pragma once

#include <Eigen/Dense>

#include <cstdint>
#include <string>
#include <vector>

#include "stabilis/model/plant_model.hpp"
#include "stabilis/model/tape.hpp"
#include "stabilis/sim/controller.hpp"
#include "stabilis/sim/disturbance.hpp"

namespace stabilis::sim {

struct SimulationOptions {
  double t_final = 1.0;       // s
  double output_step = 1e-3;  // s, grid of the recorded trajectory
  double rtol = 1e-8;         // CVODE relative tolerance
  double atol = 1e-10;        // CVODE absolute tolerance (states; q uses atol·T)
  DisturbanceChannel input;   // d_u: m amplitudes (empty: none)
  DisturbanceChannel state;   // d_x: n amplitudes (empty: none)
  long max_steps = 1000000;   // total CVODE steps before giving up
  double divergence_norm = 1e12;  // ‖x‖ above this ends the run as diverged
  bool record = true;         // keep the trajectory (off for Monte Carlo statistics)
  // Names the first broken field, its value and the bound. n, m: the plant's sizes.
  bool IsValid(int n, int m, std::string* error) const;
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
  long steps = 0, rhs_evaluations = 0, jacobian_evaluations = 0, error_test_failures = 0;
  long segments = 0;  // integrations between breakpoints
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
  // @throws std::invalid_argument when the options are invalid or sizes do not match.
  SimulationResult Run(Controller& controller, const Eigen::VectorXd& x0, const SimulationOptions& options,
                       std::uint64_t seed) const;

 private:
  int n_, m_;
  Eigen::VectorXd x_star_;
  model::Tape f_tape_;    // (x, u) → f
  model::Tape jac_tape_;  // (x, u) → [∂f/∂x row-major, ∂f/∂u row-major]
};

}  // namespace stabilis::sim
