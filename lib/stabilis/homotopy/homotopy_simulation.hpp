// Closed-loop simulation of a plant ẋ = f(x) + g(x) u (eq. (1)) with the homotopy controller
// (homotopy_controller.hpp): the ODE state is s = (x, z, Λ) of size n + Σ r_j + r_max (and ξ,
// m more, with a PI outer loop: ξ̇_j = H_j^(0), v_j −= k_I ξ_j; reset with z and Λ by rule 4), with
//   ẋ = f(x) + g(x) u,   z and Λ by the companion and λ chains (HomotopySystem::
//   ControllerDerivative),   [u; w] from the controller in the current mode.
// Integrated by SUNDIALS CVODE through the sim module's driver (sim/internal/cvode_integrator.hpp,
// the one the state-feedback simulator uses): BDF, Newton iteration, dense direct solver with
// CVODE's own difference-quotient Jacobian. (The law (13) is smooth where rank A = m, but its exact
// Jacobian needs the derivatives of τ and of A⁺ (Golub & Pereyra, the paper's ref. [19]); the
// state has at most ~10 components here, so N extra right-hand sides per Jacobian are cheap.)
// Mode switches are discontinuities of the right-hand side: they are located by CVODE's root
// finding (or a stop time) and the integration restarts there (CVodeReInit, CVODE estimating
// the first step). The loop and the run live in homotopy/internal/ (homotopy_loop.hpp,
// homotopy_run.hpp).
//
// The switching rule (ours: the paper leaves what happens at λ = 1 unstated). u_max bounds
// the plain law: the paper switches "based on the analysis of exceeding the boundaries u_max
// of control actions" (Sec. 5.2) between (38) (plain) and (36) (homotopy), so u_plain below is
// the plain law (5), A(x)⁻¹(v − B(x)), at the current state with Λ = (1, 0, …, 0). The
// homotopy law's own |u| (≈ α |τ_u|) is not bounded by the rule: α is chosen for that
// (alpha_tuning.hpp).
//   1. Start in kHomotopy with z(0) = 0, Λ(0) = 0 (Theorem 1): law (13).
//   2. Landing. When λ enters the band |1 − λ| ≤ δ (roots of λ − (1 ∓ δ)), or at any output
//      sample while inside it, if λ moves toward 1, c(A_u) and c(A(x)) are ≥
//      enter_conditioning and |u_plain,i| ≤ u_margin · u_max_i: switch to kLanding along a
//      LandingProfile that brings (λ, λ̇, …, λ^(r_max)) to (1, 0, …, 0) smoothly within
//      landing_max_duration (default 1/α; landing_profile.hpp). u and w are continuous at both
//      ends, so y and its first r derivatives do not jump. The landing is abandoned for
//      kHomotopy if c(A_u) < leave_conditioning or some |u_plain,i| > u_max_i.
//   3. Arrival. At the end of the landing λ ≡ 1 exactly (the chain is set to (1, 0, …, 0); the
//      size of that correction, an integration error, is reported as landing_snap) and the
//      controller is plain feedback linearization (5) while c(A(x)) ≥ leave_conditioning and
//      |u_i| ≤ u_max_i.
//   4. Leaving plain FL. When c(A(x)) < leave_conditioning or |u_i| > u_max_i, the homotopy
//      law takes over again. Default (ReentryRule::kRestart): it restarts with z = 0, Λ = 0,
//      i.e. Theorem 1 from the current x, so a new continuation curve leaves λ = 0 (eqs.
//      (16)-(17)) and claim 2 applies to it; H jumps to 0 there (u jumps, x and y do not).
//      Continuing the old curve from λ = 1 (kContinue) has no such guarantee: on the fold
//      with a measured-output step the continued curve has no other point at λ = 1 and runs
//      off to λ → ∞ (see the tests). Steps 2-6 then apply again. The hysteresis
//      enter_conditioning > leave_conditioning and u_margin < 1 prevents chattering;
//      max_switches bounds it anyway.
//   5. λ ≥ 0: if λ falls back to 0 the curve is a loop (Theorem 1, claim 2, the circle case)
//      or the drift pushed it back; the run stops with kReturnedToZero.
//   6. Never arrives. Theorem 1's claim 2 assumes the curve is traversed; with drift
//      (f ≠ 0) the term A⁺(v − B) moves λ as well and, for small α, balances α τ_λ. On the
//      MIMO example (α ≤ 13.0) the plant comes to rest at an equilibrium x* with
//      y(x*) ≠ y_ref while the companion η grows without bound and λ → 1 only as 1 − O(1/t)
//      (H = (1 − λ)η + λ y = 0 forces 1 − λ ~ |y|/|η|): λ never reaches 1 in finite time. The
//      run stops with kNeverArrives when, while seeking λ = 1 in kHomotopy, the plant has been
//      at rest (‖ẋ‖∞ ≤ rest_rate · max(1, ‖x‖∞)) away from the set point (‖y − y_ref‖∞ >
//      1e-6 · max(1, ‖y_ref‖∞)) for rest_window (default 10/α, a path length of 10 at the
//      speed α of eq. (13)); once x rests, no point of the curve with λ = 1 is approached
//      (H = 0 with y(x*) ≠ y_ref has no solution at λ = 1). Optionally (stall_window > 0) also
//      when max λ has not grown by stall_progress within stall_window. That test is off by
//      default because λ may legitimately hover just below 1 for a long time while x crosses
//      a fold of h: on the MIMO example with α = 13.2, λ ≈ 0.993 for 15 s while x₁ goes
//      from 0.6 to −1.3 across the limit point 1/√3 of h₁, then λ = 1 at t = 18.4 s.
//      A landing abandoned for the plain law's |u| or conditioning is retried no sooner than
//      landing_retry_delay (default 1/α) later, doubled after each consecutive abandonment.
// Plain feedback linearization alone (start_mode = kPlain): λ ≡ 1 from t = 0, no switching;
// the run stops with kSingularDecoupling where c(A(x)) reaches singular_conditioning (the fold:
// x → 1/√3), reporting the time and the state.
//
// Recorded on the output grid (and at the end): t, x, y, u, Λ, w, τ, σ_min(A),
// det[A; τᵀ], c(A_u), H, v, A, B, the law residual and the mode. max |u| is over the samples.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "stabilis/homotopy/affine_model.hpp"
#include "stabilis/homotopy/feedback_linearization.hpp"
#include "stabilis/homotopy/homotopy_controller.hpp"
#include "stabilis/homotopy/homotopy_system.hpp"
#include "stabilis/linalg/dense.hpp"
#include "stabilis/model/tape.hpp"
#include "stabilis/runtime/homotopy_controller.hpp"

