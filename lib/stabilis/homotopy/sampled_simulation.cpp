#include "stabilis/homotopy/sampled_simulation.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "stabilis/homotopy/homotopy_simulation.hpp"
#include "stabilis/homotopy/homotopy_system.hpp"
#include "stabilis/model/error.hpp"
#include "stabilis/runtime/pi_controller.hpp"
#include "stabilis/sim/disturbance.hpp"
#include "stabilis/sim/rosenbrock.hpp"

namespace stabilis::homotopy {
namespace {

constexpr int kN = kSampledMaxStates, kM = kSampledMaxOutputs, kNZ = kSampledMaxCompanion,
              kR = kSampledMaxRelativeDegree;

// The model functions of the runtime controller: one pass of the tape the export prints.
struct TapeEvaluator {
  const model::Tape* tape = nullptr;
  double* workspace = nullptr;
  void operator()(const double* in, double* out) const { tape->Evaluate(in, out, workspace); }
};

using Controller = runtime::BasicHomotopyController<TapeEvaluator, kN, kM, kNZ, kR>;
using InnerLoop = runtime::BasicCascadeInnerLoop<TapeEvaluator, kM>;

// ẋ = f(x) + g(x)u with u held, and ∂/∂x of it: tapes over (x, u).
class HeldInputPlant final : public sim::RosenbrockSystem {
 public:
  HeldInputPlant(const model::Tape& rhs, const model::Tape& jacobian, int n, int m)
      : rhs_(rhs), jac_(jacobian), n_(n), in_(static_cast<size_t>(n + m)),
        jout_(static_cast<size_t>(n) * n), work_rhs_(rhs.workspace_size()),
        work_jac_(jacobian.workspace_size()) {}
  void SetInput(const double* u, int m) {
    for (int i = 0; i < m; ++i) in_[static_cast<size_t>(n_ + i)] = u[i];
  }
  bool Rhs(const double* y, double* dy) override {
    for (int k = 0; k < n_; ++k) in_[static_cast<size_t>(k)] = y[k];
    rhs_.Evaluate(in_.data(), dy, work_rhs_.data());
    for (int k = 0; k < n_; ++k)
      if (!std::isfinite(dy[k])) return false;
    return true;
  }
  void Jacobian(const double* y, Eigen::MatrixXd& J) override {
    for (int k = 0; k < n_; ++k) in_[static_cast<size_t>(k)] = y[k];
    jac_.Evaluate(in_.data(), jout_.data(), work_jac_.data());
    for (int r = 0; r < n_; ++r)
      for (int c = 0; c < n_; ++c) J(r, c) = jout_[static_cast<size_t>(r) * n_ + c];
  }

