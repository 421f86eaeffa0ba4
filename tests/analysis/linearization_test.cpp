// The paper plants' exact linearizations against Rubio 2018 eqs. (46) and (55), their
// controllability ranks, and the manipulator's trim u3* = −m3·g (issue 2).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "stabilis/analysis/controllability.hpp"
#include "stabilis/analysis/linearization.hpp"
#include "stabilis/analysis/operating_point.hpp"
#include "stabilis/model/plant_model.hpp"
#include "stabilis/model/spec.hpp"

namespace stabilis::analysis {
namespace {

struct Plant {
  model::PlantSpec spec;
  model::PlantModel model;
  OperatingPoint point;
  Linearization lin;
  explicit Plant(const std::string& name)
      : spec(model::ReadPlantSpec(std::string(STABILIS_SOURCE_DIR) + "/problems/" + name + ".yaml")),
        model(spec),
        point(FindOperatingPoint(spec, model)),
        lin(Linearize(model, point)) {}
  GiNaC::ex P(const std::string& name) const {
    for (const auto& p : spec.parameters) {
      if (p.name == name) return p.symbol;
    }
    ADD_FAILURE() << "no parameter " << name;
    return 0;
  }
};

// Symbolic equality up to normalisation.
void ExpectSameExpression(const GiNaC::ex& actual, const GiNaC::ex& expected) {
  EXPECT_TRUE(GiNaC::normal(actual - expected).is_zero()) << actual << " vs " << expected;
}

TEST(Linearization, FuelCellMatchesEq46) {
  const Plant fc("fuel_cell");
  const GiNaC::exmap at = fc.model.PointMap(fc.point.x_exact, fc.point.u_exact);
  const GiNaC::ex RT = fc.P("Rm") * fc.P("Tm"), VA = fc.P("VA"), VC = fc.P("VC"),
                  KrAc = fc.P("Kr") * fc.P("Ac");
  // Symbolic entries of eq. (46), with the parameter names kept.
  const model::ExprMatrix B = model::PlantModel::Substitute(fc.model.dfdu_symbolic(), at);
  const model::ExprMatrix A = model::PlantModel::Substitute(fc.model.dfdx_symbolic(), at);
  const GiNaC::ex expected_B[3][3] = {{RT / VA, 0, -RT / VA * 2 * KrAc},
                                      {0, RT / VC, -RT / VC * KrAc},
                                      {0, 0, RT / VC * 2 * KrAc}};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      ExpectSameExpression(A(i, j), 0);
      ExpectSameExpression(B(i, j), expected_B[i][j]);
    }
  }
  // Numbers: the paper's A_C = −BK with K = diag(1, 2, 10) (eq. (59)) has −451.88, −452.92,
  // 112.04, 28.075, −56.15 (5 significant digits printed).
  EXPECT_TRUE(fc.lin.exact);
  EXPECT_NEAR(fc.lin.B(0, 0), 451.88, 0.005);
  EXPECT_NEAR(2 * fc.lin.B(1, 1), 452.92, 0.01);
  EXPECT_NEAR(-10 * fc.lin.B(0, 2), 112.04, 0.005);
  EXPECT_NEAR(-10 * fc.lin.B(1, 2), 28.075, 0.0005);
  EXPECT_NEAR(10 * fc.lin.B(2, 2), 56.15, 0.005);
  EXPECT_TRUE(fc.point.is_equilibrium);
  const ControllabilityReport ctrb = AnalyzeControllability(fc.lin.A, fc.lin.B);
  EXPECT_EQ(ctrb.kalman.rank, 3);
  EXPECT_EQ(ctrb.staircase.controllable_dimension, 3);
  EXPECT_TRUE(ctrb.controllable);
}

