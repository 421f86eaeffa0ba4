// Exact linearization at the operating point (Rubio 2018 eqs. (5)-(6)):
//   A = ∂f/∂x(x*, u*),  B = ∂f/∂u(x*, u*),  C = ∂h/∂x(x*).
#pragma once

#include "stabilis/analysis/operating_point.hpp"
#include "stabilis/linalg/dense.hpp"
#include "stabilis/model/plant_model.hpp"

namespace stabilis::analysis {

struct Linearization {
  Eigen::MatrixXd A, B, C;                     // nearest doubles of the exact values
  model::ExprMatrix A_exact, B_exact, C_exact;  // exact at (x*, u*)
  bool exact = false;  // every entry of A and B is rational (exact verification possible)
};

Linearization Linearize(const model::PlantModel& model, const OperatingPoint& point);

}  // namespace stabilis::analysis
