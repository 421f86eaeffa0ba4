#include "stabilis/certify/lyapunov.hpp"

#include <cblas.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "stabilis/certify/internal/compensated_residual.hpp"
#include "stabilis/certify/internal/lyapunov_balancing.hpp"
#include "stabilis/certify/internal/lyapunov_common.hpp"
#include "stabilis/certify/internal/schur_lyapunov_solver.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::certify {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;

// Below this order Eigen's products beat the BLAS call overhead.
constexpr Index kBlasMinN = 32;

blasint I(Index i) { return static_cast<blasint>(i); }

constexpr double kUnitRoundoff = std::numeric_limits<double>::epsilon() / 2.0;

// E = AᵀR + RA + ψR + S in double for exactly symmetric R and S: one dsyr2k (2n³ flops).
MatrixXd DoubleResidual(const MatrixXd& A, const MatrixXd& R, const MatrixXd& S, double psi) {
  const Index n = A.rows();
  MatrixXd E = S + psi * R;
  if (n >= kBlasMinN) {
    cblas_dsyr2k(CblasColMajor, CblasUpper, CblasTrans, I(n), I(n), 1.0, A.data(), I(n), R.data(), I(n), 1.0,
                 E.data(), I(n));
    internal::MirrorUpperToLower(E);
  } else {
    const MatrixXd F = A.transpose() * R;
    E += F + F.transpose();  // R A = (Aᵀ R)ᵀ for symmetric R: E stays exactly symmetric
  }
  return E;
}

double ScaledBy(double residual_norm, double a_norm, double psi, double r_norm, double s_norm) {
  const double denominator = (2.0 * a_norm + std::abs(psi)) * r_norm + s_norm;
  return denominator > 0.0 ? residual_norm / denominator : 0.0;
}

bool WantsRefinement(const LyapunovOptions& options, const internal::TriangularSolveStatus& st, double bound) {
  switch (options.refinement) {
    case LyapunovRefinement::kNever: return false;
    case LyapunovRefinement::kAlways: return true;
    case LyapunovRefinement::kAuto: return st.scale != 1.0 || st.perturbed || bound > options.refine_above;
  }
  return false;
}

}  // namespace

std::string LyapunovMethodToString(LyapunovMethod method) {
  switch (method) {
    case LyapunovMethod::kAuto: return "auto";
    case LyapunovMethod::kEigen: return "eigen";
    case LyapunovMethod::kLapack: return "lapack";
  }
  return "unknown";
}

bool StringToLyapunovMethod(const std::string& text, LyapunovMethod* method) {
  for (LyapunovMethod m : {LyapunovMethod::kAuto, LyapunovMethod::kEigen, LyapunovMethod::kLapack}) {
    if (text == LyapunovMethodToString(m)) {
      *method = m;
      return true;
    }
  }
  return false;
}

std::string LyapunovStatusToString(LyapunovSolution::Status status) {
  switch (status) {
    case LyapunovSolution::Status::kOk: return "ok";
    case LyapunovSolution::Status::kNoSolution: return "no_solution";
    case LyapunovSolution::Status::kIllConditioned: return "ill_conditioned";
    case LyapunovSolution::Status::kFailed: return "failed";
  }
  return "unknown";
}

bool LyapunovOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& text) {
    if (error != nullptr) *error = text;
    return false;
  };
  if (lapack_min_n < 1) return fail(fmt::format("lapack_min_n = {} must be >= 1", lapack_min_n));
  if (block_size < 4) return fail(fmt::format("block_size = {} must be >= 4", block_size));
  if (!(max_condition > 0.0)) return fail(fmt::format("max_condition = {} must be > 0", max_condition));
  if (!(max_scaled_residual > 0.0))
    return fail(fmt::format("max_scaled_residual = {} must be > 0", max_scaled_residual));
  if (!(refine_above > 0.0)) return fail(fmt::format("refine_above = {} must be > 0", refine_above));
  if (max_refinement_steps < 0)
    return fail(fmt::format("max_refinement_steps = {} must be >= 0", max_refinement_steps));
  if (!(max_forward_error > 0.0)) return fail(fmt::format("max_forward_error = {} must be > 0", max_forward_error));
  return true;
}

