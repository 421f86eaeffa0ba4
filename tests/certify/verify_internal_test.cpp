// The independent verifier's own arithmetic (lib/stabilis/certify/verify_internal/): Arb balls
// and FLINT rationals, exact-or-ball values, the expression tree and its forward-mode jets, and
// the remainder bound over Ω_c. References are GiNaC's exact arithmetic and diff — the design
// path's tools, independent of the code under test.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>

#include "stabilis/certify/verify_internal/ball.hpp"
#include "stabilis/certify/verify_internal/expression_tree.hpp"
#include "stabilis/certify/verify_internal/jets.hpp"
#include "stabilis/certify/verify_internal/real.hpp"
#include "stabilis/certify/verify_internal/remainder_prover.hpp"
#include "stabilis/model/spec.hpp"

namespace stabilis::certify::verify::internal {
namespace {

using ParameterMap = std::map<GiNaC::ex, GiNaC::ex, GiNaC::ex_is_less>;

std::string Print(const GiNaC::ex& e) {
  std::ostringstream text;
  text << e;
  return text.str();
}

Rational Q(const GiNaC::ex& e) {
  Rational q;
  EXPECT_TRUE(Rational::FromString(Print(e), &q)) << Print(e);
  return q;
}

// a ≤ x ≤ b proven for the exact rational x.
bool Brackets(const Ball& b, const Rational& x) {
  return Rational::FromDouble(b.Lower()) <= x && x <= Rational::FromDouble(b.Upper());
}

TEST(VerifyBall, RationalsAreExact) {
  // 0.1 as a double is 3602879701896397 / 2^55, not 1/10.
  EXPECT_EQ(Rational::FromDouble(0.1).ToString(), "3602879701896397/36028797018963968");
  Rational a;
  ASSERT_TRUE(Rational::FromString("-3/4", &a));
  EXPECT_EQ((a * a + Rational(1, 16)).ToString(), "5/8");
  EXPECT_EQ(Power(a, -2).ToString(), "16/9");
  EXPECT_TRUE(Rational(1, 3) < Rational(1, 2));
  Rational b;
  EXPECT_FALSE(Rational::FromString("0.5", &b));  // decimals are the parser's job, not FLINT's
}

TEST(VerifyBall, BoundsEncloseTheExactValues) {
  const Ball third = Ball(1.0) / Ball(3.0);
  EXPECT_TRUE(Brackets(third, Rational(1, 3)));
  EXPECT_LT(third.Upper() - third.Lower(), 1e-15);
  const Ball root = Sqrt(Ball(2.0));
  const Rational lo = Rational::FromDouble(root.Lower()), hi = Rational::FromDouble(root.Upper());
  EXPECT_TRUE(lo * lo <= Rational(2) && Rational(2) <= hi * hi);
  // The double nearest π lies below π: the ball's upper end is above it.
  EXPECT_GT(Ball::Pi().Upper(), M_PI);
  EXPECT_LE(Ball::Pi().Lower(), M_PI);
  // Domain errors are unbounded, never a number.
  EXPECT_FALSE(Log(Ball(0.0)).IsFinite());
  EXPECT_FALSE(Sqrt(Ball::Around(0.0, 1e-3)).IsFinite());
  EXPECT_FALSE((Ball(1.0) / Ball::Around(0.0, 1.0)).IsFinite());
  EXPECT_TRUE(DefinitelyLess(Ball(1.0), Ball(1.0 + 1e-15)));
  EXPECT_FALSE(DefinitelyLess(Ball::Around(1.0, 1e-3), Ball(1.0)));
}

// An integer power over a wide ball is the interval of x^e, not Arb's midpoint-radius product,
// which gives (0 ± r)² = 0 ± r² and (1 ± 1)³ = 1 ± 7. The manipulator's 1/(J13 + M x3²) over a
// sub-box where x3 spans 0 was unbounded through the first (the verifier's shell proof took 2.3×
// the designer's sub-boxes there).
TEST(VerifyBall, IntegerPowersOfAWideBallAreTheirRange) {
  const Ball across = Ball::Around(0.0, 0.3), right = Ball::Around(1.0, 1.0), left = Ball::Around(-2.0, 1.0);
  EXPECT_GE(Power(across, 2).Lower(), 0.0);
  EXPECT_NEAR(Power(across, 2).Upper(), 0.09, 1e-8);
  EXPECT_GE(Square(across).Lower(), 0.0);
  EXPECT_GE(Power(across, 4).Lower(), 0.0);
  EXPECT_GE(Power(right, 3).Lower(), -1e-7);
  EXPECT_NEAR(Power(right, 3).Upper(), 8.0, 1e-7);
  // [-3, -1]² = [1, 9] and 1/[-3, -1] = [-1, -1/3], up to the radius's 30-bit rounding (Arb's mag_t).
  EXPECT_NEAR(Power(left, 2).Lower(), 1.0, 1e-7);
  EXPECT_NEAR(Power(left, 2).Upper(), 9.0, 1e-7);
  EXPECT_NEAR(Power(left, -1).Lower(), -1.0, 1e-7);
  EXPECT_NEAR(Power(left, -1).Upper(), -1.0 / 3.0, 1e-7);
  EXPECT_FALSE(Power(across, -2).IsFinite());  // 1/x² with 0 in the ball stays unbounded
  const Ball denominator = Ball(0.10785) + Ball(1.7) * Power(across, 2);
  EXPECT_TRUE((Ball(1.0) / denominator).IsFinite());
  // Every point's power lies inside, and a narrow ball keeps Arb's precision.
  std::mt19937 generator(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const double m = 2.0 * unit(generator), r = std::abs(unit(generator));
    const Ball x = Ball::Around(m, r);
    for (long e : {-3L, -2L, -1L, 2L, 3L, 4L, 5L}) {
      const Ball y = Power(x, e);
      if (!y.IsFinite()) {  // only 1/x^k over a ball that holds 0
        EXPECT_TRUE(e < 0 && x.ContainsZero());
        continue;
      }
      for (double t : {-1.0, -0.5, 0.0, 0.3, 1.0}) {
        const double point = m + t * r;
        if (e < 0 && point == 0.0) continue;
        const Rational exact = Power(Rational::FromDouble(point), e);
        EXPECT_TRUE(Brackets(y, exact)) << m << " +/- " << r << " ^ " << e << " at " << point;
      }
    }
  }
  const Ball narrow = Ball(1.0) / Ball(3.0);
  EXPECT_GE(arb_rel_accuracy_bits(Power(narrow, 3).get()), 100);
}

TEST(VerifyReal, StaysExactWhereTheArithmeticAllows) {
  const Real x(Rational(4, 9));
  EXPECT_TRUE(Sqrt(x).IsExact());
  EXPECT_EQ(Sqrt(x).rational().ToString(), "2/3");
  EXPECT_TRUE(Exp(Real(Rational(0))).IsExactOne());
  EXPECT_TRUE(Cos(Real(Rational(0))).IsExactOne());
  EXPECT_TRUE(Sin(Real(Rational(0))).IsExactZero());
  EXPECT_TRUE(Power(Real(Rational(27, 8)), Rational(-2, 3)).IsExact());
  EXPECT_EQ(Power(Real(Rational(27, 8)), Rational(-2, 3)).rational().ToString(), "4/9");
  EXPECT_FALSE(Sqrt(Real(Rational(2))).IsExact());
  EXPECT_FALSE(Sin(Real(Rational(1, 2))).IsExact());
  EXPECT_NEAR(Sin(Real(Rational(1, 2))).ball().Mid(), std::sin(0.5), 1e-16);
  EXPECT_FALSE((Real(Rational(1)) / Real(Rational(0))).ball().IsFinite());
}

// A spec's dynamics compiled by the verifier against GiNaC's exact evaluation and derivatives.
struct Compiled {
  model::PlantSpec spec;
  std::vector<GiNaC::symbol> variables;
  ParameterMap parameters;
  ExpressionTree tree;
};

Compiled CompileSpec(const std::string& text) {
  Compiled c{model::ParsePlantSpec(text, "test.yaml"), {}, {}, {}};
  for (const auto& s : c.spec.states) c.variables.push_back(s.symbol);
  for (const auto& s : c.spec.inputs) c.variables.push_back(s.symbol);
  for (const auto& p : c.spec.parameters) c.parameters[p.symbol] = p.definition;
  c.tree = ExpressionTree::Compile(c.spec.dynamics, c.variables, c.parameters);
  return c;
}

const char* kRationalPlant = R"(stabilis: 1
name: rational
parameters:
  a: 0.3
  b: a^2 - 1/7
states: [x1, x2]
inputs: [u]
dynamics:
  x1: a*x1*x2^3 - x2/(1 + x1^2) + b*u
  x2: (x1 - u)^2/3 + 2.5e-1*x1*u
operating_point:
  states: [0, 0]
  inputs: [0]
)";

const char* kTranscendentalPlant = R"(stabilis: 1
name: transcendental
parameters:
  k: 1.5
states: [x1, x2]
inputs: [u]
dynamics:
  x1: sin(x1)*cos(x2) + k*exp(-x1*u) - tanh(x2)
  x2: atan(x1 - x2) + sqrt(2 + x1^2)*u - log(3 + cos(x1)) + pi*tan(x2/4)
operating_point:
  states: [0, 0]
  inputs: [0]
)";

