// design.json: the one document a design produces and every later stage reads, and
// DesignArtifact, the typed design it holds.
//
// Schema "stabilis.design", version 1 (documented field by field in design_json.md beside
// this file). Floats round-trip exactly (json_values.hpp). Sections:
//   generator, spec, plant, operating_point, linearization, controller, closed_loop, limits,
//   uncertainty — written by `stabilis design`; certificate and sampled_certificate — by the
//   certify stage when it ran; tuning — by `stabilis tune`; warnings.
//
// One pair owns the format: DesignArtifactToJson writes every field of a DesignArtifact, and
// DesignArtifactFromJson reads each of them back, so FromJson(ToJson(a)) holds what a holds
// (tests/report/design_artifact_test.cpp, tests/pipeline/design_stage_test.cpp). The artifact keeps the library's own result types
// (design::PolePlacementResult, certify::Certificate, …); of those, the fields the document
// records are listed at DesignArtifactToJson, and the others read back as their defaults.
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "stabilis/analysis/linearization.hpp"
#include "stabilis/analysis/operating_point.hpp"
#include "stabilis/analysis/spectrum.hpp"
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

// What the continuous certificate claims, in words (certificate.claim).
inline constexpr const char* kContinuousClaim =
    "for the continuous law u = u* - K (x - x*) and the spec's disturbances: e(0) in Omega_c = "
    "{e'Re <= c} stays in Omega_c, ||e(t)||^2 <= mu*exp(-phi*t)*||e(0)||^2 + eps, and e(t) is "
    "in Omega_attracting_c for t >= finite_time";

struct GeneratorRecord {  // section `generator`
  std::string program, version, command;
};

struct SpecRecord {  // section `spec`
  std::string file, name, title;
  std::string sha256;         // of the file's bytes (informational: any edit changes it)
  std::string design_sha256;  // model::SpecDesignHash: what ties the design to its spec; empty in
                              // documents written before it existed (then sha256 is compared)
  std::string time_unit = "s";  // the spec's `time_unit:`, the unit of every time in the document
};

// The embedded controller's limits (section `limits`).
struct DesignLimits {
  Eigen::VectorXd u_min, u_max, rate_limit;  // m each; ±inf / +inf where the spec sets none
  double sample_period = 0;                   // s; 0 = continuous
};

// `controller.certified_pick`: K picked on the interval-proved certificate.
struct CertifiedPickRecord {
  std::string objective;  // the spec's pick.certified
  // optimizer, evaluations, objectives, improved, psi, message; the equilibrium shift (limits and
  // the proven sup per state) when the spec limits it
  certify::CertifiedPickResult result;
};

// Section `controller`.
struct ControllerRecord {
  design::StructureKind structure = design::StructureKind::kFull;
  design::DesignMode mode = design::DesignMode::kGains;
  design::GainMask mask;
  std::string mask_rule;  // structure auto: the rule and what it did (empty otherwise)
  Eigen::MatrixXd K;      // m×n, u = u* − K (x − x*)
  // False when the requested spectrum is unreachable with the structure, or a pick found no
  // feasible design; `message` says why.
  bool accepted = true;
  std::string message;
  Eigen::VectorXcd requested_eigenvalues;  // mode eigenvalues
  std::optional<design::PolePlacementResult> placement;
  std::optional<design::StructuredPlacementResult> structured;
  std::optional<design::PickResult> pick;
  std::optional<CertifiedPickRecord> certified_pick;
};

// Section `tuning` (`stabilis tune`): `param` "eigenvalues" (a pick) or "psi".
struct TuningRecord {
  std::string param, objective, optimizer;
  int evaluations = 0;
  // param eigenvalues:
  double objective_before = 0, objective_after = 0;
  bool bounds_respected = false;
  // param psi:
  bool ok = false;
  double psi_best = 0, objective_best = 0, psi_max = 0;
  bool interior_minimum = false;
  std::vector<std::pair<double, double>> curve;  // (ψ, objective)
  std::string message;
};

struct DesignArtifact {
  GeneratorRecord generator;
  SpecRecord spec;
  std::vector<std::string> states, inputs;  // section `plant`
  // operating_point: x*, u*, f(x*, u*) (empty when a document has none) and is_equilibrium.
  Eigen::VectorXd x_star, u_star, residual;
  bool is_equilibrium = false;
  Eigen::MatrixXd A, B;  // linearization
  bool linearization_exact = false;
  ControllerRecord controller;
  Eigen::MatrixXd A_C;  // closed_loop
  analysis::Spectrum spectrum;
  std::optional<DesignLimits> limits;
  std::optional<model::UncertaintySpec> uncertainty;  // the bounds (`where` is not recorded)
  std::optional<certify::Certificate> certificate;
  std::optional<certify::SampledCertificate> sampled_certificate;
  std::optional<TuningRecord> tuning;
  std::vector<std::string> warnings;  // lines a user should be warned about

  // `limits`, or what a document without them means: no bounds, continuous.
  DesignLimits LimitsOrNone() const;
  // certificate.certified (false without a certificate).
  bool Certified() const { return certificate && certificate->certified; }
};

// The artifact of a computation: `certificate`, `certified_pick`, `sampled` may be null.
// `certified_objective` is the spec's pick.certified (with `certified_pick`).
struct DesignArtifactInput {
  const model::PlantSpec* spec = nullptr;
  const model::PlantModel* model = nullptr;
  const analysis::OperatingPoint* point = nullptr;
  const analysis::Linearization* linearization = nullptr;
  const design::Design* design = nullptr;
  const certify::Certificate* certificate = nullptr;
  std::string command;  // the command line that produced it
  const certify::CertifiedPickResult* certified_pick = nullptr;
  std::string certified_objective;
  std::vector<std::string> warnings;  // pipeline::DesignStageWarnings
  const certify::SampledCertificate* sampled = nullptr;
};
DesignArtifact MakeDesignArtifact(const DesignArtifactInput& input);

nlohmann::json DesignArtifactToJson(const DesignArtifact& artifact);
nlohmann::json CertificateToJson(const certify::Certificate& certificate);
nlohmann::json SampledCertificateToJson(const certify::SampledCertificate& certificate);

// The JSON of a document's text, with syntax errors at their FILE:LINE:COL.
// @throws InputError.
nlohmann::json ParseJsonDocument(const std::string& text, const std::string& path);
// @throws InputError naming `path` and, where it applies, the JSON path of the bad field.
DesignArtifact DesignArtifactFromJson(const nlohmann::json& document, const std::string& path);
DesignArtifact DesignArtifactFromText(const std::string& text, const std::string& path);
DesignArtifact ReadDesignArtifact(const std::string& path);

// What a reader of a's document reads: the fields design.json records, the others at their
// defaults (DesignArtifactFromJson(DesignArtifactToJson(a)), without the text in between).
DesignArtifact AsWritten(const DesignArtifact& artifact);

// What the independent verifier reads of a design (verify_design.hpp), as the document records
// it; `source` names the document in messages.
certify::verify::DesignClaim ClaimOf(const DesignArtifact& artifact, const std::string& source);

}  // namespace stabilis::report
