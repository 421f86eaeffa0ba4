// The three problem files: they parse, their `homotopy` sections hold the paper's data, their
// operating points are what the comments claim; and the section reader's positioned errors.
#include "stabilis/homotopy/homotopy_spec.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "homotopy_fixtures.hpp"
#include "stabilis/homotopy/homotopy_problem.hpp"
#include "stabilis/homotopy/homotopy_system.hpp"
#include "stabilis/model/plant_model.hpp"

namespace stabilis::homotopy {
namespace {

// f(x*, u*) at the spec's (explicit) operating point, exactly.
std::vector<GiNaC::ex> DriftAtOperatingPoint(const model::PlantSpec& spec) {
  const model::PlantModel plant(spec);
  const GiNaC::exmap at = plant.PointMap(spec.operating_point.x, spec.operating_point.u);
  std::vector<GiNaC::ex> values;
  for (const auto& fk : plant.f()) values.push_back(GiNaC::normal(fk.subs(at)));
  return values;
}

TEST(Problems, MimoExampleCarriesThePapersSettings) {
  const auto p = testing::LoadProblem("mimo_example");
  const HomotopySpec h = ReadHomotopySpec(p.spec, p.fl.max_degree);
  EXPECT_EQ(h.alpha, 20);                             // Sec. 5.1: α = 20
  EXPECT_EQ(h.outer_gain, std::vector<double>{100});  // P gain 100
  EXPECT_EQ(h.x0, Eigen::Vector2d(1, 1));             // x(0) = (1, 1)
  EXPECT_EQ(h.y_ref, Eigen::Vector2d(0, 0));
  for (const auto& value : DriftAtOperatingPoint(p.spec)) EXPECT_TRUE(value.is_zero()) << value;
}

TEST(Problems, FoldStartsAtOneAndItsOperatingPointZeroesTheOutput) {
  const auto p = testing::LoadProblem("fold_scalar");
  const HomotopySpec h = ReadHomotopySpec(p.spec, p.fl.max_degree);
  EXPECT_EQ(h.x0, Eigen::VectorXd::Constant(1, 1.0));
  const double x_star = model::ToDouble(p.spec.operating_point.x[0]);
  EXPECT_NEAR(x_star * (x_star * x_star - 1) + 1, 0, 1e-14);
}

TEST(Problems, MotorOperatingPointIsAnExactSteadyStateAtRatedFlux) {
  const auto p = testing::LoadProblem("induction_motor");
  for (const auto& value : DriftAtOperatingPoint(p.spec)) EXPECT_TRUE(value.is_zero()) << value;
  const HomotopySpec h = ReadHomotopySpec(p.spec, p.fl.max_degree);
  EXPECT_EQ(h.outer_gain.size(), 2u);
  EXPECT_NEAR(h.y_ref(0), 0.31 * 0.31, 1e-15);  // flux² set point (Figure 8)
  EXPECT_EQ(h.y_ref(1), 100);                   // mechanical speed (Figure 7)
  EXPECT_GT(h.x0(1), 0);                        // the model is undefined at φ_r = 0
  EXPECT_EQ(model::ToDouble(p.spec.operating_point.x[1]), 0.31);
}

// With y shifted by the set point, the curve starts at A = [I, y(0) − y_ref] (eq. (16)).
TEST(Problems, MotorSetPointShiftsTheInitialLambdaColumn) {
  const auto p = testing::LoadProblem("induction_motor");
  const HomotopySpec h = ReadHomotopySpec(p.spec, p.fl.max_degree);
  const AffineModel shifted =
      ShiftOutputs(p.model, std::vector<double>(h.y_ref.data(), h.y_ref.data() + h.y_ref.size()));
  const FeedbackLinearization fl = AnalyzeFeedbackLinearization(shifted);
  HomotopySystem hs(shifted, fl);
  Eigen::MatrixXd A;
  Eigen::VectorXd B;
  hs.Evaluate(h.x0, Eigen::VectorXd::Zero(hs.nz()), Eigen::VectorXd::Zero(hs.r_max()), &A, &B);
  const double phi0 = h.x0(1), speed0 = h.x0(0) / 2;
  EXPECT_NEAR(A(0, 2), phi0 * phi0 - 0.31 * 0.31, 1e-15);
  EXPECT_NEAR(A(1, 2), speed0 - 100, 1e-13);
  // The shift changes no derivative: same A(x), B(x) as the unshifted plant.
  for (int j = 0; j < 2; ++j) {
    EXPECT_TRUE(
        testing::SameExpression(fl.B[static_cast<size_t>(j)], p.fl.B[static_cast<size_t>(j)]));
  }
}

const char* kBase = R"(stabilis: 1
name: h
states: [x]
inputs: [u]
dynamics: [u]
outputs: [x]
operating_point: {states: [0], inputs: [0]}
homotopy:
  alpha: 2
  outer_gain: 1
  x0: [1]
)";

void ExpectSectionError(const std::string& section, int line, const std::string& fragment,
                        int r_max = 1) {
  std::string text = kBase;
  text.replace(text.find("  alpha"), std::string::npos, section);
  const auto spec = model::ParsePlantSpec(text, "h.yaml");
  try {
    ReadHomotopySpec(spec, r_max);
    ADD_FAILURE() << "no error for:\n" << section;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().line, line) << e.what();
    EXPECT_NE(e.message().find(fragment), std::string::npos) << e.what();
  }
}

