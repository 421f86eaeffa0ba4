#include "stabilis/pipeline/tune_stage.hpp"

#include "stabilis/certify/certificate_spec.hpp"
#include "stabilis/design/controller_spec.hpp"
#include "stabilis/model/error.hpp"
#include "stabilis/pipeline/design_stage.hpp"
#include "stabilis/homotopy/homotopy_simulation.hpp"
#include "stabilis/report/design_json.hpp"
#include "stabilis/report/homotopy_design_json.hpp"
#include "stabilis/report/json_values.hpp"

namespace stabilis::pipeline {

TuneOutcome TuneDesign(const LoadedPlant& p, const TuneRequest& request) {
  auto controller = design::ReadControllerSpec(p.spec);
  if (!controller) throw InputError({p.spec.file, 1, 1}, "the spec has no 'controller' section");
  const certify::CertificateSpec cert_spec = certify::ReadCertificateSpec(p.spec);
  const bool pick = request.parameter == TuneParameter::kEigenvalues;
  if (pick) controller->mode = design::DesignMode::kPick;  // keeps the spec's pick options if it had them

  TuneOutcome out;
  out.design = design::DesignController(*controller, p.lin.A, p.lin.B, DesignOptionsFor(p));
  const design::Design& d = out.design;
  nlohmann::json tuning;
  if (pick) {
    tuning = {{"param", "eigenvalues"},
              {"optimizer", d.pick->optimizer},
              {"evaluations", d.pick->evaluations},
              {"objective", design::PickObjectiveToString(d.pick->objective)},
              {"objective_before", report::DoubleToJson(d.pick->objective_before)},
              {"objective_after", report::DoubleToJson(d.pick->objective_after)},
              {"bounds_respected", d.pick->bounds_respected}};
  }
  certify::CertificateOptions copt;
  copt.psi = cert_spec.psi.value_or(0.0);
  copt.eta_form = cert_spec.eta_form;
  const certify::ClosedLoopModel cl = MakeClosedLoopModel(p, d);
  if (request.parameter == TuneParameter::kPsi) {
    certify::PsiTuningOptions topt;
    topt.objective = request.objective;
    // Each evaluation is a whole region search: use the (fast) interval proof alone while
    // searching, then certify the chosen ψ with the estimate too.
    certify::CertificateOptions search = copt;
    search.estimate = false;
    out.psi = certify::TunePsi(cl, cert_spec.S, search, topt);
    const certify::PsiTuningResult& r = *out.psi;
    nlohmann::json curve = nlohmann::json::array();
    for (const auto& [psi, value] : r.eps_curve) curve.push_back({report::DoubleToJson(psi), report::DoubleToJson(value)});
    tuning = {{"param", "psi"},
              {"objective", certify::PsiObjectiveToString(topt.objective)},
              {"optimizer", r.optimizer},
              {"evaluations", r.evaluations},
              {"ok", r.ok},
              {"psi_best", report::DoubleToJson(r.psi_best)},
              {"objective_best", report::DoubleToJson(r.eps_best)},
              {"psi_max", report::DoubleToJson(r.psi_max)},
              {"interior_minimum", r.interior_minimum},
              {"curve", curve},
              {"message", r.message}};
    copt.psi = r.psi_best;
    // No admissible ψ: nothing was solved, so there is no certificate to write (not a
    // "numerical failure" with ψ = 0 and an empty R).
    if (r.ok) out.certificate = certify::CertifyClosedLoop(cl, cert_spec.S, ProvingOptions(p, d, copt, request.command));
  } else {
    out.certificate = certify::CertifyClosedLoop(cl, cert_spec.S, ProvingOptions(p, d, copt, request.command));
  }
  report::DesignDocumentInput in{&p.spec, p.model.get(), &p.point, &p.lin, &d, out.certificate ? &*out.certificate : nullptr, request.command,
                                 nullptr, {}, DesignStageWarnings(p, d, analysis::AnalyzeControllability(p.lin.A, p.lin.B))};
  out.document = report::BuildDesignDocument(in);
  out.document["tuning"] = tuning;
  return out;
}

AlphaTuneOutcome TuneHomotopyAlpha(const homotopy::HomotopyProblem& problem, const AlphaTuneRequest& request) {
  homotopy::AlphaTuningOptions options;
  options.alpha_min = request.alpha_min;
  options.alpha_max = request.alpha_max;
  options.curve_points = request.points;
  options.sample_period = problem.settings.sample_period;  // α·Ts < 1 for the exported controller
  std::string error;
  if (!options.IsValid(&error)) throw PreconditionError(error);
  homotopy::HomotopySimulator simulator(problem.model, problem.fl, problem.settings.y_ref);
  AlphaTuneOutcome out;
  out.result = homotopy::TuneAlpha(simulator, homotopy::RunOptionsFromSpec(problem), options);
  out.document = report::AlphaTuningToJson(problem, out.result, request.command);
  return out;
}

}  // namespace stabilis::pipeline