namespace stabilis::homotopy {

// What the controller does when it leaves plain FL (λ = 1) for the homotopy law (rule 4).
enum class ReentryRule {
  kRestart,   // z = 0, Λ = 0: a new continuation from the current x (Theorem 1 applies again)
  kContinue,  // keep z and Λ: continue the old curve from λ = 1 (it may run off to λ → ∞)
};

struct SwitchingOptions {
  // Defaults: runtime::SwitchingDefaults, shared with the runtime controller.
  double landing_band = runtime::SwitchingDefaults::kLandingBand;  // δ ∈ (0, 1): landing starts inside |1 − λ| ≤ δ
  double enter_conditioning = runtime::SwitchingDefaults::kEnterConditioning;  // landing needs c(A_u) ≥ this
  double leave_conditioning = runtime::SwitchingDefaults::kLeaveConditioning;  // landing / plain FL end below this
  double singular_conditioning = runtime::SwitchingDefaults::kSingularConditioning;  // plain FL alone fails below
  double u_margin = runtime::SwitchingDefaults::kUMargin;  // landing needs |u_plain,i| ≤ u_margin·u_max_i, (0, 1]
  double landing_max_duration = 0;      // s, ≥ 0; 0: 1/α
  double landing_retry_delay = 0;       // s, ≥ 0; 0: 1/α (doubled per consecutive abandonment)
  int max_switches = runtime::SwitchingDefaults::kMaxSwitches;  // mode changes before kTooManySwitches
  ReentryRule reentry = ReentryRule::kRestart;  // rule 4
  bool IsValid(std::string* error) const;
};

struct HomotopyRunOptions {
  ControllerParameters controller;  // α, outer gains, σ_ref
  Eigen::VectorXd x0;               // n, plant initial state
  Eigen::VectorXd z0;               // Σ r_j companion initial state; empty: 0 (Theorem 1)
  Eigen::VectorXd u_max;            // m bounds on |u_i| (> 0, may be +inf); empty: none
  std::string time_unit = "s";      // the unit of t (the spec's time_unit), in the run's messages only
  // Measured output perturbation Δy(t) (m values), or empty (the Sec. 5.1 robustness test);
  // evaluated continuously, so it must be smooth (or use it with piecewise-constant values
  // whose jumps you accept as CVODE error-test failures).
  std::function<Eigen::VectorXd(double)> output_perturbation;
  // Measured state perturbation n(t) (n values): the controller sees x + n (e.g. current
  // measurement noise, Sec. 5.3). With perturbation_hold > 0 it is sampled at k·hold and held
  // (ZOH) and the integration restarts at every k·hold; with 0 it is evaluated continuously.
  std::function<Eigen::VectorXd(double)> state_perturbation;
  double perturbation_hold = 0;                     // s, ≥ 0
  ControlMode start_mode = ControlMode::kHomotopy;  // kPlain: plain FL alone (eq. (5))
  SwitchingOptions switching;
  double t_final = 10;           // s
  double output_step = 1e-3;     // s, recording grid
  double rtol = 1e-9;            // CVODE relative tolerance
  double atol = 1e-11;           // CVODE absolute tolerance (every component)
  double rest_window = 0;        // s; 0: 10/α (rule 6)
  double stall_window = 0;       // s; 0: no λ-progress test (rule 6)
  double stall_progress = 1e-4;  // growth of max λ that counts as progress
  double rest_rate = 1e-4;  // 1/s: the plant is at rest when ‖ẋ‖∞ ≤ this·max(1, ‖x‖∞)
  double stop_after_arrival = -1;  // s after arrival at which to stop; < 0: run to t_final
  long max_steps = 2000000;        // CVODE steps over the run
  double divergence_norm = 1e8;    // max |x_i| above this: kDiverged
  bool record = true;              // keep the samples
  // Names the first broken field, its value and the bound.
  bool IsValid(int n, int m, int nz, int r_max, std::string* error) const;
};

enum class HomotopyRunStatus {
  kArrived,             // λ reached 1 (landing completed) and the run ended at λ ≡ 1
  kCompleted,           // plain FL alone ran to t_final
  kNeverArrives,        // λ stalled below 1 (rule 6)
  kReturnedToZero,      // λ fell back to 0 (rule 5)
  kNotArrivedInTime,    // the run ended with λ ≠ 1, still progressing (`arrived` says whether
                        // λ was 1 before: rule 4 may have left it)
  kSingularDecoupling,  // plain FL alone: A(x) became singular; t_end and x_end say where
  kRankDeficient,       // the homotopy A lost rank m (condition (12)): τ undefined
  kTooManySwitches,     // more than max_switches mode changes
  kNonFinite,           // A, B, H or the control became NaN/Inf
  kDiverged,            // max |x_i| > divergence_norm
  kSolverFailure,       // CVODE failed (message says why)
};
const char* HomotopyRunStatusToString(HomotopyRunStatus status);

struct HomotopySample {
  double t = 0;
  ControlMode mode = ControlMode::kHomotopy;
  Eigen::VectorXd x, z, Lambda;  // state (λ = Lambda(0))
  Eigen::VectorXd xi;            // ξ of a PI outer loop (empty without one)
  Eigen::VectorXd y;             // plant output h(x) (not shifted, without Δy)
  Eigen::VectorXd dy;            // Δy(t) (empty when none)
  ControlEvaluation control;     // u, w, A, B, H, v, τ, σ_min, det[A; τᵀ], c(A_u), residual
  double lambda() const { return Lambda(0); }
};

struct SwitchEvent {
  double t = 0;
  ControlMode from = ControlMode::kHomotopy, to = ControlMode::kHomotopy;
  std::string reason;
  // ‖[u; w] after − [u; w] before‖∞ at the switch: ~0 at the start and end of a landing (the
  // rule is bumpless there), a real jump at a restart (rule 4).
  double control_jump = 0;
};

struct HomotopyRunResult {
  HomotopyRunStatus status = HomotopyRunStatus::kSolverFailure;
  std::string message;
  bool arrived = false;
  double t_arrival = 0;  // first time λ ≡ 1 (valid when arrived)
  double t_end = 0;      // where the run stopped
  Eigen::VectorXd x_end, y_end, Lambda_end;
  double lambda_max = 0;         // over the samples
  double max_abs_u = 0;          // max_i max_t |u_i| over the samples
  double max_u_ratio = 0;        // max_i max_t |u_i| / u_max_i (0 without bounds)
  double t_u_max_exceeded = -1;  // first sample with some |u_i| > u_max_i (−1: never)
  double max_law_residual = 0;   // over the samples
  double min_det_oriented = 0;   // min det[A; τᵀ] over the samples with rank A = m
  double landing_snap = 0;       // max |Λ − (1, 0, …)| set at arrival (integration error)
  int arrivals = 0;              // landings completed
  int restarts_at_zero = 0;      // rule 4 restarts (ReentryRule::kRestart)
  std::vector<SwitchEvent> events;
  long steps = 0, rhs_evaluations = 0, root_returns = 0, restarts = 0;
  std::vector<HomotopySample> samples;
  std::string BriefReport(const std::string& time_unit = "s") const;  // times in time_unit
};

// Compiles the homotopy system and the plant once; runs share them (not thread-safe).
class HomotopySimulator {
 public:
  // `model` with outputs already shifted to the set point (ShiftOutputs); `y_ref` is added back
  // for the recorded y. @throws PreconditionError if some output has no relative degree.
  HomotopySimulator(const AffineModel& model, const FeedbackLinearization& fl,
                    const Eigen::VectorXd& y_ref);

  int n() const { return system_->n(); }
  int m() const { return system_->m(); }
  int nz() const { return system_->nz(); }
  int r_max() const { return system_->r_max(); }
  HomotopySystem& system() { return *system_; }

  // @throws PreconditionError for invalid options (message names the field).
  HomotopyRunResult Run(const HomotopyRunOptions& options);

 private:
  std::unique_ptr<HomotopySystem> system_;
  model::Tape plant_;  // x → (f, g row-major, h)
  Eigen::VectorXd y_ref_;
};

}  // namespace stabilis::homotopy
