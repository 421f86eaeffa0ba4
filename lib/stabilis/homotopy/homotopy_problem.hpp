// A plant spec prepared for the homotopy controller: the affine model with its outputs shifted
// to the set point (Definition 1: output zeroing of y − y_ref), the feedback-linearization
// analysis (eqs. (2)-(4)), the `homotopy` section (homotopy_spec.hpp), and the scale σ_ref of
// the conditioning monitor (homotopy_controller.hpp): σ_max of the plant decoupling matrix
// A(x) (eq. (3)) at the spec's operating point when it is given explicitly, else at x0
// (1 if that is zero or not finite).
#pragma once

#include "stabilis/homotopy/affine_model.hpp"
#include "stabilis/homotopy/feedback_linearization.hpp"
#include "stabilis/homotopy/homotopy_simulation.hpp"
#include "stabilis/homotopy/homotopy_spec.hpp"
#include "stabilis/homotopy/scenario_spec.hpp"
#include "stabilis/linalg/dense.hpp"
#include "stabilis/model/spec.hpp"

namespace stabilis::homotopy {

// With an inner loop (homotopy.inner_loop, the paper's Sec. 5.2 cascade) `model` is the outer
// model (MakeCascadeAffineModel: the inner states are its inputs) and `plant` the whole spec;
// without one both are the spec's plant (`plant` with unshifted outputs).
struct HomotopyProblem {
  model::PlantSpec spec;
  AffineModel model;         // outputs h − y_ref (the outer model of a cascade)
  AffineModel plant;         // the spec's whole plant ẋ = f(x) + g(x)u, outputs unshifted
  std::vector<int> outer_states;  // spec state indices of model.x (all states without a cascade)
  FeedbackLinearization fl;  // of the shifted model (A and B do not depend on the shift)
  HomotopySpec settings;     // the `homotopy` section
  std::vector<Scenario> scenarios;  // the `scenarios` section (or its defaults), checked
  double sigma_ref = 1;      // > 0

  bool cascade() const { return !settings.inner_states.empty(); }
  // The entries of a plant state x (spec order) that the outer model sees.
  Eigen::VectorXd OuterState(const Eigen::VectorXd& x) const;
};

// True for a spec the homotopy controller is for: a `homotopy` section and no `controller`
// section (which would make it a state-feedback spec).
bool IsHomotopySpec(const model::PlantSpec& spec);

// @throws InputError for a spec the method cannot use (non-affine, not square, no relative
//         degree, no or bad `homotopy` section, a bad `scenarios` section), with the position of
//         the problem: the whole spec is checked before anything is simulated.
HomotopyProblem LoadHomotopyProblem(const model::PlantSpec& spec);

// Run options of the continuous simulator from the spec: α, outer gains, σ_ref, x0 (the outer
// states of a cascade: the continuous run treats the inner loop as ideal, x_inner = command),
// u_max; the rest at their defaults.
HomotopyRunOptions RunOptionsFromSpec(const HomotopyProblem& problem);

}  // namespace stabilis::homotopy
