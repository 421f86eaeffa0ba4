// What a certificate guarantees, said first and in the plant's units (states' names and units
// from the spec); the formal numbers of Rubio 2018 Theorem 1 (μ, φ, η, ε, c) come after it.
//
// For a certified design (certify::Certificate, every number proven by the independent
// verifier on the stored doubles):
//   from every start with ‖x − x*‖ ≤ radius (the ball inside Ω_c), the error stays within
//   ‖x − x*‖ ≤ stay_radius (Ω_c is invariant); after finite_time it is inside
//   ‖x − x*‖ ≤ final_radius, |x_k − x_k*| ≤ final_box_k, and stays there (Ω_attracting_c is
//   invariant) — for the continuous law u = u* − K (x − x*) and the spec's disturbances.
// When the certificate carries a direct decrease region (certify/decrease_region.hpp) larger than
// Ω_c whose ultimate level lies inside Ω_c, the start ball and the stay bound are that region's,
// and the finite time adds its entry time into Ω_c, ln((c_d − η/φ′)/(c − η/φ′))/φ′; the sentence
// then says which starts rest on that proof.
#pragma once

#include <string>

#include "stabilis/certify/certificate.hpp"
#include "stabilis/model/spec.hpp"

namespace stabilis::report {

// One sentence, plain text; for a design that is not certified, what it lacks.
std::string GuaranteeHeadline(const certify::Certificate& certificate, const model::PlantSpec& spec);
// The same with Unicode symbols (‖x − x*‖ ≤ …), for Markdown.
std::string GuaranteeMarkdown(const certify::Certificate& certificate, const model::PlantSpec& spec);
// "psi = …, mu = …, phi = …, delta_bar = …, eta = …, eps = …, Omega_c …" (plain text); for a
// design that is not certified only ψ, μ, φ.
std::string FormalNumbers(const certify::Certificate& certificate);
// How tight the region is against its falsification level (certify/falsification.hpp), plain
// text: "certified c = … is 0.52 of the falsification level c_f = … (radius 0.72 of √c_f's
// ball) …"; "" when it was not run.
std::string TightnessText(const certify::Certificate& certificate);
// The direct decrease proof's region (certify/decrease_region.hpp) against the Rubio route's level
// and the falsification level; "" when the certificate has none.
std::string DecreaseText(const certify::Certificate& certificate);
// The robust part in one line (plain text): the box, φ over it against the nominal φ and where it
// is lowest, the sub-boxes, and the margin with its limiting parameter; "" for a nominal
// certificate.
std::string RobustText(const certify::Certificate& certificate);
// The shape search (`certificate.S: optimize`) in one line (plain text): the shapes tried, each
// one's κ(R), status and ball radius, and the gain of the chosen one over S = I; "" without one.
std::string ShapeSearchText(const certify::Certificate& certificate);

}  // namespace stabilis::report
