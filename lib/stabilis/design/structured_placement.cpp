#include "stabilis/design/structured_placement.hpp"
#include "stabilis/linalg/dense.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <limits>
#include <numeric>
#include <optional>
#include <random>
#include <sstream>
#include <vector>

#include <ceres/ceres.h>

#include "stabilis/design/internal/min_cost_assignment.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::design {

namespace {

using Complex = std::complex<double>;
constexpr double kPi = 3.14159265358979323846;

[[noreturn]] void FailPlaceStructured(const std::string& message) {
  throw InputError(SourcePosition{}, "PlaceStructured: " + message);
}

std::string FormatNumber(double v) {
  std::ostringstream out;
  out.precision(6);
  out << v;
  return out.str();
}

// One block of residuals: a requested pole of multiplicity `multiplicity` at `centre`.
struct PoleCluster {
  Complex centre;
  int multiplicity = 1;
  Complex q_other;    // Q_c = Π_{i ∉ cluster} (c − λ_i)
  double scale = 1;   // s_c
  double radius = 0;  // DFT circle radius (multiplicity ≥ 2 only)
  bool complex_pair = false;  // Im c > 0: residuals are Re and Im; the conjugate is skipped
};

// Scaled residuals r(K) (see header) and their Jacobian with respect to the free entries.
class StructuredResidual {
 public:
  StructuredResidual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const GainMask& mask,
                     std::vector<PoleCluster> clusters)
      : A_(A), B_(B), mask_(mask), entries_(FreeEntries(mask)), clusters_(std::move(clusters)) {
    n_ = static_cast<int>(A.rows());
    for (const auto& c : clusters_) residual_count_ += c.multiplicity * (c.complex_pair ? 2 : 1);
  }

  int residual_count() const { return residual_count_; }
  int parameter_count() const { return static_cast<int>(entries_.size()); }

  // r (residual_count) and, if J != nullptr, J (residual_count × parameter_count).
  bool Evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* J) const {
    const Eigen::MatrixXd K = UnpackFree(x, mask_);
    const Eigen::MatrixXcd A_C = (A_ - B_ * K).cast<Complex>();
    const int p = parameter_count();
    r->resize(residual_count_);
    if (J != nullptr) J->resize(residual_count_, p);
    int row = 0;
    Eigen::VectorXcd grad(p);
    for (const auto& c : clusters_) {
      // Taylor coefficients a_0..a_{m-1} of p_K at c and their gradients.
      std::vector<Complex> a(c.multiplicity, Complex(0));
      std::vector<Eigen::VectorXcd> da(c.multiplicity, Eigen::VectorXcd::Zero(p));
      if (c.multiplicity == 1) {
        a[0] = DetAndGradient(c.centre, A_C, J != nullptr ? &grad : nullptr);
        if (J != nullptr) da[0] = grad;
      } else {
        const int N = n_ + 1;
        for (int l = 0; l < N; ++l) {
          const Complex w = std::polar(1.0, 2.0 * kPi * l / N);
          const Complex value = DetAndGradient(c.centre + c.radius * w, A_C, J != nullptr ? &grad : nullptr);
          for (int k = 0; k < c.multiplicity; ++k) {
            const Complex factor = std::pow(w, -k) / (static_cast<double>(N) * std::pow(c.radius, k));
            a[k] += factor * value;
            if (J != nullptr) da[k] += factor * grad;
          }
        }
      }
      for (int k = 0; k < c.multiplicity; ++k) {
        const Complex denom = c.q_other * std::pow(c.scale, c.multiplicity - k);
        const Complex value = a[k] / denom;
        (*r)(row) = value.real();
        if (J != nullptr) J->row(row) = (da[k] / denom).real().transpose();
        ++row;
        if (c.complex_pair) {
          (*r)(row) = value.imag();
          if (J != nullptr) J->row(row) = (da[k] / denom).imag().transpose();
          ++row;
        }
      }
    }
    if (!r->allFinite()) return false;
    if (J != nullptr && !J->allFinite()) return false;
    return true;
  }

 private:
  // det(z I − A_C) and, if grad != nullptr, ∂/∂K_ab = (adj(M) B)(b, a) for the free entries.
  Complex DetAndGradient(Complex z, const Eigen::MatrixXcd& A_C, Eigen::VectorXcd* grad) const {
    Eigen::MatrixXcd M = -A_C;
    M.diagonal().array() += z;
    Eigen::JacobiSVD<Eigen::MatrixXcd> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::VectorXd& s = svd.singularValues();
    const Complex phase = svd.matrixU().determinant() * std::conj(svd.matrixV().determinant());
    const Complex det = phase * s.prod();
    if (grad != nullptr) {
      // Π_{l≠i} σ_l by prefix and suffix products (no division, exact at σ_i = 0).
      Eigen::VectorXd others(n_);
      double prefix = 1.0;
      for (int i = 0; i < n_; ++i) {
        others(i) = prefix;
        prefix *= s(i);
      }
      double suffix = 1.0;
      for (int i = n_ - 1; i >= 0; --i) {
        others(i) *= suffix;
        suffix *= s(i);
      }
      const Eigen::MatrixXcd adj =
          phase * (svd.matrixV() * others.cast<Complex>().asDiagonal() * svd.matrixU().adjoint());
      const Eigen::MatrixXcd adjB = adj * B_.cast<Complex>();
      for (std::size_t k = 0; k < entries_.size(); ++k)
        (*grad)(static_cast<Eigen::Index>(k)) = adjB(entries_[k].second, entries_[k].first);
    }
    return det;
  }

  const Eigen::MatrixXd& A_;
  const Eigen::MatrixXd& B_;
  const GainMask& mask_;
  std::vector<std::pair<int, int>> entries_;
  std::vector<PoleCluster> clusters_;
  int n_ = 0;
  int residual_count_ = 0;
};

