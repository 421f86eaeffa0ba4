// The landing of the homotopy parameter on λ = 1: our rule, not the paper's.
//
// Borisevich & Schullerus stop the continuation "at λ = 1" (Sec. 4) but say nothing about how
// λ stops. With r_max ≥ 2 the chain Λ = (λ, λ̇, …, λ^(r_max−1)) is a state, so λ cannot simply
// be frozen while λ̇ ≠ 0; with r_max = 1 freezing λ with λ̇ ≠ 0 makes ẏ jump by λ̇ (y − η)
// (from eq. (9), H = y once λ ≡ 1). So λ is brought to 1 along a polynomial p(s), s = t − t_L,
// that starts from the current chain and ends at rest:
//
//   p^(l)(0) = Λ_l (l = 0..r−1),   p^(r)(0) = w₀,   p(T) = 1,   p^(l)(T) = 0 (l = 1..r),
//
// with r = r_max and w₀ the current λ^(r) (so the input w = λ^(r) is continuous at the start
// and at the end); 2r + 2 conditions fix p of degree 2r + 1. During the landing the law uses
// w = p^(r)(t − t_L) in place of α τ_λ + (A⁺(v − B))_λ (see homotopy_controller.hpp), which
// keeps H^(r) = v exactly; at s = T the chain is at (1, 0, …, 0) and plain feedback
// linearization (eq. (5)) takes over.
//
// The duration T is chosen from T₀ = |1 − λ₀| / |λ̇₀| (λ̇₀ = w₀ when r = 1) among the
// candidates T₀·2^(k/4), k = −4..16, and T_max·2^(−k/4), k = 0..8, that do not exceed T_max
// (a slow λ is accelerated rather than left to creep): p must be monotone on [0, T] (λ never
// overshoots 1 nor backs away from it; checked at 256 points), and among the monotone ones we
// take the one with the smallest max |p^(r)| (the gentlest input), ties (within 1 %) going to
// the shortest. For
// r = 1 every T ≥ 1.5 T₀ has max |w| = |w₀| (λ decelerates from the start), so the choice is
// the first such candidate, T = 2^(3/4) T₀ ≈ 1.68 T₀.
#pragma once

#include <limits>
#include <string>

#include "stabilis/linalg/dense.hpp"

namespace stabilis::homotopy {

class LandingProfile {
 public:
  LandingProfile() = default;

  // Plans the landing from the chain Lambda (size r ≥ 1) and the input w0 = λ^(r), lasting at
  // most max_duration (> 0, s). ok() is false (with a message) when λ is not moving toward 1
  // (λ̇₀ (1 − λ₀) ≤ 0), or no candidate duration gives a monotone profile.
  static LandingProfile Plan(const Eigen::VectorXd& Lambda, double w0,
                             double max_duration = std::numeric_limits<double>::infinity());

  bool ok() const { return ok_; }
  const std::string& message() const { return message_; }
  int order() const { return r_; }             // r = r_max
  double duration() const { return T_; }       // T (s)
  double max_input() const { return max_w_; }  // max |p^(r)| over [0, T]

  // p^(k)(s) for k ≥ 0, s clamped to [0, T] (beyond T the profile is at rest at 1).
  double Value(double s, int k) const;

 private:
  bool ok_ = false;
  std::string message_;
  int r_ = 0;
  double T_ = 0, max_w_ = 0;
  Eigen::VectorXd a_;  // q(σ) = Σ a_k σ^k on σ = s/T ∈ [0, 1], degree 2r + 1
};

}  // namespace stabilis::homotopy
