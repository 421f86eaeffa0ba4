// Choice of α in the homotopy law (13) [u; λ^(r_max)] = α τ + A⁺(v − B).
//
// Borisevich & Schullerus, Remark 2: a larger α reaches λ = 1 sooner but stiffens the loop;
// it also enlarges the control, since u contains α τ_u. TuneAlpha solves
//
//   minimise  T₁(α) = time at which λ ≡ 1 (end of the landing, homotopy_simulation.hpp)
//   subject to  max_i max_t |u_i(t)| / u_max_i ≤ 1   over the run and settle_after_arrival s
//               after it,   α ∈ [alpha_min, alpha_max],   α · Ts < 1 (sample_period Ts > 0),
//
// over closed-loop simulations (one per α). Runs in which λ never arrives (stall, fall back to
// 0, not within the horizon) are infeasible. Method: curve_points log-spaced samples of α give
// the trade-off curve (α, T₁ or "never", max |u|); the best feasible sample is refined by
// NLopt LN_COBYLA in log α on the bracket between its neighbours, with the bound as a
// nonlinear inequality constraint (derivative-free: each evaluation is a simulation, and T₁
// has kinks where the landing starts on a different output sample). The answer is the best
// feasible α among all evaluations, so the refinement can only improve on the curve.
//
// Each run: t_final = max(base.t_final, horizon / α) (a path length `horizon` at the speed α),
// output_step = min(base.output_step, 0.005 / α) (max |u| is taken on that grid), stopped
// settle_after_arrival s after λ ≡ 1. Cost: (curve_points + max_evaluations) simulations.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "stabilis/homotopy/homotopy_simulation.hpp"

namespace stabilis::homotopy {

struct AlphaTuningOptions {
  double alpha_min = 0;               // > 0; 0: base α / 100
  double alpha_max = 0;               // > alpha_min; 0: base α · 100
  int curve_points = 13;              // log-spaced samples of the curve (≥ 3)
  double xtol_rel = 1e-3;             // NLopt tolerance on log α
  int max_evaluations = 30;           // NLopt refinement budget (≥ 0; 0: curve only)
  double settle_after_arrival = 1.0;  // s simulated after λ ≡ 1 (counts for max |u|)
  double horizon = 50;                // t_final ≥ horizon / α
  // Ts of the sampled controller (s, ≥ 0; 0: none): α is kept below kAlphaTsLimit / Ts, the
  // runtime's own bound α·Ts < 1 (one sample may not move more than a unit path length), so
  // the tuned α is one `stabilis export` accepts.
  double sample_period = 0;
  static constexpr double kAlphaTsLimit = 0.99;
  // Called after each simulation with the simulations so far and the budget, curve_points +
  // max_evaluations; once more with done = budget at the end (the refinement may stop early).
  std::function<void(int done, int budget)> progress;
  bool IsValid(std::string* error) const;
};

struct AlphaSample {
  double alpha = 0;
  HomotopyRunStatus status = HomotopyRunStatus::kSolverFailure;
  bool arrived = false;
  double t_arrival = 0;     // valid when arrived
  double max_abs_u = 0;     // max_i max_t |u_i|
  double max_u_ratio = 0;   // max_i max_t |u_i| / u_max_i (0 without bounds)
  bool feasible = false;    // arrived and max_u_ratio ≤ 1
  bool refinement = false;  // evaluated by NLopt (false: a curve sample)
  std::string message;      // the run's BriefReport
};

struct AlphaTuningResult {
  bool ok = false;                 // some α is feasible
  double alpha_best = 0;           // valid when ok
  AlphaSample best;                // the run at alpha_best
  std::vector<AlphaSample> curve;  // every evaluation, sorted by α
  std::string optimizer = "log-spaced samples + NLopt LN_COBYLA";
  int evaluations = 0;
  std::string message;
};

// @throws PreconditionError for invalid options (base options are checked by the runs).
AlphaTuningResult TuneAlpha(HomotopySimulator& simulator, const HomotopyRunOptions& base,
                            const AlphaTuningOptions& options = {});

}  // namespace stabilis::homotopy
