// The sampled homotopy-continuation controller of Borisevich & Schullerus (seed 2) for the
// embedded runtime: the law (13) (runtime/homotopy_law.hpp) over generated model functions
// (`stabilis export SPEC.yaml --format cpp-header`), with its own states z and Λ integrated
// over the sample period, and the switching rule of the continuous controller
// (homotopy/homotopy_simulation.hpp, rules 1-5) ported to sampled time.
//
// Model (what the exported header's `Model` struct provides; sizes as constexpr):
//   kStates n, kInputs m (= number of outputs), kCompanion Σ r_j, kRMax r_max,
//   kRelativeDegree[m], and
//   static void Evaluate(const double* in, double* out) noexcept
//     in  = (x (n), z (Σ r_j), Λ (r_max)),
//     out = (A row-major m×(m+1) (eq. (11)), B (m), H_j^(k) for k < r_j stacked like z),
//   the symbolic Lie-derivative expressions of homotopy/homotopy_system.hpp printed as C++
//   from the tape the continuous simulator evaluates (model/tape_codegen.hpp).
//
// One update() at sample t_k = k·Ts, measured x_k, controller state (z_k, Λ_k):
//   A, B, H = Model::Evaluate(x_k, z_k, Λ_k),   v_j = −Σ_{k<r_j} c_k H_j^(k) (outer loop)
//   kHomotopy  [u; w] = α τ + A⁺(v − B)                    eq. (13), one QR of Aᵀ
//   kLanding   w from the landing profile below, u = A_u⁻¹(v − B − a_λ w)
//   kPlain     Λ ≡ (1, 0, …, 0), w = 0, u = A_u⁻¹(v − B) = A(x)⁻¹(v − B(x))   eq. (5)
// (A = [A_u a_λ]); u is sent and held (zero-order hold) until t_{k+1}, and (z, Λ) is advanced
// to t_{k+1} exactly: both are integrator chains q^(r) = input with the input held, so
//   q_i(t_{k+1}) = Σ_{l=0}^{r−1−i} q_{i+l}(t_k) Ts^l / l! + input · Ts^(r−i) / (r−i)!
// — the companion is driven by the u the plant really receives. No other discretisation
// error enters the controller's states; the closed loop's error is the hold of u (O(Ts)).
//
// Switching (the continuous rule, homotopy_simulation.hpp, evaluated at the samples):
//   1. Start in kHomotopy with z = 0, Λ = 0 (Theorem 1).
//   2. Landing: at a sample with |1 − λ| ≤ landing_band, λ moving toward 1 (w·(1 − λ) > 0
//      for r_max = 1, λ̇·(1 − λ) > 0 otherwise), c(A_u) ≥ enter_conditioning, and the plain law
//      at Λ = (1, 0, …) well defined (c(A(x)) ≥ enter_conditioning, |u_plain,i| ≤
//      u_margin·u_max_i), λ is brought to 1 along the polynomial p(s) of
//      homotopy/landing_profile.hpp: p^(l)(0) = Λ_l, p^(r)(0) = w₀, p(T) = 1, p^(l)(T) = 0,
//      with T ≤ 1/α chosen by the continuous planner's rule (runtime/landing_plan.hpp: the
//      monotone candidate with the gentlest p^(r)). The held w over [t_k, t_{k+1}] is
//      (p^(r−1)(s_{k+1}) − Λ_{r−1}(t_k)) / Ts, so the top of the λ chain follows the profile
//      at the samples (for r_max = 1, λ itself: it reaches 1 exactly). The landing is
//      abandoned for kHomotopy when c(A_u) < leave_conditioning or some |u_plain,i| > u_max_i.
//   3. Arrival: at the first sample with s ≥ T the chain is set to (1, 0, …, 0) (for r_max = 1
//      it is already there) and the controller is plain FL.
//   4. Leaving plain FL: when c(A(x)) < leave_conditioning or some |u_i| > u_max_i, restart
//      the continuation with z = 0, Λ = 0 from the current x (ReentryRule::kRestart).
//   5. λ ≥ 0: if λ falls below 0 it is held at 0 and kFaultHomotopyReturned is raised (the
//      continuous simulator stops the run there).
// Outer loop: v_j = −Σ_k c_k H_j^(k), optionally with the integral term −k_I ξ_j, ξ_j = ∫ H_j^(0)
// advanced by Ts·H_j^(0) per sample (a PI outer loop as the paper's eq. (37) for r = 1); ξ is
// reset with z and Λ at a restart (rule 4).
// An abandoned landing is retried no sooner than landing_retry_delay later (doubled per
// consecutive abandonment, as the continuous rule); after max_switches mode changes no landing
// starts (kFaultTooManySwitches), where the continuous simulator ends its run.
// A measured-output perturbation Δy enters as in the continuous controller (update's dy).
// Rule 6 ("never arrives") raises kFaultNeverArrives (the controller goes on: stopping is a
// supervisor's decision), from the measured x and the output recovered from H^(0).
//
// Conditioning monitor, as in homotopy_controller.hpp: c(M) = σ_min(M) / max(σ_max(M), σ_ref)
// for the m×m matrices A_u and A(x), σ² from a cyclic Jacobi eigen-decomposition of MᵀM.
//
// Faults per update() (and sticky until clear_faults()): kFaultNonFiniteInput (x not finite:
// the last command is held and the internal states advance with it, since the plant keeps
// receiving it), kFaultNonFiniteCommand (A, B, H or the command not finite at this state:
// likewise held), kFaultSingular (rank A < m in kHomotopy, condition (12) fails: held; a
// singular or ill-conditioned A_u in kLanding / kPlain is no fault but rule 2's abandonment or
// rule 4's restart), kFaultBadParameters, kFaultHomotopyReturned, kFaultTooManySwitches (at
// every kHomotopy sample once the budget is spent), kFaultOverLimit (some |u_i| > u_max_i was
// sent: the law (13) is not clipped, since clipping would break the continuation, but it is
// never silent either; over_limit_inputs() says which inputs, over_limit_samples() how often).
// Before the first valid update the held command is u = 0, w = 0.
//
// Sizes: HomotopyController<Model> has the exported model's sizes as constants;
// BasicHomotopyController is the same code over storage bounds with the sizes given at run time
// (HomotopyShape) and any evaluator of the model functions; the simulator runs that form over
// the tape the exported header is printed from.
//
// Cost per update: one or two evaluations of the generated functions (two while a landing is
// being considered or flown), O(m³) for the QR, the square solve and the Jacobi sweeps; no heap.
#pragma once

