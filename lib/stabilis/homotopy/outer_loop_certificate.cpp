#include "stabilis/homotopy/outer_loop_certificate.hpp"

#include <fmt/core.h>

#include <algorithm>

#include "stabilis/certify/verify_definiteness.hpp"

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
