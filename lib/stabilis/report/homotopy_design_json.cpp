#include "stabilis/report/homotopy_design_json.hpp"

#include "stabilis/report/json_values.hpp"

namespace stabilis::report {

using nlohmann::json;

json OuterLoopCertificateToJson(const homotopy::OuterLoopCertificate& outer) {
  const certify::Certificate& k = outer.certificate;
  return {{"status", certify::CertificateStatusToString(k.status)},
          {"certified", outer.certified()},
          {"psi", DoubleToJson(k.psi)},
          {"psi_max", DoubleToJson(k.psi_max)},
          {"R", MatrixToJson(k.R)},
          {"lambda_min_R", DoubleToJson(k.lambda_min_R)},
          {"lambda_max_R", DoubleToJson(k.lambda_max_R)},
          {"mu", DoubleToJson(k.mu)},
          {"phi", DoubleToJson(k.phi)},
          {"verification", outer.verification.BriefReport()},
          {"claim", "zeta = (H_j^(k)) along the law H^(r) = v with the spec's outer gains: "
                    "||zeta(t)||^2 <= mu*exp(-phi*t)*||zeta(0)||^2"}};
}

homotopy::OuterLoopClaim ParseOuterLoopClaim(const json& doc, const std::string& path) {
  homotopy::OuterLoopClaim claim;
  claim.source = path;
  try {
    claim.spec_sha256 = RequiredField(RequiredField(doc, "spec", path, ""), "sha256", path, "spec.").get<std::string>();
    const json& controller = RequiredField(doc, "controller", path, "");
    claim.relative_degrees = RequiredField(controller, "relative_degrees", path, "controller.").get<std::vector<int>>();
    const Eigen::VectorXd gains = VectorFromJson(RequiredField(controller, "outer_gain", path, "controller."));
    claim.outer_gain.assign(gains.data(), gains.data() + gains.size());
    claim.outer_integral_gain = DoubleFromJson(RequiredField(controller, "outer_integral_gain", path, "controller."));
    claim.alpha = DoubleFromJson(RequiredField(controller, "alpha_spec", path, "controller."));
    if (!doc.contains("certificate")) return claim;
    const json& c = doc["certificate"];
    claim.has_certificate = true;
    claim.status = RequiredField(c, "status", path, "certificate.").get<std::string>();
    claim.certified = RequiredField(c, "certified", path, "certificate.").get<bool>();
    claim.numbers.psi = DoubleFromJson(RequiredField(c, "psi", path, "certificate."));
    claim.numbers.R = MatrixFromJson(RequiredField(c, "R", path, "certificate."));
    claim.numbers.r_lo = DoubleFromJson(RequiredField(c, "lambda_min_R", path, "certificate."));
    claim.numbers.r_hi = DoubleFromJson(RequiredField(c, "lambda_max_R", path, "certificate."));
    claim.numbers.phi_lo = DoubleFromJson(RequiredField(c, "phi", path, "certificate."));
    claim.numbers.mu = DoubleFromJson(RequiredField(c, "mu", path, "certificate."));
  } catch (const json::exception& e) {
    throw InputError({path, 0, 0}, std::string("design.json has a field of the wrong type: ") + e.what());
  } catch (const std::invalid_argument& e) {
    throw InputError({path, 0, 0}, std::string("design.json: ") + e.what());
  }
  return claim;
}

}  // namespace stabilis::report
