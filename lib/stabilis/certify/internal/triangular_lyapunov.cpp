#include "stabilis/certify/internal/triangular_lyapunov.hpp"
#include "stabilis/certify/internal/quasi_triangular.hpp"

#include <cblas.h>
#include <lapacke.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace stabilis::certify::internal {
namespace {

using Eigen::Index;


void ScaleUpper(Eigen::Ref<Eigen::MatrixXd> M, double s) {
  for (Index j = 0; j < M.cols(); ++j) M.col(j).head(j + 1) *= s;
}

// Recursive blocked triangular Sylvester solve  Aᵀ X + X B = scale · C  (Jonsson–Kågström
// RECSY): split the larger of A, B in halves (never through a 2×2 block), one dgemm update between
// the two half-solves; leaves of order ≤ leaf_size go to LAPACK's dtrsyl.
TriangularSolveStatus RecurseSylvester(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                       const Eigen::Ref<const Eigen::MatrixXd>& B, Eigen::Ref<Eigen::MatrixXd> C,
                                       int leaf_size) {
  const Index m = A.rows(), n = B.rows();
  TriangularSolveStatus status;
  if (m == 0 || n == 0) return status;
  if (m <= leaf_size && n <= leaf_size) {
    const lapack_int info = LAPACKE_dtrsyl_work(
        LAPACK_COL_MAJOR, 'T', 'N', 1, static_cast<lapack_int>(m), static_cast<lapack_int>(n), A.data(),
        static_cast<lapack_int>(A.outerStride()), B.data(), static_cast<lapack_int>(B.outerStride()), C.data(),
        static_cast<lapack_int>(C.outerStride()), &status.scale);
    status.perturbed = info != 0;
    return status;
  }
  TriangularSolveStatus s1, s2;
  if (m >= n) {
    const Index m1 = QuasiTriangularSplit(A);
    const Index m2 = m - m1;
    auto C1 = C.topRows(m1);
    auto C2 = C.bottomRows(m2);
    s1 = RecurseSylvester(A.topLeftCorner(m1, m1), B, C1, leaf_size);
    if (s1.scale != 1.0) C2 *= s1.scale;
    // C2 ← C2 − A12ᵀ X1.
    cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, static_cast<blasint>(m2), static_cast<blasint>(n),
                static_cast<blasint>(m1), -1.0, A.data() + m1 * A.outerStride(), static_cast<blasint>(A.outerStride()),
                C1.data(), static_cast<blasint>(C.outerStride()), 1.0, C2.data(), static_cast<blasint>(C.outerStride()));
    s2 = RecurseSylvester(A.bottomRightCorner(m2, m2), B, C2, leaf_size);
    if (s2.scale != 1.0) C1 *= s2.scale;
  } else {
    const Index n1 = QuasiTriangularSplit(B);
    const Index n2 = n - n1;
    auto C1 = C.leftCols(n1);
    auto C2 = C.rightCols(n2);
    s1 = RecurseSylvester(A, B.topLeftCorner(n1, n1), C1, leaf_size);
    if (s1.scale != 1.0) C2 *= s1.scale;
    // C2 ← C2 − X1 B12.
    cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, static_cast<blasint>(m), static_cast<blasint>(n2),
                static_cast<blasint>(n1), -1.0, C1.data(), static_cast<blasint>(C.outerStride()),
                B.data() + n1 * B.outerStride(), static_cast<blasint>(B.outerStride()), 1.0, C2.data(),
                static_cast<blasint>(C.outerStride()));
    s2 = RecurseSylvester(A, B.bottomRightCorner(n2, n2), C2, leaf_size);
    if (s2.scale != 1.0) C1 *= s2.scale;
  }
  status.scale = s1.scale * s2.scale;
  status.perturbed = s1.perturbed || s2.perturbed;
  return status;
}