// GiNaC writes a sum inside a product (or under an odd power or function) with either sign, by a
// term order that changes from process to process. Held here, both forms live in one process;
// the verifier must compile them to one tree, enclosing to the same digits, or its δ̄ (and with it
// the designer's level search, which takes the larger of the two) moves from run to run.
TEST(VerifyExpressionTree, EitherSignGiNaCGivesASumCompilesToOneTree) {
  GiNaC::symbol a("a"), b("b"), d("d");
  const GiNaC::ex D = GiNaC::add(GiNaC::exvector{GiNaC::ex(4), -3 * GiNaC::pow(GiNaC::cos(d), 2)}).hold();
  const GiNaC::ex minus_D = GiNaC::add(GiNaC::exvector{GiNaC::ex(-4), 3 * GiNaC::pow(GiNaC::cos(d), 2)}).hold();
  const GiNaC::ex S = a * GiNaC::sin(b) - b * GiNaC::cos(a);
  const std::vector<GiNaC::ex> one = {
      GiNaC::mul(GiNaC::exvector{GiNaC::ex(-3), GiNaC::power(D, -1).hold(), S}).hold(),
      GiNaC::mul(GiNaC::exvector{GiNaC::ex(3), GiNaC::power(-S, 3).hold(), GiNaC::sin(-S)}).hold()};
  const std::vector<GiNaC::ex> other = {
      GiNaC::mul(GiNaC::exvector{GiNaC::ex(-3), GiNaC::power(minus_D, -1).hold(), -S}).hold(),
      GiNaC::mul(GiNaC::exvector{GiNaC::ex(3), GiNaC::power(S, 3).hold(), GiNaC::sin(S)}).hold()};
  ASSERT_FALSE(one[0].is_equal(other[0]));
  const std::vector<GiNaC::symbol> variables = {a, b, d};
  const ExpressionTree t1 = ExpressionTree::Compile(one, variables, {});
  const ExpressionTree t2 = ExpressionTree::Compile(other, variables, {});
  EXPECT_EQ(t1.num_nodes(), t2.num_nodes());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> centre(-1.0, 1.0), width(0.0, 0.3);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Ball> box;
    for (int k = 0; k < 3; ++k) box.push_back(Ball::Around(centre(rng), width(rng)));
    const std::vector<Ball> v1 = t1.Evaluate(box, Ball(0.0)), v2 = t2.Evaluate(box, Ball(0.0));
    for (std::size_t k = 0; k < v1.size(); ++k) {
      EXPECT_EQ(v1[k].Lower(), v2[k].Lower()) << trial << " output " << k;
      EXPECT_EQ(v1[k].Upper(), v2[k].Upper()) << trial << " output " << k;
    }
  }
}

