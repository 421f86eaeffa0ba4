#include "stabilis/sim/monte_carlo.hpp"

#include "stabilis/model/error.hpp"

#include <atomic>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace stabilis::sim {

Statistic Statistic::Of(const std::vector<double>& v) {
  Statistic s;
  s.count = static_cast<int>(v.size());
  if (v.empty()) return s;
  double sum = 0;
  s.min = s.max = v[0];
  for (double x : v) {
    sum += x;
    s.min = std::min(s.min, x);
    s.max = std::max(s.max, x);
  }
  s.mean = sum / v.size();
  double sq = 0;
  for (double x : v) sq += (x - s.mean) * (x - s.mean);
  s.std = v.size() > 1 ? std::sqrt(sq / (v.size() - 1)) : 0;
  return s;
}

MonteCarloResult RunMonteCarlo(const ClosedLoopSimulator& simulator, const Controller& controller,
                               const Eigen::VectorXd& x0, const SimulationOptions& options,
                               const MonteCarloOptions& mc) {
  if (mc.runs < 1) throw PreconditionError("monte carlo: runs must be >= 1");
  std::string error;
  if (!options.IsValid(simulator.n(), simulator.m(), &error)) throw PreconditionError("simulation: " + error);
  MonteCarloResult r;
  r.runs = mc.runs;
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  r.threads = std::min(mc.runs, mc.threads > 0 ? mc.threads : hw);
  r.per_run.resize(mc.runs);
  std::vector<int> status(mc.runs, 0);
  std::atomic<int> next{0};
  std::mutex progress_mutex;
  int finished = 0;
  SimulationOptions o = options;
  o.record = true;
  std::exception_ptr failure;
  auto worker = [&] {
    try {
      std::unique_ptr<Controller> c = controller.Clone();
      for (int k = next++; k < mc.runs; k = next++) {
        const SimulationResult run = simulator.Run(*c, x0, o, mc.first_seed + static_cast<std::uint64_t>(k));
        r.per_run[k] = ComputeMetrics(run, simulator.x_star(), mc.metrics, mc.claim);
        status[k] = run.status == SimulationResult::Status::kOk ? 0 : 1;
        if (mc.progress) {
          std::lock_guard<std::mutex> lock(progress_mutex);
          mc.progress(++finished, mc.runs);
        }
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      if (!failure) failure = std::current_exception();
      next = mc.runs;  // stop the others
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < r.threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);

  std::vector<double> rmse, settling, overshoot, umax;
  for (int k = 0; k < mc.runs; ++k) {
    const RunMetrics& m = r.per_run[k];
    r.rmse_per_run.push_back(m.rmse);
    if (status[k] != 0) {
      ++r.failed;
      continue;
    }
    rmse.push_back(m.rmse);
    overshoot.push_back(m.overshoot_percent);
    umax.push_back(m.max_abs_u);
    if (m.settled) {
      ++r.settled;
      settling.push_back(m.settling_time);
    }
    r.claims_checked += m.claim_checked;
    r.claims_held += m.claim_held;
  }
  r.rmse = Statistic::Of(rmse);
  r.settling_time = Statistic::Of(settling);
  r.overshoot_percent = Statistic::Of(overshoot);
  r.max_abs_u = Statistic::Of(umax);
  return r;
}

}  // namespace stabilis::sim
