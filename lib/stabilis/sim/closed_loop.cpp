#include "stabilis/sim/closed_loop.hpp"

#include <cvode/cvode.h>
#include <fmt/core.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace stabilis::sim {
namespace {

// What the CVODE callbacks see: the plant tapes, the controller, and the data held constant
// over the current segment (disturbances; the command when sampled).
struct LoopData {
  const model::Tape* f = nullptr;
  const model::Tape* jac = nullptr;
  Controller* controller = nullptr;
  int n = 0, m = 0;
  bool sampled = false;
  const double* x_star = nullptr;
  const double* d_u = nullptr;  // m, or null
  const double* d_x = nullptr;  // n, or null
  std::vector<double> u_held;   // m: the sampled command
  std::vector<double> in;       // n + m: (x, u_applied)
  std::vector<double> out;      // n·n + n·m
  std::vector<double> work_f, work_j;
  std::vector<double> u, dudx;  // m, m·n
  unsigned faults = 0;
  double max_abs_u = 0;

  void Inputs(const double* x) {
    std::copy(x, x + n, in.begin());
    if (sampled) {
      std::copy(u_held.begin(), u_held.end(), u.begin());
    } else {
      faults |= controller->Update(x, u.data());
    }
    for (int j = 0; j < m; ++j) in[n + j] = u[j] + (d_u ? d_u[j] : 0.0);
  }
};

int Rhs(sunrealtype, N_Vector y, N_Vector ydot, void* user) {
  auto& d = *static_cast<LoopData*>(user);
  const double* x = N_VGetArrayPointer(y);
  double* dx = N_VGetArrayPointer(ydot);
  d.Inputs(x);
  d.f->Evaluate(d.in.data(), dx, d.work_f.data());
  double q = 0;
  for (int i = 0; i < d.n; ++i) {
    if (d.d_x) dx[i] += d.d_x[i];
    const double e = x[i] - d.x_star[i];
    q += e * e;
  }
  dx[d.n] = q;
  for (int i = 0; i <= d.n; ++i) {
    if (!std::isfinite(dx[i])) return 1;  // recoverable: CVODE retries with a smaller step
  }
  return 0;
}

int Jac(sunrealtype, N_Vector y, N_Vector, SUNMatrix J, void* user, N_Vector, N_Vector, N_Vector) {
  auto& d = *static_cast<LoopData*>(user);
  const double* x = N_VGetArrayPointer(y);
  const int n = d.n, m = d.m;
  d.Inputs(x);
  d.jac->Evaluate(d.in.data(), d.out.data(), d.work_j.data());
  const double* dfdx = d.out.data();
  const double* dfdu = d.out.data() + static_cast<size_t>(n) * n;
  if (!d.sampled) d.controller->Jacobian(x, d.dudx.data());
  SUNMatZero(J);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < n; ++k) {
      double v = dfdx[i * n + k];
      if (!d.sampled) {
        for (int j = 0; j < m; ++j) v += dfdu[i * m + j] * d.dudx[j * n + k];
      }
      SM_ELEMENT_D(J, i, k) = v;
    }
  }
  for (int k = 0; k < n; ++k) SM_ELEMENT_D(J, n, k) = 2 * (x[k] - d.x_star[k]);
  return 0;
}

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
  if (flag < 0) throw std::runtime_error(fmt::format("CVODE {} failed: {}", what, CVodeGetReturnFlagName(flag)));
}

// Sorted union of k·h over the active periods, within (0, T).
std::vector<double> Breakpoints(double T, const std::vector<double>& periods) {
  std::vector<double> b;
  for (double h : periods) {
    if (!(h > 0)) continue;
    const long count = static_cast<long>(std::ceil(T / h));
    for (long k = 1; k < count + 1; ++k) {
      const double t = static_cast<double>(k) * h;
      if (t < T * (1 - 1e-12)) b.push_back(t);
    }
  }
  std::sort(b.begin(), b.end());
  std::vector<double> unique;
  for (double t : b) {
    if (unique.empty() || t - unique.back() > 1e-12 * T) unique.push_back(t);
  }
  unique.push_back(T);
  return unique;
}

}  // namespace

std::string SimulationStatusToString(SimulationResult::Status status) {
  switch (status) {
    case SimulationResult::Status::kOk: return "ok";
    case SimulationResult::Status::kDiverged: return "diverged";
    case SimulationResult::Status::kSolverFailure: return "solver_failure";
  }
  return "?";
}

