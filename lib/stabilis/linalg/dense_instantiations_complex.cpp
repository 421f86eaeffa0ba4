// The complex-matrix decompositions that linalg/dense.hpp declares `extern template`, compiled
// once (a unit of their own so that a parallel build compiles them beside the real ones).
#include "stabilis/linalg/dense.hpp"

#define STABILIS_EIGEN_INSTANTIATE(...) template __VA_ARGS__;
STABILIS_EIGEN_COMPLEX(STABILIS_EIGEN_INSTANTIATE)
