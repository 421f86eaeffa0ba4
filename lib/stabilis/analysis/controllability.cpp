#include "stabilis/analysis/controllability.hpp"
#include "stabilis/linalg/dense.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <exception>
#include <limits>
#include <nlopt.hpp>
#include <string>
#include <utility>
#include <vector>

#include "stabilis/model/error.hpp"

// LAPACKE declares complex routines; make it use std::complex instead of C99 _Complex (lapack.h
// keeps these macros if they are defined before it is included).
#include <complex>
#define lapack_complex_float std::complex<float>
#define lapack_complex_double std::complex<double>
#include <lapacke.h>

namespace stabilis::analysis {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

[[noreturn]] void ThrowInput(const char* function, const std::string& message) {
  throw InputError(SourcePosition{}, std::string(function) + ": " + message);
}

// Checks the user data and the options; every public entry point calls it first.
void CheckInputs(const char* function, const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                 const ControllabilityOptions& options) {
  if (A.rows() == 0 || A.rows() != A.cols()) {
    ThrowInput(function, fmt::format("expected a non-empty square matrix A, found {}x{}", A.rows(), A.cols()));
  }
  if (B.rows() != A.rows() || B.cols() == 0) {
    ThrowInput(function, fmt::format("expected B with {} rows (as A) and at least one column, found {}x{}",
                                     A.rows(), B.rows(), B.cols()));
  }
  if (!A.allFinite()) ThrowInput(function, "A has a non-finite (NaN or Inf) entry");
  if (!B.allFinite()) ThrowInput(function, "B has a non-finite (NaN or Inf) entry");
  std::string error;
  if (!options.IsValid(&error)) ThrowInput(function, error);
}

// ‖[A B]‖_F, the scale of the staircase and PBH tests.
double PairNorm(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  return std::hypot(A.norm(), B.norm());
}

// Singular values of M, descending, with a full U. Jacobi SVD (QR-preconditioned for
// rectangular M): backward stable with high relative accuracy, fine for the sizes of plants.
struct BlockSvd {
  Eigen::MatrixXd U;
  Eigen::VectorXd sigma;
};
BlockSvd FullUSvd(const Eigen::MatrixXd& M) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(M, Eigen::ComputeFullU);
  return {svd.matrixU(), svd.singularValues()};
}

std::string JoinInts(const std::vector<int>& values) {
  std::string text = "[";
  for (std::size_t i = 0; i < values.size(); ++i) text += (i ? ", " : "") + std::to_string(values[i]);
  return text + "]";
}

// Local minimisation of σ_min([A − λI, B]) over λ = x + iy from `start`. For real (A, B) the
// function is symmetric in y, so y ≥ 0 is searched. Any minimiser has |λ| ≤ ‖A‖₂ + ‖B‖₂
// (σ_min ≥ |λ| − ‖A‖₂ and σ_min(λ_i) ≤ ‖B‖₂), which bounds the box.
struct RefineResult {
  double value;
  std::complex<double> lambda;
};
RefineResult RefineFrom(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, std::complex<double> start,
                        double start_value, double scale, const ControllabilityOptions& options) {
  struct Objective {
    const Eigen::MatrixXd* A;
    const Eigen::MatrixXd* B;
    double best_value;
    std::complex<double> best_lambda;
  } objective{&A, &B, start_value, start};

  auto function = [](const std::vector<double>& x, std::vector<double>& /*gradient*/, void* data) {
    auto* o = static_cast<Objective*>(data);
    const std::complex<double> lambda(x[0], x[1]);
    const double value = PbhSmallestSingularValue(*o->A, *o->B, lambda);
    if (value < o->best_value) {
      o->best_value = value;
      o->best_lambda = lambda;
    }
    return value;
  };

  // ‖A‖₂ + ‖B‖₂ ≤ ‖A‖_F + ‖B‖_F ≤ √2·‖[A B]‖_F = √2·scale.
  const double box = std::sqrt(2.0) * scale;
  nlopt::opt opt(nlopt::LN_SBPLX, 2);
  opt.set_lower_bounds({-box, 0.0});
  opt.set_upper_bounds({box, box});
  opt.set_min_objective(function, &objective);
  opt.set_maxeval(options.max_refine_evaluations);
  opt.set_xtol_abs(options.refine_relative_step * scale);
  opt.set_ftol_rel(1e-12);
  // Start with a step of the order of the value: σ_min is 1-Lipschitz in λ.
  const double step = std::max(start_value, options.refine_relative_step * scale * 1e3);
  opt.set_initial_step(std::min(step, 0.5 * box));
  std::vector<double> x = {std::clamp(start.real(), -box, box), std::clamp(std::abs(start.imag()), 0.0, box)};
  double value = start_value;
  try {
    opt.optimize(x, value);
  } catch (const std::exception&) {
    // roundoff_limited / forced stop: the best point seen so far is still an upper bound.
  }
  return {objective.best_value, objective.best_lambda};
}

}  // namespace

