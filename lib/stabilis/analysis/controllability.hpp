// Controllability of the linearisation ė = A e + B v (A: n×n, B: n×m), three ways.
//
// (a) Kalman rank, as in Rubio 2018 eq. (8): rank ℂ with ℂ = [B  AB  A²B … Aⁿ⁻¹B] (n × nm).
//     The numerical rank counts the singular values of ℂ above a tolerance. This is the
//     paper's test, reported for comparison, but it is not backward stable: the columns AᵏB
//     are scaled like ‖A‖ᵏ and tend to align with the dominant eigenvectors, so ℂ can be
//     numerically rank deficient for a controllable pair whose distance to the uncontrollable
//     pairs is far above roundoff (and, more rarely, numerically full rank for a pair that is
//     within roundoff of an uncontrollable one).
//
// (b) Orthogonal staircase (controllability-Hessenberg) form, Van Dooren 1981 / Varga, the
//     method of SLICOT AB01ND / AB01OD. An orthogonal Q (QᵀQ = I) is built so that
//
//         Qᵀ A Q = [ A_c  A_12 ]     Qᵀ B = [ B_c ]     B_c = [ B_1 ]   (B_1: r_1 × m)
//                  [ 0    A_uc ]            [ 0   ]           [ 0   ]
//
//     with A_c block upper Hessenberg in blocks r_1 ≥ r_2 ≥ … ≥ r_k, each sub-diagonal block
//     A_{j+1,j} (r_{j+1} × r_j) of full row rank. Each step is a singular value decomposition of
//     the current sub-diagonal block (of B for j = 1); singular values ≤ tol are set to zero.
//     Because only orthogonal transformations are applied and only entries ≤ tol are dropped,
//     the form is exact for a pair (A + ΔA, B + ΔB) with ‖[ΔA ΔB]‖_F ≤ discarded_norm, so the
//     controllable dimension n_c = r_1 + … + r_k is a backward-stable answer: it is correct
//     for data within `tolerance` of the given data. This test decides
//     ControllabilityReport::controllable.
//
//     Controllability (Kronecker) indices: the conjugate partition of the block sizes,
//     κ_i = #{ j : r_j ≥ i }, i = 1 … r_1, sorted κ_1 ≥ κ_2 ≥ …; Σ κ_i = n_c. There are
//     rank(B) = r_1 of them (inputs that are linear combinations of others carry no index).
//     Example: the manipulator (n = 6, m = 3, three double integrators) has r = [3, 3] and
//     κ = [2, 2, 2].
//
// (c) PBH (Popov–Belevitch–Hautus) margin: (A, B) is controllable iff [A − λI, B] has full row
//     rank for every eigenvalue λ of A. The margin is min over the eigenvalues λ_i of A of
//     σ_min([A − λ_i I, B]). The distance to uncontrollability (Eising 1984)
//         d(A, B) = min { ‖[ΔA ΔB]‖_2 : (A + ΔA, B + ΔB) uncontrollable } = min_{λ ∈ ℂ} σ_min([A − λI, B])
//     minimises over all λ ∈ ℂ, not only the eigenvalues, so the margin is an upper bound on d.
//     Optionally (refine_distance) σ_min([A − λI, B]) is minimised locally over λ ∈ ℂ from each
//     eigenvalue (NLopt Subplex, derivative-free, in the box |Re λ|, |Im λ| ≤ √2‖[A B]‖_F that
//     holds every minimiser); the result is a tighter upper bound on d, still not a certified
//     global minimum.
//
// Tolerances (scale-aware). With eps = 2⁻⁵² and ρ = rank_tolerance (a relative tolerance):
//     Kalman:     tol_K = ρ_K · σ_max(ℂ),     ρ_K = ρ if ρ > 0, else max(n, n·m) · eps
//     staircase:  tol_S = ρ_S · ‖[A B]‖_F,   ρ_S = ρ if ρ > 0, else max(n, m) · eps
// A singular value s counts as non-zero iff s > tol. Both verdicts are relative to the scaling
// of the states and inputs: scale them so that a unit change means the same in each channel.
//
// Cost: Kalman O(n³m) (SVD of an n × nm matrix), staircase O(n³) per block (≤ n blocks; Jacobi
// SVDs, high relative accuracy), PBH O(n³) per eigenvalue plus ≤ max_refine_evaluations
// SVDs for each of the ≤ max_refine_starts refined eigenvalues.
#pragma once

