#include "stabilis/pipeline/verify_stage.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "stabilis/homotopy/outer_loop_certificate.hpp"
#include "stabilis/model/error.hpp"
#include "stabilis/report/design_json.hpp"
#include "stabilis/report/homotopy_design_json.hpp"

namespace stabilis::pipeline {
namespace {

bool IsHomotopyDesign(const nlohmann::json& doc) {
  return doc.is_object() && doc.value("schema", std::string()) == report::kHomotopyDesignSchema;
}

}  // namespace

std::string SpecFileOfDesign(const std::string& design_text, const std::string& document_name) {
  const nlohmann::json doc = report::ParseJsonDocument(design_text, document_name);
  if (IsHomotopyDesign(doc)) {
    if (doc.contains("spec") && doc["spec"].is_object()) return doc["spec"].value("file", std::string());
    return {};
  }
  return report::DesignArtifactFromJson(doc, document_name).spec.file;
}

VerifyStageResult VerifyDesignText(const model::PlantSpec& spec, const std::string& design_text,
                                   const std::string& document_name,
                                   const certify::verify::VerifyOptions& options) {
  VerifyStageResult out;
  const nlohmann::json doc = report::ParseJsonDocument(design_text, document_name);
  if (IsHomotopyDesign(doc)) {
    const homotopy::OuterLoopClaim claim = report::ParseOuterLoopClaim(doc, document_name);
    out.report = homotopy::VerifyOuterLoop(spec, claim);
    out.exact_data = true;  // the gains are the controller's doubles
    out.scope = homotopy::OuterLoopCertificateScope();
    return out;
  }
  const report::DesignArtifact design = report::DesignArtifactFromJson(doc, document_name);
  if (static_cast<size_t>(spec.n()) != design.states.size() || static_cast<size_t>(spec.m()) != design.inputs.size()) {
    throw InputError({document_name, 0, 0}, "the design's sizes do not match the spec's");
  }
  const certify::verify::DesignVerification v =
      certify::verify::VerifyDesign(spec, report::ClaimOf(design, document_name), options);
  out.report = v.report;
  out.exact_data = v.exact_data;
  out.design_accepted = design.controller.accepted;
  if (!design.controller.accepted) out.not_accepted_reason = design.controller.message;
  return out;
}

std::string ResolveSpecOfDesign(const std::string& design_path, const std::string& design_text,
                                const std::string& spec_path) {
  if (!spec_path.empty()) return spec_path;
  namespace fs = std::filesystem;
  const std::string spec_file = SpecFileOfDesign(design_text, design_path);
  if (!spec_file.empty() && fs::exists(spec_file)) return spec_file;
  const fs::path beside = fs::path(design_path).parent_path() / fs::path(spec_file).filename();
  if (!spec_file.empty() && fs::exists(beside)) return beside.string();
  throw InputError({design_path, 0, 0}, "cannot find the spec '" + spec_file + "' (pass --spec SPEC)");
}

VerifyFileResult VerifyDesignFile(const std::string& design_path, const std::string& spec_path,
                                  const certify::verify::VerifyOptions& options) {
  std::ifstream in(design_path, std::ios::binary);
  if (!in) throw InputError({design_path, 0, 0}, "cannot read the file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  VerifyFileResult out;
  out.spec_path = ResolveSpecOfDesign(design_path, text, spec_path);
  out.result = VerifyDesignText(model::ReadPlantSpec(out.spec_path), text, design_path, options);
  return out;
}

nlohmann::json VerifyStageResultToJson(const VerifyStageResult& v) {
  namespace verify = certify::verify;
  const verify::VerificationReport& report = v.report;
  nlohmann::json out = {{"verdict", verify::VerdictToString(report.verdict)},
                        {"method", verify::MethodToString(report.method)},
                        {"data_exact", v.exact_data},
                        {"design_accepted", v.design_accepted},
                        {"first_failure", report.first_failure},
                        {"first_failure_fields", report.first_failure_fields},
                        {"notes", report.notes},
                        {"checks", nlohmann::json::array()}};
  if (!v.design_accepted) out["not_accepted_reason"] = v.not_accepted_reason;
  if (!v.scope.empty()) out["scope"] = v.scope;
  for (const auto& c : report.checks) {
    out["checks"].push_back({{"name", c.name},
                             {"outcome", verify::OutcomeToString(c.outcome)},
                             {"stage", verify::StageToString(c.stage)},
                             {"fields", c.fields},
                             {"detail", c.detail}});
  }
  if (v.verified()) {
    out["proven"] = {{"lambda_min_R_at_least", report.bounds.r_lo},
                     {"lambda_max_R_at_most", report.bounds.r_hi},
                     {"phi_at_least", report.bounds.phi_lo},
                     {"mu_at_most", report.bounds.mu_upper}};
    if (report.bounds.eps_upper) out["proven"]["eps_at_most"] = *report.bounds.eps_upper;
  }
  return out;
}

}  // namespace stabilis::pipeline
