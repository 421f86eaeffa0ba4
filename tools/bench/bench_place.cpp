// Timing of robust pole placement (PlacePoles) on the systems written by place_vs_scipy.py,
// so that scipy.signal.place_poles and Stabilis solve identical problems.
//
// Usage: bench_place [--repeat R] [--method tits_yang|knv0] [--max-iterations N] [--tolerance T]
//                    [--starts S] [--gain-out K.txt] FILE...
//        bench_place            (no files: built-in random systems (6,3), (20,5), (50,10))
// FILE format (plain text, whitespace separated): "n m", then A (n×n, row-major), B (n×m,
// row-major), then n lines "Re Im" of the requested poles.
// Output: one line per system, "key=value" fields, parsed by place_vs_scipy.py:
//   file=… n=… m=… method=… ms=<median wall time> sweeps=… converged=0|1
//   kappa=<κ₂(X), unit columns> absdet=<|det X|> pole_err=<max relative pole error>
#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "stabilis/design/pole_placement.hpp"

namespace {

using stabilis::design::PlacePoles;
using stabilis::design::PolePlacementOptions;
using stabilis::design::PolePlacementResult;

struct Problem {
  std::string name;
  Eigen::MatrixXd A, B;
  Eigen::VectorXcd poles;
};

bool ReadProblem(const std::string& path, Problem* problem) {
  std::ifstream in(path);
  int n = 0, m = 0;
  if (!(in >> n >> m) || n <= 0 || m <= 0) return false;
  problem->name = path;
  problem->A.resize(n, n);
  problem->B.resize(n, m);
  problem->poles.resize(n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) in >> problem->A(i, j);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) in >> problem->B(i, j);
  for (int k = 0; k < n; ++k) {
    double re = 0, im = 0;
    in >> re >> im;
    problem->poles(k) = {re, im};
  }
  return static_cast<bool>(in);
}

// Same recipe as place_vs_scipy.py (Gaussian A, B; n/4 conjugate pairs, the rest real), but
// with the C++ generator: only for running the benchmark without the script.
Problem BuiltInProblem(int n, int m, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(0.5, 5.0);
  Problem p;
  p.name = fmt::format("builtin_{}_{}", n, m);
  p.A = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return normal(rng); });
  p.B = Eigen::MatrixXd::NullaryExpr(n, m, [&] { return normal(rng); });
  p.poles.resize(n);
  int k = 0;
  for (int pair = 0; pair < n / 4; ++pair) {
    const std::complex<double> lambda(-uniform(rng), uniform(rng));
    p.poles(k++) = lambda;
    p.poles(k++) = std::conj(lambda);
  }
  while (k < n) p.poles(k++) = -uniform(rng);
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  int repeat = 5;
  std::string gain_out;  // if set, K of the last system is written there (rows of K)
  PolePlacementOptions options;
  std::vector<Problem> problems;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--repeat" && a + 1 < argc) {
      repeat = std::max(1, std::atoi(argv[++a]));
    } else if (arg == "--method" && a + 1 < argc) {
      if (!stabilis::design::StringToPolePlacementMethod(argv[++a], &options.method)) {
        std::cerr << "bench_place: unknown method " << argv[a] << "\n";
        return 2;
      }
    } else if (arg == "--max-iterations" && a + 1 < argc) {
      options.max_iterations = std::atoi(argv[++a]);
    } else if (arg == "--gain-out" && a + 1 < argc) {
      gain_out = argv[++a];
    } else if (arg == "--starts" && a + 1 < argc) {
      options.num_starts = std::atoi(argv[++a]);
    } else if (arg == "--tolerance" && a + 1 < argc) {
      options.tolerance = std::atof(argv[++a]);
    } else {
      Problem p;
      if (!ReadProblem(arg, &p)) {
        std::cerr << arg << ":1:1: error: cannot read a pole placement problem\n";
        return 2;
      }
      problems.push_back(std::move(p));
    }
  }
  if (problems.empty()) {
    for (auto [n, m] : {std::pair{6, 3}, std::pair{20, 5}, std::pair{50, 10}}) {
      problems.push_back(BuiltInProblem(n, m, 1));
    }
  }
  std::string error;
  if (!options.IsValid(&error)) {
    std::cerr << "bench_place: error: " << error << "\n";
    return 2;
  }
  for (const Problem& p : problems) {
    std::vector<double> ms;
    PolePlacementResult result;
    for (int r = 0; r < repeat; ++r) {
      const auto start = std::chrono::steady_clock::now();
      result = PlacePoles(p.A, p.B, p.poles, options);
      const auto stop = std::chrono::steady_clock::now();
      ms.push_back(std::chrono::duration<double, std::milli>(stop - start).count());
    }
    std::nth_element(ms.begin(), ms.begin() + ms.size() / 2, ms.end());
    fmt::print(
        "file={} n={} m={} method={} ms={:.4f} sweeps={} converged={} kappa={:.6e} absdet={:.6e} "
        "pole_err={:.3e}\n",
        p.name, p.A.rows(), p.B.cols(), stabilis::design::ToString(options.method),
        ms[ms.size() / 2], result.iterations, result.converged ? 1 : 0,
        result.eigenvector_condition, result.abs_det_X, result.max_relative_pole_error);
    if (!gain_out.empty()) {
      std::ofstream out(gain_out);
      out.precision(17);
      out << result.K << "\n";
    }
  }
  return 0;
}
