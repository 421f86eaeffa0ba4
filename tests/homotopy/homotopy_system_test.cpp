// The homotopy system (eqs. (7)-(11)): its A, B are the r_j-th time derivatives of
// H = (1 − λ) η + λ y along the plant, the companion chains and the λ chain; eq. (23) for the
// MIMO example; the initial values used in the proof of Theorem 1 (A = [I, y(0)], B = 0).
#include "stabilis/homotopy/homotopy_system.hpp"

#include <gtest/gtest.h>

#include <random>

#include "homotopy_fixtures.hpp"

namespace stabilis::homotopy {
namespace {

using testing::SameExpression;

// d/dt of an expression of (x, z, Λ) along ẋ = f + g u, the companion chains η_j^(r_j) = u_j
// and the chain Λ̇ = (λ̇, …, w): written independently of eq. (9).
GiNaC::ex TimeDerivative(const GiNaC::ex& e, const AffineModel& model, const HomotopySystem& hs) {
  GiNaC::ex d = 0;
  for (int k = 0; k < model.n(); ++k) {
    GiNaC::ex xdot = model.f[static_cast<size_t>(k)];
    for (int i = 0; i < model.m(); ++i) xdot += model.g(k, i) * model.u[static_cast<size_t>(i)];
    d += e.diff(model.x[static_cast<size_t>(k)]) * xdot;
  }
  for (int j = 0; j < hs.m(); ++j) {
    const int r = hs.r()[static_cast<size_t>(j)];
    for (int k = 0; k < r; ++k) {
      const GiNaC::ex next = k + 1 < r
                                 ? GiNaC::ex(hs.z()[static_cast<size_t>(hs.z_index(j, k + 1))])
                                 : GiNaC::ex(model.u[static_cast<size_t>(j)]);
      d += e.diff(hs.z()[static_cast<size_t>(hs.z_index(j, k))]) * next;
    }
  }
  for (int l = 0; l < hs.r_max(); ++l) {
    const GiNaC::ex next =
        l + 1 < hs.r_max() ? GiNaC::ex(hs.Lambda()[static_cast<size_t>(l + 1)]) : GiNaC::ex(hs.w());
    d += e.diff(hs.Lambda()[static_cast<size_t>(l)]) * next;
  }
  return d;
}

// H_j^(0) = (1 − λ)η_j + λ h_j (eq. (8)), each H_j^(k+1) = d/dt H_j^(k), and
// d/dt H_j^(r_j−1) = A_j [u; w] + B_j (eqs. (9)-(11)).
void ExpectDerivativeChain(const testing::Problem& p) {
  const HomotopySystem hs(p.model, p.fl);
  const GiNaC::ex lambda = hs.Lambda()[0];
  for (int j = 0; j < hs.m(); ++j) {
    const int r = hs.r()[static_cast<size_t>(j)];
    const GiNaC::ex eta = hs.z()[static_cast<size_t>(hs.z_index(j, 0))];
    EXPECT_TRUE(SameExpression(hs.H()[static_cast<size_t>(hs.z_index(j, 0))],
                               (1 - lambda) * eta + lambda * p.model.h[static_cast<size_t>(j)]));
    for (int k = 0; k + 1 < r; ++k) {
      EXPECT_TRUE(
          SameExpression(TimeDerivative(hs.H()[static_cast<size_t>(hs.z_index(j, k))], p.model, hs),
                         hs.H()[static_cast<size_t>(hs.z_index(j, k + 1))]))
          << "output " << j << ", k = " << k;
    }
    GiNaC::ex affine = hs.B()[static_cast<size_t>(j)] + hs.A()(j, hs.m()) * hs.w();
    for (int i = 0; i < hs.m(); ++i) affine += hs.A()(j, i) * p.model.u[static_cast<size_t>(i)];
    EXPECT_TRUE(SameExpression(
        TimeDerivative(hs.H()[static_cast<size_t>(hs.z_index(j, r - 1))], p.model, hs), affine))
        << "output " << j;
  }
}

TEST(HomotopySystem, DerivativesOfHMatchEquation9ForTheFold) {
  ExpectDerivativeChain(testing::LoadProblem("fold_scalar"));
}
TEST(HomotopySystem, DerivativesOfHMatchEquation9ForTheMimoExample) {
  ExpectDerivativeChain(testing::LoadProblem("mimo_example"));
}
TEST(HomotopySystem, DerivativesOfHMatchEquation9ForTheMotor) {
  ExpectDerivativeChain(testing::LoadProblem("induction_motor"));
}

// Relative degrees (1, 2): the row with r_j < r_max has no λ^(r_max) column; its λ^(r_j) is a
// state and goes into B.
TEST(HomotopySystem, MixedRelativeDegreesKeepLowerRowsOutOfTheLambdaColumn) {
  const auto p = testing::FromText(R"(stabilis: 1
name: mixed
states: [x1, x2, x3]
inputs: [u1, u2]
dynamics: [u1 + x2, x3, u2 - x1]
outputs: [x1, x2]
operating_point: {states: [0, 0, 0], inputs: [0, 0]}
)");
  ASSERT_EQ(p.fl.relative_degrees(), (std::vector<int>{1, 2}));
  const HomotopySystem hs(p.model, p.fl);
  EXPECT_EQ(hs.nz(), 3);
  EXPECT_EQ(hs.r_max(), 2);
  EXPECT_TRUE(hs.A()(0, 2).is_zero());
  EXPECT_FALSE(hs.A()(1, 2).is_zero());
  ExpectDerivativeChain(p);
}

TEST(HomotopySystem, MimoExampleMatchesEquation23) {
  const auto p = testing::LoadProblem("mimo_example");
  const HomotopySystem hs(p.model, p.fl);
  const GiNaC::ex lambda = hs.Lambda()[0];
  for (int j = 0; j < 2; ++j) {
    for (int i = 0; i < 2; ++i) {  // A1 = λ diag(a11, a22) + (1 − λ) E
      EXPECT_TRUE(SameExpression(hs.A()(j, i), lambda * p.fl.A(j, i) + (i == j ? 1 - lambda : 0)));
    }
    const GiNaC::ex eta = hs.z()[static_cast<size_t>(j)];
    EXPECT_TRUE(
        SameExpression(hs.A()(j, 2), p.model.h[static_cast<size_t>(j)] - eta));  // A2 = y − η
    EXPECT_TRUE(
        SameExpression(hs.B()[static_cast<size_t>(j)], lambda * p.fl.B[static_cast<size_t>(j)]));
  }
}

// Proof of Theorem 1, statement 0: with z(0) = 0, Λ(0) = 0, A = [I, y(0)] and B = 0.
TEST(HomotopySystem, InitialValuesAreIdentityAndOutputWithZeroDrift) {
  for (const char* name : {"fold_scalar", "mimo_example", "induction_motor"}) {
    auto p = testing::LoadProblem(name);
    HomotopySystem hs(p.model, p.fl);
    const int m = hs.m();
    const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(hs.n(), 0.3, 0.9);
    Eigen::MatrixXd A;
    Eigen::VectorXd B, H;
    hs.Evaluate(x, Eigen::VectorXd::Zero(hs.nz()), Eigen::VectorXd::Zero(hs.r_max()), &A, &B, &H);
    EXPECT_TRUE(A.leftCols(m).isApprox(Eigen::MatrixXd::Identity(m, m), 1e-15)) << name;
    EXPECT_TRUE(B.isZero(0.0)) << name;
    EXPECT_TRUE(H.isZero(0.0)) << name;  // H(0) = 0: the curve starts on H = 0
    for (int j = 0; j < m; ++j) {
      GiNaC::exmap at;
      for (int k = 0; k < hs.n(); ++k) at[p.model.x[static_cast<size_t>(k)]] = x(k);
      const double y =
          GiNaC::ex_to<GiNaC::numeric>(GiNaC::evalf(p.model.h[static_cast<size_t>(j)].subs(at)))
              .to_double();
      EXPECT_NEAR(A(j, m), y, 1e-13 * (1 + std::abs(y))) << name;
    }
  }
}

// The compiled tape agrees with GiNaC evaluation of the symbolic A, B, H.
TEST(HomotopySystem, TapeMatchesSymbolicEvaluation) {
  auto p = testing::LoadProblem("induction_motor");
  HomotopySystem hs(p.model, p.fl);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(-1, 1);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd x(4), z(hs.nz()), L(hs.r_max());
    x << 100 * unit(rng), 0.5 + 0.4 * unit(rng), 3 * unit(rng), 3 * unit(rng);
    for (int k = 0; k < hs.nz(); ++k) z(k) = unit(rng);
    for (int l = 0; l < hs.r_max(); ++l) L(l) = unit(rng);
    Eigen::MatrixXd A;
    Eigen::VectorXd B, H;
    hs.Evaluate(x, z, L, &A, &B, &H);
    GiNaC::exmap at;
    for (int k = 0; k < 4; ++k) at[hs.x()[static_cast<size_t>(k)]] = x(k);
    for (int k = 0; k < hs.nz(); ++k) at[hs.z()[static_cast<size_t>(k)]] = z(k);
    for (int l = 0; l < hs.r_max(); ++l) at[hs.Lambda()[static_cast<size_t>(l)]] = L(l);
    auto value = [&](const GiNaC::ex& e) {
      return GiNaC::ex_to<GiNaC::numeric>(GiNaC::evalf(e.subs(at))).to_double();
    };
    for (int j = 0; j < hs.m(); ++j) {
      for (int i = 0; i <= hs.m(); ++i) {
        EXPECT_NEAR(A(j, i), value(hs.A()(j, i)), 1e-11 * (1 + A.norm()));
      }
      EXPECT_NEAR(B(j), value(hs.B()[static_cast<size_t>(j)]), 1e-11 * (1 + B.norm()));
    }
    for (int k = 0; k < hs.nz(); ++k)
      EXPECT_NEAR(H(k), value(hs.H()[static_cast<size_t>(k)]), 1e-11 * (1 + H.norm()));
  }
}

TEST(HomotopySystem, ControllerStatesAreIntegratorChains) {
  auto p = testing::LoadProblem("induction_motor");
  const HomotopySystem hs(p.model, p.fl);
  ASSERT_EQ(hs.nz(), 4);  // (η1, η̇1, η2, η̇2)
  ASSERT_EQ(hs.r_max(), 2);
  const Eigen::Vector4d z(1, 2, 3, 4);
  const Eigen::Vector2d L(0.5, 6);
  const Eigen::Vector3d control(7, 8, 9);  // [u1, u2, λ̈]
  Eigen::VectorXd z_dot, L_dot;
  hs.ControllerDerivative(z, L, control, &z_dot, &L_dot);
  EXPECT_EQ(z_dot, Eigen::Vector4d(2, 7, 4, 8));
  EXPECT_EQ(L_dot, Eigen::Vector2d(6, 9));
}

}  // namespace
}  // namespace stabilis::homotopy
