#include "stabilis/certify/stein.hpp"

#include <cblas.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "stabilis/certify/internal/lyapunov_common.hpp"
#include "stabilis/certify/internal/real_schur.hpp"
#include "stabilis/certify/internal/stein_residual.hpp"
#include "stabilis/certify/internal/triangular_lyapunov.hpp"
#include "stabilis/certify/internal/triangular_stein.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::certify {
namespace {

// Stein-prefixed names: lyapunov.cpp's anonymous helpers (I, DoubleResidual, ScaledBy, …) live in
// this namespace and may share a unity batch with this file.
using Eigen::Index;
using Eigen::MatrixXd;

blasint SteinInt(Index i) { return static_cast<blasint>(i); }

void CheckSteinInput(const MatrixXd& Phi, const MatrixXd& S, double psi, double sample_period,
                     double* asymmetry) {
  auto fail = [](const std::string& what) {
    throw PreconditionError("SolveShiftedStein: " + what);
  };
  if (Phi.rows() != Phi.cols() || Phi.rows() == 0)
    fail(fmt::format("Phi must be square and non-empty, got {}x{}", Phi.rows(), Phi.cols()));
  if (S.rows() != Phi.rows() || S.cols() != Phi.cols())
    fail(fmt::format("S must be {}x{} like Phi, got {}x{}", Phi.rows(), Phi.cols(), S.rows(),
                     S.cols()));
  if (!std::isfinite(sample_period) || !(sample_period > 0.0))
    fail(fmt::format("sample_period must be finite and > 0, got {}", sample_period));
  if (!std::isfinite(psi) || psi < 0.0)
    fail(fmt::format("psi must be finite and >= 0, got {}", psi));
  if (!Phi.allFinite()) fail("Phi has a non-finite entry");
  if (!S.allFinite()) fail("S has a non-finite entry");
  const double s_norm = S.norm();
  *asymmetry = s_norm > 0.0 ? (S - S.transpose()).norm() / s_norm : 0.0;
  const double tolerance = internal::SymmetryTolerance(S.rows());
  if (*asymmetry > tolerance)
    fail(fmt::format(
        "S must be symmetric (to rounding), got ||S - S^T||_F / ||S||_F = {:.3g} > {:.3g} = {} n u",
        *asymmetry, tolerance, internal::kSymmetryFactor));
}

// R = Q X Qᵀ for Tᵀ X T − γ X = −Qᵀ S Q, Φ = Q T Qᵀ; R exactly symmetric.
MatrixXd SteinSolveWithSchur(const internal::RealSchurForm& schur, double gamma, const MatrixXd& S,
                             int leaf_size, bool* perturbed) {
  const MatrixXd& Q = schur.Q;
  const Index n = Q.rows();
  const blasint ni = SteinInt(n);
  // 1. X ← −Qᵀ S Q (the triangular solver reads the upper triangle).
  MatrixXd X(n, n);
  if (internal::IsIdentity(S)) {  // the certificate's usual S: Qᵀ I Q = I
    X = -MatrixXd::Identity(n, n);
  } else {
    MatrixXd SQ(n, n);
    cblas_dsymm(CblasColMajor, CblasLeft, CblasUpper, ni, ni, 1.0, S.data(), ni, Q.data(), ni, 0.0,
                SQ.data(), ni);
    cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, ni, ni, ni, -1.0, Q.data(), ni, SQ.data(),
                ni, 0.0, X.data(), ni);
  }
  // 2. Tᵀ X T − γ X = −Qᵀ S Q on the upper triangle.
  *perturbed =
      internal::SolveTriangularSteinRecursive(schur.T, X, gamma, leaf_size).perturbed || *perturbed;
  // 3. With X = U + Uᵀ, U the upper triangle of X with halved diagonal: R = (Q U) Qᵀ + Q (Q U)ᵀ,
  //    one dtrmm and one dsyr2k (as schur_lyapunov_solver.cpp).
  X.diagonal() *= 0.5;
  MatrixXd QU = Q;
  cblas_dtrmm(CblasColMajor, CblasRight, CblasUpper, CblasNoTrans, CblasNonUnit, ni, ni, 1.0,
              X.data(), ni, QU.data(), ni);
  MatrixXd R(n, n);
  cblas_dsyr2k(CblasColMajor, CblasUpper, CblasNoTrans, ni, ni, 1.0, QU.data(), ni, Q.data(), ni,
               0.0, R.data(), ni);
  internal::MirrorUpperToLower(R);
  return R;
}

