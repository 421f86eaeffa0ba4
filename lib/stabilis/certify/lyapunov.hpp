// Shifted continuous Lyapunov equation of the certificate (Rubio 2018, eq. (15)):
//
//     A_Cᵀ R + R A_C + ψ R = −S,    equivalently    Ãᵀ R + R Ã = −S,   Ã = A_C + (ψ/2) I,
//
// A_C = A − B K the n×n closed-loop matrix, ψ the decay shift, S = Sᵀ the n×n right-hand side
// (S ≻ 0 for a certificate), R = Rᵀ the n×n unknown. The solution exists and is unique iff
// λ_i(Ã) + λ_j(Ã) ≠ 0 for all i, j; for S ≻ 0 it is positive definite iff every eigenvalue of A_C
// has Re λ < −ψ/2 (the paper's "Re λ ≤ 0" is not enough, see DESIGN.md). This solver demands the
// latter: it reports kNoSolution, with the largest admissible ψ_max = −2 α(A_C) (α the spectral
// abscissa), when some Re λ ≥ −ψ/2.
//
// Method: Bartels–Stewart (CACM 15(9), 1972) on the real Schur form of the *balanced* matrix:
//   0. A_b = D⁻¹ Pᵀ A_C P D by LAPACK dgebal (job 'B': permutation P, diagonal D of powers of 2,
//      exact), S_b = D Pᵀ S P D; the balanced equation A_bᵀ R_b + R_b A_b + ψ R_b = −S_b is the same
//      equation (R = P D⁻¹ R_b D⁻¹ Pᵀ, internal/lyapunov_balancing.hpp). Without it a graded A_C
//      (entries spanning many decades) gets eigenvalues wrong by ~u‖A_C‖ and is called unstable.
//   1. A_b = Q T Qᵀ by LAPACK dgees (n ≥ LyapunovOptions::lapack_min_n) or Eigen::RealSchur;
//      ≈ 25 n³ flops. The existence verdict, spectral_abscissa and psi_max are read off T: the
//      eigenvalues are exact for A_b + E, ‖E‖_F ≲ n u ‖A_b‖_F =: eigenvalue_tolerance (u = 2⁻⁵³), the
//      same balanced backward error as analysis::ComputeSpectrum, so a design's spectrum and its
//      certificate agree. A margin |α + ψ/2| below the tolerance is reported as within rounding.
//   2. C = −Qᵀ S_b Q (skipped when S_b = I), 4 n³ flops of dgemm/dsymm.
//   3. T̃ᵀ X + X T̃ = C, T̃ = T + ψ/2 I, by the recursive blocked algorithm of Jonsson–Kågström
//      (RECLYCT) over dtrsyl3/dsymm/dsyr2k, computing only one triangle of X: ≈ n³ flops.
//   4. R_b = Q X Qᵀ by dtrmm + dsyr2k on the triangle of X (3 n³ flops), exactly symmetric.
//   5. Iterative refinement, when the first solve may be inaccurate (condition_estimate ×
//      scaled residual > refine_above, or LAPACK rescaled/perturbed; see LyapunovRefinement):
//      R_b ← R_b + ΔR_b, ΔR_b solving the same equation with the residual E = A_bᵀR_b + R_bA_b +
//      ψR_b + S_b as right-hand side, E computed in double-double (internal/compensated_residual.hpp)
//      and the Schur form reused. Each step costs ≈ 30 n³ flops; at most max_refinement_steps.
//   6. R = P D⁻¹ R_b D⁻¹ Pᵀ (exact).
// Steps 0 and 6 cost O(n²); without refinement the solve costs what it did unbalanced, little more
// than the Schur decomposition alone (see tools/bench/bench_lyap).
//
// Accuracy figures returned with every solution:
//   * scaled_residual = ‖A_CᵀR + RA_C + ψR + S‖_F / ((2‖A_C‖_F + |ψ|)‖R‖_F + ‖S‖_F), ≈ 1e-16 for a
//     backward-stable solve regardless of conditioning;
//   * sep_estimate = sep₂(Ãᵀ, −Ã) = min over symmetric X of ‖ÃᵀX + XÃ‖₂ / ‖X‖₂ for the balanced
//     equation (Ã = A_b + ψ/2 I). −Ω⁻¹ is a positive map, so for symmetric C with ‖C‖₂ ≤ 1
//     (−I ⪯ C ⪯ I) the solution of ÃᵀX + XÃ = −C lies between −H and H, H solving
//     ÃᵀH + HÃ = −I: ‖Ω⁻¹‖₂ = ‖H‖₂ exactly and sep₂ = 1 / λ_max(H) (Hewer & Kenney, SIAM J.
//     Control Optim. 26(2), 1988). One extra triangular solve and a Lanczos run on H (27–48 ms at
//     n = 800 in tools/bench/python_bench.py, about a tenth of the Schur form's time), exact up to rounding and the Lanczos tolerance — where SLICOT
//     SB03MD's 1-norm estimate costs 4–5 solves and may be 3× off. So ‖R‖₂ ≤ ‖S‖₂ / sep₂ for every
//     symmetric S; sep → 0 as an eigenvalue approaches the boundary Re λ = −ψ/2 (sep₂ ≤ 2|Re λ̃|
//     for every eigenvalue λ̃ of Ã) and also, with every eigenvalue far from it, for a strongly
//     non-normal A_C;
//   * condition_estimate = 2‖Ã‖₂ / sep₂ ≥ ‖Ω‖₂ ‖Ω⁻¹‖₂, the relative 2-norm condition of the
//     balanced equation (‖Ã‖₂ by Lanczos on ÃᵀÃ);
//   * forward_error_estimate ≈ ‖R − R_exact‖_F / ‖R‖_F: without refinement condition_estimate ×
//     max(balanced scaled residual, u) (a first-order bound); after refinement the relative size of
//     the last correction ΔR (in the original coordinates), which estimates the error of the
//     iterate it corrected and so over-estimates that of the returned R; never below u. It is an
//     estimate, not a bound: the certificate verifier (verify_design.hpp) proves what it needs.
// kIllConditioned is a warning, not a refusal: R is computed and refined, `accurate` says whether
// forward_error_estimate ≤ max_forward_error, and `message` names the cause with its numbers
// (an eigenvalue pair with small |λ_i + λ_j + ψ|, i.e. near Re = −ψ/2; or non-normality: sep far
// below every |λ_i + λ_j + ψ|; or LAPACK's overflow rescaling / perturbation of a tiny system).
//
// S: symmetric to rounding is accepted, ‖S − Sᵀ‖_F ≤ 4 n u ‖S‖_F; such an S is replaced by
// (S + Sᵀ)/2 and `note` says so. Definiteness of S is not required: S = −I or an indefinite S is
// solved like any other and gives an R that is not positive definite (no certificate; callers
// that need R ≻ 0 check it, e.g. ComputeCertificateNumbers).
// Reference: SLICOT SB03MD; Drake math/continuous_lyapunov_equation.h (same equation, ψ = 0);
// Higham, Accuracy and Stability of Numerical Algorithms (2002), §12.1 (refinement), §16 (Lyapunov).
#pragma once

