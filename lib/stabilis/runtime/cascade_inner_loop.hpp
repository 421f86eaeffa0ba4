// The inner loop of a cascade (Borisevich & Schullerus, Sec. 5.2: the motor's current loops under
// the outer homotopy loop), for the plant states x_I that the outer controller commands:
//
//   ν_j = PI_j(r_j − x̃_{I,j})                      (eq. (33); runtime::PIController, forward Euler)
//   u   = g_I(x̃)⁻¹ (ν − f_I(x̃))                    (decoupling, cf. eq. (31))
//
// where ẋ_I = f_I(x) + g_I(x) u are the inner states' rows of the plant (m_I of them, one plant
// input each, so g_I is square), r the outer controller's commands and x̃ the measured plant
// state. With exact measurements ẋ_I = ν: every term of f_I is cancelled (the paper's (31) only
// cancels the cross-coupling and leaves −x_I/τ₁ and β φ_r/τ_r to the PI).
//
// The model functions come from an Evaluator: evaluate(x, out) writes out = (f_I(x) (m_I values),
// g_I(x) row-major m_I × m_I). `stabilis export` prints it for a cascade spec (InnerModel of the
// generated header); the sampled simulator (homotopy/sampled_simulation.hpp) runs this class over
// the tape that code is printed from, so the simulated inner loop is the exported one bit for bit.
//
// Input limits: each u_i with u_limit_i > 0 is clipped to |u_i| ≤ u_limit_i (kFaultSaturated).
// At a sample that clips, no PI integrates (conditional integration, Åström & Hägglund,
// "Advanced PID Control", §3.5): every integrator keeps its value from before the sample, so
// none winds up while the voltage is saturated. (Tracking ν̂ = f_I + g_I u instead would load
// the integrators with −kp·e and kick the other way when the error drops.)
//
// Faults: a singular or non-finite g_I, or a non-finite solution, holds the last plant input
// (kFaultSingular); the PIs' faults are passed on. No heap, no exceptions.
#pragma once

#include "stabilis/runtime/fault.hpp"
#include "stabilis/runtime/landing_plan.hpp"  // internal::SolveSquare
#include "stabilis/runtime/numeric.hpp"
#include "stabilis/runtime/pi_controller.hpp"

namespace stabilis::runtime {

template <int MaxM>
struct BasicCascadeInnerParams {
  int inputs = 0;              // m_I: inner states, one plant input each, 1 ≤ m_I ≤ MaxM
  int states = 0;              // n: plant states (the length of the measured x)
  int inner_state[MaxM] = {};  // index in x of each inner state, 0 ≤ · < n
  double kp[MaxM] = {};        // PI gains per inner state
  double ki[MaxM] = {};        // 1/s
  double sample_period = 0;    // Ts in s, > 0 (the outer controller's)
  double u_limit[MaxM] = {};   // |u_i| ≤ u_limit_i when > 0; 0: no limit
};

template <int MaxM>
inline bool IsValid(const BasicCascadeInnerParams<MaxM>& p) {
  if (p.inputs < 1 || p.inputs > MaxM || p.states < p.inputs) return false;
  if (!internal::IsFinite(p.sample_period) || !(p.sample_period > 0)) return false;
  for (int j = 0; j < p.inputs; ++j) {
    if (p.inner_state[j] < 0 || p.inner_state[j] >= p.states) return false;
    if (!internal::IsFinite(p.kp[j]) || !internal::IsFinite(p.ki[j])) return false;
    if (!(p.u_limit[j] >= 0)) return false;  // also rejects NaN
  }
  return true;
}

template <class Evaluator, int MaxM>
class BasicCascadeInnerLoop {
 public:
  using Params = BasicCascadeInnerParams<MaxM>;

  BasicCascadeInnerLoop(const Params& params, Evaluator evaluate)
      : params_(params), evaluate_(evaluate), valid_(IsValid(params)) {
    if (!valid_) return;
    for (int j = 0; j < params_.inputs; ++j) {
      PIParams pp;
      pp.kp = params_.kp[j];
      pp.ki = params_.ki[j];
      pp.sample_period = params_.sample_period;
      pi_[j] = PIController(pp);
    }
  }

