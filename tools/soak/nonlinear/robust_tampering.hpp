// The robust tamperings of the nonlinear soak (tampering.hpp, Tamper::kRobustPhiNominal …
// kRangeWidenedBypass): claims about a robust certificate (issue 23) that hold, at most, for the
// nominal plant or for the box the design was made for, with their falseness established by the
// soak's own witnesses at parameter points of the box (box_loops.hpp), never by the verifier.
//
//  phi → phi_nominal   certificate.phi set to certificate.robust.phi_nominal (φ × k when that is
//                      not above φ): false when, at a vertex p, an exact vector v has
//                      vᵀ(S′(p) − φR)v < 0 (RefuteLinear on the loop at p, both readings of A_C).
//  delta_bar vertex    the best δ̄ witnesses the soak finds at p₀ (w₀) and at the vertices (w_v at
//                      the best vertex) bracket a new δ̄ = w₀ + s (w_v − w₀), s ∈ [0.2, 0.8]: a
//                      bound the nominal plant may satisfy but the vertex does not, established by
//                      a δ̄ witness at that vertex above the new δ̄ (exactly or at kDigits digits).
//                      Not applicable when no vertex witness exceeds the nominal one (δ does not
//                      depend on p where p enters only linearly: δ = f − A_C(p)e cancels it).
//  box widened         the spec rewritten with one range widened (both ends, or one end moved
//                      outward: a vertex dropped for a new one), a tolerance enlarged, or, in a
//                      spec without ranges, a range added to a parameter; the exact new box is
//                      checked to contain the old one and to differ from it.
//     hash as is       the honest document against the widened spec: false because the design
//                      hash differs (a consistency refusal is expected, counted on its own);
//     hash bypassed    the document's spec.sha256 and spec.design_sha256 set to the widened
//                      spec's, so the mathematics decides: false when a linear witness or a δ̄
//                      witness (Ω_c, and the attracting level) at a vertex of the widened box
//                      refutes the stored φ, λ bounds or δ̄.
#pragma once

#include <nlohmann/json.hpp>

#include "nonlinear/tampering.hpp"

namespace stabilis::soak {

// `kind` is one of the robust kinds; the case's spec_yaml is set for the widened kinds.
TamperCase MakeRobustTamper(Tamper kind, const nlohmann::json& honest, const TamperContext& context,
                            Random& random);

}  // namespace stabilis::soak