// Ceres adapter with the analytic Jacobian (row-major, as Ceres expects).
class CeresStructuredCost : public ceres::CostFunction {
 public:
  explicit CeresStructuredCost(const StructuredResidual* residual) : residual_(residual) {
    set_num_residuals(residual->residual_count());
    mutable_parameter_block_sizes()->push_back(residual->parameter_count());
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const int p = residual_->parameter_count();
    const int q = residual_->residual_count();
    const Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(parameters[0], p);
    Eigen::VectorXd r;
    Eigen::MatrixXd J;
    const bool want_j = jacobians != nullptr && jacobians[0] != nullptr;
    if (!residual_->Evaluate(x, &r, want_j ? &J : nullptr)) return false;
    Eigen::Map<Eigen::VectorXd>(residuals, q) = r;
    if (want_j)
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(jacobians[0], q, p) = J;
    return true;
  }

 private:
  const StructuredResidual* residual_;
};

// Per-pole scale s_j = max(|λ_j|, floor).
double ScaleFloor(const Eigen::VectorXcd& poles, const Eigen::MatrixXd& A) {
  const double big = std::max(poles.cwiseAbs().maxCoeff(), A.norm());
  return big > 0 ? 1e-6 * big : 1.0;
}

std::vector<PoleCluster> BuildClusters(const Eigen::VectorXcd& poles, double cluster_tolerance, double floor) {
  const int n = static_cast<int>(poles.size());
  std::vector<int> group(n);
  std::iota(group.begin(), group.end(), 0);
  // Union of poles closer than the tolerance (transitively).
  std::function<int(int)> find = [&](int i) { return group[i] == i ? i : group[i] = find(group[i]); };
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if (std::abs(poles(i) - poles(j)) <= cluster_tolerance * std::max(std::abs(poles(i)), std::abs(poles(j))))
        group[find(i)] = find(j);
  std::vector<std::vector<int>> members(n);
  for (int i = 0; i < n; ++i) members[find(i)].push_back(i);
  std::vector<PoleCluster> all;
  std::vector<std::vector<int>> all_members;
  for (const auto& mem : members) {
    if (mem.empty()) continue;
    PoleCluster c;
    Complex sum(0);
    for (int i : mem) sum += poles(i);
    c.centre = sum / static_cast<double>(mem.size());
    c.multiplicity = static_cast<int>(mem.size());
    all.push_back(c);
    all_members.push_back(mem);
  }
  std::vector<PoleCluster> kept;
  for (std::size_t g = 0; g < all.size(); ++g) {
    PoleCluster c = all[g];
    // Real if the imaginary part is at rounding level relative to the modulus.
    const bool real = std::abs(c.centre.imag()) <= 1e-14 * std::max(std::abs(c.centre), floor);
    if (real) c.centre = Complex(c.centre.real(), 0.0);
    if (!real && c.centre.imag() < 0) continue;  // represented by its conjugate
    c.complex_pair = !real;
    c.scale = std::max(std::abs(c.centre), floor);
    c.q_other = Complex(1.0);
    double nearest = std::numeric_limits<double>::infinity();
    for (int i = 0; i < n; ++i) {
      if (std::find(all_members[g].begin(), all_members[g].end(), i) != all_members[g].end()) continue;
      c.q_other *= (c.centre - poles(i));
      nearest = std::min(nearest, std::abs(c.centre - poles(i)));
    }
    c.radius = 0.5 * std::min(c.scale, nearest);
    kept.push_back(c);
  }
  return kept;
}