void ExpectManipulatorEq55(const Plant& arm) {
  const GiNaC::exmap at = arm.model.PointMap(arm.point.x_exact, arm.point.u_exact);
  const model::ExprMatrix A = model::PlantModel::Substitute(arm.model.dfdx_symbolic(), at);
  const model::ExprMatrix B = model::PlantModel::Substitute(arm.model.dfdu_symbolic(), at);
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      ExpectSameExpression(A(i, j), (i % 2 == 0 && j == i + 1) ? 1 : 0);
    }
  }
  const GiNaC::ex J13 = arm.P("J1") + arm.P("J2") + arm.P("J3");
  const GiNaC::ex M = arm.P("m2") + 4 * arm.P("m3");
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 3; ++j) {
      GiNaC::ex expected = 0;
      if (i == 1 && j == 0) expected = 1 / arm.P("J13");
      if (i == 3 && j == 1) expected = 1 / arm.P("M");
      if (i == 5 && j == 2) expected = 1 / arm.P("m3");
      ExpectSameExpression(B(i, j), expected);
    }
  }
  // The derived parameters are what eq. (55) writes out.
  ExpectSameExpression(arm.spec.parameters[10].definition, J13);
  ExpectSameExpression(arm.spec.parameters[11].definition, M);
  EXPECT_NEAR(arm.lin.B(1, 0), 1 / 0.10785, 1e-12);
  EXPECT_NEAR(arm.lin.B(3, 1), 1 / 1.7, 1e-12);
  EXPECT_NEAR(arm.lin.B(5, 2), 1 / 0.34, 1e-12);
  const ControllabilityReport ctrb = AnalyzeControllability(arm.lin.A, arm.lin.B);
  EXPECT_EQ(ctrb.kalman.rank, 6);
  EXPECT_EQ(ctrb.staircase.controllable_dimension, 6);
  EXPECT_EQ(ctrb.staircase.controllability_indices, (std::vector<int>{2, 2, 2}));
}

TEST(Linearization, ManipulatorMatchesEq55) {
  const Plant arm("manipulator");
  ExpectManipulatorEq55(arm);
}

TEST(Linearization, ManipulatorPaperReadingHasTheSameLinearization) {
  const Plant arm("manipulator_paper");
  ExpectManipulatorEq55(arm);
  // As printed, x = 0, u = 0 is not an equilibrium: ẋ6 = g.
  EXPECT_FALSE(arm.point.is_equilibrium);
  EXPECT_DOUBLE_EQ(arm.point.residual(5), 9.81);
  EXPECT_DOUBLE_EQ(arm.point.residual_norm, 9.81);
}

TEST(Trim, ManipulatorGivesMinusM3G) {
  const Plant arm("manipulator");
  ASSERT_TRUE(arm.point.trim.attempted);
  EXPECT_TRUE(arm.point.trim.converged) << arm.point.trim.message;
  EXPECT_TRUE(arm.point.is_equilibrium);
  EXPECT_NEAR(arm.point.u(2), -0.34 * 9.81, 1e-12);
  EXPECT_NEAR(arm.point.u(0), 0, 1e-12);
  EXPECT_NEAR(arm.point.u(1), 0, 1e-12);
  EXPECT_LT(arm.point.residual_norm, 1e-12);
  EXPECT_EQ(arm.point.trim.free_directions, 0) << "every state held, three inputs for three forces";
}

TEST(Trim, AHeldZeroIsHeld) {
  // GiNaC::ex() is the number 0: a held state of value 0 used to count as free, and the trim then
  // moved it (here to ω* ≈ −7e-22 instead of 0).
  const auto spec = model::ParsePlantSpec(R"(stabilis: 1
name: pendulum
states: [theta, omega]
inputs: [tau]
dynamics:
  theta: omega
  omega: -32.7*sin(theta) - 1.1*omega + 22.2*tau
operating_point:
  trim:
    states: {theta: 0.5, omega: 0}
    inputs: {}
)", "pendulum.yaml");
  EXPECT_EQ(spec.operating_point.x_free, (std::vector<bool>{false, false}));
  EXPECT_EQ(spec.operating_point.u_free, (std::vector<bool>{true}));
  const model::PlantModel plant(spec);
  const OperatingPoint op = FindOperatingPoint(spec, plant);
  ASSERT_TRUE(op.trim.converged) << op.trim.message;
  EXPECT_EQ(op.x(1), 0.0);
  EXPECT_EQ(op.x(0), 0.5);
  EXPECT_NEAR(op.u(0), 32.7 * std::sin(0.5) / 22.2, 1e-12);
  // With every variable held there is nothing to solve.
  EXPECT_THROW(model::ParsePlantSpec(R"(stabilis: 1
name: held
states: [x]
inputs: [u]
dynamics:
  x: u
operating_point:
  trim:
    states: [0]
    inputs: [0]
)", "held.yaml"),
               InputError);
}

