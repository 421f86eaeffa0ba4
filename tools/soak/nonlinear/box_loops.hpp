// The closed loop of an honest design at parameter points of the spec's box P (the robust twin of
// the nonlinear soak, issue 23): the witnesses of witnesses.hpp, run on these loops, refute a
// robust claim wherever in P it fails.
//
// A robust certificate keeps the nominal controller (x*, u*, K) and claims its numbers for every
// p ∈ P with A_C(p) = A(p) − B(p)K, [A B](p) = ∂f/∂z(z*; p) (DESIGN.md;
// certify/robust_certificate.hpp). The loop at p has
//   A_C_true(p)   = [A B](p) M exactly (rational when the data are), M = [I; −K] on the stored K;
//   A_C_stored(p) = stored A_C + (A_C_true(p) − A_C_true(p₀)), the stored reading moved by the
//                   same exact change (p₀ nominal),
// so that a witness refuting both readings at p refutes the claim whichever A_C it refers to, as
// at p₀. Its double model (RandomPlant::AtParameters) serves the searches only; the decision is
// PrecisePlant(spec, p), exact or at kDigits digits.
//
// Points: the 2^|P| vertices (f is affine in every p_k of the soak's plants, so the supremum of
// ‖δ‖ and the infimum of λ_min(S′(p), R) over P are attained at a vertex) and a few random points
// of P (doubles strictly inside the box, exactly).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "nonlinear/exact_plant.hpp"
#include "nonlinear/random_plant.hpp"
#include "nonlinear/witnesses.hpp"
#include "stabilis/model/spec.hpp"

namespace stabilis::soak {

struct BoxLoop {
  std::string label;  // "vertex (p2 = 0.4415, p5 = -1.32)" or "random point (...)"
  ExactVector p;      // the parameter point, exact, in ParameterBox order
  bool vertex = false;
  RandomPlant plant;  // the double model at p
  std::unique_ptr<PrecisePlant> precise;
  Loop loop;  // points at plant and *precise: a BoxLoop does not move
};

// The loops at the vertices of the box of `spec` (which may be a widened spec of the same plant)
// and at `random_points` random points of it, for the honest design's `nominal` loop (its x*,
// u*, K, stored A_C and A_C_true at p₀ = the spec's nominal values). Empty when the spec has no
// ranges. The entries are heap-allocated because each Loop points into its own entry.
std::vector<std::unique_ptr<BoxLoop>> LoopsOverBox(const RandomPlant& plant,
                                                   const model::PlantSpec& spec,
                                                   const Loop& nominal, int random_points,
                                                   Random& random);

}  // namespace stabilis::soak
