#include "stabilis/certify/kronecker_lyapunov.hpp"
#include "stabilis/linalg/dense.hpp"

#include <fmt/format.h>
#include <suitesparse/umfpack.h>

#include <cmath>
#include <limits>
#include <vector>

#include "stabilis/certify/internal/lyapunov_balancing.hpp"
#include "stabilis/certify/internal/lyapunov_common.hpp"
#include "stabilis/certify/internal/symmetric_lanczos.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::certify {
namespace {

using Eigen::Index;
using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

// Owns UMFPACK's symbolic and numeric objects.
class UmfpackLu {
 public:
  explicit UmfpackLu(const SparseMatrix& K) : K_(K) {
    umfpack_di_defaults(control_);
    double info[UMFPACK_INFO];
    status_ = umfpack_di_symbolic(static_cast<int>(K_.rows()), static_cast<int>(K_.cols()), K_.outerIndexPtr(),
                                  K_.innerIndexPtr(), K_.valuePtr(), &symbolic_, control_, info);
    if (status_ != UMFPACK_OK) return;
    status_ = umfpack_di_numeric(K_.outerIndexPtr(), K_.innerIndexPtr(), K_.valuePtr(), symbolic_, &numeric_,
                                 control_, info);
  }
  ~UmfpackLu() {
    if (numeric_ != nullptr) umfpack_di_free_numeric(&numeric_);
    if (symbolic_ != nullptr) umfpack_di_free_symbolic(&symbolic_);
  }
  UmfpackLu(const UmfpackLu&) = delete;
  UmfpackLu& operator=(const UmfpackLu&) = delete;

  int status() const { return status_; }  // UMFPACK_OK, UMFPACK_WARNING_singular_matrix, or an error

  // x = K⁻¹ b (or K⁻ᵀ b), with UMFPACK's iterative refinement.
  int Solve(const double* b, double* x, bool transpose) {
    double info[UMFPACK_INFO];
    return umfpack_di_solve(transpose ? UMFPACK_At : UMFPACK_A, K_.outerIndexPtr(), K_.innerIndexPtr(),
                            K_.valuePtr(), x, b, numeric_, control_, info);
  }

 private:
  const SparseMatrix& K_;
  double control_[UMFPACK_CONTROL];
  void* symbolic_ = nullptr;
  void* numeric_ = nullptr;
  int status_ = UMFPACK_OK;
};

}  // namespace

bool KroneckerLyapunovOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& text) {
    if (error != nullptr) *error = text;
    return false;
  };
  if (max_unknowns < 1) return fail(fmt::format("max_unknowns = {} must be >= 1", max_unknowns));
  if (!(max_condition > 0.0)) return fail(fmt::format("max_condition = {} must be > 0", max_condition));
  if (!(max_scaled_residual > 0.0))
    return fail(fmt::format("max_scaled_residual = {} must be > 0", max_scaled_residual));
  return true;
}

Eigen::SparseMatrix<double> LyapunovKroneckerMatrix(const Eigen::SparseMatrix<double>& A_C, double psi) {
  const Index n = A_C.rows();
  // Row p = i + n j of K stands for entry (i, j) of A_CᵀR + RA_C + ψR:
  //   (A_CᵀR)_ij = Σ_k A_ki R_kj   → K(p, k + n j) += A_ki
  //   (RA_C)_ij  = Σ_l R_il A_lj   → K(p, i + n l) += A_lj
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<std::size_t>(2 * n * A_C.nonZeros() + n * n));
  for (Index col = 0; col < A_C.outerSize(); ++col) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(A_C, col); it; ++it) {
      const Index r = it.row(), c = it.col();  // value A_rc
      for (Index j = 0; j < n; ++j) triplets.emplace_back(c + n * j, r + n * j, it.value());  // k = r, i = c
      for (Index i = 0; i < n; ++i) triplets.emplace_back(i + n * c, i + n * r, it.value());  // l = r, j = c
    }
  }
  if (psi != 0.0)
    for (Index p = 0; p < n * n; ++p) triplets.emplace_back(p, p, psi);
  Eigen::SparseMatrix<double> K(n * n, n * n);
  K.setFromTriplets(triplets.begin(), triplets.end());
  K.makeCompressed();
  return K;
}

