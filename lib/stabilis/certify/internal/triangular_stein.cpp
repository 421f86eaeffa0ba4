#include "stabilis/certify/internal/triangular_stein.hpp"
#include "stabilis/certify/internal/quasi_triangular.hpp"
#include "stabilis/certify/internal/triangular_lyapunov.hpp"

#include <cblas.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace stabilis::certify::internal {
namespace {

// Names carry a Stein prefix: the library compiles in unity batches beside triangular_lyapunov.cpp,
// whose anonymous helpers (Recurse, …) live in this namespace too.
using Eigen::Index;
using Eigen::MatrixXd;
using ConstMatrixRef = Eigen::Ref<const MatrixXd>;
using MatrixRef = Eigen::Ref<MatrixXd>;

blasint SteinBlasInt(Index i) { return static_cast<blasint>(i); }



// Column sweep for Aᵀ X B − γ X = F (symmetric: A = B = T and only the blocks I ≤ J, X mirrored).
// For block column J, Q holds (X B)_{:,J} = Σ_{L≤J} X_{:,L} B_LJ with the L = J term added block
// row by block row as X_IJ is found, so that (Aᵀ X B)_IJ = Σ_{K≤I} A_KIᵀ Q_K has one unknown left:
// A_IIᵀ X_IJ B_JJ.
SteinKernelStatus SteinSweep(const ConstMatrixRef& A, const ConstMatrixRef& B, MatrixRef C,
                             double gamma, bool symmetric) {
  SteinKernelStatus status;
  if (symmetric) MirrorUpperToLower(C);
  const std::vector<Index> row_starts = QuasiTriangularBlockStarts(A);
  const std::vector<Index> col_starts = symmetric ? row_starts : QuasiTriangularBlockStarts(B);
  const Index m = A.rows();
  const Index row_blocks = static_cast<Index>(row_starts.size()) - 1;
  const Index col_blocks = static_cast<Index>(col_starts.size()) - 1;
  MatrixXd Q(m, 2);
  for (Index jb = 0; jb < col_blocks; ++jb) {
    const Index sj = col_starts[jb], zj = col_starts[jb + 1] - sj;
    // Rows of Q needed in this column and those whose X_{K,0:sj} are known now.
    const Index rows_needed = symmetric ? sj + zj : m;
    const Index rows_known = symmetric ? sj : m;
    Q.topLeftCorner(rows_needed, zj).setZero();
    if (sj > 0 && rows_known > 0)
      Q.topLeftCorner(rows_known, zj).noalias() =
          C.topLeftCorner(rows_known, sj) * B.block(0, sj, sj, zj);
    const Index last_row_block = symmetric ? jb : row_blocks - 1;
    for (Index ib = 0; ib <= last_row_block; ++ib) {
      const Index si = row_starts[ib], zi = row_starts[ib + 1] - si;
      if (symmetric && ib == jb && sj > 0)  // X_{J,0:sj} = X_{0:sj,J}ᵀ, found in this column
        Q.block(sj, 0, zj, zj).noalias() = C.block(sj, 0, zj, sj) * B.block(0, sj, sj, zj);
      Eigen::Matrix2d F = Eigen::Matrix2d::Zero();
      F.topLeftCorner(zi, zj) = C.block(si, sj, zi, zj);
      F.topLeftCorner(zi, zj).noalias() -=
          A.block(0, si, si + zi, zi).transpose() * Q.topLeftCorner(si + zi, zj);
      // (B_JJᵀ ⊗ A_IIᵀ − γ I) vec Y = vec F.
      const int order = static_cast<int>(zi * zj);
      double K[4][4] = {}, f[4], y[4];
      for (Index q = 0; q < zj; ++q)
        for (Index p = 0; p < zi; ++p) {
          const Index row = p + zi * q;
          f[row] = F(p, q);
          for (Index qq = 0; qq < zj; ++qq)
            for (Index pp = 0; pp < zi; ++pp)
              K[row][pp + zi * qq] = B(sj + qq, sj + q) * A(si + pp, si + p);
          K[row][row] -= gamma;
        }
      status.perturbed = SolveSmallSystem(order, K, f, y) || status.perturbed;
      Eigen::Matrix2d Y = Eigen::Matrix2d::Zero();
      for (Index q = 0; q < zj; ++q)
        for (Index p = 0; p < zi; ++p) Y(p, q) = y[p + zi * q];
      if (symmetric && ib == jb) Y = (0.5 * (Y + Y.transpose())).eval();
      C.block(si, sj, zi, zj) = Y.topLeftCorner(zi, zj);
      if (symmetric) C.block(sj, si, zj, zi) = Y.topLeftCorner(zi, zj).transpose();
      Q.block(si, 0, zi, zj).noalias() += Y.topLeftCorner(zi, zj) * B.block(sj, sj, zj, zj);
    }
  }
  return status;
}

// *W = X B for an upper quasi-triangular B: dtrmm on its upper triangle plus its subdiagonal.
void SteinTimesQuasiTriangular(const ConstMatrixRef& X, const ConstMatrixRef& B, MatrixXd* W) {
  const Index m = X.rows(), n = X.cols();
  *W = X;
  cblas_dtrmm(CblasColMajor, CblasRight, CblasUpper, CblasNoTrans, CblasNonUnit, SteinBlasInt(m),
              SteinBlasInt(n), 1.0, B.data(), SteinBlasInt(B.outerStride()), W->data(),
              SteinBlasInt(m));
  for (Index j = 0; j + 1 < n; ++j)
    if (B(j + 1, j) != 0.0) W->col(j) += B(j + 1, j) * X.col(j + 1);
}

// *W = Aᵀ X for an upper quasi-triangular A.
void SteinQuasiTriangularTransposeTimes(const ConstMatrixRef& A, const ConstMatrixRef& X,
                                        MatrixXd* W) {
  const Index m = X.rows(), n = X.cols();
  *W = X;
  cblas_dtrmm(CblasColMajor, CblasLeft, CblasUpper, CblasTrans, CblasNonUnit, SteinBlasInt(m),
              SteinBlasInt(n), 1.0, A.data(), SteinBlasInt(A.outerStride()), W->data(),
              SteinBlasInt(m));
  for (Index i = 0; i + 1 < m; ++i)
    if (A(i + 1, i) != 0.0) W->row(i) += A(i + 1, i) * X.row(i + 1);
}

SteinKernelStatus SteinSylvesterRecurse(const ConstMatrixRef& A, const ConstMatrixRef& B,
                                        MatrixRef C, double gamma, int leaf_size) {
  const Index m = A.rows(), n = B.rows();
  if (m == 0 || n == 0) return {};
  if (m <= leaf_size && n <= leaf_size) return SteinSweep(A, B, C, gamma, /*symmetric=*/false);
  SteinKernelStatus s1, s2;
  MatrixXd W;
  if (m >= n) {  // rows: A11ᵀ X1 B − γ X1 = F1, then A22ᵀ X2 B − γ X2 = F2 − A12ᵀ (X1 B)
    const Index m1 = QuasiTriangularSplit(A), m2 = m - m1;
    auto C1 = C.topRows(m1);
    auto C2 = C.bottomRows(m2);
    s1 = SteinSylvesterRecurse(A.topLeftCorner(m1, m1), B, C1, gamma, leaf_size);
    SteinTimesQuasiTriangular(C1, B, &W);
    cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, SteinBlasInt(m2), SteinBlasInt(n),
                SteinBlasInt(m1), -1.0, A.data() + m1 * A.outerStride(),
                SteinBlasInt(A.outerStride()), W.data(), SteinBlasInt(m1), 1.0, C2.data(),
                SteinBlasInt(C.outerStride()));
    s2 = SteinSylvesterRecurse(A.bottomRightCorner(m2, m2), B, C2, gamma, leaf_size);
  } else {  // columns: Aᵀ X1 B11 − γ X1 = F1, then Aᵀ X2 B22 − γ X2 = F2 − (Aᵀ X1) B12
    const Index n1 = QuasiTriangularSplit(B), n2 = n - n1;
    auto C1 = C.leftCols(n1);
    auto C2 = C.rightCols(n2);
    s1 = SteinSylvesterRecurse(A, B.topLeftCorner(n1, n1), C1, gamma, leaf_size);
    SteinQuasiTriangularTransposeTimes(A, C1, &W);
    cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, SteinBlasInt(m), SteinBlasInt(n2),
                SteinBlasInt(n1), -1.0, W.data(), SteinBlasInt(m), B.data() + n1 * B.outerStride(),
                SteinBlasInt(B.outerStride()), 1.0, C2.data(), SteinBlasInt(C.outerStride()));
    s2 = SteinSylvesterRecurse(A, B.bottomRightCorner(n2, n2), C2, gamma, leaf_size);
  }
  return {s1.perturbed || s2.perturbed};
}

