// `stabilis verify DESIGN.json [--spec SPEC]`: the independent re-check of a certificate.
//
// Shares no code with the design path beyond parsing: everything the certificate asserts is
// recomputed from the spec and the stored K (lib/stabilis/certify/verify_design.hpp, run by
// pipeline::VerifyDesignFile). Exit 0 VERIFIED, 1 REFUTED / NOT PROVEN / NOT CERTIFIED, 2 bad
// input.
#include <iostream>

#include "cli.hpp"
#include "stabilis/pipeline/verify_stage.hpp"

namespace stabilis::cli {
namespace {

namespace verify = certify::verify;

struct VerifyArgs {
  std::string design;
  std::string spec;
  bool json = false;
  std::string method = "auto";
};

int RunVerify(const VerifyArgs& args) {
  verify::VerifyOptions options;
  if (args.method == "exact") options.method = verify::VerifyOptions::MethodChoice::kExact;
  if (args.method == "rigorous") options.method = verify::VerifyOptions::MethodChoice::kRigorous;
  const pipeline::VerifyFileResult outcome = pipeline::VerifyDesignFile(args.design, args.spec, options);
  const pipeline::VerifyStageResult& v = outcome.result;
  const verify::VerificationReport& report = v.report;
  if (args.json) {
    nlohmann::json out = {{"command", "verify"}, {"design", args.design}, {"spec", outcome.spec_path}};
    out.update(pipeline::VerifyStageResultToJson(v));
    PrintJson(out);
  } else {
    std::cout << report.FullReport() << "\n";
    if (!v.exact_data) {
      std::cout << "note: A and B have irrational entries: the Lyapunov part is proven for the stored A_C, and "
                   "its difference to the true linearisation is part of delta_bar\n";
    }
    if (!v.design_accepted) {
      std::cout << "design NOT accepted: " << (v.not_accepted_reason.empty() ? "controller.accepted is false" : v.not_accepted_reason)
                << " (the verdict below is about the certificate only)\n";
    }
    std::cout << report.BriefReport() << (v.scope.empty() ? "" : " (outer loop: " + v.scope + ")") << "\n";
    if (!report.first_failure_fields.empty() && !v.verified()) {
      std::string fields;
      for (const auto& f : report.first_failure_fields) fields += (fields.empty() ? "" : ", ") + f;
      std::cout << "  look at: " << fields << "\n";
    }
  }
  return v.verified() ? kSuccess : kNegativeVerdict;
}

}  // namespace

Command AddVerifyCommand(CLI::App& parent) {
  auto args = std::make_shared<VerifyArgs>();
  CLI::App* app = parent.add_subcommand("verify", "Independently re-check a design's certificate");
  app->add_option("DESIGN", args->design, "design.json written by `stabilis design`")->required();
  app->add_option("--spec", args->spec, "the plant spec (default: the one named in design.json)");
  app->add_option("--method", args->method, "auto | exact | rigorous")
      ->check(CLI::IsMember({"auto", "exact", "rigorous"}));
  app->add_flag("--json", args->json, "print one JSON document on stdout");
  return {app, [args] { return RunVerify(*args); }};
}

}  // namespace stabilis::cli
