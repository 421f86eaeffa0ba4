#include "stabilis/homotopy/outer_loop_certificate.hpp"

#include <fmt/core.h>

#include <algorithm>

#include "stabilis/certify/verify_definiteness.hpp"
#include "stabilis/model/design_hash.hpp"

namespace stabilis::homotopy {

Eigen::MatrixXd OuterLoopMatrix(const std::vector<int>& relative_degrees, const std::vector<double>& outer_gain,
                                double integral_gain) {
  const bool pi = integral_gain > 0;
  int size = 0;
  for (int r : relative_degrees) size += r + (pi ? 1 : 0);
  Eigen::MatrixXd A_C = Eigen::MatrixXd::Zero(size, size);
  int at = 0;
  for (int r : relative_degrees) {
    // ζ = ([ξ,] H, Ḣ, …, H^(r−1)): ζ_k' = ζ_{k+1}, last' = −[k_I ξ] − Σ c_k H^(k).
    std::vector<double> coefficients;
    if (pi) coefficients.push_back(integral_gain);
    coefficients.insert(coefficients.end(), outer_gain.begin(), outer_gain.begin() + r);
    const int d = static_cast<int>(coefficients.size());
    for (int k = 0; k + 1 < d; ++k) A_C(at + k, at + k + 1) = 1;
    for (int k = 0; k < d; ++k) A_C(at + d - 1, at + k) = -coefficients[static_cast<size_t>(k)];
    at += d;
  }
  return A_C;
}

OuterLoopClaim ClaimOf(const HomotopyProblem& problem, const OuterLoopCertificate& out) {
  OuterLoopClaim claim;
  claim.source = problem.spec.file + " (outer loop)";
  claim.spec_sha256 = problem.spec.hash;
  claim.spec_design_sha256 = problem.spec.design_hash;
  claim.relative_degrees = problem.fl.relative_degrees();
  claim.outer_gain = problem.settings.outer_gain;
  claim.outer_integral_gain = problem.settings.outer_integral_gain;
  claim.alpha = problem.settings.alpha;
  const certify::Certificate& k = out.certificate;
  claim.has_certificate = k.R.size() > 0;
  claim.certified = k.certified;
  claim.status = certify::CertificateStatusToString(k.status);
  claim.numbers = certify::LinearClaimOf(k);
  claim.numbers.delta_bar.reset();  // no disturbance enters the outer loop's claim
  claim.numbers.eps.reset();
  return claim;
}

namespace verify = certify::verify;

verify::VerificationReport VerifyOuterLoop(const model::PlantSpec& spec, const OuterLoopClaim& claim) {
  return VerifyOuterLoop(LoadHomotopyProblem(spec), claim);
}

verify::VerificationReport VerifyOuterLoop(const HomotopyProblem& problem, const OuterLoopClaim& claim) {
  const model::PlantSpec& spec = problem.spec;
  verify::VerificationReport report;
  auto fact = [&](std::string name, bool holds, std::string detail, std::vector<std::string> fields) {
    report.Add({std::move(name), holds ? verify::Outcome::kProven : verify::Outcome::kDisproven, std::move(detail),
                verify::Stage::kConsistency, std::move(fields)});
  };
  // By the design hash when the document has one (recomputed from the spec, which is trusted), by the
  // file's hash otherwise (model/design_hash.hpp).
  const model::SpecMatch match = model::MatchSpecHashes(spec, claim.spec_sha256, claim.spec_design_sha256);
  fact("spec hash", match.same,
       match.same ? match.detail : spec.file + " is not the spec the design was made from: " + match.detail,
       {match.field});
  const HomotopySpec& hs = problem.settings;
  fact("outer gains are the spec's", claim.outer_gain == hs.outer_gain && claim.outer_integral_gain == hs.outer_integral_gain,
       "homotopy.outer_gain and .outer_integral_gain of the spec, entry by entry",
       {"controller.outer_gain", "controller.outer_integral_gain"});
  fact("alpha is the spec's", claim.alpha == hs.alpha,
       fmt::format("alpha = {} (it does not enter the outer loop's A_C)", claim.alpha), {"controller.alpha_spec"});
  const std::vector<int>& degrees = problem.fl.relative_degrees();
  fact("relative degrees are the plant's", claim.relative_degrees == degrees,
       "the relative degrees of the spec's outputs (the structure the law is built on)",
       {"controller.relative_degrees"});
  if (!claim.has_certificate) {
    report.notes.push_back("the design has no certificate section");
    report.Conclude(false);
    return report;
  }
  // A_C from the spec's own gains and the plant's relative degrees.
  const Eigen::MatrixXd A_C = OuterLoopMatrix(degrees, hs.outer_gain, hs.outer_integral_gain);
  if (claim.numbers.R.rows() != A_C.rows() || claim.numbers.R.cols() != A_C.rows()) {
    fact("certificate size", false,
         fmt::format("R is {}x{}, the outer loop has {} states", claim.numbers.R.rows(), claim.numbers.R.cols(),
                     A_C.rows()),
         {"certificate.R"});
    report.Conclude();
    return report;
  }
  verify::VerificationReport linear = verify::VerifyCertificate(verify::ExactMatrix::FromDouble(A_C), claim.numbers);
  report.method = linear.method;
  report.bounds = linear.bounds;
  for (verify::CheckResult& check : linear.checks) report.Add(std::move(check));
  fact("certificate status", claim.certified == (claim.status == "certified"),
       "status '" + claim.status + "', certified " + (claim.certified ? "true" : "false"),
       {"certificate.status", "certificate.certified"});
  report.Conclude(claim.certified);
  return report;
}

OuterLoopCertificate CertifyOuterLoop(const HomotopyProblem& problem, double psi) {
  OuterLoopCertificate out;
  out.A_C = OuterLoopMatrix(problem.fl.relative_degrees(), problem.settings.outer_gain,
                            problem.settings.outer_integral_gain);
  const Eigen::Index n = out.A_C.rows();
  if (!(psi > 0)) {
    const double abscissa = Eigen::EigenSolver<Eigen::MatrixXd>(out.A_C, false).eigenvalues().real().maxCoeff();
    psi = -abscissa;  // ψ_max / 2 (the spec's gains are Hurwitz, so this is > 0)
  }
  out.certificate = certify::ComputeLinearCertificate(out.A_C, Eigen::MatrixXd::Identity(n, n), psi, 0.0);
  if (out.certificate.R.size() == 0) return out;
  out.certificate.R = 0.5 * (out.certificate.R + out.certificate.R.transpose());  // exactly symmetric, as stored
  out.verification = certify::ProveLinearCertificate(
      out.A_C, &out.certificate, [&](const certify::Certificate& candidate) {
        OuterLoopCertificate trial;
        trial.certificate = candidate;
        return VerifyOuterLoop(problem, ClaimOf(problem, trial));
      });
  return out;
}

const char* OuterLoopCertificateScope() {
  return "it covers the ζ dynamics only (the output-error chain H, H', …, H^(r−1) of the outer loop), not the "
         "state x nor the zero dynamics: it does not say that a run is fine";
}

std::string OuterLoopCertificate::BriefReport() const {
  if (!certified()) {
    return "outer loop not certified: " +
           (certificate.certified ? verification.BriefReport() : certificate.message) + "; " +
           OuterLoopCertificateScope();
  }
  return fmt::format("outer loop certified: ‖ζ(t)‖² ≤ {:.6g} e^(−{:.6g} t) ‖ζ(0)‖² (ψ = {:.6g}, {}); {}", certificate.mu,
                     certificate.phi, certificate.psi, verification.BriefReport(), OuterLoopCertificateScope());
}

}  // namespace stabilis::homotopy