#include <cmath>

#include "stabilis/runtime/fault.hpp"
#include "stabilis/runtime/homotopy_law.hpp"
#include "stabilis/runtime/landing_plan.hpp"
#include "stabilis/runtime/numeric.hpp"

namespace stabilis::runtime {

enum class HomotopyMode { kHomotopy, kLanding, kPlain };

inline const char* HomotopyModeToString(HomotopyMode mode) {
  switch (mode) {
    case HomotopyMode::kHomotopy:
      return "homotopy";
    case HomotopyMode::kLanding:
      return "landing";
    case HomotopyMode::kPlain:
      return "plain";
  }
  return "unknown";
}

// The switching rule's defaults, in one place: the runtime controller's parameters below, the
// continuous simulator's homotopy::SwitchingOptions and the report's description of the rule all
// take them from here.
struct SwitchingDefaults {
  static constexpr double kLandingBand = 0.02;           // δ: landing starts inside |1 − λ| ≤ δ
  static constexpr double kEnterConditioning = 1e-2;     // landing needs c(A_u), c(A(x)) ≥ this
  static constexpr double kLeaveConditioning = 1e-3;     // landing / plain FL end below this
  static constexpr double kSingularConditioning = 1e-6;  // plain FL alone fails below this
  static constexpr double kUMargin = 0.9;                // landing needs |u_plain,i| ≤ this·u_max,i
  static constexpr int kMaxSwitches = 200;               // mode changes before no landing starts
};

// Storage for MaxM outputs and r_max ≤ MaxR; HomotopyControllerParams<Model> is the form sized
// for one exported model.
template <int MaxM, int MaxR>
struct BasicHomotopyControllerParams {
  double alpha;                      // α > 0 of eq. (13)
  double outer_gain[MaxR];           // c_0..c_{r_max−1}, finite
  double u_max[MaxM];                // > 0 (may be +inf): |u_i| bound of plain FL
  double sample_period;              // Ts > 0, s
  double sigma_ref;                  // > 0: scale of the conditioning monitor
  double landing_band = SwitchingDefaults::kLandingBand;              // δ ∈ (0, 1)
  double enter_conditioning = SwitchingDefaults::kEnterConditioning;  // landing needs c ≥ this
  double leave_conditioning = SwitchingDefaults::kLeaveConditioning;  // ∈ (0, enter): landing / plain FL end below
  double u_margin = SwitchingDefaults::kUMargin;                      // ∈ (0, 1]
  double rank_tol = 1e-12;           // HomotopyLaw's rank test, ∈ [0, 1)
  // k_I ≥ 0 of the outer loop's integral term (a PI outer loop, the paper's eq. (37)):
  // v_j = −k_I ξ_j − Σ_k c_k H_j^(k), ξ_j = ∫ H_j^(0) (forward Euler over the samples).
  double outer_integral_gain = 0;
  // After an abandoned landing no landing starts for this long (s, ≥ 0; 0: 1/α), doubled after
  // each consecutive abandonment (2^12 at most) and back to once at an arrival (rule 2's retry).
  double landing_retry_delay = 0;
  // Mode changes (landing starts, abandonments, arrivals, restarts) after which no landing
  // starts any more, ≥ 1 (kFaultTooManySwitches; reset() renews the budget).
  int max_switches = SwitchingDefaults::kMaxSwitches;
  // Rule 6, "never arrives": kFaultNeverArrives while in kHomotopy the measured state has moved
  // by at most rest_rate·max(1, ‖x‖∞)·Ts per sample (1/s, ≥ 0) and the output, recovered as
  // y = (H^(0) − (1 − λ)η)/λ (λ ≥ 0.01), is off its set point by more than 1e-6, for
  // rest_window (s, ≥ 0; 0: 10/α). Measurement noise above the rest rate keeps it quiet.
  double rest_rate = 1e-4;
  double rest_window = 0;
};

template <class Model>
using HomotopyControllerParams = BasicHomotopyControllerParams<Model::kInputs, Model::kRMax>;

// Valid for m ≤ MaxM outputs and r_max ≤ MaxR.
template <int MaxM, int MaxR>
inline bool IsValid(const BasicHomotopyControllerParams<MaxM, MaxR>& p, int m = MaxM,
                    int r_max = MaxR) {
  auto positive = [](double v) { return v > 0 && internal::IsFinite(v); };
  if (!(m >= 1 && m <= MaxM && r_max >= 1 && r_max <= MaxR)) return false;
  if (!positive(p.alpha) || !positive(p.sample_period) || !positive(p.sigma_ref)) return false;
  for (int k = 0; k < r_max; ++k)
    if (!internal::IsFinite(p.outer_gain[k])) return false;
  for (int i = 0; i < m; ++i)
    if (!(p.u_max[i] > 0)) return false;  // also rejects NaN
  if (!(p.landing_band > 0 && p.landing_band < 1)) return false;
  if (!(p.leave_conditioning > 0 && p.leave_conditioning < p.enter_conditioning)) return false;
  if (!(p.enter_conditioning <= 1)) return false;
  if (!(p.u_margin > 0 && p.u_margin <= 1)) return false;
  if (!(p.rank_tol >= 0 && p.rank_tol < 1)) return false;
  if (!(p.outer_integral_gain >= 0 && internal::IsFinite(p.outer_integral_gain))) return false;
  if (!(p.landing_retry_delay >= 0 && internal::IsFinite(p.landing_retry_delay))) return false;
  if (!(p.max_switches >= 1)) return false;
  if (!(p.rest_rate >= 0 && internal::IsFinite(p.rest_rate))) return false;
  if (!(p.rest_window >= 0 && internal::IsFinite(p.rest_window))) return false;
  return true;
}

namespace internal {

// c(M) = σ_min / max(σ_max, sigma_ref) of the leading k×k block of M (storage K ≥ k); the
// squared singular values are the eigenvalues of MᵀM, found by cyclic Jacobi rotations (at
// most 30 sweeps; k is small).
template <int K>
inline double Conditioning(int k, const double (&M)[K][K], double sigma_ref) {
  double S[K][K] = {};  // zeroed: with k = 0 the extremes below read S[0][0]
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) {
      double acc = 0;
      for (int l = 0; l < k; ++l) acc += M[l][i] * M[l][j];
      S[i][j] = acc;
    }
  for (int sweep = 0; sweep < 30; ++sweep) {
    double off = 0, diag = 0;
    for (int i = 0; i < k; ++i) {
      diag += S[i][i] * S[i][i];
      for (int j = i + 1; j < k; ++j) off += S[i][j] * S[i][j];
    }
    if (off <= 1e-32 * diag) break;
    for (int p = 0; p < k; ++p)
      for (int q = p + 1; q < k; ++q) {
        if (S[p][q] == 0) continue;
        const double theta = (S[q][q] - S[p][p]) / (2 * S[p][q]);
        const double t =
            (theta >= 0 ? 1.0 : -1.0) / (std::fabs(theta) + std::sqrt(theta * theta + 1));
        const double cs = 1 / std::sqrt(t * t + 1), sn = t * cs;
        for (int c = 0; c < k; ++c) {  // S ← Jᵀ S J
          const double a = S[c][p], b = S[c][q];
          S[c][p] = cs * a - sn * b;
          S[c][q] = sn * a + cs * b;
        }
        for (int c = 0; c < k; ++c) {
          const double a = S[p][c], b = S[q][c];
          S[p][c] = cs * a - sn * b;
          S[q][c] = sn * a + cs * b;
        }
      }
  }
  double lo = S[0][0], hi = S[0][0];
  for (int i = 1; i < k; ++i) {
    lo = S[i][i] < lo ? S[i][i] : lo;
    hi = S[i][i] > hi ? S[i][i] : hi;
  }
  if (!IsFinite(lo) || !IsFinite(hi)) return 0;
  const double smin = std::sqrt(lo > 0 ? lo : 0), smax = std::sqrt(hi > 0 ? hi : 0);
  return smin / (smax > sigma_ref ? smax : sigma_ref);
}

template <int K>
inline double Conditioning(const double (&M)[K][K], double sigma_ref) {
  return Conditioning<K>(K, M, sigma_ref);
}

}  // namespace internal

