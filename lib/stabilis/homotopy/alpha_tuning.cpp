#include "stabilis/homotopy/alpha_tuning.hpp"

#include "stabilis/model/error.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <nlopt.hpp>
#include <stdexcept>

namespace stabilis::homotopy {

bool AlphaTuningOptions::IsValid(std::string* error) const {
  auto bad = [&](const std::string& what) {
    if (error) *error = "AlphaTuningOptions: " + what;
    return false;
  };
  if (!(alpha_min >= 0) || !(alpha_max >= 0) ||
      (alpha_min > 0 && alpha_max > 0 && !(alpha_max > alpha_min))) {
    return bad(fmt::format("need 0 < alpha_min ({}) < alpha_max ({}) (0 picks a default)",
                           alpha_min, alpha_max));
  }
  if (curve_points < 3) return bad(fmt::format("curve_points = {} must be >= 3", curve_points));
  if (!(xtol_rel > 0)) return bad(fmt::format("xtol_rel = {} must be > 0", xtol_rel));
  if (max_evaluations < 0) {
    return bad(fmt::format("max_evaluations = {} must be >= 0", max_evaluations));
  }
  if (!(settle_after_arrival >= 0) || !(horizon > 0)) {
    return bad(fmt::format("settle_after_arrival = {} must be >= 0 and horizon = {} > 0",
                           settle_after_arrival, horizon));
  }
  if (!(sample_period >= 0) || !std::isfinite(sample_period)) {
    return bad(fmt::format("sample_period = {} must be >= 0 and finite", sample_period));
  }
  return true;
}

namespace {

class Evaluator {
 public:
  Evaluator(HomotopySimulator* simulator, const HomotopyRunOptions& base,
            const AlphaTuningOptions& options)
      : simulator_(simulator), base_(base), options_(options) {}

  const AlphaSample& operator()(double alpha, bool refinement) {
    // A cached run within 1e-9 relative is the same α (the grid and NLopt meet at the bracket).
    auto it = cache_.lower_bound(alpha * (1 - 1e-9));
    if (it != cache_.end() && it->first <= alpha * (1 + 1e-9)) return it->second;
    HomotopyRunOptions o = base_;
    o.controller.alpha = alpha;
    o.t_final = std::max(base_.t_final, options_.horizon / alpha);
    // 0.005/α resolves the continuation's time scale; at most 2·10⁶ samples per run (the
    // simulator refuses more than 10⁷).
    o.output_step = std::max(std::min(base_.output_step, 0.005 / alpha), o.t_final / 2e6);
    o.stop_after_arrival = options_.settle_after_arrival;
    o.record = false;
    const HomotopyRunResult r = simulator_->Run(o);
    AlphaSample s;
    s.alpha = alpha;
    s.status = r.status;
    s.arrived = r.arrived;
    s.t_arrival = r.t_arrival;
    s.max_abs_u = r.max_abs_u;
    s.max_u_ratio = r.max_u_ratio;
    s.feasible = r.arrived && r.max_u_ratio <= 1 && (r.status == HomotopyRunStatus::kArrived);
    s.refinement = refinement;
    s.message = r.BriefReport(base_.time_unit);
    ++evaluations_;
    if (options_.progress) options_.progress(std::min(evaluations_, budget()), budget());
    return cache_.emplace(alpha, s).first->second;
  }

  int evaluations() const { return evaluations_; }
  int budget() const { return options_.curve_points + options_.max_evaluations; }
  std::vector<AlphaSample> Curve() const {
    std::vector<AlphaSample> curve;
    for (const auto& [alpha, s] : cache_) curve.push_back(s);
    return curve;  // std::map: sorted by α
  }

