// One run of HomotopySimulator (homotopy_simulation.hpp): the switching rules 1-6 driven over
// the CVODE driver of the sim module (sim/internal/cvode_integrator.hpp) with the loop
// HomotopyLoop as its ODE. The run restarts the integration at every mode switch and at every
// start of a held state perturbation, with a stop time at the next known discontinuity (the end
// of a landing, of a hold, of the run), and records on the output grid.
#pragma once

#include <string>
#include <vector>

#include "stabilis/homotopy/homotopy_simulation.hpp"
#include "stabilis/homotopy/internal/homotopy_loop.hpp"
#include "stabilis/linalg/dense.hpp"
#include "stabilis/sim/internal/cvode_integrator.hpp"

namespace stabilis::homotopy::internal {

class HomotopyRun {
 public:
  // `o` is valid for the system (HomotopyRunOptions::IsValid); everything must outlive the run.
  // @throws std::runtime_error when SUNDIALS fails to set up.
  HomotopyRun(HomotopySystem* system, const model::Tape& plant, const Eigen::VectorXd& y_ref,
              const HomotopyRunOptions& o);
  // @throws PreconditionError when a perturbation returns the wrong number of values.
  HomotopyRunResult Execute();

 private:
  std::vector<double> InitialState() const;
  double OutputTime(long k) const;
  void Finish(HomotopyRunStatus status, const std::string& message);
  std::string StateText() const;
  bool Restart();
  void CaptureBefore();
  void SwitchTo(ControlMode to, const std::string& reason);
  bool AtRestOffTarget();
  void Record();
  void TryLanding(const char* why);
  void LeaveLambdaOne(const std::string& reason);
  void Arrive();
  void HandleRoots(const std::vector<int>& found);
  void StartHold();
  void Step();
  void OnOutputSample();
  void OnFailure(const sim::internal::AdvanceResult& advanced);
  void Conclude();

  const HomotopyRunOptions& o_;
  const SwitchingOptions& sw_;
  const Eigen::VectorXd& y_ref_;
  const int n_, m_, nz_, r_max_, n_xi_, N_, lambda_at_;
  HomotopyController controller_;
  HomotopyLoop d_;
  std::vector<double> state_;  // s = (x, z, Λ, ξ), integrated in place
  double* y_;
  sim::internal::CvodeIntegrator cvode_;
  HomotopyRunResult r_;

  double rest_window_, retry_delay_, landing_max_, target_tolerance_;
  double t_retry_;     // no landing attempt before this time
  int abandoned_ = 0;  // consecutive abandoned landings
  double t_ = 0, t_stop_;
  long out_k_ = 0, samples_;
  double lambda_mark_ = 0, t_mark_ = 0, t_rest_ = -1, min_det_;
  bool seeking_;  // in kHomotopy/kLanding toward λ = 1 (stall tests apply)
  bool done_ = false, have_status_ = false;
  Eigen::VectorXd before_;  // [u; w] just before an event, in the mode being left
  // Held state perturbation (ZOH on [k·hold, (k+1)·hold)): drawn at each hold start.
  long hold_k_ = 0;
  double hold_end_;
};

}  // namespace stabilis::homotopy::internal
