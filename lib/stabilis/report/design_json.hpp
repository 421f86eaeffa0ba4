// design.json: the one document a design produces and every later stage reads.
//
// Schema "stabilis.design", version 1 (documented field by field in design_json.md beside
// this file). Floats round-trip exactly (json_values.hpp). Sections:
//   generator, spec, plant, operating_point, linearization, controller, closed_loop — written
//   by `stabilis design`; certificate — by the certify stage when it ran; later stages
//   (simulation, export) add their own top-level sections and must leave the others alone.
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>

#include "stabilis/analysis/linearization.hpp"
#include "stabilis/analysis/operating_point.hpp"
#include "stabilis/certify/certificate.hpp"
#include "stabilis/certify/certified_pick.hpp"
#include "stabilis/certify/sampled_certificate.hpp"
#include "stabilis/certify/verify_design.hpp"
#include "stabilis/design/designer.hpp"
#include "stabilis/model/plant_model.hpp"
#include "stabilis/model/spec.hpp"

namespace stabilis::report {

inline constexpr const char* kDesignSchema = "stabilis.design";
inline constexpr int kDesignSchemaVersion = 1;

struct DesignDocumentInput {
  const model::PlantSpec* spec = nullptr;
  const model::PlantModel* model = nullptr;
  const analysis::OperatingPoint* point = nullptr;
  const analysis::Linearization* linearization = nullptr;
  const design::Design* design = nullptr;
  const certify::Certificate* certificate = nullptr;  // optional
  std::string command;  // the command line that produced it
  // The controller section's certified objective (`pick.certified`), when K was picked on the
  // interval-proved certificate: controller.certified_pick.
  const certify::CertifiedPickResult* certified_pick = nullptr;
  std::string certified_objective;
  // Lines a user should be warned about (pipeline::DesignStageWarnings): top-level `warnings`.
  std::vector<std::string> warnings;
  const certify::SampledCertificate* sampled = nullptr;  // optional: the zero-order-hold certificate
};

nlohmann::json BuildDesignDocument(const DesignDocumentInput& input);
nlohmann::json CertificateToJson(const certify::Certificate& certificate);
nlohmann::json SampledCertificateToJson(const certify::SampledCertificate& certificate);

// What a reader of design.json needs (the verifier, the exporter). @throws InputError with
// the file name and, where it applies, the JSON path of the bad field.
struct DesignDocument {
  nlohmann::json raw;
  std::string spec_file, spec_name, spec_sha256;
  std::vector<std::string> states, inputs;
  Eigen::VectorXd x_star, u_star;
  Eigen::MatrixXd A, B, K, A_C;
  // controller.accepted (true when absent) and controller.message: false when the requested
  // spectrum is unreachable with the structure, or a pick found no feasible design.
  bool accepted = true;
  std::string controller_message;
  // The embedded controller's limits (section `limits`; ±inf / 0 when the document has none).
  Eigen::VectorXd u_min, u_max, rate_limit;
  double sample_period = 0;
  bool has_certificate = false;
  double psi = 0;
  Eigen::MatrixXd R, S;
  double lambda_min_R = 0, lambda_max_R = 0, mu = 0, phi = 0, eta = 0, eps = 0, delta_bar = 0;
  double region_c = 0;
  // certificate.region.min_eta_ratio, .min_eta_ratio_c (no_region only; informational).
  std::optional<double> min_eta_ratio, min_eta_ratio_c;
  std::string bound;  // "given", "estimate", "interval_proof"
  bool certified = false;
  // Everything the independent verifier reads (verify_design.hpp), as stored.
  certify::verify::DesignClaim claim;
};
DesignDocument ReadDesignDocument(const std::string& path);
DesignDocument ParseDesignDocument(const std::string& text, const std::string& path);

}  // namespace stabilis::report
