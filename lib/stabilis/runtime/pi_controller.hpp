// Discrete PI controller with back-calculation anti-windup and bumpless reset:
//
//   e_k = r_k − y_k,   v_k = kp e_k + I_k,   u_k = sat(v_k) ∈ [u_min, u_max],
//   I_{k+1} = I_k + Ts (ki e_k + kt (u_k − v_k))           (forward-Euler integrator)
//
// kt is the back-calculation (tracking) gain in 1/s: while the output saturates the integrator
// is pulled back at rate kt·(u − v), so it does not wind up (Åström & Hägglund, "Advanced PID
// Control", §3.5; kt = ki/kp, i.e. 1/T_i, is their default, kt = 0 disables anti-windup).
// reset(u_now, r, y) sets I so that the next output equals u_now: switching to this loop from
// another one (or from manual) causes no bump.
//
// Non-finite r or y: the last command is held, the integrator is frozen, kFaultNonFiniteInput.
#pragma once

#include "stabilis/runtime/fault.hpp"
#include "stabilis/runtime/numeric.hpp"
#include "stabilis/runtime/state_feedback.hpp"  // kUnlimited

namespace stabilis::runtime {

struct PIParams {
  double kp = 0;              // proportional gain
  double ki = 0;              // integral gain, 1/s
  double kt = 0;              // back-calculation gain, 1/s (0: no anti-windup)
  double sample_period = 0;   // Ts in s, > 0
  double u_min = -kUnlimited;  // output limits
  double u_max = kUnlimited;
};

inline bool IsValid(const PIParams& p) {
  return internal::IsFinite(p.kp) && internal::IsFinite(p.ki) && internal::IsFinite(p.kt) &&
         p.kt >= 0 && internal::IsFinite(p.sample_period) && p.sample_period > 0 &&
         p.u_min <= p.u_max && p.u_min != kUnlimited && p.u_max != -kUnlimited;
}

class PIController {
 public:
  PIController() : PIController(PIParams{}) {}  // invalid (Ts = 0) until assigned
  explicit PIController(const PIParams& params) : params_(params), valid_(IsValid(params)) {
    if (valid_) last_ = internal::Clamp(0.0, params_.u_min, params_.u_max);
  }

  // One step with reference r and measurement y; returns the command, faults in *faults.
  double update(double r, double y, unsigned* faults = nullptr) {
    unsigned f = kFaultNone;
    if (!valid_) {
      f = kFaultBadParameters;
    } else if (!internal::IsFinite(r) || !internal::IsFinite(y)) {
      f = kFaultNonFiniteInput;
    } else {
      const double e = r - y;
      const double v = params_.kp * e + integral_;
      if (!internal::IsFinite(v)) {
        f = kFaultNonFiniteCommand;
      } else {
        const double u = internal::Clamp(v, params_.u_min, params_.u_max);
        if (u != v) f |= kFaultSaturated;
        const double next = integral_ + params_.sample_period * (params_.ki * e + params_.kt * (u - v));
        if (internal::IsFinite(next)) integral_ = next;
        last_ = u;
      }
    }
    faults_ |= f;
    if (faults) *faults = f;
    return last_;
  }

  // Bumpless transfer: the output of update(r, y) will be u_now (clipped to the limits).
  // Ignored (nothing changes) when an argument is not finite or the integrator state it needs
  // is not (huge kp·(r − y)): a non-finite integrator would hold every later command.
  void reset(double u_now, double r, double y) {
    if (!valid_ || !internal::IsFinite(u_now) || !internal::IsFinite(r) ||
        !internal::IsFinite(y))
      return;
    const double u = internal::Clamp(u_now, params_.u_min, params_.u_max);
    const double integral = u - params_.kp * (r - y);
    if (!internal::IsFinite(integral)) return;
    integral_ = integral;
    last_ = u;
  }

  double integral() const { return integral_; }
  double last_command() const { return last_; }
  unsigned faults() const { return faults_; }
  void clear_faults() { faults_ = kFaultNone; }
  bool valid() const { return valid_; }
  const PIParams& params() const { return params_; }

 private:
  PIParams params_;
  bool valid_;
  double integral_ = 0;
  double last_ = 0;
  unsigned faults_ = kFaultNone;
};

}  // namespace stabilis::runtime