#include <limits>
#include <string>

#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify {

enum class LyapunovMethod {
  kAuto,    // Eigen for n < lapack_min_n, LAPACK otherwise
  kEigen,   // Eigen::RealSchur + unblocked Bartels–Stewart (no BLAS; small n)
  kLapack,  // LAPACK dgees + recursive blocked triangular solver over BLAS-3
};
std::string LyapunovMethodToString(LyapunovMethod method);
// Accepts "auto", "eigen", "lapack"; returns false (and leaves *method) for anything else.
bool StringToLyapunovMethod(const std::string& text, LyapunovMethod* method);

enum class LyapunovRefinement {
  kAuto,    // refine when condition_estimate × max(scaled residual, u) > refine_above, or when
            // LAPACK rescaled or perturbed; with estimate_sep off only in the latter case
  kNever,   // one solve (the pre-issue-16 behaviour; forward_error_estimate from condition × residual)
  kAlways,  // refine every solve (up to max_refinement_steps, stopping at convergence)
};

struct LyapunovOptions {
  LyapunovMethod method = LyapunovMethod::kAuto;
  // Order from which kAuto switches to LAPACK (at n ≈ 30 the two cost the same).
  int lapack_min_n = 32;
  // Order below which the recursive blocked triangular solver uses the unblocked kernel.
  int block_size = 48;
  // Compute sep₂ and the condition (one extra triangular solve and two Lanczos runs, about a tenth
  // of the Schur form's time at n = 800). Off: NaN figures.
  bool estimate_sep = true;
  // condition_estimate above this makes the status kIllConditioned (R is still returned).
  double max_condition = 1e12;
  // Balance A_C before the Schur form (dgebal 'B'; exact, O(n²)). Off: the Schur form of A_C itself.
  bool balance = true;
  LyapunovRefinement refinement = LyapunovRefinement::kAuto;
  // kAuto refines when the first solve's forward error bound condition × residual exceeds this
  // (random well-conditioned matrices of order 400–1200 reach ~1e-12 and are not refined).
  double refine_above = 1e-10;
  // Refinement stops after this many corrections, at a correction ≤ u, or when one fails to shrink.
  int max_refinement_steps = 5;
  // `accurate` is set when forward_error_estimate ≤ this (what `stabilis lyap` requires to write an
  // ill-conditioned R).
  double max_forward_error = 1e-8;
  // scaled_residual above this makes the status kFailed (R is still returned).
  double max_scaled_residual = 1e-10;

