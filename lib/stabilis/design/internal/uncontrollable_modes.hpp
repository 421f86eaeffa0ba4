// Uncontrollable modes of (A, B) by the orthogonal controllability staircase.
//
// Notation: A is n×n, B is n×m, ẋ = A x + B u. A mode λ of A is uncontrollable when
// rank [A − λI, B] < n (PBH test). Testing every eigenvalue of A that way is fragile for
// multiple or clustered eigenvalues, so we use the staircase form instead (Van Dooren,
// "The generalized eigenstructure problem in linear system theory", IEEE TAC 26, 1981;
// Varga, SLICOT AB01ND): orthogonal T with
//
//   Tᵀ A T = [A_c  A_12; 0  A_u],   Tᵀ B = [B_c; 0],
//
// built one block at a time from rank-revealing SVDs. (A_c, B_c) is controllable and the
// eigenvalues of A_u are the uncontrollable modes. Cost: at most n SVDs and similarity
// transforms of shrinking blocks, O(n⁴) in the worst case, O(n³) when B has full rank m.
#pragma once

#include "stabilis/linalg/dense.hpp"

namespace stabilis::design::internal {

// The staircase split above. The zero blocks are zero up to singular values at most the
// tolerance; A_u is the trailing (n − controllable_dimension) square block of Tᵀ A T.
struct ControllableSplit {
  Eigen::MatrixXd T;  // n×n orthogonal
  Eigen::Index controllable_dimension = 0;
  Eigen::MatrixXd A_u;  // the uncontrollable block (0×0 when controllable)
};

// A singular value of a staircase block counts as zero when it is at most
// `relative_tolerance` · max(‖A‖_F, ‖B‖_F).
// @pre A square, B.rows() == A.rows().
ControllableSplit SplitControllable(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                    double relative_tolerance);

// Eigenvalues of the uncontrollable block A_u (empty when (A, B) is controllable), with the
// tolerance of SplitControllable.
Eigen::VectorXcd UncontrollableModes(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                     double relative_tolerance);

}  // namespace stabilis::design::internal