// The sizes of one homotopy model at run time: n states, m outputs (= inputs), the relative
// degrees r_j, nz = Σ r_j and r_max = max r_j.
template <int MaxM>
struct HomotopyShape {
  int n = 0, m = 0, nz = 0, r_max = 0;
  int relative_degree[MaxM] = {};
};

// The controller over storage for at most MaxN states, MaxM outputs, MaxNZ companion states and
// r_max ≤ MaxR, for a model whose sizes are known at run time (the simulator runs it over the
// interpreted tape, with the same instructions the exported header compiles). `Evaluator` is a
// copyable callable `void(const double* in, double* out) const` with the layout of
// Model::Evaluate above. HomotopyController<Model> below is this class sized exactly for one
// exported model; with exact sizes every loop runs the same operations in the same order, so the
// two forms compute the same bits. A shape that does not fit the storage, or whose nz and r_max
// are not Σ r_j and max r_j, makes the controller invalid (kFaultBadParameters on every update).
// kExactSizes: the shape is exactly the storage (n = MaxN, …), so the loop bounds are constants.
template <class Evaluator, int MaxN, int MaxM, int MaxNZ, int MaxR, bool kExactSizes = false>
class BasicHomotopyController {
 public:
  static_assert(MaxN > 0 && MaxM > 0 && MaxR > 0 && MaxNZ >= MaxM,
                "HomotopyController: bad storage sizes");
  using Params = BasicHomotopyControllerParams<MaxM, MaxR>;
  using Shape = HomotopyShape<MaxM>;