 private:
  const model::Tape& rhs_;
  const model::Tape& jac_;
  int n_;
  std::vector<double> in_, jout_, work_rhs_, work_jac_;
};

}  // namespace

struct SampledHomotopySimulator::Compiled {
  std::unique_ptr<HomotopySystem> system;  // the controller's tape
  model::Tape rhs, jacobian;               // plant over (x, u)
  model::Tape outputs;                     // x → h(x) (unshifted)
  model::Tape inner;                       // x → (f_I (m), g_I row-major m×m_u); cascade only
  runtime::HomotopyShape<kM> shape;
  int n = 0, m_u = 0, m = 0;
};

bool SampledRunOptions::IsValid(int n, std::string* error) const {
  auto bad = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  if (!(sample_period >= 0 && std::isfinite(sample_period)))
    return bad(fmt::format("sample_period = {} must be ≥ 0 and finite", sample_period));
  if (!(t_final > 0 && std::isfinite(t_final)))
    return bad(fmt::format("t_final = {} must be > 0 and finite", t_final));
  if (x0.size() != 0 && (x0.size() != n || !x0.allFinite()))
    return bad(fmt::format("x0 has {} entries, expected 0 or {} finite ones", x0.size(), n));
  if (noise_stddev.size() != 0 &&
      (noise_stddev.size() != n || !noise_stddev.allFinite() || noise_stddev.minCoeff() < 0))
    return bad(fmt::format("noise_stddev has {} entries, expected 0 or {} finite ones ≥ 0",
                           noise_stddev.size(), n));
  if (!(rtol > 0 && rtol < 1)) return bad(fmt::format("rtol = {} must be in (0, 1)", rtol));
  if (!(atol > 0 && std::isfinite(atol))) return bad(fmt::format("atol = {} must be > 0", atol));
  if (record_every < 1) return bad(fmt::format("record_every = {} must be ≥ 1", record_every));
  if (!(divergence_norm > 0)) return bad("divergence_norm must be > 0");
  return true;
}

const char* SampledRunStatusToString(SampledRunStatus status) {
  switch (status) {
    case SampledRunStatus::kCompleted:
      return "completed";
    case SampledRunStatus::kDiverged:
      return "diverged";
    case SampledRunStatus::kIntegratorFailure:
      return "integrator_failure";
  }
  return "unknown";
}

std::string SampledRunResult::BriefReport(const std::string& time_unit) const {
  return fmt::format(
      "{} at t = {:.6g} {} (Ts = {:g} {}, {} samples): {}, lambda = {:.6g}, max|u| = {:.6g}, "
      "arrivals {}, restarts {}, faults 0x{:x}, plant steps {} ({} rejected){}",
      SampledRunStatusToString(status), t_end, time_unit, sample_period, time_unit, samples_run,
      arrived ? fmt::format("arrived at {:.6g} {}", t_arrival, time_unit) : std::string("not arrived"),
      lambda_end, max_abs_u, arrivals, restarts, faults, steps, rejected,
      message.empty() ? "" : " — " + message);
}

SampledHomotopySimulator::SampledHomotopySimulator(const HomotopyProblem& problem)
    : problem_(problem), c_(std::make_unique<Compiled>()) {
  const AffineModel& plant = problem.plant;
  const AffineModel& model = problem.model;
  c_->system = std::make_unique<HomotopySystem>(model, problem.fl);
  const HomotopySystem& hs = *c_->system;
  c_->n = plant.n();
  c_->m_u = plant.m();
  c_->m = model.m();
  const SourcePosition where = problem.settings.where;
  if (hs.n() > kN || hs.m() > kM || hs.nz() > kNZ || hs.r_max() > kR) {
    throw InputError(where, fmt::format("the sampled runtime controller holds at most {} states, "
                                        "{} outputs, {} companion states and r_max = {}; this "
                                        "problem has {}, {}, {} and {}",
                                        kN, kM, kNZ, kR, hs.n(), hs.m(), hs.nz(), hs.r_max()));
  }
  c_->shape.n = hs.n();
  c_->shape.m = hs.m();
  c_->shape.nz = hs.nz();
  c_->shape.r_max = hs.r_max();
  for (int j = 0; j < hs.m(); ++j) c_->shape.relative_degree[j] = hs.r()[static_cast<size_t>(j)];

  // Plant F(x, u) = f + g u and ∂F/∂x, symbolic.
  const int n = c_->n, m_u = c_->m_u;
  std::vector<GiNaC::symbol> xu = plant.x;
  xu.insert(xu.end(), plant.u.begin(), plant.u.end());
  std::vector<GiNaC::ex> F(static_cast<size_t>(n)), J;
  for (int k = 0; k < n; ++k) {
    GiNaC::ex fk = plant.f[static_cast<size_t>(k)];
    for (int i = 0; i < m_u; ++i) fk += plant.g(k, i) * plant.u[static_cast<size_t>(i)];
    F[static_cast<size_t>(k)] = fk;
  }
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) J.push_back(F[static_cast<size_t>(r)].diff(plant.x[static_cast<size_t>(c)]));
  c_->rhs = model::Tape::Compile(F, xu);
  c_->jacobian = model::Tape::Compile(J, xu);
  c_->outputs = model::Tape::Compile(plant.h, plant.x);
  if (problem.cascade()) c_->inner = InnerLoopTape(problem);
}

