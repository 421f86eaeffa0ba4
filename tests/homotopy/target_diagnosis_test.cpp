// The rank of the decoupling matrix at the target (target_diagnosis.hpp): the ball and beam's
// target is singular (A = 2 B r θ̇, θ̇ = 0 at rest), the fold's and the motor's are regular, a
// target within rounding of the fold's limit point counts as singular, and the tolerance is
// relative to the larger of σ₁(A) at the target and at the start.
#include "stabilis/homotopy/target_diagnosis.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "stabilis/model/error.hpp"
#include "stabilis/model/plant_model.hpp"
#include "stabilis/model/spec.hpp"

namespace stabilis::homotopy {
namespace {

std::string SourceFile(const std::string& relative) {
  return std::string(STABILIS_SOURCE_DIR) + "/" + relative;
}

HomotopyProblem LoadForTarget(const std::string& relative) {
  return LoadHomotopyProblem(model::ReadPlantSpec(SourceFile(relative)));
}

// The fold x' = u, y = x(x² − 1) + 1 with a given target and start (the y_ref follows x*).
HomotopyProblem FoldAt(const std::string& x_target, const std::string& x0) {
  const std::string text =
      "stabilis: 1\nname: fold\nstates: [x]\ninputs: [u]\ndynamics:\n  x: u\noutputs:\n"
      "  y: x*(x^2 - 1) + 1\noperating_point:\n  states: [" +
      x_target +
      "]\n  inputs: [0]\n"
      "homotopy:\n  alpha: 1\n  outer_gain: 1\n  x0: [" +
      x0 + "]\n  y_ref: [" + x_target + "*(" + x_target + "^2 - 1) + 1]\n";
  return LoadHomotopyProblem(model::ParsePlantSpec(text, "fold.yaml"));
}

Eigen::VectorXd TargetState(std::initializer_list<double> values) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(values.size()));
  Eigen::Index k = 0;
  for (double x : values) v(k++) = x;
  return v;
}

TEST(TargetDiagnosis, TheBallAndBeamTargetIsSingularBecauseThetaDotVanishesAtRest) {
  const HomotopyProblem p = LoadForTarget("tests/cli/specs/ball_beam_homotopy.yaml");
  const TargetDiagnosis d = DiagnoseTarget(p, TargetState({0.5, 0, 0, 0}));
  ASSERT_EQ(d.status, TargetStatus::kSingular) << d.message;
  EXPECT_TRUE(d.on_target);
  EXPECT_EQ(d.rank, 0);
  EXPECT_EQ(d.singular_values(0), 0.0);  // exactly: the exact evaluation keeps exact zeros
  EXPECT_EQ(d.det_A, 0.0);
  EXPECT_EQ(d.scale, 0.0);        // A vanishes at the start (at rest) too
  EXPECT_EQ(d.tolerance, 1e-10);  // the absolute floor
  ASSERT_EQ(d.vanishing_factors.size(), 1u);
  EXPECT_EQ(model::PlantModel::ToText(d.vanishing_factors[0]), "theta_dot");
  // theta' = theta_dot, input-free: theta_dot = 0 at every equilibrium, so A is singular at all of them.
  ASSERT_EQ(d.forced_factors.size(), 1u);
  EXPECT_EQ(model::PlantModel::ToText(d.forced_factors[0].factor), "theta_dot");
  EXPECT_EQ(d.forced_factors[0].state, 2);
  EXPECT_TRUE(d.singular_at_every_equilibrium());
  // Moving, the same point of the beam is regular: A = 2 B r θ̇ = 2 · 0.7143 · 0.5 · 1.
  const TargetDiagnosis moving = DiagnoseTarget(p, TargetState({0.5, 0, 0, 1}));
  EXPECT_EQ(moving.status, TargetStatus::kRegular);
  EXPECT_NEAR(moving.singular_values(0), 0.7143, 1e-15);
}

TEST(TargetDiagnosis, TheFoldAndTheMotorAreRegularAtTheirTargets) {
  const HomotopyProblem fold = LoadForTarget("problems/fold_scalar.yaml");
  const TargetDiagnosis f = DiagnoseTarget(fold, TargetState({-1.324717957244746}));
  EXPECT_EQ(f.status, TargetStatus::kRegular);
  EXPECT_TRUE(f.on_target);
  EXPECT_NEAR(f.det_A, 3 * 1.324717957244746 * 1.324717957244746 - 1, 1e-14);  // h'(x*) = 3x² − 1
  EXPECT_TRUE(f.vanishing_factors.empty());
  const HomotopyProblem motor = LoadForTarget("problems/induction_motor.yaml");
  const double Msr = 0.175, Lr = 0.195, p = 2, Tm = 2, phi = 0.31;
  const double isq = Tm * Lr / (p * Msr * phi);
  const TargetDiagnosis d = DiagnoseTarget(motor, TargetState({p * 100, phi, phi / Msr, isq}));
  EXPECT_EQ(d.status, TargetStatus::kRegular) << d.message;
  EXPECT_TRUE(d.on_target);
  EXPECT_EQ(d.rank, 2);
  EXPECT_GT(d.singular_values(1), 1e-3 * d.singular_values(0));
}

