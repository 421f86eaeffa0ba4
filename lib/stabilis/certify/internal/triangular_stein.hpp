// Triangular Stein and discrete Sylvester equations (internal kernels of stein.hpp):
//
//     Tᵀ X T − γ X = F          (T n×n upper quasi-triangular, X = Xᵀ, F = Fᵀ),
//     Aᵀ X B − γ X = F          (A m×m, B n×n upper quasi-triangular, X and F m×n).
//
// Quasi-triangular: 1×1 diagonal blocks and 2×2 blocks (T(k+1, k) ≠ 0), as from a real Schur
// form; the 2×2 blocks need not be in Schur canonical form (Eigen's are not) and a 2×2 block is
// never cut. The solution overwrites F: for the Stein equation only the upper triangle of F is
// read and the upper triangle of X is returned (the strictly lower part of the block is
// workspace). A unique solution exists iff λ_i(A) λ_j(B) ≠ γ for all i, j.
//
// Algorithms (Jonsson & Kågström, ACM TOMS 28(4), 2002: RECLYDT and RECSYDT):
//  * unblocked: Kitagawa / Barraud column sweep over the 1×1/2×2 blocks; each block solves
//    (B_JJᵀ ⊗ A_IIᵀ − γ I) vec Y = vec RHS (≤ 4 unknowns) by Gaussian elimination with complete
//    pivoting; ≈ m n (m + n) flops, level 2. The recursion's leaf.
//  * recursive Stein: with T = [T11 T12; 0 T22], X = [X11 X12; X12ᵀ X22]:
//        T11ᵀ X11 T11 − γ X11 = F11                                       (recursion)
//        T11ᵀ X12 T22 − γ X12 = F12 − T11ᵀ W,   W = X11 T12               (dsymm, dtrmm, Sylvester)
//        T22ᵀ X22 T22 − γ X22 = F22 − T12ᵀ Z − Zᵀ T12,  Z = W/2 + X12 T22  (dtrmm, dsyr2k,
//        recursion)
//    (T12ᵀ X11 T12 = ½(T12ᵀ W + Wᵀ T12) folds the X11 term into the one dsyr2k).
//  * recursive Sylvester: split the larger of A, B (never through a 2×2 block); the second half's
//    right-hand side loses A12ᵀ (X1 B) or (Aᵀ X1) B12: one quasi-triangular product (dtrmm plus the
//    subdiagonal entries) and one dgemm per split.
// Nearly singular small systems (pivot below u·max|K|) are perturbed as LAPACK's dlasy2 does and
// reported; there is no overflow scaling (the solver demands ρ(T) < √γ, far from overflow).
#pragma once

#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify::internal {

struct SteinKernelStatus {
  bool perturbed = false;  // a nearly singular small system was perturbed (λ_i λ_j ≈ γ)
};

// Tᵀ X T − γ X = F on the upper triangle of C (F on entry, X on return), by the column sweep.
SteinKernelStatus SolveTriangularSteinUnblocked(const Eigen::Ref<const Eigen::MatrixXd>& T,
                                                Eigen::Ref<Eigen::MatrixXd> C, double gamma);

// The same by the recursive blocked algorithm; below leaf_size (clamped to ≥ 4) the unblocked
// sweep.
SteinKernelStatus SolveTriangularSteinRecursive(const Eigen::Ref<const Eigen::MatrixXd>& T,
                                                Eigen::Ref<Eigen::MatrixXd> C, double gamma,
                                                int leaf_size);

// Aᵀ X B − γ X = F, C holding F on entry and X on return; recursive with leaves ≤ leaf_size.
SteinKernelStatus SolveTriangularDiscreteSylvester(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                                   const Eigen::Ref<const Eigen::MatrixXd>& B,
                                                   Eigen::Ref<Eigen::MatrixXd> C, double gamma,
                                                   int leaf_size);

}  // namespace stabilis::certify::internal
