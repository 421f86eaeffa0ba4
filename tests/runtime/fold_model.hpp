// The fold of Borisevich & Schullerus Sec. 2 (x' = u, y = x(x² − 1) + 1, r = 1) as the `Model`
// of runtime/homotopy_controller.hpp, eq. (11) by hand: A = [λ(3x² − 1) + 1 − λ, y − η], B = 0,
// H = (1 − λ) η + λ y. Shared by the runtime tests, including the -fno-exceptions build.
#pragma once

namespace stabilis::runtime::test_models {

struct FoldModel {
  static constexpr int kStates = 1, kInputs = 1, kCompanion = 1, kRMax = 1;
  static constexpr int kRelativeDegree[1] = {1};
  static void Evaluate(const double* in, double* out) noexcept {
    const double x = in[0], eta = in[1], l = in[2], y = x * (x * x - 1) + 1;
    out[0] = l * (3 * x * x - 1) + 1 - l;
    out[1] = y - eta;
    out[2] = 0;
    out[3] = (1 - l) * eta + l * y;
  }
};

}  // namespace stabilis::runtime::test_models