namespace {

// What the inner loop needs of the problem: a cascade, one plant input per inner state (g_I
// square), and no more of them than the runtime's storage. @throws InputError otherwise.
void CheckInnerLoop(const HomotopyProblem& problem) {
  const SourcePosition where = problem.settings.where;
  const std::size_t inner = problem.settings.inner_states.size(), m_u = problem.plant.u.size();
  if (!problem.cascade()) throw InputError(where, "the problem has no homotopy.inner_loop");
  if (inner != m_u) {
    throw InputError(where, fmt::format("the inner loop needs one plant input per inner state "
                                        "(found {} states and {} inputs)",
                                        inner, m_u));
  }
  if (inner > static_cast<std::size_t>(kSampledMaxOutputs)) {
    throw InputError(where, fmt::format("the inner loop has {} states; at most {} are supported",
                                        inner, kSampledMaxOutputs));
  }
}

}  // namespace

model::Tape InnerLoopTape(const HomotopyProblem& problem) {
  CheckInnerLoop(problem);
  const AffineModel& plant = problem.plant;
  const std::vector<int>& inner = problem.settings.inner_states;
  const int m_u = static_cast<int>(plant.u.size());
  std::vector<GiNaC::ex> out;
  for (int i : inner) out.push_back(plant.f[static_cast<size_t>(i)]);
  for (int i : inner)
    for (int j = 0; j < m_u; ++j) out.push_back(plant.g(i, j));
  return model::Tape::Compile(out, plant.x);
}

InnerLoopParams RuntimeInnerLoopParams(const HomotopyProblem& problem, double Ts) {
  CheckInnerLoop(problem);
  const SourcePosition where = problem.settings.where;
  const std::vector<int>& inner = problem.settings.inner_states;
  InnerLoopParams p;
  p.inputs = static_cast<int>(inner.size());
  p.states = static_cast<int>(problem.plant.x.size());
  p.sample_period = Ts;
  for (int j = 0; j < p.inputs; ++j) {
    p.inner_state[j] = inner[static_cast<size_t>(j)];
    p.kp[j] = problem.settings.inner_kp(j);
    p.ki[j] = problem.settings.inner_ki(j);
    const double limit = problem.settings.inner_input_limit.size() > j ? problem.settings.inner_input_limit(j) : 0.0;
    p.u_limit[j] = std::isfinite(limit) ? limit : 0.0;  // 0: none
  }
  if (!runtime::IsValid(p)) {
    throw InputError(where, fmt::format("the inner loop's parameters are invalid at Ts = {} {}", Ts,
                                        problem.spec.time_unit));
  }
  return p;
}

SampledHomotopySimulator::~SampledHomotopySimulator() = default;

