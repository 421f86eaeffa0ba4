// The landing of λ on 1 for the runtime homotopy controller: the planner of
// homotopy/landing_profile.hpp (our rule, not the paper's) without heap, Eigen or exceptions,
// so that the sampled controller lands along the same profile as the continuous one.
//
// p(s), s ∈ [0, T], is the polynomial of degree 2r + 1 (r = r_max) with
//   p^(l)(0) = Λ_l (l < r),  p^(r)(0) = w₀,  p(T) = 1,  p^(l)(T) = 0 (l = 1..r),
// stored as q(σ) = Σ a_k σ^k on σ = s/T. The duration is chosen as in LandingProfile::Plan:
// candidates T₀·2^(k/4), k = −4..16, that do not exceed T_max, and T_max·2^(−k/4), k = 0..8,
// below T₀/2 (T₀ = |1 − λ₀| / |λ̇₀|, λ̇₀ = w₀ for r = 1); among the candidates whose profile is
// monotone (checked at 256 points) the one with the smallest max |p^(r)|, ties within 1 % going
// to the shortest. The only difference from the continuous planner is the linear solve for the
// top r + 1 coefficients (partial instead of full pivoting): rounding-level differences in a.
// Cost: ≤ 30 candidates × 257 points × O(r) — a few tens of microseconds, once per landing.
#pragma once

#include <cmath>

#include "stabilis/runtime/numeric.hpp"

namespace stabilis::runtime {

namespace internal {

// Solves M y = b in place (b becomes y) by Gaussian elimination with partial pivoting, for
// the leading k×k block of M (k ≤ K: storage sized for the largest case, run-time size).
// Returns false for a zero pivot or a non-finite result; M is destroyed.
template <int K>
inline bool SolveSquare(int k, double (&M)[K][K], double* b) {
  for (int c = 0; c < k; ++c) {
    int pivot = c;
    for (int r = c + 1; r < k; ++r)
      if (std::fabs(M[r][c]) > std::fabs(M[pivot][c])) pivot = r;
    if (M[pivot][c] == 0) return false;
    if (pivot != c) {
      for (int j = 0; j < k; ++j) {
        const double t = M[c][j];
        M[c][j] = M[pivot][j];
        M[pivot][j] = t;
      }
      const double t = b[c];
      b[c] = b[pivot];
      b[pivot] = t;
    }
    for (int r = c + 1; r < k; ++r) {
      const double f = M[r][c] / M[c][c];
      for (int j = c; j < k; ++j) M[r][j] -= f * M[c][j];
      b[r] -= f * b[c];
    }
  }
  for (int r = k - 1; r >= 0; --r) {
    double acc = b[r];
    for (int j = r + 1; j < k; ++j) acc -= M[r][j] * b[j];
    b[r] = acc / M[r][r];
    if (!IsFinite(b[r])) return false;
  }
  return true;
}

template <int K>
inline bool SolveSquare(double (&M)[K][K], double (&b)[K]) {
  return SolveSquare<K>(K, M, b);
}

// k!/(k − l)!, 0 when l > k: the l-th derivative of σ^k at σ = 1.
inline double FallingFactorial(int k, int l) {
  if (l > k) return 0;
  double f = 1;
  for (int i = 0; i < l; ++i) f *= k - i;
  return f;
}

}  // namespace internal

// R is the storage (the largest r_max); r ≤ R the chain length actually planned.
template <int R>
struct LandingPlan {
  static_assert(R > 0, "LandingPlan needs r_max >= 1");
  bool ok = false;
  int r = R;                 // r_max of the plan, 1 ≤ r ≤ R
  double T = 0;              // duration, s
  double max_w = 0;          // max |p^(r)| over [0, T]
  double a[2 * R + 2] = {};  // q(σ) = Σ a_k σ^k, k ≤ 2r + 1

