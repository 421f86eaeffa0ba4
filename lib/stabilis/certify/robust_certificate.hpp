// The robust certificate over parameter ranges (issue 23): one R, proven for every parameter
// vector p in the box P of the spec's ranges, and the robustness margin.
//
// Notation as region.hpp: z* = (x*, u*) the (nominal) operating point the controller runs at,
// M = [I; −K], R ≻ 0 solved from the nominal A_C with shift ψ. For p ∈ P
//   A_C(p) = ∂f/∂z(z*; p)·M,   S′(p) = −(A_C(p)ᵀR + RA_C(p) + ψR).
// Lemma (certificate.hpp's, with p inside): ė = A_C(p)e + δ(e, d; p) (region.hpp, robust form),
// L = eᵀRe, so L̇ = −eᵀS′(p)e − ψL + 2eᵀRδ ≤ −φ_P L + λ_max(R)‖δ‖²/ψ with
//   φ_P = inf_{p ∈ P} λ_min(S′(p), R)
// (the smallest eigenvalue of the pencil S′(p) v = λ R v). Everything else of the certificate —
// η(c), the invariant level, the chain, ε — is then as for the nominal one, with φ_P for φ and
// δ̄(c) ≥ sup over Ω_c × P (RemainderBounder::Prove in the robust form).
//
// Linear part (BoundRobustLinear), by branch and bound over sub-boxes Q of P: [J](Q) enclosed in
// interval arithmetic (Boost.Interval over the exact GiNaC derivatives), [A_C](Q) = [J](Q)M and
// [S′](Q) by interval operations, then in the coordinates w = Lᵀe (R = LLᵀ)
//   λ_min(S′(p), R) = λ_min(L⁻¹S′(p)L⁻ᵀ) ≥ λ_min(mid W) − ‖rad W‖_F   for every p ∈ Q (Weyl),
// with mid W = L⁻¹ (mid S′) L⁻ᵀ and rad W ≤ |L⁻¹| (rad S′) |L⁻¹|ᵀ, widened by the floating-point
// error of the products. The value at Q's centre is an upper bound of the infimum. The sub-box
// with the smallest lower bound is halved along the parameter of largest width relative to its
// range, until the lower and upper bounds agree to `relative_gap` or `max_boxes` is spent. The
// method is exact for any dependence on p (no vertex argument is used), and its lower bound
// converges to φ_P as the boxes shrink (the enclosures are inclusion-isotone and Lipschitz).
// This is the designer's bound; the claim it leads to is proven by the independent verifier's own
// subdivision (verify_design.hpp).
//
// Margin (FindRobustMargin): the largest s for which the certificate still holds on the box
// P_s = ParameterBox::Scaled(s) (every range scaled by s about the nominal values): φ_{P_s} > 0 and
// an invariant level with η(c) < φ_{P_s} c under the remainder bound over P_s. Found by doubling
// from s = 1 (up to s_max) or halving below it, then bisection; the same search with one
// parameter's range at a time (the others at their nominal values) names the parameter that
// limits the margin (the smallest single-parameter margin). The margin rests on the designer's
// interval bounds only (the verifier proves the claim at s = 1).
#pragma once

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "stabilis/certify/certificate.hpp"
#include "stabilis/certify/region.hpp"
#include "stabilis/certify/robust_record.hpp"
#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify {

// Branch and bound for φ_P on `box` (the file comment). @pre model.robust(), R n×n symmetric
// positive definite, ψ > 0. @throws PreconditionError for invalid options or sizes.
RobustLinearBound BoundRobustLinear(const ClosedLoopModel& model, const Eigen::MatrixXd& R, double psi,
                                    const ParameterBox& box, const RobustLinearOptions& options = {});

// The decision form of the branch and bound, for sets other than a whole box (the decrease proof
// over an ellipsoid, decrease_region.hpp): is λ_min(S′(p), R) ≥ target for every p of the set
// inside `box`? `meets(lo, hi)` may answer false only for a sub-box that misses the set, and
// `member(p)` says whether a point is in it. Sub-boxes are examined worst lower bound first and
// halved along the parameter of largest width relative to the box; a sub-box whose lower bound
// reaches the target, or that misses the set, is done.
struct LinearDecision {
  bool proven = false;    // every sub-box that meets the set has a lower bound ≥ target
  bool refuted = false;   // a member point with λ_min(S′(p), R) < target (floating point, not a proof)
  double worst_value = std::numeric_limits<double>::infinity();  // the smallest value at member points
  Eigen::VectorXd worst_point;
  int boxes = 0;          // sub-boxes examined
  int discarded = 0;      // of them, missing the set
};
using SubBoxTest = std::function<bool(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi)>;
using PointTest = std::function<bool(const Eigen::VectorXd& p)>;
// @pre as BoundRobustLinear, max_boxes ≥ 1. @throws PreconditionError otherwise.
LinearDecision DecideRobustLinear(const ClosedLoopModel& model, const Eigen::MatrixXd& R, double psi,
                                  const ParameterBox& box, double target, const SubBoxTest& meets,
                                  const PointTest& member, int max_boxes);

struct RobustMarginOptions {
  double s_max = 16.0;        // the search stops there (the margin is then "at least s_max")
  int bisection_steps = 10;   // on the whole box
  int parameter_steps = 7;    // on each parameter alone (0: do not name the limiting parameter)
  // Coarser than a certificate's: fewer sub-boxes give a lower φ_P, so a scale found to hold
  // still holds (the margin errs low, never high).
  RobustLinearOptions linear{256, 1e-2};
  // Also the margin that `design` would reach on a spec with the ranges scaled: at each scale the
  // certificate's R first, then the semidefinite search for a common R (common_lyapunov.hpp) with
  // ψ as certificate_options has it (0: free), by CertifyClosedLoop without the verifier. From the
  // margin above, doubling, then `common_steps` bisection steps; only for a certified certificate.
  bool search_common_R = false;
  int common_steps = 4;

  bool IsValid(std::string* error) const;
};

// The margin of the certificate's R, ψ and linear numbers (Certificate::robust holds φ at the
// nominal parameters) for the robust model, and with `search_common_R` the margin with an R
// searched per scale (RobustMargin::common). @pre model.robust(), the certificate has R and its
// numbers (CertifyClosedLoop's result, certified or not). @throws PreconditionError otherwise.
RobustMargin FindRobustMargin(const ClosedLoopModel& model, const Certificate& certificate,
                              const CertificateOptions& certificate_options, const RobustMarginOptions& options = {});

// The certificate on the box scaled by each of `scales` (with R, ψ and the linear numbers kept):
// φ_P there, and the region found with it (for the report's plot of the margin).
// @pre as FindRobustMargin; scales finite and ≥ 0.
std::vector<RobustScalePoint> ScanRobustScale(const ClosedLoopModel& model, const Certificate& certificate,
                                              const CertificateOptions& certificate_options,
                                              const std::vector<double>& scales,
                                              const RobustLinearOptions& linear = {256, 1e-2});

// A_C(p) = ∂f/∂z(z*; p)·M at each point (the robust model's Jacobian, compiled once per call, as
// the branch and bound evaluates it). @pre model.robust(), each point of the box's size.
// @throws PreconditionError otherwise.
std::vector<Eigen::MatrixXd> ClosedLoopMatricesAt(const ClosedLoopModel& model,
                                                  const std::vector<Eigen::VectorXd>& points);

// "VA in [6.2, 6.8], VC in [11.66, 14.26]": the box for people.
std::string DescribeParameterBox(const ParameterBox& box);

}  // namespace stabilis::certify