std::string LyapunovSolution::BriefReport() const {
  std::string text = fmt::format(
      "Lyapunov ({}): {}, n = {}, scaled residual = {:.3g}, sep = {:.3g}, condition = {:.3g}, "
      "forward error estimate = {:.2g}, refinement steps = {}, {}, spectral abscissa = {:.6g}, psi_max = {:.6g}",
      LyapunovMethodToString(method_used), LyapunovStatusToString(status), R.rows(), scaled_residual,
      sep_estimate, condition_estimate, forward_error_estimate, refinement_steps,
      balanced ? fmt::format("balanced (scale ratio {:.3g})", balance_ratio) : "not balanced", spectral_abscissa,
      psi_max);
  if (!message.empty()) text += "; " + message;
  if (!note.empty()) text += "; note: " + note;
  return text;
}

double ScaledLyapunovResidual(const MatrixXd& A_C, const MatrixXd& R, const MatrixXd& S, double psi) {
  const Index n = A_C.rows();
  const double denominator = (2.0 * A_C.norm() + std::abs(psi)) * R.norm() + S.norm();
  if (!(denominator > 0.0)) return 0.0;
  const bool symmetric = R == R.transpose() && S == S.transpose();
  double sum = 0.0;
  if (symmetric && n >= kBlasMinN) {
    // E = A_Cᵀ R + Rᵀ A_C + (ψ R + S) on the upper triangle by one dsyr2k (2n³ flops).
    MatrixXd E = S + psi * R;
    cblas_dsyr2k(CblasColMajor, CblasUpper, CblasTrans, I(n), I(n), 1.0, A_C.data(), I(n), R.data(), I(n), 1.0,
                 E.data(), I(n));
    for (Index j = 0; j < n; ++j) {
      sum += E(j, j) * E(j, j);
      sum += 2.0 * E.col(j).head(j).squaredNorm();
    }
  } else {
    MatrixXd E = S + psi * R;
    if (n >= kBlasMinN) {
      cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, I(n), I(n), I(n), 1.0, A_C.data(), I(n), R.data(),
                  I(n), 1.0, E.data(), I(n));
      cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, I(n), I(n), I(n), 1.0, R.data(), I(n), A_C.data(),
                  I(n), 1.0, E.data(), I(n));
    } else {
      E.noalias() += A_C.transpose() * R;
      E.noalias() += R * A_C;
    }
    sum = E.squaredNorm();
  }
  return std::sqrt(sum) / denominator;
}

double LyapunovSymmetryTolerance(Index n) { return internal::SymmetryTolerance(n); }

