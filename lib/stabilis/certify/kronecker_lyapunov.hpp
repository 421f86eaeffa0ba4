// Independent cross-check of the shifted Lyapunov solver: the Kronecker (vectorized) form
//
//     (I ⊗ A_Cᵀ + A_Cᵀ ⊗ I + ψ I) vec R = −vec S,         (n² × n² sparse system)
//
// of A_Cᵀ R + R A_C + ψ R = −S (Rubio 2018 eq. (15)), vec stacking columns, solved by a sparse LU
// (UMFPACK, SuiteSparse). It shares nothing with the Bartels–Stewart path except the input checks:
// no Schur form, no triangular solves. Dense A_C gives ≈ 2n³ non-zeros and the LU fills in, so it
// is meant for n ≲ 60 (dense) or sparse A_C of moderate order; max_unknowns bounds n².
//
// Figures: scaled_residual as in lyapunov.hpp; sep_estimate = sep₂ = 1 / λ_max(H) of the
// unbalanced equation, H from one more UMFPACK solve with −vec I (the same quantity as the Schur
// solver's, see lyapunov.hpp, reached without a Schur form; the two share only the dense
// symmetric eigenvalue / SVD call that reads λ_max and ‖A_C + ψ/2 I‖₂ off the n×n results);
// condition_estimate = 2‖A_C + ψ/2 I‖₂ / sep₂. The existence check uses the eigenvalues of A_C from Eigen::EigenSolver (dense).
#pragma once

#include <Eigen/SparseCore>

#include "stabilis/certify/lyapunov.hpp"
#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify {

struct KroneckerLyapunovOptions {
  // Largest n² accepted; above it the status is kFailed (fill-in grows like n⁴ for dense A_C).
  long max_unknowns = 80 * 80;
  bool estimate_sep = true;
  double max_condition = 1e12;        // as LyapunovOptions
  double max_scaled_residual = 1e-10;  // as LyapunovOptions

  bool IsValid(std::string* error) const;
};

// @pre as SolveShiftedLyapunov. @throws stabilis::InputError on bad input (message starts with
// the function name). method_used is reported as kAuto (it is neither Schur backend).
LyapunovSolution SolveShiftedLyapunovKronecker(const Eigen::MatrixXd& A_C, const Eigen::MatrixXd& S, double psi,
                                               const KroneckerLyapunovOptions& options = {});

// Sparse A_C: the Kronecker matrix keeps A_C's sparsity (2 n nnz(A_C) entries).
LyapunovSolution SolveShiftedLyapunovKronecker(const Eigen::SparseMatrix<double>& A_C, const Eigen::MatrixXd& S,
                                               double psi, const KroneckerLyapunovOptions& options = {});

// The n²×n² matrix I ⊗ A_Cᵀ + A_Cᵀ ⊗ I + ψ I in compressed columns (exposed for tests).
Eigen::SparseMatrix<double> LyapunovKroneckerMatrix(const Eigen::SparseMatrix<double>& A_C, double psi);

}  // namespace stabilis::certify