void CheckConjugateClosed(const Eigen::VectorXcd& poles) {
  const int n = static_cast<int>(poles.size());
  const double scale = std::max(poles.cwiseAbs().maxCoeff(), 1e-300);
  Eigen::MatrixXd cost(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) cost(i, j) = std::abs(poles(i) - std::conj(poles(j))) / scale;
  const auto sigma = internal::MinCostAssignment(cost);
  for (int i = 0; i < n; ++i)
    if (sigma.empty() || cost(i, sigma[i]) > 1e-10)
      FailPlaceStructured("requested poles must be closed under complex conjugation (A − BK is real); pole " + FormatNumber(poles(i).real()) +
           (poles(i).imag() >= 0 ? "+" : "") + FormatNumber(poles(i).imag()) + "i has no conjugate partner");
}

struct StartOutcome {
  Eigen::VectorXd x;
  double residual_max = std::numeric_limits<double>::infinity();
  double residual_norm = std::numeric_limits<double>::infinity();
};

// One Ceres Levenberg–Marquardt run per start on the (sub)problem (A, B, mask, poles).
std::vector<StartOutcome> SolveMultistart(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const GainMask& mask,
                                          const Eigen::VectorXcd& poles, const StructuredPlacementOptions& options,
                                          double floor, const std::optional<Eigen::VectorXd>& reference_x,
                                          std::uint64_t seed, int starts, StructuredPlacementResult* stats) {
  const StructuredResidual residual(A, B, mask, BuildClusters(poles, options.cluster_tolerance, floor));
  const int p = residual.parameter_count();
  const auto entries = FreeEntries(mask);
  const Eigen::Index m = B.cols();
  // Start magnitudes: a gain on the d-th state of an input's chain scales like |λ|^d / ‖B(:,i)‖.
  const double lambda_lo = std::max(poles.cwiseAbs().minCoeff(), floor);
  const double lambda_hi = std::max(poles.cwiseAbs().maxCoeff(), floor);
  std::vector<int> row_free(m, 0);
  for (const auto& e : entries) ++row_free[e.first];
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<StartOutcome> outcomes;
  for (int start = 0; start < starts; ++start) {
    Eigen::VectorXd x(p);
    if (start == 0 && reference_x.has_value()) {
      x = *reference_x;
    } else {
      for (int k = 0; k < p; ++k) {
        const int i = entries[k].first;
        const double b = std::max(B.col(i).norm(), std::numeric_limits<double>::min());
        const double lo = std::log(lambda_lo / b);
        const double hi = std::log(std::pow(lambda_hi, std::max(row_free[i], 1)) / b);
        const double magnitude = std::exp(lo + (hi - lo) * unit(rng));
        x(k) = (unit(rng) < 0.5 ? -1.0 : 1.0) * magnitude;
      }
    }
    ceres::Problem::Options problem_options;
    ceres::Problem problem(problem_options);
    problem.AddResidualBlock(new CeresStructuredCost(&residual), nullptr, x.data());
    ceres::Solver::Options solver_options;
    solver_options.minimizer_type = ceres::TRUST_REGION;
    solver_options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    solver_options.linear_solver_type = ceres::DENSE_QR;
    solver_options.max_num_iterations = options.max_iterations;
    solver_options.function_tolerance = 1e-16;
    solver_options.gradient_tolerance = 1e-20;
    solver_options.parameter_tolerance = 1e-15;
    solver_options.logging_type = ceres::SILENT;
    solver_options.minimizer_progress_to_stdout = false;
    solver_options.num_threads = 1;
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options, &problem, &summary);
    stats->iterations += static_cast<int>(summary.iterations.size());
    ++stats->starts_used;
    StartOutcome outcome;
    outcome.x = x;
    Eigen::VectorXd r;
    if (residual.Evaluate(x, &r, nullptr)) {
      outcome.residual_max = r.cwiseAbs().maxCoeff();
      outcome.residual_norm = r.norm();
    }
    outcomes.push_back(outcome);
  }
  return outcomes;
}

