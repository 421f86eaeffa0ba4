// `stabilis design SPEC [-o DIR]`: gains from the spec's controller section, the closed loop,
// and (unless --no-certificate) the certificate of Rubio 2018 Theorem 1 on its region, written
// to DIR/design.json. Exit 0 when the design is accepted and certified, 1 when the requested
// spectrum is unreachable, no certificate holds or the plant is not controllable (a mode the
// requested eigenvalues leave out is moved by no input; under --json still one document), 2 on
// bad input.
#include <filesystem>
#include <iostream>
#include <optional>

#include "cli.hpp"
#include "pipeline.hpp"
#include "stabilis/design/designer.hpp"
#include "stabilis/pipeline/design_stage.hpp"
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
  const nlohmann::json doc = report::DesignArtifactToJson(outcome.artifact);
  const int code = outcome.accepted && outcome.certified ? kSuccess : kNegativeVerdict;

  if (!args.out_dir.empty()) WriteFilesInto(args.out_dir, {{"design.json", doc.dump(1) + "\n"}});
  for (const std::string& w : outcome.warnings) std::cerr << p.spec.file << ": warning: " << w << "\n";
  if (args.json) {
    PrintJson(doc);
    return code;
  }
  std::string out = pipeline::DesignOutcomeToText(outcome, p);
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
