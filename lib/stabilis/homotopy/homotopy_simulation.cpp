#include "stabilis/homotopy/homotopy_simulation.hpp"

#include "stabilis/model/error.hpp"

#include <cvode/cvode.h>
#include <fmt/core.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace stabilis::homotopy {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// What the CVODE callbacks see.
struct Loop {
  HomotopyController* controller = nullptr;
  const model::Tape* plant = nullptr;
  const HomotopyRunOptions* options = nullptr;
  int n = 0, m = 0, nz = 0, r_max = 0;
  int n_xi = 0;  // m with a PI outer loop (ξ after Λ in the state), else 0
  bool plain_only = false;
  ControlMode mode = ControlMode::kHomotopy;
  LandingProfile landing;
  double t_landing = 0;
  Eigen::VectorXd x, z, L, xi, dy, dx, u_max, z_dot, L_dot;  // dx: held state perturbation
  std::vector<double> plant_out;                         // f (n), g (n×m row-major), h (m)
  std::vector<double> plant_work;
  ControlEvaluation eval;
  ControlStatus last_failure = ControlStatus::kOk;  // from the right-hand side, since last reset

  void EvaluateAt(double t, const double* s, ControlMode at_mode) {
    x = Eigen::Map<const Eigen::VectorXd>(s, n);
    if (options->state_perturbation) {  // the controller measures x + n(t)
      if (options->perturbation_hold <= 0) dx = options->state_perturbation(t);
      x += dx;
    }
    z = Eigen::Map<const Eigen::VectorXd>(s + n, nz);
    L = Eigen::Map<const Eigen::VectorXd>(s + n + nz, r_max);
    if (n_xi > 0) xi = Eigen::Map<const Eigen::VectorXd>(s + n + nz + r_max, n_xi);
    const bool perturbed = static_cast<bool>(options->output_perturbation);
    if (perturbed) dy = options->output_perturbation(t);
    controller->Evaluate(t, x, z, L, at_mode, &landing, t_landing, perturbed ? &dy : nullptr,
                         &eval, n_xi > 0 ? &xi : nullptr);
  }
  // Largest |u_i| / u_max_i of an evaluation (0 without bounds, +inf for a failed one).
  double URatio(const ControlEvaluation& e) const {
    if (e.status != ControlStatus::kOk) return kInf;
    double ratio = 0;
    for (int i = 0; i < m; ++i) {
      if (std::isfinite(u_max(i))) ratio = std::max(ratio, std::fabs(e.control(i)) / u_max(i));
    }
    return ratio;
  }
  double URatio() const { return URatio(eval); }
  // The plain law (5) at the plant state of s, i.e. with Λ = (1, 0, …, 0), into `plain`: what
  // the controller would command at λ = 1 (the quantity u_max bounds, rules 2-4).
  void EvaluatePlainAt(double t, const double* s) {
    s_plain.assign(s, s + n + nz + r_max + n_xi);
    s_plain[static_cast<size_t>(n + nz)] = 1;
    for (int l = 1; l < r_max; ++l) s_plain[static_cast<size_t>(n + nz + l)] = 0;
    ControlEvaluation keep = eval;
    EvaluateAt(t, s_plain.data(), ControlMode::kPlain);
    std::swap(plain, eval);
    eval = std::move(keep);
  }
  std::vector<double> s_plain;
  ControlEvaluation plain;
};

int Rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user) {
  auto& d = *static_cast<Loop*>(user);
  const double* s = N_VGetArrayPointer(y);
  double* ds = N_VGetArrayPointer(ydot);
  d.EvaluateAt(t, s, d.mode);
  if (d.eval.status != ControlStatus::kOk) {
    d.last_failure = d.eval.status;
    return 1;  // recoverable: CVODE retries with a smaller step
  }
  d.plant->Evaluate(s, d.plant_out.data(), d.plant_work.data());
  const int n = d.n, m = d.m;
  for (int k = 0; k < n; ++k) {
    double xdot = d.plant_out[static_cast<size_t>(k)];
    for (int i = 0; i < m; ++i) {
      xdot += d.plant_out[static_cast<size_t>(n + k * m + i)] * d.eval.control(i);
    }
    ds[k] = xdot;
  }
  d.controller->system().ControllerDerivative(d.z, d.L, d.eval.control, &d.z_dot, &d.L_dot);
  if (d.mode == ControlMode::kPlain) d.L_dot.setZero();  // λ ≡ 1, derivatives 0
  for (int k = 0; k < d.nz; ++k) ds[n + k] = d.z_dot(k);
  for (int l = 0; l < d.r_max; ++l) ds[n + d.nz + l] = d.L_dot(l);
  const HomotopySystem& hs = d.controller->system();
  for (int j = 0; j < d.n_xi; ++j) ds[n + d.nz + d.r_max + j] = d.eval.H(hs.z_index(j, 0));  // ξ' = H^(0)
  for (int k = 0; k < n + d.nz + d.r_max + d.n_xi; ++k) {
    if (!std::isfinite(ds[k])) {
      d.last_failure = ControlStatus::kNonFinite;
      return 1;
    }
  }
  return 0;
}

