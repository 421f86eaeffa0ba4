// PlantModel::ToText (plain): the text of an expression must not depend on the process. GiNaC
// orders sums and products by hashes seeded with type-information addresses (they change with the
// address-space layout), and a sum inside a product may come with either sign; the `.hold()` forms
// below are the two shapes one expression takes in two processes.
#include "stabilis/model/plant_model.hpp"

#include <gtest/gtest.h>

#include <ginac/ginac.h>

namespace stabilis::model {
namespace {

using GiNaC::ex;
using GiNaC::exvector;

std::string Text(const ex& e) { return PlantModel::ToText(e); }

TEST(PlantText, EitherSignGiNaCGivesASumPrintsAlike) {
  GiNaC::symbol a("a"), b("b"), d("d");
  const ex D = GiNaC::add(exvector{ex(4), -3 * GiNaC::pow(GiNaC::cos(d), 2)}).hold();
  const ex minus_D = GiNaC::add(exvector{ex(-4), 3 * GiNaC::pow(GiNaC::cos(d), 2)}).hold();
  const ex S = a * GiNaC::sin(b) - b * GiNaC::cos(a);
  const ex one = GiNaC::mul(exvector{ex(-3), GiNaC::power(D, -1).hold(), S}).hold();
  const ex other = GiNaC::mul(exvector{ex(-3), GiNaC::power(minus_D, -1).hold(), -S}).hold();
  ASSERT_FALSE(one.is_equal(other));
  EXPECT_EQ(Text(one), Text(other));
  const ex odd = GiNaC::mul(exvector{ex(3), GiNaC::power(-S, 3).hold(), GiNaC::sin(-S).hold()}).hold();
  const ex odd_other = GiNaC::mul(exvector{ex(3), GiNaC::power(S, 3).hold(), GiNaC::sin(S).hold()}).hold();
  EXPECT_EQ(Text(odd), Text(odd_other));
  const ex a_minus_b = GiNaC::add(exvector{a, -b}).hold(), b_minus_a = GiNaC::add(exvector{b, -a}).hold();
  EXPECT_EQ(Text(GiNaC::cos(a_minus_b).hold()), Text(GiNaC::cos(b_minus_a).hold()));
  EXPECT_EQ(Text(GiNaC::abs(a_minus_b).hold()), Text(GiNaC::abs(b_minus_a).hold()));
  EXPECT_EQ("-" + Text(GiNaC::sin(a_minus_b).hold()), Text(GiNaC::sin(b_minus_a).hold()));  // odd: the sign goes out
  // An even power drops the sign; the operands of a sum and a product print in one order.
  EXPECT_EQ(Text(GiNaC::power(-S, 2).hold()), Text(GiNaC::power(S, 2).hold()));
  EXPECT_EQ(Text(GiNaC::add(exvector{a, -b, d}).hold()), Text(GiNaC::add(exvector{d, a, -b}).hold()));
  EXPECT_EQ(Text(GiNaC::mul(exvector{d, a, b}).hold()), Text(GiNaC::mul(exvector{b, d, a}).hold()));
}

TEST(PlantText, ReadsLikeGiNaCsOwnSyntax) {
  GiNaC::symbol x("x"), y("y"), Pop("Pop");
  EXPECT_EQ(Text(-2 * x), "-2*x");
  EXPECT_EQ(Text(y / x), "x^(-1)*y");
  EXPECT_EQ(Text(GiNaC::sqrt(x)), "sqrt(x)");
  EXPECT_EQ(Text(GiNaC::pow(x, 3)), "x^3");
  EXPECT_EQ(Text(x - y), "x-y");
  EXPECT_EQ(Text(y - x), "-x+y");
  EXPECT_EQ(Text(GiNaC::numeric(1, 2) * x), "1/2*x");
  EXPECT_EQ(Text(x * (y - Pop)), "-(Pop-y)*x");
  EXPECT_EQ(Text(GiNaC::pow(x + y, -1)), "(x+y)^(-1)");
  EXPECT_EQ(Text(GiNaC::sin(x) + GiNaC::exp(-y)), "exp(-y)+sin(x)");
  EXPECT_EQ(Text(ex(-3)), "-3");
  EXPECT_EQ(Text(GiNaC::pow(x + y, GiNaC::numeric(1, 3))), "(x+y)^(1/3)");
  EXPECT_EQ(Text(GiNaC::power(GiNaC::mul(exvector{x + y, Pop}).hold(), -1).hold()), "((x+y)*Pop)^(-1)");
  EXPECT_EQ(Text(GiNaC::pow(ex(3), GiNaC::numeric(-1, 2))), "1/3*sqrt(3)");  // GiNaC rationalises it
  EXPECT_EQ(Text(GiNaC::pow(x, GiNaC::numeric(-1, 2))), "x^(-1/2)");
}

}  // namespace
}  // namespace stabilis::model
