// Every kind of bad spec gets a FILE:LINE:COL error that names the problem (issue 2).
#include <gtest/gtest.h>

#include <string>

#include "stabilis/model/spec.hpp"

namespace stabilis::model {
namespace {

// A valid minimal spec; the cases below each break one thing.
const char* kGood = R"(stabilis: 1
name: tank
parameters:
  a: 2
  b: a/4
states:
  - x
inputs:
  - u
dynamics:
  x: -a*x + b*u
operating_point:
  states: [0]
  inputs: [0]
)";

struct Expected {
  int line, column;
  std::string fragment;
};

void ExpectError(const std::string& text, const Expected& expected) {
  try {
    ParsePlantSpec(text, "bad.yaml");
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, "bad.yaml");
    EXPECT_EQ(e.where().line, expected.line) << e.what();
    EXPECT_EQ(e.where().column, expected.column) << e.what();
    EXPECT_NE(e.message().find(expected.fragment), std::string::npos) << e.what();
    const std::string prefix = "bad.yaml:" + std::to_string(expected.line) + ":" +
                               std::to_string(expected.column) + ": error: ";
    EXPECT_EQ(std::string(e.what()).rfind(prefix, 0), 0u) << e.what();
  }
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(SpecErrors, GoodSpecParses) {
  const PlantSpec spec = ParsePlantSpec(kGood, "good.yaml");
  EXPECT_EQ(spec.n(), 1);
  EXPECT_EQ(spec.m(), 1);
  ASSERT_EQ(spec.parameters.size(), 2u);
  EXPECT_TRUE(spec.parameters[1].derived);
  EXPECT_EQ(spec.parameters[1].value, GiNaC::numeric(1, 2));
  EXPECT_EQ(spec.hash.size(), 64u);
}

TEST(SpecErrors, YamlSyntax) { ExpectError(Replace(kGood, "[0]\n  inputs", "[0\n  inputs"), {14, 9, "YAML syntax"}); }

TEST(SpecErrors, UnknownTopLevelKey) {
  ExpectError(Replace(kGood, "name: tank", "name: tank\nnmae: x"), {3, 1, "unknown key 'nmae'"});
}

TEST(SpecErrors, DuplicateKey) {
  ExpectError(Replace(kGood, "  b: a/4", "  b: a/4\n  a: 3"), {6, 3, "duplicate key 'a'"});
}

TEST(SpecErrors, DuplicateNameAcrossSections) {
  ExpectError(Replace(kGood, "  - u\n", "  - x\n"), {9, 5, "duplicate name 'x'"});
}

TEST(SpecErrors, ExpressionDoesNotParse) {
  ExpectError(Replace(kGood, "-a*x + b*u", "-a*x + * b*u"), {11, 13, "unexpected '*'"});
}

TEST(SpecErrors, UndeclaredSymbol) {
  ExpectError(Replace(kGood, "-a*x + b*u", "-a*x + c*u"), {11, 13, "undeclared name 'c'"});
}

TEST(SpecErrors, UndeclaredSymbolInQuotedExpression) {
  ExpectError(Replace(kGood, "-a*x + b*u", "\"-a*x + c*u\""), {11, 14, "undeclared name 'c'"});
}

TEST(SpecErrors, UnknownFunction) {
  ExpectError(Replace(kGood, "-a*x + b*u", "-a*sinh(x) + b*u"), {11, 9, "unknown function 'sinh'"});
}

TEST(SpecErrors, MissingDynamicsEntry) {
  ExpectError(Replace(Replace(kGood, "  - x\n", "  - x\n  - y\n"), "[0]\n  inputs", "[0, 0]\n  inputs"),
              {12, 3, "no dynamics for state 'y'"});
}

TEST(SpecErrors, DynamicsForUnknownState) {
  ExpectError(Replace(kGood, "  x: -a*x + b*u", "  x: -a*x + b*u\n  z: 1"),
              {12, 3, "'z', which is not a declared state"});
}

TEST(SpecErrors, NonFiniteParameter) {
  ExpectError(Replace(kGood, "a: 2", "a: .nan"), {4, 6, "must be finite"});
  ExpectError(Replace(kGood, "a: 2", "a: .inf"), {4, 6, "must be finite"});
}

TEST(SpecErrors, NonNumericParameter) {
  ExpectError(Replace(kGood, "a: 2", "a: [1, 2]"), {4, 6, "must be a number or an expression"});
  ExpectError(Replace(kGood, "a: 2", "a: fast"), {4, 6, "undeclared name 'fast'"});
}

TEST(SpecErrors, ParameterUsingAState) {
  ExpectError(Replace(kGood, "b: a/4", "b: x/4"), {5, 6, "may use only parameters"});
}

TEST(SpecErrors, ParameterDividingByZero) {
  ExpectError(Replace(kGood, "b: a/4", "b: a/(a-2)"), {5, 6, "parameter 'b'"});
}

TEST(SpecErrors, CyclicDerivedParameters) {
  ExpectError(Replace(kGood, "  a: 2\n  b: a/4", "  a: 2*c\n  b: a/4\n  c: b+1"),
              {4, 6, "cyclic definition of parameters: a -> c -> b -> a"});
}

TEST(SpecErrors, WrongVectorLength) {
  ExpectError(Replace(kGood, "inputs: [0]", "inputs: [0, 1]"), {14, 11, "has 2 entries, expected 1"});
}

TEST(SpecErrors, WrongDynamicsLength) {
  ExpectError(Replace(kGood, "dynamics:\n  x: -a*x + b*u", "dynamics: [x, u]"), {10, 11, "dynamics has 2 entries"});
}

TEST(SpecErrors, MissingSection) {
  ExpectError(Replace(kGood, "inputs:\n  - u\n", ""), {1, 1, "missing required section 'inputs'"});
}

TEST(SpecErrors, WrongVersion) { ExpectError(Replace(kGood, "stabilis: 1", "stabilis: 2"), {1, 11, "unsupported spec format version '2'"}); }

TEST(SpecErrors, OutputUsingAnInput) {
  ExpectError(Replace(kGood, "operating_point:", "outputs:\n  y: x + u\noperating_point:"),
              {13, 10, "may not use the input 'u'"});
}

TEST(SpecErrors, ReservedName) { ExpectError(Replace(kGood, "  - u\n", "  - pi\n"), {9, 5, "'pi' is reserved"}); }

TEST(SpecErrors, DeclaredEquilibriumIsABool) {
  EXPECT_TRUE(ParsePlantSpec(kGood, "good.yaml").operating_point.declared_equilibrium);
  const std::string declared = std::string(kGood) + "  equilibrium: false\n";
  EXPECT_FALSE(ParsePlantSpec(declared, "good.yaml").operating_point.declared_equilibrium);
  ExpectError(std::string(kGood) + "  equilibrium: maybe\n", {15, 16, "equilibrium must be true or false, found 'maybe'"});
  ExpectError(std::string(kGood) + "  equilibrium: [false]\n", {15, 16, "must be true or false, found a list"});
}

TEST(SpecErrors, ATrimCannotDeclareANonEquilibrium) {
  ExpectError(Replace(kGood, "  states: [0]\n  inputs: [0]\n", "  trim: {states: {x: 1}}\n  equilibrium: false\n"),
              {14, 16, "a trim solves f(x*, u*) = 0"});
}

// Issue #17: `time_unit:` is optional text (default "s"); a number or empty text is a mistake.
TEST(SpecErrors, TimeUnitIsNonEmptyText) {
  EXPECT_EQ(ParsePlantSpec(kGood, "good.yaml").time_unit, "s");
  EXPECT_EQ(ParsePlantSpec(Replace(kGood, "name: tank\n", "name: tank\ntime_unit: min\n"), "good.yaml").time_unit, "min");
  EXPECT_EQ(ParsePlantSpec(Replace(kGood, "name: tank\n", "name: tank\ntime_unit: \"3\"\n"), "good.yaml").time_unit, "3")
      << "quoted, it is text";
  ExpectError(Replace(kGood, "name: tank\n", "name: tank\ntime_unit: 3\n"), {3, 12, "found the number 3"});
  ExpectError(Replace(kGood, "name: tank\n", "name: tank\ntime_unit: \"\"\n"), {3, 12, "found empty text"});
  ExpectError(Replace(kGood, "name: tank\n", "name: tank\ntime_unit:\n"), {3, 1, "found nothing"});
  ExpectError(Replace(kGood, "name: tank\n", "name: tank\ntime_unit: [min]\n"), {3, 12, "found a list"});
}

TEST(SpecErrors, UnreadableFile) {
  try {
    ReadPlantSpec("/nonexistent/spec.yaml");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/spec.yaml: error: cannot read"), std::string::npos);
  }
}

}  // namespace
}  // namespace stabilis::model
