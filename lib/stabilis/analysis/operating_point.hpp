// The operating point (x*, u*) of a spec: given explicitly, or found by trim.
//
// Trim solves f(x*, u*) = 0 for the spec's free variables with the others held fixed, by
// Levenberg–Marquardt (Ceres) on the compiled model with its exact Jacobian. A point that is
// not an equilibrium is not an error (Rubio 2018 linearizes the manipulator at x = 0, u = 0,
// where gravity gives ẋ₆ = g): its residual f(x*, u*) is reported and carried into the
// certificate's remainder δ (whether the spec declares it so, `operating_point.equilibrium`, is
// judged by the pipeline: pipeline/point_findings.hpp). Nor is a trim whose solution is one of a
// family: TrimSummary counts the free directions at the solution.
#pragma once

#include <ginac/ginac.h>

#include <string>
#include <vector>

#include "stabilis/linalg/dense.hpp"
#include "stabilis/model/plant_model.hpp"
#include "stabilis/model/spec.hpp"

namespace stabilis::analysis {

struct TrimOptions {
  int max_iterations = 200;          // iterations of each solve (Levenberg–Marquardt, Powell's dogleg)
  int multistart_starts = 32;        // starts in the box of the free unknowns' bounds (0: no search)
  double residual_tolerance = 1e-10;  // accept when ‖f‖∞ ≤ tol · (1 + max |term| scale)
  bool IsValid(std::string* error) const;
};

// Another solution of the trim inside the bounds of the free unknowns (multistart), and whether
// it is a stable steady state of the open loop (every eigenvalue of ∂f/∂x there in Re < 0).
struct SteadyState {
  Eigen::VectorXd x, u;
  double spectral_abscissa = 0;  // max Re λ(∂f/∂x) at the point
  bool stable = false;
};

struct TrimSummary {
  bool attempted = false;
  bool converged = false;
  int iterations = 0;           // of the solve that gave the point
  // How it was found: "Levenberg-Marquardt from the guess" (the first try), "Powell's dogleg from
  // the guess" (when LM stalled), or "Powell's dogleg from a start in the bounds" (neither run from
  // the guess converged; the solution nearest the guess, in units of the bounds, is taken).
  std::string method;
  // When every free unknown has bounds: the box was searched from multistart_starts
  // deterministic (Halton) starts, and the other solutions found in it are listed (the chosen one
  // is not). Empty search (0 starts) when some free unknown is unbounded.
  int multistart_starts = 0;
  std::vector<SteadyState> other_steady_states;
  bool stable = false;               // the chosen point is a stable steady state of the open loop
  double spectral_abscissa = 0;      // max Re λ(∂f/∂x) at the chosen point
  double initial_residual = 0;  // ‖f‖₂ at the guess
  double final_residual = 0;    // ‖f‖₂ at the solution
  std::string message;
  // Uniqueness: J = ∂f/∂z_free at the solution (n × k, k the free unknowns, in the spec's order:
  // free states, then free inputs) has numerical rank r, the count of its singular values above
  // rank_tolerance = max(n, k) · ε · σ_max (JacobiSVD; LAPACK's and numpy's matrix_rank default).
  // free_directions = k − r = dim null(J): when > 0 (always when k > n, e.g. nothing fixed), the
  // solution is, to first order, one point of a free_directions-dimensional family, and trim
  // returned the one nearest its guess. Cost: one O(n k min(n, k)) SVD.
  int jacobian_rank = 0;
  int free_directions = 0;
  double rank_tolerance = 0;
  std::vector<std::string> free_names;  // the free unknowns' names in the spec, in J's column order
};

struct OperatingPoint {
  std::vector<GiNaC::ex> x_exact, u_exact;  // exact (rational when the data are)
  Eigen::VectorXd x, u;
  Eigen::VectorXd residual;  // f(x*, u*)
  double residual_norm = 0;  // ‖f(x*, u*)‖₂
  // ‖f(x*, u*)‖ small relative to the scale of f's terms (exactly zero for explicit points
  // whose residual is exactly zero).
  bool is_equilibrium = false;
  bool exact = false;  // x*, u* and the residual are rational
  TrimSummary trim;
};

// Explicit point: evaluated exactly. Trim: solved; on failure `trim.converged` is false and
// the point holds the best iterate (the caller must look).
OperatingPoint FindOperatingPoint(const model::PlantSpec& spec, const model::PlantModel& model,
                                  const TrimOptions& options = {});

}  // namespace stabilis::analysis
