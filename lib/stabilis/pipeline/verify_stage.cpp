#include "stabilis/pipeline/verify_stage.hpp"

#include <nlohmann/json.hpp>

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
  const nlohmann::json doc = nlohmann::json::parse(design_text, nullptr, false);
  if (IsHomotopyDesign(doc)) {
    if (doc.contains("spec") && doc["spec"].is_object()) return doc["spec"].value("file", std::string());
    return {};
  }
  return report::ParseDesignDocument(design_text, document_name).spec_file;
}

VerifyStageResult VerifyDesignText(const model::PlantSpec& spec, const std::string& design_text,
                                   const std::string& document_name,
                                   const certify::verify::VerifyOptions& options) {
  VerifyStageResult out;
  const nlohmann::json probe = nlohmann::json::parse(design_text, nullptr, false);
  if (IsHomotopyDesign(probe)) {
    const homotopy::OuterLoopClaim claim = report::ParseOuterLoopClaim(probe, document_name);
    out.report = homotopy::VerifyOuterLoop(spec, claim);
    out.exact_data = true;  // the gains are the controller's doubles
    return out;
  }
  const report::DesignDocument doc = report::ParseDesignDocument(design_text, document_name);
  if (static_cast<size_t>(spec.n()) != doc.states.size() || static_cast<size_t>(spec.m()) != doc.inputs.size()) {
    throw InputError({document_name, 0, 0}, "the design's sizes do not match the spec's");
  }
  const certify::verify::DesignVerification v = certify::verify::VerifyDesign(spec, doc.claim, options);
  out.report = v.report;
  out.exact_data = v.exact_data;
  return out;
}

}  // namespace stabilis::pipeline
