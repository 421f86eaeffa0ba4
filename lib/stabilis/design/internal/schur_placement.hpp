// Pole assignment by the real Schur form, the fallback of robust pole placement for spectra
// that the eigenvector method cannot place (a pole repeated more than rank B times, or an
// eigenvector matrix that came out singular).
//
// Notation: ẋ = A x + B u, u = −K x, A (n×n), B (n×m), A_C = A − B K. Internally F = −K, so that
// the updates read A + B F as in the reference.
//
// Method (Varga, "A Schur method for pole assignment", IEEE TAC 26(2), 1981; SLICOT SB01BD):
//  0. Deflate the uncontrollable part by the orthogonal staircase (internal/uncontrollable_modes):
//     Tᵀ A T = [A_c A_12; 0 A_u], Tᵀ B = [B_c; 0]. The modes of A_u stay; each consumes the
//     requested pole nearest to it. The rest is done on the controllable pair (A_c, B_c).
//  1. Real Schur form A_c = Z S Zᵀ (LAPACK dgees), G = Zᵀ B_c.
//  2. Repeat until every eigenvalue is assigned: take the trailing 1×1 block (a real pole) or
//     2×2 block / window (a conjugate pair, or two real poles) of S with its rows G₂ of G and
//     give it the chosen poles by a minimum-norm feedback F₂ on its columns only:
//       1×1:  s + g F₂ = λ,        F₂ = gᵀ (λ − s) / ‖g‖²          (rank-one update of S);
//       2×2:  S₂ + G₂ F₂ has trace λ₁ + λ₂ and determinant λ₁ λ₂  (rank-two update), the
//             smallest-norm F₂ among single-input (Ackermann) and full-row-rank (G₂⁺(M − S₂))
//             candidates.
//     Because F₂ acts on the trailing columns only, S stays block upper triangular and the
//     trailing block now holds the poles. Standardise it (dgees on 2×2) and move it to the
//     top of the unassigned part by orthogonal swaps (LAPACK dtrexc), bringing the next
//     unassigned block to the bottom. A lone trailing real eigenvalue that must take a
//     conjugate pair is joined with another real eigenvalue moved next to it.
//  3. K = −[F 0] Tᵀ with F accumulated in the original coordinates.
// Only orthogonal transformations and minimum-norm updates are used, so the method is
// numerically reliable (Varga 1981 §4), but it makes no attempt to condition the closed-loop
// eigenvectors: a pole placed several times gets Jordan blocks whenever that is required
// (multiplicity > rank B) and usually also when it is not.
//
// Failure modes (reported in `success` / `message`, never thrown): a trailing block that B does
// not reach (numerically uncontrollable although the staircase kept it), an uncontrollable
// mode with no requested pole near it, a rejected swap (dtrexc: blocks too close to swap),
// or a LAPACK error.
//
// Cost: O(n³) for the Schur form and the staircase, O(n²) per update plus O(n²) per swap,
// at most n updates and n² swaps: O(n⁴) in the worst case, O(n³) typically.
#pragma once

#include <complex>
#include <string>
#include <vector>

#include "stabilis/linalg/dense.hpp"

namespace stabilis::design::internal {

struct SchurPlacement {
  Eigen::MatrixXd K;  // m×n, empty unless success
  bool success = false;
  std::string message;          // on failure: what went wrong; otherwise a summary
  int updates = 0;              // rank-one and rank-two updates performed
  int kept_uncontrollable = 0;  // requested poles consumed by uncontrollable modes
};

// Places `real_poles` and the pairs λ, λ̄ for each λ in `pair_poles` (Im λ > 0); together n
// poles. `rank_tolerance` is relative to max(‖A‖_F, ‖B‖_F) as in SplitControllable.
// @pre A n×n, B n×m, the pole count equals n, all finite.
SchurPlacement SchurPlacePoles(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                               const std::vector<double>& real_poles,
                               const std::vector<std::complex<double>>& pair_poles,
                               double rank_tolerance);

}  // namespace stabilis::design::internal
