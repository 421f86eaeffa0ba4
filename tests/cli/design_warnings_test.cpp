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

// Two decoupled first-order lags at very different scales (T ≈ 350 K beside C_A ≈ 0.5 mol/L, as
// in a CSTR) under diagonal gains, so A_C is diagonal; S given by `certificate_S`.
std::string MixedScales(const std::string& certificate_S, const std::string& ca_bounds = "") {
  return "stabilis: 1\nname: mixed_scales\nstates:\n  - {name: T, unit: K}\n  - {name: CA, unit: mol/L" +
         ca_bounds + "}\ninputs: [Tc, q]\ndynamics:\n  T: -(T - 350) + (Tc - 300)\n  CA: -2*(CA - 0.5) + (q - 1)\n"
         "operating_point: {states: [350, 0.5], inputs: [300, 1]}\nuncertainty: {input: [0.01, 0.01]}\n"
         "controller:\n  structure: {Tc: [T], q: [CA]}\n  gains: {Tc: {T: 1}, q: {CA: 2}}\ncertificate:\n  S: " + certificate_S + "\n";
}

// Issue #17: with S = I, states whose scales differ by 100× or more get a warning that the
// certificate's shape is dominated by the largest-scaled one; `certificate.S: scaled` makes S the
// identity in each state's own scale, is recorded, and still verifies.
TEST(DesignWarnings, MixedScalesUnderTheIdentityAreNamedAndScaledSIsOffered) {
  RunResult verify;
  const DesignRun identity = RunOnSpec("design", MixedScales("identity"), &verify);
  ASSERT_EQ(identity.run.exit_code, 0) << identity.run.out << identity.run.err;
  EXPECT_NE(identity.run.err.find("warning: the states' scales differ by 700x (T 350 K (|x*|) against CA 0.5 mol/L "
                                  "(|x*|)): with S = I the certificate's shape"),
            std::string::npos)
      << identity.run.err;
  EXPECT_NE(identity.run.err.find("certificate.S: scaled"), std::string::npos) << identity.run.err;
  EXPECT_EQ(identity.design["certificate"]["S_rule"], "S = I");
  EXPECT_NE(identity.run.out.find("  shape: S = I\n"), std::string::npos) << identity.run.out;

  const DesignRun scaled = RunOnSpec("design", MixedScales("scaled", ", bounds: [0, 2]"), &verify);
  ASSERT_EQ(scaled.run.exit_code, 0) << scaled.run.out << scaled.run.err;
  EXPECT_EQ(scaled.run.err.find("scales differ"), std::string::npos) << scaled.run.err;
  const nlohmann::json& S = scaled.design["certificate"]["S"];
  EXPECT_DOUBLE_EQ(S[0][0].get<double>(), 1.0 / (350.0 * 350.0)) << "T by |x*|";
  EXPECT_DOUBLE_EQ(S[1][1].get<double>(), 1.0) << "CA by half its bounds' width, 1";
  EXPECT_EQ(S[0][1].get<double>(), 0.0);
  EXPECT_EQ(scaled.design["certificate"]["S_rule"],
            "S = diag(1/s_i^2), scaled by T 350 K (|x*|), CA 1 mol/L (half its bounds' width)");
  EXPECT_EQ(scaled.design["certificate"]["certified"], true) << scaled.design["certificate"]["message"];
  EXPECT_EQ(verify.exit_code, 0) << verify.out << verify.err;
  EXPECT_NE(verify.out.find("VERIFIED"), std::string::npos) << verify.out;
  // The shape follows the scales: R_TT/R_CACA is about 1/350² of what it is under S = I, so that
  // the region {eᵀRe ≤ c} reaches 350 times farther along T than along CA (in their own units).
  const auto ratio = [](const nlohmann::json& d) {
    return d["certificate"]["R"][0][0].get<double>() / d["certificate"]["R"][1][1].get<double>();
  };
  EXPECT_NEAR(ratio(scaled.design) / ratio(identity.design), 1.0 / (350.0 * 350.0), 0.05 / (350.0 * 350.0));
}

TEST(DesignWarnings, ScaledSWithoutAScaleIsAPositionedError) {
  std::string spec = MixedScales("scaled");
  spec.replace(spec.find("states: [350, 0.5]"), 18, "states: [350, 0]");
  spec.replace(spec.find("CA: -2*(CA - 0.5)"), 17, "CA: -2*(CA - 0)");
  const DesignRun r = Design(spec);
  EXPECT_EQ(r.run.exit_code, 2) << r.run.out << r.run.err;
  EXPECT_NE(r.run.err.find(":16:6: error: S: scaled needs a scale for every state, and state 'CA' has none"),
            std::string::npos)
      << r.run.err;
  EXPECT_TRUE(r.design.is_null()) << "nothing written";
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
