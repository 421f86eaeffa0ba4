#include "stabilis/certify/lyapunov.hpp"

#include <cblas.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "stabilis/certify/internal/lyapunov_common.hpp"
#include "stabilis/certify/internal/norm1_estimate.hpp"
#include "stabilis/certify/internal/real_schur.hpp"
#include "stabilis/certify/internal/triangular_lyapunov.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::certify {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;

// Below this order Eigen's products beat the BLAS call overhead.
constexpr Index kBlasMinN = 32;

blasint I(Index i) { return static_cast<blasint>(i); }

// Triangular solve Tᵀ X + X T = scale·C on the upper triangle of C, by the chosen kernel.
internal::TriangularSolveStatus SolveTriangular(const MatrixXd& T, Eigen::Ref<MatrixXd> C, bool blocked,
                                                int block_size) {
  return blocked ? internal::SolveTriangularLyapunovRecursive(T, C, block_size)
                 : internal::SolveTriangularLyapunovUnblocked(T, C);
}

// 1-norm of the symmetric matrix whose `upper` (or lower) triangle V holds (LAPACK dlansy '1').
double SymmetricOneNorm(const MatrixXd& V, bool upper) {
  const Index n = V.rows();
  Eigen::VectorXd col(n);
  col.setZero();
  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i < n; ++i) {
      const bool in_triangle = upper ? i <= j : i >= j;
      if (!in_triangle) continue;
      col(j) += std::abs(V(i, j));
      if (i != j) col(i) += std::abs(V(i, j));
    }
  return col.maxCoeff();
}

// SLICOT SB03MD's SEP: 1 / ‖Ω⁻¹‖₁ for Ω(X) = T̃ᵀX + XT̃ restricted to symmetric X, estimated by
// dlacn2. Each product symmetrizes the estimator's vector from its heavier triangle (as SB03MD)
// and applies Ω⁻¹ (or its adjoint X ↦ solution of T̃X + XT̃ᵀ = V, computed on the reversed
// matrix U = P T̃ᵀ P, which is again quasi-triangular: P T̃ P = Uᵀ).
void EstimateSep(const MatrixXd& T, bool blocked, int block_size, LyapunovSolution* solution) {
  const Index n = T.rows();
  const MatrixXd U = T.transpose().reverse();
  double scale = 1.0;
  MatrixXd work(n, n);
  auto apply = [&](Eigen::Ref<Eigen::VectorXd> x, bool transpose) {
    Eigen::Map<MatrixXd> V(x.data(), n, n);
    const bool upper = SymmetricOneNorm(V, true) >= SymmetricOneNorm(V, false);
    if (upper) {
      work = V;
    } else {
      work = V.transpose();  // the lower triangle becomes the upper one
    }
    internal::MirrorUpperToLower(work);
    if (transpose) work = work.reverse().eval();  // P V P
    const internal::TriangularSolveStatus st = SolveTriangular(transpose ? U : T, work, blocked, block_size);
    scale = std::min(scale, st.scale);
    internal::MirrorUpperToLower(work);
    if (transpose) {
      V = work.reverse();
    } else {
      V = work;
    }
  };
  const double est = internal::EstimateOneNorm(static_cast<int>(n * n), apply);
  const double t_norm = T.cwiseAbs().colwise().sum().maxCoeff();
  solution->sep_estimate = est > 0.0 ? scale / est : std::numeric_limits<double>::infinity();
  solution->condition_estimate = 2.0 * t_norm * est / scale;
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
  return true;
}

