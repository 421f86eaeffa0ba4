// Runtime controller cost (issue: StateFeedback<6,3>::update ≤ 30 ns, <3,3> ≤ 15 ns on the
// development machine). Measures update() with limits and rate limits active, on a stream of
// measurements that changes every call (so nothing is hoisted out of the loop).
//
//   build/bin/bench_runtime            (prints ns per call and the ratio to the target)
#include <benchmark/benchmark.h>

#include <cstdio>

#include "stabilis/runtime/runtime.hpp"

namespace rt = stabilis::runtime;

template <int N, int M>
rt::StateFeedbackParams<N, M> Params() {
  rt::StateFeedbackParams<N, M> p{};
  for (int i = 0; i < M; ++i) {
    for (int j = 0; j < N; ++j) p.K[i][j] = 0.5 + 0.25 * i - 0.125 * j;
    p.u_star[i] = 0.1 * i;
    p.u_min[i] = -100;
    p.u_max[i] = 100;
    p.rate_limit[i] = 1e5;
  }
  for (int j = 0; j < N; ++j) p.x_star[j] = 0.01 * j;
  p.sample_period = 1e-3;
  return p;
}

template <int N, int M>
void BM_StateFeedbackUpdate(benchmark::State& state) {
  rt::StateFeedback<N, M> controller(Params<N, M>());
  double x[N], u[M];
  for (int j = 0; j < N; ++j) x[j] = 0.3 * j;
  double t = 0;
  for (auto _ : state) {
    x[0] = t;
    t += 1e-6;
    benchmark::DoNotOptimize(controller.update(x, u));
    benchmark::DoNotOptimize(u);
  }
  state.counters["target_ns"] = N == 6 ? 30 : 15;
}
BENCHMARK(BM_StateFeedbackUpdate<3, 3>);
BENCHMARK(BM_StateFeedbackUpdate<6, 3>);

void BM_HomotopyLaw2(benchmark::State& state) {
  double A[2][3] = {{1, 2, 0.5}, {0.3, 1, -1}};
  const double B[2] = {0.1, 0.2}, v[2] = {1, -1};
  rt::HomotopyLawOutput<2> out;
  for (auto _ : state) {
    A[0][0] += 1e-9;
    benchmark::DoNotOptimize(rt::HomotopyLaw<2>(A, B, v, 2.0, out));
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_HomotopyLaw2);

BENCHMARK_MAIN();