 private:
  HomotopySimulator* simulator_;
  HomotopyRunOptions base_;
  AlphaTuningOptions options_;
  std::map<double, AlphaSample> cache_;
  int evaluations_ = 0;
};

struct NloptContext {
  Evaluator* evaluate;
  double penalty;  // objective of a run that does not arrive
};

double Objective(unsigned, const double* x, double*, void* data) {
  auto* c = static_cast<NloptContext*>(data);
  const AlphaSample& s = (*c->evaluate)(std::exp(x[0]), true);
  return s.arrived ? s.t_arrival : c->penalty;
}

double Constraint(unsigned, const double* x, double*, void* data) {
  auto* c = static_cast<NloptContext*>(data);
  const AlphaSample& s = (*c->evaluate)(std::exp(x[0]), true);
  return s.max_u_ratio - 1;
}

}  // namespace

AlphaTuningResult TuneAlpha(HomotopySimulator& simulator, const HomotopyRunOptions& base,
                            const AlphaTuningOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw PreconditionError("TuneAlpha: " + error);
  const double lo = options.alpha_min > 0 ? options.alpha_min : base.controller.alpha / 100;
  double hi = options.alpha_max > 0 ? options.alpha_max : base.controller.alpha * 100;
  if (options.sample_period > 0) hi = std::min(hi, AlphaTuningOptions::kAlphaTsLimit / options.sample_period);
  if (!(hi > lo) || !(lo > 0)) {
    throw PreconditionError(fmt::format("TuneAlpha: empty range [{}, {}]{}", lo, hi,
                                            options.sample_period > 0
                                                ? fmt::format(" (alpha * Ts < {} with Ts = {})",
                                                              AlphaTuningOptions::kAlphaTsLimit,
                                                              options.sample_period)
                                                : ""));
  }
  Evaluator evaluate(&simulator, base, options);
  const int N = options.curve_points;
  std::vector<double> grid(static_cast<size_t>(N));
  int best = -1;
  for (int k = 0; k < N; ++k) {
    grid[static_cast<size_t>(k)] = lo * std::pow(hi / lo, static_cast<double>(k) / (N - 1));
    const AlphaSample& s = evaluate(grid[static_cast<size_t>(k)], false);
    if (s.feasible &&
        (best < 0 || s.t_arrival < evaluate(grid[static_cast<size_t>(best)], false).t_arrival)) {
      best = k;
    }
  }
  AlphaTuningResult result;
  std::string refinement = "not run";
  if (best >= 0 && options.max_evaluations > 0) {
    const double a = std::log(grid[static_cast<size_t>(std::max(best - 1, 0))]);
    const double b = std::log(grid[static_cast<size_t>(std::min(best + 1, N - 1))]);
    NloptContext context{&evaluate, 10 * std::max(base.t_final, options.horizon / lo)};
    nlopt::opt opt(nlopt::LN_COBYLA, 1);
    opt.set_lower_bounds(std::vector<double>{a});
    opt.set_upper_bounds(std::vector<double>{b});
    opt.set_min_objective(Objective, &context);
    opt.add_inequality_constraint(Constraint, &context, 1e-6);
    opt.set_xtol_rel(options.xtol_rel);
    opt.set_maxeval(options.max_evaluations);
    opt.set_initial_step(std::vector<double>{0.25 * (b - a)});
    std::vector<double> x{std::log(grid[static_cast<size_t>(best)])};
    double f = 0;
    try {
      const nlopt::result status = opt.optimize(x, f);
      refinement = status == nlopt::MAXEVAL_REACHED ? "NLopt budget reached" : "NLopt converged";
    } catch (const std::exception& e) {
      refinement = std::string("NLopt stopped: ") + e.what();
    }
  }
  if (options.progress) options.progress(evaluate.budget(), evaluate.budget());
  result.curve = evaluate.Curve();
  result.evaluations = evaluate.evaluations();
  for (const AlphaSample& s : result.curve) {
    if (s.feasible && (!result.ok || s.t_arrival < result.best.t_arrival)) {
      result.ok = true;
      result.best = s;
      result.alpha_best = s.alpha;
    }
  }
  result.message =
      result.ok ? fmt::format(
                      "alpha = {:.6g} reaches lambda = 1 at t = {:.6g} {} with max |u|/u_max "
                      "= {:.4g}; refinement: {}",
                      result.alpha_best, result.best.t_arrival, base.time_unit, result.best.max_u_ratio, refinement)
                : fmt::format("no alpha in [{:.6g}, {:.6g}] reaches lambda = 1 with |u| <= u_max",
                              lo, hi);
  return result;
}

}  // namespace stabilis::homotopy
