#include "stabilis/design/pole_placement.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <complex>
#include <exception>
#include <functional>
#include <limits>
#include <sstream>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "stabilis/design/internal/eigenvector_iteration.hpp"
#include "stabilis/design/internal/jordan_structure.hpp"
#include "stabilis/design/internal/schur_placement.hpp"
#include "stabilis/design/internal/uncontrollable_modes.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::design {
namespace {

using Complex = std::complex<double>;
using internal::AdmissibleSubspaces;
constexpr double kEps = std::numeric_limits<double>::epsilon();

// From this order the starts of the eigenvector iteration run on threads of their own: each costs
// O(n⁴) per sweep, while a thread costs tens of µs to start (n = 50, m = 10: 3 starts, 326 -> 209 ms on
// 2 cores).
constexpr int kParallelStartsMinN = 16;

// run(0), …, run(starts − 1): on up to `starts` threads for large n, in turn otherwise. The first
// exception thrown by a run is rethrown after all have finished.
void RunStarts(int starts, int n, const std::function<void(int)>& run) {
  const unsigned cores = std::thread::hardware_concurrency();
  if (starts == 1 || n < kParallelStartsMinN || cores < 2) {
    for (int start = 0; start < starts; ++start) run(start);
    return;
  }
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(starts));
  auto guarded = [&](int start) {
    try {
      run(start);
    } catch (...) {
      errors[static_cast<std::size_t>(start)] = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  int serial_from = starts;  // the starts no thread could be made for run here, after the first
  for (int start = 1; start < starts; ++start) {
    try {
      pool.emplace_back(guarded, start);
    } catch (const std::system_error&) {
      serial_from = start;
      break;
    }
  }
  guarded(0);
  for (int start = serial_from; start < starts; ++start) guarded(start);
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

std::string FormatPole(Complex p) {
  std::ostringstream out;
  out.precision(10);
  out << p.real();
  if (p.imag() != 0.0) out << (p.imag() > 0 ? "+" : "-") << std::abs(p.imag()) << "i";
  return out.str();
}

[[noreturn]] void FailPlacePoles(const std::string& what) {
  throw PreconditionError("PlacePoles: " + what);
}

// The requested spectrum split into real poles (ascending) and one representative λ with
// Im λ > 0 per conjugate pair (lexicographic), the column order of X.
struct SortedPoles {
  std::vector<double> real;
  std::vector<Complex> pairs;
};

SortedPoles SortPoles(const Eigen::VectorXcd& poles) {
  SortedPoles sorted;
  std::vector<Complex> upper, lower;
  for (const Complex& p : poles) {
    if (std::abs(p.imag()) <= 4 * kEps * std::abs(p)) {
      sorted.real.push_back(p.real());
    } else {
      (p.imag() > 0 ? upper : lower).push_back(p);
    }
  }
  std::vector<bool> used(lower.size(), false);
  for (const Complex& p : upper) {
    bool found = false;
    for (std::size_t k = 0; k < lower.size() && !found; ++k) {
      if (!used[k] && std::abs(p - std::conj(lower[k])) <= 8 * kEps * std::abs(p)) {
        used[k] = found = true;
        sorted.pairs.push_back(0.5 * (p + std::conj(lower[k])));  // exactly conjugate pair
      }
    }
    if (!found)
      FailPlacePoles("pole " + FormatPole(p) + " has no complex conjugate among the requested poles");
  }
  for (std::size_t k = 0; k < lower.size(); ++k) {
    if (!used[k])
      FailPlacePoles("pole " + FormatPole(lower[k]) + " has no complex conjugate among the requested poles");
  }
  std::sort(sorted.real.begin(), sorted.real.end());
  std::sort(sorted.pairs.begin(), sorted.pairs.end(), [](Complex a, Complex b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  });
  return sorted;
}

// A pole repeated more than rank B times has no independent eigenvectors (S_j has dim r): the
// eigenvector method cannot place it. Returns why (for `fallback_reason`), empty if none is.
std::string ExcessMultiplicity(const SortedPoles& sorted, int rank_B) {
  std::string reason;
  auto check = [&](const auto& values) {
    for (std::size_t k = 0; k < values.size() && reason.empty();) {
      std::size_t end = k;
      while (end < values.size() && values[end] == values[k]) ++end;
      if (static_cast<int>(end - k) > rank_B) {
        reason = "pole " + FormatPole(Complex(values[k])) + " is requested " +
                 std::to_string(end - k) + " times but rank(B) = " + std::to_string(rank_B) +
                 ": no diagonalisable closed loop has it, so A - B K gets a Jordan block there";
      }
      k = end;
    }
  };
  check(sorted.real);
  check(sorted.pairs);
  return reason;
}

// Coefficients of the monic polynomial with the given roots, highest power first (c_0 = 1).
Eigen::VectorXcd MonicPolynomial(const Eigen::VectorXcd& roots) {
  Eigen::VectorXcd c = Eigen::VectorXcd::Zero(roots.size() + 1);
  c(0) = 1.0;
  for (Eigen::Index k = 0; k < roots.size(); ++k) {
    for (Eigen::Index j = k + 1; j >= 1; --j) c(j) -= roots(k) * c(j - 1);
  }
  return c;
}

// Every uncontrollable mode must be matched by a distinct requested pole.
void CheckUncontrollableModes(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                              const Eigen::VectorXcd& poles, const PolePlacementOptions& options) {
  const Eigen::VectorXcd modes = internal::UncontrollableModes(A, B, options.rank_tolerance);
  if (modes.size() == 0) return;
  std::vector<bool> used(poles.size(), false);
  std::vector<Complex> unmatched;
  for (const Complex& mu : modes) {
    const double tolerance = options.mode_match_tolerance * std::max(std::abs(mu), A.norm());
    Eigen::Index best = -1;
    for (Eigen::Index k = 0; k < poles.size(); ++k) {
      if (used[k] || std::abs(poles(k) - mu) > tolerance) continue;
      if (best < 0 || std::abs(poles(k) - mu) < std::abs(poles(best) - mu)) best = k;
    }
    if (best < 0) {
      unmatched.push_back(mu);
    } else {
      used[best] = true;
    }
  }
  if (unmatched.empty()) return;
  std::string list;
  for (const Complex& mu : unmatched) list += (list.empty() ? "" : ", ") + FormatPole(mu);
  throw UncontrollableModeError("PlacePoles: (A, B) is not controllable: the uncontrollable mode" +
                                    std::string(unmatched.size() > 1 ? "s " : " ") + list +
                                    (unmatched.size() > 1 ? " are" : " is") +
                                    " not moved by any feedback and not among the requested poles",
                                Eigen::Map<const Eigen::VectorXcd>(
                                    unmatched.data(), static_cast<Eigen::Index>(unmatched.size())));
}

// Orthonormal basis of null(M) for M = U₁ᵀ(A − λI): the trailing columns of the Q factor of
// a rank-revealing QR of Mᴴ (range(Mᴴ) is spanned by its leading rank columns).
template <typename Matrix>
Matrix NullSpace(const Matrix& M_adjoint, double rank_tolerance) {
  const Eigen::Index n = M_adjoint.rows();
  if (M_adjoint.cols() == 0) return Matrix::Identity(n, n);
  Eigen::ColPivHouseholderQR<Matrix> qr(M_adjoint);
  qr.setThreshold(rank_tolerance);
  const Eigen::Index rank = qr.rank();
  const Matrix Q = qr.householderQ();
  return Q.rightCols(n - rank);
}

// Greedy one-to-one matching of `achieved` to `requested`: repeatedly pair the globally
// closest remaining couple. O(n³), fine for the sizes pole placement is used at.
Eigen::VectorXcd PairAchievedWithRequested(const Eigen::VectorXcd& requested, const Eigen::VectorXcd& achieved) {
  const Eigen::Index n = requested.size();
  Eigen::VectorXcd matched(n);
  std::vector<bool> req_used(n, false), ach_used(n, false);
  for (Eigen::Index step = 0; step < n; ++step) {
    double best = std::numeric_limits<double>::infinity();
    Eigen::Index bi = -1, bj = -1;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (req_used[i]) continue;
      for (Eigen::Index j = 0; j < n; ++j) {
        if (ach_used[j]) continue;
        const double d = std::abs(requested(i) - achieved(j));
        if (bi < 0 || d < best) {
          best = d;
          bi = i;
          bj = j;
        }
      }
    }
    req_used[bi] = ach_used[bj] = true;
    matched(bi) = achieved(bj);
  }
  return matched;
}

// Complex eigenvector matrix with unit columns from the real storage (x, x̄ for each pair).
Eigen::MatrixXcd ComplexEigenvectors(const Eigen::MatrixXd& X, int num_real) {
  const Eigen::Index n = X.rows();
  Eigen::MatrixXcd V(n, n);
  for (int j = 0; j < num_real; ++j) V.col(j) = X.col(j).normalized().cast<Complex>();
  for (Eigen::Index c = num_real; c < n; c += 2) {
    const Eigen::VectorXcd x =
        (X.col(c).cast<Complex>() + Complex(0, 1) * X.col(c + 1).cast<Complex>()).normalized();
    V.col(c) = x;
    V.col(c + 1) = x.conjugate();
  }
  return V;
}

void CheckInputs(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::VectorXcd& poles,
                 const PolePlacementOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) FailPlacePoles("invalid options: " + error);
  if (A.rows() == 0 || A.rows() != A.cols()) {
    FailPlacePoles("A must be square and non-empty, got " + std::to_string(A.rows()) + "x" +
         std::to_string(A.cols()));
  }
  const Eigen::Index n = A.rows();
  if (B.rows() != n || B.cols() == 0) {
    FailPlacePoles("B must be " + std::to_string(n) + "xm with m >= 1, got " + std::to_string(B.rows()) +
         "x" + std::to_string(B.cols()));
  }
  if (poles.size() != n) {
    FailPlacePoles(std::to_string(n) + " poles expected (one per state), got " +
         std::to_string(poles.size()));
  }
  if (!A.allFinite()) FailPlacePoles("A has a non-finite entry");
  if (!B.allFinite()) FailPlacePoles("B has a non-finite entry");
  if (!poles.allFinite()) FailPlacePoles("a requested pole is not finite");
}

}  // namespace

