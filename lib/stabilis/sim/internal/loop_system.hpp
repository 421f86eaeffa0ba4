// The augmented closed loop as both integrators see it (closed_loop.hpp):
//
//   y = (x, q),   ẋ = f(x, u + d_u) + d_x,   q̇ = ‖x − x*‖²,
//
//   J = [ ∂f/∂x + ∂f/∂u · ∂u/∂x   0 ]      (∂u/∂x = 0 for a sampled controller: u is held)
//       [ 2 (x − x*)ᵀ              0 ]
//
// with d_u, d_x and the sampled command held constant over the current segment (set by the
// driver at every breakpoint). One LoopSystem per run; it allocates only at construction. It is
// the RosenbrockSystem of the one-step integrators and the OdeSystem (N = n + 1, exact Jacobian,
// no roots) of the CVODE driver.
#pragma once

#include <vector>

#include "stabilis/linalg/dense.hpp"
#include "stabilis/model/tape.hpp"
#include "stabilis/sim/controller.hpp"
#include "stabilis/sim/internal/ode_system.hpp"
#include "stabilis/sim/rosenbrock.hpp"

namespace stabilis::sim::internal {

class LoopSystem final : public RosenbrockSystem, public OdeSystem {
 public:
  LoopSystem(const model::Tape& f, const model::Tape& jac, Controller& controller, int n, int m,
             const double* x_star);

  // N = n + 1 values each. Rhs returns false when a component is not finite.
  bool Rhs(const double* y, double* dy) override;
  // Row-major (n+1)×(n+1), in a buffer of this object valid until the next call.
  const double* JacobianRowMajor(const double* y);
  void Jacobian(const double* y, Eigen::MatrixXd& J) override;

  // OdeSystem: the same F and J (F does not depend on t within a segment).
  int dimension() const override { return n_ + 1; }
  bool Rhs(double, const double* y, double* dy) override { return Rhs(y, dy); }
  bool has_jacobian() const override { return true; }
  void Jacobian(double t, const double* y, double* J) override;

  Controller& controller() { return *controller_; }
  int n() const { return n_; }
  int m() const { return m_; }
  bool sampled() const { return sampled_; }
  const double* x_star() const { return x_star_; }

  // Held over the current segment: disturbances (null: none) and the sampled command.
  const double* d_u = nullptr;  // m
  const double* d_x = nullptr;  // n
  std::vector<double> u_held;   // m
  std::vector<double> u;        // m: the last command evaluated (the law's, before d_u)
  unsigned faults = 0;

 private:
  void Inputs(const double* x);

  const model::Tape* f_;
  const model::Tape* jac_;
  Controller* controller_;
  int n_, m_;
  bool sampled_;
  const double* x_star_;
  std::vector<double> in_, out_, work_f_, work_j_, dudx_, row_major_;
};

}  // namespace stabilis::sim::internal
