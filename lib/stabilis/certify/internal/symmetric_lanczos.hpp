// Largest eigenvalue of a symmetric operator known through products (internal): the Lanczos
// iteration with full reorthogonalisation, for the 2-norm figures of the Lyapunov solver
// (sep = 1 / λ_max(H) and ‖T̃‖₂ = √λ_max(T̃ᵀT̃), lyapunov.hpp).
//
// The Ritz value θ returned never exceeds λ_max (up to rounding): it is a lower bound that the
// iteration drives up until the Ritz pair's residual β|s_k| is at most `tolerance` · |θ|, the
// Krylov space is invariant, or max_steps products were spent. The start vector is a fixed
// pseudo-random one, so the answer is the same in every process.
#pragma once

#include <functional>

#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify::internal {

struct LanczosResult {
  double value = 0.0;     // the largest Ritz value θ
  double residual = 0.0;  // β_k |s_k|: some eigenvalue lies within it of θ
  int steps = 0;          // products with the operator
  bool converged = false;
};

// apply(x, y) sets y = M x for the n-vector x (M symmetric).
LanczosResult LargestEigenvalue(Eigen::Index n, const std::function<void(const double*, double*)>& apply,
                                double tolerance = 1e-7, int max_steps = 150);

// λ_max of the symmetric matrix whose upper triangle is stored in `upper` (the strictly lower
// triangle is not read): dense eigenvalues below order 64, Lanczos over dsymv above.
double LargestEigenvalueOfUpper(const Eigen::MatrixXd& upper);

// ‖M‖₂ of a square M: the largest singular value (JacobiSVD below order 64, Lanczos on MᵀM above).
double SpectralNorm(const Eigen::MatrixXd& M);

}  // namespace stabilis::certify::internal
