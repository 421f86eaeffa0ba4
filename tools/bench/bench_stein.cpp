// Benchmark of the shifted Stein solver (certify/stein.hpp) against its floor, the real Schur
// decomposition of Φ.
//
//   bench_stein [--matrices=DIR] [google-benchmark flags]
//
// For n ∈ {10, 40, 100, 400, 800}: BM_SteinSchurOnly (LAPACK dgees with vectors, what the solver
// starts with) and BM_Stein (SolveShiftedStein, S = I, ψ = 1, Tₛ = 0.01, so γ = e^(−0.01)).
// BM_Stein also times a Schur decomposition of the same Φ in every iteration and reports the ratio
// (`vs_schur`), so that load on a shared machine affects both alike; counters: scaled residual,
// refinement steps. With --matrices=DIR, Φ is read from DIR/Phi_<n>.mtx (as written by
// tools/bench/stein_vs_scipy.py, so scipy and Octave solve the same problems); otherwise it is
// generated: Gaussian / sqrt(n) plus a strictly upper part / n, scaled to spectral radius 0.95.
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
#include "stabilis/certify/stein.hpp"
#include "stabilis/linalg/dense.hpp"
#include "stabilis/model/matrix_market.hpp"

namespace {

using Eigen::MatrixXd;
using stabilis::certify::SolveShiftedStein;
using stabilis::certify::SteinOptions;

constexpr double kPsi = 1.0;
constexpr double kSamplePeriod = 0.01;
std::string g_matrix_dir;  // set by --matrices=DIR

const MatrixXd& TestPhi(int n) {
  static std::map<int, MatrixXd> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  MatrixXd Phi;
  const std::string path = g_matrix_dir + "/Phi_" + std::to_string(n) + ".mtx";
  if (!g_matrix_dir.empty() && std::filesystem::exists(path)) {
    Phi = stabilis::model::ReadMatrixMarket(path);
  } else {
    std::mt19937_64 rng(20260101u + static_cast<unsigned>(n));
    std::normal_distribution<double> normal(0.0, 1.0);
    Phi.resize(n, n);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        Phi(i, j) = normal(rng) / std::sqrt(double(n)) + (i < j ? normal(rng) / n : 0.0);
    Phi *= 0.95 / Phi.eigenvalues().cwiseAbs().maxCoeff();
  }
  return cache.emplace(n, std::move(Phi)).first->second;
}

double Seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

void BM_SteinSchurOnly(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const MatrixXd& Phi = TestPhi(n);
  for (auto _ : state) {
    auto form = stabilis::certify::internal::ComputeRealSchur(
        Phi, /*use_lapack=*/n >= SteinOptions{}.lapack_min_n);
    benchmark::DoNotOptimize(form.T.data());
  }
}

void BM_Stein(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const MatrixXd& Phi = TestPhi(n);
  const MatrixXd S = MatrixXd::Identity(n, n);
  const SteinOptions options;
  double schur_total = 0.0, solve_total = 0.0, residual = 0.0;
  int steps = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    auto form = stabilis::certify::internal::ComputeRealSchur(
        Phi, /*use_lapack=*/n >= options.lapack_min_n);
    benchmark::DoNotOptimize(form.T.data());
    const auto t1 = std::chrono::steady_clock::now();
    const auto solution = SolveShiftedStein(Phi, S, kPsi, kSamplePeriod, options);
    const auto t2 = std::chrono::steady_clock::now();
    if (!solution.ok()) {
      state.SkipWithError(solution.message.c_str());
      return;
    }
    schur_total += Seconds(t0, t1);
    solve_total += Seconds(t1, t2);
    state.SetIterationTime(Seconds(t1, t2));
    residual = solution.scaled_residual;
    steps = solution.refinement_steps;
  }
  state.counters["schur_s"] = schur_total / static_cast<double>(state.iterations());
  state.counters["vs_schur"] = solve_total / schur_total;
  state.counters["residual"] = residual;
  state.counters["steps"] = steps;
}

void SteinSizes(benchmark::internal::Benchmark* b) {
  for (int n : {10, 40, 100, 400, 800}) b->Arg(n);
  b->Unit(benchmark::kMillisecond);
}

BENCHMARK(BM_SteinSchurOnly)->Apply(SteinSizes);
BENCHMARK(BM_Stein)->Apply(SteinSizes)->UseManualTime();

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
