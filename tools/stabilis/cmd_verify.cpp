// `stabilis verify DESIGN.json [--spec SPEC]`: the independent re-check of a certificate.
//
// Shares no code with the design path beyond parsing: everything the certificate asserts is
// recomputed from the spec and the stored K (lib/stabilis/certify/verify_design.hpp). Exit 0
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
#include "stabilis/homotopy/outer_loop_certificate.hpp"
#include "stabilis/report/design_json.hpp"
#include "stabilis/report/homotopy_design_json.hpp"

namespace stabilis::cli {
namespace {

namespace verify = certify::verify;

struct VerifyArgs {
  std::string design;
  std::string spec;
  bool json = false;
  std::string method = "auto";
};

std::string ResolveSpecPath(const VerifyArgs& args, const report::DesignDocument& doc) {
  if (!args.spec.empty()) return args.spec;
  namespace fs = std::filesystem;
  if (fs::exists(doc.spec_file)) return doc.spec_file;
  const fs::path beside = fs::path(args.design).parent_path() / fs::path(doc.spec_file).filename();
  if (fs::exists(beside)) return beside.string();
  throw InputError({args.design, 0, 0}, "cannot find the spec '" + doc.spec_file + "' (pass --spec SPEC)");
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError({path, 0, 0}, "cannot read the file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

// A homotopy design (schema stabilis.homotopy-design) rather than a state-feedback one.
bool IsHomotopyDesign(const std::string& path) {
  const nlohmann::json doc = nlohmann::json::parse(Slurp(path), nullptr, false);
  return doc.is_object() && doc.value("schema", std::string()) == report::kHomotopyDesignSchema;
}

// The outer loop's certificate, with A_C rebuilt from the spec's gains (homotopy::VerifyOuterLoop).
VerifyOutcome VerifyHomotopyDesign(const VerifyArgs& args) {
  const nlohmann::json doc = nlohmann::json::parse(Slurp(args.design));
  const homotopy::OuterLoopClaim claim = report::ParseOuterLoopClaim(doc, args.design);
  report::DesignDocument names;
  names.spec_file = doc["spec"].value("file", std::string());
  VerifyOutcome out;
  out.spec_path = ResolveSpecPath(args, names);
  out.report = homotopy::VerifyOuterLoop(model::ReadPlantSpec(out.spec_path), claim);
  out.exact_data = true;  // the gains are the controller's doubles
  out.verified = out.report.verified();
  out.method = verify::MethodToString(out.report.method);
  return out;
}

}  // namespace

VerifyOutcome VerifyDesignFile(const std::string& design_path, const std::string& spec_override,
                               const std::string& method_name) {
  VerifyArgs args;
  args.design = design_path;
  args.spec = spec_override;
  args.method = method_name;
  if (IsHomotopyDesign(args.design)) return VerifyHomotopyDesign(args);
  const report::DesignDocument doc = report::ReadDesignDocument(args.design);
  VerifyOutcome out;
  out.spec_path = ResolveSpecPath(args, doc);
  const model::PlantSpec spec = model::ReadPlantSpec(out.spec_path);
  if (static_cast<size_t>(spec.n()) != doc.states.size() || static_cast<size_t>(spec.m()) != doc.inputs.size()) {
    throw InputError({args.design, 0, 0}, "the design's sizes do not match the spec's");
  }
  verify::VerifyOptions options;
  if (args.method == "exact") options.method = verify::VerifyOptions::MethodChoice::kExact;
  if (args.method == "rigorous") options.method = verify::VerifyOptions::MethodChoice::kRigorous;
  const verify::DesignVerification v = verify::VerifyDesign(spec, doc.claim, options);
  out.report = v.report;
  out.exact_data = v.exact_data;
  out.verified = out.report.verified();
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