TEST(VerifyExpressionTree, ExactValuesAndGradientsAgreeWithGiNaC) {
  const Compiled c = CompileSpec(kRationalPlant);
  const std::vector<Rational> point = {Rational(2, 5), Rational(-7, 3), Rational(5, 11)};
  GiNaC::exmap at;
  for (std::size_t k = 0; k < point.size(); ++k) {
    at[c.variables[k]] = GiNaC::numeric(point[k].ToString().c_str());
  }
  for (const auto& p : c.spec.parameters) at[p.symbol] = p.value;
  std::vector<Real> z;
  for (const Rational& q : point) z.emplace_back(q);
  const PointLinearization lin = LinearizeAt(c.tree, z);
  for (int i = 0; i < c.spec.n(); ++i) {
    const GiNaC::ex f = c.spec.dynamics[static_cast<std::size_t>(i)];
    ASSERT_TRUE(lin.f0[static_cast<std::size_t>(i)].IsExact());
    EXPECT_EQ(lin.f0[static_cast<std::size_t>(i)].rational(), Q(f.subs(at).subs(at))) << i;
    for (std::size_t k = 0; k < c.variables.size(); ++k) {
      const Real& d = lin.J[static_cast<std::size_t>(i)][k];
      ASSERT_TRUE(d.IsExact());
      EXPECT_EQ(d.rational(), Q(f.diff(c.variables[k]).subs(at).subs(at))) << "d f" << i << "/dz" << k;
    }
  }
}

