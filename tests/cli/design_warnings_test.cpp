// What `design` warns about, on stderr and in design.json's `warnings` (pipeline::
// DesignStageWarnings): a repeated pole that needs a non-diagonalisable closed loop (placed by
// the Schur method, its Jordan structure named), an unstable requested spectrum, an operating
// point that is not an equilibrium (declared or not) and a trim that is not unique; a plain design
// warns about nothing.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_test_util.hpp"

namespace stabilis::testing {
namespace {

// A double integrator ẋ1 = x2, ẋ2 = u (one input: a double pole needs one 2×2 Jordan block).
std::string DoubleIntegrator(const std::string& eigenvalues, const std::string& op = "{states: [0, 0], inputs: [0]}") {
  return "stabilis: 1\nname: double_integrator\nstates: [x1, x2]\ninputs: [u]\ndynamics:\n  x1: x2\n  x2: u\n"
         "operating_point: " + op + "\ncontroller:\n  eigenvalues: " + eigenvalues + "\n";
}

struct DesignRun {
  RunResult run;
  nlohmann::json design;
};

// `stabilis COMMAND spec -o out` on spec_text (`verify`: then `verify out/design.json`, its
// result in `verify`).
DesignRun RunOnSpec(const std::string& command, const std::string& spec_text, RunResult* verify = nullptr) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("stabilis_design_warnings_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string spec = (dir / "spec.yaml").string();
  std::FILE* f = std::fopen(spec.c_str(), "w");
  std::fputs(spec_text.c_str(), f);
  std::fclose(f);
  DesignRun r;
  r.run = RunStabilis(command + " " + spec + " -o " + (dir / "out").string());
  const std::string text = Slurp((dir / "out" / "design.json").string());
  if (!text.empty()) r.design = nlohmann::json::parse(text);
  if (verify) *verify = RunStabilis("verify " + (dir / "out" / "design.json").string() + " --spec " + spec);
  std::filesystem::remove_all(dir);
  return r;
}

DesignRun Design(const std::string& spec_text) { return RunOnSpec("design", spec_text); }

TEST(DesignWarnings, ADoublePoleOnOneInputIsPlacedAsAJordanBlockAndSaidSo) {
  const DesignRun r = Design(DoubleIntegrator("[-1, -1]"));
  EXPECT_EQ(r.run.exit_code, 0) << r.run.out << r.run.err;
  ASSERT_TRUE(r.design.is_object()) << r.run.err;
  const auto& placement = r.design["controller"]["placement"];
  EXPECT_EQ(placement["path"], "schur");
  EXPECT_EQ(placement["defective"], true);
  EXPECT_EQ(placement["eigenvector_condition"], "inf");
  ASSERT_EQ(placement["repeated_poles"].size(), 1u);
  EXPECT_EQ(placement["repeated_poles"][0]["jordan_block_sizes"], nlohmann::json::array({2}));
  // K = [1 2] makes s² + 2s + 1 = (s + 1)².
  EXPECT_NEAR(r.design["controller"]["K"][0][0].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(r.design["controller"]["K"][0][1].get<double>(), 2.0, 1e-12);
  ASSERT_TRUE(r.design.contains("warnings"));
  EXPECT_NE(r.run.err.find("warning: pole placement used the Schur method"), std::string::npos) << r.run.err;
  EXPECT_NE(r.run.err.find("Jordan block"), std::string::npos) << r.run.err;
}

TEST(DesignWarnings, AnUnstableRequestedSpectrumIsNamed) {
  const DesignRun r = Design(DoubleIntegrator("[40, 50]"));
  EXPECT_EQ(r.run.exit_code, 1) << "no certificate for an unstable closed loop\n" << r.run.err;
  EXPECT_NE(r.run.err.find("warning: requested spectrum is unstable (Re >= 0): 40, 50"), std::string::npos) << r.run.err;
  ASSERT_TRUE(r.design.contains("warnings")) << r.design.dump(1);
}

TEST(DesignWarnings, ANonEquilibriumIsNamedAndAPlainDesignWarnsAboutNothing) {
  const DesignRun off = Design(DoubleIntegrator("[-1, -2]", "{states: [0, 0.5], inputs: [0]}"));
  EXPECT_NE(off.run.err.find("warning: the operating point is not an equilibrium: ||f(x*, u*)|| = 0.5"),
            std::string::npos)
      << off.run.err;
  const DesignRun plain = Design(DoubleIntegrator("[-1, -2]"));
  EXPECT_EQ(plain.run.exit_code, 0) << plain.run.err;
  EXPECT_EQ(plain.run.err.find("warning"), std::string::npos) << plain.run.err;
  EXPECT_FALSE(plain.design.contains("warnings"));
  EXPECT_EQ(plain.design["controller"]["placement"]["path"], "eigenvectors");
}

TEST(DesignWarnings, ADeclaredNonEquilibriumIsSaidToBeDeclared) {
  const DesignRun r = Design(DoubleIntegrator("[-1, -2]", "{states: [0, 0.5], inputs: [0], equilibrium: false}"));
  EXPECT_NE(r.run.err.find("warning: the operating point is declared a non-equilibrium (operating_point.equilibrium: "
                           "false): ||f(x*, u*)|| = 0.5; the certificate's remainder delta must cover f(x*, u*)"),
            std::string::npos)
      << r.run.err;
  EXPECT_EQ(r.run.err.find("is not an equilibrium"), std::string::npos) << "one line, not two\n" << r.run.err;
  ASSERT_TRUE(r.design.contains("warnings")) << r.run.err;
  ASSERT_EQ(r.design["warnings"].size(), 1u) << r.design["warnings"].dump();
  EXPECT_NE(r.design["warnings"][0].get<std::string>().find("declared"), std::string::npos);
}

TEST(DesignWarnings, AnUnderdeterminedTrimIsSaidToBeNotUnique) {
  // Nothing held: ẋ1 = x2, ẋ2 = u vanish for every x1, so the trim's point is one of a line.
  const DesignRun r = Design(DoubleIntegrator("[-1, -2]", "{trim: {guess: {x1: 0.25}}}"));
  EXPECT_EQ(r.run.exit_code, 0) << r.run.err;
  EXPECT_NE(r.run.err.find("warning: the operating point is not unique: trim solved 2 equations for 3 free unknowns "
                           "(x1, x2, u), whose Jacobian has rank 2"),
            std::string::npos)
      << r.run.err;
  EXPECT_NE(r.run.err.find("family with 1 free direction;"), std::string::npos) << r.run.err;
  ASSERT_TRUE(r.design.contains("warnings")) << r.run.err;
}

TEST(TuneCommand, NoAdmissiblePsiWritesADesignWithoutACertificate) {
  RunResult verify;
  const DesignRun r = RunOnSpec("tune --param psi", DoubleIntegrator("[40, 50]"), &verify);
  EXPECT_EQ(r.run.exit_code, 1) << r.run.out << r.run.err;
  ASSERT_TRUE(r.design.is_object()) << r.run.err;
  EXPECT_FALSE(r.design.contains("certificate")) << "not a numerical_failure with psi = 0 and an empty R";
  EXPECT_EQ(r.design["tuning"]["ok"], false);
  EXPECT_NE(r.design["tuning"]["message"].get<std::string>().find("psi_max"), std::string::npos);
  EXPECT_NE(r.run.out.find("certificate: none (no admissible psi)"), std::string::npos) << r.run.out;
  EXPECT_EQ(verify.exit_code, 1) << verify.out << verify.err;
  EXPECT_NE(verify.out.find("NOT CERTIFIED"), std::string::npos) << verify.out;
}

}  // namespace
}  // namespace stabilis::testing
