// State feedback with operating point, saturation, rate limits and a non-finite guard:
//
//   u = sat( u* − K (x − x*) ),   K ∈ ℝ^{M×N}      (Rubio 2018 eq. (7), about (x*, u*))
//
// then, with a sample period Ts > 0, |u_k,i − u_{k−1},i| ≤ rate_limit_i · Ts. Exported designs
// fill StateFeedbackParams (`stabilis export --format cpp-header`); the simulator runs this
// very class, so the simulated controller is the embedded one.
//
// Non-finite measurements: if any x_i is NaN or ±Inf the law is not evaluated; the last valid
// command is repeated and kFaultNonFiniteInput is raised. If the law's result is not finite
// (huge finite x overflowing K(x − x*)), likewise with kFaultNonFiniteCommand. A NaN never
// reaches an actuator. Before the first valid update the "last command" is u* clipped to the
// limits (or what reset() set).
//
// Saturation: when the law asks for more than [u_min, u_max] the command is clipped and
// kFaultSaturated is raised; saturated_inputs() says which inputs were clipped (bit i: input i,
// fault.hpp InputBit) and saturated_samples() at how many updates, both since construction or
// clear_faults() — so a loop that runs clipped (an unstable one held at its limits) is never
// silent.
//
// Cost: M·N multiply-adds and 3M comparisons per update; no heap, no exceptions.
// StateFeedbackView / StateFeedbackStep below are the same law over run-time sizes.
#pragma once

#include <limits>

#include "stabilis/runtime/fault.hpp"
#include "stabilis/runtime/numeric.hpp"

namespace stabilis::runtime {

inline constexpr double kUnlimited = std::numeric_limits<double>::infinity();

template <int N, int M>
struct StateFeedbackParams {
  static_assert(N > 0 && M > 0, "StateFeedback needs at least one state and one input");
  double K[M][N];         // gains: u = u* − K (x − x*)
  double x_star[N];       // operating point, states
  double u_star[M];       // operating point, inputs
  double u_min[M];        // lower command limit per input (−kUnlimited: none)
  double u_max[M];        // upper command limit per input (+kUnlimited: none)
  double rate_limit[M];   // |du_i/dt| ≤ rate_limit_i in units/s (+kUnlimited: none)
  double sample_period;   // Ts in s; 0 = evaluated continuously (rate limits then unused)
};

// Checks what update() relies on: finite K, x*, u*; u_min ≤ u_max, not NaN, and neither both
// +inf nor both −inf (the clipped command would be infinite); rate limits > 0 or +inf; Ts ≥ 0
// and finite; finite rate limits need Ts > 0.
template <int N, int M>
inline bool IsValid(const StateFeedbackParams<N, M>& p) {
  if (!(p.sample_period >= 0) || !internal::IsFinite(p.sample_period)) return false;
  for (int i = 0; i < M; ++i) {
    if (!internal::IsFinite(p.u_star[i])) return false;
    if (!(p.u_min[i] <= p.u_max[i])) return false;  // also rejects NaN
    if (p.u_min[i] == kUnlimited || p.u_max[i] == -kUnlimited) return false;
    if (!(p.rate_limit[i] > 0)) return false;
    if (p.rate_limit[i] != kUnlimited && p.sample_period == 0) return false;
    for (int j = 0; j < N; ++j)
      if (!internal::IsFinite(p.K[i][j])) return false;
  }
  for (int j = 0; j < N; ++j)
    if (!internal::IsFinite(p.x_star[j])) return false;
  return true;
}

// The law over caller-owned arrays of run-time sizes: what StateFeedback<N, M> runs on its
// own fixed storage, and what the simulator (lib/stabilis/sim) runs for plants whose sizes
// are known only at run time — one implementation, so the simulated controller is the
// embedded one bit for bit. K is row-major m×n. `last` (m) holds the previous command and is
// updated; `u` (m) receives the command. Returns this step's faults. Allocates nothing.
struct StateFeedbackView {
  const double* K;
  const double* x_star;
  const double* u_star;
  const double* u_min;
  const double* u_max;
  const double* rate_limit;
  double sample_period;
  int n, m;
};

// The checks of IsValid(StateFeedbackParams) for a view.
inline bool IsValid(const StateFeedbackView& p) {
  if (p.n <= 0 || p.m <= 0) return false;
  if (!(p.sample_period >= 0) || !internal::IsFinite(p.sample_period)) return false;
  for (int i = 0; i < p.m; ++i) {
    if (!internal::IsFinite(p.u_star[i]) || !(p.u_min[i] <= p.u_max[i]) || !(p.rate_limit[i] > 0)) return false;
    if (p.u_min[i] == kUnlimited || p.u_max[i] == -kUnlimited) return false;
    if (p.rate_limit[i] != kUnlimited && p.sample_period == 0) return false;
    for (int j = 0; j < p.n; ++j)
      if (!internal::IsFinite(p.K[static_cast<long>(i) * p.n + j])) return false;
  }
  for (int j = 0; j < p.n; ++j)
    if (!internal::IsFinite(p.x_star[j])) return false;
  return true;
}

// `saturated` (or null) receives this step's clipped inputs as a mask (InputBit(i) for input i).
inline unsigned StateFeedbackStep(const StateFeedbackView& p, const double* x, double* last, double* u,
                                  unsigned* saturated) {
  unsigned faults = kFaultNone;
  unsigned clipped = 0;
  bool finite_x = true;
  for (int j = 0; j < p.n; ++j) finite_x = finite_x && internal::IsFinite(x[j]);
  if (!finite_x) {
    faults = kFaultNonFiniteInput;
  } else {
    bool finite = true;
    for (int i = 0; i < p.m; ++i) {  // u is the raw law until every entry is known finite
      double acc = p.u_star[i];
      const double* k = p.K + static_cast<long>(i) * p.n;
      for (int j = 0; j < p.n; ++j) acc -= k[j] * (x[j] - p.x_star[j]);
      finite = finite && internal::IsFinite(acc);
      u[i] = acc;
    }
    if (!finite) {
      faults = kFaultNonFiniteCommand;
    } else {
      for (int i = 0; i < p.m; ++i) {
        double v = internal::Clamp(u[i], p.u_min[i], p.u_max[i]);
        if (v != u[i]) {
          faults |= kFaultSaturated;
          clipped |= InputBit(i);
        }
        if (p.rate_limit[i] != kUnlimited) {
          const double step = p.rate_limit[i] * p.sample_period;
          const double limited = internal::Clamp(v, last[i] - step, last[i] + step);
          if (limited != v) faults |= kFaultRateLimited;
          v = limited;
        }
        last[i] = v;
      }
    }
  }
  for (int i = 0; i < p.m; ++i) u[i] = last[i];
  if (saturated != nullptr) *saturated = clipped;
  return faults;
}

inline unsigned StateFeedbackStep(const StateFeedbackView& p, const double* x, double* last,
                                  double* u) {
  return StateFeedbackStep(p, x, last, u, nullptr);
}

template <int N, int M>
class StateFeedback {
 public:
  using Params = StateFeedbackParams<N, M>;
  static constexpr int kStates = N;
  static constexpr int kInputs = M;

