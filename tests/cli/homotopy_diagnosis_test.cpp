// Issue #17, "Homotopy diagnosis", through the CLI: a target in the singular set of the decoupling
// matrix at every equilibrium (the ball and beam, A = 2 B r theta_dot, and theta' = theta_dot) is
// said up front by check (exit 1, with the singular values and the reason, and in --json), by
// simulate and at the top of the report; an operating point that is singular alone (the MIMO
// example's x2 = 0) is a WARNING with exit 0, since its runs rest elsewhere on y = y_ref; regular
// targets (the fold, the induction motor) get no warning; the outer-loop certificate's verdict
// line says it covers the zeta dynamics only, and runs that failed are listed before it.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "cli/cli_test_util.hpp"

namespace stabilis::testing {
namespace {

using nlohmann::json;

std::string BallBeam() {
  return std::string(STABILIS_SOURCE_DIR) + "/tests/cli/specs/ball_beam_homotopy.yaml";
}

constexpr const char* kSingularWarning =
    "WARNING: the target lies in the singular set of the decoupling matrix A(x), and so does every "
    "equilibrium of the plant: no controller of the homotopy family can come to rest at y = y_ref";
constexpr const char* kScope = "it covers the ζ dynamics only";

// No internal function or type names in what a user reads.
void ExpectNoInternalNames(const std::string& text) {
  for (const char* name : {"DiagnoseTarget", "LoadHomotopyProblem", "TargetDiagnosis",
                           "OuterLoopCertificate", "kSingular", "x1", "u1"}) {
    EXPECT_EQ(text.find(name), std::string::npos) << name << " in:\n" << text;
  }
}

TEST(HomotopyDiagnosis, CheckSaysTheBallAndBeamTargetIsSingularWithItsNumbers) {
  const RunResult r = RunStabilis("check " + BallBeam());
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;  // controllable, yet a negative verdict
  EXPECT_NE(r.out.find("verdict: controllable"), std::string::npos) << r.out;
  const size_t warning = r.out.find(kSingularWarning);
  ASSERT_NE(warning, std::string::npos) << r.out;
  EXPECT_LT(warning, r.out.find("linearization ("))
      << "the diagnosis comes before the linearization";
  EXPECT_NE(r.out.find("x* (the operating point) = (r, r_dot, theta, theta_dot) = (0.5, 0, 0, 0)"),
            std::string::npos)
      << r.out;
  EXPECT_NE(
      r.out.find("A(x*) = [0] (row y, column u), singular values 0, det A(x*) = 0: rank 0 of 1"),
      std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("at or below 1e-10 = max(1e-08 × 0, 1e-10)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("its factor theta_dot is exactly 0 at x*"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("the dynamics of theta are a multiple of theta_dot with no input in them, so "
                       "theta_dot = 0 wherever the plant is at rest, and det A(x) has that factor"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("verdict: the homotopy controller cannot come to rest at y = y_ref"), std::string::npos)
      << r.out;
  for (const char* paper : {"eq. (", "Remark", "Theorem"}) EXPECT_EQ(r.out.find(paper), std::string::npos) << paper;
  ExpectNoInternalNames(r.out);

  const RunResult j = RunStabilis("check --json " + BallBeam());
  EXPECT_EQ(j.exit_code, 1) << j.err;
  const json doc = json::parse(j.out);
  EXPECT_FALSE(doc["ok"].get<bool>());
  const json& t = doc["homotopy_target"];
  EXPECT_EQ(t["status"], "singular");
  EXPECT_FALSE(t["reachable"].get<bool>());
  EXPECT_TRUE(t["on_target"].get<bool>());
  EXPECT_EQ(t["rank"], 0);
  EXPECT_EQ(t["m"], 1);
  EXPECT_EQ(t["singular_values"], json::array({0.0}));
  EXPECT_EQ(t["det_A"].get<double>(), 0.0);
  EXPECT_EQ(t["tolerance"].get<double>(), 1e-10);
  EXPECT_EQ(t["relative_tolerance"].get<double>(), 1e-8);
  EXPECT_EQ(t["vanishing_factors"], json::array({"theta_dot"}));
  EXPECT_EQ(t["singular_at_every_equilibrium"], json::parse(R"([{"factor": "theta_dot", "state": "theta"}])"));
  EXPECT_EQ(t["states"], json::array({"r", "r_dot", "theta", "theta_dot"}));
}

// The same beam moving at the "target" (theta_dot = 1, not an equilibrium, declared so): A = 2 B r
// theta_dot = 0.7143 there, so the diagnosis is about the point, not the problem's name.
TEST(HomotopyDiagnosis, TheSameBeamMovingAtItsOperatingPointIsRegular) {
  std::string text = Slurp(BallBeam());
  const std::string at_rest = "states: {r: r_ref, r_dot: 0, theta: 0, theta_dot: 0}";
  ASSERT_NE(text.find(at_rest), std::string::npos);
  text.replace(text.find(at_rest), at_rest.size(),
               "states: {r: r_ref, r_dot: 0, theta: 0, theta_dot: 1}\n  equilibrium: false");
  const std::string path = std::string(STABILIS_BINARY_DIR) + "/cli_test_ball_beam_moving.yaml";
  std::ofstream(path) << text;
  const RunResult j = RunStabilis("check --json " + path);
  std::remove(path.c_str());
  const json doc = json::parse(j.out);
  EXPECT_EQ(doc["homotopy_target"]["status"], "regular") << j.out;
  EXPECT_NEAR(doc["homotopy_target"]["singular_values"][0].get<double>(), 0.7143, 1e-12);
}

// The MIMO example's operating point has x2 = 0, a zero of det A's factor x2; but x2' = u2 + x1^3
// has an input, so other equilibria on y = y_ref may be regular (its runs rest at x2 = 3π/4): a
// WARNING that says this judges x* only, not a negative verdict.
TEST(HomotopyDiagnosis, ASingularOperatingPointAloneIsAWarningNotAVerdict) {
  const RunResult r = RunStabilis("check " + Problem("mimo_example.yaml"));
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("WARNING: the operating point lies in the singular set of the decoupling matrix A(x): no "
                       "controller of the homotopy family can come to rest at this point"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("its factor x2 is exactly 0 at x*"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("no factor of det A(x) is known to vanish at every equilibrium"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("verdict: the homotopy controller cannot"), std::string::npos) << r.out;
  const json doc = json::parse(RunStabilis("check --json " + Problem("mimo_example.yaml")).out);
  EXPECT_TRUE(doc["ok"].get<bool>());
  EXPECT_EQ(doc["homotopy_target"]["status"], "singular");
  EXPECT_TRUE(doc["homotopy_target"]["reachable"].get<bool>());
  EXPECT_TRUE(doc["homotopy_target"]["singular_at_every_equilibrium"].empty());
}

TEST(HomotopyDiagnosis, RegularTargetsGetNoWarning) {
  for (const std::string name : {"fold_scalar.yaml", "induction_motor.yaml"}) {
    const RunResult r = RunStabilis("check " + Problem(name));
    EXPECT_EQ(r.exit_code, 0) << name << "\n" << r.out << r.err;
    EXPECT_EQ(r.out.find("WARNING"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("singular set"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("plain feedback linearization is defined at the target"),
              std::string::npos)
        << r.out;
    const json doc = json::parse(RunStabilis("check --json " + Problem(name)).out);
    EXPECT_TRUE(doc["ok"].get<bool>());
    EXPECT_EQ(doc["homotopy_target"]["status"], "regular") << name;
    EXPECT_TRUE(doc["homotopy_target"]["reachable"].get<bool>());
  }
  // The fold's target x* = -1.3247 (the real root of x^3 - x + 1): A = h'(x*) = 3x*^2 - 1.
  const json fold = json::parse(RunStabilis("check --json " + Problem("fold_scalar.yaml")).out);
  const double x = -1.324717957244746;
  EXPECT_NEAR(fold["homotopy_target"]["singular_values"][0].get<double>(), 3 * x * x - 1, 1e-14);
  const json motor =
      json::parse(RunStabilis("check --json " + Problem("induction_motor.yaml")).out);
  EXPECT_EQ(motor["homotopy_target"]["rank"], 2);
  // A state-feedback spec has no homotopy target at all.
  const json fuel = json::parse(RunStabilis("check --json " + Problem("fuel_cell.yaml")).out);
  EXPECT_FALSE(fuel.contains("homotopy_target"));
}

TEST(HomotopyDiagnosis, SimulatePrintsTheDiagnosisBeforeTheRuns) {
  const RunResult r = RunStabilis("simulate " + BallBeam());
  EXPECT_EQ(r.exit_code, 1) << r.out
                            << r.err;  // the must_arrive run fails: the runs decide the exit code
  const size_t warning = r.out.find(kSingularWarning);
  ASSERT_NE(warning, std::string::npos) << r.out;
  EXPECT_LT(warning, r.out.find("scenarios of ")) << r.out;
  EXPECT_NE(r.out.find("diverged"), std::string::npos) << r.out;
  const RunResult j = RunStabilis("simulate --json " + BallBeam());
  const json doc = json::parse(j.out);
  EXPECT_EQ(doc["target"]["status"], "singular");
  EXPECT_TRUE(doc["scenarios"]["homotopy"]["failed"].get<bool>());
}

using HomotopyReport = ScratchDirTest;

TEST_F(HomotopyReport,
       TheBallAndBeamReportOpensWithTheDiagnosisAndFlagsTheDivergenceBeforeTheCertificate) {
  const RunResult r = RunStabilis("report " + BallBeam() + " -o " + Path("r"));
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  const std::string md = Slurp(Path("r/report.md"));
  const size_t target = md.find("## Target");
  ASSERT_NE(target, std::string::npos) << md.substr(0, 2000);
  EXPECT_LT(target, md.find("## Plant"));
  EXPECT_NE(md.find(std::string("**") + kSingularWarning + ".**"), std::string::npos)
      << md.substr(0, 2000);
  EXPECT_NE(md.find("singular values 0, det A(x*) = 0: rank 0 of 1"), std::string::npos);
  // The certificate section: the failed run first, then the verdict with its scope in one line.
  const size_t section = md.find("### Certificate of the outer loop");
  ASSERT_NE(section, std::string::npos);
  const size_t failed = md.find("**1 of 1 run(s) of this report FAILED**", section);
  const size_t run =
      md.find("- scenario `homotopy` (continuous, homotopy controller): `diverged`", section);
  const size_t verdict = md.find("**Outer loop VERIFIED", section);
  ASSERT_NE(failed, std::string::npos) << md.substr(section, 1500);
  ASSERT_NE(run, std::string::npos) << md.substr(section, 1500);
  ASSERT_NE(verdict, std::string::npos) << md.substr(section, 1500);
  EXPECT_LT(failed, verdict);
  EXPECT_LT(run, verdict);
  const std::string verdict_line = md.substr(verdict, md.find('\n', verdict) - verdict);
  EXPECT_NE(verdict_line.find("(while the runs listed above failed)"), std::string::npos)
      << verdict_line;
  EXPECT_NE(verdict_line.find(kScope), std::string::npos) << verdict_line;
  EXPECT_NE(verdict_line.find("not the state x nor the zero dynamics"), std::string::npos)
      << verdict_line;
  ExpectNoInternalNames(md.substr(0, md.find("## Plant")));
  const json summary = json::parse(Slurp(Path("r/summary.json")));
  EXPECT_EQ(summary["target"]["status"], "singular");
  EXPECT_TRUE(summary["scenarios"]["homotopy"]["failed"].get<bool>());
  // The design's verdict, re-checked by verify, carries the same scope in its line.
  const RunResult v = RunStabilis("verify " + Path("r/design.json") + " --spec " + BallBeam());
  EXPECT_EQ(v.exit_code, 0) << v.out << v.err;
  const size_t at = v.out.rfind("VERIFIED");
  ASSERT_NE(at, std::string::npos) << v.out;
  EXPECT_NE(v.out.substr(at, v.out.find('\n', at) - at).find(kScope), std::string::npos) << v.out;
  EXPECT_NE(
      json::parse(Slurp(Path("r/design.json")))["certificate"]["scope"].get<std::string>().find(
          kScope),
      std::string::npos);
}

TEST_F(HomotopyReport, TheFoldReportHasARegularTargetAndStillListsItsFailingPlainRunFirst) {
  const RunResult r = RunStabilis("report " + Problem("fold_scalar.yaml") + " -o " + Path("f"));
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::string md = Slurp(Path("f/report.md"));
  const std::string top = md.substr(0, md.find("## Plant"));
  EXPECT_NE(top.find("## Target"), std::string::npos) << top;
  EXPECT_NE(top.find("Plain feedback linearization is defined at the target"), std::string::npos)
      << top;
  EXPECT_EQ(md.find("WARNING"), std::string::npos);
  EXPECT_EQ(md.find("singular set of the decoupling matrix"), std::string::npos);
  const size_t section = md.find("### Certificate of the outer loop");
  const size_t run =
      md.find("- scenario `plain_fl` (continuous, plain FL alone): `singular_decoupling`", section);
  const size_t verdict = md.find("**Outer loop VERIFIED", section);
  ASSERT_NE(run, std::string::npos) << md.substr(section, 1500);
  ASSERT_NE(verdict, std::string::npos);
  EXPECT_LT(run, verdict);
  EXPECT_NE(md.substr(verdict, md.find('\n', verdict) - verdict).find(kScope), std::string::npos);
  // The homotopy runs that arrived are not listed as failures.
  EXPECT_EQ(md.find("- scenario `homotopy`", section), std::string::npos);
  const json summary = json::parse(Slurp(Path("f/summary.json")));
  EXPECT_EQ(summary["target"]["status"], "regular");
  EXPECT_FALSE(summary["scenarios"]["homotopy"]["failed"].get<bool>());
  EXPECT_TRUE(summary["scenarios"]["plain_fl"]["failed"].get<bool>());
}

}  // namespace
}  // namespace stabilis::testing
