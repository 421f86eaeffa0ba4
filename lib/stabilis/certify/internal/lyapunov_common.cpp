#include "stabilis/certify/internal/lyapunov_common.hpp"

#include <fmt/format.h>

#include <cmath>

#include "stabilis/model/error.hpp"

namespace stabilis::certify::internal {

void CheckLyapunovInput(const char* function, const Eigen::MatrixXd& A_C, const Eigen::MatrixXd& S, double psi) {
  auto fail = [&](const std::string& what) { throw PreconditionError(std::string(function) + ": " + what); };
  if (A_C.rows() != A_C.cols() || A_C.rows() == 0)
    fail(fmt::format("A_C must be square and non-empty, got {}x{}", A_C.rows(), A_C.cols()));
  if (S.rows() != A_C.rows() || S.cols() != A_C.cols())
    fail(fmt::format("S must be {}x{} like A_C, got {}x{}", A_C.rows(), A_C.cols(), S.rows(), S.cols()));
  if (!std::isfinite(psi)) fail(fmt::format("psi must be finite, got {}", psi));
  if (!A_C.allFinite()) fail("A_C has a non-finite entry");
  if (!S.allFinite()) fail("S has a non-finite entry");
  const double asym = (S - S.transpose()).norm();
  if (asym > 1e-12 * S.norm())
    fail(fmt::format("S must be symmetric, got ||S - S^T||_F / ||S||_F = {:.3g}", asym / S.norm()));
}

bool CheckExistence(const Eigen::VectorXd& real_parts, double psi, LyapunovSolution* solution) {
  const double abscissa = real_parts.maxCoeff();
  solution->spectral_abscissa = abscissa;
  solution->psi_max = -2.0 * abscissa;
  if (abscissa + 0.5 * psi < 0.0) return true;
  solution->status = LyapunovSolution::Status::kNoSolution;
  if (abscissa >= 0.0) {
    solution->message = fmt::format(
        "A_C has an eigenvalue with Re = {:.17g} >= 0: it is not Hurwitz, so no psi >= 0 admits a positive "
        "definite R (largest admissible psi = {:.17g})",
        abscissa, solution->psi_max);
  } else {
    solution->message = fmt::format(
        "psi = {:.17g} is too large: A_C has an eigenvalue with Re = {:.17g} >= -psi/2 = {:.17g}; the largest "
        "admissible psi is {:.17g} (psi must be < -2 x spectral abscissa)",
        psi, abscissa, -0.5 * psi, solution->psi_max);
  }
  return false;
}

void FinishSolution(const Eigen::MatrixXd& A_C, const Eigen::MatrixXd& S, double psi, bool perturbed,
                    double max_condition, double max_scaled_residual, LyapunovSolution* solution) {
  using Status = LyapunovSolution::Status;
  if (!solution->R.allFinite()) {
    solution->status = Status::kFailed;
    solution->message = "the solution has non-finite entries (overflow: the equation is nearly singular)";
    return;
  }
  solution->scaled_residual = ScaledLyapunovResidual(A_C, solution->R, S, psi);
  if (!(solution->scaled_residual <= max_scaled_residual)) {
    solution->status = Status::kFailed;
    solution->message = fmt::format("scaled residual {:.3g} exceeds the tolerance {:.3g}",
                                    solution->scaled_residual, max_scaled_residual);
    return;
  }
  if (solution->condition_estimate > max_condition) {
    solution->status = Status::kIllConditioned;
    solution->message = fmt::format(
        "ill-conditioned: condition estimate {:.3g} > {:.3g} (sep = {:.3g}); an eigenvalue of A_C is close to "
        "Re = -psi/2 (largest admissible psi = {:.17g})",
        solution->condition_estimate, max_condition, solution->sep_estimate, solution->psi_max);
    return;
  }
  if (solution->scale != 1.0 || perturbed) {
    solution->status = Status::kIllConditioned;
    solution->message = fmt::format(
        "ill-conditioned: the triangular solve had to {} (scale = {:.3g})",
        perturbed ? "perturb a nearly singular block" : "rescale to avoid overflow", solution->scale);
    return;
  }
  solution->status = Status::kOk;
  solution->message.clear();
}

bool IsIdentity(const Eigen::MatrixXd& S) {
  for (Eigen::Index j = 0; j < S.cols(); ++j)
    for (Eigen::Index i = 0; i < S.rows(); ++i)
      if (S(i, j) != (i == j ? 1.0 : 0.0)) return false;
  return true;
}

}  // namespace stabilis::certify::internal
