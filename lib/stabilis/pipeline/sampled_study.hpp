// The sampled certificate against reality (issue 22): the runtime's sampled controller (the code
// that embeds, sim::RuntimeStateFeedback) run on the continuous nonlinear plant.
//
//  * At the spec's Tₛ, where the certificate claims something: `runs` runs from random points on
//    the boundary of Ω_c (the sampled certificate's ellipsoid), each with seeded disturbances in the
//    certified class (the simulation section's channels when they lie in it, otherwise uniform
//    draws of the spec's bounds held for Tₛ). Every sample must stay in Ω_c, and after
//    finite_time every recorded point (four per period) inside final_box, where the integrator
//    resolves that box (final_box > 1000 atol).
//  * The period at which the loop stops converging: the noise-free run from the same start at
//    growing Tₛ (doubling from the largest certified one, then bisection to 1 %) over
//    max(t_final, 2000 Tₛ); a run converges when it does not diverge and ‖e‖ at its end is below
//    its start and its value at half time. The ratio of the
//    largest certified Tₛ to that period says how close the certificate is to the truth (1 would
//    be perfect).
#pragma once

#include <string>
#include <vector>

#include "stabilis/certify/sampled_certificate.hpp"
#include "stabilis/pipeline/plant.hpp"
#include "stabilis/report/design_json.hpp"

namespace stabilis::pipeline {

struct SampledStudy {
  bool checked = false;        // runs were made (the certificate is certified)
  int runs = 0, held = 0;      // runs checked at the spec's Tₛ / those that stayed inside
  double max_level_ratio = 0;  // max e_kᵀRe_k / c over the samples of every run (≤ 1 when held)
  double max_box_ratio = 0;    // max |e_k(t)| / final_box_k after finite_time (≤ 1 when held)
  std::string disturbances;    // what the runs were disturbed with, in words
  double diverging_period = 0; // s: the smallest Tₛ found at which the noise-free loop does not converge (0: none below the search's top)
  double converging_period = 0;  // s: the largest Tₛ found at which it still converges
  double ratio = 0;            // largest_sample_period / diverging_period (0 when not found)
  double t_final = 0;          // s, the length of every run
  bool box_checked = false;    // final_box above the integrator's resolution (1000 atol), so checked
  std::string failure;         // the first run's solver message when a run did not finish
};

// @pre certificate.sample_period > 0 and design fits the plant. Deterministic (seeded).
SampledStudy StudySampledLoop(const LoadedPlant& plant, const report::DesignArtifact& design,
                              const certify::SampledCertificate& certificate, int runs = 20);

}  // namespace stabilis::pipeline