TEST(Trim, ReportsFailureWhenNoEquilibriumExists) {
  // ẋ = u² + 1 has no real equilibrium: trim must say so, not return a number as if solved.
  const auto spec = model::ParsePlantSpec(R"(stabilis: 1
name: none
states: [x]
inputs: [u]
dynamics:
  x: u^2 + 1
operating_point:
  trim:
    states: [0]
)", "none.yaml");
  const model::PlantModel plant(spec);
  const OperatingPoint op = FindOperatingPoint(spec, plant);
  EXPECT_TRUE(op.trim.attempted);
  EXPECT_FALSE(op.trim.converged);
  EXPECT_FALSE(op.is_equilibrium);
  EXPECT_NEAR(op.residual_norm, 1.0, 1e-9);
  EXPECT_NE(op.trim.message.find("did not reach an equilibrium"), std::string::npos);
}

TEST(Trim, SolvesForAFreeState) {
  // ẋ = −x + u with u fixed at 2: x* = 2.
  const auto spec = model::ParsePlantSpec(R"(stabilis: 1
name: lag
parameters: {k: 3}
states: [x]
inputs: [u]
dynamics: {x: -k*x + u}
operating_point:
  trim:
    inputs: {u: 2*k}
    guess: {x: 10}
)", "lag.yaml");
  const model::PlantModel plant(spec);
  const OperatingPoint op = FindOperatingPoint(spec, plant);
  EXPECT_TRUE(op.trim.converged) << op.trim.message;
  EXPECT_NEAR(op.x(0), 2.0, 1e-12);
  EXPECT_EQ(op.u(0), 6.0);
  EXPECT_EQ(op.trim.jacobian_rank, 1);
  EXPECT_EQ(op.trim.free_directions, 0);
  EXPECT_EQ(op.trim.free_names, (std::vector<std::string>{"x"}));
}

OperatingPoint TrimOf(const std::string& text) {
  const auto spec = model::ParsePlantSpec(text, "trim.yaml");
  const model::PlantModel plant(spec);
  return FindOperatingPoint(spec, plant);
}

TEST(Trim, NothingFixedLeavesAFamilyAndSaysHowLarge) {
  // ẋ = −x + u with neither held: one equation, two unknowns, every (c, c) is a solution.
  const OperatingPoint op = TrimOf(R"(stabilis: 1
name: lag
states: [x]
inputs: [u]
dynamics: {x: -x + u}
operating_point:
  trim: {guess: {x: 1, u: 3}}
)");
  ASSERT_TRUE(op.trim.converged) << op.trim.message;
  EXPECT_NEAR(op.x(0), op.u(0), 1e-10);
  EXPECT_EQ(op.trim.jacobian_rank, 1);
  EXPECT_EQ(op.trim.free_directions, 1);
  EXPECT_EQ(op.trim.free_names, (std::vector<std::string>{"x", "u"}));
  // The tolerance is relative to σ_max(J) = ‖(−1, 1)‖ = √2.
  EXPECT_NEAR(op.trim.rank_tolerance, 2 * std::numeric_limits<double>::epsilon() * std::sqrt(2.0), 1e-30);
}