bool SimulationOptions::IsValid(int n, int m, std::string* error) const {
  auto bad = [&](const std::string& what) {
    *error = what;
    return false;
  };
  if (!(t_final > 0) || !std::isfinite(t_final)) return bad(fmt::format("t_final = {} must be > 0 and finite", t_final));
  if (!(output_step > 0) || output_step > t_final) {
    return bad(fmt::format("output_step = {} must be in (0, t_final = {}]", output_step, t_final));
  }
  if (t_final / output_step > 1e7) return bad(fmt::format("t_final / output_step = {:g} samples exceeds 1e7", t_final / output_step));
  if (!(rtol > 0) || rtol >= 1) return bad(fmt::format("rtol = {} must be in (0, 1)", rtol));
  if (!(atol > 0)) return bad(fmt::format("atol = {} must be > 0", atol));
  for (const auto* c : {&input, &state}) {
    const int want = c == &input ? m : n;
    if (!c->amplitude.empty() && static_cast<int>(c->amplitude.size()) != want) {
      return bad(fmt::format("the {} disturbance has {} amplitudes for {} channels", c == &input ? "input" : "state",
                             c->amplitude.size(), want));
    }
    if (c->active() && (!(c->hold > 0) || t_final / c->hold > 1e7)) {
      return bad(fmt::format("a disturbance hold of {} s must be > 0 and at most 1e7 per run", c->hold));
    }
    for (double a : c->amplitude)
      if (!std::isfinite(a)) return bad("disturbance amplitudes must be finite");
  }
  return true;
}

ClosedLoopSimulator::ClosedLoopSimulator(const model::PlantModel& model, const Eigen::VectorXd& x_star)
    : n_(model.n()), m_(model.m()), x_star_(x_star) {
  std::vector<GiNaC::symbol> inputs(model.x());
  inputs.insert(inputs.end(), model.u().begin(), model.u().end());
  f_tape_ = model::Tape::Compile(model.f(), inputs);
  std::vector<GiNaC::ex> jac(model.dfdx().entries);
  jac.insert(jac.end(), model.dfdu().entries.begin(), model.dfdu().entries.end());
  jac_tape_ = model::Tape::Compile(jac, inputs);
}

