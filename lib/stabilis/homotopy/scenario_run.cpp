#include "stabilis/homotopy/scenario_run.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace stabilis::homotopy {
namespace {

constexpr double kNotJudged = std::numeric_limits<double>::quiet_NaN();  // no steady state to judge

// Held Gaussian noise on some states of an n-state model: draw k (for t ∈ [k·hold, (k+1)·hold))
// is noise[k·s + i] for the i-th of the s states, drawn in that order from mt19937_64(seed).
std::function<Eigen::VectorXd(double)> HeldNoise(const ScenarioNoise& noise, int n, double t_final) {
  std::mt19937_64 rng(noise.seed);
  std::normal_distribution<double> normal(0, noise.stddev);
  const std::size_t s = noise.states.size();
  std::vector<double> draws(s * (static_cast<std::size_t>(t_final / noise.hold) + 2));
  for (double& e : draws) e = normal(rng);
  const double hold = noise.hold;
  const std::vector<int> states = noise.states;
  return [draws, hold, states, n, s](double t) {
    const auto k = static_cast<std::size_t>(t / hold + 1e-9);
    Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
    for (std::size_t i = 0; i < s; ++i) d(states[i]) = draws[std::min(s * k + i, draws.size() - s + i)];
    return d;
  };
}

// Accuracy over (t, y) points; `judged` false: NaN errors (no steady state to judge).
template <class Samples, class Point>
std::vector<AccuracyResult> Accuracy(const ScenarioAccuracy& accuracy, const Samples& samples, const Point& point,
                                     double t_final, bool judged) {
  std::vector<AccuracyResult> results;
  for (const auto& q : accuracy.quantities) {
    AccuracyResult r;
    r.label = q.label;
    r.tolerance = q.tolerance;
    r.track_error = q.track ? 0.0 : kNotJudged;
    if (!judged) {
      r.error = r.track_error = kNotJudged;
      results.push_back(r);
      continue;
    }
    for (const auto& sample : samples) {
      const auto [t, y] = point(sample);
      const double value = q.Evaluate(y);
      if (q.track && t <= q.track_until) r.track_error = std::max(r.track_error, std::fabs(value - (*q.track)(t)));
      if (t >= t_final - accuracy.window) {
        r.error = std::max(r.error, std::fabs(value - q.reference) / std::fabs(q.reference));
      }
    }
    results.push_back(r);
  }
  return results;
}

// max_t |measured_j(sample)| over the samples from t_from on, per output j.
template <class Samples, class Measured>
std::vector<double> MaxAbsMeasuredError(const Samples& samples, double t_from, int m, const Measured& measured) {
  std::vector<double> max_error(static_cast<std::size_t>(m), 0.0);
  for (const auto& q : samples) {
    if (q.t < t_from) continue;
    for (int j = 0; j < m; ++j) {
      max_error[static_cast<std::size_t>(j)] = std::max(max_error[static_cast<std::size_t>(j)], std::fabs(measured(q, j)));
    }
  }
  return max_error;
}

// max ‖x_sampled − x_continuous‖∞ at the instants both recorded (the continuous grid's points
// that are recorded samples).
double Gap(const HomotopyRunResult& continuous, const SampledRunResult& sampled, int record_every) {
  const double Ts = sampled.sample_period;
  double gap = 0;
  for (const auto& c : continuous.samples) {
    const long k = std::lround(c.t / Ts);
    if (std::fabs(k * Ts - c.t) > 1e-9 || k % record_every != 0) continue;
    const std::size_t at = static_cast<std::size_t>(k / record_every);
    if (at >= sampled.samples.size()) break;
    gap = std::max(gap, (sampled.samples[at].x - c.x).cwiseAbs().maxCoeff());
  }
  return gap;
}

}  // namespace

bool ScenarioResult::arrived() const {
  if (continuous) return continuous->arrived;
  return sampled && sampled->arrived;
}

bool ScenarioResult::ok() const {
  if (!scenario || !scenario->must_arrive) return true;
  if (continuous) return continuous->arrived;
  return sampled && sampled->arrived && sampled->status == SampledRunStatus::kCompleted;
}

bool ScenarioResult::failed() const {
  if (!ok()) return true;
  if (sampled) return sampled->status != SampledRunStatus::kCompleted;
  if (!continuous) return false;
  switch (continuous->status) {
    case HomotopyRunStatus::kArrived:
    case HomotopyRunStatus::kCompleted:
    case HomotopyRunStatus::kNotArrivedInTime:
      return false;
    default:
      return true;
  }
}