TEST(VerifyExpressionTree, HessianEnclosureOverABoxContainsEveryPointsHessian) {
  for (const char* text : {kRationalPlant, kTranscendentalPlant}) {
    const Compiled c = CompileSpec(text);
    const std::size_t nz = c.variables.size(), packed = nz * (nz + 1) / 2;
    const std::vector<double> center = {0.3, -0.2, 0.1}, width = {0.05, 0.02, 0.1};
    const Ball zero(0.0);
    std::vector<Taylor2<Ball>> box;
    for (std::size_t k = 0; k < nz; ++k) {
      Taylor2<Ball> t{Ball::Around(center[k], width[k]), std::vector<Ball>(nz, zero), std::vector<Ball>(packed, zero)};
      t.grad[k] = Ball(1.0);
      box.push_back(std::move(t));
    }
    const Taylor2<Ball> like{zero, std::vector<Ball>(nz, zero), std::vector<Ball>(packed, zero)};
    const std::vector<Taylor2<Ball>> jets = c.tree.Evaluate(box, like);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    for (int trial = 0; trial < 20; ++trial) {
      GiNaC::exmap at;
      for (std::size_t k = 0; k < nz; ++k) at[c.variables[k]] = center[k] + width[k] * unit(rng);
      for (const auto& p : c.spec.parameters) at[p.symbol] = p.value;
      for (int i = 0; i < c.spec.n(); ++i) {
        const GiNaC::ex f = c.spec.dynamics[static_cast<std::size_t>(i)];
        const Taylor2<Ball>& jet = jets[static_cast<std::size_t>(i)];
        const double value = GiNaC::ex_to<GiNaC::numeric>(GiNaC::evalf(f.subs(at).subs(at))).to_double();
        EXPECT_LE(jet.value.Lower(), value + 1e-12 * std::fabs(value)) << text;
        EXPECT_GE(jet.value.Upper(), value - 1e-12 * std::fabs(value));
        for (std::size_t a = 0; a < nz; ++a) {
          for (std::size_t b = a; b < nz; ++b) {
            const double h = GiNaC::ex_to<GiNaC::numeric>(
                                 GiNaC::evalf(f.diff(c.variables[a]).diff(c.variables[b]).subs(at).subs(at)))
                                 .to_double();
            const Ball& enclosure = jet.hess[Taylor2<Ball>::Index(a, b, nz)];
            ASSERT_TRUE(enclosure.IsFinite());
            EXPECT_LE(enclosure.Lower(), h + 1e-12 * std::fabs(h) + 1e-300) << i << " " << a << " " << b;
            EXPECT_GE(enclosure.Upper(), h - 1e-12 * std::fabs(h) - 1e-300) << i << " " << a << " " << b;
          }
        }
      }
    }
    // At a point (zero width) the enclosures are as narrow as their rounding to doubles.
    std::vector<Taylor2<Ball>> point;
    for (std::size_t k = 0; k < nz; ++k) {
      Taylor2<Ball> t{Ball(center[k]), std::vector<Ball>(nz, zero), std::vector<Ball>(packed, zero)};
      t.grad[k] = Ball(1.0);
      point.push_back(std::move(t));
    }
    for (const auto& jet : c.tree.Evaluate(point, like)) {
      for (const Ball& h : jet.hess) EXPECT_LE(h.Upper() - h.Lower(), 1e-15 * (1 + h.MagnitudeUpper()));
    }
  }
}