SteinKernelStatus SteinRecurse(const ConstMatrixRef& T, MatrixRef C, double gamma, int leaf_size) {
  const Index n = T.rows();
  if (n <= leaf_size) return SteinSweep(T, T, C, gamma, /*symmetric=*/true);
  const Index n1 = QuasiTriangularSplit(T), n2 = n - n1;
  auto C11 = C.topLeftCorner(n1, n1);
  auto C12 = C.topRightCorner(n1, n2);
  auto C22 = C.bottomRightCorner(n2, n2);
  const auto T11 = T.topLeftCorner(n1, n1);
  const auto T12 = T.topRightCorner(n1, n2);
  const auto T22 = T.bottomRightCorner(n2, n2);
  const blasint ldc = SteinBlasInt(C.outerStride()), ldt = SteinBlasInt(T.outerStride());

  const SteinKernelStatus s1 = SteinRecurse(T11, C11, gamma, leaf_size);

  // X12: F12 ← F12 − T11ᵀ W with W = X11 T12 (X11 symmetric, its upper triangle), then Sylvester.
  MatrixXd W(n1, n2);
  cblas_dsymm(CblasColMajor, CblasLeft, CblasUpper, SteinBlasInt(n1), SteinBlasInt(n2), 1.0,
              C11.data(), ldc, T12.data(), ldt, 0.0, W.data(), SteinBlasInt(n1));
  MatrixXd product;
  SteinQuasiTriangularTransposeTimes(T11, W, &product);
  C12 -= product;
  const SteinKernelStatus s2 = SteinSylvesterRecurse(T11, T22, C12, gamma, leaf_size);

  // X22: F22 ← F22 − T12ᵀ Z − Zᵀ T12, Z = W/2 + X12 T22 (upper triangle only), then recursion.
  SteinTimesQuasiTriangular(C12, T22, &product);
  product += 0.5 * W;
  cblas_dsyr2k(CblasColMajor, CblasUpper, CblasTrans, SteinBlasInt(n2), SteinBlasInt(n1), -1.0,
               T12.data(), ldt, product.data(), SteinBlasInt(n1), 1.0, C22.data(), ldc);
  const SteinKernelStatus s3 = SteinRecurse(T22, C22, gamma, leaf_size);
  return {s1.perturbed || s2.perturbed || s3.perturbed};
}

}  // namespace

SteinKernelStatus SolveTriangularSteinUnblocked(const ConstMatrixRef& T, MatrixRef C,
                                                double gamma) {
  return SteinSweep(T, T, C, gamma, /*symmetric=*/true);
}

SteinKernelStatus SolveTriangularSteinRecursive(const ConstMatrixRef& T, MatrixRef C, double gamma,
                                                int leaf_size) {
  return SteinRecurse(T, C, gamma, std::max(leaf_size, 4));
}

SteinKernelStatus SolveTriangularDiscreteSylvester(const ConstMatrixRef& A, const ConstMatrixRef& B,
                                                   MatrixRef C, double gamma, int leaf_size) {
  return SteinSylvesterRecurse(A, B, C, gamma, std::max(leaf_size, 4));
}

}  // namespace stabilis::certify::internal
