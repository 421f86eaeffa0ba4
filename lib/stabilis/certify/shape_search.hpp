// The shape of the Lyapunov function searched for the largest certified ball (issue 21,
// `certificate.S: optimize`). S = I is arbitrary, and the ball ‖e‖ ≤ √(c/λ_max(R)) that a
// certificate headlines shrinks with R's condition: on the cart-pole R of S = I has κ ≈ 450, and
// the ball inside Ω_c is 21× thinner than the ball around it.
//
// Candidates: S = I (the baseline, and the fallback), and for decays β = f·(ψ_max − ψ) (f from
// `decay_fractions`) the best-conditioned R with A_CᵀR + RA_C + (ψ + β)R ⪯ 0, from the semidefinite
// program of common_lyapunov.hpp (minimise γ, I ⪯ R ⪯ γI). Each such R is certified as the R of
// S′ = −(A_CᵀR + RA_C + ψR) ⪰ βR: the certificate re-solves R from S′ and proves its region by the
// usual interval proof and independent verifier. The SDP proposes; the proof decides. The chosen
// candidate is the certified one with the largest ball radius (any certified one beats any other
// status; with none certified, S = I stays).
#pragma once

#include <string>
#include <vector>

#include "stabilis/certify/certificate.hpp"
#include "stabilis/certify/region.hpp"
#include "stabilis/certify/shape_record.hpp"

namespace stabilis::certify {

struct ShapeSearchOptions {
  std::vector<double> decay_fractions = {0.1, 0.3, 0.5, 0.7, 0.9};
};

struct ShapeSearchResult {
  Certificate certificate;  // the chosen candidate's, S_rule saying which
  ShapeSearch search;
};

// @throws InputError for an invalid model or options (as CertifyClosedLoop).
ShapeSearchResult OptimizeCertificateShape(const ClosedLoopModel& model, const CertificateOptions& options,
                                           const ShapeSearchOptions& search = {});

}  // namespace stabilis::certify
