// The robust certificate against reality (issue 23): the runtime's controller (the code that
// embeds, continuous law) run on plants drawn from the parameter box.
//
// Draws: every vertex of the box (the first 64 when there are more than six parameters), the
// point where the designer's bound of φ_P was lowest, and `random_draws` uniform points, all
// seeded. Each plant is the spec with its uncertain parameters set to the draw
// (PlantSpec::AtUncertainValues: derived parameters follow exactly). Each run starts on the
// boundary of Ω_c (a seeded direction), is disturbed in the certified class (the simulation
// section's channels when they lie in it, otherwise uniform draws of the spec's bounds), and is
// checked at every recorded point: eᵀRe ≤ c throughout, and after the finite time |e_k| within
// final_box_k where the integrator resolves that box (final_box > 1000 atol).
#pragma once

#include <string>
#include <vector>

#include "stabilis/certify/certificate.hpp"
#include "stabilis/pipeline/plant.hpp"
#include "stabilis/report/design_json.hpp"

namespace stabilis::pipeline {

struct RobustStudy {
  bool checked = false;          // runs were made (the certificate is certified and robust)
  int runs = 0, held = 0;        // runs made / those that stayed inside the proven sets
  int vertices = 0;              // of them, at vertices of the box
  double max_level_ratio = 0;    // max eᵀRe / c after the start, over every run (≤ 1 when held)
  double max_box_ratio = 0;      // max |e_k| / final_box_k after the finite time (≤ 1 when held)
  bool box_checked = false;
  // At the point where φ_P is lowest (the tightest, usually a vertex): the same ratios for its run.
  Eigen::VectorXd tightest_point;
  double tightest_level_ratio = 0, tightest_box_ratio = 0;
  double t_final = 0;
  std::string disturbances;      // in words
  std::string failure;           // the first solver message when a run did not finish
};

// @pre the certificate is the design's (certified, robust); `random_draws` ≥ 0. Deterministic.
RobustStudy StudyRobustLoop(const LoadedPlant& plant, const report::DesignArtifact& design,
                            const certify::Certificate& certificate, int random_draws = 24);

}  // namespace stabilis::pipeline
