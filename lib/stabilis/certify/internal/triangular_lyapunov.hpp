// Triangular Lyapunov equation  Tᵀ X + X T = scale · C  (internal kernel of the Bartels–Stewart
// solver in lyapunov.hpp).
//
// T is n×n upper quasi-triangular (a real Schur form), C and X are symmetric. On entry the upper
// triangle of C holds the right-hand side; on return the upper triangle holds X. `scale` ≤ 1 is
// chosen by LAPACK to keep X from overflowing (1 in all practical cases).
//
// Two algorithms:
//  * SolveTriangularLyapunovUnblocked — Bartels–Stewart column sweep over the 1×1/2×2 blocks of
//    T, computing only the blocks X_IJ with I ≤ J (symmetry) and solving each small Sylvester
//    system T_IIᵀ Y + Y T_JJ = F (≤ 4 unknowns) by Gaussian elimination with complete pivoting.
//    Level-2 work, ≈ n³ flops; Eigen only. Used for small n and as the recursion leaf.
//  * SolveTriangularLyapunovRecursive — the recursive blocked algorithm of Jonsson & Kågström
//    (ACM TOMS 28(4), 2002, "RECLYCT"). With T = [T11 T12; 0 T22], X = [X11 X12; X12ᵀ X22]:
//        T11ᵀ X11 + X11 T11 = C11                                  (recursion)
//        T11ᵀ X12 + X12 T22 = C12 − X11 T12                         (dsymm + recursive Sylvester)
//        T22ᵀ X22 + X22 T22 = C22 − T12ᵀ X12 − X12ᵀ T12             (dsyr2k + recursion)
//    L(n) = 2 L(n/2) + ¾ n³ gives ≈ n³ flops, half of a general triangular Sylvester solve,
//    nearly all of it in level-3 BLAS. The Sylvester step is itself recursive (RECSY: split the
//    larger triangle, one dgemm between the halves, LAPACK dtrsyl at the leaves); this measured
//    ~3× faster than LAPACK 3.11's blocked dtrsyl3 at n = 800–1200 here. The splits never cut a
//    2×2 block. T must be in Schur canonical form (as from dgees), which dtrsyl requires.
#pragma once

#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify::internal {

struct TriangularSolveStatus {
  double scale = 1.0;      // the solution solves Tᵀ X + X T = scale · C
  bool perturbed = false;  // a nearly singular small system was perturbed (λ_i + λ_j ≈ 0)
};

TriangularSolveStatus SolveTriangularLyapunovUnblocked(const Eigen::Ref<const Eigen::MatrixXd>& T,
                                                       Eigen::Ref<Eigen::MatrixXd> C);

// leaf_size: below this order the unblocked kernel takes over (clamped to ≥ 4).
TriangularSolveStatus SolveTriangularLyapunovRecursive(const Eigen::Ref<const Eigen::MatrixXd>& T,
                                                       Eigen::Ref<Eigen::MatrixXd> C, int leaf_size);

// Copies the upper triangle of the square M onto its lower triangle.
void MirrorUpperToLower(Eigen::Ref<Eigen::MatrixXd> M);

}  // namespace stabilis::certify::internal