  BasicHomotopyController(const Params& params, const Shape& shape, const Evaluator& evaluate)
      : params_(params), shape_(shape), evaluate_(evaluate) {
    valid_ = ShapeFits(shape) && IsValid(params, shape.m, shape.r_max) &&
             (!kExactSizes || (shape.n == MaxN && shape.m == MaxM && shape.nz == MaxNZ &&
                               shape.r_max == MaxR));
    reset();
  }

  // Theorem 1's start: z = 0, Λ = 0, ξ = 0, kHomotopy, held command 0. Faults are kept.
  void reset() {
    for (double& v : z_) v = 0;
    for (double& v : Lambda_) v = 0;
    for (double& v : command_) v = 0;
    for (double& v : integral_) v = 0;
    mode_ = HomotopyMode::kHomotopy;
    landing_ = LandingPlan<MaxR>();
    landing_s_ = 0;
    for (double& v : tau_) v = 0;
    conditioning_ = 0;
    retry_samples_ = 0;
    abandoned_ = 0;
    switches_ = 0;
    rest_samples_ = 0;
    have_previous_ = false;
  }

  // One sample: the command u (m values, held until the next call) for the measurement x (n
  // values); advances (z, Λ, ξ) by one sample period. Returns this call's faults. dy (m values,
  // or null): a measured-output perturbation Δy, the controller acting on y + Δy (Borisevich &
  // Schullerus Sec. 5.1's robustness test) as the continuous controller does: H_j^(k) += λ^(k) Δy_j
  // for k < r_j and λ^(r_j) Δy_j added to A's λ column (r_j = r_max) or to B_j (Δy held constant
  // over the sample, its derivatives not fed back).
  unsigned update(const double* x, double* u, const double* dy = nullptr) {
    dy_ = dy;
    unsigned faults = kFaultNone;
    bool finite = true;
    for (int i = 0; i < n_(); ++i) finite = finite && internal::IsFinite(x[i]);
    if (!valid_) {
      faults = kFaultBadParameters;
    } else if (!finite) {
      faults = kFaultNonFiniteInput;
    } else {
      faults = Compute(x);
      for (int i = 0; i < n_(); ++i) x_previous_[i] = x[i];
      have_previous_ = true;
    }
    if (valid_) faults |= Advance();
    unsigned over = 0;
    for (int i = 0; i < m_(); ++i) {
      u[i] = command_[i];
      if (valid_ && !(std::fabs(u[i]) <= params_.u_max[i])) over |= InputBit(i);
    }
    if (over != 0) {
      faults |= kFaultOverLimit;
      over_limit_inputs_ |= over;
      ++over_limit_samples_;
    }
    faults_ |= faults;
    dy_ = nullptr;
    return faults;
  }

