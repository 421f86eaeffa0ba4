// Figures of merit of one closed-loop run, and the check that a certificate's claim held
// along it (Rubio 2018 Theorem 1 with DESIGN.md's region):
//
//   RMSE         √((1/T) ∫₀ᵀ ‖x − x*‖² dt)   (eq. (58); integrated by the simulator)
//   settling     first t_s with ‖e(t)‖ ≤ band·‖e(0)‖ for every recorded t ≥ t_s
//   overshoot    max over states and t of the excursion past x* against the initial error,
//                max_i max_t (−sign e_i(0)) e_i(t) / |e_i(0)|, in % (0 when none)
//   max |u|      largest command magnitude
//   region       e(0) ∈ Ω_c = {eᵀRe ≤ c}? then every recorded e(t) must stay in Ω_c and under
//                the envelope ‖e(t)‖² ≤ μ e^{−φt} ‖e(0)‖² + ε. Checked on the recorded samples
//                only (a violation between samples is not seen).
#pragma once

#include <optional>
#include <string>

#include "stabilis/linalg/dense.hpp"
#include "stabilis/sim/closed_loop.hpp"

namespace stabilis::sim {

struct CertificateClaim {
  Eigen::MatrixXd R;
  double c = 0, mu = 0, phi = 0, eps = 0;
  bool certified = false;
};

struct MetricsOptions {
  double settling_band = 0.02;  // fraction of ‖e(0)‖
};

struct RunMetrics {
  double rmse = 0;
  bool settled = false;
  double settling_time = 0;  // s (t_final when not settled)
  double overshoot_percent = 0;
  double max_abs_u = 0;
  // Certificate check (when a certified claim was given).
  bool claim_checked = false;   // false: no certified claim, or e(0) outside Ω_c
  bool initial_in_region = false;
  double max_region_level = 0;  // max eᵀRe / c over the run
  double max_envelope_ratio = 0;  // max ‖e‖² / (μ e^{−φt}‖e(0)‖² + ε)
  bool claim_held = false;      // both ≤ 1 at every sample
};

// @pre the run recorded its trajectory (SimulationOptions::record).
RunMetrics ComputeMetrics(const SimulationResult& run, const Eigen::VectorXd& x_star,
                          const MetricsOptions& options, const CertificateClaim* claim);

}  // namespace stabilis::sim
