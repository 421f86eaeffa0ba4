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
//     is controllable. So on this path a pole may be repeated at most r times (its eigenvectors
//     must be independent vectors of one r-dimensional space).
//  3. Choose unit x_j ∈ S_j maximising |det X|, which bounds κ₂(X) (TY §2): TY's rank-two
//     updates (method kTitsYang) or KNV method 0's rank-one updates (kKnv0), sweeping until
//     |det X| changes by less than `tolerance` (TY p. 21), from `num_starts` starting X. Conjugate
//     pairs are one complex column (TY §6.2), stored as Re x, Im x so that all arithmetic below
//     stays real.
//  4. K = Z⁺ U₀ᵀ (A − X Λ_ℝ X⁻¹) (KNV eq. (2.7)), with Λ_ℝ real block diagonal: a block
//     [a b; −b a] for each pair a ± ib, so X Λ_ℝ X⁻¹ is real.
//
// Fallback (path kSchur): a pole requested more than r = rank B times has no r-dimensional
// room for independent eigenvectors, so A_C must have a Jordan block there; and X can come out
// numerically singular. Then the Schur method places the poles instead (Varga 1981, SLICOT
// SB01BD; internal/schur_placement.hpp), which needs no eigenvectors. Its closed loop is
// usually defective at a repeated pole: κ(X) = ∞ is reported, and a pole of a Jordan block of
// size m moves by O(ε^{1/m}) under rounding, while the characteristic polynomial coefficients
// stay accurate to O(ε). The Jordan structure at each repeated pole is measured and reported.
// Multiplicity ≤ r is necessary for a diagonalisable closed loop but not sufficient: by
// Rosenbrock's theorem the closed-loop invariant factors must be dominated by the
// controllability indices. scipy's test_errors pair (indices (3, 1)) with poles (−2, −2, −3, −3)
// has none, and its X is singular; that case reaches the Schur path through the singular X.
//
// Cost: n rank-revealing QRs for the subspaces (O(n⁴) in all); each TY sweep O(n⁴/2) flops
// (times num_starts; from n = 16 the starts run on threads of their own, and the pick reads them
// in order, so the result does not depend on the thread count)
// because X⁻¹ is kept by rank-two Woodbury updates instead of a QR per update (O(n⁵) per
// sweep in scipy); one LU per sweep against drift. See internal/eigenvector_iteration.hpp.
//
// Failure modes: bad requests throw PreconditionError (message starts "PlacePoles:");
// an uncontrollable mode that is not requested throws UncontrollableModeError (a
// PreconditionError that lists the modes); slow convergence is the status `converged`; a
// numerical failure of both paths is the status `success == false` (K NaN-filled, `message`
// says why) — callers must look at it.
#pragma once

#include <complex>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "stabilis/linalg/dense.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::design {

enum class PolePlacementMethod {
  kTitsYang,  // TY rank-two updates (default; on average better conditioned than KNV0)
  kKnv0,      // KNV method 0, rank-one updates; pairs updated as in TY §6.2
};

// "tits_yang" / "knv0" — the spelling used by CLI flags and JSON.
const char* ToString(PolePlacementMethod method);
// Parses the spelling above (also "YT", "TY", "KNV0", any case); false if unknown.
bool StringToPolePlacementMethod(const std::string& text, PolePlacementMethod* method);

// How K was obtained.
enum class PlacementPath {
  kEigenvectors,  // KNV / Tits–Yang eigenvector method (steps 1–4 above)
  kSchur,         // Schur-method fallback (Varga 1981 / SLICOT SB01BD)
};
// "eigenvectors" / "schur".
const char* ToString(PlacementPath path);
bool StringToPlacementPath(const std::string& text, PlacementPath* out);  // the inverse

// The Jordan structure of A_C at one pole that was requested more than once, measured by
// numerical ranks: a singular value of (A_C − λI)^k counts as zero when it is at most
// jordan_rank_tolerance · ‖A_C − λI‖₂^(k−1) (see PolePlacementResult::jordan_rank_tolerance).
struct RepeatedPoleStructure {
  std::complex<double> pole;       // as requested; Im ≥ 0 (a pair stands for λ and λ̄)
  int algebraic_multiplicity = 0;  // how many times it was requested
  // n − rank(A_C − λI): the number of Jordan blocks (= algebraic_multiplicity iff semisimple).
  int geometric_multiplicity = 0;
  // Sizes of the Jordan blocks, descending, summing to algebraic_multiplicity (from the ranks
  // of the powers of A_C − λI); empty when those ranks were inconsistent (undetermined).
  std::vector<int> jordan_block_sizes;
};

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
  // Bauer–Fike a perturbation E of A_C moves each pole by at most κ₂(X) ‖E‖₂. On the Schur
  // path: ∞ if `defective`, else κ₂ of the unit eigenvectors of A − B K as computed by eig.
  double eigenvector_condition = 0;
  // |det X| of that matrix; ≤ 1 (Hadamard), = 1 iff X is unitary. The figure TY maximise.
  double abs_det_X = 0;
  double initial_abs_det_X = 0;  // the same for the starting X, before any sweep
  int iterations = 0;            // sweeps performed from the start that was kept
  bool converged = false;        // tolerance met (or nothing to optimise: rank B = 1 or n)
  std::string message;           // one line saying how the result was obtained

  // False when neither path produced a finite gain: K and `achieved` are NaN, `message` starts
  // "pole placement failed:" and says why. Everything else above is then meaningless.
  bool success = false;
  PlacementPath path = PlacementPath::kEigenvectors;
  std::string fallback_reason;  // why the Schur path ran (empty on the eigenvector path)
  // Jordan structure of A − B K at every pole requested more than once (ascending as sorted);
  // empty when all poles are distinct (a simple pole is always one 1×1 block).
  std::vector<RepeatedPoleStructure> repeated_poles;
  // Some repeated pole has fewer Jordan blocks than its multiplicity: A_C is not
  // diagonalisable, eigenvector_condition = ∞ and abs_det_X = 0.
  bool defective = false;
  // Absolute threshold of the rank decisions above: √ε · (‖A‖_F + ‖B‖_F ‖K‖_F), i.e. √ε times
  // the scale of the rounding errors in forming A − B K (0 if there is no repeated pole).
  double jordan_rank_tolerance = 0;
  // max_k |c_k − ĉ_k| / max_k |ĉ_k| over the monic characteristic polynomial coefficients of
  // A − B K (c, from its computed eigenvalues) and of the requested poles (ĉ). Well conditioned
  // even where the poles of a Jordan block are not.
  double char_poly_relative_error = 0;
  // The requested poles with Re λ ≥ 0 (each of a pair listed), for a warning: the closed loop
  // will not be asymptotically stable and no Lyapunov certificate exists for it.
  std::vector<std::complex<double>> unstable_requested;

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
//   are not closed under conjugation (|λ − conj μ| ≤ 8ε|λ| pairs them), or rank B = 0.
// @throws UncontrollableModeError if an uncontrollable mode of (A, B) is not requested.
// An uncontrollable mode that is requested is left where it is and reported in `achieved`.
// A pole repeated (exactly equal) more than rank B times, or a singular eigenvector matrix,
// sends the request to the Schur path (`path`, `fallback_reason`).
PolePlacementResult PlacePoles(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                               const Eigen::VectorXcd& poles,
                               const PolePlacementOptions& options = {});

}  // namespace stabilis::design
