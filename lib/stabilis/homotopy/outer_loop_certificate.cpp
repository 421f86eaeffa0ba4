#include "stabilis/homotopy/outer_loop_certificate.hpp"

#include <fmt/core.h>

#include <algorithm>

#include "stabilis/certify/verify_definiteness.hpp"

namespace stabilis::homotopy {

Eigen::MatrixXd OuterLoopMatrix(const std::vector<int>& relative_degrees, const std::vector<double>& outer_gain) {
  int size = 0;
  for (int r : relative_degrees) size += r;
  Eigen::MatrixXd A_C = Eigen::MatrixXd::Zero(size, size);
  int at = 0;
  for (int r : relative_degrees) {  // ζ = (H, Ḣ, …, H^(r−1)): ζ_k' = ζ_{k+1}, ζ_{r−1}' = −Σ c_k ζ_k
    for (int k = 0; k + 1 < r; ++k) A_C(at + k, at + k + 1) = 1;
    for (int k = 0; k < r; ++k) A_C(at + r - 1, at + k) = -outer_gain[static_cast<size_t>(k)];
    at += r;
  }
  return A_C;
}

OuterLoopCertificate CertifyOuterLoop(const HomotopyProblem& problem, double psi) {
  OuterLoopCertificate out;
  out.A_C = OuterLoopMatrix(problem.fl.relative_degrees(), problem.settings.outer_gain);
  const Eigen::Index n = out.A_C.rows();
  if (!(psi > 0)) {
    const double abscissa = Eigen::EigenSolver<Eigen::MatrixXd>(out.A_C, false).eigenvalues().real().maxCoeff();
    psi = -abscissa;  // ψ_max / 2 (the spec's gains are Hurwitz, so this is > 0)
  }
  out.certificate = certify::ComputeLinearCertificate(out.A_C, Eigen::MatrixXd::Identity(n, n), psi, 0.0);
  certify::RoundOutwardForVerification(out.A_C, &out.certificate);
  namespace verify = certify::verify;
  verify::CertificateClaim claim;
  claim.psi = out.certificate.psi;
  claim.R = out.certificate.R;
  claim.r_lo = out.certificate.lambda_min_R;
  claim.r_hi = out.certificate.lambda_max_R;
  claim.phi_lo = out.certificate.phi;
  claim.mu = out.certificate.mu;
  if (claim.R.size() > 0) {
    claim.R = 0.5 * (claim.R + claim.R.transpose());  // the verifier wants exact symmetry
    out.certificate.R = claim.R;
    out.verification = verify::VerifyCertificate(verify::ExactMatrix::FromDouble(out.A_C), claim);
  }
  return out;
}

std::string OuterLoopCertificate::BriefReport() const {
  if (!certified()) {
    return "outer loop not certified: " +
           (certificate.certified ? verification.BriefReport() : certificate.message);
  }
  return fmt::format("outer loop certified: ‖ζ(t)‖² ≤ {:.6g} e^(−{:.6g} t) ‖ζ(0)‖² (ψ = {:.6g}, {})", certificate.mu,
                     certificate.phi, certificate.psi, verification.BriefReport());
}

}  // namespace stabilis::homotopy