  explicit StateFeedback(const Params& params) : params_(params), valid_(IsValid(params)) {
    for (int i = 0; i < M; ++i) {
      const double u0 = valid_ ? params_.u_star[i] : 0.0;
      last_[i] = valid_ ? internal::Clamp(u0, params_.u_min[i], params_.u_max[i]) : 0.0;
    }
  }

  // One control step: writes the command to `u` and returns this step's faults.
  unsigned update(const double (&x)[N], double (&u)[M]) {
    unsigned faults = kFaultBadParameters;
    if (valid_) {
      const StateFeedbackView view{&params_.K[0][0], params_.x_star, params_.u_star, params_.u_min,
                                   params_.u_max, params_.rate_limit, params_.sample_period, N, M};
      unsigned clipped = 0;
      faults = StateFeedbackStep(view, x, last_, u, &clipped);
      saturated_inputs_ |= clipped;
      if (clipped != 0) ++saturated_samples_;
    } else {
      for (int i = 0; i < M; ++i) u[i] = last_[i];
    }
    faults_ |= faults;
    return faults;
  }

  // One control step that states the time `elapsed` (s) since the previous one. For a sampled
  // design (sample_period > 0) the certificate of the sampled loop (issue 22) holds at that period
  // only: a call with |elapsed − sample_period| > tolerance·sample_period (or a non-finite
  // `elapsed`) is refused — the last command is written to `u`, nothing else changes, and
  // kFaultWrongPeriod is returned (and kept). With sample_period = 0 this is update(x, u).
  unsigned update(const double (&x)[N], double (&u)[M], double elapsed, double tolerance = 1e-3) {
    const double ts = params_.sample_period;
    if (valid_ && ts > 0 && !(internal::IsFinite(elapsed) && elapsed - ts <= tolerance * ts && ts - elapsed <= tolerance * ts)) {
      for (int i = 0; i < M; ++i) u[i] = last_[i];
      faults_ |= kFaultWrongPeriod;
      return kFaultWrongPeriod;
    }
    return update(x, u);
  }

  // Bumpless (re)start: the next rate-limited step starts from `u_now` (e.g. the command of
  // the controller being replaced). Non-finite entries are replaced by u* clipped.
  void reset(const double (&u_now)[M]) {
    for (int i = 0; i < M; ++i) {
      const double fallback = valid_ ? params_.u_star[i] : 0.0;
      const double v = internal::IsFinite(u_now[i]) ? u_now[i] : fallback;
      last_[i] = valid_ ? internal::Clamp(v, params_.u_min[i], params_.u_max[i]) : 0.0;
    }
  }

  unsigned faults() const { return faults_; }  // every fault since construction / clear
  // The inputs clipped to [u_min, u_max] (InputBit(i) for input i) and the number of updates
  // that clipped any, since construction / clear_faults().
  unsigned saturated_inputs() const { return saturated_inputs_; }
  unsigned long saturated_samples() const { return saturated_samples_; }
  void clear_faults() {
    faults_ = kFaultNone;
    saturated_inputs_ = 0;
    saturated_samples_ = 0;
  }
  bool valid() const { return valid_; }
  const Params& params() const { return params_; }
  const double (&last_command() const)[M] { return last_; }

 private:
  Params params_;
  bool valid_;
  double last_[M];
  unsigned faults_ = kFaultNone;
  unsigned saturated_inputs_ = 0;
  unsigned long saturated_samples_ = 0;
};

}  // namespace stabilis::runtime
