#include "stabilis/report/homotopy_design_json.hpp"

#include "stabilis/report/json_values.hpp"
#include "stabilis/report/markdown.hpp"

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
          {"scope", homotopy::OuterLoopCertificateScope()},
          {"claim", "zeta = (H_j^(k)) along the law H^(r) = v with the spec's outer gains: "
                    "||zeta(t)||^2 <= mu*exp(-phi*t)*||zeta(0)||^2"}};
}

homotopy::OuterLoopClaim ParseOuterLoopClaim(const json& doc, const std::string& path) {
  homotopy::OuterLoopClaim claim;
  claim.source = path;
  try {
    const json& spec = RequiredField(doc, "spec", path, "");
    claim.spec_sha256 = RequiredField(spec, "sha256", path, "spec.").get<std::string>();
    // Optional: documents written before it existed are compared by sha256.
    if (spec.contains("design_sha256")) claim.spec_design_sha256 = spec["design_sha256"].get<std::string>();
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

nlohmann::json HomotopyDesignToJson(const homotopy::HomotopyProblem& problem, const homotopy::OuterLoopCertificate& outer,
                                    const homotopy::AlphaTuningResult* tune, const std::string& command) {
  const homotopy::HomotopySpec& hs = problem.settings;
  nlohmann::json design;
  design["schema"] = kHomotopyDesignSchema;
  design["schema_version"] = 1;
  design["generator"] = GeneratorToJson(command);
  design["spec"] = SpecReferenceToJson(problem.spec);
  const bool tuned = tune != nullptr && tune->ok;
  design["controller"] = {{"law", "homotopy continuation [u; lambda^(r_max)] = alpha tau + A^+ (v - B), switching to plain "
                                  "feedback linearization u = A^-1 (v - B) at lambda = 1"},
                          {"alpha_spec", DoubleToJson(hs.alpha)},
                          {"alpha_tuned", tuned ? DoubleToJson(tune->alpha_best) : nlohmann::json(nullptr)},
                          {"outer_gain", hs.outer_gain},
                          {"outer_integral_gain", DoubleToJson(hs.outer_integral_gain)},
                          {"x0", VectorToJson(hs.x0)},
                          {"y_ref", VectorToJson(hs.y_ref)},
                          {"u_max", VectorToJson(hs.u_max)},
                          {"sigma_ref", DoubleToJson(problem.sigma_ref)},
                          {"relative_degrees", problem.fl.relative_degrees()}};
  design["certificate"] = OuterLoopCertificateToJson(outer);
  return design;
}

nlohmann::json AlphaSampleToJson(const homotopy::AlphaSample& s) {
  return {{"alpha", DoubleToJson(s.alpha)},
          {"time_to_lambda_1", s.arrived ? DoubleToJson(s.t_arrival) : nlohmann::json("never")},
          {"max_abs_u", DoubleToJson(s.max_abs_u)},
          {"max_u_ratio", DoubleToJson(s.max_u_ratio)},
          {"status", homotopy::HomotopyRunStatusToString(s.status)},
          {"feasible", s.feasible},
          {"refinement", s.refinement}};
}

nlohmann::json AlphaTuningToJson(const homotopy::HomotopyProblem& problem, const homotopy::AlphaTuningResult& r,
                                 const std::string& command) {
  nlohmann::json curve = nlohmann::json::array();
  for (const auto& s : r.curve) curve.push_back(AlphaSampleToJson(s));
  nlohmann::json doc;
  doc["generator"] = GeneratorToJson(command);
  doc["spec"] = SpecReferenceToJson(problem.spec);
  doc["tuning"] = {{"param", "alpha"},
                   {"objective", "min time to lambda = 1 subject to max |u_i| <= u_max_i"},
                   {"optimizer", r.optimizer},
                   {"evaluations", r.evaluations},
                   {"ok", r.ok},
                   {"alpha_spec", DoubleToJson(problem.settings.alpha)},
                   {"u_max", VectorToJson(problem.settings.u_max)},
                   {"curve", curve},
                   {"message", r.message}};
  if (r.ok) {
    doc["tuning"]["alpha_best"] = DoubleToJson(r.alpha_best);
    doc["tuning"]["best"] = AlphaSampleToJson(r.best);
  }
  return doc;
}

}  // namespace stabilis::report