std::string LyapunovSolution::BriefReport() const {
  std::string text = fmt::format(
      "Lyapunov ({}): {}, n = {}, scaled residual = {:.3g}, sep = {:.3g}, condition = {:.3g}, "
      "spectral abscissa = {:.6g}, psi_max = {:.6g}",
      LyapunovMethodToString(method_used), LyapunovStatusToString(status), R.rows(), scaled_residual,
      sep_estimate, condition_estimate, spectral_abscissa, psi_max);
  if (!message.empty()) text += "; " + message;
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

LyapunovSolution SolveShiftedLyapunov(const MatrixXd& A_C, const MatrixXd& S, double psi,
                                      const LyapunovOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw PreconditionError("SolveShiftedLyapunov: invalid options: " + error);
  internal::CheckLyapunovInput("SolveShiftedLyapunov", A_C, S, psi);
  const Index n = A_C.rows();
  const bool use_lapack = options.method == LyapunovMethod::kLapack ||
                          (options.method == LyapunovMethod::kAuto && n >= options.lapack_min_n);
  LyapunovSolution solution;
  solution.method_used = use_lapack ? LyapunovMethod::kLapack : LyapunovMethod::kEigen;

  // 1. A_C = Q T Qᵀ; the existence check reads the spectrum off T.
  internal::RealSchurForm schur = internal::ComputeRealSchur(A_C, use_lapack);
  if (schur.info != 0) {
    solution.status = LyapunovSolution::Status::kFailed;
    solution.message = fmt::format("the real Schur decomposition did not converge ({} info = {})",
                                   use_lapack ? "dgees" : "Eigen::RealSchur", schur.info);
    return solution;
  }
  if (!internal::CheckExistence(schur.wr, psi, &solution)) return solution;
  MatrixXd& T = schur.T;
  const MatrixXd& Q = schur.Q;
  T.diagonal().array() += 0.5 * psi;  // Schur form of Ã = A_C + ψ/2 I

  // 2. C = −Qᵀ S Q (only its upper triangle is read by the triangular solvers).
  MatrixXd X(n, n);
  if (internal::IsIdentity(S)) {
    X = -MatrixXd::Identity(n, n);
  } else if (use_lapack) {
    MatrixXd SQ(n, n);
    cblas_dsymm(CblasColMajor, CblasLeft, CblasUpper, I(n), I(n), 1.0, S.data(), I(n), Q.data(), I(n), 0.0,
                SQ.data(), I(n));
    cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, I(n), I(n), I(n), -1.0, Q.data(), I(n), SQ.data(), I(n),
                0.0, X.data(), I(n));
  } else {
    X.noalias() = -(Q.transpose() * (S * Q));
  }

  // 3. T̃ᵀ X + X T̃ = scale · C.
  const internal::TriangularSolveStatus st = SolveTriangular(T, X, use_lapack, options.block_size);
  solution.scale = st.scale;

  // 4. R = Q X Qᵀ. With X = U + Uᵀ, U the upper triangle of X with halved diagonal:
  //    R = (Q U) Qᵀ + Q (Q U)ᵀ, one dtrmm and one dsyr2k.
  if (use_lapack) {
    X.diagonal() *= 0.5;
    MatrixXd QU = Q;
    cblas_dtrmm(CblasColMajor, CblasRight, CblasUpper, CblasNoTrans, CblasNonUnit, I(n), I(n), 1.0, X.data(),
                I(n), QU.data(), I(n));
    solution.R.resize(n, n);
    cblas_dsyr2k(CblasColMajor, CblasUpper, CblasNoTrans, I(n), I(n), 1.0, QU.data(), I(n), Q.data(), I(n), 0.0,
                 solution.R.data(), I(n));
    internal::MirrorUpperToLower(solution.R);
  } else {
    internal::MirrorUpperToLower(X);
    solution.R.noalias() = Q * X * Q.transpose();
    solution.R = (0.5 * (solution.R + solution.R.transpose())).eval();
  }
  if (st.scale != 1.0) solution.R /= st.scale;

  if (options.estimate_sep) EstimateSep(T, use_lapack, options.block_size, &solution);
  internal::FinishSolution(A_C, S, psi, st.perturbed, options.max_condition, options.max_scaled_residual,
                           &solution);
  return solution;
}

}  // namespace stabilis::certify