bool ControllabilityOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& message) {
    if (error != nullptr) *error = "ControllabilityOptions::" + message;
    return false;
  };
  if (!(rank_tolerance >= 0 && rank_tolerance < 1)) {
    return fail(fmt::format("rank_tolerance = {}: expected 0 <= value < 1 (0 = default)", rank_tolerance));
  }
  if (max_refine_starts < 1) {
    return fail(fmt::format("max_refine_starts = {}: expected >= 1", max_refine_starts));
  }
  if (max_refine_evaluations < 1) {
    return fail(fmt::format("max_refine_evaluations = {}: expected >= 1", max_refine_evaluations));
  }
  if (!(refine_relative_step > 0 && refine_relative_step < 1)) {
    return fail(fmt::format("refine_relative_step = {}: expected 0 < value < 1", refine_relative_step));
  }
  return true;
}

double PbhSmallestSingularValue(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, std::complex<double> lambda) {
  assert(A.rows() == A.cols() && B.rows() == A.rows());
  const Eigen::Index n = A.rows(), m = B.cols();
  const lapack_int rows = static_cast<lapack_int>(n), cols = static_cast<lapack_int>(n + m);
  // Singular values only, by LAPACK xGESVD (bidiagonalisation + QR, ≈ 4n²(n+m) flops, several
  // times faster than a Jacobi SVD at n ≳ 20); the real routine when λ is real. If LAPACK
  // reports no convergence, Eigen's Jacobi SVD (which always converges) answers instead.
  Eigen::VectorXd sigma(n), superb(std::max<Eigen::Index>(n, 2));
  // The matrix handed to LAPACK lives in a buffer with `slack` spare entries after it: OpenBLAS
  // 0.3.21's AVX zgemv_n kernels (Debian 12), reached from zgesvd, read past the end of the
  // matrix (up to a few KB; tests/hardening/openblas_zgesvd_overread.cpp reproduces it). Where
  // the block ends at an unmapped page that is a SEGV (ASan's allocator; a large malloc'd block
  // in a Release build), so the over-read must land in memory we own.
  const Eigen::Index slack = 512 + 4 * (n + m);
  if (lambda.imag() == 0) {
    std::vector<double> buffer(static_cast<size_t>(n * (n + m) + slack));
    Eigen::Map<Eigen::MatrixXd> M(buffer.data(), n, n + m);
    M.leftCols(n) = A;
    M.leftCols(n).diagonal().array() -= lambda.real();
    M.rightCols(m) = B;
    double unused = 0;
    if (LAPACKE_dgesvd(LAPACK_COL_MAJOR, 'N', 'N', rows, cols, M.data(), rows, sigma.data(), &unused, 1, &unused, 1,
                       superb.data()) == 0) {
      return sigma(n - 1);
    }
  } else {
    std::vector<std::complex<double>> buffer(static_cast<size_t>(n * (n + m) + slack));
    Eigen::Map<Eigen::MatrixXcd> M(buffer.data(), n, n + m);
    M.leftCols(n) = A.cast<std::complex<double>>();
    M.leftCols(n).diagonal().array() -= lambda;
    M.rightCols(m) = B.cast<std::complex<double>>();
    std::complex<double> unused = 0;
    if (LAPACKE_zgesvd(LAPACK_COL_MAJOR, 'N', 'N', rows, cols, M.data(), rows, sigma.data(), &unused, 1, &unused, 1,
                       superb.data()) == 0) {
      return sigma(n - 1);
    }
  }
  Eigen::MatrixXcd M(n, n + m);
  M.leftCols(n) = A.cast<std::complex<double>>();
  M.leftCols(n).diagonal().array() -= lambda;
  M.rightCols(m) = B.cast<std::complex<double>>();
  return Eigen::JacobiSVD<Eigen::MatrixXcd>(M).singularValues()(n - 1);
}

