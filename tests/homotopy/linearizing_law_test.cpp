// The plain law u = A(x)⁻¹ (v − B(x)) (eq. (5)): it linearizes (A u + B = v, eq. (6)) where
// A is regular, and reports a status instead of a number near the singular set.
#include "stabilis/homotopy/linearizing_law.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "homotopy_fixtures.hpp"

namespace stabilis::homotopy {
namespace {

TEST(LinearizingLaw, LinearizesTheMimoExampleAtRandomRegularPoints) {
  auto p = testing::LoadProblem("mimo_example");
  LinearizingLaw law(p.model, p.fl);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> box(-2, 2);
  int checked = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector2d x(box(rng), box(rng)), v(box(rng), box(rng));
    const LinearizingLawResult r = law.Evaluate(x, v);
    if (r.status != LinearizingLawStatus::kOk) continue;
    ++checked;
    // A and B from the tape are eq. (21)'s a_ii, b_i.
    const double a11 = 3 * x(0) * x(0) - 1;
    const double a22 =
        4 * std::pow(x(1), 3) * std::cos(2 * x(1)) - 2 * std::pow(x(1), 4) * std::sin(2 * x(1));
    EXPECT_NEAR(r.A(0, 0), a11, 1e-12 * (1 + std::abs(a11)));
    EXPECT_NEAR(r.A(1, 1), a22, 1e-12 * (1 + std::abs(a22)));
    const Eigen::VectorXd residual = r.A * r.u + r.B - v;  // eq. (6): y' = v
    EXPECT_LE(residual.norm(), 1e-12 * (r.A.norm() * r.u.norm() + r.B.norm() + v.norm()));
  }
  EXPECT_GT(checked, 40);
}

TEST(LinearizingLaw, FoldLimitPointIsSingularNotANumber) {
  auto p = testing::LoadProblem("fold_scalar");
  LinearizingLaw law(p.model, p.fl);
  const Eigen::VectorXd v = Eigen::VectorXd::Constant(1, -1.0);
  const LinearizingLawResult at_limit =
      law.Evaluate(Eigen::VectorXd::Constant(1, 1 / std::sqrt(3.0)), v);
  EXPECT_EQ(at_limit.status, LinearizingLawStatus::kSingular);
  EXPECT_TRUE(std::isnan(at_limit.u(0)));
  const LinearizingLawResult at_start = law.Evaluate(Eigen::VectorXd::Constant(1, 1.0), v);
  EXPECT_EQ(at_start.status, LinearizingLawStatus::kOk);
  EXPECT_DOUBLE_EQ(at_start.u(0), -0.5);  // h'(1) = 2, B = 0
}

TEST(LinearizingLaw, MotorIsRegularAtRatedFluxAndSingularAtZeroFlux) {
  auto p = testing::LoadProblem("induction_motor");
  LinearizingLawOptions options;
  options.ill_conditioned_rcond = 1e-3;
  LinearizingLaw law(p.model, p.fl, options);
  const Eigen::Vector2d v(0, 0);
  EXPECT_EQ(law.Evaluate(Eigen::Vector4d(0, 0.31, 1.7, 3.6), v).status, LinearizingLawStatus::kOk);
  EXPECT_EQ(law.Evaluate(Eigen::Vector4d(0, 0, 0, 0), v).status, LinearizingLawStatus::kSingular);
}

TEST(LinearizingLaw, MimoNearTheFoldOfY1IsIllConditionedButComputed) {
  auto p = testing::LoadProblem("mimo_example");
  LinearizingLaw law(p.model, p.fl);
  const Eigen::Vector2d x(1 / std::sqrt(3.0) + 1e-9, 1.0), v(1, 1);
  const LinearizingLawResult r = law.Evaluate(x, v);
  EXPECT_EQ(r.status, LinearizingLawStatus::kIllConditioned) << r.rcond;
  EXPECT_TRUE(r.u.allFinite());
  EXPECT_GT(r.u.cwiseAbs().maxCoeff(), 1e7);  // the blow-up the status warns about
}

TEST(LinearizingLaw, NonFiniteModelValueIsAStatus) {
  auto p = testing::FromText(R"(stabilis: 1
name: pole
states: [x]
inputs: [u]
dynamics: [u/x]
outputs: [x]
operating_point: {states: [1], inputs: [0]}
)");
  LinearizingLaw law(p.model, p.fl);
  const LinearizingLawResult r = law.Evaluate(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1));
  EXPECT_EQ(r.status, LinearizingLawStatus::kNonFinite);
  EXPECT_TRUE(std::isnan(r.u(0)));
}

TEST(LinearizingLaw, InvalidOptionsNameTheField) {
  LinearizingLawOptions options;
  options.singular_rcond = 1;
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("singular_rcond"), std::string::npos) << error;
}

}  // namespace
}  // namespace stabilis::homotopy
