// The spec's `certificate` section: what it accepts, and positioned refusals.
#include "stabilis/certify/certificate_spec.hpp"

#include <gtest/gtest.h>

#include "stabilis/model/error.hpp"

namespace stabilis::certify {
namespace {

model::PlantSpec Spec(const std::string& section) {
  return model::ParsePlantSpec(std::string(R"(stabilis: 1
name: c
states: [x1, x2]
inputs: [u]
dynamics: [x2, u]
operating_point: {states: [0, 0], inputs: [0]}
)") + section,
                               "c.yaml");
}

void ExpectError(const std::string& section, int line, int column, const std::string& fragment) {
  try {
    ReadCertificateSpec(Spec(section));
    ADD_FAILURE() << "no error for " << section;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().line, line) << e.what();
    EXPECT_EQ(e.where().column, column) << e.what();
    EXPECT_NE(e.message().find(fragment), std::string::npos) << e.what();
  }
}

TEST(CertificateSpec, ReadsPsiSAndTheNormForm) {
  const CertificateSpec c = ReadCertificateSpec(Spec("certificate: {psi: 0.5, S: [2, 3], eta_form: norm}\n"));
  ASSERT_TRUE(c.psi);
  EXPECT_EQ(*c.psi, 0.5);
  EXPECT_EQ(c.S(0, 0), 2);
  EXPECT_EQ(c.S(1, 1), 3);
  EXPECT_EQ(c.eta_form, EtaForm::kNorm);
  EXPECT_FALSE(ReadCertificateSpec(Spec("")).psi);
}

// `S: optimize` (issue 21): the design searches the shape; the spec's S stays I until then.
TEST(CertificateSpec, OptimizeLeavesTheShapeToTheDesign) {
  const CertificateSpec c = ReadCertificateSpec(Spec("certificate: {S: optimize}\n"));
  EXPECT_EQ(c.S_rule, CertificateSpec::SRule::kOptimize);
  EXPECT_TRUE(c.S.isIdentity());
  EXPECT_EQ(DescribeS(Spec("certificate: {S: optimize}\n"), Eigen::VectorXd::Zero(2), c),
            "S searched for the largest certified ball");
  ExpectError("certificate: {S: optimise}\n", 7, 18, "'optimize'");
}

TEST(CertificateSpec, RefusalsArePositioned) {
  ExpectError("certificate: {psi: 0}\n", 7, 20, "psi must be > 0");
  ExpectError("certificate: {S: [[1, 2], [3, 1]]}\n", 7, 18, "symmetric");
  ExpectError("certificate: {eta_form: cubic}\n", 7, 25, "must be 'norm'");
  // Documented in the paper, not implemented for a region: refused where it is written.
  ExpectError("certificate:\n  eta_form: quadratic\n", 8, 13, "componentwise bounds");
}

// `S: scaled` (issue 17): each state's scale from its bounds, else from |x*|; S = diag(1/s²).
TEST(CertificateSpec, ScaledSTakesEachStatesScale) {
  const model::PlantSpec spec = model::ParsePlantSpec(R"(stabilis: 1
name: c
states:
  - {name: T, unit: K}
  - {name: CA, unit: mol/L, bounds: [0, 0.2]}
  - {name: q}
inputs: [u]
dynamics: [u - T, -CA, -q]
operating_point: {states: [350, 0.5, -3], inputs: [350]}
certificate: {S: scaled}
)",
                                                      "c.yaml");
  CertificateSpec c = ReadCertificateSpec(spec);
  EXPECT_EQ(c.S_rule, CertificateSpec::SRule::kScaled);
  const Eigen::Vector3d x_star(350, 0.5, -3);
  const std::vector<StateScale> scales = StateScales(spec, x_star);
  EXPECT_EQ(scales[0].from, StateScale::From::kOperatingPoint);
  EXPECT_EQ(scales[0].value, 350);
  EXPECT_EQ(scales[1].from, StateScale::From::kBounds) << "bounds before the operating point";
  EXPECT_DOUBLE_EQ(scales[1].value, 0.1);
  EXPECT_EQ(scales[2].from, StateScale::From::kOperatingPoint);
  EXPECT_EQ(scales[2].value, 3);
  ResolveCertificateSpec(spec, x_star, &c);
  EXPECT_DOUBLE_EQ(c.S(0, 0), 1.0 / (350.0 * 350.0));
  EXPECT_DOUBLE_EQ(c.S(1, 1), 100.0);
  EXPECT_DOUBLE_EQ(c.S(2, 2), 1.0 / 9.0);
  EXPECT_EQ(c.S(0, 1), 0.0);
  EXPECT_EQ(DescribeS(spec, x_star, c),
            "S = diag(1/s_i^2), scaled by T 350 K (|x*|), CA 0.1 mol/L (half its bounds' width), q 3 (|x*|)");
  EXPECT_EQ(MixedScaleNote(spec, x_star, c), "") << "no note once scaled";

  // Under S = I the same scales (3500x apart) are named, largest against smallest.
  CertificateSpec identity;
  identity.S = Eigen::MatrixXd::Identity(3, 3);
  const std::string note = MixedScaleNote(spec, x_star, identity);
  EXPECT_NE(note.find("differ by 3.5e+03x (T 350 K (|x*|) against CA 0.1 mol/L (half its bounds' width))"),
            std::string::npos)
      << note;
  EXPECT_NE(note.find("dominated by the largest-scaled state, T"), std::string::npos) << note;
  // Scales within 100x of each other: nothing to say.
  EXPECT_EQ(MixedScaleNote(spec, Eigen::Vector3d(5, 0.5, -3), identity), "");
  // A state without any scale: a positioned error at S.
  try {
    ResolveCertificateSpec(spec, Eigen::Vector3d(350, 0.5, 0), &c);
    ADD_FAILURE() << "q has no scale at x* = 0";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().line, 10) << e.what();
    EXPECT_EQ(e.where().column, 18) << e.what();
    EXPECT_NE(e.message().find("state 'q' has none"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace stabilis::certify
