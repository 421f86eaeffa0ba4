// Benchmark of the shifted Lyapunov solver against its floor, the real Schur decomposition.
//
//   bench_lyap [--matrices=DIR] [google-benchmark flags]
//
// For n ∈ {10, 100, 400, 800, 1200}: BM_SchurOnly (LAPACK dgees with vectors), BM_Lyapunov
// (SolveShiftedLyapunov, sep estimate off: the work scipy and SLICOT's `lyap` do), BM_LyapunovSep
// (with sep₂ = 1 / λ_max(H) and the condition, the default), BM_MatrixMarketIo (read A + write R), and the
// cost of issue 16's balancing + refinement against the solver before it (balance off, refinement
// never), both timed alternately in every iteration so that the ratio `vs_old` is from one run:
// BM_LyapunovBalancedVsOld (the default: balanced, refined only when cond × residual asks, which a
// well-conditioned matrix does not) and BM_LyapunovRefinedVsOld (balanced and always refined, to
// convergence; `steps` counts the corrections).
// The Lyapunov benchmarks time a Schur decomposition of the same matrix in every iteration too and
// report the ratio (`vs_schur`), so load on a shared machine affects both alike. Counters:
// scaled residual, sep. With --matrices=DIR the matrices are read from DIR/A_<n>.mtx (as written by
// tools/bench/lyap_vs_scipy.py, so scipy and Octave solve the same problems); otherwise they are
// generated: Gaussian / sqrt(n) plus a strictly upper part / n, shifted to abscissa −0.5; ψ = 0.2.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "stabilis/certify/internal/real_schur.hpp"
#include "stabilis/certify/lyapunov.hpp"
#include "stabilis/linalg/dense.hpp"
#include "stabilis/model/matrix_market.hpp"

namespace {

using Eigen::MatrixXd;
using stabilis::certify::LyapunovOptions;
using stabilis::certify::SolveShiftedLyapunov;

constexpr double kPsi = 0.2;
std::string g_matrix_dir;  // set by --matrices=DIR

const MatrixXd& TestMatrix(int n) {
  static std::map<int, MatrixXd> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  MatrixXd A;
  const std::string path = g_matrix_dir + "/A_" + std::to_string(n) + ".mtx";
  if (!g_matrix_dir.empty() && std::filesystem::exists(path)) {
    A = stabilis::model::ReadMatrixMarket(path);
  } else {
    std::mt19937_64 rng(20180101u + static_cast<unsigned>(n));
    std::normal_distribution<double> normal(0.0, 1.0);
    A.resize(n, n);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        A(i, j) = normal(rng) / std::sqrt(double(n)) + (i < j ? normal(rng) / n : 0.0);
    A.diagonal().array() -= A.eigenvalues().real().maxCoeff() + 0.5;
  }
  return cache.emplace(n, std::move(A)).first->second;
}

double Seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

void BM_SchurOnly(benchmark::State& state) {
  const MatrixXd& A = TestMatrix(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    auto form = stabilis::certify::internal::ComputeRealSchur(A, /*use_lapack=*/true);
    benchmark::DoNotOptimize(form.T.data());
  }
}

void RunLyapunov(benchmark::State& state, bool estimate_sep) {
  const int n = static_cast<int>(state.range(0));
  const MatrixXd& A = TestMatrix(n);
  const MatrixXd S = MatrixXd::Identity(n, n);
  LyapunovOptions options;
  options.estimate_sep = estimate_sep;
  double schur_total = 0.0, solve_total = 0.0, residual = 0.0, sep = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    auto form = stabilis::certify::internal::ComputeRealSchur(A, /*use_lapack=*/n >= options.lapack_min_n);
    benchmark::DoNotOptimize(form.T.data());
    const auto t1 = std::chrono::steady_clock::now();
    const auto solution = SolveShiftedLyapunov(A, S, kPsi, options);
    const auto t2 = std::chrono::steady_clock::now();
    if (!solution.ok()) {
      state.SkipWithError(solution.message.c_str());
      return;
    }
    schur_total += Seconds(t0, t1);
    solve_total += Seconds(t1, t2);
    state.SetIterationTime(Seconds(t1, t2));
    residual = solution.scaled_residual;
    sep = solution.sep_estimate;
  }
  state.counters["schur_s"] = schur_total / static_cast<double>(state.iterations());
  state.counters["vs_schur"] = solve_total / schur_total;
  state.counters["residual"] = residual;
  if (estimate_sep) state.counters["sep"] = sep;
}

