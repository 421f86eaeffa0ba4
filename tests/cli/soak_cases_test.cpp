// Specs the nonlinear soak (tools/soak) found, kept as regressions: each once made `design` and
// `verify` disagree, or made verify answer wrongly for a document that claims nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli/cli_test_util.hpp"

namespace stabilis::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class SoakCases : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("stabilis_soak_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  static std::string Spec(const std::string& name) {
    return std::string(STABILIS_SOURCE_DIR) + "/tests/cli/specs/soak_" + name + ".yaml";
  }
  // Designs `name`, checks the design's exit code, and returns verify's verdicts over `runs`
  // processes (GiNaC's term order changes with the addresses a process gets).
  std::vector<std::string> DesignAndVerify(const std::string& name, int design_exit, int runs = 3) {
    const RunResult d = RunStabilis("design " + Spec(name) + " -o " + dir_.string());
    EXPECT_EQ(d.exit_code, design_exit) << d.out << d.err;
    std::vector<std::string> verdicts;
    for (int k = 0; k < runs; ++k) {
      const RunResult v = RunStabilis("verify --json --spec " + Spec(name) + " " + (dir_ / "design.json").string());
      EXPECT_NE(v.exit_code, 2) << v.err;
      verdicts.push_back(json::parse(v.out, nullptr, false).value("verdict", std::string("(no JSON)")));
    }
    return verdicts;
  }

  fs::path dir_;
};

// An exact 0 residual (0.03 cos 0 cancelled by a parameter) once came out as a ball around 0 in
// some processes, which the residual check called a refutation: 0 times a finite ball is 0, and a
// ball that straddles the tolerance is "not proven", never "refuted".
TEST_F(SoakCases, AnExactZeroResidualIsSeenInEveryProcess) {
  for (const std::string& v : DesignAndVerify("residual_order", 0)) EXPECT_EQ(v, "VERIFIED");
}

// delta_bar = max(designer's, verifier's enclosure) once depended on the verifier's last bits,
// which moved from process to process.
TEST_F(SoakCases, AClaimedDeltaBarVerifiesInEveryProcess) {
  for (const std::string& v : DesignAndVerify("delta_bar_margin", 0)) EXPECT_EQ(v, "VERIFIED");
}

// psi beyond psi_max: status no_solution and no R; verify read it as bad input (exit 2).
TEST_F(SoakCases, NoSolutionIsNotCertifiedNotBadInput) {
  for (const std::string& v : DesignAndVerify("no_solution_unreadable", 1, 1)) EXPECT_EQ(v, "NOT CERTIFIED");
}

// No region, and kappa(R) ~ 3e8: the linear numbers of a design that claims no region must still
// be true (the design backs off its margins for them too).
TEST_F(SoakCases, NoRegionStoresLinearNumbersThatHold) {
  for (const std::string& v : DesignAndVerify("no_region_false_phi", 1, 1)) EXPECT_EQ(v, "NOT CERTIFIED");
}

// The robust soak (parameter ranges): when -(A_C(p)'R + R A_C(p) + psi R) is not positive definite
// at a vertex of the box, design writes no_region (certified false) and keeps the nominal phi,
// while verify read every stored number over the box and refuted the honest document. Such a
// document claims nothing over the box: its linear numbers are the nominal plant's, and the
// verdict is NOT CERTIFIED.
TEST_F(SoakCases, ARobustNoRegionDocumentIsNotRefuted) {
  for (const std::string& v : DesignAndVerify("robust_nominal_phi", 1, 1)) EXPECT_EQ(v, "NOT CERTIFIED");
}

}  // namespace
}  // namespace stabilis::testing
