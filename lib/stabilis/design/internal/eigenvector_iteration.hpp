// The eigenvector-conditioning iteration behind robust pole placement.
//
// Notation (Kautsky, Nichols & Van Dooren 1985, "KNV"; Tits & Yang 1996, "TY"): the closed
// loop A_C = A − B K must satisfy A_C X = X Λ. Column x_j of X may be any vector of the
// admissible subspace S_j = null(U₁ᵀ(A − λ_j I)) (KNV eq. (2.6)); K then follows from X.
// Among admissible X with unit columns, the one with the largest |det X| is sought: it
// bounds the eigenvector condition number (TY §2) and makes the poles insensitive.
//
// Storage: X is real, n×n. Columns 0 … num_real−1 hold the real poles; each conjugate pair
// λ, λ̄ (Im λ > 0) holds Re x and Im x in two adjacent columns, where x ∈ S(λ) ⊂ ℂⁿ has
// ‖x‖₂ = 1. |det X| then differs from |det [x x̄ …]| by the constant 2^(pairs), so
// maximising one maximises the other.
//
// Speed: every update needs the orthogonal complement of the columns that stay fixed.
// Instead of a QR of X without those columns (O(n³) per update, as scipy does), we keep
// X⁻¹: its rows i, j span exactly that complement (row_i(X⁻¹) x_k = δ_ik). After an
// update X⁻¹ is corrected by Sherman–Morrison–Woodbury in O(n²) and |det X| by the matrix
// determinant lemma; X⁻¹ is recomputed by LU once per sweep to stop drift. A sweep of the
// TY schedule has O(n²/4) pair updates, so it costs O(n⁴/2) instead of O(n⁵).
#pragma once

#include <complex>
#include <vector>

#include "stabilis/linalg/dense.hpp"

namespace stabilis::design::internal {

// Orthonormal bases of the admissible subspaces, in the column order of X.
struct AdmissibleSubspaces {
  std::vector<double> real_poles;                // λ_j, j < num_real
  std::vector<Eigen::MatrixXd> real_bases;       // n × d_j, orthonormal columns
  std::vector<std::complex<double>> pair_poles;  // λ with Im λ > 0, one per pair
  std::vector<Eigen::MatrixXcd> pair_bases;      // n × d, orthonormal columns, S(λ)
  int num_real() const { return static_cast<int>(real_poles.size()); }
  int num_pairs() const { return static_cast<int>(pair_poles.size()); }
};

enum class UpdateRule {
  kRankTwo,  // TY: real poles updated two at a time (rank-two), pairs as one complex vector
  kRankOne,  // KNV method 0: real poles one at a time, pairs as one complex vector
};

struct EigenvectorIterationSummary {
  int sweeps = 0;                   // full passes over the schedule
  bool converged = false;           // relative change of |det X| fell below the tolerance
  double initial_log_abs_det = 0;   // ln |det X| before the first sweep
  double final_log_abs_det = 0;     // ln |det X| at return
  double last_relative_change = 0;  // |Δ|det X|| / |det X| of the last sweep
  bool singular = false;            // X lost rank (only possible from a singular start)
};

// A deterministic starting X: column j is the projection of a pseudo-random vector (drawn
// from a generator seeded with `seed`) onto S_j, normalised. Random directions give distinct
// columns for repeated poles, which the "sum of the basis vectors" start of scipy does not.
// |det X| has local maxima, so callers may run several seeds and keep the best. Cost O(n² d).
Eigen::MatrixXd InitialEigenvectors(const AdmissibleSubspaces& subspaces, int n, unsigned seed);

// Runs at most `max_sweeps` sweeps of `rule` on X (updated in place), stopping when the
// relative change of |det X| over one sweep is below `tolerance` (TY p. 21). Each update
// maximises |det X| over the updated columns, so |det X| never decreases.
// @pre X has the layout above and is nonsingular; every basis has at least 2 columns.
EigenvectorIterationSummary ImproveEigenvectors(const AdmissibleSubspaces& subspaces,
                                                UpdateRule rule, int max_sweeps, double tolerance,
                                                Eigen::MatrixXd* X);

}  // namespace stabilis::design::internal