// x* = 1/√3 written as a 16-digit decimal: h'(x*) is a rounding residue (~1e-16), far below
// 1e-8 × σ₁(A(x0)) = 1e-8 × h'(1) = 2e-8, so the target is singular; judged against itself
// (m = 1) it would always pass.
TEST(TargetDiagnosis, ARoundingResidueAtTheFoldsLimitPointCountsAsSingular) {
  const HomotopyProblem p = FoldAt("0.5773502691896258", "1");
  const TargetDiagnosis d = DiagnoseTarget(p, TargetState({0.5773502691896258}));
  ASSERT_EQ(d.status, TargetStatus::kSingular);
  EXPECT_GT(d.singular_values(0), 0.0);  // not exactly zero
  EXPECT_LT(d.singular_values(0), 1e-15);
  EXPECT_TRUE(d.scale_from_start);
  EXPECT_DOUBLE_EQ(d.scale, 2.0);
  EXPECT_DOUBLE_EQ(d.tolerance, 2e-8);
  EXPECT_TRUE(d.vanishing_factors.empty());  // not exactly zero
  // A target 1e-6 away from the limit point is regular: h' ≈ 6x · 1e-6 = 3.5e-6 > 2e-8.
  const HomotopyProblem q = FoldAt("0.5773512691896258", "1");
  EXPECT_EQ(DiagnoseTarget(q, TargetState({0.5773512691896258})).status, TargetStatus::kRegular);
}

TEST(TargetDiagnosis, AnOperatingPointOffTheTargetIsSaid) {
  const HomotopyProblem p = LoadForTarget("problems/fold_scalar.yaml");
  const TargetDiagnosis d = DiagnoseTarget(p, TargetState({1.0}));
  EXPECT_FALSE(d.on_target);
  EXPECT_DOUBLE_EQ(d.y(0), 1.0);
}

TEST(TargetDiagnosis, AModelUndefinedAtTheTargetIsNotEvaluable) {
  const std::string text =
      "stabilis: 1\nname: pole\nstates: [x]\ninputs: [u]\ndynamics:\n  x: u/x\noutputs:\n"
      "  y: x\noperating_point:\n  states: [1]\n  inputs: [0]\nhomotopy:\n  alpha: 1\n"
      "  outer_gain: 1\n  x0: [1]\n";
  const HomotopyProblem p = LoadHomotopyProblem(model::ParsePlantSpec(text, "pole.yaml"));
  const TargetDiagnosis d = DiagnoseTarget(p, TargetState({0}));  // A = 1/x
  EXPECT_EQ(d.status, TargetStatus::kNotEvaluable);
  EXPECT_FALSE(d.message.empty());
  EXPECT_EQ(DiagnoseTarget(p, TargetState({2})).status, TargetStatus::kRegular);
}

TEST(TargetDiagnosis, BadOptionsAndSizesArePreconditionErrors) {
  const HomotopyProblem p = LoadForTarget("problems/fold_scalar.yaml");
  EXPECT_THROW(DiagnoseTarget(p, TargetState({1, 2})), PreconditionError);
  TargetDiagnosisOptions o;
  o.relative_tolerance = 1;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("relative_tolerance"), std::string::npos);
  EXPECT_THROW(DiagnoseTarget(p, TargetState({1}), o), PreconditionError);
}

// The MIMO example: singular at its operating point (x2 = 0 zeroes det A's factor x2), but the
// dynamics of x2 carry an input, so nothing forces x2 = 0 at rest (its runs rest at x2 = 3π/4).
TEST(TargetDiagnosis, TheMimoExampleIsSingularAtItsPointOnly) {
  const HomotopyProblem p = LoadForTarget("problems/mimo_example.yaml");
  const TargetDiagnosis d = DiagnoseTarget(p, TargetState({-1.324717957244746, 0}));
  EXPECT_TRUE(d.singular());
  EXPECT_EQ(d.rank, 1);
  ASSERT_EQ(d.vanishing_factors.size(), 1u);
  EXPECT_TRUE(d.forced_factors.empty());
  EXPECT_FALSE(d.singular_at_every_equilibrium());
  const TargetDiagnosis elsewhere = DiagnoseTarget(p, TargetState({-1.324717957244746, 2.356194490192345}));
  EXPECT_EQ(elsewhere.status, TargetStatus::kRegular) << "x2 = 3π/4 is regular";
}

}  // namespace
}  // namespace stabilis::homotopy
