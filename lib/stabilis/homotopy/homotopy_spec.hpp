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
//
// Values may be expressions of parameters (read exactly, then rounded to double).
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "stabilis/model/spec.hpp"

namespace stabilis::homotopy {

struct HomotopySpec {
  double alpha = 1;                // α > 0
  std::vector<double> outer_gain;  // r_max coefficients c_0..c_{r_max−1}, Hurwitz
  Eigen::VectorXd x0;              // n
  Eigen::VectorXd y_ref;           // m (zeros when absent)
  Eigen::VectorXd u_max;           // m (+inf when absent)
  SourcePosition where;            // the section
};

// Reads and checks the section. `r_max` is the largest relative degree (FeedbackLinearization
// ::max_degree), which fixes the number of outer gains.
// @throws InputError (with the offending entry's position) when the section is missing, a key
//         is unknown or missing (alpha, outer_gain, x0 are required), or a value is out of range.
HomotopySpec ReadHomotopySpec(const model::PlantSpec& spec, int r_max);

}  // namespace stabilis::homotopy