  HomotopyMode mode() const { return mode_; }
  double lambda() const { return Lambda_[0]; }
  const double (&z() const)[MaxNZ] { return z_; }
  const double (&Lambda() const)[MaxR] { return Lambda_; }
  // [u; w] held over the current sample (w = λ^(r_max)): entries 0..m.
  const double (&command() const)[MaxM + 1] { return command_; }
  const double (&tau() const)[MaxM + 1] { return tau_; }  // τ of the last kHomotopy sample
  // ξ_j = ∫ H_j^(0) of the outer loop's integral term (0 without one).
  const double (&integral() const)[MaxM] { return integral_; }
  double conditioning() const { return conditioning_; }   // c(A_u) at the last valid sample
  double landing_duration() const { return landing_.T; }  // T of the current/last landing
  int arrivals() const { return arrivals_; }
  int restarts() const { return restarts_; }
  int switches() const { return switches_; }  // mode changes since reset()
  unsigned faults() const { return faults_; }
  // The inputs sent above their u_max (InputBit(i) for input i) and the number of samples that
  // sent any, since construction / clear_faults().
  unsigned over_limit_inputs() const { return over_limit_inputs_; }
  unsigned long over_limit_samples() const { return over_limit_samples_; }
  void clear_faults() {
    faults_ = kFaultNone;
    over_limit_inputs_ = 0;
    over_limit_samples_ = 0;
  }
  bool valid() const { return valid_; }
  const Params& params() const { return params_; }
  const Shape& shape() const { return shape_; }

 private:
  static constexpr int kIn = MaxN + MaxNZ + MaxR;
  int n_() const { return kExactSizes ? MaxN : shape_.n; }
  int m_() const { return kExactSizes ? MaxM : shape_.m; }
  int nz_() const { return kExactSizes ? MaxNZ : shape_.nz; }
  int r_() const { return kExactSizes ? MaxR : shape_.r_max; }
  static constexpr int kOut = MaxM * (MaxM + 1) + MaxM + MaxNZ;

  struct Functions {
    double A[MaxM][MaxM + 1], B[MaxM], v[MaxM], H0[MaxM];  // H0: H_j^(0)
    bool finite;
  };

  static bool ShapeFits(const Shape& shape) {
    if (!(shape.n >= 1 && shape.n <= MaxN && shape.m >= 1 && shape.m <= MaxM)) return false;
    int nz = 0, r_max = 0;
    for (int j = 0; j < shape.m; ++j) {
      const int r = shape.relative_degree[j];
      if (!(r >= 1)) return false;
      nz += r;
      r_max = r > r_max ? r : r_max;
    }
    return nz == shape.nz && r_max == shape.r_max && nz <= MaxNZ && r_max <= MaxR;
  }

