// Shifted discrete Lyapunov (Stein) equation of the sampled certificate (issue 22):
//
//     Φᵀ R Φ − γ R = −S,    γ = e^(−ψ Tₛ),    equivalently    Φ̃ᵀ R Φ̃ − R = −S/γ,   Φ̃ = Φ/√γ,
//
// Φ the n×n zero-order-hold closed loop over one sample period Tₛ (zoh.hpp), ψ ≥ 0 the decay shift
// per unit time (the sampled twin of the continuous ψ of lyapunov.hpp), S = Sᵀ the n×n right-hand
// side, R = Rᵀ the unknown. A unique solution exists iff λ_i(Φ) λ_j(Φ) ≠ γ for all i, j; for
// S ≻ 0 it is positive definite iff the spectral radius ρ(Φ) < √γ = e^(−ψTₛ/2). The solver
// demands the latter and reports kNoSolution otherwise, with the largest admissible shift
// ψ_max = −2 ln ρ(Φ) / Tₛ (+inf when ρ(Φ) = 0, a deadbeat loop; ≤ 0 when ρ(Φ) ≥ 1: no ψ ≥ 0).
//
// Method: Bartels–Stewart / Kitagawa on the real Schur form Φ = Q T Qᵀ (LAPACK dgees for
// n ≥ SteinOptions::lapack_min_n, Eigen below): C = Qᵀ S Q, the triangular Stein equation
// Tᵀ X T − γ X = −C solved by the recursive blocked algorithm of Jonsson & Kågström (RECLYDT,
// ACM TOMS 28(4), 2002) over BLAS-3, one triangle of X only, then R = Q X Qᵀ (exactly symmetric).
// Iterative refinement with a double-double residual as in lyapunov.hpp when the first solve may be
// inaccurate.
//
// Accuracy figures:
//   * scaled_residual = ‖ΦᵀRΦ − γR + S‖_F / ((‖Φ‖_F² + γ)‖R‖_F + ‖S‖_F), ≈ 1e-16 for a
//     backward-stable solve;
//   * spectral_radius ρ(Φ) read off T, and the existence margin √γ − ρ(Φ).
#pragma once

#include <limits>
#include <string>

#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify {

struct SteinOptions {
  int lapack_min_n = 32;  // from this order LAPACK dgees computes the Schur form (Eigen below)
  int block_size = 48;  // leaf order of the recursive triangular solver (≥ 4; larger n recurses)
  int max_refinement_steps = 3;  // corrections with a double-double residual, each while it helps
  double refine_above = 1e-13;   // refine when the first scaled residual exceeds this
  double max_scaled_residual = 1e-10;  // above: kFailed (R still returned)

  bool IsValid(std::string* error) const;
};

struct SteinSolution {
  enum class Status {
    kOk,          // R solves the equation to scaled_residual
    kNoSolution,  // ρ(Φ) ≥ √γ: no positive definite solution; see psi_max
    kFailed,      // Schur iteration failed, non-finite result or residual above tolerance
  };
  Eigen::MatrixXd R;  // n×n symmetric (empty for kNoSolution)
  double gamma = std::numeric_limits<double>::quiet_NaN();            // e^(−ψTₛ)
  double spectral_radius = std::numeric_limits<double>::quiet_NaN();  // ρ(Φ)
  double psi_max = std::numeric_limits<double>::quiet_NaN();          // −2 ln ρ(Φ)/Tₛ
  double scaled_residual = std::numeric_limits<double>::quiet_NaN();
  int refinement_steps = 0;
  Status status = Status::kFailed;
  std::string message;  // one line for people; empty when kOk

  bool ok() const { return status == Status::kOk; }
};
std::string SteinStatusToString(SteinSolution::Status status);

// Solves Φᵀ R Φ − e^(−ψTₛ) R = −S. @pre Tₛ > 0, ψ ≥ 0 finite.
// @throws stabilis::PreconditionError (model/error.hpp; message starts "SolveShiftedStein:") for
// non-square, empty or mismatched sizes, a non-finite entry, an S that is not symmetric to rounding
// (‖S − Sᵀ‖_F > 4 n u ‖S‖_F; within it S is replaced by (S + Sᵀ)/2), Tₛ ≤ 0 or non-finite, ψ < 0 or
// non-finite, or invalid options. (PreconditionError, not InputError: since 4f57036 the library
// keeps InputError for positioned errors in a user's file, as SolveShiftedLyapunov does.)
// Cost: ≈ 25 n³ flops (Schur form) + ≈ 12 n³ (transformations, triangular solve, residual check).
SteinSolution SolveShiftedStein(const Eigen::MatrixXd& Phi, const Eigen::MatrixXd& S, double psi,
                                double sample_period, const SteinOptions& options = {});

}  // namespace stabilis::certify