// Root functions by mode (all roots are looked for in one direction, see NumRoots):
//   kHomotopy         λ (↓: back at 0),  λ − (1 − δ) (↑),  λ − (1 + δ) (↓): the landing band
//   kLanding, kPlain  c(A_u) − threshold (↓),  u_max_i − |u_i| (↓) for each bounded input
int Roots(sunrealtype t, N_Vector y, sunrealtype* g, void* user) {
  auto& d = *static_cast<Loop*>(user);
  const double* s = N_VGetArrayPointer(y);
  const SwitchingOptions& sw = d.options->switching;
  if (d.mode == ControlMode::kHomotopy) {
    const double lambda = s[d.n + d.nz];
    g[0] = lambda;
    g[1] = lambda - (1 - sw.landing_band);
    g[2] = lambda - (1 + sw.landing_band);
    return 0;
  }
  d.EvaluateAt(t, s, d.mode);
  const double threshold = d.plain_only ? sw.singular_conditioning : sw.leave_conditioning;
  g[0] = d.eval.conditioning - threshold;
  if (d.mode == ControlMode::kLanding) d.EvaluatePlainAt(t, s);
  const ControlEvaluation& plain = d.mode == ControlMode::kLanding ? d.plain : d.eval;
  for (int i = 0; i < d.m; ++i) {
    const double u = plain.control(i);
    g[1 + i] = d.plain_only || !std::isfinite(d.u_max(i)) ? 1.0
               : std::isfinite(u)                         ? d.u_max(i) - std::fabs(u)
                                                          : -1.0;
  }
  return 0;
}

int NumRoots(ControlMode mode, int m) { return mode == ControlMode::kHomotopy ? 3 : 1 + m; }

// RAII for the SUNDIALS objects of one run.
struct Cvode {
  SUNContext ctx = nullptr;
  N_Vector y = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  void* mem = nullptr;
  ~Cvode() {
    if (mem) CVodeFree(&mem);
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }
};

void Check(int flag, const char* what) {
  if (flag < 0) {
    throw std::runtime_error(
        fmt::format("CVODE {} failed: {}", what, CVodeGetReturnFlagName(flag)));
  }
}

}  // namespace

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

