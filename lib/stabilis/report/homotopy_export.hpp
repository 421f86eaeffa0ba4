// `stabilis export SPEC.yaml --format cpp-header` for a spec with a `homotopy:` section: the
// model functions of the homotopy-continuation controller (Borisevich & Schullerus eqs.
// (9)-(11)) as generated C++, for the sampled runtime controller
// (lib/stabilis/runtime/homotopy_controller.hpp).
//
// The header (C++17, only <cmath>, <limits> and the runtime headers; no heap, no exceptions)
// holds, in namespace stabilis_generated::<spec name>:
//   Model             kStates n, kInputs m, kCompanion Σ r_j, kRMax r_max, kRelativeDegree[m];
//                     Evaluate(in = (x, z, Λ), out = (A row-major m×(m+1), B, H^(k), k < r_j)),
//                     the tape homotopy::HomotopySystem evaluates in the simulator printed
//                     instruction by instruction (model/tape_codegen.hpp), so the exported
//                     functions return the simulator's doubles bit for bit;
//                     OutputError(x, e): e = h(x) − y_ref (what the controller drives to 0)
//   kParams           α, the outer gains c_0..c_{r_max−1}, u_max, the sample period, σ_ref of
//                     the conditioning monitor and the switching thresholds (the simulator's
//                     SwitchingOptions defaults)
//   kX0, kYRef, names, and `using Controller = HomotopyController<Model>`.
// The banner names the command and the spec's SHA-256.
#pragma once

#include <string>

#include "stabilis/homotopy/homotopy_problem.hpp"

namespace stabilis::report {

struct HomotopyExportInput {
  const homotopy::HomotopyProblem* problem = nullptr;
  double sample_period = 1e-3;  // Ts > 0 of the sampled controller, s
  std::string command;          // the command line, for the banner
};

// @throws InputError when the sample period is not > 0 and finite, or α·Ts ≥ 1 (the law's
//         step along the curve per sample would exceed a unit path length).
std::string ExportHomotopyHeader(const HomotopyExportInput& input);

}  // namespace stabilis::report