Eigen::MatrixXd ControllabilityMatrix(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  CheckInputs("ControllabilityMatrix", A, B, ControllabilityOptions{});
  const Eigen::Index n = A.rows(), m = B.cols();
  // Built block by block: A^{k}B = A·A^{k−1}B.
  Eigen::MatrixXd C(n, n * m);
  C.leftCols(m) = B;
  for (Eigen::Index k = 1; k < n; ++k) C.middleCols(k * m, m).noalias() = A * C.middleCols((k - 1) * m, m);
  return C;
}

KalmanRankTest KalmanRank(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const ControllabilityOptions& options) {
  CheckInputs("KalmanRank", A, B, options);
  const Eigen::Index n = A.rows(), m = B.cols();
  const Eigen::MatrixXd C = ControllabilityMatrix(A, B);

  KalmanRankTest test;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(C);
  test.singular_values = svd.singularValues();
  const double rho = options.rank_tolerance > 0 ? options.rank_tolerance
                                                : static_cast<double>(std::max(n, n * m)) * kEps;
  const double sigma_max = test.singular_values.size() > 0 ? test.singular_values(0) : 0.0;
  test.tolerance = rho * sigma_max;
  test.rank = static_cast<int>((test.singular_values.array() > test.tolerance).count());
  return test;
}

StaircaseForm ComputeStaircaseForm(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                   const ControllabilityOptions& options) {
  CheckInputs("ComputeStaircaseForm", A, B, options);
  const Eigen::Index n = A.rows(), m = B.cols();

  StaircaseForm form;
  const double rho = options.rank_tolerance > 0 ? options.rank_tolerance
                                                : static_cast<double>(std::max(n, m)) * kEps;
  form.tolerance = rho * PairNorm(A, B);
  form.Q = Eigen::MatrixXd::Identity(n, n);
  form.A_tilde = A;
  form.B_tilde = B;
  Eigen::MatrixXd& At = form.A_tilde;
  Eigen::MatrixXd& Bt = form.B_tilde;

  double discarded_squared = 0;
  double smallest_retained = std::numeric_limits<double>::infinity();
  double largest_discarded = 0;

  // Rows/columns [start, n) are not yet in the staircase. The block to compress lies in those
  // rows and in the columns of the previous block (for the first step: the columns of B).
  Eigen::Index start = 0;
  Eigen::Index previous_start = 0, previous_size = 0;
  while (start < n) {
    const Eigen::Index remaining = n - start;
    const Eigen::MatrixXd block =
        start == 0 ? Bt : At.block(start, previous_start, remaining, previous_size).eval();
    const BlockSvd svd = FullUSvd(block);
    Eigen::Index rank = 0;
    for (Eigen::Index i = 0; i < svd.sigma.size(); ++i) {
      const double s = svd.sigma(i);
      if (s > form.tolerance) {
        ++rank;
        smallest_retained = std::min(smallest_retained, s);
      } else {
        largest_discarded = std::max(largest_discarded, s);
        discarded_squared += s * s;
      }
    }

    // Q_j = diag(I_start, U): rotate rows and columns [start, n) so that Uᵀ·block = [Σ Vᵀ; 0].
    const Eigen::MatrixXd& U = svd.U;
    At.bottomRows(remaining) = (U.transpose() * At.bottomRows(remaining)).eval();
    At.rightCols(remaining) = (At.rightCols(remaining) * U).eval();
    Bt.bottomRows(remaining) = (U.transpose() * Bt.bottomRows(remaining)).eval();
    form.Q.rightCols(remaining) = (form.Q.rightCols(remaining) * U).eval();

    // Drop what lies below the rank: those entries are O(tol), counted in discarded_norm.
    if (start == 0) {
      Bt.bottomRows(remaining - rank).setZero();
    } else {
      At.block(start + rank, previous_start, remaining - rank, previous_size).setZero();
    }
    if (rank == 0) break;  // A_uc = At(start:, start:) is the uncontrollable part
    form.block_sizes.push_back(static_cast<int>(rank));
    previous_start = start;
    previous_size = rank;
    start += rank;
  }
  // Entries below the sub-diagonal blocks stay exactly zero: they were zeroed at an earlier
  // step and later steps only combine those zero rows with each other.
  form.controllable_dimension = static_cast<int>(start);
  form.discarded_norm = std::sqrt(discarded_squared);
  form.smallest_retained_singular_value = std::isfinite(smallest_retained) ? smallest_retained : 0.0;
  form.largest_discarded_singular_value = largest_discarded;

  // κ_i = #{ j : r_j ≥ i }, the conjugate partition of the (non-increasing) block sizes.
  const int r1 = form.block_sizes.empty() ? 0 : form.block_sizes.front();
  for (int i = 1; i <= r1; ++i) {
    form.controllability_indices.push_back(static_cast<int>(
        std::count_if(form.block_sizes.begin(), form.block_sizes.end(), [i](int r) { return r >= i; })));
  }

  if (start < n) {
    // The rotations leave rounding (like 1e-49 where A_uc is zero) in the uncontrollable block:
    // by the staircase's own rule an entry ≤ tol is zero, so make it exactly zero and account
    // for it in the backward error.
    auto A_uc = At.bottomRightCorner(n - start, n - start);
    for (Eigen::Index j = 0; j < A_uc.cols(); ++j) {
      for (Eigen::Index i = 0; i < A_uc.rows(); ++i) {
        if (std::abs(A_uc(i, j)) <= form.tolerance) {
          discarded_squared += A_uc(i, j) * A_uc(i, j);
          A_uc(i, j) = 0.0;
        }
      }
    }
    form.discarded_norm = std::sqrt(discarded_squared);
    form.uncontrollable_eigenvalues = ComputeSpectrum(A_uc).Eigenvalues();
    // −0 prints as "-0"; an exact zero is reported as +0.
    for (auto& z : form.uncontrollable_eigenvalues) z = {z.real() + 0.0, z.imag() + 0.0};
  } else {
    form.uncontrollable_eigenvalues.resize(0);
  }
  return form;
}

