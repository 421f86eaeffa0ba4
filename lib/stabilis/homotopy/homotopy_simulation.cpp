#include "stabilis/homotopy/homotopy_simulation.hpp"

#include <fmt/core.h>

#include <cmath>

#include "stabilis/homotopy/internal/homotopy_run.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::homotopy {

const char* HomotopyRunStatusToString(HomotopyRunStatus status) {
  switch (status) {
    case HomotopyRunStatus::kArrived:
      return "arrived";
    case HomotopyRunStatus::kCompleted:
      return "completed";
    case HomotopyRunStatus::kNeverArrives:
      return "never_arrives";
    case HomotopyRunStatus::kReturnedToZero:
      return "returned_to_zero";
    case HomotopyRunStatus::kNotArrivedInTime:
      return "not_arrived_in_time";
    case HomotopyRunStatus::kSingularDecoupling:
      return "singular_decoupling";
    case HomotopyRunStatus::kRankDeficient:
      return "rank_deficient";
    case HomotopyRunStatus::kTooManySwitches:
      return "too_many_switches";
    case HomotopyRunStatus::kNonFinite:
      return "non_finite";
    case HomotopyRunStatus::kDiverged:
      return "diverged";
    case HomotopyRunStatus::kSolverFailure:
      return "solver_failure";
  }
  return "unknown";
}

bool SwitchingOptions::IsValid(std::string* error) const {
  auto bad = [&](const std::string& what) {
    if (error) *error = "SwitchingOptions: " + what;
    return false;
  };
  if (!(landing_band > 0 && landing_band < 1)) {
    return bad(fmt::format("landing_band = {} must be in (0, 1)", landing_band));
  }
  if (!(singular_conditioning > 0 && singular_conditioning < leave_conditioning &&
        leave_conditioning < enter_conditioning && enter_conditioning <= 1)) {
    return bad(fmt::format(
        "need 0 < singular_conditioning ({}) < leave_conditioning ({}) < enter_conditioning "
        "({}) <= 1",
        singular_conditioning, leave_conditioning, enter_conditioning));
  }
  if (!(u_margin > 0 && u_margin <= 1)) {
    return bad(fmt::format("u_margin = {} must be in (0, 1]", u_margin));
  }
  if (max_switches < 1) return bad(fmt::format("max_switches = {} must be >= 1", max_switches));
  if (!(landing_max_duration >= 0) || !(landing_retry_delay >= 0)) {
    return bad(fmt::format("landing_max_duration = {} and landing_retry_delay = {} must be >= 0",
                           landing_max_duration, landing_retry_delay));
  }
  return true;
}

bool HomotopyRunOptions::IsValid(int n, int m, int nz, int r_max, std::string* error) const {
  auto bad = [&](const std::string& what) {
    if (error) *error = "HomotopyRunOptions: " + what;
    return false;
  };
  std::string inner;
  if (!controller.IsValid(r_max, &inner)) return bad(inner);
  if (!switching.IsValid(&inner)) return bad(inner);
  if (x0.size() != n || !x0.allFinite()) {
    return bad(fmt::format("x0 has {} entries (n = {}) or is not finite", x0.size(), n));
  }
  if (z0.size() != 0 && (z0.size() != nz || !z0.allFinite())) {
    return bad(fmt::format("z0 has {} entries, expected 0 or {} finite ones", z0.size(), nz));
  }
  if (u_max.size() != 0 && (u_max.size() != m || !(u_max.minCoeff() > 0))) {
    return bad(
        fmt::format("u_max has {} entries, expected 0 or {} positive ones", u_max.size(), m));
  }
  if (!(t_final > 0) || !std::isfinite(t_final)) {
    return bad(fmt::format("t_final = {} must be > 0 and finite", t_final));
  }
  if (!(output_step > 0) || output_step > t_final || t_final / output_step > 1e7) {
    return bad(fmt::format("output_step = {} must be in (0, t_final] with at most 1e7 samples",
                           output_step));
  }
  if (!(rtol > 0 && rtol < 1) || !(atol > 0)) {
    return bad(fmt::format("rtol = {} must be in (0, 1) and atol = {} > 0", rtol, atol));
  }
  if (!(rest_window >= 0) || !(stall_window >= 0) || !(stall_progress > 0) || !(rest_rate >= 0)) {
    return bad(fmt::format(
        "rest_window = {} and stall_window = {} must be >= 0, stall_progress = {} > 0 and "
        "rest_rate = {} >= 0",
        rest_window, stall_window, stall_progress, rest_rate));
  }
  if (!(perturbation_hold >= 0) || (perturbation_hold > 0 && t_final / perturbation_hold > 1e7)) {
    return bad(fmt::format("perturbation_hold = {} must be >= 0 with at most 1e7 holds",
                           perturbation_hold));
  }
  if (max_steps < 1 || !(divergence_norm > 0)) {
    return bad("max_steps must be >= 1 and divergence_norm > 0");
  }
  return true;
}

std::string HomotopyRunResult::BriefReport(const std::string& time_unit) const {
  std::string text = fmt::format("{} at t = {:.6g} {}", HomotopyRunStatusToString(status), t_end, time_unit);
  if (arrived) text += fmt::format(", lambda = 1 at t = {:.6g} {}", t_arrival, time_unit);
  text += fmt::format(", max lambda {:.6g}, max |u| {:.6g}, {} mode switches, {} steps", lambda_max,
                      max_abs_u, events.size(), steps);
  if (!message.empty()) text += ": " + message;
  return text;
}

HomotopySimulator::HomotopySimulator(const AffineModel& model, const FeedbackLinearization& fl,
                                     const Eigen::VectorXd& y_ref)
    : system_(std::make_unique<HomotopySystem>(model, fl)), y_ref_(y_ref) {
  if (y_ref.size() != model.m()) {
    throw PreconditionError("HomotopySimulator: y_ref must have m entries");
  }
  std::vector<GiNaC::ex> outputs = model.f;
  outputs.insert(outputs.end(), model.g.entries.begin(), model.g.entries.end());
  outputs.insert(outputs.end(), model.h.begin(), model.h.end());
  plant_ = model::Tape::Compile(outputs, model.x);
}

HomotopyRunResult HomotopySimulator::Run(const HomotopyRunOptions& o) {
  std::string error;
  if (!o.IsValid(n(), m(), nz(), r_max(), &error)) throw PreconditionError("HomotopySimulator: " + error);
  return internal::HomotopyRun(system_.get(), plant_, y_ref_, o).Execute();
}

}  // namespace stabilis::homotopy
