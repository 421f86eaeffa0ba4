// Gain picking with certified objectives: choose the free (main-state) entries of K and the shift ψ
// jointly so that the interval-proved certificate of the nonlinear closed loop is best.
//
// Names follow Rubio 2018 (eqs. (7), (15)–(27)) and certificate.hpp: u = u* − K e, A_C = A − B K,
// R solves the shifted Lyapunov equation (15)  A_Cᵀ R + R A_C + ψ R = −S, which has R ≻ 0 iff
// ψ < ψ_max(K) = −2 α(A − B K), α the spectral abscissa. The objectives are
//
//   kMinEps     minimise ε_att(K, ψ) = η(c_att)/(λ_min(R) φ), the envelope reached in finite time
//   from
//               the certified region (Certificate::eps_attracting, region.hpp chain argument) — the
//               finite-time ultimate bound of ‖e‖²;
//   kMaxRegion  maximise r(K, ψ) = √(c/λ_max(R)), the radius of the largest ball inside the
//   certified
//               invariant Ω_c (Certificate::region_radius).
//
// Variables: v = (free entries of K in FreeEntries order, t), ψ = t·ψ_max(K), t ∈ [t_margin, 1 −
// t_margin]. The parametrisation by t keeps ψ admissible whenever A − B K is Hurwitz; a non-Hurwitz
// K, a failed certificate or a point outside the input limits scores a penalty (larger than every
// certified score). Constraints: the box gain_lower ≤ K_ij ≤ gain_upper (native NLopt bounds) and
// the input limits r·‖K(i,:)‖₂ ≤ u_max,i (native COBYLA inequality constraints, and re-checked
// exactly on every point before it may be returned).
//
// Each evaluation is CertifyClosedLoop(model, S) with estimate = false: the δ̄(c) bound is the
// interval proof only (a proof, ~10 ms for the 3-state fuel cell), so every returned certificate is
// proved. Optimiser: NLopt LN_COBYLA (derivative-free; the objective is not smooth — it jumps where
// the region scan changes grid cell and at eigenvalue crossings) from (K_start, ψ_start), then a
// few restarts from seeded log-normal perturbations of the best point (std::mt19937_64 seeded by
// bounds.seed), splitting the evaluation budget. The best certified point over all evaluations is
// returned, so the result is never worse than a certified start. Cost: max_evaluations region
// scans.
#pragma once

#include <string>

#include "stabilis/certify/certificate.hpp"
#include "stabilis/certify/region.hpp"
#include "stabilis/design/gain_mask.hpp"
#include "stabilis/design/pick.hpp"
#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify {

enum class CertifiedObjective {
  kMinEps,     // smallest eps_attracting (the finite-time ultimate bound of ‖e‖²)
  kMaxRegion,  // largest region_radius
  // Largest robustness margin (robust_certificate.hpp, FindRobustMargin with a coarse search) of
  // a robust model; a point is returned only when it is also certified on the spec's box.
  kMaxRobustMargin,
};

// "min_certified_eps", "max_certified_region", "max_robust_margin" (the spec and CLI spelling of
// the pick objective).
std::string CertifiedObjectiveToString(CertifiedObjective objective);
// Returns false (and leaves *objective alone) for an unknown name.
bool StringToCertifiedObjective(const std::string& name, CertifiedObjective* objective);

struct CertifiedPickOptions {
  CertifiedObjective objective = CertifiedObjective::kMinEps;
  // Gain bounds, input limits, state radius and seed. bounds.objective, decay_bound, damping_floor,
  // global_fraction, local_xtol_rel and bounds.max_evaluations are not used here.
  design::PickOptions bounds;
  // Certificate evaluations (region scans), all runs together. ≥ 10 (and ≥ 2·(free gains + 2)).
  int max_evaluations = 300;
  // Restarts after the run from the start, each from a perturbation of the best point so far. ≥ 0.
  int restarts = 3;
  // Relative log-normal spread of a restart's perturbation of each variable. > 0.
  double restart_spread = 0.3;
  // t = ψ/ψ_max is kept in [t_margin, 1 − t_margin]. In (0, 0.5).
  double t_margin = 1e-3;
  // Certificate options of each evaluation; psi, estimate (false) and interval_proof (true) are
  // overridden.
  CertificateOptions certificate;
  // Robust models: the largest |x_e(p) − x*|_k allowed over the box, per state (+inf where
  // unlimited); empty for none. A point is returned only when the Krawczyk enclosure of x_e(p)
  // (moving_equilibrium.hpp) proves every bound; one beyond them scores a penalty that grows with
  // the excess, below that of an uncertified point.
  Eigen::VectorXd equilibrium_shift_limits;

  // Names the first offending field, its value and the bound.
  bool IsValid(std::string* error) const;
};

struct CertifiedPickResult {
  Eigen::MatrixXd K;  // m×n, zero outside the mask; K_start when nothing better was certified
  double psi = 0.0;   // ψ of the certificate
  Certificate certificate;  // interval-proved certificate of (K, ψ); certified false if none found
  // eps_attracting (kMinEps) or region_radius (kMaxRegion): +inf / 0 when the start is not
  // certified.
  double objective_before = 0.0;
  double objective_after = 0.0;
  bool improved = false;  // objective_after strictly better than objective_before
  std::string optimizer;  // e.g. "NLopt LN_COBYLA(150) + 3 seeded LN_COBYLA restarts(50)"
  int evaluations = 0;    // certificate evaluations, all runs
  // With equilibrium_shift_limits: sup |x_e(p) − x*|_k over the box for K, proven (rounded
  // outward; +inf where not enclosed). Empty otherwise.
  Eigen::VectorXd equilibrium_shift;
  Eigen::VectorXd equilibrium_shift_limits;  // the options' limits (empty without)
  std::string message;    // one line for people
};

// @pre A n×n, B n×m, mask and K_start m×n, S n×n symmetric positive definite; model_template
// carries
//      f, x, u, x*, u* and the disturbance bounds (its K and A_C are overwritten per evaluation),
//      and A, B must be the linearisation of f at (x*, u*) (a mismatch is charged to δ̄ by the
//      proof). psi_start ≥ 0 is the ψ of the starting design; 0 means ψ_max(K_start)/2. The start
//      is evaluated with it as given (objective_before); the search starts from t = ψ_start/ψ_max
//      clamped to [t_margin, 1 − t_margin].
// @throws stabilis::InputError for invalid options, inconsistent sizes, non-finite data, an empty
// mask,
//         K_start non-zero outside the mask, input_limits of the wrong size, psi_start < 0, an
//         invalid model, or equilibrium_shift_limits of the wrong size, with an entry that is not
//         > 0, or on a model without ranges.
CertifiedPickResult PickCertifiedGains(const ClosedLoopModel& model_template,
                                       const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                       const design::GainMask& mask, const Eigen::MatrixXd& K_start,
                                       double psi_start, const Eigen::MatrixXd& S,
                                       const CertifiedPickOptions& options);

}  // namespace stabilis::certify
