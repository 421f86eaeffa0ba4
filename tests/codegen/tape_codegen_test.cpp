// Generated straight-line C++ (model/tape_codegen.hpp) against Tape::Evaluate: bit for bit on
// random points, for the homotopy problems' A/B/H tapes, the manipulator's f and Jacobians,
// and a tape that uses every operation. The generated header is written at build time by
// generate_codegen_fixtures (tests/CMakeLists.txt) and compiled into this test.
#include "stabilis/model/tape_codegen.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <random>
#include <stdexcept>

#include "codegen/codegen_fixtures.hpp"
#include "codegen_fixtures_generated.hpp"

namespace stabilis::codegen_testing {
namespace {

using GeneratedFunction = void (*)(const double*, double*) noexcept;

const std::map<std::string, GeneratedFunction>& Generated() {
  static const std::map<std::string, GeneratedFunction> table = {
      {"fold_scalar_homotopy", &codegen_fixtures::fold_scalar_homotopy},
      {"mimo_example_homotopy", &codegen_fixtures::mimo_example_homotopy},
      {"induction_motor_homotopy", &codegen_fixtures::induction_motor_homotopy},
      {"manipulator_f", &codegen_fixtures::manipulator_f},
      {"functions", &codegen_fixtures::functions},
  };
  return table;
}

bool SameBits(double a, double b) {
  if (std::isnan(a) && std::isnan(b)) return true;
  return std::memcmp(&a, &b, sizeof(double)) == 0;
}

TEST(TapeCodegen, GeneratedFunctionsAreBitIdenticalToEvaluate) {
  std::mt19937_64 rng(20261212);
  const auto tapes = BuildFixtureTapes(STABILIS_SOURCE_DIR);
  ASSERT_EQ(tapes.size(), Generated().size());
  for (auto t : tapes) {
    SCOPED_TRACE(t.name);
    const GeneratedFunction generated = Generated().at(t.name);
    const std::size_t n = t.tape.num_inputs(), p = t.tape.num_outputs();
    std::vector<double> in(n), expected(p), actual(p);
    long finite = 0, compared = 0;
    for (int point = 0; point < 2000; ++point) {
      for (std::size_t i = 0; i < n; ++i) {
        in[i] = std::uniform_real_distribution<double>(t.lo[i], t.hi[i])(rng);
      }
      t.tape.Evaluate(in.data(), expected.data());
      std::fill(actual.begin(), actual.end(), -12345.0);
      generated(in.data(), actual.data());
      for (std::size_t j = 0; j < p; ++j) {
        ASSERT_TRUE(SameBits(expected[j], actual[j]))
            << "output " << j << " at point " << point << ": tape " << expected[j] << ", generated "
            << actual[j];
        ++compared;
        if (std::isfinite(expected[j])) ++finite;
      }
    }
    EXPECT_GT(finite, compared / 2);  // the points exercise real values, not just NaNs
  }
}

TEST(TapeCodegen, GeneratedCodeHasOneLinePerInstruction) {
  for (const auto& t : BuildFixtureTapes(STABILIS_SOURCE_DIR)) {
    const std::string code = model::GenerateTapeFunction(t.tape, "f");
    std::size_t lines = 0;
    for (std::size_t at = 0; (at = code.find("const double r", at)) != std::string::npos; ++at) {
      ++lines;
    }
    EXPECT_GE(lines, t.tape.num_instructions()) << t.name;
    EXPECT_LE(lines, t.tape.num_instructions() + t.tape.num_inputs()) << t.name;
  }
}

TEST(TapeCodegen, LiteralsRoundTrip) {
  for (double v : {0.1, -0.0, 1.0 / 3.0, 2.0, -1e300, 5e-324, 123456789012345678.0}) {
    const std::string text = model::CppDoubleLiteral(v);
    std::string digits = text;
    if (digits.front() == '(') digits = digits.substr(1, digits.size() - 2);
    const double back = std::strtod(digits.c_str(), nullptr);
    EXPECT_TRUE(SameBits(v, back)) << text;
    EXPECT_NE(text.find_first_of(".e"), std::string::npos) << text;  // a double literal
  }
  EXPECT_EQ(model::CppDoubleLiteral(-0.0), "(-0.0)");
  EXPECT_EQ(model::CppDoubleLiteral(2.0), "2.0");
}

TEST(TapeCodegen, RejectsNamesThatAreNotIdentifiers) {
  const model::Tape empty;
  EXPECT_THROW(model::GenerateTapeFunction(empty, "2f"), std::invalid_argument);
  EXPECT_THROW(model::GenerateTapeFunction(empty, "a-b"), std::invalid_argument);
  EXPECT_NO_THROW(model::GenerateTapeFunction(empty, "_ok1"));
}

}  // namespace
}  // namespace stabilis::codegen_testing
