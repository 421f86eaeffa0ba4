// The Jordan structure of a real matrix M at a known eigenvalue λ, from numerical ranks.
//
// With N = M − λI and d_k = n − rank(N^k) (d_0 = 0), the number of Jordan blocks of size ≥ k
// at λ is d_k − d_{k−1}; d_1 is the geometric multiplicity. Ranks count the singular values of
// N^k above tolerance · ‖N‖₂^(k−1) (rounding in M of size e perturbs N^k by about k e ‖N‖^(k−1)).
// This is only as good as the gap between the rounding level and the tolerance: a nearly
// defective M (a tiny but non-zero coupling) is reported defective. Cost: one SVD of an n×n
// (complex for complex λ) matrix per power, at most `algebraic_multiplicity` powers.
#pragma once

#include <complex>
#include <vector>

#include "stabilis/linalg/dense.hpp"

namespace stabilis::design::internal {

struct JordanStructure {
  int geometric_multiplicity = 0;  // d_1
  std::vector<int> block_sizes;    // descending; empty if the d_k were inconsistent
};

// @pre M square, algebraic_multiplicity ≥ 1, tolerance > 0.
JordanStructure MeasureJordanStructure(const Eigen::MatrixXd& M, std::complex<double> lambda,
                                       int algebraic_multiplicity, double tolerance);

}  // namespace stabilis::design::internal