HomotopyRunOptions ContinuousOptions(const HomotopyProblem& problem, const Scenario& scenario) {
  HomotopyRunOptions o = RunOptionsFromSpec(problem);
  o.t_final = scenario.duration;
  if (scenario.controller == ScenarioController::kPlain) o.start_mode = ControlMode::kPlain;
  if (scenario.x0) o.x0 = problem.OuterState(*scenario.x0);
  if (!scenario.outer_gain.empty()) o.controller.outer_gain = scenario.outer_gain;
  if (!scenario.output_offset.empty()) {
    const VectorSignal dy = scenario.output_offset;
    o.output_perturbation = [dy](double t) { return dy(t); };
  }
  if (scenario.noise) {
    o.perturbation_hold = scenario.noise->hold;
    o.state_perturbation = HeldNoise(*scenario.noise, problem.model.n(), scenario.duration);
  }
  return o;
}

SampledRunOptions SampledOptions(const HomotopyProblem& problem, const Scenario& scenario) {
  SampledRunOptions o;
  o.t_final = scenario.duration;
  const double Ts = problem.settings.sample_period;
  o.record_every = std::max(1, static_cast<int>(std::lround(1e-3 / Ts)));
  if (scenario.x0) o.x0 = *scenario.x0;
  if (!scenario.measured_state_offset.empty()) {
    const VectorSignal dx = scenario.measured_state_offset;
    o.reference_offset = [dx](double t) { return dx(t); };
  }
  if (!scenario.output_offset.empty()) {
    const VectorSignal dy = scenario.output_offset;
    o.output_perturbation = [dy](double t) { return dy(t); };
  }
  if (scenario.noise) {
    o.noise_stddev = Eigen::VectorXd::Zero(problem.spec.n());
    for (int i : scenario.noise->states) o.noise_stddev(i) = scenario.noise->stddev;
    o.seed = scenario.noise->seed;
  }
  return o;
}

std::vector<ScenarioResult> RunScenarios(const HomotopyProblem& problem) {
  HomotopySimulator continuous(problem.model, problem.fl, problem.settings.y_ref);
  std::optional<SampledHomotopySimulator> sampled;
  std::vector<ScenarioResult> results;
  for (const Scenario& s : problem.scenarios) {
    ScenarioResult r;
    r.scenario = &s;
    const int m = problem.model.m();
    if (s.simulator == ScenarioSimulator::kContinuous) {
      r.continuous = continuous.Run(ContinuousOptions(problem, s));
      const HomotopyRunResult& run = *r.continuous;
      if (s.measured_error_after_arrival >= 0 && run.arrived) {
        r.max_abs_measured_error = MaxAbsMeasuredError(run.samples, run.t_arrival + s.measured_error_after_arrival, m,
                                                       [](const HomotopySample& q, int j) {
                                                         return q.y(j) + (q.dy.size() > j ? q.dy(j) : 0.0);
                                                       });
      }
      if (s.accuracy) {
        r.accuracy = Accuracy(
            *s.accuracy, run.samples, [](const HomotopySample& q) { return std::pair(q.t, q.y); }, s.duration, true);
      }
    } else {
      if (!sampled) sampled.emplace(problem);
      const SampledRunOptions options = SampledOptions(problem, s);
      r.sampled = sampled->Run(options);
      const SampledRunResult& run = *r.sampled;
      if (s.measured_error_after_arrival >= 0 && run.arrived) {
        // The sampled run records y only; Δy is the scenario's offset at the sample.
        const VectorSignal& dy = s.output_offset;
        r.max_abs_measured_error = MaxAbsMeasuredError(run.samples, run.t_arrival + s.measured_error_after_arrival, m,
                                                       [&dy](const SampledSample& q, int j) {
                                                         return q.y(j) + (dy.empty() ? 0.0 : dy(q.t)(j));
                                                       });
      }
      if (s.accuracy) {
        const bool judged = run.status == SampledRunStatus::kCompleted && run.arrived;
        r.accuracy = Accuracy(
            *s.accuracy, run.samples, [](const SampledSample& q) { return std::pair(q.t, q.y); }, s.duration, judged);
      }
      if (!s.compare_to.empty()) {
        for (const auto& e : results) {
          if (e.scenario->name == s.compare_to && e.continuous) {
            r.gap_to_continuous = Gap(*e.continuous, run, options.record_every);
          }
        }
      }
    }
    results.push_back(std::move(r));
  }
  return results;
}

}  // namespace stabilis::homotopy
