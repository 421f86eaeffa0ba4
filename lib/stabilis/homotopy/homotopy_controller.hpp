// The continuous homotopy controller: the law (13) of Borisevich & Schullerus, the outer
// linear loop of Remark 1, and the three modes of our switching rule (the paper's "algorithm
// described in the end of section 4" is not in the paper; homotopy_simulation.hpp states the
// rule and when each mode starts and ends).
//
// At (t, x, z, Λ) the controller evaluates, with the notation of homotopy_system.hpp:
//   A (m×(m+1)), B, H^(k) (k < r_j)                 eqs. (9)-(11), from HomotopySystem
//   v_j = −Σ_{k<r_j} c_k H_j^(k)                      outer loop (Remark 1), so H^(r) = v gives
//                                                    H^(r) + c_{r−1}H^(r−1) + … + c_0 H = 0
// and the control [u; w], w = λ^(r_max), by mode:
//   kHomotopy  [u; w] = α τ + A⁺(v − B)                              eq. (13)
//   kLanding   w = p^(r_max)(t − t_L) (landing_profile.hpp), u = A_u⁻¹(v − B − a_λ w)
//   kPlain     w = 0 with Λ = (1, 0, …, 0), u = A_u⁻¹(v − B)  = A(x)⁻¹(v − B(x)), eq. (5)
// where A = [A_u a_λ] (A_u = λ A(x) + (1 − λ) I is m×m, a_λ the λ^(r_max) column). In every
// mode A [u; w] + B = v, i.e. Theorem 1's claim 1 (eq. (15), (18)): the landing and the plain
// law only spend the one free direction τ differently (landing: [u; w] = β τ + A⁺(v − B) with
// β = (w − (A⁺(v − B))_λ)/τ_λ, which needs τ_λ ∝ det A_u ≠ 0).
//
// Measured output perturbation Δy(t) (the robustness test of Sec. 5.1): the controller sees
// y + Δy in place of y = h(x) in eq. (8) (derivatives of Δy are not measured). Since h_j enters
// H_j^(0) as λ h_j, H_j^(k) (k ≥ 1) as λ^(k) h_j, A(j, m) as h_j (r_j = r_max) and B_j as
// λ^(r_j) h_j (r_j < r_max), the perturbed quantities are
//   H_j^(0) += λ Δy_j,  H_j^(k) += Λ_k Δy_j,  A(j, m) += Δy_j  or  B_j += Λ_{r_j} Δy_j.
//
// Conditioning monitor of a square m×m matrix M (A_u, or A(x) at λ = 1):
//   c(M) = σ_min(M) / max(σ_max(M), σ_ref),
// the reciprocal condition number when ‖M‖ ≥ σ_ref and σ_min relative to the reference scale
// σ_ref (σ_max of A(x) at the spec's operating point) otherwise; for m = 1, where the condition
// number is always 1, it is min(1, |a|/σ_ref). Cost per evaluation: one tape pass, a Jacobi SVD of
// A and of A_u, m + 1 LU minors and one complete orthogonal decomposition (all O(m³)).
#pragma once

#include <string>
#include <vector>

#include "stabilis/homotopy/homotopy_system.hpp"
#include "stabilis/homotopy/kernel_direction.hpp"
#include "stabilis/homotopy/landing_profile.hpp"
#include "stabilis/linalg/dense.hpp"

namespace stabilis::homotopy {

enum class ControlMode {
  kHomotopy,  // eq. (13)
  kLanding,   // λ brought to 1 along a LandingProfile
  kPlain,     // λ ≡ 1, plain feedback linearization eq. (5)
};
const char* ControlModeToString(ControlMode mode);

enum class ControlStatus {
  kOk,
  kRankDeficient,   // kHomotopy: rank A < m (condition (12) fails), τ undefined
  kSingularSquare,  // kLanding/kPlain: A_u is singular (c(A_u) ≤ 1e-14)
  kNonFinite,       // A, B or H is not finite at this state
};
const char* ControlStatusToString(ControlStatus status);

struct ControllerParameters {
  double alpha = 1;                // α > 0 of eq. (13)
  std::vector<double> outer_gain;  // c_0..c_{r_max−1} of the outer loop
  double outer_integral_gain = 0;  // k_I ≥ 0: v_j −= k_I ξ_j, ξ_j = ∫ H_j^(0) (a PI outer loop)
  double sigma_ref = 1;            // > 0, scale of the conditioning monitor c(·)
  KernelOptions kernel;            // rank test of A for τ
  // Names the first broken field. r_max fixes the number of gains.
  bool IsValid(int r_max, std::string* error) const;
};

// Everything the controller computed at one state (all sizes as in HomotopySystem).
struct ControlEvaluation {
  ControlMode mode = ControlMode::kHomotopy;
  ControlStatus status = ControlStatus::kOk;
  Eigen::MatrixXd A;        // m×(m+1), eq. (11) (with Δy)
  Eigen::VectorXd B;        // m
  Eigen::VectorXd H;        // Σ r_j, H_j^(k) stacked like z
  Eigen::VectorXd v;        // m, outer loop
  Eigen::VectorXd control;  // m+1: [u; w]; NaN unless kOk
  KernelDirection kernel;   // τ of A (eq. (14)) and σ_min(A), in every mode
  double det_oriented = 0;  // det [A; τᵀ] (> 0 by eq. (14))
  double conditioning = 0;  // c(A_u)
  // ‖A [u; w] + B − v‖∞ / max(‖v‖∞, ‖B‖∞, max|a_ij| ‖[u; w]‖∞): claim 1 now (rounding level)
  double law_residual = 0;

  Eigen::VectorXd u() const { return control.head(control.size() - 1); }
  double w() const { return control(control.size() - 1); }
};

// c(M) = σ_min(M) / max(σ_max(M), sigma_ref) (see above); 0 for a non-finite M.
double Conditioning(const Eigen::MatrixXd& M, double sigma_ref);

class HomotopyController {
 public:
  // `system` is not owned and must outlive the controller. Not thread-safe (the system's tape
  // workspace). @throws PreconditionError for invalid parameters.
  HomotopyController(HomotopySystem* system, const ControllerParameters& parameters);

  const HomotopySystem& system() const { return *system_; }
  const ControllerParameters& parameters() const { return parameters_; }

  // The control at time t in `mode`. `landing` (with its start time t_landing) is used in
  // kLanding only; `dy` (size m) is the measured output perturbation, or null; `xi` (size m)
  // the outer loop's integrals ξ_j = ∫ H_j^(0) (used when outer_integral_gain > 0), or null.
  void Evaluate(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& z,
                const Eigen::VectorXd& Lambda, ControlMode mode, const LandingProfile* landing,
                double t_landing, const Eigen::VectorXd* dy, ControlEvaluation* out,
                const Eigen::VectorXd* xi = nullptr);

 private:
  HomotopySystem* system_;
  ControllerParameters parameters_;
};

}  // namespace stabilis::homotopy