// ‖ΦᵀRΦ − γR + S‖_F / ((‖Φ‖_F² + γ)‖R‖_F + ‖S‖_F) in double for symmetric R and S: with
// R = U + Uᵀ (U its upper triangle, halved diagonal), ΦᵀRΦ = Φᵀ(UΦ) + (UΦ)ᵀΦ, one dtrmm and one
// dsyr2k (3n³ flops) on the upper triangle of E.
double SteinScaledResidualOf(const MatrixXd& Phi, const MatrixXd& R, const MatrixXd& S,
                             double gamma) {
  const Index n = Phi.rows();
  const blasint ni = SteinInt(n);
  const double phi_norm = Phi.norm();
  const double denominator = (phi_norm * phi_norm + gamma) * R.norm() + S.norm();
  if (!(denominator > 0.0)) return 0.0;
  MatrixXd U = R;
  U.diagonal() *= 0.5;
  MatrixXd V = Phi;
  cblas_dtrmm(CblasColMajor, CblasLeft, CblasUpper, CblasNoTrans, CblasNonUnit, ni, ni, 1.0,
              U.data(), ni, V.data(), ni);
  MatrixXd E = S - gamma * R;
  cblas_dsyr2k(CblasColMajor, CblasUpper, CblasTrans, ni, ni, 1.0, Phi.data(), ni, V.data(), ni,
               1.0, E.data(), ni);
  double sum = 0.0;
  for (Index j = 0; j < n; ++j) sum += E(j, j) * E(j, j) + 2.0 * E.col(j).head(j).squaredNorm();
  return std::sqrt(sum) / denominator;
}

}  // namespace

std::string SteinStatusToString(SteinSolution::Status status) {
  switch (status) {
    case SteinSolution::Status::kOk:
      return "ok";
    case SteinSolution::Status::kNoSolution:
      return "no_solution";
    case SteinSolution::Status::kFailed:
      return "failed";
  }
  return "unknown";
}

bool SteinOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& text) {
    if (error != nullptr) *error = text;
    return false;
  };
  if (lapack_min_n < 1) return fail(fmt::format("lapack_min_n = {} must be >= 1", lapack_min_n));
  if (block_size < 4) return fail(fmt::format("block_size = {} must be >= 4", block_size));
  if (max_refinement_steps < 0)
    return fail(fmt::format("max_refinement_steps = {} must be >= 0", max_refinement_steps));
  if (!(refine_above > 0.0))
    return fail(fmt::format("refine_above = {} must be > 0", refine_above));
  if (!(max_scaled_residual > 0.0))
    return fail(fmt::format("max_scaled_residual = {} must be > 0", max_scaled_residual));
  return true;
}

