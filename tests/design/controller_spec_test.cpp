// The controller section's bad combinations are spec errors with positions (issue 3).
#include <gtest/gtest.h>

#include <cmath>

#include "stabilis/design/controller_spec.hpp"
#include "stabilis/model/spec.hpp"

namespace stabilis::design {
namespace {

const std::string kPlant = R"(stabilis: 1
name: two
states: [x1, x2]
inputs: [u1, u2]
dynamics:
  x1: u1
  x2: u2
operating_point: {states: [0, 0], inputs: [0, 0]}
)";

ControllerSpec Read(const std::string& controller) {
  const auto spec = model::ParsePlantSpec(kPlant + controller, "c.yaml");
  auto c = ReadControllerSpec(spec);
  EXPECT_TRUE(c.has_value());
  return *c;
}

void ExpectError(const std::string& controller, int line, int column, const std::string& fragment) {
  try {
    Read(controller);
    ADD_FAILURE() << "no error for\n" << controller;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().line, line) << e.what();
    EXPECT_EQ(e.where().column, column) << e.what();
    EXPECT_NE(e.message().find(fragment), std::string::npos) << e.what();
  }
}

TEST(ControllerSpec, MaskAndGains) {
  const ControllerSpec c = Read("controller:\n  structure: {u1: [x1], u2: [x2]}\n  gains: {u1: {x1: 3}, u2: {x2: 4}}\n");
  EXPECT_EQ(c.structure, StructureKind::kMask);
  EXPECT_EQ(c.mode, DesignMode::kGains);
  EXPECT_TRUE(c.mask(0, 0) && c.mask(1, 1) && !c.mask(0, 1) && !c.mask(1, 0));
  EXPECT_EQ(c.gains(0, 0), 3);
  EXPECT_EQ(c.gains(1, 1), 4);
}

TEST(ControllerSpec, ComplexEigenvaluesInEveryNotation) {
  const ControllerSpec c = Read("controller:\n  eigenvalues: [-1+2i, \"-1-2*i\"]\n");
  EXPECT_EQ(c.structure, StructureKind::kFull);
  EXPECT_EQ(c.eigenvalues(0), std::complex<double>(-1, 2));
  EXPECT_EQ(c.eigenvalues(1), std::complex<double>(-1, -2));
  const ControllerSpec pairs = Read("controller:\n  eigenvalues: [[-1, 2], [-1, -2]]\n");
  EXPECT_EQ(pairs.eigenvalues(1), std::complex<double>(-1, -2));
}

TEST(ControllerSpec, BadCombinations) {
  ExpectError("controller:\n  structure: full\n", 10, 3, "needs one of 'gains', 'eigenvalues' or 'pick'");
  ExpectError("controller:\n  gains: [[1, 0], [0, 1]]\n  eigenvalues: [-1, -2]\n", 10, 3, "exactly one of");
  ExpectError("controller:\n  structure: {u1: [x1], u2: [x2]}\n  gains: {u1: {x1: 1, x2: 5}}\n", 11, 27,
              "outside the structure");
  ExpectError("controller:\n  structure: {u1: [x3]}\n  gains: [[1, 0], [0, 1]]\n", 10, 20, "'x3' is not a declared state");
  ExpectError("controller:\n  structure: diagonal\n  gains: [[1, 0], [0, 1]]\n", 10, 14, "structure must be");
  ExpectError("controller:\n  eigenvalues: [-1]\n", 10, 16, "must list 2 values");
  ExpectError("controller:\n  eigenvalues: [-1+2i, -3]\n", 10, 17, "without its conjugate");
  ExpectError("controller:\n  gains: [[1, 0]]\n", 10, 10, "expected one per input");
  ExpectError("controller:\n  pick: {objective: fastest}\n", 10, 21, "objective must be");
  ExpectError("controller:\n  pick: {gian_bounds: [0, 1]}\n", 10, 10, "unknown key 'gian_bounds'");
}

// The same plant with its input gain known to 10 % (line 9 is the controller's first line).
const std::string kRangedPlant = R"(stabilis: 1
name: two
parameters: {b: {value: 1, tolerance: 10%}}
states: [x1, x2]
inputs: [u1, u2]
dynamics: {x1: b*u1, x2: u2}
operating_point: {states: [0, 0], inputs: [0, 0]}
)";

TEST(ControllerSpec, EquilibriumShiftLimitsPerStateOnACertifiedPickOverRanges) {
  const std::string pick = "controller:\n  pick:\n    objective: max_robust_margin\n";
  const auto spec = model::ParsePlantSpec(kRangedPlant + pick + "    equilibrium_shift_limits: {x2: 0.01}\n", "c.yaml");
  const ControllerSpec c = *ReadControllerSpec(spec);
  ASSERT_EQ(c.equilibrium_shift_limits.size(), 2);
  EXPECT_TRUE(std::isinf(c.equilibrium_shift_limits(0)));
  EXPECT_EQ(c.equilibrium_shift_limits(1), 0.01);
  EXPECT_EQ(Read("controller:\n  pick: {objective: max_certified_region}\n").equilibrium_shift_limits.size(), 0);

  const auto error = [&](const std::string& controller, int line, int column, const std::string& fragment) {
    try {
      ReadControllerSpec(model::ParsePlantSpec(kRangedPlant + controller, "c.yaml"));
      ADD_FAILURE() << "no error for\n" << controller;
    } catch (const InputError& e) {
      EXPECT_EQ(e.where().line, line) << e.what();
      EXPECT_EQ(e.where().column, column) << e.what();
      EXPECT_NE(e.message().find(fragment), std::string::npos) << e.what();
    }
  };
  error(pick + "    equilibrium_shift_limits: {x3: 0.01}\n", 11, 32, "'x3' is not a declared state");
  error(pick + "    equilibrium_shift_limits: {x1: 0}\n", 11, 36, "must be a finite value > 0");
  error(pick + "    equilibrium_shift_limits: [0.01, 0.01]\n", 11, 31, "must map states to bounds");
  error("controller:\n  pick: {objective: max_decay, equilibrium_shift_limits: {x1: 1}}\n", 9, 58,
        "need a certified objective");
  // Without ranges the loop rests at x* itself: nothing to limit.
  ExpectError("controller:\n  pick: {objective: max_certified_region, equilibrium_shift_limits: {x1: 1}}\n", 10, 69,
              "need parameters with a range");
}

}  // namespace
}  // namespace stabilis::design
