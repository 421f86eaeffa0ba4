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

TEST(CertificateSpec, RefusalsArePositioned) {
  ExpectError("certificate: {psi: 0}\n", 7, 20, "psi must be > 0");
  ExpectError("certificate: {S: [[1, 2], [3, 1]]}\n", 7, 18, "symmetric");
  ExpectError("certificate: {eta_form: cubic}\n", 7, 25, "must be 'norm'");
  // Documented in the paper, not implemented for a region: refused where it is written.
  ExpectError("certificate:\n  eta_form: quadratic\n", 8, 13, "componentwise bounds");
}

}  // namespace
}  // namespace stabilis::certify