TriangularSolveStatus Recurse(const Eigen::Ref<const Eigen::MatrixXd>& T, Eigen::Ref<Eigen::MatrixXd> C,
                              int leaf_size) {
  const Index n = T.rows();
  if (n <= leaf_size) return SolveTriangularLyapunovUnblocked(T, C);
  const Index n1 = QuasiTriangularSplit(T);
  const Index n2 = n - n1;
  TriangularSolveStatus status;

  // X11.
  auto C11 = C.topLeftCorner(n1, n1);
  auto C12 = C.topRightCorner(n1, n2);
  auto C22 = C.bottomRightCorner(n2, n2);
  const auto T11 = T.topLeftCorner(n1, n1);
  const auto T12 = T.topRightCorner(n1, n2);
  const auto T22 = T.bottomRightCorner(n2, n2);
  const TriangularSolveStatus s1 = Recurse(T11, C11, leaf_size);
  if (s1.scale != 1.0) {
    C12 *= s1.scale;
    ScaleUpper(C22, s1.scale);
  }

  // X12: C12 ← C12 − X11 T12 (X11 symmetric, upper triangle), then the Sylvester solve.
  cblas_dsymm(CblasColMajor, CblasLeft, CblasUpper, static_cast<blasint>(n1), static_cast<blasint>(n2),
              -1.0, C11.data(), static_cast<blasint>(C.outerStride()), T12.data(),
              static_cast<blasint>(T.outerStride()), 1.0, C12.data(), static_cast<blasint>(C.outerStride()));
  const TriangularSolveStatus sylvester = RecurseSylvester(T11, T22, C12, leaf_size);
  const double s2 = sylvester.scale;
  if (sylvester.perturbed) status.perturbed = true;
  if (s2 != 1.0) {
    ScaleUpper(C11, s2);
    ScaleUpper(C22, s2);
  }

  // X22: C22 ← C22 − T12ᵀ X12 − X12ᵀ T12 (upper triangle only), then recursion.
  cblas_dsyr2k(CblasColMajor, CblasUpper, CblasTrans, static_cast<blasint>(n2), static_cast<blasint>(n1),
               -1.0, T12.data(), static_cast<blasint>(T.outerStride()), C12.data(),
               static_cast<blasint>(C.outerStride()), 1.0, C22.data(), static_cast<blasint>(C.outerStride()));
  const TriangularSolveStatus s3 = Recurse(T22, C22, leaf_size);
  if (s3.scale != 1.0) {
    ScaleUpper(C11, s3.scale);
    C12 *= s3.scale;
  }
  status.scale = s1.scale * s2 * s3.scale;
  status.perturbed = status.perturbed || s1.perturbed || s3.perturbed;
  return status;
}

}  // namespace

void MirrorUpperToLower(Eigen::Ref<Eigen::MatrixXd> M) {
  const Index n = M.rows();
  // Blocked transpose copy keeps the cache behaviour tolerable for large n.
  constexpr Index kB = 64;
  for (Index jb = 0; jb < n; jb += kB) {
    for (Index ib = jb; ib < n; ib += kB) {
      const Index je = std::min(n, jb + kB), ie = std::min(n, ib + kB);
      for (Index j = jb; j < je; ++j)
        for (Index i = std::max(ib, j + 1); i < ie; ++i) M(i, j) = M(j, i);
    }
  }
}

TriangularSolveStatus SolveTriangularLyapunovUnblocked(const Eigen::Ref<const Eigen::MatrixXd>& T,
                                                       Eigen::Ref<Eigen::MatrixXd> C) {
  TriangularSolveStatus status;
  MirrorUpperToLower(C);  // work on the full symmetric matrix, X overwrites C block by block
  const std::vector<Index> starts = QuasiTriangularBlockStarts(T);
  const Index nb = static_cast<Index>(starts.size()) - 1;
  for (Index jb = 0; jb < nb; ++jb) {
    const Index sj = starts[jb], zj = starts[jb + 1] - sj;
    for (Index ib = 0; ib <= jb; ++ib) {
      const Index si = starts[ib], zi = starts[ib + 1] - si;
      // F = C_IJ − Σ_{K<I} T_KIᵀ X_KJ − Σ_{L<J} X_IL T_LJ. X_KJ (K < I) were found earlier in this
      // column, X_IL (L < J) in earlier columns or, for L < I, by symmetry.
      Eigen::Matrix2d F = Eigen::Matrix2d::Zero();
      F.topLeftCorner(zi, zj) = C.block(si, sj, zi, zj);
      if (si > 0)
        F.topLeftCorner(zi, zj).noalias() -= T.block(0, si, si, zi).transpose() * C.block(0, sj, si, zj);
      if (sj > 0) F.topLeftCorner(zi, zj).noalias() -= C.block(si, 0, zi, sj) * T.block(0, sj, sj, zj);
      // (I_zj ⊗ T_IIᵀ + T_JJᵀ ⊗ I_zi) vec Y = vec F.
      const int m = static_cast<int>(zi * zj);
      double K[4][4] = {}, f[4], y[4];
      for (Index q = 0; q < zj; ++q)
        for (Index p = 0; p < zi; ++p) {
          const Index row = p + zi * q;
          f[row] = F(p, q);
          for (Index pp = 0; pp < zi; ++pp) K[row][pp + zi * q] += T(si + pp, si + p);
          for (Index qq = 0; qq < zj; ++qq) K[row][p + zi * qq] += T(sj + qq, sj + q);
        }
      status.perturbed = SolveSmallSystem(m, K, f, y) || status.perturbed;
      Eigen::Matrix2d Y = Eigen::Matrix2d::Zero();
      for (Index q = 0; q < zj; ++q)
        for (Index p = 0; p < zi; ++p) Y(p, q) = y[p + zi * q];
      if (ib == jb) Y = (0.5 * (Y + Y.transpose())).eval();
      C.block(si, sj, zi, zj) = Y.topLeftCorner(zi, zj);
      C.block(sj, si, zj, zi) = Y.topLeftCorner(zi, zj).transpose();
    }
  }
  return status;
}

TriangularSolveStatus SolveTriangularLyapunovRecursive(const Eigen::Ref<const Eigen::MatrixXd>& T,
                                                       Eigen::Ref<Eigen::MatrixXd> C, int leaf_size) {
  return Recurse(T, C, std::max(leaf_size, 4));
}

}  // namespace stabilis::certify::internal