#include <Eigen/Core>
#include <complex>
#include <string>
#include <vector>

#include "stabilis/analysis/spectrum.hpp"

namespace stabilis::analysis {

struct ControllabilityOptions {
  // Relative rank tolerance ρ in [0, 1): a singular value counts iff it exceeds ρ times the scale
  // of its matrix (σ_max(ℂ) for Kalman, ‖[A B]‖_F for the staircase). 0 = the defaults
  // max(n, n·m)·eps (Kalman, the MATLAB rank() rule) and max(n, m)·eps (staircase).
  double rank_tolerance = 0;
  // Refine the PBH margin into a distance-to-uncontrollability estimate by minimising
  // σ_min([A − λI, B]) over λ ∈ ℂ from each eigenvalue of A.
  bool refine_distance = true;
  // Refine from at most this many eigenvalues (those with the smallest σ_min), ≥ 1.
  int max_refine_starts = 8;
  // Objective evaluations (one complex SVD each) allowed per starting eigenvalue, ≥ 1.
  int max_refine_evaluations = 300;
  // Stop the refinement when a step changes λ by less than this, relative to ‖[A B]‖_F; > 0.
  double refine_relative_step = 1e-10;

  // True iff every field is within its bound; otherwise writes "ControllabilityOptions::FIELD =
  // VALUE: expected ..." to *error (if error is not null).
  bool IsValid(std::string* error) const;
};

// (a) The paper's test, Rubio 2018 eq. (8).
struct KalmanRankTest {
  int rank = 0;                    // number of singular values of ℂ above `tolerance`
  Eigen::VectorXd singular_values;  // of ℂ = [B AB … Aⁿ⁻¹B], descending, min(n, nm) of them
  double tolerance = 0;            // absolute threshold used, tol_K
};

// (b) The orthogonal staircase form (see the header comment for its shape).
struct StaircaseForm {
  int controllable_dimension = 0;            // n_c = Σ block_sizes
  std::vector<int> block_sizes;              // r_1 ≥ r_2 ≥ … ≥ r_k > 0
  std::vector<int> controllability_indices;  // κ_1 ≥ … ≥ κ_{r_1} > 0, conjugate of block_sizes
  Eigen::MatrixXd Q;                         // orthogonal, n × n; A_tilde = Qᵀ A Q up to dropped entries
  Eigen::MatrixXd A_tilde;                   // n × n staircase form, zeros stored exactly
  Eigen::MatrixXd B_tilde;                   // n × m, rows r_1 … n−1 exactly zero
  double tolerance = 0;                      // absolute threshold used, tol_S
  // Frobenius norm of everything set to zero: the form is exact for data within this distance.
  double discarded_norm = 0;
  // Smallest singular value kept as non-zero and largest one dropped, over all steps (0 if
  // none): the gap around `tolerance` that the rank decisions relied on.
  double smallest_retained_singular_value = 0;
  double largest_discarded_singular_value = 0;
  // Eigenvalues of A_uc, the uncontrollable modes (empty if n_c = n), in Spectrum order.
  // Entries of A_uc of magnitude ≤ `tolerance` are rounding left by the rotations and are set to
  // exact zeros (counted in discarded_norm, so the backward-error statement above still holds):
  // a mode the staircase shows to be 0 is reported as 0, not as 1e-49.
  Eigen::VectorXcd uncontrollable_eigenvalues;
};

// (c) The PBH margin and the distance-to-uncontrollability estimate.
struct PbhMargin {
  double margin = 0;                      // min_i σ_min([A − λ_i I, B]) over the eigenvalues λ_i
  std::complex<double> worst_eigenvalue;  // the λ_i attaining `margin`
  // Upper bound on the distance to uncontrollability d(A, B): the smallest σ_min([A − λI, B])
  // found (≤ margin); equals margin when refine_distance is off.
  double distance_estimate = 0;
  std::complex<double> distance_minimizer;  // the λ attaining distance_estimate
  bool refined = false;                      // whether the local minimisation ran
  SpectrumInfo eigenvalue_info = SpectrumInfo::kSuccess;  // status of eig(A)
};

// Which figure ControllabilityReport::distance_to_uncontrollability is.
enum class DistanceMeasure {
  kPbhDistanceEstimate,  // pbh.distance_estimate: an upper bound on d(A, B) (refined or the margin)
  kStaircaseSingularValue,  // staircase.smallest_retained_singular_value: a proxy, not a bound
};
// "pbh_distance_estimate" / "staircase_smallest_singular_value".
const char* ToString(DistanceMeasure measure);

struct ControllabilityReport {
  KalmanRankTest kalman;
  StaircaseForm staircase;
  PbhMargin pbh;
  int n = 0;  // number of states
  int m = 0;  // number of inputs
  // Decided by the staircase (backward stable), not by Kalman: n_c == n.
  bool controllable = false;
  // kalman.rank != staircase.controllable_dimension: the case where the Kalman test is
  // unreliable (ℂ too ill-conditioned, or the pair within roundoff of an uncontrollable one).
  bool tests_disagree = false;
  // Warning data. `nearly_uncontrollable`: judged controllable, but
  //     distance_to_uncontrollability < distance_threshold = √u · ‖[A B]‖_F,  u = ε/2 = 2⁻⁵³,
  // i.e. a relative perturbation of the data of about 1e-8 (far below any model's accuracy) may
  // make the pair uncontrollable, and gains that move the weak modes get large. The figure is
  // pbh.distance_estimate when it is finite (an upper bound on d(A, B), so the flag, when set,
  // is certain; a global minimum below the threshold that the local search missed goes
  // unflagged), otherwise the staircase's smallest retained singular value as a proxy.
  bool nearly_uncontrollable = false;
  double distance_to_uncontrollability = 0;
  DistanceMeasure distance_measure = DistanceMeasure::kPbhDistanceEstimate;
  double distance_threshold = 0;
  // Several lines for people: verdict, staircase, Kalman, PBH, and a warning when the tests
  // disagree, eig(A) did not converge, or the pair is nearly uncontrollable.
  std::string Summary() const;
};

// The three tests on (A, B).
//
// @pre  nothing; all checks below are on user data.
// @throws stabilis::InputError "AnalyzeControllability: ..." if A is not square and non-empty,
//         B does not have n rows and at least one column, an entry is not finite, or the options
//         are not valid.
ControllabilityReport AnalyzeControllability(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                             const ControllabilityOptions& options = {});

// ℂ = [B AB … Aⁿ⁻¹B] (n × nm), Rubio 2018 eq. (8); python-control's ctrb(A, B).
// @throws stabilis::InputError "ControllabilityMatrix: ..." as AnalyzeControllability.
Eigen::MatrixXd ControllabilityMatrix(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B);

// The parts on their own (same tolerances and exceptions, with their own function names).
KalmanRankTest KalmanRank(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                          const ControllabilityOptions& options = {});
StaircaseForm ComputeStaircaseForm(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                   const ControllabilityOptions& options = {});
PbhMargin ComputePbhMargin(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                           const ControllabilityOptions& options = {});

// σ_min([A − λI, B]), the PBH function whose minimum over λ ∈ ℂ is d(A, B). Dimensions are
// checked only by assertion.
double PbhSmallestSingularValue(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, std::complex<double> lambda);

}  // namespace stabilis::analysis