LyapunovSolution SolveShiftedLyapunovKronecker(const Eigen::MatrixXd& A_C, const Eigen::MatrixXd& S, double psi,
                                               const KroneckerLyapunovOptions& options) {
  internal::CheckLyapunovInput("SolveShiftedLyapunovKronecker", A_C, S, psi);
  return SolveShiftedLyapunovKronecker(Eigen::SparseMatrix<double>(A_C.sparseView(0.0, 0.0)), S, psi, options);
}

LyapunovSolution SolveShiftedLyapunovKronecker(const Eigen::SparseMatrix<double>& A_C,
                                               const Eigen::MatrixXd& S_given, double psi,
                                               const KroneckerLyapunovOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw PreconditionError("SolveShiftedLyapunovKronecker: invalid options: " + error);
  const Eigen::MatrixXd A_dense(A_C);
  LyapunovSolution solution;
  solution.s_asymmetry = internal::CheckLyapunovInput("SolveShiftedLyapunovKronecker", A_dense, S_given, psi);
  const Eigen::MatrixXd S = 0.5 * (S_given + S_given.transpose());
  const Index n = A_C.rows();
  solution.method_used = LyapunovMethod::kAuto;
  if (n * n > options.max_unknowns) {
    solution.status = LyapunovSolution::Status::kFailed;
    solution.message = fmt::format("n^2 = {} unknowns exceed KroneckerLyapunovOptions::max_unknowns = {}", n * n,
                                   options.max_unknowns);
    return solution;
  }

  // Eigenvalues of the balanced matrix (dgebal, exact similarity): Eigen's solver does not balance,
  // and a graded A_C would otherwise be called unstable (the same decision as the Schur solver).
  const internal::LyapunovBalancing balancing(A_dense, /*scale=*/true);
  Eigen::EigenSolver<Eigen::MatrixXd> eigen(balancing.balanced_A(), /*computeEigenvectors=*/false);
  if (eigen.info() != Eigen::Success) {
    solution.status = LyapunovSolution::Status::kFailed;
    solution.message = "the eigenvalue iteration for the existence check did not converge";
    return solution;
  }
  const double tolerance = static_cast<double>(n) * std::numeric_limits<double>::epsilon() / 2.0 *
                           balancing.balanced_A().norm();
  if (!internal::CheckExistence(eigen.eigenvalues().real(), psi, tolerance, &solution)) return solution;

  const SparseMatrix K = LyapunovKroneckerMatrix(A_C, psi);
  UmfpackLu lu(K);
  if (lu.status() != UMFPACK_OK) {
    solution.status = LyapunovSolution::Status::kFailed;
    solution.message = fmt::format("UMFPACK factorization failed (status {})", lu.status());
    return solution;
  }
  const Eigen::VectorXd b = -Eigen::Map<const Eigen::VectorXd>(S.data(), n * n);
  Eigen::VectorXd x(n * n);
  const int solve_status = lu.Solve(b.data(), x.data(), false);
  if (solve_status != UMFPACK_OK) {
    solution.status = LyapunovSolution::Status::kFailed;
    solution.message = fmt::format("UMFPACK solve failed (status {})", solve_status);
    return solution;
  }
  const Eigen::Map<const Eigen::MatrixXd> R(x.data(), n, n);
  solution.R = 0.5 * (R + R.transpose());

  if (options.estimate_sep) {  // sep₂ = 1 / λ_max(H), H = Ω⁻¹(−I) (Hewer & Kenney; see lyapunov.hpp)
    const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(n, n);
    const Eigen::VectorXd minus_identity = -Eigen::Map<const Eigen::VectorXd>(identity.data(), n * n);
    Eigen::VectorXd h(n * n);
    if (lu.Solve(minus_identity.data(), h.data(), false) == UMFPACK_OK) {
      const Eigen::Map<const Eigen::MatrixXd> H(h.data(), n, n);
      const double h_norm = internal::LargestEigenvalueOfUpper(0.5 * (H + H.transpose()));
      const Eigen::MatrixXd A_shifted = A_dense + 0.5 * psi * Eigen::MatrixXd::Identity(n, n);
      solution.sep_estimate = h_norm > 0.0 && std::isfinite(h_norm) ? 1.0 / h_norm : 0.0;
      solution.condition_estimate = 2.0 * internal::SpectralNorm(A_shifted) * h_norm;
    }
  }
  internal::FinishSolution(A_dense, S, psi, /*perturbed=*/false, options.max_condition, options.max_scaled_residual,
                           &solution);
  return solution;
}

}  // namespace stabilis::certify
