// The homotopy-continuation control law of Borisevich & Schullerus (seed 2), eq. (13):
//
//   w = [u; λ^(r_max)] = α τ + A⁺ (v − B),   A ∈ ℝ^{M×(M+1)}, B, v ∈ ℝ^M,
//
// with τ the unit vector spanning ker A, oriented so that det([A; τᵀ]) > 0, and A⁺(v − B) the
// least-norm solution of A w = v − B. Both come from one Householder QR of Aᵀ = Q [R; 0]:
// the last column q of Q spans ker A and [A; qᵀ] = [Rᵀ 0; 0 1] Qᵀ, so
// det([A; qᵀ]) = det R · det Q with det Q = (−1)^(reflections applied). τ's sign is therefore a
// pure function of the current A — no orientation is carried from step to step (an unoriented
// null vector flips at a fold and stalls the continuation). The least-norm term is
// Q [R⁻ᵀ(v − B); 0]: orthogonal, no normal equations.
//
// Rank test: |R_kk| ≤ rank_tol · max |R_jj| (or A = 0) makes A rank deficient: the function then
// returns kFaultSingular and leaves w and tau untouched (the caller holds its last command).
// min |R_kk| / max |R_jj| is returned as a cheap conditioning monitor; it is an upper bound
// of σ_min(A)/σ_max(A) up to a factor √M.
//
// Range: A is scaled by the power of two nearest max |A_ij| before the QR (exact, so w, τ and the
// rank test are unchanged), so entries from denormal to 1e308 neither overflow nor underflow the
// column norms. A result that is still not finite (huge v − B or α, or a tiny A whose A⁺(v − B)
// exceeds the double range) returns kFaultNonFiniteCommand and, like kFaultSingular, leaves
// `out` untouched.
//
// Cost: about 2M²(M+1) flops; no heap. The controller that drives this law from generated
// model functions (seed-2 issue) evaluates A(x, z, Λ) and B(x, z, Λ) and calls this per step.
#pragma once

#include <cmath>

#include "stabilis/runtime/fault.hpp"
#include "stabilis/runtime/numeric.hpp"