RuntimeParams RuntimeControllerParams(const HomotopyProblem& problem, double Ts) {
  const HomotopySpec& s = problem.settings;
  if (!(Ts > 0) || !std::isfinite(Ts)) {
    throw InputError(s.where, fmt::format("the sample period must be > 0 and finite, found {}", Ts));
  }
  if (!(s.alpha * Ts < 1)) {
    throw InputError(s.where,
                     fmt::format("alpha * Ts = {} * {} must be < 1 (one sample may not move more "
                                 "than a unit path length along the continuation curve)",
                                 s.alpha, Ts));
  }
  if (s.outer_gain.size() > static_cast<std::size_t>(kR) || s.u_max.size() > kM) {
    throw InputError(s.where, fmt::format("the runtime controller holds at most {} outputs and "
                                          "r_max = {}",
                                          kM, kR));
  }
  const SwitchingOptions switching;  // the continuous simulator's defaults
  RuntimeParams p{};
  p.alpha = s.alpha;
  for (std::size_t k = 0; k < s.outer_gain.size(); ++k) p.outer_gain[k] = s.outer_gain[k];
  for (Eigen::Index i = 0; i < s.u_max.size(); ++i) p.u_max[i] = s.u_max(i);
  p.sample_period = Ts;
  p.sigma_ref = problem.sigma_ref;
  p.landing_band = switching.landing_band;
  p.enter_conditioning = switching.enter_conditioning;
  p.leave_conditioning = switching.leave_conditioning;
  p.u_margin = switching.u_margin;
  p.rank_tol = 1e-12;
  p.outer_integral_gain = s.outer_integral_gain;
  p.landing_retry_delay = switching.landing_retry_delay;  // 0: 1/α, in both
  p.max_switches = switching.max_switches;
  const HomotopyRunOptions run_defaults;  // rule 6 as the continuous simulator's
  p.rest_rate = run_defaults.rest_rate;
  p.rest_window = run_defaults.rest_window;  // 0: 10/α, in both
  return p;
}