TEST(Trim, ASquareButSingularJacobianLeavesAFamily) {
  // As many unknowns as equations, but the second equation is twice the first: x1 = −x2 is a line
  // of equilibria. Counting unknowns against equations would call this unique.
  const OperatingPoint op = TrimOf(R"(stabilis: 1
name: line
states: [x1, x2]
inputs: [u]
dynamics:
  x1: x1 + x2 + u
  x2: 2*x1 + 2*x2 + 2*u
operating_point:
  trim: {inputs: {u: 0}, guess: {x1: 1}}
)");
  ASSERT_TRUE(op.trim.converged) << op.trim.message;
  EXPECT_NEAR(op.x(0), -op.x(1), 1e-10);
  EXPECT_EQ(op.trim.jacobian_rank, 1);
  EXPECT_EQ(op.trim.free_directions, 1);
}

TEST(Trim, AnExplicitPointCountsNoFreeDirections) {
  const OperatingPoint op = TrimOf(R"(stabilis: 1
name: lag
states: [x]
inputs: [u]
dynamics: {x: -x + u}
operating_point: {states: [1], inputs: [1]}
)");
  EXPECT_FALSE(op.trim.attempted);
  EXPECT_EQ(op.trim.free_directions, 0);
}

// The exothermic CSTR (Arrhenius kinetics, the classic parameters: q = V = 100, C_Af = 1, T_f = 350,
// k0 = 7.2e10, E/R = 8750, -dH = 5e4, rho Cp = 239, UA = 5e4) with the coolant held at 300 K,
// trimmed from (C_A, T) = (0.01, 440). Levenberg-Marquardt stalls there at ||f|| = 2.8e-3 after
// its 200 iterations; scipy.optimize.root (MINPACK hybrd) from the same guess gives
// (0.208761380, 369.704913), and from other guesses (0.877252946, 324.475443) and
// (0.499918286, 350.005529): the plant's three steady states.
std::string Cstr(const std::string& state_bounds_ca, const std::string& state_bounds_t, const std::string& guess) {
  return "stabilis: 1\nname: cstr\nparameters: {q: 100, V: 100, CAf: 1, Tf: 350, k0: 7.2e10, EoR: 8750, dH: -5e4, "
         "rho: 1000, Cp: 0.239, UA: 5e4}\n"
         "states:\n  - {name: CA" + state_bounds_ca + "}\n  - {name: T" + state_bounds_t + "}\n"
         "inputs: [Tc]\n"
         "dynamics:\n  CA: q/V*(CAf - CA) - k0*exp(-EoR/T)*CA\n"
         "  T: q/V*(Tf - T) - dH/(rho*Cp)*k0*exp(-EoR/T)*CA + UA/(V*rho*Cp)*(Tc - T)\n"
         "operating_point:\n  trim:\n    inputs: [300]\n    guess: " + guess + "\n";
}

TEST(Trim, AStiffArrheniusTrimConvergesWhereLevenbergMarquardtStalls) {
  const OperatingPoint op = TrimOf(Cstr("", "", "{CA: 0.01, T: 440}"));
  ASSERT_TRUE(op.trim.converged) << op.trim.message;
  EXPECT_NEAR(op.x(0), 0.208761380, 1e-8);
  EXPECT_NEAR(op.x(1), 369.704913, 1e-5);
  EXPECT_NE(op.trim.method.find("dogleg from the guess"), std::string::npos) << op.trim.method;
  // An unstable focus of the open loop (eigenvalues 1.357 ± 1.540i).
  EXPECT_FALSE(op.trim.stable);
  EXPECT_NEAR(op.trim.spectral_abscissa, 1.35732577, 1e-6);
  EXPECT_EQ(op.trim.multistart_starts, 0) << "no bounds: nothing searched";
  EXPECT_TRUE(op.trim.other_steady_states.empty());
}

