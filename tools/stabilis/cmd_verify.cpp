// `stabilis verify DESIGN.json [--spec SPEC]`: the independent re-check of a certificate.
//
// Shares no code with the design path beyond parsing: everything the certificate asserts is
// recomputed from the spec and the stored K (lib/stabilis/certify/verify_design.hpp, run by
// pipeline::VerifyDesignText). Exit 0
// VERIFIED, 1 REFUTED / NOT PROVEN / NOT CERTIFIED, 2 bad input.
#include <fmt/core.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli.hpp"
#include "verify_pipeline.hpp"
#include "stabilis/certify/verify_design.hpp"
#include "stabilis/model/spec.hpp"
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

// The spec to verify against: --spec, else the document's spec.file as given or beside the design.
std::string ResolveSpecPath(const VerifyArgs& args, const std::string& spec_file) {
  if (!args.spec.empty()) return args.spec;
  namespace fs = std::filesystem;
  if (!spec_file.empty() && fs::exists(spec_file)) return spec_file;
  const fs::path beside = fs::path(args.design).parent_path() / fs::path(spec_file).filename();
  if (!spec_file.empty() && fs::exists(beside)) return beside.string();
  throw InputError({args.design, 0, 0}, "cannot find the spec '" + spec_file + "' (pass --spec SPEC)");
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError({path, 0, 0}, "cannot read the file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

}  // namespace

VerifyOutcome VerifyDesignFile(const std::string& design_path, const std::string& spec_override,
                               const std::string& method_name) {
  VerifyArgs args;
  args.design = design_path;
  args.spec = spec_override;
  const std::string text = Slurp(design_path);
  VerifyOutcome out;
  out.spec_path = ResolveSpecPath(args, pipeline::SpecFileOfDesign(text, design_path));
  verify::VerifyOptions options;
  if (method_name == "exact") options.method = verify::VerifyOptions::MethodChoice::kExact;
  if (method_name == "rigorous") options.method = verify::VerifyOptions::MethodChoice::kRigorous;
  const pipeline::VerifyStageResult v =
      pipeline::VerifyDesignText(model::ReadPlantSpec(out.spec_path), text, design_path, options);
  out.report = v.report;
  out.exact_data = v.exact_data;
  out.verified = v.verified();
  out.method = verify::MethodToString(out.report.method);
  return out;
}

namespace {

int RunVerify(const VerifyArgs& args) {
  const VerifyOutcome outcome = VerifyDesignFile(args.design, args.spec, args.method);
  const verify::VerificationReport& report = outcome.report;
  const bool verified = outcome.verified;
  const std::string& method = outcome.method;
  const std::string& spec_path = outcome.spec_path;
  const bool exact_data = outcome.exact_data;

  if (args.json) {
    nlohmann::json out = {{"command", "verify"},
                          {"design", args.design},
                          {"spec", spec_path},
                          {"verdict", verify::VerdictToString(report.verdict)},
                          {"method", method},
                          {"data_exact", exact_data},
                          {"first_failure", report.first_failure},
                          {"first_failure_fields", report.first_failure_fields},
                          {"notes", report.notes},
                          {"checks", nlohmann::json::array()}};
    for (const auto& c : report.checks) {
      out["checks"].push_back({{"name", c.name},
                               {"outcome", verify::OutcomeToString(c.outcome)},
                               {"stage", verify::StageToString(c.stage)},
                               {"fields", c.fields},
                               {"detail", c.detail}});
    }
    if (verified) {
      out["proven"] = {{"lambda_min_R_at_least", report.bounds.r_lo},
                       {"lambda_max_R_at_most", report.bounds.r_hi},
                       {"phi_at_least", report.bounds.phi_lo},
                       {"mu_at_most", report.bounds.mu_upper}};
      if (report.bounds.eps_upper) out["proven"]["eps_at_most"] = *report.bounds.eps_upper;
    }
    PrintJson(out);
  } else {
    std::cout << report.FullReport() << "\n";
    if (!exact_data) {
      std::cout << "note: A and B have irrational entries: the Lyapunov part is proven for the stored A_C, and "
                   "its difference to the true linearisation is part of delta_bar\n";
    }
    std::cout << report.BriefReport() << "\n";
    if (!report.first_failure_fields.empty() && !verified) {
      std::string fields;
      for (const auto& f : report.first_failure_fields) fields += (fields.empty() ? "" : ", ") + f;
      std::cout << "  look at: " << fields << "\n";
    }
  }
  return verified ? kSuccess : kNegativeVerdict;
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