std::string HomotopyRunResult::BriefReport() const {
  std::string text = fmt::format("{} at t = {:.6g} s", HomotopyRunStatusToString(status), t_end);
  if (arrived) text += fmt::format(", lambda = 1 at t = {:.6g} s", t_arrival);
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
  const int n = this->n(), m = this->m(), nz = this->nz(), r_max = this->r_max();
  const int n_xi = o.controller.outer_integral_gain > 0 ? m : 0;
  const int N = n + nz + r_max + n_xi;
  std::string error;
  if (!o.IsValid(n, m, nz, r_max, &error))
    throw PreconditionError("HomotopySimulator: " + error);
  HomotopyController controller(system_.get(), o.controller);
  const SwitchingOptions& sw = o.switching;

  Loop d;
  d.controller = &controller;
  d.plant = &plant_;
  d.options = &o;
  d.n = n;
  d.m = m;
  d.nz = nz;
  d.r_max = r_max;
  d.n_xi = n_xi;
  d.plain_only = o.start_mode == ControlMode::kPlain;
  d.mode = d.plain_only ? ControlMode::kPlain : ControlMode::kHomotopy;
  d.u_max = o.u_max.size() == m ? o.u_max : Eigen::VectorXd::Constant(m, kInf);
  d.plant_out.assign(plant_.num_outputs(), 0.0);
  d.plant_work.assign(plant_.workspace_size(), 0.0);

  HomotopyRunResult r;
  Cvode cv;
  Check(SUNContext_Create(nullptr, &cv.ctx), "context");
  cv.y = N_VNew_Serial(N, cv.ctx);
  double* y = N_VGetArrayPointer(cv.y);
  for (int k = 0; k < N; ++k) y[k] = 0;
  for (int k = 0; k < n; ++k) y[k] = o.x0(k);
  for (int k = 0; k < o.z0.size(); ++k) y[n + k] = o.z0(k);
  if (d.plain_only) y[n + nz] = 1;  // λ ≡ 1 from the start
  const int lambda_at = n + nz;

  cv.mem = CVodeCreate(CV_BDF, cv.ctx);
  if (!cv.mem) throw std::runtime_error("CVodeCreate failed");
  Check(CVodeInit(cv.mem, Rhs, 0.0, cv.y), "init");
  Check(CVodeSStolerances(cv.mem, o.rtol, o.atol), "tolerances");
  Check(CVodeSetUserData(cv.mem, &d), "user data");
  cv.A = SUNDenseMatrix(N, N, cv.ctx);
  cv.LS = SUNLinSol_Dense(cv.y, cv.A, cv.ctx);
  Check(CVodeSetLinearSolver(cv.mem, cv.LS, cv.A), "linear solver");  // DQ Jacobian
  Check(CVodeSetMaxNumSteps(cv.mem, o.max_steps), "max steps");
  auto set_roots = [&] {
    const int count = NumRoots(d.mode, m);
    Check(CVodeRootInit(cv.mem, count, Roots), "root init");
    std::vector<int> direction(static_cast<size_t>(count), -1);
    if (d.mode == ControlMode::kHomotopy) direction[1] = +1;
    Check(CVodeSetRootDirection(cv.mem, direction.data()), "root direction");
  };
  set_roots();

  const double rest_window = o.rest_window > 0 ? o.rest_window : 10 / o.controller.alpha;
  const double retry_delay =
      sw.landing_retry_delay > 0 ? sw.landing_retry_delay : 1 / o.controller.alpha;
  double t_retry = -kInf;  // no landing attempt before this time
  int abandoned = 0;       // consecutive abandoned landings
  const double landing_max =
      sw.landing_max_duration > 0 ? sw.landing_max_duration : 1 / o.controller.alpha;
  const double target_tolerance = 1e-6 * std::max(1.0, y_ref_.lpNorm<Eigen::Infinity>());
  double t = 0, t_stop = o.t_final;
  long out_k = 0;
  const long samples = static_cast<long>(std::floor(o.t_final / o.output_step * (1 + 1e-12))) + 1;
  auto output_time = [&](long k) {
    return k + 1 >= samples ? o.t_final : static_cast<double>(k) * o.output_step;
  };
  double lambda_mark = 0, t_mark = 0, t_rest = -1, min_det = kInf;
  bool seeking = !d.plain_only;  // in kHomotopy/kLanding toward λ = 1 (stall tests apply)
  bool done = false, have_status = false;
  auto finish = [&](HomotopyRunStatus status, const std::string& message) {
    r.status = status;
    r.message = message;
    have_status = done = true;
  };
  auto accumulate = [&] {
    long nst = 0, nfe = 0;
    CVodeGetNumSteps(cv.mem, &nst);
    CVodeGetNumRhsEvals(cv.mem, &nfe);
    r.steps += nst;
    r.rhs_evaluations += nfe;
  };
  auto state_text = [&] {
    std::string text = "x = (";
    for (int k = 0; k < n; ++k) text += fmt::format("{}{:.9g}", k ? ", " : "", y[k]);
    return text + fmt::format("), lambda = {:.9g}", y[lambda_at]);
  };
  // [u; w] just before an event, in the mode being left, at the unmodified state.
  Eigen::VectorXd before;
  auto capture_before = [&] {
    d.EvaluateAt(t, y, d.mode);
    before = d.eval.control;
  };
  auto switch_to = [&](ControlMode to, const std::string& reason) {
    SwitchEvent event{t, d.mode, to, reason, std::nan("")};
    d.mode = to;
    d.EvaluateAt(t, y, to);
    if (before.size() == d.eval.control.size()) {
      event.control_jump = (d.eval.control - before).lpNorm<Eigen::Infinity>();
    }
    r.events.push_back(event);
    if (static_cast<int>(r.events.size()) > sw.max_switches) {
      finish(HomotopyRunStatus::kTooManySwitches,
             fmt::format("more than {} mode switches by t = {:.6g} s", sw.max_switches, t));
      return;
    }
    accumulate();
    Check(CVodeReInit(cv.mem, t, cv.y), "reinit");
    ++r.restarts;
    set_roots();
    t_mark = t;
    lambda_mark = y[lambda_at];
    t_rest = -1;
  };
  // Rule 6, second test: is the plant at rest away from the set point (uses d.eval)?
  auto at_rest_off_target = [&] {
    if (d.eval.status != ControlStatus::kOk) return false;
    d.plant->Evaluate(y, d.plant_out.data(), d.plant_work.data());
    double rate = 0, size = 1, off = 0;
    for (int k = 0; k < n; ++k) {
      double xdot = d.plant_out[static_cast<size_t>(k)];
      for (int i = 0; i < m; ++i) {
        xdot += d.plant_out[static_cast<size_t>(n + k * m + i)] * d.eval.control(i);
      }
      rate = std::max(rate, std::fabs(xdot));
      size = std::max(size, std::fabs(y[k]));
    }
    for (int j = 0; j < m; ++j) {
      off = std::max(off, std::fabs(d.plant_out[static_cast<size_t>(n + n * m + j)]));
    }
    return rate <= o.rest_rate * size && off > target_tolerance;
  };
  auto record = [&] {
    d.EvaluateAt(t, y, d.mode);
    const ControlEvaluation& e = d.eval;
    if (e.status == ControlStatus::kOk) {
      for (int i = 0; i < m; ++i) r.max_abs_u = std::max(r.max_abs_u, std::fabs(e.control(i)));
      const double ratio = d.URatio();
      r.max_u_ratio = std::max(r.max_u_ratio, ratio);
      if (ratio > 1 && r.t_u_max_exceeded < 0) r.t_u_max_exceeded = t;
      r.max_law_residual = std::max(r.max_law_residual, e.law_residual);
    }
    if (e.kernel.status == KernelStatus::kOk) min_det = std::min(min_det, e.det_oriented);
    r.lambda_max = std::max(r.lambda_max, y[lambda_at]);
    if (!o.record) return;
    HomotopySample sample;
    sample.t = t;
    sample.mode = d.mode;
    sample.x = Eigen::Map<const Eigen::VectorXd>(y, n);  // the plant's, not the measured x
    sample.z = d.z;
    sample.Lambda = d.L;
    if (n_xi > 0) sample.xi = Eigen::Map<const Eigen::VectorXd>(y + lambda_at + r_max, n_xi);
    d.plant->Evaluate(y, d.plant_out.data(), d.plant_work.data());
    sample.y = Eigen::Map<const Eigen::VectorXd>(d.plant_out.data() + n + n * m, m) + y_ref_;
    if (o.output_perturbation) sample.dy = d.dy;
    sample.control = e;
    r.samples.push_back(std::move(sample));
  };
  // Rule 2: the landing, if λ is in the band, moving toward 1, and the square law is admissible.
  auto try_landing = [&](const char* why) {
    if (d.mode != ControlMode::kHomotopy || d.plain_only || t < t_retry) return;
    if (std::fabs(1 - y[lambda_at]) > sw.landing_band * (1 + 1e-9)) return;
    d.EvaluatePlainAt(t, y);
    if (d.plain.conditioning < sw.enter_conditioning || d.URatio(d.plain) > sw.u_margin) return;
    d.EvaluateAt(t, y, ControlMode::kHomotopy);
    if (d.eval.status != ControlStatus::kOk || d.eval.conditioning < sw.enter_conditioning) return;
    LandingProfile profile = LandingProfile::Plan(d.L, d.eval.w(), landing_max);
    if (!profile.ok()) return;
    before = d.eval.control;
    d.landing = profile;
    d.t_landing = t;
    switch_to(ControlMode::kLanding,
              fmt::format("{}: landing over {:.6g} s", why, profile.duration()));
  };
  // Rule 4: back to the homotopy law from λ = 1, restarting it (or continuing past λ = 1).
  auto leave_lambda_one = [&](const std::string& reason) {
    if (sw.reentry == ReentryRule::kRestart) {
      for (int k = n; k < N; ++k) y[k] = 0;  // z = 0, Λ = 0 (and ξ = 0): Theorem 1 from the current x
      ++r.restarts_at_zero;
      seeking = true;
      switch_to(ControlMode::kHomotopy, reason + "; homotopy restarted at lambda = 0, z = 0");
    } else {
      seeking = true;
      switch_to(ControlMode::kHomotopy, reason + "; homotopy continued from lambda = 1");
    }
  };
  // Rule 3: the end of the landing.
  auto arrive = [&] {
    capture_before();
    double snap = std::fabs(y[lambda_at] - 1);
    for (int l = 1; l < r_max; ++l) snap = std::max(snap, std::fabs(y[lambda_at + l]));
    r.landing_snap = std::max(r.landing_snap, snap);
    y[lambda_at] = 1;
    for (int l = 1; l < r_max; ++l) y[lambda_at + l] = 0;
    if (!r.arrived) {
      r.arrived = true;
      r.t_arrival = t;
      if (o.stop_after_arrival >= 0) t_stop = std::min(o.t_final, t + o.stop_after_arrival);
    }
    ++r.arrivals;
    seeking = false;
    abandoned = 0;
    d.EvaluateAt(t, y, ControlMode::kPlain);
    const bool admissible = d.eval.status == ControlStatus::kOk &&
                            d.eval.conditioning >= sw.leave_conditioning && d.URatio() <= 1;
    if (admissible) {
      switch_to(ControlMode::kPlain, "lambda = 1: plain feedback linearization");
    } else {
      leave_lambda_one("lambda = 1 but plain feedback linearization is not admissible");
    }
  };
  auto handle_roots = [&] {
    std::vector<int> found(static_cast<size_t>(NumRoots(d.mode, m)), 0);
    CVodeGetRootInfo(cv.mem, found.data());
    if (d.mode == ControlMode::kHomotopy) {
      if (found[0] != 0) {
        finish(HomotopyRunStatus::kReturnedToZero,
               fmt::format("lambda fell back to 0 at t = {:.6g} s ({})", t, state_text()));
      } else {
        try_landing("lambda entered the landing band");
      }
      return;
    }
    capture_before();
    std::string reason;
    if (found[0] != 0) {
      reason = fmt::format("c(A_u) = {:.3g} fell below {:.3g}", d.eval.conditioning,
                           d.plain_only ? sw.singular_conditioning : sw.leave_conditioning);
    } else {
      for (int i = 0; i < m; ++i) {
        if (found[static_cast<size_t>(1 + i)] != 0) {
          reason = fmt::format("|u_{}| of the plain law reached u_max", i + 1);
        }
      }
    }
    if (d.plain_only) {
      finish(HomotopyRunStatus::kSingularDecoupling,
             fmt::format("plain feedback linearization fails at t = {:.9g} s, {}: {}", t,
                         state_text(), reason));
      return;
    }
    if (d.mode == ControlMode::kPlain) {
      leave_lambda_one(reason);
    } else {
      t_retry = t + retry_delay * std::pow(2.0, std::min(abandoned++, 12));
      switch_to(ControlMode::kHomotopy, "landing abandoned: " + reason);
    }
  };

  // Held state perturbation (ZOH on [k·hold, (k+1)·hold)): drawn at each hold start.
  const double hold = o.perturbation_hold;
  long hold_k = 0;
  double hold_end = kInf;
  auto start_hold = [&] {
    if (!(hold > 0) || !o.state_perturbation) return;
    d.dx = o.state_perturbation(static_cast<double>(hold_k) * hold);
    ++hold_k;
    hold_end = static_cast<double>(hold_k) * hold;
  };
  if (o.state_perturbation && !(hold > 0)) d.dx = o.state_perturbation(0.0);
  start_hold();
  if (o.state_perturbation && d.dx.size() != n) {
    throw PreconditionError("HomotopySimulator: state_perturbation must return n values");
  }
  if (o.output_perturbation && o.output_perturbation(0.0).size() != m) {
    throw PreconditionError("HomotopySimulator: output_perturbation must return m values");
  }
  record();
  ++out_k;
  try {
    while (!done) {
      const double landing_end =
          d.mode == ControlMode::kLanding ? d.t_landing + d.landing.duration() : kInf;
      const double seg_stop = std::min({t_stop, landing_end, hold_end});
      Check(CVodeSetStopTime(cv.mem, seg_stop), "stop time");
      const double tout = out_k < samples ? std::min(output_time(out_k), seg_stop) : seg_stop;
      d.last_failure = ControlStatus::kOk;
      double reached = t;
      const int flag = CVode(cv.mem, tout, cv.y, &reached, CV_NORMAL);
      if (flag < 0) {
        t = reached;
        const HomotopyRunStatus status =
            d.last_failure == ControlStatus::kRankDeficient ? HomotopyRunStatus::kRankDeficient
            : d.last_failure == ControlStatus::kNonFinite   ? HomotopyRunStatus::kNonFinite
                                                            : HomotopyRunStatus::kSolverFailure;
        finish(status, fmt::format("CVODE stopped at t = {:.9g} s ({}): {}; last control status {}",
                                   t, state_text(), CVodeGetReturnFlagName(flag),
                                   ControlStatusToString(d.last_failure)));
        break;
      }
      t = reached;
      double norm = 0;
      for (int k = 0; k < n; ++k) norm = std::max(norm, std::fabs(y[k]));
      if (!(norm <= o.divergence_norm)) {
        finish(HomotopyRunStatus::kDiverged,
               fmt::format("max |x_i| > {:g} at t = {:.6g} s", o.divergence_norm, t));
        break;
      }
      if (flag == CV_ROOT_RETURN) {
        ++r.root_returns;
        handle_roots();
        continue;
      }
      if (out_k < samples && t >= output_time(out_k) - 1e-12 * o.t_final) {
        record();
        ++out_k;
        if (d.mode == ControlMode::kHomotopy && seeking) {
          if (y[lambda_at] > lambda_mark + o.stall_progress) {
            lambda_mark = y[lambda_at];
            t_mark = t;
          } else if (o.stall_window > 0 && t - t_mark > o.stall_window) {
            finish(HomotopyRunStatus::kNeverArrives,
                   fmt::format("lambda stalled: max lambda {:.6g} did not grow by {:g} in {:.6g} s "
                               "(t = {:.6g} s, {})",
                               r.lambda_max, o.stall_progress, o.stall_window, t, state_text()));
            break;
          }
          if (!at_rest_off_target()) {
            t_rest = -1;
          } else if (t_rest < 0) {
            t_rest = t;
          } else if (t - t_rest >= rest_window) {
            finish(HomotopyRunStatus::kNeverArrives,
                   fmt::format("the plant is at rest away from the set point since t = {:.6g} s "
                               "while lambda < 1 (t = {:.6g} s, {}): the drift balances alpha tau",
                               t_rest, t, state_text()));
            break;
          }
        }
        try_landing("lambda in the landing band");
        if (done) break;
      }
      if (flag == CV_TSTOP_RETURN || t >= seg_stop) {
        const bool new_hold = seg_stop == hold_end;
        if (new_hold) start_hold();
        if (seg_stop == t_stop) {
          done = true;
        } else if (seg_stop == landing_end) {
          arrive();
        } else if (new_hold) {  // the held perturbation jumps: restart the integration here
          accumulate();
          Check(CVodeReInit(cv.mem, t, cv.y), "reinit");
          ++r.restarts;
        }
      }
    }
  } catch (const std::runtime_error& e) {
    if (!have_status) finish(HomotopyRunStatus::kSolverFailure, e.what());
  }
  accumulate();
  if (!have_status) {
    // kArrived only when the run ends at λ ≡ 1; a run that left λ = 1 (rule 4) and has not
    // landed again has not arrived at its end.
    r.status = d.plain_only ? HomotopyRunStatus::kCompleted
               : !seeking   ? HomotopyRunStatus::kArrived
                            : HomotopyRunStatus::kNotArrivedInTime;
    r.message = !seeking
                    ? "reached the end of the run"
                    : fmt::format("lambda = {:.6g} != 1 at the end of the run{}", y[lambda_at],
                                  r.arrived ? " (it left lambda = 1 and did not land again)" : "");
  }
  if (o.record && (r.samples.empty() || r.samples.back().t < t)) record();
  r.min_det_oriented = std::isfinite(min_det) ? min_det : std::nan("");
  r.t_end = t;
  r.x_end = Eigen::Map<const Eigen::VectorXd>(y, n);
  r.Lambda_end = Eigen::Map<const Eigen::VectorXd>(y + lambda_at, r_max);
  d.plant->Evaluate(y, d.plant_out.data(), d.plant_work.data());
  r.y_end = Eigen::Map<const Eigen::VectorXd>(d.plant_out.data() + n + n * m, m) + y_ref_;
  return r;
}

}  // namespace stabilis::homotopy
