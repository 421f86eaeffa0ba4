// Monte Carlo over disturbance seeds: N runs of one closed loop, spread over threads (each
// with its own controller clone and integrator memory; the simulator's compiled model is shared),
// summarised as mean ± standard deviation and min / max of each metric. Seeds are
// first_seed, first_seed + 1, …, so run k is reproducible on its own.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "stabilis/sim/closed_loop.hpp"
#include "stabilis/sim/metrics.hpp"

namespace stabilis::sim {

struct Statistic {
  int count = 0;
  double mean = 0, std = 0, min = 0, max = 0;  // std: sample standard deviation (N − 1)
  static Statistic Of(const std::vector<double>& values);
};

struct MonteCarloOptions {
  int runs = 100;
  int threads = 0;               // 0: every hardware thread
  std::uint64_t first_seed = 1;
  MetricsOptions metrics;
  const CertificateClaim* claim = nullptr;
  // Called from worker threads (serialised) after each run: (finished, total).
  std::function<void(int, int)> progress;
};

struct MonteCarloResult {
  int runs = 0, threads = 0, failed = 0;  // failed: runs that diverged or stopped
  Statistic rmse, settling_time, overshoot_percent, max_abs_u;
  int settled = 0, claims_checked = 0, claims_held = 0;
  std::vector<double> rmse_per_run;
  std::vector<RunMetrics> per_run;
};

// @throws PreconditionError for invalid options (as ClosedLoopSimulator::Run).
MonteCarloResult RunMonteCarlo(const ClosedLoopSimulator& simulator, const Controller& controller,
                               const Eigen::VectorXd& x0, const SimulationOptions& options,
                               const MonteCarloOptions& mc);

}  // namespace stabilis::sim