namespace stabilis::runtime {

template <int M>
struct HomotopyLawOutput {
  double w[M + 1];    // [u; λ^(r_max)]
  double tau[M + 1];  // oriented unit kernel vector of A
  double conditioning;  // min |R_kk| / max |R_jj| ∈ [0, 1]
};

// HomotopyLawSized is the law for the leading m×(m+1) block of storage sized for MaxM ≥ m
// outputs (a controller whose sizes are known at run time only, as in the simulator);
// HomotopyLaw<M> is the fixed-size form. With m = MaxM both execute the same operations in the
// same order, so they agree bit for bit. m outside [1, MaxM] returns kFaultBadParameters.
template <int MaxM>
unsigned HomotopyLawSized(int m, const double (&A)[MaxM][MaxM + 1], const double* B,
                          const double* v, double alpha, HomotopyLawOutput<MaxM>& out,
                          double rank_tol = 1e-12) {
  static_assert(MaxM > 0, "HomotopyLaw needs at least one output");
  if (!(m >= 1 && m <= MaxM)) return kFaultBadParameters;
  const int M = m, P = m + 1;
  constexpr int kP = MaxM + 1;
  for (int i = 0; i < M; ++i) {
    if (!internal::IsFinite(B[i]) || !internal::IsFinite(v[i])) return kFaultNonFiniteInput;
    for (int j = 0; j < P; ++j)
      if (!internal::IsFinite(A[i][j])) return kFaultNonFiniteInput;
  }
  if (!internal::IsFinite(alpha)) return kFaultBadParameters;

  // Scale: A_s = A·2^(−e), 2^(e−1) ≤ max |A_ij| < 2^e, and (v − B)·2^(−e) below (A_s w = rhs_s).
  double amax = 0;
  for (int i = 0; i < M; ++i)
    for (int j = 0; j < P; ++j) amax = std::fabs(A[i][j]) > amax ? std::fabs(A[i][j]) : amax;
  if (amax == 0) return kFaultSingular;
  int e = 0;
  (void)std::frexp(amax, &e);

  // T = A_sᵀ (P×M), reduced in place to R; reflectors kept in V (column k uses rows k..P-1).
  double T[kP][MaxM];
  for (int i = 0; i < P; ++i)
    for (int j = 0; j < M; ++j) T[i][j] = std::ldexp(A[j][i], -e);
  double V[MaxM][kP] = {};
  bool applied[MaxM] = {};
  int reflections = 0;
  for (int k = 0; k < M; ++k) {
    double norm2 = 0;
    for (int i = k; i < P; ++i) norm2 += T[i][k] * T[i][k];
    const double norm = std::sqrt(norm2);
    if (norm == 0) continue;  // zero column: R_kk = 0, caught by the rank test
    const double diag = T[k][k] >= 0 ? -norm : norm;  // avoids cancellation in v_k
    for (int i = k; i < P; ++i) V[k][i] = T[i][k];
    V[k][k] -= diag;
    double vnorm2 = 0;
    for (int i = k; i < P; ++i) vnorm2 += V[k][i] * V[k][i];
    applied[k] = true;
    ++reflections;
    for (int j = k; j < M; ++j) {
      double dot = 0;
      for (int i = k; i < P; ++i) dot += V[k][i] * T[i][j];
      const double s = 2 * dot / vnorm2;
      for (int i = k; i < P; ++i) T[i][j] -= s * V[k][i];
    }
    for (int i = k + 1; i < P; ++i) T[i][k] = 0;
  }

  double rmax = 0, rmin = 0;
  for (int k = 0; k < M; ++k) {
    const double r = std::fabs(T[k][k]);
    rmax = r > rmax ? r : rmax;
    rmin = (k == 0 || r < rmin) ? r : rmin;
  }
  if (rmax == 0 || rmin <= rank_tol * rmax) return kFaultSingular;

  // y = R⁻ᵀ (v − B)·2^(−e): forward substitution with Rᵀ (lower triangular). Scaling down
  // before the subtraction keeps v − B from overflowing when A is large.
  double y[kP];
  for (int k = 0; k < M; ++k) {
    double acc = e > 0 ? std::ldexp(v[k], -e) - std::ldexp(B[k], -e) : std::ldexp(v[k] - B[k], -e);
    for (int j = 0; j < k; ++j) acc -= T[j][k] * y[j];
    y[k] = acc / T[k][k];
  }
  y[M] = 0;
  // Q·y and Q·e_M, with Q = H_0 H_1 ⋯ H_{M−1}: apply the reflectors last to first.
  double q[kP] = {};
  q[M] = 1;
  for (int k = M - 1; k >= 0; --k) {
    if (!applied[k]) continue;
    double vnorm2 = 0, dq = 0, dy = 0;
    for (int i = k; i < P; ++i) {
      vnorm2 += V[k][i] * V[k][i];
      dq += V[k][i] * q[i];
      dy += V[k][i] * y[i];
    }
    for (int i = k; i < P; ++i) {
      q[i] -= 2 * dq / vnorm2 * V[k][i];
      y[i] -= 2 * dy / vnorm2 * V[k][i];
    }
  }
  double det_sign = (reflections % 2 == 0) ? 1.0 : -1.0;
  for (int k = 0; k < M; ++k) det_sign *= T[k][k] > 0 ? 1.0 : -1.0;
  double qnorm2 = 0;
  for (int i = 0; i < P; ++i) qnorm2 += q[i] * q[i];
  const double scale = det_sign / std::sqrt(qnorm2);  // ‖q‖ = 1 up to rounding
  double tau[kP], w[kP];
  for (int i = 0; i < P; ++i) {
    tau[i] = scale * q[i];
    w[i] = alpha * tau[i] + y[i];
    if (!internal::IsFinite(w[i]) || !internal::IsFinite(tau[i])) return kFaultNonFiniteCommand;
  }
  for (int i = 0; i < P; ++i) {
    out.tau[i] = tau[i];
    out.w[i] = w[i];
  }
  out.conditioning = rmin / rmax;
  return kFaultNone;
}

template <int M>
unsigned HomotopyLaw(const double (&A)[M][M + 1], const double (&B)[M], const double (&v)[M],
                     double alpha, HomotopyLawOutput<M>& out, double rank_tol = 1e-12) {
  return HomotopyLawSized<M>(M, A, B, v, alpha, out, rank_tol);
}

}  // namespace stabilis::runtime