  void Evaluate(const double* x, const double* z, const double* Lambda, Functions& f) const {
    const int n = n_(), m = m_(), nz = nz_(), r = r_();
    double in[kIn], out[kOut];
    for (int i = 0; i < n; ++i) in[i] = x[i];
    for (int i = 0; i < nz; ++i) in[n + i] = z[i];
    for (int l = 0; l < r; ++l) in[n + nz + l] = Lambda[l];
    evaluate_(in, out);
    int at = 0;
    for (int j = 0; j < m; ++j)
      for (int i = 0; i <= m; ++i) f.A[j][i] = out[at++];
    for (int j = 0; j < m; ++j) f.B[j] = out[at++];
    double* H = out + at;
    if (dy_ != nullptr) {  // the controller measures y + Δy (see update)
      int o = 0;
      for (int j = 0; j < m; ++j) {
        const int rj = shape_.relative_degree[j];
        for (int k = 0; k < rj; ++k) H[o + k] += Lambda[k] * dy_[j];
        if (rj == r) {
          f.A[j][m] += dy_[j];
        } else {
          f.B[j] += Lambda[rj] * dy_[j];
        }
        o += rj;
      }
    }
    int offset = 0;
    for (int j = 0; j < m; ++j) {
      double vj = 0;
      for (int k = 0; k < shape_.relative_degree[j]; ++k)
        vj -= params_.outer_gain[k] * H[offset + k];
      if (params_.outer_integral_gain != 0) vj -= params_.outer_integral_gain * integral_[j];
      f.v[j] = vj;
      f.H0[j] = H[offset];
      offset += shape_.relative_degree[j];
    }
    f.finite = true;
    const int outputs = m * (m + 1) + m + nz;
    for (int i = 0; i < outputs; ++i) f.finite = f.finite && internal::IsFinite(out[i]);
  }

  // u = A_u⁻¹(v − B − a_λ w); false if A_u is singular or the result not finite.
  bool SquareLaw(const Functions& f, double w, double* u) const {
    const int m = m_();
    double Au[MaxM][MaxM];
    for (int j = 0; j < m; ++j) {
      for (int i = 0; i < m; ++i) Au[j][i] = f.A[j][i];
      u[j] = f.v[j] - f.B[j] - f.A[j][m] * w;
    }
    return internal::SolveSquare<MaxM>(m, Au, u);
  }

