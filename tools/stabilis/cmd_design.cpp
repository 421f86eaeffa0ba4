// `stabilis design SPEC [-o DIR]`: gains from the spec's controller section, the closed loop,
// and (unless --no-certificate) the certificate of Rubio 2018 Theorem 1 on its region, written
// to DIR/design.json. Exit 0 when the design is accepted and certified, 1 when the requested
// spectrum is unreachable, no certificate holds or the plant is not controllable (a mode the
// requested eigenvalues leave out is moved by no input; under --json still one document), 2 on
// bad input.
#include <fmt/core.h>

#include <filesystem>
#include <iostream>
#include <optional>

#include "cli.hpp"
#include "pipeline.hpp"
#include "stabilis/design/designer.hpp"
#include "stabilis/pipeline/design_stage.hpp"
#include "stabilis/report/design_json.hpp"
#include "stabilis/report/guarantee.hpp"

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

int RunDesign(const DesignArgs& args) {
  const LoadedPlant p = LoadPlant(args.spec, true);
  std::optional<pipeline::DesignOutcome> computed;
  try {
    computed = pipeline::ComputeDesign(p, {args.psi, args.allow_approximate, !args.no_certificate, g_command_line});
  } catch (const design::UncontrollablePlantError& e) {
    // A negative verdict: one line on stderr, and under --json still one document on stdout.
    std::cerr << e.what() << "\n";
    if (args.json) {
      PrintJson({{"command", "design"}, {"spec", p.spec.file}, {"verdict", "not controllable"},
                 {"message", e.message()}});
    }
    return kNegativeVerdict;
  }
  pipeline::DesignOutcome& outcome = *computed;
  const design::Design& d = outcome.design;
  const std::optional<certify::Certificate>& certificate = outcome.certificate;
  const nlohmann::json doc = report::DesignArtifactToJson(outcome.artifact);
  const int code = outcome.accepted && outcome.certified ? kSuccess : kNegativeVerdict;

  if (!args.out_dir.empty()) WriteFilesInto(args.out_dir, {{"design.json", doc.dump(1) + "\n"}});
  for (const std::string& w : outcome.warnings) std::cerr << p.spec.file << ": warning: " << w << "\n";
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
  const std::string& tu = p.spec.time_unit;
  for (const auto& mode : d.spectrum.modes) {
    out += fmt::format("    {:>24}  ζ = {:.4f}  τ = {:.4g} {}\n", Complex(mode.eigenvalue), mode.damping_ratio,
                       mode.time_constant, tu);
  }
  if (certificate && certificate->certified) {
    out += "certificate: certified — stabilis verify: " + certificate->verification + "\n";
    out += "  guarantee: " + report::GuaranteeHeadline(*certificate, p.spec) + "\n";
    out += "  formal: " + report::FormalNumbers(*certificate) + "\n";
    out += "  " + certificate->message + "\n";
  } else if (certificate) {
    out += "certificate: " + certify::CertificateStatusToString(certificate->status) + " — " + certificate->message + "\n";
    out += "  linear part: " + report::FormalNumbers(*certificate) + "\n";
  }
  if (const std::optional<certify::SampledCertificate>& s = outcome.sampled) {
    out += fmt::format("sampled certificate (zero-order hold, Ts = {:.6g} {}): {}{}\n", s->sample_period, tu,
                       s->certified ? "certified" : certify::SampledStatusToString(s->status),
                       s->certified ? " — stabilis verify: " + s->verification : "");
    out += "  " + s->message + "\n";
    if (s->certified) {
      out += fmt::format("  from e(0) in {{e' R e <= {:.6g}}} (a ball of radius {:.4g}): e' R e at the samples stays there, "
                         "is below {:.4g} after {:.4g} {} and tends to at most {:.4g}; between samples |e_k| <= ",
                         s->region_c, s->radius, s->attracting_c, s->finite_time, tu, s->ultimate_c);
      for (Eigen::Index k = 0; k < s->final_box.size(); ++k) {
        out += fmt::format("{}{} {:.4g}", k ? ", " : "", p.model->state_names()[static_cast<std::size_t>(k)], s->final_box(k));
      }
      out += " after that\n";
    }
    if (s->largest_sample_period > 0) {
      out += fmt::format("  largest Ts this method certifies: {:.4g} {} ({:.3g} x the controller's)\n",
                         s->largest_sample_period, tu, s->largest_sample_period / s->sample_period);
    }
  }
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
