#include "stabilis/certify/internal/double_double.hpp"

namespace stabilis::certify::internal {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;

// F(:, j) += M(:, k) B(k, j) over k, for every j: the inner loop runs over i with independent
// accumulators over the contiguous column of M, so it vectorizes without reassociating anything.
// Two builds: with FMA the product error is one fused multiply-add (TwoProduct), without it
// Dekker's split (b split once per entry, M split beforehand).
template <bool kFma>
__attribute__((always_inline)) inline void AccumulateCompensatedProductKernel(const MatrixXd& M, const MatrixXd& M_hi,
                                                                             const MatrixXd& M_lo, const MatrixXd& B,
                                                                             MatrixXd* F_hi, MatrixXd* F_lo) {
  const Index n = M.rows(), inner = M.cols();
  for (Index j = 0; j < B.cols(); ++j) {
    double* __restrict hi = F_hi->col(j).data();
    double* __restrict lo = F_lo->col(j).data();
    for (Index k = 0; k < inner; ++k) {
      const double b = B(k, j);
      if (b == 0.0) continue;
      const double* __restrict a = M.col(k).data();
      if constexpr (kFma) {
        for (Index i = 0; i < n; ++i) {
          const double p = a[i] * b;
          const double e = __builtin_fma(a[i], b, -p);
          const double s = hi[i] + p;
          const double bb = s - hi[i];
          lo[i] += ((hi[i] - (s - bb)) + (p - bb)) + e;
          hi[i] = s;
        }
      } else {
        double b_hi, b_lo;
        Split(b, &b_hi, &b_lo);
        const double* __restrict a_hi = M_hi.col(k).data();
        const double* __restrict a_lo = M_lo.col(k).data();
        for (Index i = 0; i < n; ++i) {
          const double p = a[i] * b;
          const double e =
              ((a_hi[i] * b_hi - p) + a_hi[i] * b_lo + a_lo[i] * b_hi) + a_lo[i] * b_lo;
          const double s = hi[i] + p;
          const double bb = s - hi[i];
          lo[i] += ((hi[i] - (s - bb)) + (p - bb)) + e;
          hi[i] = s;
        }
      }
    }
  }
}

#if defined(__x86_64__) && defined(__GNUC__)
__attribute__((target("avx2,fma"))) void AccumulateCompensatedProductFma(const MatrixXd& M, const MatrixXd& B,
                                                                         MatrixXd* F_hi, MatrixXd* F_lo) {
  AccumulateCompensatedProductKernel<true>(M, M, M, B, F_hi, F_lo);
}
bool HasFmaAndAvx2() { return __builtin_cpu_supports("fma") && __builtin_cpu_supports("avx2"); }
#else
void AccumulateCompensatedProductFma(const MatrixXd&, const MatrixXd&, MatrixXd*, MatrixXd*) {}
bool HasFmaAndAvx2() { return false; }
#endif

}  // namespace

void AccumulateCompensatedProduct(const MatrixXd& M, const MatrixXd& B, MatrixXd* F_hi, MatrixXd* F_lo) {
  if (HasFmaAndAvx2()) {
    AccumulateCompensatedProductFma(M, B, F_hi, F_lo);
    return;
  }
  MatrixXd M_hi(M.rows(), M.cols()), M_lo(M.rows(), M.cols());
  for (Index j = 0; j < M.cols(); ++j)
    for (Index i = 0; i < M.rows(); ++i) Split(M(i, j), &M_hi(i, j), &M_lo(i, j));
  AccumulateCompensatedProductKernel<false>(M, M_hi, M_lo, B, F_hi, F_lo);
}

}  // namespace stabilis::certify::internal
