// Splitting f(x, u) into f(x) + Σ g_i(x) u_i (Borisevich & Schullerus eq. (1)), and the
// positioned errors for plants that are not input-affine or not square.
#include "stabilis/homotopy/affine_model.hpp"

#include <gtest/gtest.h>

#include "homotopy_fixtures.hpp"

namespace stabilis::homotopy {
namespace {

using testing::SameExpression;

TEST(AffineModel, MimoExampleSplitsIntoDriftAndIdentityInputMatrix) {
  const auto spec = model::ReadPlantSpec(testing::ProblemPath("mimo_example"));
  const AffineModel a = MakeAffineModel(spec);
  ASSERT_EQ(a.n(), 2);
  ASSERT_EQ(a.m(), 2);
  const GiNaC::ex x1 = a.x[0], x2 = a.x[1];
  EXPECT_TRUE(SameExpression(a.f[0], GiNaC::pow(x2, 3)));  // eq. (20)
  EXPECT_TRUE(SameExpression(a.f[1], GiNaC::pow(x1, 3)));
  for (int k = 0; k < 2; ++k) {
    for (int i = 0; i < 2; ++i) EXPECT_TRUE(SameExpression(a.g(k, i), k == i ? 1 : 0));
  }
  EXPECT_TRUE(SameExpression(a.h[1], GiNaC::pow(x2, 4) * GiNaC::cos(2 * x2)));
}

TEST(AffineModel, MotorVoltagesEnterOnlyTheCurrentEquations) {
  const auto spec = model::ReadPlantSpec(testing::ProblemPath("induction_motor"));
  const AffineModel a = MakeAffineModel(spec);
  const testing::MotorParameters P;
  ASSERT_EQ(a.n(), 4);
  for (int k = 0; k < 4; ++k) {
    EXPECT_TRUE(SameExpression(a.g(k, 0), k == 2 ? 1 / P.L1 : 0)) << k;  // V_sd / L1
    EXPECT_TRUE(SameExpression(a.g(k, 1), k == 3 ? 1 / P.L1 : 0)) << k;  // V_sq / L1
    for (const auto& u : a.u) EXPECT_FALSE(a.f[static_cast<size_t>(k)].has(u));
  }
}

const char* kNonAffine = R"(stabilis: 1
name: square
states: [x]
inputs: [u]
dynamics:
  x: -x + u^2
outputs:
  y: x
operating_point:
  states: [0]
  inputs: [0]
)";

TEST(AffineModel, InputEnteringNonAffinelyIsAPositionedError) {
  const auto spec = model::ParsePlantSpec(kNonAffine, "square.yaml");
  try {
    MakeAffineModel(spec);
    FAIL() << "no error for x' = -x + u^2";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, "square.yaml");
    EXPECT_EQ(e.where().line, 6) << e.what();  // the dynamics entry of x
    EXPECT_EQ(e.where().column, 6) << e.what();
    EXPECT_NE(e.message().find("input 'u'"), std::string::npos) << e.what();
    EXPECT_NE(e.message().find("non-affinely"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("square.yaml:6:6: error: ", 0), 0u) << e.what();
  }
}

TEST(AffineModel, ProductOfInputsNamesBoth) {
  const char* text = R"(stabilis: 1
name: product
states: [x1, x2]
inputs: [u1, u2]
dynamics:
  x1: u1
  x2: x1 + u1*u2
outputs: [x1, x2]
operating_point:
  states: [0, 0]
  inputs: [0, 0]
)";
  const auto spec = model::ParsePlantSpec(text, "product.yaml");
  try {
    MakeAffineModel(spec);
    FAIL() << "no error for u1*u2";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().line, 7) << e.what();
    EXPECT_NE(e.message().find("'u1' and 'u2'"), std::string::npos) << e.what();
    EXPECT_NE(e.message().find("'x2'"), std::string::npos) << e.what();
  }
}

TEST(AffineModel, NonSquareSystemIsAnErrorAtTheOutputs) {
  const char* text = R"(stabilis: 1
name: two_outputs
states: [x1, x2]
inputs: [u]
dynamics: [x2, u]
outputs:
  y1: x1
  y2: x2
operating_point:
  states: [0, 0]
  inputs: [0]
)";
  const auto spec = model::ParsePlantSpec(text, "two.yaml");
  try {
    MakeAffineModel(spec);
    FAIL() << "no error for 2 outputs, 1 input";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().line, 7) << e.what();
    EXPECT_NE(e.message().find("2 outputs and 1 inputs"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace stabilis::homotopy