  double SquareConditioning(const Functions& f) const {
    const int m = m_();
    double Au[MaxM][MaxM];
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i) Au[j][i] = f.A[j][i];
    return internal::Conditioning<MaxM>(m, Au, params_.sigma_ref);
  }

  // The plain law at Λ = (1, 0, …, 0): c(A(x)) and whether |u_plain| ≤ margin · u_max.
  bool PlainAcceptable(const double* x, double margin, double threshold) const {
    double plain[MaxR] = {};
    plain[0] = 1;
    Functions f;
    Evaluate(x, z_, plain, f);
    if (!f.finite || SquareConditioning(f) < threshold) return false;
    double u[MaxM];
    if (!SquareLaw(f, 0, u)) return false;
    for (int i = 0; i < m_(); ++i)
      if (!(std::fabs(u[i]) <= margin * params_.u_max[i])) return false;
    return true;
  }

  // Rule 2's profile from the current chain and w₀ (landing_plan.hpp), at most 1/α long.
  bool PlanLandingFrom(double w0) {
    const LandingPlan<MaxR> plan =
        PlanLandingSized<MaxR>(r_(), Lambda_, w0, 1 / params_.alpha);
    if (!plan.ok) return false;
    landing_ = plan;
    landing_s_ = 0;
    return true;
  }

  void SetPlainChain() {
    Lambda_[0] = 1;
    for (int l = 1; l < r_(); ++l) Lambda_[l] = 0;
  }

  // The sample's command is final: its H^(0) feeds the outer integral in Advance().
  void Accept(const Functions& f) {
    for (int j = 0; j < m_(); ++j) H0_[j] = f.H0[j];
    h0_fresh_ = true;
  }

  unsigned Compute(const double* x) {
    const int m = m_(), R = r_();
    unsigned faults = kFaultNone;
    Functions f;
    if (mode_ != HomotopyMode::kHomotopy) rest_samples_ = 0;  // rule 6 counts in kHomotopy only
    if (mode_ == HomotopyMode::kLanding && landing_s_ >= landing_.T) {  // rule 3: arrival
      SetPlainChain();
      mode_ = HomotopyMode::kPlain;
      ++arrivals_;
      ++switches_;
      abandoned_ = 0;
    }
    if (mode_ == HomotopyMode::kPlain) {
      Evaluate(x, z_, Lambda_, f);
      if (!f.finite) return kFaultNonFiniteCommand;
      double u[MaxM];
      conditioning_ = SquareConditioning(f);
      bool keep = conditioning_ >= params_.leave_conditioning && SquareLaw(f, 0, u);
      for (int i = 0; keep && i < m; ++i) keep = std::fabs(u[i]) <= params_.u_max[i];
      if (keep) {
        for (int i = 0; i < m; ++i) command_[i] = u[i];
        command_[m] = 0;
        Accept(f);
        return kFaultNone;
      }
      for (double& v : z_) v = 0;  // rule 4: restart the continuation from the current x
      for (double& v : Lambda_) v = 0;
      for (double& v : integral_) v = 0;
      mode_ = HomotopyMode::kHomotopy;
      ++restarts_;
      ++switches_;
    }
    Evaluate(x, z_, Lambda_, f);
    if (!f.finite) return kFaultNonFiniteCommand;
    conditioning_ = SquareConditioning(f);
    if (mode_ == HomotopyMode::kLanding) {
      const double s_next = landing_s_ + params_.sample_period;
      const double w = (landing_.Value(s_next, R - 1) - Lambda_[R - 1]) / params_.sample_period;
      double u[MaxM];
      if (conditioning_ >= params_.leave_conditioning && SquareLaw(f, w, u) &&
          PlainAcceptable(x, 1.0, params_.leave_conditioning)) {
        for (int i = 0; i < m; ++i) command_[i] = u[i];
        command_[m] = w;
        Accept(f);
        return kFaultNone;
      }
      mode_ = HomotopyMode::kHomotopy;  // rule 2: landing abandoned, retried after the delay
      ++switches_;
      const double delay =
          (params_.landing_retry_delay > 0 ? params_.landing_retry_delay : 1 / params_.alpha) *
          static_cast<double>(1L << (abandoned_ < 12 ? abandoned_ : 12));
      ++abandoned_;
      retry_samples_ = static_cast<long>(std::ceil(delay / params_.sample_period - 1e-9));
    }
    HomotopyLawOutput<MaxM> law;
    const unsigned law_faults =
        HomotopyLawSized<MaxM>(m, f.A, f.B, f.v, params_.alpha, law, params_.rank_tol);
    if (law_faults != kFaultNone) return law_faults;
    for (int i = 0; i <= m; ++i)
      if (!internal::IsFinite(law.w[i])) return kFaultNonFiniteCommand;
    for (int i = 0; i <= m; ++i) {
      command_[i] = law.w[i];
      tau_[i] = law.tau[i];
    }
    Accept(f);
    const double lambda = Lambda_[0];
    const double toward = (R == 1 ? law.w[m] : Lambda_[1]) * (1 - lambda);
    const bool may_land = retry_samples_ <= 0 && switches_ < params_.max_switches;
    if (switches_ >= params_.max_switches) faults |= kFaultTooManySwitches;
    if (NeverArrives(x, f)) faults |= kFaultNeverArrives;
    if (may_land && std::fabs(1 - lambda) <= params_.landing_band && toward > 0 &&
        conditioning_ >= params_.enter_conditioning &&
        PlainAcceptable(x, params_.u_margin, params_.enter_conditioning) &&
        PlanLandingFrom(law.w[m])) {
      // Rule 2: the landing starts bumplessly (p^(r)(0) = w₀); the first held w already
      // follows the profile over this sample.
      mode_ = HomotopyMode::kLanding;
      ++switches_;
      const double w =
          (landing_.Value(params_.sample_period, R - 1) - Lambda_[R - 1]) / params_.sample_period;
      double u[MaxM];
      if (SquareLaw(f, w, u)) {
        for (int i = 0; i < m; ++i) command_[i] = u[i];
        command_[m] = w;
      }
    }
    return faults;
  }

  // Rule 6 at a kHomotopy sample (see the parameters): counts the samples at rest away from the
  // set point, true once they span rest_window.
  bool NeverArrives(const double* x, const Functions& f) {
    const double Ts = params_.sample_period, lambda = Lambda_[0];
    bool stuck = have_previous_ && lambda >= 0.01;
    if (stuck) {
      double rate = 0, size = 1;
      for (int i = 0; i < n_(); ++i) {
        const double d = std::fabs(x[i] - x_previous_[i]) / Ts;
        rate = d > rate ? d : rate;
        size = std::fabs(x[i]) > size ? std::fabs(x[i]) : size;
      }
      double off = 0;
      int offset = 0;
      for (int j = 0; j < m_(); ++j) {
        const double y = (f.H0[j] - (1 - lambda) * z_[offset]) / lambda;
        off = std::fabs(y) > off ? std::fabs(y) : off;
        offset += shape_.relative_degree[j];
      }
      stuck = rate <= params_.rest_rate * size && off > 1e-6;
    }
    rest_samples_ = stuck ? rest_samples_ + 1 : 0;
    const double window = params_.rest_window > 0 ? params_.rest_window : 10 / params_.alpha;
    return stuck && static_cast<double>(rest_samples_) * Ts >= window;
  }

  // (z, Λ) ← exact solution of the integrator chains over Ts with the held command; the outer
  // integral ξ ← ξ + Ts·H^(0) at a sample that computed its command (held at a fault, like
  // the command).
  unsigned Advance() {
    const double Ts = params_.sample_period;
    const int m = m_();
    int offset = 0;
    for (int j = 0; j < m; ++j) {
      AdvanceChain(z_ + offset, shape_.relative_degree[j], command_[j], Ts);
      offset += shape_.relative_degree[j];
    }
    if (mode_ != HomotopyMode::kPlain) AdvanceChain(Lambda_, r_(), command_[m], Ts);
    if (params_.outer_integral_gain != 0 && h0_fresh_)
      for (int j = 0; j < m; ++j) integral_[j] += Ts * H0_[j];
    h0_fresh_ = false;
    if (mode_ == HomotopyMode::kLanding) landing_s_ += Ts;
    if (retry_samples_ > 0) --retry_samples_;
    if (Lambda_[0] < 0) {  // rule 5
      Lambda_[0] = 0;
      return kFaultHomotopyReturned;
    }
    return kFaultNone;
  }

  static void AdvanceChain(double* q, int r, double input, double Ts) {
    for (int i = 0; i < r; ++i) {  // q_i uses q_{i..r−1} of the old state: ascending i is safe
      double acc = 0, term = 1;    // term = Ts^l / l!
      for (int l = 0; l < r - i; ++l) {
        acc += q[i + l] * term;
        term *= Ts / (l + 1);
      }
      q[i] = acc + input * term;
    }
  }

  Params params_;
  Shape shape_;
  Evaluator evaluate_;
  bool valid_ = false;
  double z_[MaxNZ];
  double Lambda_[MaxR];
  double command_[MaxM + 1];
  double tau_[MaxM + 1];
  double integral_[MaxM];
  double H0_[MaxM] = {};
  bool h0_fresh_ = false;
  double conditioning_ = 0;
  HomotopyMode mode_ = HomotopyMode::kHomotopy;
  LandingPlan<MaxR> landing_;
  double landing_s_ = 0;
  int arrivals_ = 0, restarts_ = 0, switches_ = 0, abandoned_ = 0;
  long retry_samples_ = 0;  // samples before a landing may start again (rule 2's retry)
  unsigned faults_ = kFaultNone;
  unsigned over_limit_inputs_ = 0;
  unsigned long over_limit_samples_ = 0;
  const double* dy_ = nullptr;  // Δy of the current update (null: none)
  double x_previous_[MaxN] = {};
  bool have_previous_ = false;
  long rest_samples_ = 0;  // consecutive kHomotopy samples at rest away from the set point
};

