// Robust full-state pole placement: K such that eig(A − B K) = the requested poles, using the
// freedom left when m > 1 to make the closed-loop eigenvectors well conditioned.
//
// Notation: ẋ = A x + B u, u = −K x, A (n×n), B (n×m), K (m×n), closed loop A_C = A − B K.
// Convention as in DESIGN.md and Rubio 2018 eq. (15) (A_C = A − B K).
//
// Method (Kautsky, Nichols & Van Dooren, "Robust pole assignment in linear state feedback",
// Int. J. Control 41, 1985 — KNV; Tits & Yang, "Globally convergent algorithms for robust
// pole assignment by state feedback", IEEE TAC 41, 1996 — TY; the same methods as MATLAB
// `place` and scipy `place_poles`):
//
//  1. QR of B: B = [U₀ U₁] [Z; 0], Z (r×m) of full row rank r = rank B (KNV eq. (2.5)).
//  2. A_C X = X Λ is solvable for K iff U₁ᵀ(A X − X Λ) = 0 (KNV Thm 1), i.e. every
//     eigenvector x_j lies in S_j = null(U₁ᵀ(A − λ_j I)), a space of dimension r when (A, B)
//     is controllable. So a pole may be repeated at most r times (its eigenvectors must be
//     independent vectors of one r-dimensional space).
//  3. Choose unit x_j ∈ S_j maximising |det X|, which bounds κ₂(X) (TY §2): TY's rank-two
//     updates (method kTitsYang) or KNV method 0's rank-one updates (kKnv0), sweeping until
//     |det X| changes by less than `tolerance` (TY p. 21), from `num_starts` starting X. Conjugate
//     pairs are one complex column (TY §6.2), stored as Re x, Im x so that all arithmetic below
//     stays real.
//  4. K = Z⁺ U₀ᵀ (A − X Λ_ℝ X⁻¹) (KNV eq. (2.7)), with Λ_ℝ real block diagonal: a block
//     [a b; −b a] for each pair a ± ib, so X Λ_ℝ X⁻¹ is real.
//
// Cost: n rank-revealing QRs for the subspaces (O(n⁴) in all); each TY sweep O(n⁴/2) flops
// (times num_starts)
// because X⁻¹ is kept by rank-two Woodbury updates instead of a QR per update (O(n⁵) per
// sweep in scipy); one LU per sweep against drift. See internal/eigenvector_iteration.hpp.
//
// Failure modes: bad requests throw PreconditionError (message starts "PlacePoles:");
// an uncontrollable mode that is not requested throws UncontrollableModeError (a
// PreconditionError that lists the modes); slow convergence is the status `converged`.
#pragma once

#include <Eigen/Dense>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include "stabilis/model/error.hpp"

namespace stabilis::design {

enum class PolePlacementMethod {
  kTitsYang,  // TY rank-two updates (default; on average better conditioned than KNV0)
  kKnv0,      // KNV method 0, rank-one updates; pairs updated as in TY §6.2
};

// "tits_yang" / "knv0" — the spelling used by CLI flags and JSON.
const char* ToString(PolePlacementMethod method);
// Parses the spelling above (also "YT", "TY", "KNV0", any case); false if unknown.
bool FromString(std::string_view text, PolePlacementMethod* method);

struct PolePlacementOptions {
  // Eigenvector update rule.
  PolePlacementMethod method = PolePlacementMethod::kTitsYang;
  // Most sweeps over all eigenvectors (≥ 0; 0 keeps the starting X). scipy uses 30.
  int max_iterations = 100;
  // Stop when one sweep changes |det X| by less than this fraction. In [0, 1); 0 always runs
  // max_iterations sweeps. scipy's rtol is 1e-3, but TY converge slowly (sublinearly) and at
  // 1e-3 the result at n = 50 is ~1% below scipy's 30 sweeps; 1e-4 matches or beats it.
  // (scipy also requires |det X| > √ε to stop, which never holds for n ≳ 30.)
  double tolerance = 1e-4;
  // Starting points of the iteration (deterministic pseudo-random X, ≥ 1); the one reaching
  // the largest |det X| is kept. |det X| has local maxima: on random n = 20…50 systems a
  // single start ends up to ~10% below scipy's; three starts match or beat it.
  int num_starts = 3;
  // Relative threshold (to the largest pivot / ‖[A B]‖) below which a pivot or singular
  // value counts as zero: rank B, the controllability staircase, the subspaces S_j. In (0, 1).
  double rank_tolerance = 1e-10;
  // An uncontrollable mode μ counts as requested when some unused requested pole λ has
  // |λ − μ| ≤ mode_match_tolerance · max(|μ|, ‖A‖_F). Positive.
  double mode_match_tolerance = 1e-6;

  // True if every field is in range; otherwise false and *error (if given) names the field,
  // its value and the bound.
  bool IsValid(std::string* error) const;
};

struct PolePlacementResult {
  Eigen::MatrixXd K;           // m×n gain, u = −K x; NaN-filled if X came out singular
  Eigen::VectorXcd requested;  // the poles as given
  Eigen::VectorXcd achieved;   // eig(A − B K), matched one-to-one to `requested`
  // max_k |achieved_k − requested_k| / max(|requested_k|, √ε · max_j |requested_j|).
  double max_relative_pole_error = 0;
  // κ₂(X) of the complex eigenvector matrix with unit columns (x and x̄ for a pair). By
  // Bauer–Fike a perturbation E of A_C moves each pole by at most κ₂(X) ‖E‖₂.
  double eigenvector_condition = 0;
  // |det X| of that matrix; ≤ 1 (Hadamard), = 1 iff X is unitary. The figure TY maximise.
  double abs_det_X = 0;
  double initial_abs_det_X = 0;  // the same for the starting X, before any sweep
  int iterations = 0;            // sweeps performed from the start that was kept
  bool converged = false;        // tolerance met (or nothing to optimise: rank B = 1 or n)
  std::string message;           // one line saying how the result was obtained

  // "PlacePoles: tits_yang, 12 sweeps, converged, kappa(X) = 3.2, |det X| = 0.41, ..."
  std::string BriefReport() const;
};

// Thrown when (A, B) has an uncontrollable mode that is not among the requested poles: no
// gain moves it, so the request cannot be met. `modes()` lists the offending modes.
class UncontrollableModeError : public PreconditionError {
 public:
  UncontrollableModeError(const std::string& message, Eigen::VectorXcd modes)
      : PreconditionError(message), modes_(std::move(modes)) {}
  const Eigen::VectorXcd& modes() const { return modes_; }

 private:
  Eigen::VectorXcd modes_;
};

// Places the n poles of A − B K (see the file comment for the method).
// @pre A is n×n with n ≥ 1, B is n×m with m ≥ 1, poles.size() == n, all entries finite.
// @throws PreconditionError on wrong sizes, non-finite data, invalid options, poles that
//   are not closed under conjugation (|λ − conj μ| ≤ 8ε|λ| pairs them), rank B = 0, or a pole
//   repeated (exactly equal) more than rank B times.
// @throws UncontrollableModeError if an uncontrollable mode of (A, B) is not requested.
// An uncontrollable mode that is requested is left where it is and reported in `achieved`.
PolePlacementResult PlacePoles(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                               const Eigen::VectorXcd& poles,
                               const PolePlacementOptions& options = {});

}  // namespace stabilis::design
