#include "stabilis/homotopy/internal/homotopy_run.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "stabilis/model/error.hpp"

namespace stabilis::homotopy::internal {
namespace {

constexpr double kHomotopyRunInf = std::numeric_limits<double>::infinity();

sim::internal::CvodeOptions HomotopyRunCvodeOptions(const HomotopyRunOptions& o) {
  sim::internal::CvodeOptions c;
  c.rtol = o.rtol;
  c.atol = {o.atol};  // every component
  c.max_steps = o.max_steps;
  return c;
}

}  // namespace

HomotopyRun::HomotopyRun(HomotopySystem* system, const model::Tape& plant,
                         const Eigen::VectorXd& y_ref, const HomotopyRunOptions& o)
    : o_(o),
      sw_(o.switching),
      y_ref_(y_ref),
      n_(system->n()),
      m_(system->m()),
      nz_(system->nz()),
      r_max_(system->r_max()),
      n_xi_(o.controller.outer_integral_gain > 0 ? m_ : 0),
      N_(n_ + nz_ + r_max_ + n_xi_),
      lambda_at_(n_ + nz_),
      controller_(system, o.controller),
      d_(controller_, plant, o, n_xi_),
      state_(InitialState()),
      y_(state_.data()),
      cvode_(d_, y_, 0.0, HomotopyRunCvodeOptions(o)),
      rest_window_(o.rest_window > 0 ? o.rest_window : 10 / o.controller.alpha),
      retry_delay_(sw_.landing_retry_delay > 0 ? sw_.landing_retry_delay : 1 / o.controller.alpha),
      landing_max_(sw_.landing_max_duration > 0 ? sw_.landing_max_duration
                                                : 1 / o.controller.alpha),
      target_tolerance_(1e-6 * std::max(1.0, y_ref.lpNorm<Eigen::Infinity>())),
      t_retry_(-kHomotopyRunInf),
      t_stop_(o.t_final),
      samples_(static_cast<long>(std::floor(o.t_final / o.output_step * (1 + 1e-12))) + 1),
      min_det_(kHomotopyRunInf),
      seeking_(!d_.plain_only),
      hold_end_(kHomotopyRunInf) {}

std::vector<double> HomotopyRun::InitialState() const {
  std::vector<double> s(static_cast<size_t>(N_), 0.0);
  for (int k = 0; k < n_; ++k) s[static_cast<size_t>(k)] = o_.x0(k);
  for (int k = 0; k < o_.z0.size(); ++k) s[static_cast<size_t>(n_ + k)] = o_.z0(k);
  if (d_.plain_only) s[static_cast<size_t>(lambda_at_)] = 1;  // λ ≡ 1 from the start
  return s;
}

double HomotopyRun::OutputTime(long k) const {
  return k + 1 >= samples_ ? o_.t_final : static_cast<double>(k) * o_.output_step;
}

void HomotopyRun::Finish(HomotopyRunStatus status, const std::string& message) {
  r_.status = status;
  r_.message = message;
  have_status_ = done_ = true;
}

std::string HomotopyRun::StateText() const {
  std::string text = "x = (";
  for (int k = 0; k < n_; ++k) text += fmt::format("{}{:.9g}", k ? ", " : "", y_[k]);
  return text + fmt::format("), lambda = {:.9g}", y_[lambda_at_]);
}

bool HomotopyRun::Restart() {
  std::string message;
  if (!cvode_.Restart(t_, 0.0, &message)) {  // 0: CVODE estimates the first step after the jump
    Finish(HomotopyRunStatus::kSolverFailure, fmt::format("CVODE: {} ({})", message, StateText()));
    return false;
  }
  ++r_.restarts;
  return true;
}

void HomotopyRun::CaptureBefore() {
  d_.EvaluateAt(t_, y_, d_.mode);
  before_ = d_.eval.control;
}

void HomotopyRun::SwitchTo(ControlMode to, const std::string& reason) {
  SwitchEvent event{t_, d_.mode, to, reason, std::nan("")};
  d_.mode = to;
  d_.EvaluateAt(t_, y_, to);
  if (before_.size() == d_.eval.control.size()) {
    event.control_jump = (d_.eval.control - before_).lpNorm<Eigen::Infinity>();
  }
  r_.events.push_back(event);
  if (static_cast<int>(r_.events.size()) > sw_.max_switches) {
    Finish(HomotopyRunStatus::kTooManySwitches,
           fmt::format("more than {} mode switches by t = {:.6g} {}", sw_.max_switches, t_, o_.time_unit));
    return;
  }
  if (!Restart()) return;  // the new mode's roots are read there
  t_mark_ = t_;
  lambda_mark_ = y_[lambda_at_];
  t_rest_ = -1;
}

// Rule 6, second test: is the plant at rest away from the set point (uses d_.eval)?
bool HomotopyRun::AtRestOffTarget() {
  if (d_.eval.status != ControlStatus::kOk) return false;
  d_.EvaluatePlant(y_);
  double rate = 0, size = 1, off = 0;
  for (int k = 0; k < n_; ++k) {
    rate = std::max(rate, std::fabs(d_.PlantDerivative(k, d_.eval.control)));
    size = std::max(size, std::fabs(y_[k]));
  }
  const auto h = d_.PlantOutput();
  for (int j = 0; j < m_; ++j) off = std::max(off, std::fabs(h(j)));
  return rate <= o_.rest_rate * size && off > target_tolerance_;
}

void HomotopyRun::Record() {
  d_.EvaluateAt(t_, y_, d_.mode);
  const ControlEvaluation& e = d_.eval;
  if (e.status == ControlStatus::kOk) {
    for (int i = 0; i < m_; ++i) r_.max_abs_u = std::max(r_.max_abs_u, std::fabs(e.control(i)));
    const double ratio = d_.URatio();
    r_.max_u_ratio = std::max(r_.max_u_ratio, ratio);
    if (ratio > 1 && r_.t_u_max_exceeded < 0) r_.t_u_max_exceeded = t_;
    r_.max_law_residual = std::max(r_.max_law_residual, e.law_residual);
  }
  if (e.kernel.status == KernelStatus::kOk) min_det_ = std::min(min_det_, e.det_oriented);
  r_.lambda_max = std::max(r_.lambda_max, y_[lambda_at_]);
  if (!o_.record) return;
  HomotopySample sample;
  sample.t = t_;
  sample.mode = d_.mode;
  sample.x = Eigen::Map<const Eigen::VectorXd>(y_, n_);  // the plant's, not the measured x
  sample.z = d_.z;
  sample.Lambda = d_.L;
  if (n_xi_ > 0) sample.xi = Eigen::Map<const Eigen::VectorXd>(y_ + lambda_at_ + r_max_, n_xi_);
  d_.EvaluatePlant(y_);
  sample.y = d_.PlantOutput() + y_ref_;
  if (o_.output_perturbation) sample.dy = d_.dy;
  sample.control = e;
  r_.samples.push_back(std::move(sample));
}

// Rule 2: the landing, if λ is in the band, moving toward 1, and the square law is admissible.
void HomotopyRun::TryLanding(const char* why) {
  if (d_.mode != ControlMode::kHomotopy || d_.plain_only || t_ < t_retry_) return;
  if (std::fabs(1 - y_[lambda_at_]) > sw_.landing_band * (1 + 1e-9)) return;
  d_.EvaluatePlainAt(t_, y_);
  if (d_.plain.conditioning < sw_.enter_conditioning || d_.URatio(d_.plain) > sw_.u_margin) return;
  d_.EvaluateAt(t_, y_, ControlMode::kHomotopy);
  if (d_.eval.status != ControlStatus::kOk || d_.eval.conditioning < sw_.enter_conditioning) return;
  LandingProfile profile = LandingProfile::Plan(d_.L, d_.eval.w(), landing_max_);
  if (!profile.ok()) return;
  before_ = d_.eval.control;
  d_.landing = profile;
  d_.t_landing = t_;
  SwitchTo(ControlMode::kLanding,
           fmt::format("{}: landing over {:.6g} {}", why, profile.duration(), o_.time_unit));
}

// Rule 4: back to the homotopy law from λ = 1, restarting it (or continuing past λ = 1).
void HomotopyRun::LeaveLambdaOne(const std::string& reason) {
  seeking_ = true;
  if (sw_.reentry == ReentryRule::kRestart) {
    for (int k = n_; k < N_; ++k)
      y_[k] = 0;  // z = 0, Λ = 0 (and ξ = 0): Theorem 1 from the current x
    ++r_.restarts_at_zero;
    SwitchTo(ControlMode::kHomotopy, reason + "; homotopy restarted at lambda = 0, z = 0");
  } else {
    SwitchTo(ControlMode::kHomotopy, reason + "; homotopy continued from lambda = 1");
  }
}

// Rule 3: the end of the landing.
void HomotopyRun::Arrive() {
  CaptureBefore();
  double snap = std::fabs(y_[lambda_at_] - 1);
  for (int l = 1; l < r_max_; ++l) snap = std::max(snap, std::fabs(y_[lambda_at_ + l]));
  r_.landing_snap = std::max(r_.landing_snap, snap);
  y_[lambda_at_] = 1;
  for (int l = 1; l < r_max_; ++l) y_[lambda_at_ + l] = 0;
  if (!r_.arrived) {
    r_.arrived = true;
    r_.t_arrival = t_;
    if (o_.stop_after_arrival >= 0) t_stop_ = std::min(o_.t_final, t_ + o_.stop_after_arrival);
  }
  ++r_.arrivals;
  seeking_ = false;
  abandoned_ = 0;
  d_.EvaluateAt(t_, y_, ControlMode::kPlain);
  const bool admissible = d_.eval.status == ControlStatus::kOk &&
                          d_.eval.conditioning >= sw_.leave_conditioning && d_.URatio() <= 1;
  if (admissible) {
    SwitchTo(ControlMode::kPlain, "lambda = 1: plain feedback linearization");
  } else {
    LeaveLambdaOne("lambda = 1 but plain feedback linearization is not admissible");
  }
}

// found: the root flags of the current mode (HomotopyLoop's root functions).
void HomotopyRun::HandleRoots(const std::vector<int>& found) {
  if (d_.mode == ControlMode::kHomotopy) {
    if (found[0] != 0) {
      Finish(HomotopyRunStatus::kReturnedToZero,
             fmt::format("lambda fell back to 0 at t = {:.6g} {} ({})", t_, o_.time_unit, StateText()));
    } else {
      TryLanding("lambda entered the landing band");
    }
    return;
  }
  CaptureBefore();
  std::string reason;
  if (found[0] != 0) {
    reason = fmt::format("c(A_u) = {:.3g} fell below {:.3g}", d_.eval.conditioning,
                         d_.plain_only ? sw_.singular_conditioning : sw_.leave_conditioning);
  } else {
    for (int i = 0; i < m_; ++i) {
      if (found[static_cast<size_t>(1 + i)] != 0)
        reason = fmt::format("|u_{}| of the plain law reached u_max", i + 1);
    }
  }
  if (d_.plain_only) {
    Finish(HomotopyRunStatus::kSingularDecoupling,
           fmt::format("plain feedback linearization fails at t = {:.9g} {}, {}: {}", t_, o_.time_unit,
                       StateText(), reason));
    return;
  }
  if (d_.mode == ControlMode::kPlain) {
    LeaveLambdaOne(reason);
  } else {
    t_retry_ = t_ + retry_delay_ * std::pow(2.0, std::min(abandoned_++, 12));
    SwitchTo(ControlMode::kHomotopy, "landing abandoned: " + reason);
  }
}

void HomotopyRun::StartHold() {
  const double hold = o_.perturbation_hold;
  if (!(hold > 0) || !o_.state_perturbation) return;
  d_.dx = o_.state_perturbation(static_cast<double>(hold_k_) * hold);
  ++hold_k_;
  hold_end_ = static_cast<double>(hold_k_) * hold;
}

void HomotopyRun::OnFailure(const sim::internal::AdvanceResult& advanced) {
  const HomotopyRunStatus status =
      d_.last_failure == ControlStatus::kRankDeficient ? HomotopyRunStatus::kRankDeficient
      : d_.last_failure == ControlStatus::kNonFinite   ? HomotopyRunStatus::kNonFinite
                                                       : HomotopyRunStatus::kSolverFailure;
  Finish(status, fmt::format("{} ({}); last control status {}", advanced.message, StateText(),
                             ControlStatusToString(d_.last_failure)));
}

// Rule 6 and the landing attempt at an output sample.
void HomotopyRun::OnOutputSample() {
  if (d_.mode == ControlMode::kHomotopy && seeking_) {
    if (y_[lambda_at_] > lambda_mark_ + o_.stall_progress) {
      lambda_mark_ = y_[lambda_at_];
      t_mark_ = t_;
    } else if (o_.stall_window > 0 && t_ - t_mark_ > o_.stall_window) {
      Finish(HomotopyRunStatus::kNeverArrives,
             fmt::format("lambda stalled: max lambda {:.6g} did not grow by {:g} in {:.6g} {} (t = "
                         "{:.6g} {}, {})",
                         r_.lambda_max, o_.stall_progress, o_.stall_window, o_.time_unit, t_, o_.time_unit,
                         StateText()));
      return;
    }
    if (!AtRestOffTarget()) {
      t_rest_ = -1;
    } else if (t_rest_ < 0) {
      t_rest_ = t_;
    } else if (t_ - t_rest_ >= rest_window_) {
      Finish(HomotopyRunStatus::kNeverArrives,
             fmt::format(
                 "the plant is at rest away from the set point since t = {:.6g} {} while lambda < 1 "
                 "(t = {:.6g} {}, {}): the drift balances alpha tau",
                 t_rest_, o_.time_unit, t_, o_.time_unit, StateText()));
      return;
    }
  }
  TryLanding("lambda in the landing band");
}

// One advance: to the next output time, root, or the end of the segment (landing, hold, run).
void HomotopyRun::Step() {
  const double landing_end =
      d_.mode == ControlMode::kLanding ? d_.t_landing + d_.landing.duration() : kHomotopyRunInf;
  const double seg_stop = std::min({t_stop_, landing_end, hold_end_});
  cvode_.SetStopTime(seg_stop);
  const double tout = out_k_ < samples_ ? std::min(OutputTime(out_k_), seg_stop) : seg_stop;
  d_.last_failure = ControlStatus::kOk;
  const sim::internal::AdvanceResult advanced = cvode_.AdvanceTo(tout);
  t_ = advanced.t;
  if (advanced.failed()) {
    OnFailure(advanced);
    return;
  }
  double norm = 0;
  for (int k = 0; k < n_; ++k) norm = std::max(norm, std::fabs(y_[k]));
  if (!(norm <= o_.divergence_norm)) {
    Finish(HomotopyRunStatus::kDiverged,
           fmt::format("max |x_i| > {:g} at t = {:.6g} {}", o_.divergence_norm, t_, o_.time_unit));
    return;
  }
  if (advanced.status == sim::internal::AdvanceResult::Status::kRoot) {
    ++r_.root_returns;
    HandleRoots(advanced.roots);
    return;
  }
  if (out_k_ < samples_ && t_ >= OutputTime(out_k_) - 1e-12 * o_.t_final) {
    Record();
    ++out_k_;
    OnOutputSample();
    if (done_) return;
  }
  if (t_ >= seg_stop) {  // CVODE returns exactly the stop time there
    const bool new_hold = seg_stop == hold_end_;
    if (new_hold) StartHold();
    if (seg_stop == t_stop_) {
      done_ = true;
    } else if (seg_stop == landing_end) {
      Arrive();
    } else if (new_hold) {
      Restart();  // the held perturbation jumps: restart the integration here
    }
  }
}

void HomotopyRun::Conclude() {
  sim::SimulationStats stats;
  cvode_.AddStats(&stats);
  r_.steps = stats.steps;
  r_.rhs_evaluations = stats.rhs_evaluations;
  if (!have_status_) {
    // kArrived only when the run ends at λ ≡ 1; a run that left λ = 1 (rule 4) and has not
    // landed again has not arrived at its end.
    r_.status = d_.plain_only ? HomotopyRunStatus::kCompleted
                : !seeking_   ? HomotopyRunStatus::kArrived
                              : HomotopyRunStatus::kNotArrivedInTime;
    r_.message =
        !seeking_ ? "reached the end of the run"
                  : fmt::format("lambda = {:.6g} != 1 at the end of the run{}", y_[lambda_at_],
                                r_.arrived ? " (it left lambda = 1 and did not land again)" : "");
  }
  if (o_.record && (r_.samples.empty() || r_.samples.back().t < t_)) Record();
  r_.min_det_oriented = std::isfinite(min_det_) ? min_det_ : std::nan("");
  r_.t_end = t_;
  r_.x_end = Eigen::Map<const Eigen::VectorXd>(y_, n_);
  r_.Lambda_end = Eigen::Map<const Eigen::VectorXd>(y_ + lambda_at_, r_max_);
  d_.EvaluatePlant(y_);
  r_.y_end = d_.PlantOutput() + y_ref_;
}

HomotopyRunResult HomotopyRun::Execute() {
  if (o_.state_perturbation && !(o_.perturbation_hold > 0)) d_.dx = o_.state_perturbation(0.0);
  StartHold();
  if (o_.state_perturbation && d_.dx.size() != n_) {
    throw PreconditionError("HomotopySimulator: state_perturbation must return n values");
  }
  if (o_.output_perturbation && o_.output_perturbation(0.0).size() != m_) {
    throw PreconditionError("HomotopySimulator: output_perturbation must return m values");
  }
  Record();
  ++out_k_;
  try {
    while (!done_) Step();
  } catch (const std::runtime_error& e) {  // SUNDIALS refused a call
    if (!have_status_) Finish(HomotopyRunStatus::kSolverFailure, e.what());
  }
  Conclude();
  return std::move(r_);
}

}  // namespace stabilis::homotopy::internal
