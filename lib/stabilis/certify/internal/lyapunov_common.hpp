// Pieces shared by the two shifted-Lyapunov solvers (internal): input checks, the existence
// verdict, the diagnosis of ill-conditioning and the final status.
#pragma once

#include <complex>
#include <string>

#include "stabilis/certify/lyapunov.hpp"
#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify::internal {

// Relative asymmetry ‖S − Sᵀ‖_F / ‖S‖_F accepted as rounding: kSymmetryFactor · n · u, u = 2⁻⁵³
// (an S assembled in floating point, e.g. Cᵀ C or read from a decimal file, lands within a few
// n·u of symmetric; anything larger is a different matrix, not a rounded one).
constexpr double kSymmetryFactor = 4.0;
double SymmetryTolerance(Eigen::Index n);

// Throws stabilis::PreconditionError, message prefixed by `function`, unless A_C is square and
// non-empty, S has its size and is symmetric within SymmetryTolerance(n), and every entry and ψ are
// finite. Returns S's relative asymmetry (0 when exactly symmetric).
double CheckLyapunovInput(const char* function, const Eigen::MatrixXd& A_C, const Eigen::MatrixXd& S, double psi);

// Fills spectral_abscissa, psi_max and eigenvalue_tolerance from the real parts of the eigenvalues
// of A_C, computed with absolute error about `tolerance`. Returns false (status kNoSolution with a
// message) when the computed max Re λ ≥ −ψ/2; a verdict whose margin |α + ψ/2| is below the
// tolerance says that it is within rounding.
bool CheckExistence(const Eigen::VectorXd& real_parts, double psi, double tolerance, LyapunovSolution* solution);

// What the Schur form says about why the equation is ill-conditioned (the Kronecker solver has
// none and passes nullptr).
struct IllConditioningEvidence {
  double pair_gap = 0;               // min_{i,j} |λ̃_i + λ̃_j| = 2 min_i |Re λ̃_i|, λ̃ = λ(A_C) + ψ/2
  std::complex<double> lambda;       // the eigenvalue of A_C attaining it (closest to Re = −ψ/2)
  double departure = 0;              // Henrici departure from normality sqrt(‖T̃‖_F² − Σ|λ̃|²)
  double max_modulus = 0;            // max |λ̃|
  double psi = 0;                    // the shift of the equation
};
IllConditioningEvidence DiagnoseFromSchur(const Eigen::VectorXd& wr, const Eigen::VectorXd& wi,
                                          const Eigen::MatrixXd& shifted_T, double psi);

// Sets the status and message from the figures already in *solution (R, scaled_residual, sep and
// condition estimates, scale, forward_error_estimate), the `perturbed` flag of the triangular
// solve and the options' thresholds. `evidence` names the cause of ill-conditioning.
void FinishSolution(bool perturbed, double max_condition, double max_scaled_residual, double max_forward_error,
                    const IllConditioningEvidence* evidence, LyapunovSolution* solution);

// The Kronecker solver's ending: residual in double, forward error ≈ condition × residual.
void FinishSolution(const Eigen::MatrixXd& A_C, const Eigen::MatrixXd& S, double psi, bool perturbed,
                    double max_condition, double max_scaled_residual, LyapunovSolution* solution);

// True if S is exactly the identity (the default right-hand side; the transformation Qᵀ S Q = I
// is then skipped).
bool IsIdentity(const Eigen::MatrixXd& S);

}  // namespace stabilis::certify::internal
