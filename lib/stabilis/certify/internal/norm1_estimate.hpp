// 1-norm estimate of an operator known only through products (internal).
//
// Hager's method as refined by Higham (LAPACK `dlacn2`, ACM TOMS 14(4), 1988): a few products with
// the operator and its transpose give a lower bound on ‖M‖₁ that is almost always within a factor
// of 3 of it. Used for ‖Ω⁻¹‖₁ of Lyapunov operators, i.e. for 1 / sep.
#pragma once

#include <functional>

#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify::internal {

// apply(x, transpose) overwrites x (length n) with M x, or Mᵀ x when transpose is true.
double EstimateOneNorm(int n, const std::function<void(Eigen::Ref<Eigen::VectorXd>, bool)>& apply);

}  // namespace stabilis::certify::internal
