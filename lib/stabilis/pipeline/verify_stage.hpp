// The verify stage as the library runs it: a design.json's text (as written, as read back) against
// a spec, through the whole-design verifier (certify/verify_design.hpp) or, for a homotopy
// design, the outer loop's (homotopy::VerifyOuterLoop). Used by `stabilis verify` on a file and by
// `stabilis report` on the document it has just built, with no file in between.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "stabilis/certify/verify_design.hpp"
#include "stabilis/model/spec.hpp"

namespace stabilis::pipeline {

struct VerifyStageResult {
  certify::verify::VerificationReport report;
  bool exact_data = false;  // A and B (or the homotopy gains) were exact rationals
  // controller.accepted of the document (true for homotopy designs) and, when false, why: the
  // gains do not meet their request. The verdict is about the certificate only.
  bool design_accepted = true;
  std::string not_accepted_reason;
  // What the verdict covers when it is narrower than "the design" (a homotopy design: the outer
  // loop's ζ dynamics only, homotopy::OuterLoopCertificateScope()); printed in the verdict's line.
  // Empty for a state-feedback design.
  std::string scope;
  bool verified() const { return report.verified(); }
};

// The spec file a document names (its `spec.file`), for a caller that was not given one.
// @throws InputError (naming `document_name`) for text that is not a design document.
std::string SpecFileOfDesign(const std::string& design_text, const std::string& document_name);

// Verifies `design_text` (named `document_name` in messages) against `spec`.
// @throws InputError for a document that cannot be read or whose sizes are not the spec's.
VerifyStageResult VerifyDesignText(const model::PlantSpec& spec, const std::string& design_text,
                                   const std::string& document_name,
                                   const certify::verify::VerifyOptions& options = {});

// The spec a design file is verified against: `spec_path` when not empty, else the document's
// spec.file as written, else a file of that name beside the design. @throws InputError naming
// the design when none exists.
std::string ResolveSpecOfDesign(const std::string& design_path, const std::string& design_text,
                                const std::string& spec_path);

struct VerifyFileResult {
  VerifyStageResult result;
  std::string spec_path;  // the spec it was verified against
};

// Reads design_path and verifies it against ResolveSpecOfDesign's spec.
// @throws InputError for files that cannot be read, or are not a design or a spec.
VerifyFileResult VerifyDesignFile(const std::string& design_path, const std::string& spec_path,
                                  const certify::verify::VerifyOptions& options = {});

// The verdict as `verify --json` prints it: verdict, scope (when not empty), method, data_exact, design_accepted (and
// not_accepted_reason when false), first_failure (and its fields), notes, every check {name, outcome, stage, fields, detail}, and, when verified, the
// proven bounds (lambda_min_R_at_least, lambda_max_R_at_most, phi_at_least, mu_at_most,
// eps_at_most).
nlohmann::json VerifyStageResultToJson(const VerifyStageResult& result);

}  // namespace stabilis::pipeline
