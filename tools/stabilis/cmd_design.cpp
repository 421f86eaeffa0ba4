// `stabilis design SPEC [-o DIR]`: gains from the spec's controller section, the closed loop,
// and (unless --no-certificate) the certificate of Rubio 2018 Theorem 1 on its region, written
// to DIR/design.json. Exit 0 when the design is accepted and certified, 1 when the requested
// spectrum is unreachable or no certificate holds, 2 on bad input.
#include <fmt/core.h>

#include <filesystem>
#include <iostream>
#include <limits>

#include "cli.hpp"
#include "design_pipeline.hpp"
#include "pipeline.hpp"
#include "stabilis/certify/certificate_spec.hpp"
#include "stabilis/certify/certified_pick.hpp"
#include "stabilis/certify/verify_design.hpp"
#include "stabilis/report/json_values.hpp"
#include "stabilis/design/controller_spec.hpp"
#include "stabilis/design/designer.hpp"
#include "stabilis/report/design_json.hpp"

namespace stabilis::cli {
namespace {

struct DesignArgs {
  std::string spec;
  std::string out_dir;
  bool json = false;
  bool allow_approximate = false;
  bool no_certificate = false;
  double psi = 0;
};

std::string Complex(std::complex<double> z) {
  if (z.imag() == 0) return fmt::format("{:.6g}", z.real());
  return fmt::format("{:.6g}{:+.6g}i", z.real(), z.imag());
}

}  // namespace

certify::ClosedLoopModel MakeClosedLoopModel(const LoadedPlant& p, const design::Design& d) {
  certify::ClosedLoopModel cl;
  cl.f = p.model->f();
  cl.x = p.model->x();
  cl.u = p.model->u();
  cl.x_star = p.point.x;
  cl.u_star = p.point.u;
  cl.K = d.K;
  cl.A_C = d.A_C;
  cl.input_bound = p.spec.uncertainty.input_norm;
  cl.state_bound = p.spec.uncertainty.state_norm;
  const double inf = std::numeric_limits<double>::infinity();
  cl.u_min = Eigen::VectorXd::Constant(p.spec.m(), -inf);
  cl.u_max = Eigen::VectorXd::Constant(p.spec.m(), inf);
  for (int j = 0; j < p.spec.m(); ++j) {
    if (const auto& b = p.spec.inputs[static_cast<std::size_t>(j)].bounds) cl.u_min(j) = b->lower, cl.u_max(j) = b->upper;
  }
  return cl;
}

certify::CertificateOptions ProvingOptions(const LoadedPlant& p, const design::Design& d,
                                           certify::CertificateOptions options) {
  options.independent_bound = certify::verify::IndependentRemainderBound(p.spec, p.point.x, p.point.u, d.K, d.A_C);
  options.prove = [&p, &d](const certify::Certificate& candidate) {
    // Exactly the document that would be written, read back as the verifier reads it.
    report::DesignDocumentInput in{&p.spec, p.model.get(), &p.point, &p.lin, &d, &candidate, g_command_line};
    const report::DesignDocument doc =
        report::ParseDesignDocument(report::BuildDesignDocument(in).dump(1), p.spec.file + " (design)");
    return certify::verify::VerifyDesign(p.spec, doc.claim).report;
  };
  return options;
}

DesignOutcome ComputeDesign(const LoadedPlant& p, const DesignRequest& request) {
  const auto controller = design::ReadControllerSpec(p.spec);
  if (!controller) throw InputError({p.spec.file, 1, 1}, "the spec has no 'controller' section to design from");
  certify::CertificateSpec cert_spec = certify::ReadCertificateSpec(p.spec);
  if (request.psi > 0) cert_spec.psi = request.psi;

  design::DesignOptions options;
  options.allow_approximate = request.allow_approximate;
  DesignOutcome out;
  design::Design& d = out.design;
  d = design::DesignController(*controller, p.lin.A, p.lin.B, options);

  // Certified objectives: optimise gains and ψ jointly on the interval-proved certificate,
  // starting from the decay-optimal pick (Hurwitz) at ψ = ψ_max/2.
  nlohmann::json certified_pick;
  if (!controller->certified_objective.empty()) {
    certify::CertifiedPickOptions cpo;
    certify::StringToCertifiedObjective(controller->certified_objective, &cpo.objective);
    cpo.bounds = controller->pick;
    const certify::CertifiedPickResult r = certify::PickCertifiedGains(
        MakeClosedLoopModel(p, d), p.lin.A, p.lin.B, d.mask, d.K, -d.spectrum.spectral_abscissa, cert_spec.S, cpo);
    d.K = r.K;
    d.A_C = p.lin.A - p.lin.B * d.K;
    d.spectrum = analysis::ComputeSpectrum(d.A_C);
    d.accepted = r.certificate.certified;
    d.message = r.message;
    if (r.certificate.certified) cert_spec.psi = r.psi;
    certified_pick = {{"objective", controller->certified_objective},
                      {"optimizer", r.optimizer},
                      {"evaluations", r.evaluations},
                      {"objective_before", report::DoubleToJson(r.objective_before)},
                      {"objective_after", report::DoubleToJson(r.objective_after)},
                      {"improved", r.improved},
                      {"psi", report::DoubleToJson(r.psi)},
                      {"message", r.message}};
  }

  if (request.certificate) {
    certify::CertificateOptions copt;
    copt.psi = cert_spec.psi.value_or(0.0);
    copt.eta_form = cert_spec.eta_form;
    out.certificate = certify::CertifyClosedLoop(MakeClosedLoopModel(p, d), cert_spec.S, ProvingOptions(p, d, copt));
  }
  report::DesignDocumentInput in{&p.spec, p.model.get(), &p.point, &p.lin, &d,
                                 out.certificate ? &*out.certificate : nullptr, g_command_line};
  out.document = report::BuildDesignDocument(in);
  if (!certified_pick.is_null()) out.document["controller"]["certified_pick"] = certified_pick;
  out.accepted = d.accepted;
  out.certified = !out.certificate || out.certificate->certified;
  return out;
}

int RunDesign(const DesignArgs& args) {
  const LoadedPlant p = LoadPlant(args.spec, true);
  DesignOutcome outcome = ComputeDesign(p, {args.psi, args.allow_approximate, !args.no_certificate});
  const design::Design& d = outcome.design;
  const std::optional<certify::Certificate>& certificate = outcome.certificate;
  nlohmann::json& doc = outcome.document;
  const int code = outcome.accepted && outcome.certified ? kSuccess : kNegativeVerdict;

  if (!args.out_dir.empty()) {
    CreateOutputFolder(args.out_dir);
    WriteFileAtomically((std::filesystem::path(args.out_dir) / "design.json").string(), doc.dump(1) + "\n");
  }
  if (args.json) {
    PrintJson(doc);
    return code;
  }
  std::string out = fmt::format("design of {} (mode {}, structure {})\n", p.spec.name,
                                design::DesignModeToString(d.controller.mode),
                                design::StructureKindToString(d.controller.structure));
  out += "  " + d.message + "\n  K =\n";
  for (Eigen::Index j = 0; j < d.K.rows(); ++j) {
    out += "   ";
    for (Eigen::Index i = 0; i < d.K.cols(); ++i) out += fmt::format(" {:>12.6g}", d.K(j, i));
    out += "\n";
  }
  out += "  closed-loop eigenvalues (damping, time constant):\n";
  for (const auto& mode : d.spectrum.modes) {
    out += fmt::format("    {:>24}  ζ = {:.4f}  τ = {:.4g} s\n", Complex(mode.eigenvalue), mode.damping_ratio,
                       mode.time_constant);
  }
  if (certificate) out += "certificate:\n  " + certificate->BriefReport() + "\n";
  if (!d.accepted) out += "design NOT accepted: " + d.message + "\n";
  if (!args.out_dir.empty()) out += "wrote " + (std::filesystem::path(args.out_dir) / "design.json").string() + "\n";
  std::cout << out;
  return code;
}

Command AddDesignCommand(CLI::App& parent) {
  auto args = std::make_shared<DesignArgs>();
  CLI::App* app = parent.add_subcommand("design", "Design gains from the spec's controller section and certify them");
  app->add_option("SPEC", args->spec, "plant spec (YAML) with a controller section")->required();
  app->add_option("-o,--output", args->out_dir, "folder for design.json");
  app->add_flag("--json", args->json, "print design.json on stdout");
  app->add_flag("--allow-approximate", args->allow_approximate,
                "accept the closest K when a structured spectrum is unreachable");
  app->add_flag("--no-certificate", args->no_certificate, "skip the certificate");
  app->add_option("--psi", args->psi, "Lyapunov shift ψ (overrides the spec)")->check(CLI::PositiveNumber);
  return {app, [args] { return RunDesign(*args); }};
}

}  // namespace stabilis::cli
