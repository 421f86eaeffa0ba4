// Choice of the Lyapunov shift ψ ∈ (0, ψ_max) of (15), ψ_max = −2 α(A_C).
//
// For a fixed global disturbance bound δ̄ (norm form, certificate.hpp)
//   ε(ψ) = λ_max(R_ψ) δ̄² / (ψ · λ_min(R_ψ) · φ_ψ),   A_CᵀR_ψ + R_ψA_C + ψR_ψ = −S,  φ_ψ = λ_min(S, R_ψ).
// Rubio 2018, Remark 2, says ε shrinks as ψ grows. That holds only near ψ = 0 (ε ~ 1/ψ there). As
// ψ → ψ_max the shifted matrix A_C + ψ/2 I approaches an eigenvalue on the imaginary axis, R_ψ blows
// up along the slowest mode (‖R_ψ‖ ~ 1/(ψ_max − ψ)) while eᵀSe stays bounded, so φ_ψ → 0 and
// μ_ψ → ∞: ε(ψ) → ∞ at both ends and has an interior minimum. TunePsi samples ε(ψ) for a plot
// (eps_curve) and reports which behaviour the data show (interior_minimum).
//
// For a nonlinear ClosedLoopModel the objective is either the ultimate envelope ε at the attracting
// level (kMinimizeEps; region.hpp chain argument) or the radius of the largest ball inside the
// certified Ω_c (kMaximizeRegion, √(c/λ_max(R)), comparable across ψ unlike c itself).
//
// Method: the curve is sampled at curve_points values of ψ on (margin·ψ_max, (1 − margin)·ψ_max);
// the best sample is refined by NLopt LN_COBYLA (derivative-free; ε(ψ) costs one Lyapunov solve)
// on the bracket between its neighbours, in log ε (or −radius) for a well-scaled objective.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "stabilis/certify/certificate.hpp"
#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify {

enum class PsiObjective {
  kMinimizeEps,     // smallest ε (linear: ε(ψ) for the given δ̄; model: ε at the attracting level)
  kMaximizeRegion,  // largest ball radius inside the certified Ω_c (model only)
};
std::string PsiObjectiveToString(PsiObjective objective);
bool StringToPsiObjective(const std::string& text, PsiObjective* objective);

struct PsiTuningOptions {
  PsiObjective objective = PsiObjective::kMinimizeEps;
  int curve_points = 60;       // samples of the objective on (0, ψ_max) for the plot (≥ 3)
  double margin = 1e-3;        // relative distance kept from 0 and ψ_max, in (0, 0.5)
  double xtol_rel = 1e-6;      // NLopt relative tolerance on ψ
  int max_evaluations = 100;   // NLopt evaluations of the refinement
  LyapunovOptions lyapunov;    // for the linear objective (the model objective uses its own options)
  // Called after each evaluation with the evaluations so far and the budget, curve_points +
  // max_evaluations; once more with done = budget at the end (the refinement may stop early).
  std::function<void(int done, int budget)> progress;

  bool IsValid(std::string* error) const;
};

struct PsiTuningResult {
  bool ok = false;            // a ψ with a finite objective was found
  double psi_best = 0.0;
  double eps_best = 0.0;      // objective at psi_best: ε, or the region radius for kMaximizeRegion
  double psi_max = 0.0;
  // (ψ, objective) samples, sorted by ψ; +inf where no certificate exists (kMinimizeEps), 0 where
  // no region is certified (kMaximizeRegion).
  std::vector<std::pair<double, double>> eps_curve;
  bool interior_minimum = false;  // the best sample is strictly inside the curve, not at an end
  std::string optimizer;          // "samples + NLopt LN_COBYLA"
  int evaluations = 0;            // objective evaluations (curve + refinement)
  Certificate best;               // certificate at psi_best
  std::string message;
};

// ψ for the linear certificate with ‖δ‖ ≤ δ̄ (objective kMinimizeEps only).
// @throws InputError for bad sizes, δ̄ ≤ 0, invalid options, or kMaximizeRegion.
PsiTuningResult TunePsi(const Eigen::MatrixXd& A_C, const Eigen::MatrixXd& S, double delta_bar,
                        const PsiTuningOptions& options = {});

// ψ for the nonlinear certificate (CertifyClosedLoop with `certificate_options`, whose psi is
// overridden). Each evaluation is a full CertifyClosedLoop (a region scan); with the NLopt estimate
// switched on that is ~100× the cost of the interval proof alone. @throws InputError for an invalid model or options.
PsiTuningResult TunePsi(const ClosedLoopModel& model, const Eigen::MatrixXd& S,
                        const CertificateOptions& certificate_options, const PsiTuningOptions& options = {});

}  // namespace stabilis::certify