  // q^(l)(σ) by Horner's rule.
  double QDerivative(double sigma, int l) const {
    double value = 0;
    for (int k = 2 * r + 1; k >= l; --k)
      value = value * sigma + a[k] * internal::FallingFactorial(k, l);
    return value;
  }
  // p^(l)(s), s clamped to [0, T].
  double Value(double s, int l) const {
    const double sigma = s <= 0 ? 0 : (s >= T ? 1 : s / T);
    return QDerivative(sigma, l) / std::pow(T, l);
  }
};

namespace internal {

template <int R>
inline bool LandingCoefficients(int r, const double* Lambda, double w0, double T,
                                double (&a)[2 * R + 2]) {
  double scale = 1, factorial = 1;  // T^l, l!
  for (int l = 0; l <= r; ++l) {
    if (l > 0) {
      scale *= T;
      factorial *= l;
    }
    a[l] = scale * (l < r ? Lambda[l] : w0) / factorial;
  }
  double M[R + 1][R + 1], rhs[R + 1];
  for (int l = 0; l <= r; ++l) {
    double known = 0;
    for (int k = 0; k <= r; ++k) known += a[k] * FallingFactorial(k, l);
    rhs[l] = (l == 0 ? 1.0 : 0.0) - known;
    for (int j = 0; j <= r; ++j) M[l][j] = FallingFactorial(r + 1 + j, l);
  }
  if (!SolveSquare<R + 1>(r + 1, M, rhs)) return false;
  for (int j = 0; j <= r; ++j) a[r + 1 + j] = rhs[j];
  for (int k = 0; k < 2 * r + 2; ++k)
    if (!IsFinite(a[k])) return false;
  return true;
}

}  // namespace internal

// Plans the landing from the chain Λ = (λ, λ̇, …, λ^(r−1)) and the input w₀ = λ^(r), lasting at
// most max_duration (> 0, may be +inf). plan.ok is false when λ is not moving toward 1, the
// data are not finite, or no candidate duration gives a monotone profile.
// PlanLandingSized plans a chain of run-time length r ≤ R (storage R); PlanLanding<R> is the
// fixed-size form (r = R).
template <int R>
inline LandingPlan<R> PlanLandingSized(int r, const double* Lambda, double w0,
                                       double max_duration) {
  LandingPlan<R> best;
  best.r = r;
  if (!(r >= 1 && r <= R)) return best;
  for (int l = 0; l < r; ++l)
    if (!internal::IsFinite(Lambda[l])) return best;
  if (!internal::IsFinite(w0)) return best;
  const double gap = 1 - Lambda[0];
  const double speed = r == 1 ? w0 : Lambda[1];
  if (!(speed * gap > 0)) return best;
  const double T0 = std::fabs(gap / speed);
  double candidates[30];
  int count = 0;
  for (int k = -4; k <= 16; ++k) {
    const double T = T0 * std::pow(2.0, k / 4.0);
    if (T <= max_duration) candidates[count++] = T;
  }
  if (internal::IsFinite(max_duration)) {
    for (int k = 0; k <= 8; ++k) {
      const double T = max_duration * std::pow(2.0, -k / 4.0);
      if (T < T0 * std::pow(2.0, -1.0)) candidates[count++] = T;
    }
  }
  for (int i = 1; i < count; ++i) {  // insertion sort, ascending
    const double T = candidates[i];
    int j = i - 1;
    for (; j >= 0 && candidates[j] > T; --j) candidates[j + 1] = candidates[j];
    candidates[j + 1] = T;
  }
  constexpr int kSamples = 256;
  for (int c = 0; c < count; ++c) {
    LandingPlan<R> plan;
    plan.r = r;
    plan.T = candidates[c];
    if (!internal::LandingCoefficients<R>(r, Lambda, w0, plan.T, plan.a)) continue;
    bool monotone = true;
    double max_w = 0;
    for (int i = 0; i <= kSamples && monotone; ++i) {
      const double sigma = static_cast<double>(i) / kSamples;
      monotone = gap * plan.QDerivative(sigma, 1) >= -1e-12 * std::fabs(gap);
      const double w = std::fabs(plan.QDerivative(sigma, r)) / std::pow(plan.T, r);
      max_w = w > max_w ? w : max_w;
    }
    if (!monotone) continue;
    if (!best.ok || max_w < 0.99 * best.max_w) {
      plan.ok = true;
      plan.max_w = max_w;
      best = plan;
    }
  }
  return best;
}

template <int R>
inline LandingPlan<R> PlanLanding(const double (&Lambda)[R], double w0, double max_duration) {
  return PlanLandingSized<R>(R, Lambda, w0, max_duration);
}

}  // namespace stabilis::runtime
