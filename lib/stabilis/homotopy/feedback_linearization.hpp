// Input-output feedback linearization, symbolically: Lie derivatives, relative degrees,
// decoupling matrix A(x), drift term B(x) and det A(x).
//
// Borisevich & Schullerus (notation of the paper, j = output, i = input):
//   L_v φ = ∂φ/∂x · v                                   Lie derivative (below eq. (2))
//   r_j = 1 + min{k : L_{g_i} L_f^k h_j ≢ 0 for some i}  relative degree (eq. (2))
//   A_ji(x) = L_{g_i} L_f^{r_j−1} h_j                      decoupling matrix (eq. (3)), m×m
//   B_j(x)  = L_f^{r_j} h_j                                so y_j^(r_j) = B_j + A_j u (eq. (4))
// Every expression is simplified with GiNaC normal() (rational functions; functions such as
// cos(2 x₂) are treated as independent symbols, so identities like sin² + cos² = 1 are not
// used: "≢ 0" means "not zero after normal()").
//
// The relative degree is generic: where the row A_j(x) vanishes, the input does not appear
// after r_j differentiations and the degree is higher (or undefined). That set is reported as
// the equations that vanish on it (the numerators of the row's non-zero entries): for the fold
// y = x(x² − 1) + 1, ẋ = u it is 3x² − 1 = 0; for the induction motor φ_r = 0.
#pragma once

#include <ginac/ginac.h>

#include <string>
#include <vector>

#include "stabilis/homotopy/affine_model.hpp"
#include "stabilis/model/plant_model.hpp"

namespace stabilis::homotopy {

// L_v φ = Σ_k ∂φ/∂x_k · v_k, normal()-ised. @pre v.size() == x.size().
GiNaC::ex LieDerivative(const GiNaC::ex& phi, const std::vector<GiNaC::ex>& v,
                        const std::vector<GiNaC::symbol>& x);

// Everything eq. (2)-(4) says about one output y_j = h_j(x).
struct OutputDegree {
  // Relative degree r_j (eq. (2)), generic; 0 when no input appears in the first n
  // derivatives (then y_j cannot be linearized and the analysis status says so).
  int r = 0;
  // L_f^k h_j for k = 0..r_j (the last one is B_j, eq. (4)); k = 0..n when r_j = 0.
  std::vector<GiNaC::ex> Lf_h;
  // L_{g_i} L_f^{r_j−1} h_j, i = 1..m: row j of A(x) (eq. (3)); empty when r_j = 0.
  std::vector<GiNaC::ex> A_row;
  // The degree exceeds r_j exactly where all of these vanish: the numerators of the non-zero
  // entries of A_row, each with its integer content divided out and factored over ℚ (with
  // functions such as cos(2 x₂) treated as symbols).
  std::vector<GiNaC::ex> drop_equations;
  // One expression whose real zero set is that set: the single drop equation, or the sum of
  // their squares when there are several (e.g. for a row (x₁, x₂): x₁² + x₂²).
  GiNaC::ex drop_condition;
};

enum class FeedbackLinearizationStatus {
  kOk,                  // every r_j ≥ 1 and det A(x) ≢ 0
  kNoRelativeDegree,    // some output is not influenced by any input within n derivatives
  kSingularDecoupling,  // det A(x) ≡ 0: A is singular everywhere (eq. (5) never applies)
};
const char* FeedbackLinearizationStatusToString(FeedbackLinearizationStatus status);

struct FeedbackLinearization {
  FeedbackLinearizationStatus status = FeedbackLinearizationStatus::kOk;
  std::vector<OutputDegree> outputs;  // one per output, in output order
  int total_degree = 0;               // r = Σ_j r_j
  int max_degree = 0;                 // r_max = max_j r_j
  // Zero dynamics are present when r < n (the paper assumes n = Σ r_j, Sec. 1); reported,
  // not an error: the n − r internal states are not controlled by the output loop.
  bool has_zero_dynamics = false;
  int zero_dynamics_dimension = 0;  // max(n − r, 0)
  model::ExprMatrix A;              // m×m decoupling matrix (eq. (3)); rows of r_j = 0 are 0
  std::vector<GiNaC::ex> B;         // m entries L_f^{r_j} h_j (eq. (4))
  GiNaC::ex det_A;                  // det A(x), normal()-ised
  // The numerator of det A(x), made primitive and factored like drop_equations: plain feedback
  // linearization (5) fails exactly where it vanishes (motor: φ_r²; fold: 3x² − 1).
  GiNaC::ex singular_condition;

  std::vector<int> relative_degrees() const;
};

// Computes eq. (2)-(4) for every output. Cost: up to n Lie derivatives per output along f and
// m along the g_i, each a gradient and a normal().
FeedbackLinearization AnalyzeFeedbackLinearization(const AffineModel& model);

}  // namespace stabilis::homotopy
