// Parameter ranges (issue 23): `range: [lo, hi]` and `tolerance: P%` on base parameters, their
// errors with positions, and derived parameters inheriting the ranges exactly.
#include <gtest/gtest.h>

#include <string>

#include "stabilis/model/spec.hpp"

namespace stabilis::model {
namespace {

std::string RangeSpec(const std::string& parameters) {
  return "stabilis: 1\nname: tank\nparameters:\n" + parameters +
         "states:\n  - x\ninputs:\n  - u\ndynamics:\n  x: -a*x + b*u\noperating_point:\n  states: [0]\n"
         "  inputs: [0]\n";
}

void ExpectRangeError(const std::string& text, int line, int column, const std::string& fragment) {
  try {
    ParsePlantSpec(text, "bad.yaml");
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().line, line) << e.what();
    EXPECT_EQ(e.where().column, column) << e.what();
    EXPECT_NE(e.message().find(fragment), std::string::npos) << e.what();
  }
}

TEST(ParameterRange, RangeAndToleranceAreReadExactly) {
  const PlantSpec spec = ParsePlantSpec(RangeSpec("  a: {value: 2, range: [1.9, 2.25]}\n  b: {value: 0.5, tolerance: 10%}\n"),
                                        "good.yaml");
  ASSERT_TRUE(spec.parameters[0].range);
  EXPECT_EQ(spec.parameters[0].range->lower, GiNaC::numeric(19, 10));
  EXPECT_EQ(spec.parameters[0].range->upper, GiNaC::numeric(9, 4));
  EXPECT_EQ(spec.parameters[0].range->where.line, 4);
  ASSERT_TRUE(spec.parameters[1].range);
  EXPECT_EQ(spec.parameters[1].range->lower, GiNaC::numeric(9, 20));
  EXPECT_EQ(spec.parameters[1].range->upper, GiNaC::numeric(11, 20));
  EXPECT_EQ(spec.parameters[1].range->given, "tolerance 10%");
  EXPECT_EQ(spec.UncertainParameters(), (std::vector<size_t>{0, 1}));
}

TEST(ParameterRange, ToleranceOfANegativeValueIsSymmetric) {
  const PlantSpec spec = ParsePlantSpec(RangeSpec("  a: {value: -4, tolerance: 2.5%}\n  b: 1\n"), "good.yaml");
  EXPECT_EQ(spec.parameters[0].range->lower, GiNaC::numeric(-41, 10));
  EXPECT_EQ(spec.parameters[0].range->upper, GiNaC::numeric(-39, 10));
}

TEST(ParameterRange, DerivedParametersKeepTheirDependenceOnUncertainOnes) {
  const PlantSpec spec = ParsePlantSpec(RangeSpec("  c: 3\n  a: {value: 2, tolerance: 5%}\n  d: a*c\n  b: d/4 + c\n"),
                                        "good.yaml");
  EXPECT_EQ(spec.UncertainParameters(), (std::vector<size_t>{1}));
  const GiNaC::exmap sub = spec.UncertainSubstitution();
  const GiNaC::symbol& a = spec.parameters[1].symbol;
  const GiNaC::symbol& b = spec.parameters[3].symbol;
  EXPECT_EQ(sub.count(a), 0u);  // stays a symbol
  const GiNaC::ex b_of_a = b.subs(sub);
  EXPECT_TRUE((b_of_a - (GiNaC::ex(3) * a / 4 + 3)).expand().is_zero()) << b_of_a;
  // At the nominal value it is the nominal b.
  EXPECT_EQ(b_of_a.subs(a == 2), spec.parameters[3].value);
  // Without ranges the substitution is the nominal one.
  const PlantSpec plain = ParsePlantSpec(RangeSpec("  a: 2\n  b: a/4\n"), "good.yaml");
  EXPECT_TRUE(plain.UncertainParameters().empty());
  const GiNaC::exmap all = plain.UncertainSubstitution();
  EXPECT_EQ(plain.parameters[1].symbol.subs(all), GiNaC::numeric(1, 2));
}

TEST(ParameterRange, BadRangesArePositioned) {
  ExpectRangeError(RangeSpec("  a: {value: 2, range: [2.5, 3]}\n  b: 1\n"), 4, 24, "does not contain its value 2");
  ExpectRangeError(RangeSpec("  a: {value: 2, range: [3, 1]}\n  b: 1\n"), 4, 24, "empty or a single point");
  ExpectRangeError(RangeSpec("  a: {value: 2, range: [2, 2]}\n  b: 1\n"), 4, 24, "empty or a single point");
  ExpectRangeError(RangeSpec("  a: {value: 2, range: [1, 2, 3]}\n  b: 1\n"), 4, 24, "must be [lower, upper]");
  ExpectRangeError(RangeSpec("  a: {value: 2, range: [1, b]}\n  b: 1\n"), 4, 28, "must be numbers, not 'b'");
  ExpectRangeError(RangeSpec("  a: 2\n  b: {value: a/4, tolerance: 5%}\n"), 5, 30, "is derived");
  ExpectRangeError(RangeSpec("  a: {value: 2, tolerance: 0.05}\n  b: 1\n"), 4, 28, "must be a percentage");
  ExpectRangeError(RangeSpec("  a: {value: 2, tolerance: 0%}\n  b: 1\n"), 4, 28, "above 0% and below 100%");
  ExpectRangeError(RangeSpec("  a: {value: 0, tolerance: 5%}\n  b: 1\n"), 4, 28, "a tolerance of its value 0");
  ExpectRangeError(RangeSpec("  a: {value: 2, tolerance: 5%, range: [1, 3]}\n  b: 1\n"), 4, 28, "both 'range' and 'tolerance'");
  ExpectRangeError(RangeSpec("  a: {value: 2, tolerence: 5%}\n  b: 1\n"), 4, 17, "unknown key 'tolerence'");
}

}  // namespace
}  // namespace stabilis::model