TEST(VerifyExpressionTree, NonSmoothAndUndefinedPointsAreUnbounded) {
  const Compiled c = CompileSpec(R"(stabilis: 1
name: edges
states: [x]
inputs: [u]
dynamics:
  x: abs(x) + log(x + 1) + u
operating_point:
  states: [0]
  inputs: [0]
)");
  const Ball zero(0.0);
  // abs has no second derivative at 0; a box reaching x = −1 leaves log's domain.
  for (double width : {0.1, 1.5}) {
    std::vector<Taylor2<Ball>> z = {{Ball::Around(0.0, width), {Ball(1.0), zero}, {zero, zero, zero}},
                                    {zero, {zero, Ball(1.0)}, {zero, zero, zero}}};
    const Taylor2<Ball> like{zero, {zero, zero}, {zero, zero, zero}};
    EXPECT_FALSE(c.tree.Evaluate(z, like)[0].hess[0].IsFinite()) << width;
  }
}

const char* kScalarPlant = R"(stabilis: 1
name: scalar
states: [x]
inputs: [u]
dynamics:
  x: x^2 + u
operating_point:
  states: [0]
  inputs: [0]
)";

// ẋ = x² + u at x* = 0, u* = 0 with u = −x: A_C = −1, δ(e) = e² + d_u + d_x. On Ω_c = {R e² ≤ c}
// the true supremum is c/R + input + state, attained at e = ±√(c/R) with both disturbances at
// their bound: the verifier's upper bound and its witness must bracket it tightly.
TEST(VerifyRemainder, ScalarBoundIsTightAndBracketsTheTruth) {
  const Compiled c = CompileSpec(kScalarPlant);
  const std::vector<Real> z_star = {Real(Rational(0)), Real(Rational(0))};
  const Eigen::MatrixXd K = Eigen::MatrixXd::Constant(1, 1, 1.0);
  const std::vector<std::vector<Real>> A_C = {{Real(Rational(-1))}};
  const double r = 0.5;
  const Eigen::MatrixXd R = Eigen::MatrixXd::Constant(1, 1, r);
  const DisturbanceBounds disturbances{0.1, 0.2, {}, {}};
  const RemainderProver prover(c.tree, z_star, K, A_C, R, r, disturbances);
  for (double level : {1e-6, 1e-2, 1.0, 30.0}) {
    const double truth = level / r + 0.1 + 0.2;
    const DeltaEnclosure upper = prover.Bound(level);
    ASSERT_TRUE(upper.bounded) << upper.detail;
    const double lower = prover.WitnessLowerBound(level);
    EXPECT_GE(upper.value, truth) << level;
    EXPECT_LE(lower, truth) << level;
    EXPECT_LE(upper.value, truth * (1 + 1e-8)) << level << ": " << upper.detail;
    EXPECT_GE(lower, truth * (1 - 1e-8)) << level;
  }
  EXPECT_TRUE(prover.linear_part_exact());
  EXPECT_EQ(prover.ResidualNormUpper(), 0.0);
  // |k e| ≤ √(c/R) on Ω_c: the reach of the law.
  EXPECT_NEAR(prover.GainReach(0, 2.0), 2.0, 1e-12);
  EXPECT_GE(prover.GainReach(0, 2.0), 2.0);
}

