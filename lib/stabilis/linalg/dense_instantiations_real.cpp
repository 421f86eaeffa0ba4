// The real-matrix decompositions that linalg/dense.hpp declares `extern template`, compiled once.
#include "stabilis/linalg/dense.hpp"

#define STABILIS_EIGEN_INSTANTIATE(...) template __VA_ARGS__;
STABILIS_EIGEN_REAL(STABILIS_EIGEN_INSTANTIATE)
