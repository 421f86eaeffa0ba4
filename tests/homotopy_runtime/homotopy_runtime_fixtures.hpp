// Shared by the tests of the sampled homotopy controller: the bundled problems and a bitwise
// comparison.
#pragma once

#include <cmath>
#include <cstring>
#include <string>

#include "stabilis/homotopy/homotopy_problem.hpp"
#include "stabilis/model/spec.hpp"

namespace stabilis::homotopy::testing {

inline constexpr double kFoldRoot = -1.324717957244746;  // real root of x³ − x + 1

inline HomotopyProblem LoadBundled(const std::string& name) {
  return LoadHomotopyProblem(
      model::ReadPlantSpec(std::string(STABILIS_SOURCE_DIR) + "/problems/" + name + ".yaml"));
}

// Same bits, or both NaN.
inline bool SameBits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0 || (std::isnan(a) && std::isnan(b));
}

}  // namespace stabilis::homotopy::testing