// Strongly connected components of the structural graph of A_C = A − B K (edge j → i when
// A(i,j) ≠ 0 or B(i,a) ≠ 0 for a free K(a,j)). After a permutation A_C is block upper
// triangular with these diagonal blocks, so eig(A_C) = ∪_c eig(A_cc − B_c K_c), and a free entry
// K(a, j) enters only the block containing state j: the placement splits into one small problem
// per block plus the choice of which poles go to which block. (Tarjan, O(n²) here.)
std::vector<std::vector<int>> StructuralBlocks(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const GainMask& mask) {
  const int n = static_cast<int>(A.rows());
  Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> edge = (A.array() != 0.0);
  for (int i = 0; i < n; ++i)
    for (Eigen::Index a = 0; a < B.cols(); ++a)
      if (B(i, a) != 0.0)
        for (int j = 0; j < n; ++j)
          if (mask(a, j)) edge(i, j) = true;
  std::vector<int> index(n, -1), low(n, 0), stack;
  std::vector<char> on_stack(n, 0);
  std::vector<std::vector<int>> blocks;
  int counter = 0;
  std::function<void(int)> visit = [&](int v) {
    index[v] = low[v] = counter++;
    stack.push_back(v);
    on_stack[v] = 1;
    for (int w = 0; w < n; ++w) {
      if (w == v || !edge(w, v)) continue;  // v → w when A_C(w, v) ≠ 0
      if (index[w] < 0) {
        visit(w);
        low[v] = std::min(low[v], low[w]);
      } else if (on_stack[w]) {
        low[v] = std::min(low[v], index[w]);
      }
    }
    if (low[v] == index[v]) {
      std::vector<int> block;
      int w = -1;
      do {
        w = stack.back();
        stack.pop_back();
        on_stack[w] = 0;
        block.push_back(w);
      } while (w != v);
      std::sort(block.begin(), block.end());
      blocks.push_back(block);
    }
  };
  for (int v = 0; v < n; ++v)
    if (index[v] < 0) visit(v);
  return blocks;
}

bool IsConjugateClosed(const Eigen::VectorXcd& poles) {
  const int n = static_cast<int>(poles.size());
  if (n == 0) return true;
  const double scale = std::max(poles.cwiseAbs().maxCoeff(), 1e-300);
  Eigen::MatrixXd cost(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) cost(i, j) = std::abs(poles(i) - std::conj(poles(j))) / scale;
  const auto sigma = internal::MinCostAssignment(cost);
  if (sigma.empty()) return false;
  for (int i = 0; i < n; ++i)
    if (cost(i, sigma[i]) > 1e-10) return false;
  return true;
}

