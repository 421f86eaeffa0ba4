// Lie derivatives, relative degrees (eq. (2)), A(x), B(x) (eqs. (3)-(4)), det A and the sets
// where the relative degree drops, for the paper's three examples against hand derivations.
#include "stabilis/homotopy/feedback_linearization.hpp"

#include <gtest/gtest.h>

#include "homotopy_fixtures.hpp"

namespace stabilis::homotopy {
namespace {

using testing::ProportionalTo;
using testing::SameExpression;

TEST(LieDerivative, IsTheDirectionalDerivative) {
  const GiNaC::symbol a("a"), b("b");
  const GiNaC::ex phi = a * a * GiNaC::sin(b);
  EXPECT_TRUE(SameExpression(LieDerivative(phi, {b, -a}, {a, b}),
                             2 * a * b * GiNaC::sin(b) - a * a * a * GiNaC::cos(b)));
}

// Sec. 2: x' = u, y = x(x² − 1) + 1.
TEST(FeedbackLinearization, FoldHasDegreeOneExceptWhere3xSquaredMinus1Vanishes) {
  const auto p = testing::LoadProblem("fold_scalar");
  const GiNaC::ex x = p.model.x[0];
  ASSERT_EQ(p.fl.status, FeedbackLinearizationStatus::kOk);
  ASSERT_EQ(p.fl.relative_degrees(), std::vector<int>{1});
  EXPECT_TRUE(SameExpression(p.fl.A(0, 0), 3 * x * x - 1));  // L_g h = h'(x)
  EXPECT_TRUE(SameExpression(p.fl.B[0], 0));                 // L_f h = 0 (f = 0)
  ASSERT_EQ(p.fl.outputs[0].drop_equations.size(), 1u);
  EXPECT_TRUE(SameExpression(p.fl.outputs[0].drop_condition, 3 * x * x - 1));
  EXPECT_TRUE(SameExpression(p.fl.singular_condition, 3 * x * x - 1));
  EXPECT_FALSE(p.fl.has_zero_dynamics);
  EXPECT_EQ(p.fl.total_degree, 1);
}

// Sec. 5.1, eqs. (20)-(21).
TEST(FeedbackLinearization, MimoExampleMatchesEquation21) {
  const auto p = testing::LoadProblem("mimo_example");
  const GiNaC::ex x1 = p.model.x[0], x2 = p.model.x[1];
  const GiNaC::ex a11 = 3 * x1 * x1 - 1;
  const GiNaC::ex a22 =
      4 * GiNaC::pow(x2, 3) * GiNaC::cos(2 * x2) - 2 * GiNaC::pow(x2, 4) * GiNaC::sin(2 * x2);
  ASSERT_EQ(p.fl.status, FeedbackLinearizationStatus::kOk);
  ASSERT_EQ(p.fl.relative_degrees(), (std::vector<int>{1, 1}));
  EXPECT_TRUE(SameExpression(p.fl.A(0, 0), a11));
  EXPECT_TRUE(SameExpression(p.fl.A(0, 1), 0));
  EXPECT_TRUE(SameExpression(p.fl.A(1, 0), 0));
  EXPECT_TRUE(SameExpression(p.fl.A(1, 1), a22));
  EXPECT_TRUE(SameExpression(p.fl.B[0], a11 * GiNaC::pow(x2, 3)));  // b1 = a11 x2³
  EXPECT_TRUE(SameExpression(p.fl.B[1], a22 * GiNaC::pow(x1, 3)));  // b2 = a22 x1³
  EXPECT_TRUE(SameExpression(p.fl.det_A, a11 * a22));
  EXPECT_TRUE(ProportionalTo(p.fl.outputs[0].drop_condition, a11));
  EXPECT_TRUE(ProportionalTo(p.fl.outputs[1].drop_condition, a22));
  // "a11(x*) = 0 or a22(x*) = 0 inside [0, 1]²": det A vanishes at x1 = 1/√3 for any x2.
  EXPECT_TRUE(SameExpression(p.fl.singular_condition.subs(x1 == 1 / GiNaC::sqrt(GiNaC::ex(3))), 0));
}

// Sec. 5.2, eqs. (24)-(29), outputs y1 = φ_r², y2 = ω/p (the reading of eq. (35)).
class MotorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    p_ = testing::LoadProblem("induction_motor");
    omega_ = p_.model.x[0];
    phi_ = p_.model.x[1];
    isd_ = p_.model.x[2];
    isq_ = p_.model.x[3];
    omega_s_ = omega_ + P_.Msr * isq_ / (P_.tau_r * phi_);  // eq. (27)
  }
  testing::Problem p_;
  testing::MotorParameters P_;
  GiNaC::ex omega_, phi_, isd_, isq_, omega_s_;
};

TEST_F(MotorTest, RelativeDegreesAreTwoAndTwoWithoutZeroDynamics) {
  ASSERT_EQ(p_.fl.status, FeedbackLinearizationStatus::kOk);
  EXPECT_EQ(p_.fl.relative_degrees(), (std::vector<int>{2, 2}));
  EXPECT_EQ(p_.fl.total_degree, 4);
  EXPECT_EQ(p_.fl.max_degree, 2);
  EXPECT_FALSE(p_.fl.has_zero_dynamics);
}

TEST_F(MotorTest, FirstDerivativesMatchEquation28) {
  const auto& flux = p_.fl.outputs[0].Lf_h;
  const auto& speed = p_.fl.outputs[1].Lf_h;
  EXPECT_TRUE(
      SameExpression(flux[1], -2 * phi_ * phi_ / P_.tau_r + 2 * P_.Msr * phi_ * isd_ / P_.tau_r));
  // Eq. (28) keeps the load: ẏ = μ φ_r i_sq / p − T_m / J.
  EXPECT_TRUE(SameExpression(speed[1], P_.mu * phi_ * isq_ / P_.p - P_.Tm / P_.J));
}

