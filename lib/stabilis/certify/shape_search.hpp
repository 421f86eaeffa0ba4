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
// status; with none certified, S = I stays). Candidates are proven without the optimised estimate
// of δ̄ (the estimate only ever gives an uncertified fallback, and is most of a certification's
// time; S = I keeps it). For a model with parameter ranges the SDP sees A_C at the nominal
// parameters only; each candidate is then proven over the box like any R (and S = I's certificate
// has had the common-R search of common_lyapunov.hpp, which candidates do not repeat).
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

// The chosen candidate's certificate (S_rule saying which), with every candidate in its
// shape_search. @throws InputError for an invalid model or options (as CertifyClosedLoop).
Certificate OptimizeCertificateShape(const ClosedLoopModel& model, const CertificateOptions& options,
                                     const ShapeSearchOptions& shapes = {});

// `stabilis tune --param region`: ψ and the shape together for the largest certified ball. ψ on a
// log grid of (0, ψ_max), `grid` points from 2 % to 90 % of ψ_max, then a golden-section search
// in log ψ between the best point's neighbours (`refinements` steps); at each ψ the ball of
// OptimizeCertificateShape. The search runs with `search_options` as given (the caller leaves the
// verifier out of it and certifies the result: the tune stage does).
struct RegionTuningResult {
  bool ok = false;           // some ψ certified a ball
  double psi_best = 0.0;
  double radius_best = 0.0;  // the search's ball at psi_best
  double psi_max = 0.0;      // −2 × spectral abscissa of A_C
  std::vector<std::pair<double, double>> curve;  // (ψ, ball radius; 0 where none), sorted by ψ
  bool interior_maximum = false;                 // the best grid point is not an end of the grid
  int evaluations = 0;                           // shape searches run
  std::string optimizer;
  std::string message;
};
RegionTuningResult TuneRegion(const ClosedLoopModel& model, const CertificateOptions& search_options,
                              const ShapeSearchOptions& shapes = {}, int grid = 8, int refinements = 6);

}  // namespace stabilis::certify