SteinSolution SolveShiftedStein(const MatrixXd& Phi, const MatrixXd& S_given, double psi,
                                double sample_period, const SteinOptions& options) {
  std::string error;
  if (!options.IsValid(&error))
    throw PreconditionError("SolveShiftedStein: invalid options: " + error);
  double asymmetry = 0.0;
  CheckSteinInput(Phi, S_given, psi, sample_period, &asymmetry);
  const MatrixXd S_symmetrized =
      asymmetry > 0.0 ? MatrixXd(0.5 * (S_given + S_given.transpose())) : MatrixXd();
  const MatrixXd& S = asymmetry > 0.0 ? S_symmetrized : S_given;
  const Index n = Phi.rows();

  SteinSolution solution;
  solution.gamma = std::exp(-psi * sample_period);
  const double sqrt_gamma = std::exp(-0.5 * psi * sample_period);

  // 1. Φ = Q T Qᵀ; ρ(Φ) from T's diagonal blocks.
  const bool use_lapack = n >= options.lapack_min_n;
  const internal::RealSchurForm schur = internal::ComputeRealSchur(Phi, use_lapack);
  if (schur.info != 0) {
    solution.message =
        fmt::format("the real Schur decomposition of Phi did not converge ({} info = {})",
                    use_lapack ? "dgees" : "Eigen::RealSchur", schur.info);
    return solution;
  }
  double rho = 0.0;
  for (Index k = 0; k < n; ++k) rho = std::max(rho, std::hypot(schur.wr(k), schur.wi(k)));
  solution.spectral_radius = rho;
  solution.psi_max =
      rho > 0.0 ? -2.0 * std::log(rho) / sample_period : std::numeric_limits<double>::infinity();
  if (!(rho < sqrt_gamma)) {
    solution.status = SteinSolution::Status::kNoSolution;
    solution.message = fmt::format(
        "spectral radius rho(Phi) = {:.17g} >= sqrt(gamma) = exp(-psi Ts / 2) = {:.17g} (psi = "
        "{:.6g}, Ts = {:.6g}): "
        "no positive definite solution; the largest admissible psi is psi_max = -2 ln(rho) / Ts = "
        "{:.17g}",
        rho, sqrt_gamma, psi, sample_period, solution.psi_max);
    return solution;
  }

  // 2. First solve.
  bool perturbed = false;
  MatrixXd R = SteinSolveWithSchur(schur, solution.gamma, S, options.block_size, &perturbed);
  double residual = R.allFinite() ? SteinScaledResidualOf(Phi, R, S, solution.gamma)
                                  : std::numeric_limits<double>::infinity();

  // 3. Refinement Φᵀ Δ Φ − γ Δ = −E with E the double-double residual, reusing the Schur form,
  //    while it lowers the scaled residual.
  if (R.allFinite() && residual > options.refine_above) {
    for (int step = 0; step < options.max_refinement_steps; ++step) {
      const MatrixXd E = internal::CompensatedSteinResidual(Phi, R, S, solution.gamma);
      const MatrixXd delta =
          SteinSolveWithSchur(schur, solution.gamma, E, options.block_size, &perturbed);
      if (!delta.allFinite()) break;
      MatrixXd candidate = R + delta;
      const double candidate_residual = SteinScaledResidualOf(Phi, candidate, S, solution.gamma);
      if (!(candidate_residual < residual)) break;
      R = std::move(candidate);
      residual = candidate_residual;
      ++solution.refinement_steps;
      if (residual <= options.refine_above) break;
    }
  }
  solution.scaled_residual = residual;
  solution.R = std::move(R);

  if (!solution.R.allFinite()) {
    solution.status = SteinSolution::Status::kFailed;
    solution.message = "the solution has a non-finite entry";
  } else if (!(residual <= options.max_scaled_residual)) {
    solution.status = SteinSolution::Status::kFailed;
    solution.message = fmt::format(
        "scaled residual {:.3g} > max_scaled_residual = {:.3g} after {} refinement steps{} (margin "
        "sqrt(gamma) - "
        "rho(Phi) = {:.3g})",
        residual, options.max_scaled_residual, solution.refinement_steps,
        perturbed ? "; a nearly singular 1x1/2x2 system was perturbed (lambda_i lambda_j ~ gamma)"
                  : "",
        sqrt_gamma - rho);
  } else {
    solution.status = SteinSolution::Status::kOk;
  }
  return solution;
}

}  // namespace stabilis::certify
