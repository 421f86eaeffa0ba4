#include "stabilis/certify/interval_eval.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <random>

#include "stabilis/model/error.hpp"

namespace stabilis::certify {
namespace {

// The inline ulp steps of the rounding policy give std::nextafter's value for every double: the
// special values, both signs of zero, the subnormal and overflow edges, and random bit patterns.
TEST(OutwardRounding, StepsExactlyAsNextafter) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  std::vector<double> values = {0.0, -0.0, inf, -inf, std::numeric_limits<double>::denorm_min(),
                                -std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::min(),
                                -std::numeric_limits<double>::min(), std::numeric_limits<double>::max(),
                                -std::numeric_limits<double>::max(), 1.0, -1.0, 0.1, -3.5e300};
  std::mt19937_64 rng(3);
  for (int k = 0; k < 100000; ++k) values.push_back(std::bit_cast<double>(rng()));
  for (const double v : values) {
    if (std::isnan(v)) {
      EXPECT_TRUE(std::isnan(OutwardRounding::NextUp(v)) && std::isnan(OutwardRounding::NextDown(v)));
      continue;
    }
    EXPECT_EQ(std::bit_cast<std::uint64_t>(OutwardRounding::NextUp(v)),
              std::bit_cast<std::uint64_t>(std::nextafter(v, inf))) << v;
    EXPECT_EQ(std::bit_cast<std::uint64_t>(OutwardRounding::NextDown(v)),
              std::bit_cast<std::uint64_t>(std::nextafter(v, -inf))) << v;
  }
}

// Every sampled value of f over the box must lie inside the enclosure (inclusion property).
void ExpectEnclosesSamples(const GiNaC::ex& f, const std::vector<GiNaC::symbol>& x,
                           const std::vector<Interval>& box, int samples = 2000) {
  const ExpressionProgram program = ExpressionProgram::Compile({f}, x);
  Interval enclosure[1] = {Interval(0.0)};
  program.Evaluate(std::span<const Interval>(box), std::span<Interval>(enclosure, 1));
  ASSERT_TRUE(IsBounded(enclosure[0])) << f;
  std::mt19937 rng(7);
  std::vector<double> point(x.size());
  double out[1];
  for (int s = 0; s < samples; ++s) {
    for (std::size_t k = 0; k < x.size(); ++k) {
      // Include the corners: they are where naive rounding errors show.
      if (s < (1 << x.size())) {
        point[k] = (s >> k) & 1 ? box[k].upper() : box[k].lower();
      } else {
        point[k] = std::uniform_real_distribution<double>(box[k].lower(), box[k].upper())(rng);
      }
    }
    program.Evaluate(std::span<const double>(point), std::span<double>(out, 1));
    // Independent reference: GiNaC's own evaluator on the same point.
    GiNaC::exmap values;
    for (std::size_t k = 0; k < x.size(); ++k) values[x[k]] = point[k];
    const double reference = GiNaC::ex_to<GiNaC::numeric>(f.subs(values).evalf()).to_double();
    EXPECT_NEAR(out[0], reference, 1e-12 * (1.0 + std::abs(reference))) << f;
    EXPECT_LE(enclosure[0].lower(), reference) << f;
    EXPECT_GE(enclosure[0].upper(), reference) << f;
  }
}

TEST(IntervalEvalTest, EnclosesPolynomialsAndRationalPowers) {
  GiNaC::symbol x("x"), y("y");
  const std::vector<GiNaC::symbol> vars = {x, y};
  const std::vector<Interval> box = {Interval(-1.5, 2.0), Interval(0.25, 3.0)};
  ExpectEnclosesSamples(3 * GiNaC::pow(x, 3) - x * y + GiNaC::numeric(1, 3) * y * y, vars, box);
  ExpectEnclosesSamples(GiNaC::sqrt(y) * x + GiNaC::pow(y, GiNaC::numeric(-3, 2)), vars, box);
  ExpectEnclosesSamples(GiNaC::pow(y, GiNaC::numeric(1, 3)) + x / (1 + y * y), vars, box);
  ExpectEnclosesSamples(GiNaC::pow(y, GiNaC::numeric(0.7)) + GiNaC::pow(y, x), vars, box);
}

TEST(IntervalEvalTest, EnclosesTranscendentals) {
  GiNaC::symbol x("x"), y("y");
  const std::vector<GiNaC::symbol> vars = {x, y};
  const std::vector<Interval> box = {Interval(-2.0, 1.0), Interval(0.5, 4.0)};
  ExpectEnclosesSamples(GiNaC::sin(x * y) + GiNaC::cos(x) * GiNaC::exp(-y), vars, box);
  ExpectEnclosesSamples(GiNaC::log(y) * GiNaC::tanh(3 * x) + GiNaC::atan(x), vars, box);
  ExpectEnclosesSamples(GiNaC::abs(x) + GiNaC::Pi * GiNaC::tan(x / 4) + GiNaC::sinh(x), vars, box);
}

// Odd roots of negative numbers are the real roots (cbrt), not GiNaC's complex principal value.
TEST(IntervalEvalTest, OddRootsOfNegativesAreReal) {
  GiNaC::symbol x("x");
  const GiNaC::ex f = GiNaC::pow(x, GiNaC::numeric(2, 3)) - GiNaC::pow(x, GiNaC::numeric(1, 3));
  const ExpressionProgram program = ExpressionProgram::Compile({f}, {x});
  const Interval box[1] = {Interval(-8.0, -0.125)};
  Interval enclosure[1] = {Interval(0.0)};
  program.Evaluate(std::span<const Interval>(box, 1), std::span<Interval>(enclosure, 1));
  for (double v = -8.0; v <= -0.125; v += 0.01) {
    const double reference = std::cbrt(v) * std::cbrt(v) - std::cbrt(v);
    double out[1];
    const double in[1] = {v};
    program.Evaluate(std::span<const double>(in, 1), std::span<double>(out, 1));
    EXPECT_NEAR(out[0], reference, 1e-13 * (1.0 + std::abs(reference)));
    EXPECT_LE(enclosure[0].lower(), reference);
    EXPECT_GE(enclosure[0].upper(), reference);
  }
  EXPECT_LT(enclosure[0].upper(), 6.0 + 1e-9);  // t^2 - t over t = cbrt(x) ∈ [-2, -0.5] is [0.75, 6]
}

TEST(IntervalEvalTest, PointBoxIsTightAndContainsTheValue) {
  GiNaC::symbol x("x");
  const Interval e = EncloseOverBox(GiNaC::exp(x) * GiNaC::numeric(1, 10), {x}, {Interval(1.0)});
  const double value = std::exp(1.0) / 10.0;
  EXPECT_LE(e.lower(), value);
  EXPECT_GE(e.upper(), value);
  EXPECT_LE(e.upper() - e.lower(), 1e-14 * value);
}

TEST(IntervalEvalTest, LeavingTheDomainGivesAnUnboundedResult) {
  GiNaC::symbol x("x");
  const Interval straddle(-1.0, 1.0);
  EXPECT_FALSE(IsBounded(EncloseOverBox(1 / x, {x}, {straddle})));
  EXPECT_FALSE(IsBounded(EncloseOverBox(GiNaC::log(x), {x}, {Interval(0.0, 2.0)})));
  EXPECT_FALSE(IsBounded(EncloseOverBox(GiNaC::sqrt(x), {x}, {straddle})));
  EXPECT_TRUE(std::isinf(Magnitude(EncloseOverBox(GiNaC::pow(x, -2), {x}, {straddle}))));
  // Inside the domain the same expressions are bounded.
  EXPECT_TRUE(IsBounded(EncloseOverBox(1 / x, {x}, {Interval(0.5, 1.0)})));
  EXPECT_NEAR(Magnitude(EncloseOverBox(1 / x, {x}, {Interval(0.5, 1.0)})), 2.0, 1e-14);
}

TEST(IntervalEvalTest, SharesCommonSubexpressions) {
  GiNaC::symbol x("x"), y("y");
  const GiNaC::ex common = GiNaC::sin(x + y);
  const ExpressionProgram program = ExpressionProgram::Compile({common * x, common * y, common}, {x, y});
  // inputs x, y; x+y; sin; two products: at most 6 nodes if sin(x+y) is shared.
  EXPECT_LE(program.num_nodes(), 6);
  EXPECT_EQ(program.num_outputs(), 3);
}

// GiNaC writes a sum inside a product (or under a power) with either sign, by a term order that
// changes from process to process: −3·D⁻¹·(a sin b − b cos a) in one run, 3·D⁻¹·(b cos a − a sin b)
// in another. Held here, both forms live in one process; they must compile to one program and
// enclose to the same digits, or a certificate's last digits (and a level search's decisions)
// would move from run to run.
TEST(IntervalEvalTest, EitherSignGiNaCGivesASumCompilesToOneProgram) {
  GiNaC::symbol a("a"), b("b"), d("d");
  const GiNaC::ex D = GiNaC::add(GiNaC::exvector{GiNaC::ex(4), -3 * GiNaC::pow(GiNaC::cos(d), 2)}).hold();
  const GiNaC::ex minus_D = GiNaC::add(GiNaC::exvector{GiNaC::ex(-4), 3 * GiNaC::pow(GiNaC::cos(d), 2)}).hold();
  const GiNaC::ex S = a * GiNaC::sin(b) - b * GiNaC::cos(a);
  const GiNaC::ex one = GiNaC::mul(GiNaC::exvector{GiNaC::ex(-3), GiNaC::power(D, -1).hold(), S}).hold();
  const GiNaC::ex other = GiNaC::mul(GiNaC::exvector{GiNaC::ex(-3), GiNaC::power(minus_D, -1).hold(), -S}).hold();
  const GiNaC::ex odd = GiNaC::mul(GiNaC::exvector{GiNaC::ex(3), GiNaC::power(-S, 3).hold(), GiNaC::sin(-S)}).hold();
  const GiNaC::ex odd_other = GiNaC::mul(GiNaC::exvector{GiNaC::ex(3), GiNaC::power(S, 3).hold(), GiNaC::sin(S)}).hold();
  ASSERT_FALSE(one.is_equal(other));
  const GiNaC::exmap at = {{a, GiNaC::numeric(3, 10)}, {b, GiNaC::numeric(-7, 10)}, {d, GiNaC::numeric(1, 5)}};
  ASSERT_NEAR(GiNaC::ex_to<GiNaC::numeric>((one - other).subs(at).evalf()).to_double(), 0.0, 1e-15);
  ASSERT_NEAR(GiNaC::ex_to<GiNaC::numeric>((odd - odd_other).subs(at).evalf()).to_double(), 0.0, 1e-15);
  const ExpressionProgram p1 = ExpressionProgram::Compile({one, odd}, {a, b, d});
  const ExpressionProgram p2 = ExpressionProgram::Compile({other, odd_other}, {a, b, d});
  EXPECT_EQ(p1.num_nodes(), p2.num_nodes());
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> centre(-1.0, 1.0), width(0.0, 0.3);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<Interval> box;
    for (int k = 0; k < 3; ++k) {
      const double c = centre(rng), w = width(rng);
      box.emplace_back(c - w, c + w);
    }
    Interval e1[2] = {Interval(0.0), Interval(0.0)}, e2[2] = {Interval(0.0), Interval(0.0)};
    p1.Evaluate(std::span<const Interval>(box), std::span<Interval>(e1, 2));
    p2.Evaluate(std::span<const Interval>(box), std::span<Interval>(e2, 2));
    for (int k = 0; k < 2; ++k) {
      EXPECT_EQ(e1[k].lower(), e2[k].lower()) << trial << " output " << k;
      EXPECT_EQ(e1[k].upper(), e2[k].upper()) << trial << " output " << k;
    }
  }
}

TEST(IntervalEvalTest, RejectsUnknownSymbolsAndFunctions) {
  GiNaC::symbol x("x"), z("z");
  EXPECT_THROW(ExpressionProgram::Compile({x + z}, {x}), InputError);
  EXPECT_THROW(ExpressionProgram::Compile({GiNaC::asin(x)}, {x}), InputError);
  EXPECT_THROW(EncloseOverBox(x, {x}, {}), PreconditionError);
}

}  // namespace
}  // namespace stabilis::certify
