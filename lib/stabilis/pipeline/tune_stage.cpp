#include "stabilis/pipeline/tune_stage.hpp"

#include <optional>
#include <utility>

#include "stabilis/certify/certificate_spec.hpp"
#include "stabilis/certify/certified_pick.hpp"
#include "stabilis/certify/moving_equilibrium.hpp"
#include "stabilis/certify/robust_certificate.hpp"
#include "stabilis/design/controller_spec.hpp"
#include "stabilis/model/error.hpp"
#include "stabilis/pipeline/design_stage.hpp"
#include "stabilis/homotopy/homotopy_simulation.hpp"
#include "stabilis/report/design_json.hpp"
#include "stabilis/report/guarantee.hpp"
#include "stabilis/report/homotopy_design_json.hpp"
#include "stabilis/report/json_values.hpp"
#include "stabilis/report/markdown.hpp"
#include "stabilis/report/svg_plot.hpp"
#include "stabilis/certify/sampled_certificate.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

namespace stabilis::pipeline {

TuneOutcome TuneDesign(const LoadedPlant& p, const TuneRequest& request) {
  auto controller = design::ReadControllerSpec(p.spec);
  if (!controller) throw InputError({p.spec.file, 1, 1}, "the spec has no 'controller' section");
  const certify::CertificateSpec cert_spec = CertificateSpecOf(p);
  const bool pick = request.parameter == TuneParameter::kEigenvalues;
  if (pick) controller->mode = design::DesignMode::kPick;  // keeps the spec's pick options if it had them

  TuneOutcome out;
  std::optional<analysis::ControllabilityReport> controllability;  // ComputeDesign's, when it ran
  if (pick) {
    out.design = design::DesignController(*controller, p.lin.A, p.lin.B, DesignOptionsFor(p));
  } else {
    // ψ is tuned for the gains `design` ships: a spec's certified pick (controller.pick with a
    // certified objective) included, which DesignController alone does not run.
    DesignRequest design_request;
    design_request.certificate = false;
    design_request.command = request.command;
    DesignOutcome shipped = ComputeDesign(p, design_request);
    out.design = std::move(shipped.design);
    controllability = std::move(shipped.controllability);
  }
  if (!controllability) controllability = analysis::AnalyzeControllability(p.lin.A, p.lin.B);
  const design::Design& d = out.design;
  report::TuningRecord tuning;
  if (pick) {
    tuning.param = "eigenvalues";
    tuning.optimizer = d.pick->optimizer;
    tuning.evaluations = d.pick->evaluations;
    tuning.objective = design::PickObjectiveToString(d.pick->objective);
    tuning.objective_before = d.pick->objective_before;
    tuning.objective_after = d.pick->objective_after;
    tuning.bounds_respected = d.pick->bounds_respected;
  }
  certify::CertificateOptions copt;
  copt.psi = cert_spec.psi.value_or(0.0);
  copt.eta_form = cert_spec.eta_form;
  const bool ranges = !p.spec.UncertainParameters().empty();
  if (pick && request.robust_margin) {
    if (!ranges) {
      throw InputError({p.spec.file, 1, 1}, "--objective robust_margin needs parameters with a range or tolerance in "
                                            "the spec (there are none)");
    }
    BeginStage(request.progress, "pick gains and psi for the largest robustness margin");
    certify::CertifiedPickOptions cpo;
    cpo.objective = certify::CertifiedObjective::kMaxRobustMargin;
    cpo.bounds = controller->pick;
    cpo.equilibrium_shift_limits = controller->equilibrium_shift_limits;
    const certify::CertifiedPickResult r = certify::PickCertifiedGains(
        MakeClosedLoopModel(p, out.design), p.lin.A, p.lin.B, out.design.mask, out.design.K,
        -out.design.spectrum.spectral_abscissa, cert_spec.S, cpo);
    AdoptCertifiedPick(r, p, &out.design);
    if (r.certificate.certified) copt.psi = r.psi;
    tuning.objective = certify::CertifiedObjectiveToString(cpo.objective);
    tuning.optimizer = r.optimizer;
    tuning.evaluations = r.evaluations;
    tuning.objective_before = r.objective_before;
    tuning.objective_after = r.objective_after;
    tuning.message = r.message;
  }
  certify::ClosedLoopModel cl = MakeClosedLoopModel(p, d);
  // The certificate of the tuned design, with the spec's shape: about x*, or about x_e(p).
  const auto certify_as_designed = [&](const certify::CertificateOptions& o) {
    return CertifyAboutTheEquilibrium(&cl, p, d, o, request.command,
                                      [&](const certify::ClosedLoopModel& l, const certify::CertificateOptions& with) {
                                        return CertifyWithTheSpecsShape(l, cert_spec, with);
                                      });
  };
  if (request.parameter == TuneParameter::kPsi) {
    certify::PsiTuningOptions topt;
    topt.objective = request.objective;
    // Each evaluation is a whole region search: use the (fast) interval proof alone while
    // searching, then certify the chosen ψ with the estimate too.
    certify::CertificateOptions search = copt;
    search.estimate = false;
    if (request.progress) {
      topt.progress = [&request](int done, int budget) { request.progress("tune psi", done, budget); };
    }
    out.psi = certify::TunePsi(cl, cert_spec.S, search, topt);
    // As `design` certifies: about x* first, about each plant's own equilibrium x_e(p) when no ψ
    // certifies the form about x* (a spec with ranges whose plants do not all rest at x*).
    if (!out.psi->ok) {
      if (const std::optional<certify::ClosedLoopModel> moving = certify::MovingFormOf(cl)) {
        certify::PsiTuningResult about_x_e = certify::TunePsi(*moving, cert_spec.S, search, topt);
        if (about_x_e.ok) out.psi = std::move(about_x_e);
      }
    }
    BeginStage(request.progress, "certify the chosen psi");
    const certify::PsiTuningResult& r = *out.psi;
    tuning.param = "psi";
    tuning.objective = certify::PsiObjectiveToString(topt.objective);
    tuning.optimizer = r.optimizer;
    tuning.evaluations = r.evaluations;
    tuning.ok = r.ok;
    tuning.psi_best = r.psi_best;
    tuning.objective_best = r.eps_best;
    tuning.psi_max = r.psi_max;
    tuning.interior_minimum = r.interior_minimum;
    tuning.curve = r.eps_curve;
    tuning.message = r.message;
    copt.psi = r.psi_best;
    // No admissible ψ: nothing was solved, so there is no certificate to write (not a
    // "numerical failure" with ψ = 0 and an empty R).
    if (r.ok) out.certificate = certify_as_designed(copt);
  } else if (request.parameter == TuneParameter::kRegion) {
    BeginStage(request.progress, "tune psi and the shape for the largest certified ball");
    certify::CertificateOptions search = copt;
    search.estimate = false;
    out.region = certify::TuneRegion(cl, search);
    if (!out.region->ok) {  // as for ψ above
      if (const std::optional<certify::ClosedLoopModel> moving = certify::MovingFormOf(cl)) {
        certify::RegionTuningResult about_x_e = certify::TuneRegion(*moving, search);
        if (about_x_e.ok) out.region = std::move(about_x_e), cl = *moving;
      }
    }
    const certify::RegionTuningResult& r = *out.region;
    tuning.param = "region";
    tuning.objective = "ball_radius";
    tuning.optimizer = r.optimizer;
    tuning.evaluations = r.evaluations;
    tuning.ok = r.ok;
    tuning.psi_best = r.psi_best;
    tuning.objective_best = r.radius_best;
    tuning.psi_max = r.psi_max;
    tuning.interior_minimum = r.interior_maximum;
    tuning.curve = r.curve;
    tuning.message = r.message;
    if (r.psi_max > 0) {
      BeginStage(request.progress, "certify the chosen psi and shape");
      copt.psi = r.ok ? r.psi_best : r.psi_max / 2;
      out.certificate = certify::OptimizeCertificateShape(
          cl, ProvingOptions(p, d, copt, request.command, cl.moving_equilibrium ? &cl : nullptr));
    }
  } else {
    out.certificate = certify_as_designed(copt);
  }
  if (out.certificate && out.certificate->S_rule.empty()) {
    out.certificate->S_rule = certify::DescribeS(p.spec, p.point.x, cert_spec);
  }
  if (out.certificate && out.certificate->robust && out.certificate->R.size() > 0 &&
      out.certificate->lambda_min_R > 0) {
    certify::RobustMarginOptions margin;
    margin.search_common_R = true;
    out.certificate->robust->margin = certify::FindRobustMargin(cl, *out.certificate, copt, margin);
  }
  // A sampled controller's tuned design carries its sampled certificate, as `design` writes it
  // (about x*, with ranges each plant's departure from the nominal Φ in ζ̄).
  if (controller->sample_period > 0) out.sampled = CertifySampledAsDesigned(p, d, cl, request.command);
  out.artifact = report::MakeDesignArtifact(
      {&p.spec, p.model.get(), &p.point, &p.lin, &d, out.certificate ? &*out.certificate : nullptr, request.command,
       nullptr, {}, DesignStageWarnings(p, d, *controllability, cert_spec),
       out.sampled ? &*out.sampled : nullptr});
  out.artifact.tuning = tuning;
  return out;
}

SamplePeriodTuneOutcome TuneSamplePeriod(const LoadedPlant& p, const SamplePeriodTuneRequest& request) {
  const auto controller = design::ReadControllerSpec(p.spec);
  if (!controller) throw InputError({p.spec.file, 1, 1}, "the spec has no 'controller' section");
  // The gains `design` would ship (a certified pick included), without its certificates.
  DesignRequest design_request;
  design_request.certificate = false;
  design_request.command = request.command;
  const design::Design d = ComputeDesign(p, design_request).design;
  const certify::ClosedLoopModel cl = MakeClosedLoopModel(p, d);
  SamplePeriodTuneOutcome out;
  // The bisection starts from the spec's period, or from a tenth of the fastest closed-loop time constant.
  double fastest = 0;
  for (const auto& mode : d.spectrum.modes) fastest = std::max(fastest, std::abs(mode.eigenvalue));
  const double start = controller->sample_period > 0 ? controller->sample_period : 0.1 / std::max(fastest, 1e-12);
  certify::SampledCertificateOptions options;
  options.time_unit = p.spec.time_unit;
  BeginStage(request.progress, "largest certified sample period (bisection)");
  const certify::SampledCertificate first = certify::CertifySampledLoop(cl, p.lin.A, p.lin.B, start, options);
  out.largest_sample_period = first.largest_sample_period;
  nlohmann::json curve = nlohmann::json::array();
  report::PlotSeries region{"region radius", {}, {}}, ultimate{"ultimate radius at the samples", {}, {}},
      box{"|final box| (between samples)", {}, {}};
  if (out.ok()) {
    options.largest_period = false;
    const int points = std::max(3, request.points);
    for (int k = 1; k <= points; ++k) {
      const double Ts = out.largest_sample_period * k / points;
      const certify::SampledCertificate s = certify::CertifySampledLoop(cl, p.lin.A, p.lin.B, Ts, options);
      if (request.progress) request.progress("sample periods", k, points);
      SamplePeriodPoint pt;
      pt.sample_period = Ts;
      pt.status = certify::SampledStatusToString(s.status);
      if (s.status == certify::SampledCertificate::Status::kCertified) {
        pt.contraction = s.contraction;
        pt.region_radius = s.radius;
        pt.ultimate_radius = std::sqrt(s.ultimate_c / s.lambda_min_R);
        pt.final_box_norm = s.final_box.norm();
        region.x.push_back(1e3 * Ts), region.y.push_back(pt.region_radius);
        ultimate.x.push_back(1e3 * Ts), ultimate.y.push_back(pt.ultimate_radius);
        box.x.push_back(1e3 * Ts), box.y.push_back(pt.final_box_norm);
      }
      curve.push_back({{"sample_period", report::DoubleToJson(Ts)}, {"status", pt.status},
                       {"contraction", report::DoubleToJson(pt.contraction)},
                       {"region_radius", report::DoubleToJson(pt.region_radius)},
                       {"ultimate_radius", report::DoubleToJson(pt.ultimate_radius)},
                       {"final_box_norm", report::DoubleToJson(pt.final_box_norm)}});
      out.curve.push_back(pt);
    }
  }
  out.document = {{"schema", "stabilis.sample-period-tuning"},
                  {"schema_version", 1},
                  {"generator", report::GeneratorToJson(request.command)},
                  {"spec", report::SpecReferenceToJson(p.spec)},
                  {"controller_sample_period", report::DoubleToJson(controller->sample_period)},
                  {"largest_sample_period", report::DoubleToJson(out.largest_sample_period)},
                  {"note", "designer's figures at each period (the verifier proves a design at the spec's period); "
                           "radii in the norm of the state vector"},
                  {"curve", curve}};
  if (!region.x.empty()) {
    report::PlotSpec plot;
    plot.title = "sampled certificate against the sample period";
    plot.xlabel = p.spec.time_unit == "s" ? "Ts [ms]" : "Ts [1e-3 " + p.spec.time_unit + "]";
    plot.ylabel = "radius";
    plot.log_y = true;
    plot.series = {region, ultimate, box};
    out.svg = report::RenderSvg(plot);
  }
  return out;
}

AlphaTuneOutcome TuneHomotopyAlpha(const homotopy::HomotopyProblem& problem, const AlphaTuneRequest& request) {
  homotopy::AlphaTuningOptions options;
  options.alpha_min = request.alpha_min;
  options.alpha_max = request.alpha_max;
  options.curve_points = request.points;
  options.sample_period = problem.settings.sample_period;  // α·Ts < 1 for the exported controller
  if (request.progress) {
    options.progress = [&request](int done, int budget) { request.progress("tune alpha", done, budget); };
  }
  std::string error;
  if (!options.IsValid(&error)) throw PreconditionError(error);
  homotopy::HomotopySimulator simulator(problem.model, problem.fl, problem.settings.y_ref);
  AlphaTuneOutcome out;
  out.result = homotopy::TuneAlpha(simulator, homotopy::RunOptionsFromSpec(problem), options);
  out.document = report::AlphaTuningToJson(problem, out.result, request.command);
  return out;
}

std::string TuneOutcomeToText(const TuneOutcome& outcome, const std::string& spec_name) {
  const report::TuningRecord& tuning = *outcome.artifact.tuning;
  std::string out = fmt::format("tune {} of {}\n", tuning.param, spec_name);
  if (tuning.param == "region") {
    out += fmt::format("  largest certified ball: {:.6g} at psi = {:.6g} (psi_max = {:.6g}); {} shape searches by {}\n",
                       tuning.objective_best, tuning.psi_best, tuning.psi_max, tuning.evaluations, tuning.optimizer);
    out += "  " + tuning.message + "\n";
    if (outcome.certificate) {
      if (const std::string t = report::ShapeSearchText(*outcome.certificate); !t.empty()) out += "  at that psi: " + t + "\n";
    }
  } else if (tuning.param == "psi") {
    // The objective by its name: the finite-time bound ε_T (ε at the attracting level, which
    // ‖e‖² stays below after the finite time), or the region's ball radius.
    const bool region =
        tuning.objective == certify::PsiObjectiveToString(certify::PsiObjective::kMaximizeRegion);
    const std::string quantity = region ? "region radius" : "finite-time bound eps_T";
    out += fmt::format("  {}: psi = {:.6g} (psi_max = {:.6g}), {} {:.6g}; {} evaluations by {}\n",
                       tuning.objective, tuning.psi_best, tuning.psi_max, quantity,
                       tuning.objective_best, tuning.evaluations, tuning.optimizer);
    out += std::string("  ") +
           (tuning.interior_minimum ? "the optimum is interior: the " + quantity +
                                          " does not improve all the way to psi_max"
                                    : "the optimum is at an end of the range") +
           "\n";
    out += "  " + tuning.message + "\n";
  } else {
    out += fmt::format("  {} by {}: {:.6g} -> {:.6g} in {} evaluations\n", tuning.objective, tuning.optimizer,
                       tuning.objective_before, tuning.objective_after, tuning.evaluations);
    out += "  " + outcome.design.message + "\n";
  }
  out += outcome.certificate ? "certificate:\n  " + outcome.certificate->BriefReport() + "\n"
                             : "certificate: none (no admissible psi); design.json has no certificate section\n";
  if (outcome.certificate) {
    if (const std::string r = report::RobustText(*outcome.certificate); !r.empty()) out += "  robust: " + r + "\n";
  }
  return out;
}

std::string SamplePeriodTuneToText(const SamplePeriodTuneOutcome& outcome, const std::string& spec_name,
                                   const std::string& time_unit) {
  std::string out = fmt::format("tune sample_period of {}: the sampled (zero-order-hold) certificate against Ts\n",
                                spec_name);
  if (!outcome.ok()) {
    out += "  no period certifies a region\n";
  } else {
    out += fmt::format("  largest certified Ts: {:.6g} {}\n", outcome.largest_sample_period, time_unit);
    out += fmt::format("  {:>12}  {:>10}  {:>10}  {:>12}  {:>14}  {:>14}\n", "Ts [" + time_unit + "]", "status",
                       "||Phi||_R",
                       "region r", "ultimate r", "|final box|");
    for (const auto& pt : outcome.curve) {
      out += fmt::format("  {:>12.6g}  {:>10}  {:>10.6g}  {:>12.4g}  {:>14.4g}  {:>14.4g}\n", pt.sample_period,
                         pt.status, pt.contraction, pt.region_radius, pt.ultimate_radius, pt.final_box_norm);
    }
    out += "  (designer's figures at each Ts; stabilis verify proves a design at the spec's Ts)\n";
  }
  return out;
}

std::string AlphaTuneToText(const AlphaTuneOutcome& outcome, const std::string& spec_name,
                            const std::string& time_unit) {
  std::string out = fmt::format("tune alpha of {}: min time to lambda = 1 subject to max |u| <= u_max\n",
                                spec_name);
  out += fmt::format("  {:>12}  {:>16}  {:>12}  {:>12}  {}\n", "alpha", "time to lambda=1", "max|u|",
                     "max|u|/u_max", "");
  for (const auto& s : outcome.result.curve) {
    out += fmt::format("  {:>12.6g}  {:>16}  {:>12.6g}  {:>12.4g}  {}{}\n", s.alpha,
                       s.arrived ? fmt::format("{:.6g} {}", s.t_arrival, time_unit) : std::string("never"), s.max_abs_u,
                       s.max_u_ratio, s.feasible ? "feasible" : "infeasible",
                       s.arrived ? "" : fmt::format(" ({})", homotopy::HomotopyRunStatusToString(s.status)));
  }
  out += fmt::format("  {} evaluations by {}\n  {}\n", outcome.result.evaluations, outcome.result.optimizer,
                     outcome.result.message);
  return out;
}

}  // namespace stabilis::pipeline
