#include "stabilis/homotopy/kernel_direction.hpp"

#include <cassert>
#include <cmath>
#include <limits>

namespace stabilis::homotopy {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A with column k removed.
Eigen::MatrixXd WithoutColumn(const Eigen::MatrixXd& A, int k) {
  const int m = static_cast<int>(A.rows());
  Eigen::MatrixXd M(m, m);
  M.leftCols(k) = A.leftCols(k);
  M.rightCols(m - k) = A.rightCols(m - k);
  return M;
}

}  // namespace

const char* KernelStatusToString(KernelStatus status) {
  switch (status) {
    case KernelStatus::kOk:
      return "ok";
    case KernelStatus::kRankDeficient:
      return "rank_deficient";
    case KernelStatus::kNonFinite:
      return "non_finite";
  }
  return "unknown";
}

bool KernelOptions::IsValid(std::string* error) const {
  if (!(rank_tolerance >= 0 && rank_tolerance < 1)) {
    if (error)
      *error = "KernelOptions: rank_tolerance = " + std::to_string(rank_tolerance) +
               " must be in [0, 1)";
    return false;
  }
  return true;
}

Eigen::VectorXd SignedMaximalMinors(const Eigen::MatrixXd& A) {
  const int m = static_cast<int>(A.rows());
  assert(m >= 1 && A.cols() == m + 1);
  Eigen::VectorXd t(m + 1);
  for (int k = 0; k <= m; ++k) {
    const double minor = WithoutColumn(A, k).partialPivLu().determinant();
    t(k) = (k + m) % 2 == 0 ? minor : -minor;
  }
  return t;
}

KernelDirection ComputeKernelDirection(const Eigen::MatrixXd& A, const KernelOptions& options) {
  const int m = static_cast<int>(A.rows());
  assert(m >= 1 && A.cols() == m + 1);
  assert(options.IsValid(nullptr));
  KernelDirection d;
  d.tau = Eigen::VectorXd::Constant(m + 1, kNaN);
  d.t = d.tau;
  if (!A.allFinite()) {
    d.status = KernelStatus::kNonFinite;
    d.sigma_min = d.sigma_max = kNaN;
    return d;
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A);
  d.sigma_max = svd.singularValues()(0);
  d.sigma_min = svd.singularValues()(m - 1);
  const double scale = A.cwiseAbs().maxCoeff();
  if (scale == 0 || d.sigma_min <= options.rank_tolerance * d.sigma_max) {
    d.status = KernelStatus::kRankDeficient;
    return d;
  }
  d.t = SignedMaximalMinors(A / scale);
  const double norm = d.t.norm();
  if (!(norm > 0) || !std::isfinite(norm)) {
    d.status = KernelStatus::kRankDeficient;
    return d;
  }
  d.tau = d.t / norm;
  return d;
}

Eigen::VectorXd PseudoInverseTerm(const Eigen::MatrixXd& A, const Eigen::VectorXd& rhs) {
  assert(rhs.size() == A.rows());
  const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(A);
  return cod.solve(rhs);
}

HomotopyControlResult HomotopyControl(const Eigen::MatrixXd& A, const Eigen::VectorXd& B,
                                      const Eigen::VectorXd& v, double alpha,
                                      const KernelOptions& options) {
  assert(alpha > 0 && B.size() == A.rows() && v.size() == A.rows());
  HomotopyControlResult r;
  r.kernel = ComputeKernelDirection(A, options);
  r.status = r.kernel.status;
  if (r.status != KernelStatus::kOk) {
    r.control = Eigen::VectorXd::Constant(A.cols(), kNaN);
    r.particular = r.control;
    return r;
  }
  r.particular = PseudoInverseTerm(A, v - B);
  r.control = alpha * r.kernel.tau + r.particular;
  return r;
}

}  // namespace stabilis::homotopy