// Times `options` against the pre-issue-16 solver on the same matrix, alternating in each iteration.
void RunAgainstOld(benchmark::State& state, const LyapunovOptions& options) {
  const int n = static_cast<int>(state.range(0));
  const MatrixXd& A = TestMatrix(n);
  const MatrixXd S = MatrixXd::Identity(n, n);
  LyapunovOptions old;
  old.balance = false;
  old.refinement = stabilis::certify::LyapunovRefinement::kNever;
  double old_total = 0.0, new_total = 0.0;
  int steps = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto before = SolveShiftedLyapunov(A, S, kPsi, old);
    const auto t1 = std::chrono::steady_clock::now();
    const auto after = SolveShiftedLyapunov(A, S, kPsi, options);
    const auto t2 = std::chrono::steady_clock::now();
    if (!before.ok() || !after.ok()) {
      state.SkipWithError((before.message + after.message).c_str());
      return;
    }
    old_total += Seconds(t0, t1);
    new_total += Seconds(t1, t2);
    state.SetIterationTime(Seconds(t1, t2));
    steps = after.refinement_steps;
  }
  state.counters["old_s"] = old_total / static_cast<double>(state.iterations());
  state.counters["vs_old"] = new_total / old_total;
  state.counters["steps"] = steps;
}

void BM_LyapunovBalancedVsOld(benchmark::State& state) { RunAgainstOld(state, LyapunovOptions{}); }
void BM_LyapunovRefinedVsOld(benchmark::State& state) {
  LyapunovOptions options;
  options.refinement = stabilis::certify::LyapunovRefinement::kAlways;
  RunAgainstOld(state, options);
}

void BM_Lyapunov(benchmark::State& state) { RunLyapunov(state, false); }
void BM_LyapunovSep(benchmark::State& state) { RunLyapunov(state, true); }

void BM_MatrixMarketIo(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const MatrixXd& A = TestMatrix(n);
  const auto path = std::filesystem::temp_directory_path() / ("bench_lyap_" + std::to_string(n) + ".mtx");
  stabilis::model::WriteMatrixMarket(path.string(), A);
  for (auto _ : state) {
    MatrixXd back = stabilis::model::ReadMatrixMarket(path.string());
    stabilis::model::WriteMatrixMarket(path.string(), back);
    benchmark::DoNotOptimize(back.data());
  }
  std::filesystem::remove(path);
}

void Sizes(benchmark::internal::Benchmark* b) {
  for (int n : {10, 100, 400, 800, 1200}) b->Arg(n);
  b->Unit(benchmark::kMillisecond);
}
void SizesManual(benchmark::internal::Benchmark* b) {
  Sizes(b);
  b->UseManualTime();
}

BENCHMARK(BM_SchurOnly)->Apply(Sizes);
BENCHMARK(BM_Lyapunov)->Apply(SizesManual);
BENCHMARK(BM_LyapunovSep)->Apply(SizesManual);
BENCHMARK(BM_MatrixMarketIo)->Apply(Sizes);
BENCHMARK(BM_LyapunovBalancedVsOld)->Apply(SizesManual);
BENCHMARK(BM_LyapunovRefinedVsOld)->Apply(SizesManual);

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--matrices=", 11) == 0) {
      g_matrix_dir = argv[i] + 11;
    } else {
      rest.push_back(argv[i]);
    }
  }
  int rest_argc = static_cast<int>(rest.size());
  benchmark::Initialize(&rest_argc, rest.data());
  if (benchmark::ReportUnrecognizedArguments(rest_argc, rest.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
