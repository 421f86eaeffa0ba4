// The integrators of the closed loop behind one interface (closed_loop.hpp): the driver
// walks the breakpoints (controller samples, disturbance holds) and the output grid, and asks
// the integrator to advance the augmented state y (n + 1 values, owned by the driver) to each
// stop.
//
//   CvodeIntegrator       SUNDIALS CVODE BDF (cvode_integrator.hpp); restarts (CVodeReInit) at
//                         every breakpoint. Integrates any OdeSystem and reports its roots; the
//                         homotopy simulator drives its mode switches through it as well.
//   RosenbrockIntegrator  Rodas4 (rosenbrock.hpp); keeps its step size across breakpoints.
//   ExponentialIntegrator ExponentialRK4 (exponential.hpp); keeps its step size and its linear
//                         part (L and the φ-matrices) across breakpoints.
// The one-step integrators take the LoopSystem itself and have no root finding: AdvanceTo never
// returns kRoot from them.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "stabilis/sim/closed_loop.hpp"
#include "stabilis/sim/internal/loop_system.hpp"

namespace stabilis::sim::internal {

// What AdvanceTo did.
struct AdvanceResult {
  enum class Status {
    kReached,  // y is at tout (or at the end of the segment)
    kRoot,     // some root function vanished at t < tout: `roots` says which
    kFailed,   // the integration cannot go on: `message` says where and why
  };
  Status status = Status::kReached;
  double t = 0;            // where y is
  std::vector<int> roots;  // kRoot: one flag per root function, ≠ 0 for those that vanished at t
                           // (+1 where g_i rose through 0, −1 where it fell; CVodeGetRootInfo)
  std::string message;     // kFailed
  bool failed() const { return status == Status::kFailed; }
};

class SegmentIntegrator {
 public:
  virtual ~SegmentIntegrator() = default;
  // A segment [t, end] on which F is smooth starts (y holds the state at t). False (with
  // *message) when the run cannot go on, e.g. the step budget is spent.
  virtual bool BeginSegment(double t, double end, std::string* message) = 0;
  // Advances y toward tout ≤ end of the current segment.
  virtual AdvanceResult AdvanceTo(double tout) = 0;
  // Adds the counters so far to *stats (call once, at the end of the run).
  virtual void AddStats(SimulationStats* stats) = 0;
};

// y: n + 1 values that outlive the integrator. @throws std::runtime_error when SUNDIALS fails
// to set up.
std::unique_ptr<SegmentIntegrator> MakeCvodeIntegrator(LoopSystem& system, double* y,
                                                       const SimulationOptions& o);
std::unique_ptr<SegmentIntegrator> MakeRosenbrockIntegrator(LoopSystem& system, double* y,
                                                            const SimulationOptions& o);
std::unique_ptr<SegmentIntegrator> MakeExponentialIntegrator(LoopSystem& system, double* y,
                                                             const SimulationOptions& o);
// The one-step integrators' tolerances for y = (x, q): atol for x, atol·max(1, T) for q (as
// CVODE's), the run's step budget.
RosenbrockOptions OneStepOptions(int n, const SimulationOptions& o);

}  // namespace stabilis::sim::internal