// Exhaustive over pole-to-block pairings (conjugate-closed subsets of the block sizes), each
// block solved by a short multistart; returns the assembled exact solutions (empty if the
// enumeration would exceed kMaxSubproblems or no pairing is exact).
std::vector<StartOutcome> SolveByBlocks(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const GainMask& mask,
                                        const Eigen::VectorXcd& poles, const StructuredPlacementOptions& options,
                                        double floor, const std::vector<std::vector<int>>& blocks,
                                        StructuredPlacementResult* stats) {
  constexpr int kMaxSubproblems = 400;
  constexpr std::size_t kMaxSolutions = 2000;
  const int n = static_cast<int>(poles.size());
  // Candidate subsets per block (as index bitmasks), deduplicated by their sorted values.
  std::vector<std::vector<std::uint64_t>> subsets(blocks.size());
  int total = 0;
  if (n > 60) return {};
  for (std::size_t c = 0; c < blocks.size(); ++c) {
    const int d = static_cast<int>(blocks[c].size());
    std::vector<std::vector<Complex>> seen_values;
    std::vector<int> pick(d);
    std::iota(pick.begin(), pick.end(), 0);
    while (true) {
      Eigen::VectorXcd sub(d);
      for (int k = 0; k < d; ++k) sub(k) = poles(pick[k]);
      if (IsConjugateClosed(sub)) {
        std::vector<Complex> values(sub.data(), sub.data() + d);
        std::sort(values.begin(), values.end(), [](Complex a, Complex b) {
          return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
        });
        if (std::find(seen_values.begin(), seen_values.end(), values) == seen_values.end()) {
          seen_values.push_back(values);
          std::uint64_t bits = 0;
          for (int k : pick) bits |= std::uint64_t{1} << k;
          subsets[c].push_back(bits);
          if (++total > kMaxSubproblems) return {};
        }
      }
      int k = d - 1;  // next combination in lexicographic order
      while (k >= 0 && pick[k] == n - d + k) --k;
      if (k < 0) break;
      ++pick[k];
      for (int l = k + 1; l < d; ++l) pick[l] = pick[l - 1] + 1;
    }
  }
  // Solve each block for each candidate subset; keep the distinct exact sub-solutions.
  struct SubSolution {
    std::uint64_t bits;
    std::vector<Eigen::VectorXd> x;  // block free entries, exact
  };
  std::vector<std::vector<SubSolution>> solved(blocks.size());
  std::vector<std::vector<std::pair<int, int>>> block_entries(blocks.size());
  const int sub_starts = std::max(4, options.multistarts / 8);
  for (std::size_t c = 0; c < blocks.size(); ++c) {
    const auto& states = blocks[c];
    const int d = static_cast<int>(states.size());
    Eigen::MatrixXd A_c(d, d), B_c(d, B.cols());
    GainMask mask_c(mask.rows(), d);
    for (int r = 0; r < d; ++r) {
      for (int k = 0; k < d; ++k) A_c(r, k) = A(states[r], states[k]);
      B_c.row(r) = B.row(states[r]);
      for (Eigen::Index a = 0; a < mask.rows(); ++a) mask_c(a, r) = mask(a, states[r]);
    }
    for (const auto& e : FreeEntries(mask_c)) block_entries[c].emplace_back(e.first, states[e.second]);
    std::optional<Eigen::VectorXd> reference_c;
    if (options.reference_K.has_value()) {
      Eigen::MatrixXd K_c(mask.rows(), d);
      for (int r = 0; r < d; ++r) K_c.col(r) = options.reference_K->col(states[r]);
      reference_c = PackFree(K_c, mask_c);
    }
    for (std::uint64_t bits : subsets[c]) {
      Eigen::VectorXcd sub(d);
      int k = 0;
      for (int i = 0; i < n; ++i)
        if (bits >> i & 1U) sub(k++) = poles(i);
      SubSolution s{bits, {}};
      if (FreeEntryCount(mask_c) == 0) {
        // Fixed block: its spectrum must already be the subset.
        const Eigen::VectorXcd fixed = Eigen::EigenSolver<Eigen::MatrixXd>(A_c, false).eigenvalues();
        const Eigen::VectorXcd matched = MatchPoles(fixed, sub);
        double worst = 0;
        for (int j = 0; j < d; ++j) worst = std::max(worst, std::abs(matched(j) - sub(j)) / std::max(std::abs(sub(j)), floor));
        if (worst <= options.reachable_tolerance) s.x.emplace_back(0);
      } else {
        const auto outs = SolveMultistart(A_c, B_c, mask_c, sub, options, floor, reference_c,
                                          options.seed + 7919 * (c + 1) + bits, sub_starts, stats);
        for (const auto& o : outs) {
          if (!(o.residual_max <= options.reachable_tolerance)) continue;
          bool dup = false;
          for (const auto& y : s.x)
            if ((y - o.x).norm() <= options.distinct_tolerance * std::max(y.norm(), o.x.norm())) dup = true;
          if (!dup) s.x.push_back(o.x);
        }
      }
      if (!s.x.empty()) solved[c].push_back(std::move(s));
    }
  }
  // Assemble disjoint pairings covering all poles.
  std::vector<StartOutcome> assembled;
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(mask.rows(), mask.cols());
  std::function<void(std::size_t, std::uint64_t)> assemble = [&](std::size_t c, std::uint64_t used) {
    if (assembled.size() >= kMaxSolutions) return;
    if (c == blocks.size()) {
      StartOutcome o;
      o.x = PackFree(K, mask);
      assembled.push_back(o);
      return;
    }
    for (const auto& s : solved[c]) {
      if (s.bits & used) continue;
      for (const auto& x : s.x) {
        for (std::size_t k = 0; k < block_entries[c].size(); ++k)
          K(block_entries[c][k].first, block_entries[c][k].second) = x(static_cast<Eigen::Index>(k));
        assemble(c + 1, used | s.bits);
      }
    }
  };
  assemble(0, 0);
  stats->decomposed = true;
  return assembled;
}
}  // namespace

