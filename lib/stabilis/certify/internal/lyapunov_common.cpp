#include "stabilis/certify/internal/lyapunov_common.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "stabilis/analysis/spectrum.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::certify::internal {
namespace {

constexpr double kUnitRoundoff = std::numeric_limits<double>::epsilon() / 2.0;

// Why the condition estimate is large, with the numbers that show it.
std::string ConditionCause(const LyapunovSolution& s, const IllConditioningEvidence* evidence) {
  std::string text = fmt::format("condition estimate {:.3g} > max_condition, sep = {:.3g}", s.condition_estimate,
                                 s.sep_estimate);
  if (evidence == nullptr) return text;
  // sep₂ ≤ 2 min |Re λ̃| = min |λ̃i + λ̃j| always, with equality for a normal A_C. A sep within 10×
  // of it is explained by that eigenvalue; a sep far below it is the non-normality of A_C.
  if (s.sep_estimate >= 0.1 * evidence->pair_gap) {
    text += fmt::format(
        ": an eigenvalue is near the boundary Re = -psi/2 = {:.6g}: lambda = {} gives |lambda + conj(lambda) + psi| "
        "= {:.3g} (largest admissible psi = {:.17g})",
        -0.5 * evidence->psi, analysis::EigenvalueToString(evidence->lambda), evidence->pair_gap, s.psi_max);
  } else {
    text += fmt::format(
        ": A_C is far from normal (every eigenvalue is far from Re = -psi/2): sep is {:.3g}x below "
        "min |lambda_i + lambda_j + psi| = "
        "{:.3g}; departure from normality of the Schur form {:.3g} vs max |lambda + psi/2| = {:.3g}",
        evidence->pair_gap / s.sep_estimate, evidence->pair_gap, evidence->departure, evidence->max_modulus);
  }
  return text;
}

}  // namespace

double SymmetryTolerance(Eigen::Index n) { return kSymmetryFactor * static_cast<double>(n) * kUnitRoundoff; }

double CheckLyapunovInput(const char* function, const Eigen::MatrixXd& A_C, const Eigen::MatrixXd& S, double psi) {
  auto fail = [&](const std::string& what) { throw PreconditionError(std::string(function) + ": " + what); };
  if (A_C.rows() != A_C.cols() || A_C.rows() == 0)
    fail(fmt::format("A_C must be square and non-empty, got {}x{}", A_C.rows(), A_C.cols()));
  if (S.rows() != A_C.rows() || S.cols() != A_C.cols())
    fail(fmt::format("S must be {}x{} like A_C, got {}x{}", A_C.rows(), A_C.cols(), S.rows(), S.cols()));
  if (!std::isfinite(psi)) fail(fmt::format("psi must be finite, got {}", psi));
  if (!A_C.allFinite()) fail("A_C has a non-finite entry");
  if (!S.allFinite()) fail("S has a non-finite entry");
  const double s_norm = S.norm();
  const double asymmetry = s_norm > 0.0 ? (S - S.transpose()).norm() / s_norm : 0.0;
  const double tolerance = SymmetryTolerance(S.rows());
  if (asymmetry > tolerance)
    fail(fmt::format("S must be symmetric (to rounding), got ||S - S^T||_F / ||S||_F = {:.3g} > {:.3g} = {} n u",
                     asymmetry, tolerance, kSymmetryFactor));
  return asymmetry;
}

bool CheckExistence(const Eigen::VectorXd& real_parts, double psi, double tolerance, LyapunovSolution* solution) {
  const double abscissa = real_parts.maxCoeff();
  solution->spectral_abscissa = abscissa;
  solution->psi_max = -2.0 * abscissa;
  solution->eigenvalue_tolerance = tolerance;
  const double margin = abscissa + 0.5 * psi;
  if (margin < 0.0) return true;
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
  if (margin <= tolerance)
    solution->message += fmt::format(
        "; the margin Re lambda + psi/2 = {:.3g} is within the eigenvalue rounding tolerance {:.3g}, so the verdict "
        "is on the boundary to working precision",
        margin, tolerance);
  return false;
}

