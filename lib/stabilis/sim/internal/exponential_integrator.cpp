// ExponentialRK4 behind SegmentIntegrator: nothing to restart at a breakpoint; the step size
// proposed at the end of one segment is the first tried in the next, and the linear part L
// with its φ-matrices carries over until a step fails with it.
//
// The method integrates x alone; q = ∫‖x − x*‖² (y[n]) is its squared-deviation integral, exact
// along the step's linear flow (exponential.hpp), not the stages' quadrature of q̇.
#include <fmt/core.h>

#include <algorithm>
#include <vector>

#include "stabilis/sim/exponential.hpp"
#include "stabilis/sim/internal/segment_integrator.hpp"

namespace stabilis::sim::internal {
namespace {

// The loop's x-part: F and J without the q row and column.
class StateOnly final : public RosenbrockSystem {
 public:
  explicit StateOnly(LoopSystem& loop)
      : loop_(loop), n_(loop.n()), dy_(loop.n() + 1), y_(loop.n() + 1, 0.0) {}
  bool Rhs(const double* x, double* dx) override {
    std::copy(x, x + n_, y_.begin());
    const bool finite = loop_.Rhs(y_.data(), dy_.data());
    std::copy(dy_.begin(), dy_.begin() + n_, dx);
    return finite;
  }
  void Jacobian(const double* x, Eigen::MatrixXd& J) override {
    std::copy(x, x + n_, y_.begin());
    const double* row_major = loop_.JacobianRowMajor(y_.data());
    for (int i = 0; i < n_; ++i)
      for (int k = 0; k < n_; ++k) J(i, k) = row_major[static_cast<size_t>(i) * (n_ + 1) + k];
  }

 private:
  LoopSystem& loop_;
  int n_;
  std::vector<double> dy_, y_;
};

RosenbrockOptions StateOptions(int n, const SimulationOptions& o) {
  RosenbrockOptions r = OneStepOptions(n, o);
  r.atol.conservativeResize(n);
  return r;
}

class ExponentialIntegrator final : public SegmentIntegrator {
 public:
  ExponentialIntegrator(LoopSystem& system, double* y, const SimulationOptions& o)
      : system_(system),
        n_(system.n()),
        y_(y),
        method_(system.n(), StateOptions(system.n(), o)),
        time_unit_(o.time_unit) {
    const int n = n_;
    method_.IntegrateSquaredDeviation(Eigen::Map<const Eigen::VectorXd>(system.x_star(), n),
                                      OneStepOptions(n, o).atol(n));
    q0_ = y[n];
  }

  bool BeginSegment(double t, double, std::string*) override {
    t_ = t;
    return true;
  }

  AdvanceResult AdvanceTo(double tout) override {
    const ExponentialRK4::Status status = method_.Integrate(system_, t_, tout, y_, &h_, &t_);
    y_[n_] = q0_ + method_.squared_deviation();
    AdvanceResult r;
    r.t = t_;
    if (status == ExponentialRK4::Status::kOk) return r;
    r.status = AdvanceResult::Status::kFailed;
    r.message = fmt::format(
        "exponential integrator (ExpRK4) stopped at t = {:.6g} {}: {} (h = {:.3g} {} after {} "
        "steps)",
        t_, time_unit_, ExponentialRK4::StatusToString(status), h_, time_unit_,
        method_.stats().steps);
    return r;
  }

  void AddStats(SimulationStats* stats) override {
    const ExponentialStats& s = method_.stats();
    stats->steps += s.steps;
    stats->rhs_evaluations += s.rhs_evaluations;
    stats->jacobian_evaluations += s.jacobian_evaluations;
    stats->error_test_failures += s.rejected;
  }

 private:
  StateOnly system_;
  int n_;
  double* y_;
  ExponentialRK4 method_;
  std::string time_unit_;
  double q0_ = 0;
  double t_ = 0, h_ = 0;  // h_ ≤ 0: the first step is the whole first interval
};

}  // namespace

std::unique_ptr<SegmentIntegrator> MakeExponentialIntegrator(LoopSystem& system, double* y,
                                                             const SimulationOptions& o) {
  return std::make_unique<ExponentialIntegrator>(system, y, o);
}

}  // namespace stabilis::sim::internal