const char* ToString(PlacementPath path) {
  switch (path) {
    case PlacementPath::kEigenvectors:
      return "eigenvectors";
    case PlacementPath::kSchur:
      return "schur";
  }
  return "unknown";
}

bool StringToPlacementPath(const std::string& text, PlacementPath* out) {
  for (PlacementPath p : {PlacementPath::kEigenvectors, PlacementPath::kSchur}) {
    if (text == ToString(p)) {
      *out = p;
      return true;
    }
  }
  return false;
}

const char* ToString(PolePlacementMethod method) {
  switch (method) {
    case PolePlacementMethod::kTitsYang:
      return "tits_yang";
    case PolePlacementMethod::kKnv0:
      return "knv0";
  }
  return "unknown";
}

bool StringToPolePlacementMethod(const std::string& text, PolePlacementMethod* method) {
  std::string lower(text);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (lower == "tits_yang" || lower == "yt" || lower == "ty") {
    *method = PolePlacementMethod::kTitsYang;
    return true;
  }
  if (lower == "knv0") {
    *method = PolePlacementMethod::kKnv0;
    return true;
  }
  return false;
}

bool PolePlacementOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (method != PolePlacementMethod::kTitsYang && method != PolePlacementMethod::kKnv0) {
    return fail("method: unknown value " + std::to_string(static_cast<int>(method)));
  }
  if (max_iterations < 0)
    return fail("max_iterations = " + std::to_string(max_iterations) + " must be >= 0");
  if (!(tolerance >= 0.0 && tolerance < 1.0)) {
    return fail("tolerance = " + std::to_string(tolerance) + " must be in [0, 1)");
  }
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0)) {
    return fail("rank_tolerance = " + std::to_string(rank_tolerance) + " must be in (0, 1)");
  }
  if (num_starts < 1) return fail("num_starts = " + std::to_string(num_starts) + " must be >= 1");
  if (!(mode_match_tolerance > 0.0 && std::isfinite(mode_match_tolerance))) {
    return fail("mode_match_tolerance = " + std::to_string(mode_match_tolerance) +
                " must be positive and finite");
  }
  return true;
}

