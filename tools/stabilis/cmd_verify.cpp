// `stabilis verify DESIGN.json [--spec SPEC]`: the independent re-check of a certificate.
//
// Shares no code with the design path beyond parsing: A_C is rebuilt from the spec's exact
// Jacobians at the stored operating point and the stored K (in exact rational arithmetic when
// the data are rational), and every reported number is proven by the verifier's own
// definiteness checks (lib/stabilis/certify/verify_*). Exit 0 VERIFIED, 1 REFUTED, 2 bad input.
#include <fmt/core.h>

#include <filesystem>
#include <iostream>

#include "cli.hpp"
#include "verify_pipeline.hpp"
#include "stabilis/certify/verify_certificate.hpp"
#include "stabilis/model/plant_model.hpp"
#include "stabilis/model/spec.hpp"
#include "stabilis/report/design_json.hpp"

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

// A_C = A − B K with A, B the spec's exact Jacobians at (x*, u*) and K as stored.
verify::ExactMatrix RebuildClosedLoop(const model::PlantModel& plant, const report::DesignDocument& doc,
                                      bool* exact) {
  std::vector<GiNaC::ex> x, u;
  for (Eigen::Index i = 0; i < doc.x_star.size(); ++i) x.push_back(model::ExactRational(doc.x_star(i)));
  for (Eigen::Index j = 0; j < doc.u_star.size(); ++j) u.push_back(model::ExactRational(doc.u_star(j)));
  const GiNaC::exmap at = plant.PointMap(x, u);
  const model::ExprMatrix A = model::PlantModel::Substitute(plant.dfdx(), at);
  const model::ExprMatrix B = model::PlantModel::Substitute(plant.dfdu(), at);
  *exact = model::PlantModel::IsRational(A) && model::PlantModel::IsRational(B);
  const int n = plant.n(), m = plant.m();
  verify::ExactMatrix A_C(n, n);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < n; ++k) {
      GiNaC::ex value = A(i, k);
      for (int j = 0; j < m; ++j) value -= B(i, j) * model::ExactRational(doc.K(j, k));
      // Rational data give a rational entry; otherwise the nearest double stands in.
      A_C(i, k) = *exact ? GiNaC::ex_to<GiNaC::numeric>(value)
                         : verify::ExactFromDouble(model::ToDouble(value));
    }
  }
  return A_C;
}

}  // namespace

VerifyOutcome VerifyDesignFile(const std::string& design_path, const std::string& spec_override,
                               const std::string& method_name) {
  VerifyArgs args;
  args.design = design_path;
  args.spec = spec_override;
  args.method = method_name;
  const report::DesignDocument doc = report::ReadDesignDocument(args.design);
  if (!doc.has_certificate) throw InputError({args.design, 0, 0}, "the design has no certificate section to verify");
  VerifyOutcome out;
  out.spec_path = ResolveSpecPath(args, doc);
  const std::string& spec_path = out.spec_path;
  const model::PlantSpec spec = model::ReadPlantSpec(spec_path);
  std::vector<std::string> pre_failures;
  if (spec.hash != doc.spec_sha256) {
    pre_failures.push_back("spec hash: " + spec_path + " is not the spec the design was made from (sha256 " +
                           spec.hash.substr(0, 12) + " ≠ " + doc.spec_sha256.substr(0, 12) + ")");
  }
  if (static_cast<size_t>(spec.n()) != doc.states.size() || static_cast<size_t>(spec.m()) != doc.inputs.size()) {
    throw InputError({args.design, 0, 0}, "the design's sizes do not match the spec's");
  }
  const model::PlantModel plant(spec);
  const verify::ExactMatrix A_C = RebuildClosedLoop(plant, doc, &out.exact_data);

  verify::CertificateClaim claim;
  claim.psi = doc.psi;
  claim.R = doc.R;
  claim.r_lo = doc.lambda_min_R;
  claim.r_hi = doc.lambda_max_R;
  claim.phi_lo = doc.phi;
  claim.mu = doc.mu;
  if (doc.delta_bar > 0 && std::isfinite(doc.delta_bar)) {
    claim.delta_bar = doc.delta_bar;
    claim.eps = doc.eps;
  }
  verify::VerifyOptions options;
  if (args.method == "exact") options.method = verify::VerifyOptions::MethodChoice::kExact;
  if (args.method == "rigorous") options.method = verify::VerifyOptions::MethodChoice::kRigorous;
  out.report = verify::VerifyCertificate(A_C, claim, options);
  if (!doc.certified) {
    // The numbers may all hold, but the design itself claims no certified region: nothing
    // about the nonlinear plant is asserted, so nothing may be printed as verified.
    pre_failures.push_back("certificate: the design reports no certified region (certificate.certified is false)");
  }
  if (!pre_failures.empty()) {
    out.report.verdict = verify::VerificationReport::Verdict::kRefuted;
    out.report.first_failure = pre_failures.front();
  }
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
                          {"verdict", verified ? "VERIFIED" : "REFUTED"},
                          {"method", method},
                          {"data_exact", exact_data},
                          {"first_failure", report.first_failure},
                          {"checks", nlohmann::json::array()}};
    for (const auto& c : report.checks) {
      out["checks"].push_back({{"name", c.name}, {"outcome", verify::OutcomeToString(c.outcome)}, {"detail", c.detail}});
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
      std::cout << "note: A and B have irrational entries; A_C was rounded to doubles, so the proof is "
                   "about the rounded closed loop\n";
    }
    std::cout << (verified ? "VERIFIED (" + method + ")" : "REFUTED: " + report.first_failure) << "\n";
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
