// The one CVODE driver of the library: SUNDIALS CVODE, BDF with Newton iteration and a dense
// direct solver (the system's exact Jacobian when it has one, else CVODE's difference
// quotients), for any OdeSystem, with its root functions. The state-feedback simulator
// (closed_loop.cpp, through SegmentIntegrator) and the continuous homotopy simulator
// (homotopy_simulation.cpp, which also uses Restart, SetStopTime and the roots) both run on it,
// so tolerances, the step budget, failure messages and statistics are handled here only.
//
// A discontinuity of F (a controller sample, a held disturbance, a mode switch) ends the BDF
// history: the caller restarts the integration there (CVodeReInit), with a stop time at the next
// known one so that CVODE does not step across it. CVODE's counters restart at zero with every
// CVodeReInit; the driver adds them up over the run.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "stabilis/sim/internal/ode_system.hpp"
#include "stabilis/sim/internal/segment_integrator.hpp"

namespace stabilis::sim::internal {

struct CvodeOptions {
  double rtol = 1e-8;  // relative tolerance
  // Absolute tolerance: one value for every component (CVodeSStolerances) or N values, one per
  // component (CVodeSVtolerances); > 0.
  std::vector<double> atol{1e-10};
  // Steps per AdvanceTo (CVODE's mxstep) and, checked at every restart, over the run.
  long max_steps = 1000000;
  std::string time_unit = "s";  // of t in the messages
};

class CvodeIntegrator final : public SegmentIntegrator {
 public:
  // Starts at t0 from y (N = system.dimension() values that outlive the integrator; CVODE writes
  // the solution into them), with the system's roots as they are now.
  // @throws PreconditionError when options.atol has neither 1 nor N values, std::runtime_error
  // when SUNDIALS fails to set up.
  CvodeIntegrator(OdeSystem& system, double* y, double t0, const CvodeOptions& options);
  ~CvodeIntegrator() override;
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  // The first call goes on from t0; a later one restarts at t with the last step size (at most
  // end − t) as the first step. Then the stop time is end.
  bool BeginSegment(double t, double end, std::string* message) override;
  // CVode in CV_NORMAL mode: kReached at tout or the stop time, kRoot at a zero of a root
  // function (before tout), kFailed with "CVODE stopped at t = … s: <CVODE's flag name>".
  AdvanceResult AdvanceTo(double tout) override;
  void AddStats(SimulationStats* stats) override;

  // Restarts at t from y (which may have jumped; F, num_roots and RootDirections may have
  // changed and are read again). first_step > 0: the first step tried; 0: CVODE estimates it.
  // False (with *message) when the run's step budget is spent.
  bool Restart(double t, double first_step, std::string* message);
  // CVODE does not step past end (the next known discontinuity of F).
  void SetStopTime(double end);
  // The size of the last step taken (0 before the first).
  double last_step() const;

 private:
  void SetRoots();
  void Accumulate();

  OdeSystem& system_;
  long max_steps_;
  std::string time_unit_;
  bool started_ = false;
  int num_roots_ = 0;
  double t_ = 0;                  // where y is
  SimulationStats stats_, last_;  // last_: CVODE's counters at the last Accumulate (since ReInit)
  struct Sundials;                // the SUNDIALS objects (cvode_integrator.cpp)
  std::unique_ptr<Sundials> sun_;
};

}  // namespace stabilis::sim::internal
