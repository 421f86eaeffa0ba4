#include "stabilis/sim/closed_loop.hpp"

#include "stabilis/model/error.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "stabilis/sim/internal/loop_system.hpp"
#include "stabilis/sim/internal/segment_integrator.hpp"

namespace stabilis::sim {
namespace {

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

std::string IntegratorToString(Integrator integrator) {
  switch (integrator) {
    case Integrator::kAuto: return "auto";
    case Integrator::kCvode: return "cvode";
    case Integrator::kRosenbrock: return "rosenbrock";
    case Integrator::kExponential: return "exponential";
  }
  return "?";
}

bool StringToIntegrator(const std::string& text, Integrator* integrator) {
  for (Integrator i : {Integrator::kAuto, Integrator::kCvode, Integrator::kRosenbrock, Integrator::kExponential}) {
    if (text == IntegratorToString(i)) {
      *integrator = i;
      return true;
    }
  }
  return false;
}

std::string DescribeIntegrator(Integrator resolved) {
  switch (resolved) {
    case Integrator::kCvode:
      return "SUNDIALS CVODE BDF, dense direct solver, exact Jacobian; restart at every controller sample and "
             "disturbance hold boundary";
    case Integrator::kRosenbrock:
      return "Rodas4 Rosenbrock (order 4(3), L-stable), exact Jacobian, one LU per step; steps land on every "
             "controller sample and disturbance hold boundary, step size kept across them";
    case Integrator::kExponential:
      return "ExpRK4 exponential Runge-Kutta (Hochbruck-Ostermann, stiff order 4(3)), linear part from the exact "
             "Jacobian, refreshed when a step fails; steps land on every controller sample and disturbance hold "
             "boundary";
    case Integrator::kAuto: break;
  }
  return "auto (exponential with breakpoints, CVODE without)";
}

Integrator SimulationOptions::Resolve(double ts) const {
  if (integrator != Integrator::kAuto) return integrator;
  return ts > 0 || input.active() || state.active() ? Integrator::kExponential : Integrator::kCvode;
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
      return bad(fmt::format("a disturbance hold of {} {} must be > 0 and at most 1e7 per run",
                             c->hold, time_unit));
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
  if (!o.IsValid(n_, m_, &error)) throw PreconditionError("simulation: " + error);
  if (controller.n() != n_ || controller.m() != m_ || x0.size() != n_) {
    throw PreconditionError("simulation: controller or x0 sizes do not match the plant");
  }
  controller.Reset();
  const double T = o.t_final;
  const DisturbanceSignal du(o.input, T, seed, 1), dx(o.state, T, seed, 2);
  const double ts = controller.sample_period();

  internal::LoopSystem d(f_tape_, jac_tape_, controller, n_, m_, x_star_.data());

  SimulationResult r;
  r.integrator = o.Resolve(ts);
  Trajectory& tr = r.trajectory;
  tr.n = n_;
  tr.m = m_;
  const long samples = static_cast<long>(std::floor(T / o.output_step * (1 + 1e-12))) + 1;
  if (o.record) {
    tr.t.reserve(samples + 1);
    tr.x.reserve(static_cast<size_t>(samples + 1) * n_);
    tr.u.reserve(static_cast<size_t>(samples + 1) * m_);
  }

  std::vector<double> state(n_ + 1);  // y = (x, q)
  double* y = state.data();
  for (int i = 0; i < n_; ++i) y[i] = x0(i);
  y[n_] = 0;
  std::unique_ptr<internal::SegmentIntegrator> integrator;
  switch (r.integrator) {
    case Integrator::kRosenbrock: integrator = internal::MakeRosenbrockIntegrator(d, y, o); break;
    case Integrator::kExponential: integrator = internal::MakeExponentialIntegrator(d, y, o); break;
    default: integrator = internal::MakeCvodeIntegrator(d, y, o); break;
  }

  std::vector<double> periods;
  if (d.sampled()) periods.push_back(ts);
  if (du.active()) periods.push_back(du.hold());
  if (dx.active()) periods.push_back(dx.hold());
  const std::vector<double> breaks = Breakpoints(T, periods);

  long next_sample = 0;  // controller samples taken: next at next_sample·Ts
  long out_k = 0;        // next output index: time out_k·output_step
  double t = 0;
  auto output_time = [&](long k) { return static_cast<double>(k) * o.output_step; };
  auto record = [&](double at, const double* x) {
    if (d.sampled()) {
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
    if (d.sampled() && static_cast<double>(next_sample) * ts <= a + 1e-12 * T) {
      d.faults |= controller.Update(y, d.u_held.data());
      next_sample = static_cast<long>(std::floor(a / ts + 1e-9)) + 1;
    }
    while (out_k < samples && output_time(out_k) <= a + 1e-12 * T) {
      record(a, y);
      ++out_k;
    }
  };
  auto fail = [&](SimulationResult::Status status, std::string message) {
    r.status = status;
    r.message = std::move(message);
  };

  start_segment(0.0);
  try {
    for (size_t b = 0; b < breaks.size() && r.status == SimulationResult::Status::kOk; ++b) {
      const double end = breaks[b];
      ++r.stats.segments;
      std::string message;
      if (!integrator->BeginSegment(t, end, &message)) {
        fail(SimulationResult::Status::kSolverFailure, message);
        break;
      }
      while (t < end) {
        const double tout = out_k < samples ? std::min(output_time(out_k), end) : end;
        internal::AdvanceResult advanced = integrator->AdvanceTo(tout);
        t = advanced.t;
        if (advanced.failed()) {
          fail(SimulationResult::Status::kSolverFailure, std::move(advanced.message));
          break;
        }
        double norm = 0;
        for (int i = 0; i < n_; ++i) norm = std::max(norm, std::fabs(y[i]));
        if (!(norm <= o.divergence_norm)) {
          fail(SimulationResult::Status::kDiverged,
               fmt::format("the state left |x| <= {:g} at t = {:.6g} {}", o.divergence_norm, t,
                           o.time_unit));
          break;
        }
        if (t < end && out_k < samples && t >= output_time(out_k) - 1e-12 * T) {
          record(t, y);
          ++out_k;
        }
      }
      if (r.status != SimulationResult::Status::kOk) break;
      t = end;
      start_segment(end);
    }
  } catch (const std::runtime_error& e) {  // SUNDIALS refused a call
    if (r.status == SimulationResult::Status::kOk) fail(SimulationResult::Status::kSolverFailure, e.what());
  }
  integrator->AddStats(&r.stats);
  r.t_end = t;
  r.x_end = Eigen::Map<const Eigen::VectorXd>(y, n_);
  r.ise = y[n_];
  r.rmse = t > 0 ? std::sqrt(y[n_] / t) : 0;
  r.controller_faults = d.faults;
  if (r.status == SimulationResult::Status::kOk) r.message = "reached t_final";
  return r;
}

}  // namespace stabilis::sim