SimulationResult ClosedLoopSimulator::Run(Controller& controller, const Eigen::VectorXd& x0,
                                          const SimulationOptions& o, std::uint64_t seed) const {
  std::string error;
  if (!o.IsValid(n_, m_, &error)) throw std::invalid_argument("simulation: " + error);
  if (controller.n() != n_ || controller.m() != m_ || x0.size() != n_) {
    throw std::invalid_argument("simulation: controller or x0 sizes do not match the plant");
  }
  controller.Reset();
  const double T = o.t_final;
  const DisturbanceSignal du(o.input, T, seed, 1), dx(o.state, T, seed, 2);
  const double ts = controller.sample_period();

  LoopData d;
  d.f = &f_tape_;
  d.jac = &jac_tape_;
  d.controller = &controller;
  d.n = n_;
  d.m = m_;
  d.sampled = ts > 0;
  d.x_star = x_star_.data();
  d.u_held.assign(m_, 0.0);
  d.in.assign(n_ + m_, 0.0);
  d.out.assign(jac_tape_.num_outputs(), 0.0);
  d.work_f.assign(f_tape_.workspace_size(), 0.0);
  d.work_j.assign(jac_tape_.workspace_size(), 0.0);
  d.u.assign(m_, 0.0);
  d.dudx.assign(static_cast<size_t>(m_) * n_, 0.0);

  SimulationResult r;
  Trajectory& tr = r.trajectory;
  tr.n = n_;
  tr.m = m_;
  const long samples = static_cast<long>(std::floor(T / o.output_step * (1 + 1e-12))) + 1;
  if (o.record) {
    tr.t.reserve(samples + 1);
    tr.x.reserve(static_cast<size_t>(samples + 1) * n_);
    tr.u.reserve(static_cast<size_t>(samples + 1) * m_);
  }

  Cvode cv;
  Check(SUNContext_Create(nullptr, &cv.ctx), "context");
  cv.y = N_VNew_Serial(n_ + 1, cv.ctx);
  double* y = N_VGetArrayPointer(cv.y);
  for (int i = 0; i < n_; ++i) y[i] = x0(i);
  y[n_] = 0;
  cv.mem = CVodeCreate(CV_BDF, cv.ctx);
  if (!cv.mem) throw std::runtime_error("CVodeCreate failed");
  Check(CVodeInit(cv.mem, Rhs, 0.0, cv.y), "init");
  N_Vector abstol = N_VNew_Serial(n_ + 1, cv.ctx);
  for (int i = 0; i < n_; ++i) NV_Ith_S(abstol, i) = o.atol;
  NV_Ith_S(abstol, n_) = o.atol * std::max(1.0, T);
  Check(CVodeSVtolerances(cv.mem, o.rtol, abstol), "tolerances");
  N_VDestroy(abstol);
  Check(CVodeSetUserData(cv.mem, &d), "user data");
  cv.A = SUNDenseMatrix(n_ + 1, n_ + 1, cv.ctx);
  cv.LS = SUNLinSol_Dense(cv.y, cv.A, cv.ctx);
  Check(CVodeSetLinearSolver(cv.mem, cv.LS, cv.A), "linear solver");
  Check(CVodeSetJacFn(cv.mem, Jac), "Jacobian");
  Check(CVodeSetMaxNumSteps(cv.mem, o.max_steps), "max steps");

  std::vector<double> periods;
  if (d.sampled) periods.push_back(ts);
  if (du.active()) periods.push_back(du.hold());
  if (dx.active()) periods.push_back(dx.hold());
  const std::vector<double> breaks = Breakpoints(T, periods);

  long next_sample = 0;        // controller samples taken: next at next_sample·Ts
  long out_k = 0;              // next output index: time out_k·output_step
  double t = 0, h_last = 0;
  auto output_time = [&](long k) { return static_cast<double>(k) * o.output_step; };
  // CVodeReInit zeroes CVODE's counters: add them up segment by segment.
  auto accumulate = [&] {
    long nst = 0, nfe = 0, nje = 0, netf = 0;
    CVodeGetNumSteps(cv.mem, &nst);
    CVodeGetNumRhsEvals(cv.mem, &nfe);
    CVodeGetNumJacEvals(cv.mem, &nje);
    CVodeGetNumErrTestFails(cv.mem, &netf);
    r.stats.steps += nst;
    r.stats.rhs_evaluations += nfe;
    r.stats.jacobian_evaluations += nje;
    r.stats.error_test_failures += netf;
  };
  auto record = [&](double at, const double* x) {
    if (d.sampled) {
      std::copy(d.u_held.begin(), d.u_held.end(), d.u.begin());
    } else {
      d.faults |= controller.Update(x, d.u.data());
    }
    for (int j = 0; j < m_; ++j) r.max_abs_u = std::max(r.max_abs_u, std::fabs(d.u[j]));
    if (!o.record) return;
    tr.t.push_back(at);
    tr.x.insert(tr.x.end(), x, x + n_);
    tr.u.insert(tr.u.end(), d.u.begin(), d.u.end());
  };
  // At a segment start: draw the held values, sample the controller, record a due output.
  auto start_segment = [&](double a) {
    d.d_u = du.active() ? du.Value(du.Interval(a + 1e-12 * T)) : nullptr;
    d.d_x = dx.active() ? dx.Value(dx.Interval(a + 1e-12 * T)) : nullptr;
    if (d.sampled && static_cast<double>(next_sample) * ts <= a + 1e-12 * T) {
      d.faults |= controller.Update(y, d.u_held.data());
      next_sample = static_cast<long>(std::floor(a / ts + 1e-9)) + 1;
    }
    while (out_k < samples && output_time(out_k) <= a + 1e-12 * T) {
      record(a, y);
      ++out_k;
    }
  };

  size_t b = 0;
  start_segment(0.0);
  try {
    for (; b < breaks.size(); ++b) {
      const double end = breaks[b];
      ++r.stats.segments;
      if (b > 0) {
        accumulate();
        if (r.stats.steps > o.max_steps) throw std::runtime_error(fmt::format("more than {} steps", o.max_steps));
        Check(CVodeReInit(cv.mem, t, cv.y), "reinit");
        if (h_last > 0) Check(CVodeSetInitStep(cv.mem, std::min(h_last, end - t)), "initial step");
      }
      Check(CVodeSetStopTime(cv.mem, end), "stop time");
      while (t < end) {
        const double tout = out_k < samples ? std::min(output_time(out_k), end) : end;
        double reached = t;
        const int flag = CVode(cv.mem, tout, cv.y, &reached, CV_NORMAL);
        if (flag < 0) {
          r.status = SimulationResult::Status::kSolverFailure;
          r.message = fmt::format("CVODE stopped at t = {:.6g} s: {}", reached, CVodeGetReturnFlagName(flag));
          t = reached;
          throw std::runtime_error(r.message);
        }
        t = reached;
        double norm = 0;
        for (int i = 0; i < n_; ++i) norm = std::max(norm, std::fabs(y[i]));
        if (!(norm <= o.divergence_norm)) {
          r.status = SimulationResult::Status::kDiverged;
          r.message = fmt::format("the state left |x| <= {:g} at t = {:.6g} s", o.divergence_norm, t);
          throw std::runtime_error(r.message);
        }
        if (t < end && out_k < samples && t >= output_time(out_k) - 1e-12 * T) {
          record(t, y);
          ++out_k;
        }
      }
      CVodeGetLastStep(cv.mem, &h_last);
      t = end;
      start_segment(end);
    }
  } catch (const std::runtime_error& e) {
    if (r.status == SimulationResult::Status::kOk) {
      r.status = SimulationResult::Status::kSolverFailure;
      r.message = e.what();
    }
  }
  accumulate();
  r.t_end = t;
  r.x_end = Eigen::Map<const Eigen::VectorXd>(y, n_);
  r.ise = y[n_];
  r.rmse = t > 0 ? std::sqrt(y[n_] / t) : 0;
  r.controller_faults = d.faults;
  if (r.status == SimulationResult::Status::kOk) r.message = "reached t_final";
  return r;
}

}  // namespace stabilis::sim