bool StructuredPlacementOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& text) {
    if (error != nullptr) *error = "StructuredPlacementOptions: " + text;
    return false;
  };
  if (multistarts < 1) return fail("multistarts = " + std::to_string(multistarts) + ", expected >= 1");
  if (!(reachable_tolerance > 0 && reachable_tolerance < 1))
    return fail("reachable_tolerance = " + FormatNumber(reachable_tolerance) + ", expected in (0, 1)");
  if (!(cluster_tolerance >= 0 && cluster_tolerance <= 1e-2))
    return fail("cluster_tolerance = " + FormatNumber(cluster_tolerance) + ", expected in [0, 1e-2]");
  if (max_iterations < 1) return fail("max_iterations = " + std::to_string(max_iterations) + ", expected >= 1");
  if (!(distinct_tolerance > 0 && distinct_tolerance < 1))
    return fail("distinct_tolerance = " + FormatNumber(distinct_tolerance) + ", expected in (0, 1)");
  if (reference_K.has_value() && !reference_K->allFinite()) return fail("reference_K has non-finite entries");
  return true;
}

Eigen::VectorXcd MatchPoles(const Eigen::VectorXcd& achieved, const Eigen::VectorXcd& requested) {
  const int n = static_cast<int>(requested.size());
  if (n == 0 || achieved.size() != requested.size()) return achieved;
  const double floor = ScaleFloor(requested, Eigen::MatrixXd::Zero(1, 1));
  Eigen::MatrixXd cost(n, n);  // requested × achieved
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      cost(j, i) = std::abs(achieved(i) - requested(j)) / std::max(std::abs(requested(j)), floor);
  const auto sigma = internal::MinCostAssignment(cost);
  Eigen::VectorXcd ordered(n);
  for (int j = 0; j < n; ++j) ordered(j) = achieved(sigma[j]);
  return ordered;
}