namespace internal {

template <class Model>
struct StaticModelEvaluator {
  void operator()(const double* in, double* out) const { Model::Evaluate(in, out); }
};

template <class Model>
constexpr HomotopyShape<Model::kInputs> ShapeOf() {
  HomotopyShape<Model::kInputs> shape;
  shape.n = Model::kStates;
  shape.m = Model::kInputs;
  shape.nz = Model::kCompanion;
  shape.r_max = Model::kRMax;
  for (int j = 0; j < Model::kInputs; ++j) shape.relative_degree[j] = Model::kRelativeDegree[j];
  return shape;
}

}  // namespace internal

// The controller for one exported model (sizes as constexpr in Model).
template <class Model>
class HomotopyController
    : public BasicHomotopyController<internal::StaticModelEvaluator<Model>, Model::kStates,
                                     Model::kInputs, Model::kCompanion, Model::kRMax, true> {
  using Base = BasicHomotopyController<internal::StaticModelEvaluator<Model>, Model::kStates,
                                       Model::kInputs, Model::kCompanion, Model::kRMax, true>;

 public:
  static constexpr int N = Model::kStates;
  static constexpr int M = Model::kInputs;
  static constexpr int NZ = Model::kCompanion;
  static constexpr int R = Model::kRMax;
  using Params = HomotopyControllerParams<Model>;

  explicit HomotopyController(const Params& params)
      : Base(params, internal::ShapeOf<Model>(), internal::StaticModelEvaluator<Model>()) {}

  unsigned update(const double (&x)[N], double (&u)[M]) { return Base::update(x, u); }
  // With a measured-output perturbation Δy (see BasicHomotopyController::update).
  unsigned update(const double (&x)[N], double (&u)[M], const double (&dy)[M]) {
    return Base::update(x, u, dy);
  }
};

}  // namespace stabilis::runtime