  // True if every field is in range; otherwise false with *error naming the field and its value.
  bool IsValid(std::string* error) const;
};

struct LyapunovSolution {
  enum class Status {
    kOk,               // R solves the equation to scaled_residual
    kNoSolution,       // some Re λ(A_C) ≥ −ψ/2: no (positive definite) solution; see psi_max
    kIllConditioned,   // solved (and refined), but condition_estimate > max_condition or LAPACK
                       // rescaled/perturbed: R is returned; see `accurate` and `message`
    kFailed,           // Schur iteration failed, non-finite result or residual above tolerance
  };

  Eigen::MatrixXd R;  // n×n symmetric solution (empty for kNoSolution)
  double scaled_residual = std::numeric_limits<double>::quiet_NaN();
  double sep_estimate = std::numeric_limits<double>::quiet_NaN();
  double condition_estimate = std::numeric_limits<double>::quiet_NaN();
  double spectral_abscissa = std::numeric_limits<double>::quiet_NaN();  // α(A_C) = max Re λ
  double psi_max = std::numeric_limits<double>::quiet_NaN();            // −2 α(A_C); need ψ < psi_max
  double scale = 1.0;  // LAPACK's overflow guard: R was divided by it (1 unless nearly singular)
  double forward_error_estimate = std::numeric_limits<double>::quiet_NaN();  // relative, see above
  double eigenvalue_tolerance = std::numeric_limits<double>::quiet_NaN();    // n u ‖A_b‖_F
  int refinement_steps = 0;           // corrections applied
  bool refinement_stagnated = false;  // a correction did not shrink (not applied; estimate is rough)
  bool balanced = false;              // the balancing similarity was not the identity
  double balance_ratio = 1.0;         // max d_i / min d_i of the balancing scaling
  double s_asymmetry = 0.0;           // ‖S − Sᵀ‖_F / ‖S‖_F of the given S (S was symmetrized if > 0)
  bool accurate = false;              // forward_error_estimate ≤ max_forward_error (kOk: also when unknown)
  LyapunovMethod method_used = LyapunovMethod::kAuto;
  Status status = Status::kFailed;
  std::string message;  // one line for people; empty when kOk
  std::string note;     // informational, any status (e.g. "S was symmetrized ...")

  // 0 for kOk, 1 kNoSolution, 2 kIllConditioned, 3 kFailed (Eigen's info() habit).
  int info() const { return static_cast<int>(status); }
  bool ok() const { return status == Status::kOk; }
  // kOk, or kIllConditioned with an R that the forward error estimate says is accurate.
  bool usable() const { return status == Status::kOk || (status == Status::kIllConditioned && accurate); }
  std::string BriefReport() const;
};
std::string LyapunovStatusToString(LyapunovSolution::Status status);

// Solves A_Cᵀ R + R A_C + ψ R = −S as described above.
// @pre A_C square, S the same size and symmetric to rounding (‖S − Sᵀ‖_F ≤ 4 n u ‖S‖_F), finite
//      data, n ≥ 1.
// @throws stabilis::InputError for a violated precondition or invalid options (message starts
//         with the function name).
LyapunovSolution SolveShiftedLyapunov(const Eigen::MatrixXd& A_C, const Eigen::MatrixXd& S, double psi,
                                      const LyapunovOptions& options = {});

// Relative asymmetry of S that SolveShiftedLyapunov accepts as rounding (4 n u).
double LyapunovSymmetryTolerance(Eigen::Index n);

// ‖A_CᵀR + RA_C + ψR + S‖_F / ((2‖A_C‖_F + |ψ|)‖R‖_F + ‖S‖_F); 0 when the denominator is 0.
// One dgemm when R is exactly symmetric (R A_C = (A_Cᵀ R)ᵀ), two otherwise.
double ScaledLyapunovResidual(const Eigen::MatrixXd& A_C, const Eigen::MatrixXd& R, const Eigen::MatrixXd& S,
                              double psi);

}  // namespace stabilis::certify