PbhMargin ComputePbhMargin(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const ControllabilityOptions& options) {
  CheckInputs("ComputePbhMargin", A, B, options);
  const Spectrum spectrum = ComputeSpectrum(A);
  PbhMargin pbh;
  pbh.eigenvalue_info = spectrum.info;
  pbh.margin = std::numeric_limits<double>::infinity();
  // Conjugate eigenvalues give the same σ_min for real (A, B): evaluate Im λ ≥ 0 only, and a
  // repeated eigenvalue (within roundoff of one already seen) once.
  const double duplicate = 8 * kEps * PairNorm(A, B);
  std::vector<std::pair<std::complex<double>, double>> values;
  for (const Mode& mode : spectrum.modes) {
    if (mode.eigenvalue.imag() < 0) continue;
    const bool seen = std::any_of(values.begin(), values.end(), [&](const auto& v) {
      return std::abs(v.first - mode.eigenvalue) <= duplicate;
    });
    if (seen) continue;
    const double value = PbhSmallestSingularValue(A, B, mode.eigenvalue);
    values.emplace_back(mode.eigenvalue, value);
    if (value < pbh.margin) {
      pbh.margin = value;
      pbh.worst_eigenvalue = mode.eigenvalue;
    }
  }
  if (values.empty()) {  // eig(A) failed completely: no eigenvalue to test
    pbh.margin = std::numeric_limits<double>::quiet_NaN();
    pbh.distance_estimate = pbh.margin;
    return pbh;
  }
  pbh.distance_estimate = pbh.margin;
  pbh.distance_minimizer = pbh.worst_eigenvalue;
  if (!options.refine_distance || pbh.margin == 0) return pbh;

  const double scale = PairNorm(A, B);
  pbh.refined = true;
  const std::size_t starts = std::min(values.size(), static_cast<std::size_t>(options.max_refine_starts));
  std::partial_sort(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(starts), values.end(),
                    [](const auto& a, const auto& b) { return a.second < b.second; });
  values.resize(starts);
  for (const auto& [lambda, value] : values) {
    const RefineResult result = RefineFrom(A, B, lambda, value, scale, options);
    if (result.value < pbh.distance_estimate) {
      pbh.distance_estimate = result.value;
      pbh.distance_minimizer = result.lambda;
    }
  }
  return pbh;
}

