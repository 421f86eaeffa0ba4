#include "stabilis/pipeline/simulate_stage.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

#include "stabilis/model/design_hash.hpp"
#include "stabilis/model/error.hpp"
#include "stabilis/model/pole_list.hpp"
#include "stabilis/report/json_values.hpp"
#include "stabilis/report/markdown.hpp"

namespace stabilis::pipeline {
namespace {

using nlohmann::json;
using report::DoubleToJson;

json StatisticToJson(const sim::Statistic& s) {
  return {{"count", s.count}, {"mean", DoubleToJson(s.mean)}, {"std", DoubleToJson(s.std)},
          {"min", DoubleToJson(s.min)}, {"max", DoubleToJson(s.max)}};
}

json MetricsToJson(const sim::RunMetrics& m) {
  json j = {{"rmse", DoubleToJson(m.rmse)},
            {"settled", m.settled},
            {"settling_time", DoubleToJson(m.settling_time)},
            {"overshoot_percent", DoubleToJson(m.overshoot_percent)},
            {"max_abs_u", DoubleToJson(m.max_abs_u)}};
  j["certificate_check"] = {{"checked", m.claim_checked},
                            {"initial_in_region", m.initial_in_region},
                            {"max_region_level", DoubleToJson(m.max_region_level)},
                            {"max_envelope_ratio", DoubleToJson(m.max_envelope_ratio)},
                            {"held", m.claim_held}};
  return j;
}

json RunToJson(const sim::SimulationResult& r) {
  return {{"status", sim::SimulationStatusToString(r.status)},
          {"message", r.message},
          {"integrator", sim::IntegratorToString(r.integrator)},
          {"t_end", DoubleToJson(r.t_end)},
          {"x_end", report::VectorToJson(r.x_end)},
          {"rmse", DoubleToJson(r.rmse)},
          {"max_abs_u", DoubleToJson(r.max_abs_u)},
          {"controller_faults", r.controller_faults},
          {"steps", r.stats.steps},
          {"rhs_evaluations", r.stats.rhs_evaluations},
          {"jacobian_evaluations", r.stats.jacobian_evaluations},
          {"segments", r.stats.segments},
          {"solver_warnings", r.stats.solver_warnings},
          {"first_solver_warning", r.stats.first_solver_warning}};
}

json ChannelToJson(const sim::DisturbanceChannel& c) {
  return {{"distribution", sim::DistributionToString(c.distribution)},
          {"amplitude", c.amplitude},
          {"hold", DoubleToJson(c.hold)},
          {"active", c.active()}};
}

ControllerRuns RunController(const sim::ClosedLoopSimulator& simulator, sim::Controller& controller,
                             const sim::SimulationSpec& s, const sim::CertificateClaim* claim, int runs,
                             const SimulateRequest& request, const std::string& label) {
  ControllerRuns out;
  out.description = controller.Describe(s.options.time_unit);
  out.nominal = simulator.Run(controller, s.x0, s.options, s.seed);
  out.nominal_metrics = sim::ComputeMetrics(out.nominal, simulator.x_star(), s.metrics, claim);
  sim::SimulationOptions quiet = s.options;
  quiet.input.amplitude.assign(quiet.input.amplitude.size(), 0.0);
  quiet.state.amplitude.assign(quiet.state.amplitude.size(), 0.0);
  quiet.record = false;
  out.noise_free = simulator.Run(controller, s.x0, quiet, s.seed);
  sim::MonteCarloOptions mc;
  mc.runs = runs;
  mc.first_seed = s.seed;
  mc.metrics = s.metrics;
  mc.claim = claim;
  if (request.progress) mc.progress = [&request, &label](int done, int total) { request.progress(label, done, total); };
  sim::SimulationOptions mc_options = s.options;
  mc_options.output_step = std::max(mc_options.output_step, s.options.t_final / 2000);  // metrics grid
  out.monte_carlo = sim::RunMonteCarlo(simulator, controller, s.x0, mc_options, mc);
  return out;
}

json ControllerRunsToJson(const ControllerRuns& r) {
  const auto& mc = r.monte_carlo;
  return {{"controller", r.description},
          {"nominal", RunToJson(r.nominal)},
          {"nominal_metrics", MetricsToJson(r.nominal_metrics)},
          {"noise_free", RunToJson(r.noise_free)},
          {"monte_carlo",
           {{"runs", mc.runs},
            {"threads", mc.threads},
            {"failed", mc.failed},
            {"settled", mc.settled},
            {"rmse", StatisticToJson(mc.rmse)},
            {"settling_time", StatisticToJson(mc.settling_time)},
            {"overshoot_percent", StatisticToJson(mc.overshoot_percent)},
            {"max_abs_u", StatisticToJson(mc.max_abs_u)},
            {"certificate_claims_checked", mc.claims_checked},
            {"certificate_claims_held", mc.claims_held}}}};
}

}  // namespace

sim::DisturbanceChannel UniformWithinBound(double bound, int dimension, double hold) {
  sim::DisturbanceChannel c;
  c.distribution = sim::Distribution::kUniformSymmetric;
  c.amplitude.assign(static_cast<std::size_t>(dimension), bound / std::sqrt(static_cast<double>(dimension)));
  c.hold = hold;
  return c;
}

bool ChannelWithinBound(const sim::DisturbanceChannel& c, double bound) {
  if (!c.active()) return true;
  if (c.distribution == sim::Distribution::kGaussian) return false;  // unbounded
  double sq = 0;
  for (double a : c.amplitude) sq += a * a;
  return std::sqrt(sq) <= bound * (1 + 1e-12);
}

std::string UseCertifiedDisturbances(const model::PlantSpec& spec, const std::optional<sim::SimulationSpec>& simulation,
                                     double hold, const std::string& hold_words, sim::SimulationOptions* options) {
  const model::UncertaintySpec& u = spec.uncertainty;
  if (simulation && ChannelWithinBound(simulation->options.input, u.input_norm) &&
      ChannelWithinBound(simulation->options.state, u.state_norm)) {
    options->input = simulation->options.input;
    options->state = simulation->options.state;
    return "the simulation section's disturbances (they lie in the certified class)";
  }
  if (u.input_norm > 0) options->input = UniformWithinBound(u.input_norm, spec.m(), hold);
  if (u.state_norm > 0) options->state = UniformWithinBound(u.state_norm, spec.n(), hold);
  return u.input_norm > 0 || u.state_norm > 0 ? "uniform draws of the spec's uncertainty bounds" + hold_words
                                              : "none (the spec has no uncertainty)";
}

ClaimCoverage CertificateClaimFor(const model::PlantSpec& spec, const report::DesignArtifact& d,
                                  const sim::SimulationOptions& options) {
  ClaimCoverage out;
  if (!d.Certified()) {
    out.scope = "no certified region";
    return out;
  }
  if (!ChannelWithinBound(options.input, spec.uncertainty.input_norm) ||
      !ChannelWithinBound(options.state, spec.uncertainty.state_norm)) {
    out.scope = "not checked: the simulated disturbances exceed the spec's uncertainty bounds the certificate assumes";
    return out;
  }
  sim::CertificateClaim claim;
  claim.certified = true;
  const certify::Certificate& c = *d.certificate;
  claim.R = c.R;
  claim.c = c.region_c;
  claim.mu = c.mu;
  claim.phi = c.phi;
  claim.eps = c.eps;
  out.claim = claim;
  out.scope = "the simulated disturbances lie in the certified class";
  return out;
}

bool SimulationOutcome::ok() const {
  return proposed.nominal.status == sim::SimulationResult::Status::kOk &&
         (!baseline || baseline->nominal.status == sim::SimulationResult::Status::kOk);
}

void RequireDesignOfSpec(const report::DesignArtifact& design, const model::PlantSpec& spec,
                         const std::string& design_name) {
  const model::SpecMatch match = model::MatchSpecHashes(spec, design.spec.sha256, design.spec.design_sha256);
  if (match.same) return;
  throw InputError({design_name, 0, 0}, "this design was made from another version of the spec: " + match.detail);
}

SimulationOverrides ParseSimulationOverrides(const model::PlantSpec& spec, const std::optional<std::string>& x0_text,
                                             const std::optional<std::string>& t_final_text) {
  SimulationOverrides out;
  if (x0_text) {
    const model::RealList list = model::ParseRealList(*x0_text, "--x0");
    const Eigen::Index n = spec.n(), count = list.values.size();
    if (count != n && count != 1) {
      std::string names;
      for (const model::Variable& v : spec.states) names += (names.empty() ? "" : ", ") + v.name;
      const int column = count > n ? list.columns[static_cast<std::size_t>(n)] : static_cast<int>(x0_text->size()) + 1;
      throw InputError({"--x0", 1, column}, fmt::format("{} values given, expected {} (one per state: {}) or one value "
                                                        "for every state",
                                                        count, n, names));
    }
    out.x0 = count == 1 ? Eigen::VectorXd::Constant(n, list.values(0)) : list.values;
  }
  if (t_final_text) {
    const model::RealList list = model::ParseRealList(*t_final_text, "--t-final");
    if (list.values.size() != 1) {
      throw InputError({"--t-final", 1, list.columns[1]},
                       fmt::format("expected one number (the duration), found {}", list.values.size()));
    }
    if (!(list.values(0) > 0)) {
      throw InputError({"--t-final", 1, list.columns[0]},
                       fmt::format("t_final must be > 0, found {}", *t_final_text));
    }
    out.t_final = list.values(0);
  }
  return out;
}

SimulationOutcome RunSimulations(const LoadedPlant& p, const report::DesignArtifact& d, const SimulateRequest& request) {
  SimulationOutcome out;
  const auto spec = sim::ReadSimulationSpec(p.spec);
  if (!spec) throw InputError({p.spec.file, 1, 1}, "the spec has no 'simulation' section");
  out.spec = *spec;
  json overridden = json::object();  // the spec's values that the request replaced
  if (const auto& x0 = request.overrides.x0) {
    if (x0->size() != p.spec.n()) {
      throw InputError({"--x0", 0, 0}, fmt::format("{} values given, expected {} (one per state)", x0->size(), p.spec.n()));
    }
    overridden["x0"] = report::VectorToJson(out.spec.x0);
    out.spec.x0 = *x0;
  }
  if (const auto& t_final = request.overrides.t_final) {
    sim::SimulationOptions& o = out.spec.options;
    overridden["t_final"] = DoubleToJson(o.t_final);
    o.t_final = *t_final;
    o.output_step = std::min(o.output_step, o.t_final);  // at least one step within the shorter run
    std::string error;
    if (!o.IsValid(p.spec.n(), p.spec.m(), &error)) {
      throw InputError({"--t-final", 0, 0}, fmt::format("with t_final = {:g} the simulation is not valid: {}", o.t_final, error));
    }
  }
  const sim::SimulationSpec& s = out.spec;
  // With no disturbance every seed gives the same run: the Monte Carlo is one run, and says so.
  const bool random = s.options.input.active() || s.options.state.active();
  const int runs = !random ? 1 : request.runs > 0 ? request.runs : s.monte_carlo;
  const Eigen::MatrixXd& K = d.controller.K;
  if (K.rows() != p.spec.m() || K.cols() != p.spec.n()) {
    throw InputError({p.spec.file, 1, 1}, "the design's gains do not fit this plant");
  }
  const report::DesignLimits limits = d.LimitsOrNone();
  sim::StateFeedbackData fb{K, d.x_star, d.u_star, limits.u_min, limits.u_max, limits.rate_limit, limits.sample_period};
  sim::RuntimeStateFeedback proposed(fb);
  const sim::ClosedLoopSimulator simulator(*p.model, d.x_star);
  const ClaimCoverage coverage = CertificateClaimFor(p.spec, d, s.options);
  out.proposed = RunController(simulator, proposed, s, coverage.claim ? &*coverage.claim : nullptr, runs, request,
                               "proposed (Monte Carlo)");

  if (const auto b = sim::ReadBaselineSpec(p.spec)) {
    sim::SlidingModeData smc{b->C, b->rho, b->phi, d.x_star, d.u_star, limits.u_min, limits.u_max};
    sim::SlidingModeController baseline(smc);
    out.baseline = RunController(simulator, baseline, s, nullptr, runs, request, "sliding mode (Monte Carlo)");
  }

  json& doc = out.document;
  doc["schema"] = "stabilis.simulation";
  doc["schema_version"] = 1;
  doc["generator"] = report::GeneratorToJson(request.command);
  doc["spec"] = report::SpecReferenceToJson(p.spec);
  doc["setup"] = {{"x0", report::VectorToJson(s.x0)},
                  {"time_unit", p.spec.time_unit},  // the unit of every time in this document
                  {"t_final", DoubleToJson(s.options.t_final)},
                  {"output_step", DoubleToJson(s.options.output_step)},
                  {"rtol", DoubleToJson(s.options.rtol)},
                  {"atol", DoubleToJson(s.options.atol)},
                  {"input_disturbance", ChannelToJson(s.options.input)},
                  {"state_disturbance", ChannelToJson(s.options.state)},
                  {"seed", s.seed},
                  {"monte_carlo_runs", runs},
                  {"random", random},
                  {"settling_band", DoubleToJson(s.metrics.settling_band)},
                  {"integrator", sim::IntegratorToString(s.options.integrator)},
                  {"integrator_runs", sim::DescribeIntegrator(out.proposed.nominal.integrator)},
                  {"integrator_noise_free", sim::DescribeIntegrator(out.proposed.noise_free.integrator)},
                  {"rmse_definition", "sqrt((1/T) * integral_0^T |x - x*|^2 dt)"},
                  {"overridden", overridden}};
  doc["proposed"] = ControllerRunsToJson(out.proposed);
  doc["proposed"]["certificate_scope"] = coverage.scope;
  if (out.baseline) doc["baseline"] = ControllerRunsToJson(*out.baseline);
  return out;
}

std::string TrajectoryCsv(const sim::Trajectory& tr, const LoadedPlant& p) {
  std::string s = "t";
  for (const auto& name : p.model->state_names()) s += "," + name;
  for (const auto& name : p.model->input_names()) s += "," + name;
  s += "\n";
  for (size_t k = 0; k < tr.size(); ++k) {
    s += fmt::format("{:.17g}", tr.t[k]);
    for (int i = 0; i < tr.n; ++i) s += fmt::format(",{:.17g}", tr.X(k, i));
    for (int j = 0; j < tr.m; ++j) s += fmt::format(",{:.17g}", tr.U(k, j));
    s += "\n";
  }
  return s;
}

}  // namespace stabilis::pipeline
