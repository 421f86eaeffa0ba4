#include "stabilis/design/internal/jordan_structure.hpp"

#include <algorithm>
#include <cassert>

namespace stabilis::design::internal {

JordanStructure MeasureJordanStructure(const Eigen::MatrixXd& M, std::complex<double> lambda,
                                       int algebraic_multiplicity, double tolerance) {
  assert(M.rows() == M.cols() && algebraic_multiplicity >= 1 && tolerance > 0);
  using Complex = std::complex<double>;
  const Eigen::Index n = M.rows();
  const Eigen::MatrixXcd N = M.cast<Complex>() - lambda * Eigen::MatrixXcd::Identity(n, n);
  const double norm_N = Eigen::JacobiSVD<Eigen::MatrixXcd>(N).singularValues()(0);
  auto nullity = [&](const Eigen::MatrixXcd& P, double threshold) {
    const Eigen::VectorXd sigma = Eigen::JacobiSVD<Eigen::MatrixXcd>(P).singularValues();
    return static_cast<int>((sigma.array() <= threshold).count());
  };
  const int mult = algebraic_multiplicity;
  JordanStructure out;
  out.geometric_multiplicity = nullity(N, tolerance);
  const int g = out.geometric_multiplicity;
  // The cases the first rank settles: all blocks 1×1, a single block, or one 2×2 block.
  if (g == mult) {
    out.block_sizes.assign(static_cast<std::size_t>(mult), 1);
    return out;
  }
  if (g < 1 || g > mult) return out;  // the rank contradicts the multiplicity: undetermined
  if (g == 1) {
    out.block_sizes = {mult};
    return out;
  }
  if (mult - g == 1) {
    out.block_sizes.assign(static_cast<std::size_t>(g), 1);
    out.block_sizes[0] = 2;
    return out;
  }
  // d_k for k = 1 … mult; blocks of size ≥ k: c_k = d_k − d_{k−1}, non-increasing, Σ c_k = mult.
  std::vector<int> d = {0, g};
  Eigen::MatrixXcd power = N;
  double threshold = tolerance;
  for (int k = 2; k <= mult && d.back() < mult; ++k) {
    power = power * N;
    threshold *= std::max(norm_N, 1e-300);
    d.push_back(nullity(power, threshold));
  }
  if (d.back() != mult) return out;
  std::vector<int> at_least;  // c_k
  for (std::size_t k = 1; k < d.size(); ++k) {
    const int c = d[k] - d[k - 1];
    if (c < 0 || (!at_least.empty() && c > at_least.back())) return out;
    at_least.push_back(c);
  }
  at_least.push_back(0);
  for (std::size_t k = 0; k + 1 < at_least.size(); ++k) {
    const int exactly = at_least[k] - at_least[k + 1];  // blocks of size k + 1
    out.block_sizes.insert(out.block_sizes.end(), static_cast<std::size_t>(exactly),
                           static_cast<int>(k + 1));
  }
  std::sort(out.block_sizes.rbegin(), out.block_sizes.rend());
  return out;
}

}  // namespace stabilis::design::internal