TEST_F(MotorTest, DecouplingMatrixIsDiagonalAndVanishesWithTheFlux) {
  const GiNaC::ex a_flux = 2 * P_.Msr * phi_ / (P_.tau_r * P_.L1);  // eq. (29) a21
  const GiNaC::ex a_speed = P_.mu * phi_ / (P_.p * P_.L1);          // d/dt of (28), V_sq
  EXPECT_TRUE(SameExpression(p_.fl.A(0, 0), a_flux));
  EXPECT_TRUE(SameExpression(p_.fl.A(0, 1), 0));
  EXPECT_TRUE(SameExpression(p_.fl.A(1, 0), 0));
  EXPECT_TRUE(SameExpression(p_.fl.A(1, 1), a_speed));
  // The paper's a12 = μ L1 φ_r (eq. (29)) is not what differentiation gives.
  EXPECT_FALSE(SameExpression(p_.fl.A(1, 1), P_.mu * P_.L1 * phi_));
  EXPECT_TRUE(SameExpression(p_.fl.det_A, a_flux * a_speed));
  // Singular set: φ_r = 0, for the degree of each output and for det A (∝ φ_r²); the
  // conditions are reported with their constant factors divided out.
  for (const auto& out : p_.fl.outputs) EXPECT_TRUE(SameExpression(out.drop_condition, phi_));
  EXPECT_TRUE(SameExpression(p_.fl.singular_condition, phi_ * phi_));
}

TEST_F(MotorTest, SecondDerivativesMatchHandDerivation) {
  const GiNaC::ex tr = P_.tau_r, t1 = P_.tau_1, M = P_.Msr;
  // b2 of eq. (29) (for y = φ_r²), written out: the paper's print of it is garbled.
  const GiNaC::ex b_flux = 2 * (2 + P_.beta * M) * phi_ * phi_ / (tr * tr) -
                           6 * M * phi_ * isd_ / (tr * tr) + 2 * M * M * isd_ * isd_ / (tr * tr) -
                           2 * M * phi_ * isd_ / (tr * t1) + 2 * M * phi_ * omega_s_ * isq_ / tr;
  // b1 of eq. (29) divided by p (y = ω/p).
  const GiNaC::ex b_speed =
      (-P_.mu * phi_ * (isq_ / t1 + isq_ / tr + omega_s_ * isd_) + P_.mu * M * isd_ * isq_ / tr -
       P_.mu * P_.beta * omega_ * phi_ * phi_) /
      P_.p;
  EXPECT_TRUE(SameExpression(p_.fl.B[0], b_flux));
  EXPECT_TRUE(SameExpression(p_.fl.B[1], b_speed));
}

TEST(FeedbackLinearization, ZeroDynamicsAreReportedNotAnError) {
  const auto p = testing::FromText(R"(stabilis: 1
name: zd
states: [x1, x2]
inputs: [u]
dynamics: [u, -x2 + x1]
outputs: [x1]
operating_point: {states: [0, 0], inputs: [0]}
)");
  EXPECT_EQ(p.fl.status, FeedbackLinearizationStatus::kOk);
  EXPECT_EQ(p.fl.relative_degrees(), std::vector<int>{1});
  EXPECT_TRUE(p.fl.has_zero_dynamics);
  EXPECT_EQ(p.fl.zero_dynamics_dimension, 1);
}

TEST(FeedbackLinearization, UnreachableOutputHasNoRelativeDegree) {
  const auto p = testing::FromText(R"(stabilis: 1
name: unreachable
states: [x1, x2]
inputs: [u]
dynamics: [u, -x2]
outputs: [x2]
operating_point: {states: [0, 0], inputs: [0]}
)");
  EXPECT_EQ(p.fl.status, FeedbackLinearizationStatus::kNoRelativeDegree);
  EXPECT_EQ(p.fl.outputs[0].r, 0);
  EXPECT_EQ(p.fl.outputs[0].Lf_h.size(), 3u);  // L_f^k h, k = 0..n
}

TEST(FeedbackLinearization, DecouplingMatrixSingularEverywhereIsAStatus) {
  const auto p = testing::FromText(R"(stabilis: 1
name: parallel
states: [x1, x2]
inputs: [u1, u2]
dynamics: [u1 + u2, u1 + u2]
outputs: [x1, x2]
operating_point: {states: [0, 0], inputs: [0, 0]}
)");
  EXPECT_EQ(p.fl.status, FeedbackLinearizationStatus::kSingularDecoupling);
  EXPECT_TRUE(p.fl.det_A.is_zero());
}

TEST(FeedbackLinearization, RowWithSeveralEntriesDropsWhereAllVanish) {
  const auto p = testing::FromText(R"(stabilis: 1
name: two_entries
states: [x1, x2]
inputs: [u1, u2]
dynamics: [x1*u1 + x2*u2, u2]
outputs: [x1, x2]
operating_point: {states: [1, 1], inputs: [0, 0]}
)");
  const GiNaC::ex x1 = p.model.x[0], x2 = p.model.x[1];
  const auto& out = p.fl.outputs[0];
  ASSERT_EQ(out.drop_equations.size(), 2u);
  EXPECT_TRUE(SameExpression(out.drop_condition, x1 * x1 + x2 * x2));
  EXPECT_TRUE(SameExpression(p.fl.det_A, x1));
}

}  // namespace
}  // namespace stabilis::homotopy