  // r: m_I references, x: n measured plant states, u: m_I plant inputs (the last ones are held
  // on a fault). Returns the faults of this sample.
  unsigned update(const double* r, const double* x, double* u) {
    if (!valid_) {
      faults_ |= kFaultBadParameters;
      for (int i = 0; i < params_.inputs && i < MaxM; ++i) u[i] = u_[i];
      return kFaultBadParameters;
    }
    const int m = params_.inputs;
    double out[MaxM + MaxM * MaxM];
    evaluate_(x, out);
    double G[MaxM][MaxM], rhs[MaxM];
    unsigned faults = kFaultNone;
    double integral_before[MaxM];
    for (int j = 0; j < m; ++j) {
      unsigned f = kFaultNone;
      integral_before[j] = pi_[j].integral();
      const double nu = pi_[j].update(r[j], x[params_.inner_state[j]], &f);
      faults |= f;
      rhs[j] = nu - out[j];
      for (int i = 0; i < m; ++i) G[j][i] = out[m + j * m + i];
    }
    if (internal::SolveSquare<MaxM>(m, G, rhs)) {
      bool clipped = false;
      for (int i = 0; i < m; ++i) {
        const double limit = params_.u_limit[i] > 0 ? params_.u_limit[i] : kUnlimited;
        const double v = internal::Clamp(rhs[i], -limit, limit);
        clipped = clipped || v != rhs[i];
        u_[i] = v;
      }
      if (clipped) {  // conditional integration: undo this sample's integration
        faults |= kFaultSaturated;
        for (int j = 0; j < m; ++j) {
          const double e = r[j] - x[params_.inner_state[j]];
          pi_[j].reset(params_.kp[j] * e + integral_before[j], r[j], x[params_.inner_state[j]]);
        }
      }
    } else {
      faults |= kFaultSingular;  // hold the last plant input
    }
    for (int i = 0; i < m; ++i) u[i] = u_[i];
    faults_ |= faults;
    return faults;
  }

  // Back to the start: integrators and held inputs at zero, faults cleared.
  void reset() {
    for (int j = 0; j < MaxM; ++j) {
      pi_[j] = PIController(pi_[j].params());
      u_[j] = 0;
    }
    faults_ = kFaultNone;
  }

  bool valid() const { return valid_; }
  unsigned faults() const { return faults_; }
  const Params& params() const { return params_; }
  const PIController& pi(int j) const { return pi_[j]; }

 private:
  Params params_;
  Evaluator evaluate_;
  bool valid_;
  PIController pi_[MaxM];
  double u_[MaxM] = {};
  unsigned faults_ = kFaultNone;
};

namespace internal {

template <class InnerModel>
struct StaticInnerEvaluator {
  void operator()(const double* x, double* out) const { InnerModel::Evaluate(x, out); }
};

}  // namespace internal

// The inner loop of one exported cascade (sizes as constexpr in InnerModel: kStates = n,
// kInputs = m_I).
template <class InnerModel>
class CascadeInnerLoop
    : public BasicCascadeInnerLoop<internal::StaticInnerEvaluator<InnerModel>, InnerModel::kInputs> {
  using Base =
      BasicCascadeInnerLoop<internal::StaticInnerEvaluator<InnerModel>, InnerModel::kInputs>;

 public:
  static constexpr int N = InnerModel::kStates;
  static constexpr int M = InnerModel::kInputs;
  using Params = BasicCascadeInnerParams<M>;

  explicit CascadeInnerLoop(const Params& params)
      : Base(params, internal::StaticInnerEvaluator<InnerModel>()) {}

  unsigned update(const double (&r)[M], const double (&x)[N], double (&u)[M]) {
    return Base::update(r, x, u);
  }
};

}  // namespace stabilis::runtime