SampledRunResult SampledHomotopySimulator::Run(const SampledRunOptions& o) {
  const int n = c_->n, m_u = c_->m_u, m = c_->m;
  std::string error;
  if (!o.IsValid(n, &error)) throw PreconditionError("SampledHomotopySimulator: " + error);
  const double Ts = o.sample_period > 0 ? o.sample_period : problem_.settings.sample_period;
  const HomotopySystem& hs = *c_->system;
  std::vector<double> controller_work(hs.tape().workspace_size());
  Controller controller(RuntimeControllerParams(problem_, Ts), c_->shape,
                        TapeEvaluator{&hs.tape(), controller_work.data()});
  if (!controller.valid()) {
    throw PreconditionError("SampledHomotopySimulator: the runtime controller rejects the "
                                "parameters (check alpha, gains, u_max and Ts)");
  }
  const bool cascade = problem_.cascade();
  std::vector<double> inner_work(cascade ? c_->inner.workspace_size() : 0);
  InnerLoop inner_loop(cascade ? RuntimeInnerLoopParams(problem_, Ts) : InnerLoopParams{},
                       TapeEvaluator{&c_->inner, inner_work.data()});
  const std::vector<int>& outer = problem_.outer_states;

  sim::DisturbanceSignal noise;
  if (o.noise_stddev.size() == n && o.noise_stddev.maxCoeff() > 0) {
    sim::DisturbanceChannel channel;
    channel.distribution = sim::Distribution::kGaussian;
    channel.amplitude.assign(o.noise_stddev.data(), o.noise_stddev.data() + n);
    channel.hold = Ts;
    noise = sim::DisturbanceSignal(channel, o.t_final, o.seed, /*stream=*/7);
  }

  HeldInputPlant plant(c_->rhs, c_->jacobian, n, m_u);
  sim::RosenbrockOptions ro;
  ro.rtol = o.rtol;
  ro.atol = Eigen::VectorXd::Constant(n, o.atol);
  ro.max_steps = 100000000;
  sim::Rodas4 integrator(n, ro);

  Eigen::VectorXd x = o.x0.size() == n ? o.x0 : problem_.settings.x0;
  std::vector<double> measured(static_cast<size_t>(n)), xo(kN), command(kM), u(static_cast<size_t>(m_u));
  std::vector<double> y(static_cast<size_t>(m)), out_work(c_->outputs.workspace_size());

  SampledRunResult result;
  result.sample_period = Ts;
  const long samples = static_cast<long>(std::floor(o.t_final / Ts + 1e-9));
  double h = 0;
  for (long k = 0; k <= samples; ++k) {
    const double t = k * Ts;
    for (int i = 0; i < n; ++i) measured[static_cast<size_t>(i)] = x(i);
    if (noise.active()) {
      const double* v = noise.Value(noise.Interval(t));
      for (int i = 0; i < n; ++i) measured[static_cast<size_t>(i)] += v[i];
    }
    Eigen::VectorXd offset;
    if (o.reference_offset) offset = o.reference_offset(t);
    for (std::size_t i = 0; i < outer.size(); ++i) {
      const int at = outer[i];
      xo[i] = measured[static_cast<size_t>(at)] + (offset.size() == n ? offset(at) : 0.0);
    }
    const runtime::HomotopyMode mode_before = controller.mode();
    const double lambda_before = controller.lambda();
    double dy[kM];
    const bool perturbed = static_cast<bool>(o.output_perturbation);
    if (perturbed) {
      const Eigen::VectorXd d = o.output_perturbation(t);
      for (int j = 0; j < m; ++j) dy[j] = d.size() == m ? d(j) : 0.0;
    }
    unsigned faults = controller.update(xo.data(), command.data(), perturbed ? dy : nullptr);
    if (cascade) {
      faults |= inner_loop.update(command.data(), measured.data(), u.data());  // ν = PI(r − x̃_I), u = g_I⁻¹(ν − f_I)
    } else {
      for (int i = 0; i < m_u; ++i) u[static_cast<size_t>(i)] = command[static_cast<size_t>(i)];
    }
    result.faults |= faults;
    if (!result.arrived && controller.mode() == runtime::HomotopyMode::kPlain) {
      result.arrived = true;
      result.t_arrival = t;
    }
    for (int i = 0; i < m_u; ++i)
      result.max_abs_u = std::max(result.max_abs_u, std::fabs(u[static_cast<size_t>(i)]));
    for (int j = 0; j < m; ++j)
      result.max_abs_command =
          std::max(result.max_abs_command, std::fabs(command[static_cast<size_t>(j)]));
    c_->outputs.Evaluate(x.data(), y.data(), out_work.data());
    if (k % o.record_every == 0 || k == samples) {
      SampledSample s;
      s.t = t;
      s.mode = mode_before;
      s.lambda = lambda_before;
      s.x = x;
      s.y = Eigen::Map<const Eigen::VectorXd>(y.data(), m);
      s.command = Eigen::Map<const Eigen::VectorXd>(command.data(), m);
      s.u = Eigen::Map<const Eigen::VectorXd>(u.data(), m_u);
      s.faults = faults;
      result.samples.push_back(std::move(s));
    }
    result.samples_run = k + 1;
    result.t_end = t;
    result.x_end = x;
    result.y_end = Eigen::Map<const Eigen::VectorXd>(y.data(), m);
    result.lambda_end = lambda_before;
    if (k == samples) break;
    plant.SetInput(u.data(), m_u);
    double t_reached = t;
    const sim::Rodas4::Status st = integrator.Integrate(plant, t, t + Ts, x.data(), &h, &t_reached);
    if (st != sim::Rodas4::Status::kOk) {
      result.status = SampledRunStatus::kIntegratorFailure;
      result.message = fmt::format("Rodas4: {} at t = {:.9g} {}", sim::Rodas4::StatusToString(st), t_reached,
                                   problem_.spec.time_unit);
      result.t_end = t_reached;
      result.x_end = x;
      break;
    }
    if (!x.allFinite() || x.cwiseAbs().maxCoeff() > o.divergence_norm) {
      result.status = SampledRunStatus::kDiverged;
      result.message =
          fmt::format("max |x_i| > {:g} at t = {:.9g} {}", o.divergence_norm, t + Ts, problem_.spec.time_unit);
      result.t_end = t + Ts;
      result.x_end = x;
      break;
    }
  }
  if (result.message.empty()) result.status = SampledRunStatus::kCompleted;
  result.arrivals = controller.arrivals();
  result.restarts = controller.restarts();
  result.steps = integrator.stats().steps;
  result.rejected = integrator.stats().rejected;
  return result;
}

}  // namespace stabilis::homotopy