StructuredPlacementResult PlaceStructured(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const GainMask& mask,
                                          const Eigen::VectorXcd& poles, const StructuredPlacementOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) FailPlaceStructured(error);
  CheckStructuredProblem("PlaceStructured", A, B, mask);
  const Eigen::Index n = A.rows(), m = B.cols();
  if (poles.size() != n) FailPlaceStructured("expected " + std::to_string(n) + " poles, got " + std::to_string(poles.size()));
  if (!poles.allFinite()) FailPlaceStructured("the poles must be finite");
  if (options.reference_K.has_value() && (options.reference_K->rows() != m || options.reference_K->cols() != n))
    FailPlaceStructured("reference_K must be " + std::to_string(m) + "x" + std::to_string(n));
  CheckConjugateClosed(poles);

  const double floor = ScaleFloor(poles, A);
  StructuredPlacementResult result;
  result.requested = poles;
  std::optional<Eigen::VectorXd> reference_x;
  if (options.reference_K.has_value()) reference_x = PackFree(*options.reference_K, mask);
  const StructuredResidual full_residual(A, B, mask, BuildClusters(poles, options.cluster_tolerance, floor));

  // Block-triangular structure first: exhaustive over the pairings of poles to blocks.
  std::vector<StartOutcome> outcomes;
  const auto blocks = StructuralBlocks(A, B, mask);
  if (blocks.size() > 1) {
    outcomes = SolveByBlocks(A, B, mask, poles, options, floor, blocks, &result);
    for (auto& o : outcomes) {
      Eigen::VectorXd r;
      if (full_residual.Evaluate(o.x, &r, nullptr)) {
        o.residual_max = r.cwiseAbs().maxCoeff();
        o.residual_norm = r.norm();
      }
    }
    result.decomposed = !outcomes.empty() || result.decomposed;
  }
  const bool any_exact = std::any_of(outcomes.begin(), outcomes.end(), [&](const StartOutcome& o) {
    return o.residual_max <= options.reachable_tolerance;
  });
  if (!any_exact) {
    // Whole problem by multistart (also gives the closest spectrum when nothing is exact).
    auto more = SolveMultistart(A, B, mask, poles, options, floor, reference_x, options.seed, options.multistarts, &result);
    outcomes.insert(outcomes.end(), more.begin(), more.end());
  }

  // Exact solutions, deduplicated.
  std::vector<const StartOutcome*> exact;
  for (const auto& o : outcomes) {
    if (!(o.residual_max <= options.reachable_tolerance)) continue;
    bool seen = false;
    for (const auto* e : exact)
      if ((e->x - o.x).norm() <= options.distinct_tolerance * std::max(e->x.norm(), o.x.norm())) seen = true;
    if (!seen) exact.push_back(&o);
  }
  result.distinct_solutions = static_cast<int>(exact.size());
  const StartOutcome* chosen = nullptr;
  if (!exact.empty()) {
    auto key = [&](const StartOutcome* o) {
      if (options.reference_K.has_value()) {
        const Eigen::VectorXd ref = PackFree(*options.reference_K, mask);
        return (o->x - ref).norm() / std::max(ref.norm(), std::numeric_limits<double>::min());
      }
      return o->x.norm();
    };
    std::stable_sort(exact.begin(), exact.end(), [&](auto* a, auto* b) { return key(a) < key(b); });
    chosen = exact.front();
    for (const auto* e : exact) result.solutions.push_back(UnpackFree(e->x, mask));
  } else {
    chosen = &*std::min_element(outcomes.begin(), outcomes.end(),
                                [](const auto& a, const auto& b) { return a.residual_max < b.residual_max; });
  }

  result.K = UnpackFree(chosen->x, mask);
  result.residual_max = chosen->residual_max;
  result.residual_norm = chosen->residual_norm;
  result.reachable = !exact.empty();
  const Eigen::MatrixXd A_C = A - B * result.K;
  Eigen::EigenSolver<Eigen::MatrixXd> eig(A_C, false);
  result.achieved = eig.info() == Eigen::Success ? MatchPoles(eig.eigenvalues(), poles)
                                                 : Eigen::VectorXcd::Constant(n, Complex(std::nan(""), 0));
  result.max_relative_pole_error = 0;
  for (Eigen::Index j = 0; j < n; ++j)
    result.max_relative_pole_error = std::max(
        result.max_relative_pole_error, std::abs(result.achieved(j) - poles(j)) / std::max(std::abs(poles(j)), floor));

  std::ostringstream msg;
  if (result.reachable) {
    msg << "spectrum placed with mask " << MaskToString(mask) << " (max relative pole error "
        << FormatNumber(result.max_relative_pole_error) << ", scaled residual " << FormatNumber(result.residual_max) << ")";
    if (result.distinct_solutions > 1)
      msg << "; " << result.distinct_solutions << " distinct exact gains found (the spectrum does not fix the "
          << "pairing of poles to inputs), returned the one "
          << (options.reference_K.has_value() ? "nearest reference_K" : "of smallest norm");
  } else {
    msg << "spectrum NOT reachable with mask " << MaskToString(mask) << ": closest achieved spectrum has max "
        << "relative pole error " << FormatNumber(result.max_relative_pole_error) << " (scaled residual "
        << FormatNumber(result.residual_max) << " > " << FormatNumber(options.reachable_tolerance) << ") after " << result.starts_used
        << " starts";
  }
  result.message = msg.str();
  return result;
}

}  // namespace stabilis::design