ControllabilityReport AnalyzeControllability(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                             const ControllabilityOptions& options) {
  CheckInputs("AnalyzeControllability", A, B, options);
  ControllabilityReport report;
  report.n = static_cast<int>(A.rows());
  report.m = static_cast<int>(B.cols());
  report.kalman = KalmanRank(A, B, options);
  report.staircase = ComputeStaircaseForm(A, B, options);
  report.pbh = ComputePbhMargin(A, B, options);
  report.controllable = report.staircase.controllable_dimension == report.n;
  report.tests_disagree = report.kalman.rank != report.staircase.controllable_dimension;
  // √u with u = ε/2 the unit roundoff.
  report.distance_threshold = std::sqrt(0.5 * kEps) * PairNorm(A, B);
  if (std::isfinite(report.pbh.distance_estimate)) {
    report.distance_to_uncontrollability = report.pbh.distance_estimate;
    report.distance_measure = DistanceMeasure::kPbhDistanceEstimate;
  } else {
    report.distance_to_uncontrollability = report.staircase.smallest_retained_singular_value;
    report.distance_measure = DistanceMeasure::kStaircaseSingularValue;
  }
  report.nearly_uncontrollable =
      report.controllable && report.distance_to_uncontrollability < report.distance_threshold;
  return report;
}

const char* ToString(DistanceMeasure measure) {
  switch (measure) {
    case DistanceMeasure::kPbhDistanceEstimate:
      return "pbh_distance_estimate";
    case DistanceMeasure::kStaircaseSingularValue:
      return "staircase_smallest_singular_value";
  }
  return "unknown";
}

std::string ControllabilityReport::Summary() const {
  const StaircaseForm& s = staircase;
  std::string text;
  text += fmt::format("controllable: {} ({} of {} states controllable, {} input{})\n", controllable ? "yes" : "NO",
                      s.controllable_dimension, n, m, m == 1 ? "" : "s");
  text += fmt::format(
      "staircase: block sizes {}, controllability indices {}, tolerance {:.3g}, "
      "smallest kept singular value {:.3g}, largest dropped {:.3g}\n",
      JoinInts(s.block_sizes), JoinInts(s.controllability_indices), s.tolerance, s.smallest_retained_singular_value,
      s.largest_discarded_singular_value);
  if (s.uncontrollable_eigenvalues.size() > 0) {
    std::string modes;
    for (Eigen::Index i = 0; i < s.uncontrollable_eigenvalues.size(); ++i) {
      modes += (i ? ", " : "") + EigenvalueToString(s.uncontrollable_eigenvalues(i));
    }
    text += "uncontrollable modes: " + modes + "\n";
  }
  const Eigen::VectorXd& sv = kalman.singular_values;
  const double ratio = sv.size() > 0 && sv(0) > 0 ? sv(sv.size() - 1) / sv(0) : 0.0;
  text += fmt::format(
      "Kalman rank of [B, AB, ..., A^(n-1)B]: {} of {}, tolerance {:.3g}, sigma_min/sigma_max "
      "{:.3g}\n",
      kalman.rank, n, kalman.tolerance, ratio);
  text += fmt::format("PBH margin: {:.6g} at eigenvalue {}", pbh.margin, EigenvalueToString(pbh.worst_eigenvalue));
  if (pbh.refined) {
    text += fmt::format("; distance to uncontrollability <= {:.6g} (local minimum at lambda = {})",
                        pbh.distance_estimate, EigenvalueToString(pbh.distance_minimizer));
  }
  text += "\n";
  if (tests_disagree) {
    text += fmt::format(
        "WARNING: the Kalman rank ({}) and the staircase ({}) disagree; the Kalman matrix is unreliable "
        "here (ill-conditioned powers of A). The verdict follows the backward-stable staircase.\n",
        kalman.rank, s.controllable_dimension);
  }
  if (nearly_uncontrollable) {
    text += fmt::format(
        "WARNING: controllable, but nearly uncontrollable: distance to uncontrollability {:.3g} "
        "({}) is below sqrt(u)*||[A B]||_F = {:.3g}; gains that move the weakly controllable "
        "modes will be large.\n",
        distance_to_uncontrollability,
        distance_measure == DistanceMeasure::kPbhDistanceEstimate
            ? "PBH estimate, an upper bound"
            : "staircase singular value, a proxy",
        distance_threshold);
  }
  if (pbh.eigenvalue_info != SpectrumInfo::kSuccess) {
    text += "WARNING: eig(A) did not converge (" + SpectrumInfoToString(pbh.eigenvalue_info) +
            "); the PBH margin covers the converged eigenvalues only.\n";
  }
  return text;
}

}  // namespace stabilis::analysis
