#include "stabilis/certify/internal/quasi_triangular.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace stabilis::certify::internal {

std::vector<Eigen::Index> QuasiTriangularBlockStarts(const Eigen::Ref<const Eigen::MatrixXd>& T) {
  std::vector<Eigen::Index> starts;
  const Eigen::Index n = T.rows();
  for (Eigen::Index k = 0; k < n;) {
    starts.push_back(k);
    k += (k + 1 < n && T(k + 1, k) != 0.0) ? 2 : 1;
  }
  starts.push_back(n);
  return starts;
}

Eigen::Index QuasiTriangularSplit(const Eigen::Ref<const Eigen::MatrixXd>& T) {
  Eigen::Index n1 = T.rows() / 2;
  if (T(n1, n1 - 1) != 0.0) ++n1;  // never split a 2×2 block
  return n1;
}

bool SolveSmallSystem(int m, double K[4][4], double f[4], double y[4]) {
  double kmax = 0.0;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) kmax = std::max(kmax, std::abs(K[i][j]));
  const double smin = std::max(std::numeric_limits<double>::epsilon() * kmax,
                               std::numeric_limits<double>::min());
  int col_perm[4] = {0, 1, 2, 3};
  bool perturbed = false;
  for (int k = 0; k < m; ++k) {
    int pr = k, pc = k;
    double best = -1.0;
    for (int i = k; i < m; ++i)
      for (int j = k; j < m; ++j)
        if (std::abs(K[i][j]) > best) best = std::abs(K[i][j]), pr = i, pc = j;
    if (pr != k) {
      for (int j = 0; j < m; ++j) std::swap(K[k][j], K[pr][j]);
      std::swap(f[k], f[pr]);
    }
    if (pc != k) {
      for (int i = 0; i < m; ++i) std::swap(K[i][k], K[i][pc]);
      std::swap(col_perm[k], col_perm[pc]);
    }
    if (std::abs(K[k][k]) < smin) {
      K[k][k] = smin;
      perturbed = true;
    }
    for (int i = k + 1; i < m; ++i) {
      const double l = K[i][k] / K[k][k];
      for (int j = k + 1; j < m; ++j) K[i][j] -= l * K[k][j];
      f[i] -= l * f[k];
    }
  }
  double z[4];
  for (int k = m - 1; k >= 0; --k) {
    double s = f[k];
    for (int j = k + 1; j < m; ++j) s -= K[k][j] * z[j];
    z[k] = s / K[k][k];
  }
  for (int k = 0; k < m; ++k) y[col_perm[k]] = z[k];
  return perturbed;
}

}  // namespace stabilis::certify::internal