TEST(Trim, WithBoundsEverySteadyStateInThemIsFoundWithItsStability) {
  const OperatingPoint op =
      TrimOf(Cstr(", bounds: [0, 1]", ", bounds: [250, 450]", "{CA: 0.01, T: 440}"));
  ASSERT_TRUE(op.trim.converged) << op.trim.message;
  EXPECT_NEAR(op.x(1), 369.704913, 1e-5) << "the guess's own solution is kept";
  EXPECT_EQ(op.trim.multistart_starts, 32);
  ASSERT_EQ(op.trim.other_steady_states.size(), 2u);
  const SteadyState* cold = nullptr;
  const SteadyState* middle = nullptr;
  for (const SteadyState& s : op.trim.other_steady_states) {
    if (std::abs(s.x(1) - 324.475443) < 1e-4) cold = &s;
    if (std::abs(s.x(1) - 350.005529) < 1e-4) middle = &s;
  }
  ASSERT_NE(cold, nullptr);
  ASSERT_NE(middle, nullptr);
  EXPECT_NEAR(cold->x(0), 0.877252946, 1e-8);
  EXPECT_TRUE(cold->stable);
  EXPECT_NEAR(middle->x(0), 0.499918286, 1e-8);
  EXPECT_FALSE(middle->stable) << "a saddle: eigenvalues -0.454 and 2.834";
  EXPECT_NEAR(middle->spectral_abscissa, 2.83444313, 1e-6);
  EXPECT_EQ(cold->u(0), 300);
}

// Without a guess the trim starts at 0, where the Arrhenius rate exp(-E/(R T)) is not defined:
// the error is at the trim (where the guess belongs), names the start and what is undefined there,
// and says what would help; with bounds the box is searched instead.
TEST(Trim, AnUndefinedStartIsAnErrorAtTheTrimThatNamesIt) {
  const std::string spec = Cstr("", "", "{}");
  std::string no_guess = spec.substr(0, spec.find("    guess:"));
  try {
    (void)TrimOf(no_guess);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.where().line, 13) << what;  // the trim's first entry (no guess to point at)
    EXPECT_NE(what.find("the derivative by 'T' of the dynamics of 'CA' cannot be evaluated at the trim's guess "
                        "(CA = 0, T = 0; 0 for a free variable the guess does not give)"),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("or bounds for the free variables"), std::string::npos) << what;
  }
  const OperatingPoint op = TrimOf(Cstr(", bounds: [0, 1]", ", bounds: [250, 450]", "{}").substr(
      0, Cstr(", bounds: [0, 1]", ", bounds: [250, 450]", "{}").find("    guess:")));
  ASSERT_TRUE(op.trim.converged) << op.trim.message;
  EXPECT_NE(op.trim.method.find("from a start in the bounds"), std::string::npos);
  EXPECT_EQ(op.trim.other_steady_states.size(), 2u);
}

TEST(Trim, AGuessThatLeadsNowhereIsRescuedByTheBounds) {
  // ẋ = x^2 - 4 from x = 0, where f' = 0: neither method moves; x = 2 is the one root in [0, 10].
  const std::string base =
      "stabilis: 1\nname: square\nstates:\n  - {name: x, bounds: [0, 10]}\ninputs: [u]\n"
      "dynamics: {x: x^2 - 4 + u}\noperating_point:\n  trim:\n    inputs: [0]\n    guess: {x: 0}\n";
  const OperatingPoint op = TrimOf(base);
  ASSERT_TRUE(op.trim.converged) << op.trim.message;
  EXPECT_NEAR(op.x(0), 2.0, 1e-12);
  EXPECT_NE(op.trim.method.find("from a start in the bounds"), std::string::npos) << op.trim.method;
  EXPECT_TRUE(op.trim.other_steady_states.empty()) << "-2 is outside the bounds";
  EXPECT_FALSE(op.trim.stable) << "f'(2) = 4";
  // Without the bounds there is nothing to search, and the message says what would help.
  std::string unbounded = base;
  unbounded.replace(unbounded.find("  - {name: x, bounds: [0, 10]}"), 30, "  - {name: x}");
  const OperatingPoint stuck = TrimOf(unbounded);
  EXPECT_FALSE(stuck.trim.converged);
  EXPECT_NE(stuck.trim.message.find("give the free unknowns bounds to search them"), std::string::npos)
      << stuck.trim.message;
}

}  // namespace
}  // namespace stabilis::analysis