TEST(HomotopySpec, ErrorsArePositioned) {
  ExpectSectionError("  alpha: -1\n  outer_gain: 1\n  x0: [1]\n", 9, "alpha must be > 0");
  ExpectSectionError("  alpha: 1\n  outer_gain: -1\n  x0: [1]\n", 10, "Hurwitz");
  ExpectSectionError("  alpha: 1\n  outer_gain: [1, -2]\n  x0: [1]\n", 10, "Hurwitz", 2);
  ExpectSectionError("  alpha: 1\n  outer_gain: 1\n  x0: [1]\n", 10, "list of 2", 2);
  ExpectSectionError("  alpha: 1\n  outer_gain: 1\n  x0: [1, 2]\n", 11, "list of 1");
  ExpectSectionError("  alpha: 1\n  outer_gain: 1\n  x0: {y: 1}\n", 11, "not a declared state");
  ExpectSectionError("  alpha: 1\n  outer_gain: 1\n  x0: [1]\n  gain: 3\n", 12,
                     "unknown key 'gain'");
  ExpectSectionError("  alpha: 1\n  x0: [1]\n", 9, "needs 'outer_gain'");
  ExpectSectionError("  alpha: 1\n  outer_gain: 1\n  x0: [1]\n  u_max: 0\n", 12,
                     "u_max must be > 0");
  // A PI outer loop: k_I ≥ 0, and s³ + c₁s² + c₀s + k_I Hurwitz needs k_I < c₀c₁ = 8 here.
  ExpectSectionError("  alpha: 1\n  outer_gain: 1\n  outer_integral_gain: -1\n  x0: [1]\n", 11, "k_I must be >= 0");
  ExpectSectionError("  alpha: 1\n  outer_gain: [4, 2]\n  outer_integral_gain: 9\n  x0: [1]\n", 11, "Hurwitz", 2);
}

TEST(HomotopySpec, ReadsThePiOuterLoop) {
  std::string text = kBase;
  text += "  outer_integral_gain: 0.25\n";
  EXPECT_EQ(ReadHomotopySpec(model::ParsePlantSpec(text, "h.yaml"), 1).outer_integral_gain, 0.25);
  EXPECT_EQ(ReadHomotopySpec(model::ParsePlantSpec(kBase, "h.yaml"), 1).outer_integral_gain, 0);
}