LyapunovSolution SolveShiftedLyapunov(const MatrixXd& A_C, const MatrixXd& S_given, double psi,
                                      const LyapunovOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw PreconditionError("SolveShiftedLyapunov: invalid options: " + error);
  LyapunovSolution solution;
  solution.s_asymmetry = internal::CheckLyapunovInput("SolveShiftedLyapunov", A_C, S_given, psi);
  const Index n = A_C.rows();
  const bool use_lapack = options.method == LyapunovMethod::kLapack ||
                          (options.method == LyapunovMethod::kAuto && n >= options.lapack_min_n);
  solution.method_used = use_lapack ? LyapunovMethod::kLapack : LyapunovMethod::kEigen;
  MatrixXd S_symmetrized;
  if (solution.s_asymmetry > 0.0) {
    S_symmetrized = 0.5 * (S_given + S_given.transpose());
    solution.note = fmt::format(
        "S was symmetrized to (S + S^T)/2: its asymmetry ||S - S^T||_F / ||S||_F = {:.3g} is rounding (<= {:.3g})",
        solution.s_asymmetry, internal::SymmetryTolerance(n));
  }
  const MatrixXd& S = solution.s_asymmetry > 0.0 ? S_symmetrized : S_given;

  // 0. The balanced equation A_bᵀ R_b + R_b A_b + ψ R_b = −S_b (exact similarity).
  const internal::LyapunovBalancing balancing =
      options.balance ? internal::LyapunovBalancing(A_C, /*scale=*/true) : internal::LyapunovBalancing::Identity(A_C);
  solution.balanced = !balancing.is_identity();
  solution.balance_ratio = balancing.max_scale_ratio();
  const MatrixXd& A_b = balancing.balanced_A();

  // 1. A_b = Q T Qᵀ; the existence check reads the spectrum off T.
  const internal::SchurLyapunovSolver solver(A_b, psi, use_lapack, options.block_size);
  if (solver.info() != 0) {
    solution.status = LyapunovSolution::Status::kFailed;
    solution.message = fmt::format("the real Schur decomposition did not converge ({} info = {})",
                                   use_lapack ? "dgees" : "Eigen::RealSchur", solver.info());
    return solution;
  }
  const double a_b_norm = A_b.norm();
  if (!internal::CheckExistence(solver.real_parts(), psi, static_cast<double>(n) * kUnitRoundoff * a_b_norm,
                                &solution))
    return solution;
  const MatrixXd S_b = balancing.ToBalanced(S);
  if (!S_b.allFinite()) {
    solution.status = LyapunovSolution::Status::kFailed;
    solution.message = fmt::format("the balanced S overflows (balancing scale ratio {:.3g}); retry with balance off",
                                   solution.balance_ratio);
    return solution;
  }

  // 2–4. First solve.
  internal::TriangularSolveStatus st;
  MatrixXd R_b = solver.Solve(S_b, &st);
  solution.scale = st.scale;
  const bool perturbed = st.perturbed;  // a property of T: corrections perturb the same small systems
  if (options.estimate_sep) solver.ComputeSep(&solution.sep_estimate, &solution.condition_estimate);
  const double s_b_norm = S_b.norm();
  MatrixXd E_b = DoubleResidual(A_b, R_b, S_b, psi);
  // A residual computed in double is known only to ~u of its terms (it can even round to 0), so the
  // first-order bound uses max(scaled residual, u).
  const double bound = solution.condition_estimate *
                       std::max(ScaledBy(E_b.norm(), a_b_norm, psi, R_b.norm(), s_b_norm), kUnitRoundoff);
  solution.forward_error_estimate = std::max(bound, kUnitRoundoff);

  // 5. Refinement with double-double residuals, reusing the Schur form. The correction's size in the
  //    original coordinates estimates the error of the iterate it corrects.
  if (R_b.allFinite() && WantsRefinement(options, st, bound)) {
    double previous = std::numeric_limits<double>::infinity();
    for (int step = 0; step < options.max_refinement_steps; ++step) {
      const MatrixXd E = internal::CompensatedLyapunovResidual(A_b, R_b, S_b, psi);
      internal::TriangularSolveStatus correction_status;
      MatrixXd delta = solver.Solve(E, &correction_status);
      const double size = balancing.OriginalNorm(delta) / balancing.OriginalNorm(R_b);
      if (!delta.allFinite()) break;
      if (!(size < previous)) {  // not contracting (cond × u ≳ 1): keep the iterate, stop
        solution.refinement_stagnated = size > 2.0 * kUnitRoundoff;
        if (solution.refinement_stagnated) previous = size;
        break;
      }
      R_b += delta;
      ++solution.refinement_steps;
      previous = size;
      if (size <= kUnitRoundoff) break;
    }
    if (solution.refinement_steps > 0) {
      solution.forward_error_estimate = std::max(previous, kUnitRoundoff);
      E_b = DoubleResidual(A_b, R_b, S_b, psi);
    }
  }

  // 6. Back to the original coordinates; the residual maps back exactly.
  solution.R = balancing.FromBalanced(R_b);
  solution.scaled_residual =
      ScaledBy(balancing.OriginalNorm(E_b), A_C.norm(), psi, solution.R.norm(), S.norm());
  const internal::IllConditioningEvidence evidence =
      internal::DiagnoseFromSchur(solver.real_parts(), solver.imag_parts(), solver.shifted_T(), psi);
  internal::FinishSolution(perturbed, options.max_condition, options.max_scaled_residual, options.max_forward_error,
                           &evidence, &solution);
  return solution;
}

}  // namespace stabilis::certify
