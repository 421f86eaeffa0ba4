// Small numeric helpers shared by the runtime controllers: finite checks and clamps that are
// well defined for every IEEE double (NaN, ±Inf, denormals) and need no <algorithm>.
#pragma once

#include <cmath>

namespace stabilis::runtime::internal {

inline bool IsFinite(double v) { return std::isfinite(v); }

template <int K>
inline bool AllFinite(const double (&v)[K]) {
  for (int i = 0; i < K; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

// Clamps v to [lo, hi]; `lo` ≤ `hi` is a precondition, infinite bounds mean "no bound".
inline double Clamp(double v, double lo, double hi) {
  return v < lo ? lo : (v > hi ? hi : v);
}

}  // namespace stabilis::runtime::internal