TEST(HomotopySpec, AcceptsTheShortForms) {
  const auto spec = model::ParsePlantSpec(kBase, "h.yaml");
  const HomotopySpec h = ReadHomotopySpec(spec, 1);
  EXPECT_EQ(h.alpha, 2);
  EXPECT_TRUE(std::isinf(h.u_max(0)));
  EXPECT_EQ(h.y_ref(0), 0);
}

// A cascade: x1' = x2 (outer), x2' = u (inner, commanded), y = x1.
const char* kCascade = R"(stabilis: 1
name: c
states: [x1, x2]
inputs: [u]
dynamics: [x2, u]
outputs: [x1]
operating_point: {states: [0, 0], inputs: [0]}
homotopy:
  alpha: 2
  outer_gain: 1
  x0: [1, 0]
  sample_period: 1e-3
)";

void ExpectCascadeError(const std::string& text, int line, const std::string& fragment) {
  const auto spec = model::ParsePlantSpec(text, "c.yaml");
  try {
    LoadHomotopyProblem(spec);
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().line, line) << e.what();
    EXPECT_NE(e.message().find(fragment), std::string::npos) << e.what();
  }
}

TEST(HomotopySpec, CascadeBuildsTheOuterModelWithTheInnerStatesAsInputs) {
  const std::string text = std::string(kCascade) + "  inner_loop: {states: [x2], kp: 20, ki: 100}\n";
  const HomotopyProblem p = LoadHomotopyProblem(model::ParsePlantSpec(text, "c.yaml"));
  ASSERT_TRUE(p.cascade());
  EXPECT_EQ(p.model.n(), 1);  // x1
  EXPECT_EQ(p.model.input_names, std::vector<std::string>{"x2"});
  EXPECT_EQ(p.outer_states, std::vector<int>{0});
  EXPECT_EQ(p.fl.relative_degrees(), std::vector<int>{1});  // y' = x2: degree 1 in the outer model
  EXPECT_EQ(p.plant.n(), 2);
  EXPECT_EQ(p.settings.inner_kp(0), 20);
  EXPECT_EQ(p.settings.inner_ki(0), 100);
  EXPECT_EQ(p.settings.sample_period, 1e-3);
  EXPECT_EQ(RunOptionsFromSpec(p).x0, Eigen::VectorXd::Constant(1, 1.0));  // the outer states
}

TEST(HomotopySpec, CascadeErrorsArePositioned) {
  const std::string base = kCascade;
  ExpectCascadeError(base + "  inner_loop: {states: [x3], kp: 1, ki: 1}\n", 13, "not a declared state");
  ExpectCascadeError(base + "  inner_loop: {states: [x1, x2], kp: 1, ki: 1}\n", 13, "must list 1");
  ExpectCascadeError(base + "  inner_loop: {states: [x2], kp: 1}\n", 13, "needs 'ki'");
  ExpectCascadeError(base + "  inner_loop: {states: [x2], kp: 0, ki: 1}\n", 13, "must be > 0");
  ExpectCascadeError(base + "  inner_loop: [x2]\n", 13, "must be a mapping");
  ExpectCascadeError(base + "  inner_loop: {states: [x2], kp: 1, ki: 1, input_limit: 0}\n", 13,
                     "input_limit must be > 0");
  // The output depends on the inner state.
  std::string text = base;
  text.replace(text.find("outputs: [x1]"), 13, "outputs: [x2]");
  ExpectCascadeError(text + "  inner_loop: {states: [x2], kp: 1, ki: 1}\n", 6, "depends on the inner-loop state");
  // A plant input drives an outer state.
  text = base;
  text.replace(text.find("dynamics: [x2, u]"), 17, "dynamics: [x2 + u, u]");
  ExpectCascadeError(text + "  inner_loop: {states: [x2], kp: 1, ki: 1}\n", 5, "enters the dynamics of the outer state");
  ExpectSectionError("  alpha: 1\n  outer_gain: 1\n  x0: [1]\n  sample_period: 0\n", 12,
                     "sample_period must be > 0");
}

}  // namespace
}  // namespace stabilis::homotopy
