// Rodas4 behind SegmentIntegrator: nothing to restart at a breakpoint; the step size proposed at
// the end of one segment is the first tried in the next.
#include <fmt/core.h>

#include <algorithm>

#include "stabilis/sim/internal/segment_integrator.hpp"

namespace stabilis::sim::internal {
RosenbrockOptions OneStepOptions(int n, const SimulationOptions& o) {
  RosenbrockOptions r;
  r.rtol = o.rtol;
  r.atol = Eigen::VectorXd::Constant(n + 1, o.atol);
  r.atol(n) = o.atol * std::max(1.0, o.t_final);  // q, as for CVODE
  r.max_steps = o.max_steps;
  return r;
}

namespace {

class RosenbrockIntegrator final : public SegmentIntegrator {
 public:
  RosenbrockIntegrator(LoopSystem& system, double* y, const SimulationOptions& o)
      : system_(system),
        y_(y),
        rodas_(system.n() + 1, OneStepOptions(system.n(), o)),
        time_unit_(o.time_unit) {}

  bool BeginSegment(double t, double, std::string*) override {
    t_ = t;
    return true;
  }

  AdvanceResult AdvanceTo(double tout) override {
    const Rodas4::Status status = rodas_.Integrate(system_, t_, tout, y_, &h_, &t_);
    AdvanceResult r;
    r.t = t_;
    if (status == Rodas4::Status::kOk) return r;
    r.status = AdvanceResult::Status::kFailed;
    r.message = fmt::format(
        "Rosenbrock (Rodas4) stopped at t = {:.6g} {}: {} (h = {:.3g} {} after {} steps)", t_,
        time_unit_, Rodas4::StatusToString(status), h_, time_unit_, rodas_.stats().steps);
    return r;
  }

  void AddStats(SimulationStats* stats) override {
    const RosenbrockStats& s = rodas_.stats();
    stats->steps += s.steps;
    stats->rhs_evaluations += s.rhs_evaluations;
    stats->jacobian_evaluations += s.jacobian_evaluations;
    stats->error_test_failures += s.rejected;
  }

 private:
  LoopSystem& system_;
  double* y_;
  Rodas4 rodas_;
  std::string time_unit_;
  double t_ = 0, h_ = 0;  // h_ ≤ 0: Rodas4 estimates the first step
};

}  // namespace

std::unique_ptr<SegmentIntegrator> MakeRosenbrockIntegrator(LoopSystem& system, double* y,
                                                            const SimulationOptions& o) {
  return std::make_unique<RosenbrockIntegrator>(system, y, o);
}

}  // namespace stabilis::sim::internal
