// The `homotopy` section of a plant spec: the data of the continuation controller
// (Borisevich & Schullerus eq. (13) and the outer loop of Remark 1).
//
//   homotopy:
//     alpha: 20                 # α > 0 of eq. (13): speed along the continuation curve
//     outer_gain: [100]         # c_0..c_{r_max−1} of the outer loop v_j = −Σ_k c_k H_j^(k)
//                               # (H built from y − y_ref); s^r + c_{r−1}s^{r−1} + … + c_0
//                               # must be Hurwitz (a single number is accepted if r_max = 1)
//     x0: [1, 1]                # plant initial state: a list in state order or a mapping
//                               # name -> value (missing states 0); values may use parameters
//     y_ref: [0, 0]             # optional output set point (default 0), list in output order
//     u_max: [100, 100]         # optional |u_i| ≤ u_max_i (a number for all; default none)
//     outer_integral_gain: 0    # optional k_I ≥ 0: a PI outer loop (the paper's eq. (37) for
//                               # r = 1), v_j = −k_I ξ_j − Σ_k c_k H_j^(k), ξ_j = ∫ H_j^(0) dt;
//                               # s^(r+1) + c_{r−1}s^r + … + c_0 s + k_I must be Hurwitz
//     sample_period: 1e-3       # optional Ts of the runtime (sampled) controller, s (default
//                               # 1e-3): the sampled runs of `stabilis report` and the export
//     inner_loop:               # optional cascade (the paper's Sec. 5.2 motor structure):
//       states: [i_sd, i_sq]    #   plant states the outer homotopy loop commands as its inputs,
//                               #   one per plant input, in output order; the outer model is the
//                               #   remaining states with these as inputs (they must enter it
//                               #   affinely, and the outputs must not depend on them)
//       kp: [2000, 2000]        #   inner PI per state on ν = ẋ_inner after exact decoupling,
//       ki: [1e6, 1e6]          #   plant input = g_I(x)⁻¹(ν − f_I(x)): s² + kp s + ki per state
//       input_limit: [400, 400] #   optional |plant input| bounds (e.g. the inverter's voltage):
//                               #   the input is clipped, the PIs track what it realises
//
// Values may be expressions of parameters (read exactly, then rounded to double).
#pragma once

#include <vector>

#include "stabilis/linalg/dense.hpp"
#include "stabilis/model/spec.hpp"

namespace stabilis::homotopy {

struct HomotopySpec {
  double alpha = 1;                // α > 0
  std::vector<double> outer_gain;  // r_max coefficients c_0..c_{r_max−1}, Hurwitz
  double outer_integral_gain = 0;  // k_I ≥ 0 (0: a P outer loop)
  Eigen::VectorXd x0;              // n
  Eigen::VectorXd y_ref;           // m (zeros when absent)
  Eigen::VectorXd u_max;           // m (+inf when absent)
  double sample_period = 1e-3;     // Ts of the runtime controller, s
  std::vector<int> inner_states;   // cascade: commanded plant states (empty: none)
  Eigen::VectorXd inner_kp, inner_ki;  // PI gains per inner state (cascade only)
  Eigen::VectorXd inner_input_limit;   // |plant input i| ≤ this (cascade only; +inf: none)
  SourcePosition where;            // the section
};

// Reads and checks the section. `r_max` is the largest relative degree (FeedbackLinearization
// ::max_degree), which fixes the number of outer gains.
// @throws InputError (with the offending entry's position) when the section is missing, a key
//         is unknown or missing (alpha, outer_gain, x0 are required), or a value is out of range.
HomotopySpec ReadHomotopySpec(const model::PlantSpec& spec, int r_max);

// The `inner_loop.states` of the section as state indices (empty without an inner loop).
// @throws InputError for an unknown or repeated state, a wrong count or a missing key.
std::vector<int> ReadInnerLoopStates(const model::PlantSpec& spec);

}  // namespace stabilis::homotopy
