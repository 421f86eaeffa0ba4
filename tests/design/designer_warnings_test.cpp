// Tests of the designer's handling of pole placement results: warning data for an unstable
// requested spectrum and for the Schur-method fallback (Jordan structure), and that a gain
// that is not finite never leaves DesignController.
#include <gtest/gtest.h>

#include <complex>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "stabilis/design/controller_spec.hpp"
#include "stabilis/design/designer.hpp"

namespace stabilis::design::designer_warnings_test {
namespace {

using Cx = std::complex<double>;

Eigen::VectorXcd Spectrum3(Cx a, Cx b, Cx c) {
  Eigen::VectorXcd p(3);
  p << a, b, c;
  return p;
}

TEST(DesignerWarningsTest, UnstableRequestAndSchurFallbackAreWarned) {
  std::mt19937 rng(3);
  std::normal_distribution<double> normal;
  const Eigen::MatrixXd A = Eigen::MatrixXd::NullaryExpr(3, 3, [&] { return normal(rng); });
  const Eigen::MatrixXd B = Eigen::MatrixXd::NullaryExpr(3, 1, [&] { return normal(rng); });
  ControllerSpec spec;
  spec.structure = StructureKind::kFull;
  spec.mode = DesignMode::kEigenvalues;
  spec.eigenvalues = Spectrum3(-1, -1, 0.5);
  const Design d = DesignController(spec, A, B);
  ASSERT_TRUE(d.placement.has_value());
  EXPECT_TRUE(d.K.allFinite());
  ASSERT_EQ(d.unstable_requested_poles.size(), 1u);
  const std::vector<std::string> warnings = DesignWarnings(d);
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_NE(warnings[0].find("unstable"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("0.5"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[1].find("Schur"), std::string::npos) << warnings[1];
  EXPECT_NE(warnings[1].find("1 Jordan block of size 2"), std::string::npos) << warnings[1];
  // `stabilis place` words a bare placement's warnings the same way.
  EXPECT_EQ(PlacementWarnings(*d.placement), warnings);
  spec.eigenvalues = Spectrum3(-1, -2, -3);
  const Design stable = DesignController(spec, A, B);
  EXPECT_TRUE(DesignWarnings(stable).empty());
  EXPECT_TRUE(PlacementWarnings(*stable.placement).empty());
}

// A structured placement's messages (the design's and design.json's structured_placement.message)
// name the structure in the spec's names, not by index ("mask u1 <- x1,x2").
TEST(DesignerWarningsTest, AStructuredPlacementNamesItsStructure) {
  ControllerSpec spec;
  spec.structure = StructureKind::kMask;
  spec.mask = GainMask::Constant(1, 2, true);
  spec.mode = DesignMode::kEigenvalues;
  spec.eigenvalues = Eigen::Vector2cd(Cx(-1, 0), Cx(-2, 0));
  Eigen::MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  spec.mask(0, 0) = false;  // only the velocity: -1, -2 are not reachable, the message says so
  DesignOptions options;
  options.state_names = {"position", "velocity"};
  options.input_names = {"force"};
  const Design d = DesignController(spec, A, B, options);
  ASSERT_TRUE(d.structured.has_value());
  for (const std::string& message : {d.message, d.structured->message}) {
    EXPECT_NE(message.find("the structure (force feeds back velocity)"), std::string::npos) << message;
    EXPECT_EQ(message.find("u1 <-"), std::string::npos) << message;
  }
}

TEST(DesignerWarningsTest, NonFiniteGainIsAnErrorNamingTheStage) {
  ControllerSpec spec;
  spec.structure = StructureKind::kFull;
  spec.mode = DesignMode::kGains;
  spec.gains = Eigen::MatrixXd::Constant(1, 2, std::numeric_limits<double>::quiet_NaN());
  Eigen::MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  try {
    DesignController(spec, A, B);
    FAIL() << "a NaN gain must not pass";
  } catch (const InputError& e) {
    EXPECT_NE(e.message().find("given gains: the gain K has a non-finite entry"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace stabilis::design::designer_warnings_test
