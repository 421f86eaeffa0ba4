// How tight a certified region is (issue 21): the falsification level of the certificate's own R.
//
// A certified Ω_c = {eᵀRe ≤ c} rests on V̇ = 2eᵀR f_cl(e, d) ≤ −φV + η(c) < 0 on every level
// eᵀRe = c′ with ultimate_c < c′ ≤ c, for every admissible disturbance d, d = 0 among them
// (f_cl(e, d) = f(x* + e, u* − Ke + d_u) + d_x). So a point e on a level c′ > ultimate_c and an
// admissible d with V̇(e, d) ≥ 0 show that no argument of this kind — invariant levels of this
// V, descending to the ultimate level — can certify c′ or beyond with this R. The disturbance
// tried at e is the one the linearisation in u makes worst, d_u = d̄_u BᵀRe/‖BᵀRe‖ with
// B = ∂f/∂u(x* + e, u* − Ke) (exactly worst where f is affine in u), and d_x = d̄_x Re/‖Re‖
// (exactly worst), with the model's 2-norm bounds d̄_u, d̄_x: admissible, so a V̇ ≥ 0 found with
// it is a witness whatever f is. The smallest such
// level found, c_f, is an upper bound on what any proof of this shape could reach (the proof's
// losses, the box, the Hessian bound over it, Young's inequality, stand between c and c_f), and
// c < c_f is a soundness check of the certificate that needs no interval arithmetic.
//
// Method: levels c′ on a geometric grid (factor `growth`) from ultimate_c upward to
// `max_ratio`·c, each sampled at `samples` points e = √c′ L⁻ᵀz (R = LLᵀ, z uniform on the unit
// sphere, a fixed seed) plus ±√c′ times each eigenvector of R scaled onto the level; at the first
// level with a sample V̇ ≥ 0, bisection on log c′ between it and the last clean level
// (`bisection_steps`). On each level, from the `polish_starts` samples with the largest V̇, a local
// ascent of V̇ on the level set (forward-difference gradient in y = Lᵀe preconditioned by the inverse
// magnitudes of V̇'s quadratic part at e = 0, projected on the sphere,
// `polish_iterations` steps) looks for the failing set between the samples. A sampled bound: it can miss the points where V̇ ≥ 0 first happens, so c_f
// may be too high (never too low: each failing sample is a witness, evaluated in doubles). A point
// where f is not a finite number (outside its domain) fails too, with V̇ = +inf: no region proof
// can contain it either.
#pragma once

#include <string>

#include "stabilis/certify/region.hpp"
#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify {

struct FalsificationOptions {
  int samples = 2000;         // random points per level (≥ 1)
  double growth = 2.0;        // factor between scanned levels (> 1)
  double max_ratio = 1e8;     // the scan ends at max_ratio · region_c (> 1)
  int bisection_steps = 12;   // on log c′ after the first failing level (≥ 0)
  int polish_starts = 4;      // local ascents of V̇ on each level, from the best samples (≥ 0)
  int polish_iterations = 40; // steps of each (≥ 0)
  unsigned seed = 20261224;   // of the sphere samples
  bool IsValid(std::string* error) const;
};

struct FalsificationBound {
  bool found = false;        // a level with V̇ ≥ 0 was found below max_ratio · region_c
  double level = 0.0;        // c_f: the smallest failing level found (found only)
  double scanned_to = 0.0;   // the largest level scanned
  Eigen::VectorXd witness;   // e on {eᵀRe = c_f} with V̇(e) ≥ 0 (found only)
  double witness_vdot = 0.0; // V̇ there, under the disturbance the header names
  // A sample with V̇ ≥ 0 on a level in (ultimate_c, region_c]: the certificate is contradicted
  // (with floating-point V̇; see the header). False for every sound certificate.
  bool contradicts_certificate = false;
  int evaluations = 0;       // points evaluated
  std::string method;        // one line for people
};

// The falsification level of `R` for the closed loop `model` above `ultimate_c`, scanning up from
// there past `region_c`. @throws PreconditionError for invalid options, an R that is not positive
// definite, or sizes that do not match the model.
FalsificationBound FalsifyRegion(const ClosedLoopModel& model, const Eigen::MatrixXd& R, double ultimate_c,
                                 double region_c, const FalsificationOptions& options = {});

}  // namespace stabilis::certify