// A wrong A_C is not trusted: its difference to the true linearisation is carried in δ̄.
TEST(VerifyRemainder, AMismatchedClosedLoopMatrixEntersTheBound) {
  const Compiled c = CompileSpec(kScalarPlant);
  const std::vector<Real> z_star = {Real(Rational(0)), Real(Rational(0))};
  const Eigen::MatrixXd K = Eigen::MatrixXd::Constant(1, 1, 1.0);
  const std::vector<std::vector<Real>> A_C = {{Real(Rational(-9, 10))}};  // the truth is −1
  const Eigen::MatrixXd R = Eigen::MatrixXd::Constant(1, 1, 1.0);
  const RemainderProver prover(c.tree, z_star, K, A_C, R, 1.0, DisturbanceBounds{});
  EXPECT_FALSE(prover.linear_part_exact());
  // sup |e² − 0.1 e| over |e| ≤ 1 is 1.1 (at e = −1).
  const DeltaEnclosure upper = prover.Bound(1.0);
  EXPECT_GE(upper.value, 1.1);
  EXPECT_LE(upper.value, 1.1 * (1 + 1e-8));
  EXPECT_GE(prover.WitnessLowerBound(1.0), 1.1 * (1 - 1e-8));
}

// An input's curvature when K spreads it over the states: ẋ1 = −x1 + x2 + u³, ẋ2 = −x2 + u with
// u = −(x1 − x2) and an R whose ellipsoid is long along e1 = e2, where the law is nearly zero. The
// remainder is (u³, 0), so sup ‖δ‖ over Ω_c is reach³ with reach = √(c kᵀR⁻¹k) = |u|'s largest value.
// The bound in z = (x, u) over the law's reach (not the box's image, 10× wider here, nor the
// norms of e) is ½·6·reach·reach² = 3 reach³: the verifier must be within that factor.
const char* kCubicInputPlant = R"(stabilis: 1
name: cubic_input
states: [x1, x2]
inputs: [u]
dynamics:
  x1: -x1 + x2 + u^3
  x2: -x2 + u
operating_point:
  states: [0, 0]
  inputs: [0]
)";

TEST(VerifyRemainder, AnInputsCurvatureIsWeighedByTheLawsReach) {
  const Compiled c = CompileSpec(kCubicInputPlant);
  const std::vector<Real> z_star = {Real(Rational(0)), Real(Rational(0)), Real(Rational(0))};
  Eigen::MatrixXd K(1, 2);
  K << 1, -1;
  const std::vector<std::vector<Real>> A_C = {{Real(Rational(-1)), Real(Rational(1))},
                                              {Real(Rational(-1)), Real(Rational(0))}};
  Eigen::MatrixXd R(2, 2);
  R << 1, -0.98, -0.98, 1;
  const RemainderProver prover(c.tree, z_star, K, A_C, R, 0.0199999, DisturbanceBounds{});
  ASSERT_TRUE(prover.linear_part_exact());
  const double k_Rinv_k = (K * R.inverse() * K.transpose())(0, 0);
  for (double level : {1e-4, 1e-2, 1.0}) {
    const double reach = std::sqrt(level * k_Rinv_k);
    const double truth = reach * reach * reach;
    const DeltaEnclosure upper = prover.Bound(level);
    ASSERT_TRUE(upper.bounded) << upper.detail;
    EXPECT_GE(upper.value, truth * (1 - 1e-9)) << level;
    EXPECT_LE(upper.value, 3 * truth * (1 + 1e-6)) << level << ": " << upper.detail;
    EXPECT_LE(prover.WitnessLowerBound(level), upper.value) << level;
    EXPECT_GE(prover.WitnessLowerBound(level), 0.5 * truth) << level;
  }
}

}  // namespace
}  // namespace stabilis::certify::verify::internal
