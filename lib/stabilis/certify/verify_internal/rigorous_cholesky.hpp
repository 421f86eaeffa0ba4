// The floating-point kernels of the rigorous definiteness proof (see verify_definiteness.hpp for
// the lemma). Inputs are validated by the caller: mid symmetric, radius ≥ 0 and symmetric,
// everything finite, same n × n shape.
#pragma once

#include <string>

#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify::verify::internal {

struct RigorousCholeskyOutcome {
  bool proven = false;
  double shift = 0.0;         // c subtracted from the diagonal
  double lambda_lower = 0.0;  // proven lower bound of λ_min(A) when proven
  std::string detail;
};

// Tries to prove that every symmetric A with |A − mid| ≤ radius is positive definite.
RigorousCholeskyOutcome ProveByShiftedCholesky(const Eigen::MatrixXd& mid,
                                               const Eigen::MatrixXd& radius);

// Tries to prove that no symmetric A with |A − mid| ≤ radius is positive semidefinite, using the
// eigenvector of the smallest eigenvalue of mid as witness x: true iff a rigorous upper bound of
// xᵀ mid x + |x|ᵀ radius |x| is negative. *detail receives the bound.
bool DisproveByWitness(const Eigen::MatrixXd& mid, const Eigen::MatrixXd& radius,
                       std::string* detail);

}  // namespace stabilis::certify::verify::internal