std::string PolePlacementResult::BriefReport() const {
  std::ostringstream out;
  out.precision(4);
  out << "PlacePoles: " << message << "; kappa(X) = " << eigenvector_condition
      << ", |det X| = " << abs_det_X << " (start " << initial_abs_det_X
      << "), max relative pole error = " << max_relative_pole_error;
  if (!success) return out.str();
  out << ", char poly error = " << char_poly_relative_error;
  for (const RepeatedPoleStructure& p : repeated_poles) {
    out << "; pole " << FormatPole(p.pole) << (p.pole.imag() != 0 ? " (and conjugate)" : "") << " x"
        << p.algebraic_multiplicity << ": " << p.geometric_multiplicity << " Jordan block"
        << (p.geometric_multiplicity == 1 ? "" : "s");
    if (!p.jordan_block_sizes.empty()) {
      out << " of size";
      for (int size : p.jordan_block_sizes) out << " " << size;
    }
  }
  return out.str();
}

PolePlacementResult PlacePoles(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                               const Eigen::VectorXcd& poles, const PolePlacementOptions& options) {
  CheckInputs(A, B, poles, options);
  const int n = static_cast<int>(A.rows());
  const int m = static_cast<int>(B.cols());
  const SortedPoles sorted = SortPoles(poles);

  // Step 1: B P = Q R, so B = U₀ Z with Z = R₁ Pᵀ (r×m, full row rank).
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr_B(B);
  qr_B.setThreshold(options.rank_tolerance);
  const int r = static_cast<int>(qr_B.rank());
  if (r == 0) FailPlacePoles("B has rank 0: no pole can be moved");
  CheckUncontrollableModes(A, B, poles, options);

  PolePlacementResult result;
  result.requested = poles;
  for (const Complex& p : poles) {
    if (p.real() >= 0.0) result.unstable_requested.push_back(p);
  }
  result.fallback_reason = ExcessMultiplicity(sorted, r);
  bool placed = false;  // K set by the eigenvector method
  Eigen::MatrixXd X;
  internal::EigenvectorIterationSummary summary;
  int num_real = static_cast<int>(sorted.real.size());

  if (result.fallback_reason.empty()) {
    const Eigen::MatrixXd Q_B = qr_B.householderQ();
    const Eigen::MatrixXd U0 = Q_B.leftCols(r), U1 = Q_B.rightCols(n - r);
    const Eigen::MatrixXd R1 = qr_B.matrixQR().topRows(r).triangularView<Eigen::Upper>();
    const Eigen::MatrixXd Z = R1 * qr_B.colsPermutation().transpose();

    // Step 2: admissible subspaces S_j = null(U₁ᵀ(A − λ_j I)).
    AdmissibleSubspaces subspaces;
    subspaces.real_poles = sorted.real;
    subspaces.pair_poles = sorted.pairs;
    num_real = subspaces.num_real();
    for (double lambda : sorted.real) {
      const Eigen::MatrixXd M_t = (A - lambda * Eigen::MatrixXd::Identity(n, n)).transpose() * U1;
      subspaces.real_bases.push_back(NullSpace<Eigen::MatrixXd>(M_t, options.rank_tolerance));
    }
    for (Complex lambda : sorted.pairs) {
      const Eigen::MatrixXcd M_h =
          (A.cast<Complex>() - lambda * Eigen::MatrixXcd::Identity(n, n)).adjoint() *
          U1.cast<Complex>();
      subspaces.pair_bases.push_back(NullSpace<Eigen::MatrixXcd>(M_h, options.rank_tolerance));
    }

    // Step 3: the eigenvectors.
    bool singular = false;
    const internal::UpdateRule rule = options.method == PolePlacementMethod::kTitsYang
                                          ? internal::UpdateRule::kRankTwo
                                          : internal::UpdateRule::kRankOne;
    if (r == n) {
      // A_C = Λ_ℝ itself is reachable (U₁ is empty): X = I, which is optimal (unitary).
      X = Eigen::MatrixXd::Identity(n, n);
      result.converged = true;
      result.message = "rank(B) = n: A - B K is set to the block-diagonal pole matrix, X = I";
    } else {
      // Rank B = 1 fixes every eigenvector (S_j is a line): one start, no sweeps.
      const int sweeps = r == 1 ? 0 : options.max_iterations;
      const int starts = r == 1 ? 1 : options.num_starts;
      std::vector<Eigen::MatrixXd> tries(static_cast<std::size_t>(starts));
      std::vector<internal::EigenvectorIterationSummary> outcomes(tries.size());
      RunStarts(starts, n, [&](int start) {
        const auto k = static_cast<std::size_t>(start);
        tries[k] = internal::InitialEigenvectors(subspaces, n, static_cast<unsigned>(start));
        outcomes[k] = internal::ImproveEigenvectors(subspaces, rule, sweeps, options.tolerance, &tries[k]);
      });
      // The pick reads the starts in order, so it does not depend on which thread finished first.
      singular = true;
      for (std::size_t k = 0; k < tries.size(); ++k) {
        const internal::EigenvectorIterationSummary& s = outcomes[k];
        if (s.singular || (!singular && s.final_log_abs_det <= summary.final_log_abs_det)) continue;
        singular = false;
        summary = s;
        X = std::move(tries[k]);
      }
      result.iterations = summary.sweeps;
      if (singular) {
        result.fallback_reason =
            "the eigenvector matrix is numerically singular: the poles cannot be placed robustly";
      } else if (r == 1) {
        result.converged = true;
        result.message =
            "rank(B) = 1: the eigenvectors are fixed by the poles, nothing to optimise";
      } else {
        result.converged = summary.converged;
        std::ostringstream msg;
        msg.precision(3);
        msg << ToString(options.method) << ", best of " << starts << " start"
            << (starts == 1 ? "" : "s") << ": " << summary.sweeps << " sweep"
            << (summary.sweeps == 1 ? "" : "s")
            << (summary.converged ? ", converged" : ", not converged")
            << " (last relative change of |det X| " << summary.last_relative_change
            << ", tolerance " << options.tolerance << ")";
        result.message = msg.str();
      }
    }

    // Step 4: K = Z⁺ U₀ᵀ (A − X Λ_ℝ X⁻¹), all real.
    if (!singular) {
      Eigen::MatrixXd Lambda = Eigen::MatrixXd::Zero(n, n);
      for (int j = 0; j < num_real; ++j) Lambda(j, j) = sorted.real[j];
      for (int k = 0; k < subspaces.num_pairs(); ++k) {
        const int c = num_real + 2 * k;
        const double a = sorted.pairs[k].real(), b = sorted.pairs[k].imag();
        Lambda(c, c) = a;
        Lambda(c, c + 1) = b;
        Lambda(c + 1, c) = -b;
        Lambda(c + 1, c + 1) = a;
      }
      // M = X Λ X⁻¹ as Mᵀ = X⁻ᵀ (X Λ)ᵀ.
      const Eigen::MatrixXd M = Eigen::PartialPivLU<Eigen::MatrixXd>(X.transpose())
                                    .solve((X * Lambda).transpose())
                                    .transpose();
      const Eigen::MatrixXd rhs = U0.transpose() * (A - M);
      result.K = r == m ? Eigen::MatrixXd(Z.partialPivLu().solve(rhs))
                        : Eigen::MatrixXd(Z.completeOrthogonalDecomposition().solve(rhs));
      placed = result.K.allFinite();
      if (!placed) result.fallback_reason = "the eigenvector method produced a non-finite gain";
    }
  }

  if (!placed) {
    // The Schur-method fallback (file comment): no eigenvectors needed.
    const internal::SchurPlacement schur =
        internal::SchurPlacePoles(A, B, sorted.real, sorted.pairs, options.rank_tolerance);
    result.path = PlacementPath::kSchur;
    result.iterations = 0;
    if (!schur.success) {
      result.success = false;
      result.converged = false;
      result.message =
          "pole placement failed: " + result.fallback_reason + "; Schur method: " + schur.message;
      result.K = Eigen::MatrixXd::Constant(m, n, std::numeric_limits<double>::quiet_NaN());
      result.achieved =
          Eigen::VectorXcd::Constant(n, Complex(std::numeric_limits<double>::quiet_NaN(), 0));
      result.max_relative_pole_error = std::numeric_limits<double>::infinity();
      result.char_poly_relative_error = std::numeric_limits<double>::infinity();
      result.eigenvector_condition = std::numeric_limits<double>::infinity();
      return result;
    }
    result.K = schur.K;
    result.converged = true;  // nothing iterative
    result.message = schur.message + " (fallback: " + result.fallback_reason + ")";
  }
  result.success = true;

  // Report: achieved poles and the conditioning of the unit-column eigenvector matrix.
  const Eigen::MatrixXd A_C = A - B * result.K;
  const bool schur_path = result.path == PlacementPath::kSchur;
  Eigen::EigenSolver<Eigen::MatrixXd> eig(A_C, /*computeEigenvectors=*/schur_path);
  result.achieved = PairAchievedWithRequested(poles, eig.eigenvalues());
  const double pole_scale = poles.cwiseAbs().maxCoeff();
  for (Eigen::Index k = 0; k < n; ++k) {
    const double denominator = std::max(std::abs(poles(k)), std::sqrt(kEps) * pole_scale);
    const double error = std::abs(result.achieved(k) - poles(k));
    result.max_relative_pole_error =
        std::max(result.max_relative_pole_error, denominator > 0 ? error / denominator : error);
  }
  const Eigen::VectorXcd c_requested = MonicPolynomial(poles);
  const Eigen::VectorXcd c_achieved = MonicPolynomial(eig.eigenvalues());
  result.char_poly_relative_error =
      (c_achieved - c_requested).cwiseAbs().maxCoeff() / c_requested.cwiseAbs().maxCoeff();

  // Jordan structure at every repeated pole (sorted order, Im ≥ 0 representatives).
  std::vector<std::pair<Complex, int>> groups;
  auto group = [&groups](const auto& values) {
    for (std::size_t k = 0; k < values.size();) {
      std::size_t end = k;
      while (end < values.size() && values[end] == values[k]) ++end;
      if (end - k > 1) groups.emplace_back(Complex(values[k]), static_cast<int>(end - k));
      k = end;
    }
  };
  group(sorted.real);
  group(sorted.pairs);
  if (!groups.empty()) {
    result.jordan_rank_tolerance = std::sqrt(kEps) * (A.norm() + B.norm() * result.K.norm());
    for (const auto& [lambda, multiplicity] : groups) {
      const internal::JordanStructure j =
          internal::MeasureJordanStructure(A_C, lambda, multiplicity, result.jordan_rank_tolerance);
      RepeatedPoleStructure entry;
      entry.pole = lambda;
      entry.algebraic_multiplicity = multiplicity;
      entry.geometric_multiplicity = j.geometric_multiplicity;
      entry.jordan_block_sizes = j.block_sizes;
      result.defective = result.defective || j.geometric_multiplicity < multiplicity;
      result.repeated_poles.push_back(std::move(entry));
    }
  }

  if (schur_path) {
    if (result.defective) {
      result.eigenvector_condition = std::numeric_limits<double>::infinity();
      result.abs_det_X = 0.0;
    } else {
      Eigen::MatrixXcd V = eig.eigenvectors();
      V.colwise().normalize();
      const Eigen::VectorXd sigma = Eigen::JacobiSVD<Eigen::MatrixXcd>(V).singularValues();
      result.eigenvector_condition =
          sigma(n - 1) > 0 ? sigma(0) / sigma(n - 1) : std::numeric_limits<double>::infinity();
      result.abs_det_X = std::abs(V.partialPivLu().determinant());
    }
    result.initial_abs_det_X = result.abs_det_X;
    return result;
  }
  const Eigen::MatrixXcd V = ComplexEigenvectors(X, num_real);
  const Eigen::VectorXd sigma = Eigen::JacobiSVD<Eigen::MatrixXcd>(V).singularValues();
  result.eigenvector_condition = sigma(0) / sigma(n - 1);
  result.abs_det_X = std::abs(V.partialPivLu().determinant());
  if (r == n || r == 1) {
    result.initial_abs_det_X = result.abs_det_X;
  } else {
    // V = X T with a constant T (x ↦ x, x̄ per pair; every column of X is kept at unit
    // length, or unit complex length for a pair), so |det V| scales exactly as |det X|.
    result.initial_abs_det_X =
        std::exp(summary.initial_log_abs_det - summary.final_log_abs_det) * result.abs_det_X;
  }
  return result;
}

}  // namespace stabilis::design
