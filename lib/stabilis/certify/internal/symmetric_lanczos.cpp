#include "stabilis/certify/internal/symmetric_lanczos.hpp"

#include <cblas.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace stabilis::certify::internal {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

blasint Blas(Index i) { return static_cast<blasint>(i); }

// Below this order the dense symmetric eigensolver is cheaper than a Lanczos run.
constexpr Index kDenseMaxN = 64;

// A fixed start vector with no structure a matrix could be orthogonal to by design (xorshift64*).
VectorXd StartVector(Index n) {
  VectorXd v(n);
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  for (Index i = 0; i < n; ++i) {
    state ^= state >> 12;
    state ^= state << 25;
    state ^= state >> 27;
    const std::uint64_t bits = (state * 0x2545F4914F6CDD1Dull) >> 11;
    v(i) = static_cast<double>(bits) * 0x1.0p-53 - 0.5;
  }
  return v / v.norm();
}

}  // namespace

LanczosResult LargestEigenvalue(Index n, const std::function<void(const double*, double*)>& apply, double tolerance,
                                int max_steps) {
  LanczosResult result;
  if (n <= 0) return result;
  const int k_max = static_cast<int>(std::min<Index>(n, std::max(max_steps, 1)));
  MatrixXd V(n, k_max);  // orthonormal Lanczos vectors
  VectorXd w(n), h(k_max);
  std::vector<double> alpha, beta;
  V.col(0) = StartVector(n);
  Eigen::SelfAdjointEigenSolver<MatrixXd> ritz;
  for (int j = 0; j < k_max; ++j) {
    apply(V.col(j).data(), w.data());
    ++result.steps;
    // w ← w − V_j (V_jᵀ w), twice ("twice is enough", Parlett): the three-term recurrence and full
    // reorthogonalisation in one, so the basis stays orthonormal to rounding.
    const auto columns = static_cast<Index>(j + 1);
    for (int pass = 0; pass < 2; ++pass) {
      cblas_dgemv(CblasColMajor, CblasTrans, Blas(n), Blas(columns), 1.0, V.data(), Blas(n), w.data(), 1, 0.0,
                  h.data(), 1);
      cblas_dgemv(CblasColMajor, CblasNoTrans, Blas(n), Blas(columns), -1.0, V.data(), Blas(n), h.data(), 1, 1.0,
                  w.data(), 1);
      if (pass == 0) alpha.push_back(h(j));
      else alpha.back() += h(j);
    }
    const double b = w.norm();
    const VectorXd diagonal = Eigen::Map<const VectorXd>(alpha.data(), columns);
    const VectorXd sub = Eigen::Map<const VectorXd>(beta.data(), columns - 1);
    ritz.computeFromTridiagonal(diagonal, sub, Eigen::ComputeEigenvectors);
    const Index top = columns - 1;  // eigenvalues ascending
    result.value = ritz.eigenvalues()(top);
    result.residual = b * std::abs(ritz.eigenvectors()(top, top));
    const double scale = std::max(std::abs(result.value), std::numeric_limits<double>::min());
    if (result.residual <= tolerance * scale || b <= 64.0 * std::numeric_limits<double>::epsilon() * scale) {
      result.converged = true;
      return result;
    }
    if (j + 1 == k_max) break;
    beta.push_back(b);
    V.col(j + 1) = w / b;
  }
  result.converged = static_cast<Index>(result.steps) == n;  // the whole space: θ is exact
  return result;
}

double LargestEigenvalueOfUpper(const MatrixXd& upper) {
  const Index n = upper.rows();
  if (n == 0) return 0.0;
  if (n <= kDenseMaxN) {
    const MatrixXd full = upper.selfadjointView<Eigen::Upper>();
    return Eigen::SelfAdjointEigenSolver<MatrixXd>(full, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
  }
  return LargestEigenvalue(n, [&](const double* x, double* y) {
           cblas_dsymv(CblasColMajor, CblasUpper, Blas(n), 1.0, upper.data(), Blas(n), x, 1, 0.0, y, 1);
         }).value;
}

double SpectralNorm(const MatrixXd& M) {
  const Index n = M.rows();
  if (n == 0) return 0.0;
  if (n <= kDenseMaxN) return M.jacobiSvd().singularValues()(0);
  VectorXd z(n);
  const LanczosResult r = LargestEigenvalue(n, [&](const double* x, double* y) {
    cblas_dgemv(CblasColMajor, CblasNoTrans, Blas(n), Blas(n), 1.0, M.data(), Blas(n), x, 1, 0.0, z.data(), 1);
    cblas_dgemv(CblasColMajor, CblasTrans, Blas(n), Blas(n), 1.0, M.data(), Blas(n), z.data(), 1, 0.0, y, 1);
  });
  return std::sqrt(std::max(r.value, 0.0));
}

}  // namespace stabilis::certify::internal