IllConditioningEvidence DiagnoseFromSchur(const Eigen::VectorXd& wr, const Eigen::VectorXd& wi,
                                          const Eigen::MatrixXd& shifted_T, double psi) {
  IllConditioningEvidence e;
  e.psi = psi;
  const Eigen::Index n = wr.size();
  std::vector<std::complex<double>> shifted(static_cast<size_t>(n));
  double sum_modulus2 = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    shifted[static_cast<size_t>(i)] = {wr(i) + 0.5 * psi, wi(i)};
    sum_modulus2 += std::norm(shifted[static_cast<size_t>(i)]);
    e.max_modulus = std::max(e.max_modulus, std::abs(shifted[static_cast<size_t>(i)]));
  }
  // With every Re λ̃ < 0 (existence), |λ̃_i + λ̃_j| ≥ |Re λ̃_i| + |Re λ̃_j|, so the smallest operator
  // eigenvalue pairs the eigenvalue closest to the boundary with its conjugate (or itself).
  e.pair_gap = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < n; ++i) {
    const double gap = 2.0 * std::abs(shifted[static_cast<size_t>(i)].real());
    if (gap < e.pair_gap) {
      e.pair_gap = gap;
      e.lambda = {wr(i), wi(i)};
    }
  }
  e.departure = std::sqrt(std::max(0.0, shifted_T.squaredNorm() - sum_modulus2));
  return e;
}

void FinishSolution(bool perturbed, double max_condition, double max_scaled_residual, double max_forward_error,
                    const IllConditioningEvidence* evidence, LyapunovSolution* solution) {
  using Status = LyapunovSolution::Status;
  LyapunovSolution& s = *solution;
  s.accurate = false;
  if (!s.R.allFinite()) {
    s.status = Status::kFailed;
    s.message = "the solution has non-finite entries (overflow: the equation is nearly singular)";
    return;
  }
  if (!(s.scaled_residual <= max_scaled_residual)) {
    s.status = Status::kFailed;
    s.message = fmt::format("scaled residual {:.3g} exceeds the tolerance {:.3g}", s.scaled_residual,
                            max_scaled_residual);
    return;
  }
  std::vector<std::string> causes;
  if (s.condition_estimate > max_condition) causes.push_back(ConditionCause(s, evidence));
  if (s.scale != 1.0)
    causes.push_back(fmt::format("LAPACK's triangular solver rescaled the right-hand side by scale = {:.3g} to "
                                 "avoid overflow",
                                 s.scale));
  if (perturbed) {
    std::string text = "the triangular solver perturbed a nearly singular 1x1/2x2 system";
    if (evidence != nullptr)
      text += fmt::format(" (min |lambda_i + lambda_j + psi| = {:.3g}, at lambda = {})", evidence->pair_gap,
                          analysis::EigenvalueToString(evidence->lambda));
    causes.push_back(text);
  }
  s.accurate = s.forward_error_estimate <= max_forward_error ||
               (std::isnan(s.forward_error_estimate) && causes.empty());
  if (causes.empty()) {
    s.status = Status::kOk;
    s.message.clear();
    return;
  }
  s.status = Status::kIllConditioned;
  const std::string basis =
      s.refinement_steps > 0
          ? fmt::format("size of the last correction after {} refinement step{}", s.refinement_steps,
                        s.refinement_steps == 1 ? "" : "s")
          : "condition x scaled residual, not refined";
  s.message = fmt::format("ill-conditioned: forward error <~ {:.2g} ({}; {} the {:.2g} accepted)",
                          s.forward_error_estimate, basis, s.accurate ? "within" : "NOT within", max_forward_error);
  for (const std::string& cause : causes) s.message += "; " + cause;
}

void FinishSolution(const Eigen::MatrixXd& A_C, const Eigen::MatrixXd& S, double psi, bool perturbed,
                    double max_condition, double max_scaled_residual, LyapunovSolution* solution) {
  if (solution->R.allFinite()) {
    solution->scaled_residual = ScaledLyapunovResidual(A_C, solution->R, S, psi);
    solution->forward_error_estimate =
        solution->condition_estimate * std::max(solution->scaled_residual, std::numeric_limits<double>::epsilon() / 2.0);
  }
  // The Kronecker cross-check accepts what its own condition × residual says is accurate to 1e-8.
  FinishSolution(perturbed, max_condition, max_scaled_residual, 1e-8, nullptr, solution);
}

bool IsIdentity(const Eigen::MatrixXd& S) {
  for (Eigen::Index j = 0; j < S.cols(); ++j)
    for (Eigen::Index i = 0; i < S.rows(); ++i)
      if (S(i, j) != (i == j ? 1.0 : 0.0)) return false;
  return true;
}

}  // namespace stabilis::certify::internal
