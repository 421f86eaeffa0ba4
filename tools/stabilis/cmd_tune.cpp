// `stabilis tune SPEC --param psi|alpha|eigenvalues [-o DIR]`: optimise a design parameter and
// write the result.
//   eigenvalues  pick the structured gains (NLopt) with the spec's `controller.pick` options,
//                or the defaults over the spec's mask when the spec gives gains/eigenvalues;
//                with --objective robust_margin (a spec with parameter ranges), then the gains
//                and ψ for the largest robustness margin;
//   psi          choose ψ ∈ (0, ψ_max) minimising the certified ε (or maximising the region),
//                and report ε(ψ) sampled for a plot (Rubio 2018 Remark 2 is checked by it);
//   region       choose ψ and the certificate's shape (S = I or an SDP's best-conditioned R, as
//                `certificate.S: optimize`) together for the largest certified ball;
//   alpha        choose α of the homotopy law (Borisevich & Schullerus eq. (13)) minimising the
//                time λ needs to reach 1 subject to max |u_i| ≤ u_max_i (the spec's `homotopy`
//                section), print the trade-off curve (α, time to λ = 1 or "never", max |u|) and
//                write it to DIR/alpha_tuning.json; exit 1 when no α satisfies the bound
//                (lib/stabilis/homotopy/alpha_tuning.hpp);
//   sample_period  the sampled certificate over Ts = largest/points … largest (the largest certified
//                Ts by bisection): DIR/sample_period_tuning.json and DIR/sample_period.svg; exit 1
//                when no period certifies.
#include <iostream>

#include "cli.hpp"
#include "pipeline.hpp"
#include "stabilis/homotopy/alpha_tuning.hpp"
#include "stabilis/homotopy/homotopy_problem.hpp"
#include "stabilis/pipeline/tune_stage.hpp"
#include "stabilis/report/design_json.hpp"
#include "stabilis/report/homotopy_design_json.hpp"

namespace stabilis::cli {

namespace {

struct TuneArgs {
  std::string spec, param, out_dir, objective = "eps";
  double alpha_min = 0, alpha_max = 0;  // --param alpha: 0 = spec alpha / 100, * 100
  int alpha_points = 13;
  int points = 16;  // --param sample_period: periods on the curve
  bool json = false;
};

int RunTuneAlpha(const TuneArgs& args) {
  const homotopy::HomotopyProblem problem = homotopy::LoadHomotopyProblem(model::ReadPlantSpec(args.spec));
  const pipeline::AlphaTuneOutcome outcome =
      pipeline::TuneHomotopyAlpha(problem, {args.alpha_min, args.alpha_max, args.alpha_points, g_command_line,
                                                      TerminalProgress()});
  const nlohmann::json& doc = outcome.document;
  if (!args.out_dir.empty()) WriteFilesInto(args.out_dir, {{"alpha_tuning.json", doc.dump(1) + "\n"}});
  if (args.json) {
    PrintJson(doc);
  } else {
    std::cout << pipeline::AlphaTuneToText(outcome, problem.spec.name, problem.spec.time_unit);
  }
  return outcome.result.ok ? kSuccess : kNegativeVerdict;
}

int RunTuneSamplePeriod(const TuneArgs& args) {
  const LoadedPlant p = LoadPlant(args.spec, true);
  const pipeline::SamplePeriodTuneOutcome outcome =
      pipeline::TuneSamplePeriod(p, {args.points, g_command_line, TerminalProgress()});
  const nlohmann::json& doc = outcome.document;
  if (!args.out_dir.empty()) {
    std::map<std::string, std::string> files{{"sample_period_tuning.json", doc.dump(1) + "\n"}};
    if (!outcome.svg.empty()) files["sample_period.svg"] = outcome.svg;
    WriteFilesInto(args.out_dir, files);
  }
  if (args.json) {
    PrintJson(doc);
  } else {
    std::cout << pipeline::SamplePeriodTuneToText(outcome, p.spec.name, p.spec.time_unit);
  }
  return outcome.ok() ? kSuccess : kNegativeVerdict;
}

int RunTune(const TuneArgs& args) {
  if (args.param == "alpha") return RunTuneAlpha(args);
  if (args.param == "sample_period") return RunTuneSamplePeriod(args);
  const LoadedPlant p = LoadPlant(args.spec, true);
  pipeline::TuneRequest request;
  request.parameter = args.param == "psi"      ? pipeline::TuneParameter::kPsi
                      : args.param == "region" ? pipeline::TuneParameter::kRegion
                                               : pipeline::TuneParameter::kEigenvalues;
  if (args.objective == "robust_margin" && args.param != "eigenvalues") {
    throw InputError({"--objective", 1, 1}, "robust_margin is an objective of --param eigenvalues (the gains and psi "
                                            "together)");
  }
  request.objective =
      args.objective == "region" ? certify::PsiObjective::kMaximizeRegion : certify::PsiObjective::kMinimizeEps;
  request.robust_margin = args.objective == "robust_margin";
  request.command = g_command_line;
  request.progress = TerminalProgress();
  const pipeline::TuneOutcome outcome = pipeline::TuneDesign(p, request);
  const nlohmann::json doc = report::DesignArtifactToJson(outcome.artifact);
  if (!args.out_dir.empty()) WriteFilesInto(args.out_dir, {{"design.json", doc.dump(1) + "\n"}});
  for (const std::string& w : outcome.artifact.warnings) std::cerr << p.spec.file << ": warning: " << w << "\n";
  if (args.json) {
    PrintJson(doc);
  } else {
    std::cout << pipeline::TuneOutcomeToText(outcome, p.spec.name);
  }
  return outcome.ok() ? kSuccess : kNegativeVerdict;
}

}  // namespace

Command AddTuneCommand(CLI::App& parent) {
  auto args = std::make_shared<TuneArgs>();
  CLI::App* app = parent.add_subcommand("tune", "Optimise psi, alpha or the structured gains and write the result");
  app->add_option("SPEC", args->spec, "plant spec (YAML) with a controller section")->required();
  app->add_option("--param", args->param, "psi | region | alpha | eigenvalues | sample_period")
      ->required()
      ->check(CLI::IsMember({"psi", "region", "alpha", "eigenvalues", "sample_period"}));
  app->add_option("--points", args->points, "for sample_period: periods on the trade-off curve (>= 3)");
  app->add_option("--alpha-min", args->alpha_min, "for alpha: smallest alpha tried (default: spec alpha / 100)");
  app->add_option("--alpha-max", args->alpha_max, "for alpha: largest alpha tried (default: spec alpha * 100)");
  app->add_option("--alpha-points", args->alpha_points, "for alpha: log-spaced samples of the curve (>= 3)");
  app->add_option(
         "--objective", args->objective,
         "for psi: eps (smallest finite-time bound eps_T) | region (largest region radius); for eigenvalues on a "
         "spec with parameter ranges: robust_margin (gains and psi for the largest robustness margin)")
      ->check(CLI::IsMember({"eps", "region", "robust_margin"}));
  app->add_option("-o,--output", args->out_dir, "folder for design.json (alpha: alpha_tuning.json)");
  app->add_flag("--json", args->json, "print design.json (alpha: alpha_tuning.json) on stdout");
  return {app, [args] { return RunTune(*args); }};
}

}  // namespace stabilis::cli
