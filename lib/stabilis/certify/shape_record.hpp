// What the search for the certificate's shape tried (shape_search.hpp, `certificate.S: optimize`),
// kept with the certificate and written to design.json's certificate.shape_search.
#pragma once

#include <string>
#include <vector>

namespace stabilis::certify {

struct ShapeCandidate {
  std::string rule;      // "S = I" or "SDP: best-conditioned R at decay ..."
  double decay = 0.0;    // β asked beyond ψ (0 for S = I)
  double kappa = 0.0;    // κ(R) of the candidate's R
  std::string status;    // CertificateStatusToString of its certificate ("" when the program failed)
  double region_c = 0.0;
  double region_radius = 0.0;  // √(c/λ_max(R)): the ball the certificate headlines
  double stay_radius = 0.0;    // √(c/λ_min(R)): the ball around Ω_c
};

struct ShapeSearch {
  std::vector<ShapeCandidate> candidates;  // S = I first
  int chosen = 0;
  // region_radius(chosen) / region_radius(S = I); 0 when S = I certified no region.
  double radius_gain = 0.0;
};

}  // namespace stabilis::certify
