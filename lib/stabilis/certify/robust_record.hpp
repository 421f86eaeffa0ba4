// What a robust certificate records (robust_certificate.hpp has the mathematics): the box it
// holds on, the designer's bound of φ_P and the margin. Kept apart so that certificate.hpp can
// hold it without the functions that compute it.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "stabilis/certify/region.hpp"
#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify {

// The branch and bound of robust_certificate.hpp (BoundRobustLinear).
struct RobustLinearOptions {
  int max_boxes = 2048;         // sub-boxes at most
  double relative_gap = 1e-3;   // stop when upper − lower ≤ relative_gap·|upper|

  bool IsValid(std::string* error) const;
};

struct RobustLinearBound {
  bool bounded = false;           // every enclosure was finite
  double phi_lower = 0.0;         // ≤ inf over the box of λ_min(S′(p), R)
  double phi_upper = 0.0;         // the smallest point value found (≥ the infimum)
  Eigen::VectorXd worst_point;    // where phi_upper was found
  Eigen::VectorXd tightest_lower, tightest_upper;  // the sub-box with the smallest lower bound
  int boxes = 0;                  // sub-boxes in the final cover
  std::string detail;             // the failing enclosure when not bounded
};

// The margin when each scaled box may have its own R (RobustMarginOptions::search_common_R).
struct CommonRobustMargin {
  double margin = 0.0;          // the largest s found to hold with the certificate's R or a searched one
  double failed_at = 0.0;       // the smallest s found to fail (+inf: none up to s_max)
  bool at_least = false;
  int evaluations = 0;          // scaled boxes tried
};

struct RobustMargin {
  double margin = 0.0;          // the largest s found to hold (0: not even s → 0⁺ was found)
  double failed_at = 0.0;       // the smallest s found to fail (+inf: none up to s_max)
  bool at_least = false;        // margin = s_max and no failure was found
  std::string limiting_parameter;          // the smallest single-parameter margin's parameter
  std::vector<double> parameter_margins;   // per parameter (s_max when none failed), or empty
  std::string limited_by;       // at failed_at: "linear part" (φ_P ≤ 0) or "region" (no level)
  int evaluations = 0;          // certificates attempted
  std::optional<CommonRobustMargin> common;  // set when searched
};

// The certificate on one scaled box (ScanRobustScale).
struct RobustScalePoint {
  double scale = 0.0;
  double phi = 0.0;         // φ_P on the box (0 when the linear part is not proven)
  bool holds = false;       // an invariant level was found
  double region_c = 0.0;    // the level claimed there (0: none)
  double ultimate_c = 0.0;  // η(region_c)/φ
};

// How a common Lyapunov function was found (common_lyapunov.hpp), when the nominal R failed.
struct CommonLyapunovRecord {
  int samples = 0;              // parameter points in the last program
  int solves = 0;               // semidefinite programs solved
  int rounds = 0;               // programs with points added by a failed proof (0: the first held)
  double shift_max = 0.0;       // the largest ψ + β found feasible at the samples
  double beta = 0.0;            // the decay asked at the samples beyond ψ
  double condition = 0.0;       // κ(R) the program reached
  double psi_requested = 0.0;   // ψ before the search (with ψ free, the certificate's may differ)
  bool psi_changed = false;
  double sdp_seconds = 0.0;     // wall time in the solver
  double proof_seconds = 0.0;   // wall time in the branch and bound of the candidates
};

// The moving form's equilibrium (ClosedLoopModel::moving_equilibrium, moving_equilibrium.hpp):
// for every p in the box the closed loop has exactly one equilibrium x_e(p) with
// x_e(p) − x* ∈ [lower, upper] (Krawczyk's test), and the certificate is about e = x − x_e(p).
struct MovingEquilibriumRecord {
  Eigen::VectorXd lower, upper;
  double displacement = 0.0;   // ≥ sup ‖x_e(p) − x*‖₂ over the box
};

// The robust part of a Certificate.
struct RobustRecord {
  ParameterBox box;              // the claim holds for every p in it
  double phi_nominal = 0.0;      // φ at the nominal parameters, rounded as the nominal claim's
  RobustLinearBound linear;      // the designer's branch and bound of φ_P on `box`
  double residual_norm = 0.0;    // sup over the box of ‖f(x*, u*; p)‖ (an upper bound)
  double linear_seconds = 0.0;   // wall time of the branch and bound that proved `linear`
  // Set when the nominal R failed on the box and a semidefinite program found the R recorded.
  std::optional<CommonLyapunovRecord> common_lyapunov;
  std::optional<RobustMargin> margin;  // set by the design stage (FindRobustMargin)
  std::optional<MovingEquilibriumRecord> equilibrium;  // the moving form only
};

}  // namespace stabilis::certify
