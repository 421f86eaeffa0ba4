// Whether the homotopy controller can come to rest at its target at all: the rank of the
// decoupling matrix A(x) (Borisevich & Schullerus eq. (3)) at the target x*.
//
// Every run of the homotopy law (13) that succeeds ends at λ = 1, where the blended output (8) is
// the plant's own, H = y − y_ref, and the law is plain feedback linearization (5),
// u = A(x)⁻¹(v − B(x)) (our switching rule, homotopy_simulation.hpp, rules 2-3; Theorem 1
// claim 2: the curve passes λ = 1). Resting at x* therefore needs A(x*) to be invertible. Where
// rank A(x*) < m (x* in the singular set det A = 0), no controller of this family can come to
// rest at x*: it must leave λ = 1 whenever it gets close, or it never gets there (the ball and
// beam: A = 2 B r θ̇ vanishes at every equilibrium, θ̇ = 0 there). The method cannot cross this
// singular set at the end of its path, only on the way (Remark 3).
//
// The target is the spec's operating point (the specs write it as the equilibrium on y = y_ref,
// e.g. problems/fold_scalar.yaml's notes); the diagnosis also says whether h(x*) = y_ref holds.
// The rank judges only that point: another point with the same outputs may be regular (the MIMO
// example's x* has x2 = 0, where det A's factor x2 vanishes; its runs come to rest at x2 = 3π/4).
// What holds at every equilibrium is found exactly: a factor of det A's numerator that is a
// nonzero constant multiple of an input-free row of the dynamics, f_i(x) = c·factor with
// g_i(x) ≡ 0, vanishes wherever ẋ_i = 0, so at every equilibrium (the ball and beam: θ' = θ̇ and
// the factor θ̇). Then no point where the plant can rest is regular (forced_factors).
//
// Rank, robustly: A(x*) and A(x0) are evaluated exactly (GiNaC, every double taken as the exact
// rational it is; exact zeros stay exact), then as doubles; with σ₁ ≥ … ≥ σ_m the singular values
// of A(x*) (Jacobi SVD),
//   σ_i counts as zero  ⇔  σ_i ≤ tol = max(relative_tolerance · scale, absolute_tolerance),
//   scale = max(σ₁(A(x*)), σ₁(A(x0))),
// and rank A(x*) = #{i : σ_i > tol}. The scale is not σ₁(A(x*)) alone because for m = 1 the
// relative test against the matrix itself always passes; the start x0 is the other point the
// spec names where A has a size. The defaults are the plain law's own thresholds
// (LinearizingLawOptions, linearizing_law.hpp): relative 1e-8 (beyond it the law amplifies errors
// by more than 1e8) and absolute 1e-10 in the units of A. Cost: two exact substitutions of the
// m×m symbolic A and one m×m SVD.
#pragma once

#include <ginac/ginac.h>

#include <string>
#include <vector>

#include "stabilis/homotopy/homotopy_problem.hpp"
#include "stabilis/linalg/dense.hpp"

namespace stabilis::homotopy {

struct TargetDiagnosisOptions {
  double relative_tolerance =
      1e-8;  // of the scale (see above); = LinearizingLawOptions::ill_conditioned_rcond
  double absolute_tolerance = 1e-10;  // units of A; = LinearizingLawOptions::min_singular_value
  // x* is on the target when |h_j(x*) − y_ref,j| ≤ this · max(1, |y_ref,j|) for every output.
  double output_tolerance = 1e-9;
  // True when 0 ≤ relative_tolerance < 1 and the other two are ≥ 0; else *error names the field.
  bool IsValid(std::string* error) const;
};

enum class TargetStatus {
  kRegular,       // rank A(x*) = m: plain feedback linearization (5) is defined at the target
  kSingular,      // rank A(x*) < m: no controller of the homotopy family can come to rest there
  kNotEvaluable,  // A(x*) or h(x*) is not a finite number (the model is undefined at x*)
};
const char* TargetStatusToString(TargetStatus status);

struct TargetDiagnosis {
  TargetStatus status = TargetStatus::kNotEvaluable;
  Eigen::VectorXd x;         // the target x*: every state of the spec, in spec order
  Eigen::VectorXd y, y_ref;  // h(x*) (unshifted) and the set point, m each
  bool on_target = false;    // h(x*) = y_ref within output_tolerance
  Eigen::MatrixXd A;         // m×m, A(x*) (eq. (3)): rows outputs, columns the controller's inputs
  Eigen::VectorXd singular_values;  // of A(x*), descending
  double det_A = 0;                 // det A(x*)
  double scale = 0;                 // max(σ₁(A(x*)), σ₁(A(x0))); 0 when A vanishes at both
  bool scale_from_start = false;    // the scale is σ₁(A(x0))
  double tolerance = 0;             // the threshold σ_i is compared with
  int rank = 0;                     // #{σ_i > tolerance}
  // The factors of the singular set's equation (FeedbackLinearization::singular_condition) that
  // are exactly zero at x* (e.g. theta_dot for the ball and beam); empty when none is exactly 0.
  std::vector<GiNaC::ex> vanishing_factors;
  // The vanishing factors that vanish at every equilibrium of the plant: the dynamics of `state`
  // (spec index) are input-free and `factor` times a nonzero constant (see the header).
  struct ForcedFactor {
    GiNaC::ex factor;
    int state = 0;
  };
  std::vector<ForcedFactor> forced_factors;
  std::string message;  // kNotEvaluable: why
  TargetDiagnosisOptions options;  // what it was judged with

  bool singular() const { return status == TargetStatus::kSingular; }
  // Singular at every equilibrium, not only at x*: no run of the family can come to rest at all.
  bool singular_at_every_equilibrium() const { return singular() && !forced_factors.empty(); }
  int m() const { return static_cast<int>(y_ref.size()); }
};

// A(x*) of `problem` at `x_target` (every state of the spec, spec order; the outer states are
// taken for a cascade's outer model) and its rank as above.
// @throws PreconditionError when x_target has the wrong size or `options` are invalid.
TargetDiagnosis DiagnoseTarget(const HomotopyProblem& problem, const Eigen::VectorXd& x_target,
                               const TargetDiagnosisOptions& options = {});

}  // namespace stabilis::homotopy
