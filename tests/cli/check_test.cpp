// The CLI contract of `stabilis check`: exit codes, --json on stdout only, errors on stderr.
#include <gtest/gtest.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "cli/cli_test_util.hpp"

namespace stabilis::testing {
namespace {

TEST(CheckCommand, FuelCellIsControllable) {
  const RunResult r = RunStabilis("check " + Problem("fuel_cell.yaml"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("verdict: controllable"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("an equilibrium"), std::string::npos);
}

TEST(CheckCommand, JsonIsOneDocumentWithTheLinearization) {
  const RunResult r = RunStabilis("check --json --symbolic " + Problem("manipulator.yaml"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json doc = nlohmann::json::parse(r.out);  // throws if anything else is there
  EXPECT_EQ(doc["controllability"]["kalman"]["rank"], 6);
  EXPECT_EQ(doc["controllability"]["staircase"]["controllable_dimension"], 6);
  EXPECT_EQ(doc["operating_point"]["kind"], "trim");
  EXPECT_NEAR(doc["operating_point"]["u"][2].get<double>(), -0.34 * 9.81, 1e-12);
  EXPECT_EQ(doc["symbolic"]["dfdu"][5][2], "m3^(-1)");
  // The exact 50/17 correctly rounded (1 / 0.34 in doubles may differ in the last bit).
  EXPECT_DOUBLE_EQ(doc["B"][5][2].get<double>(), 1 / 0.34);
}

// The paper's manipulator at x = 0, u = 0 (gravity: ẋ6 = g) says `equilibrium: false`: accepted,
// and what it costs is said.
TEST(CheckCommand, ADeclaredNonEquilibriumIsReportedAndAccepted) {
  const RunResult r = RunStabilis("check " + Problem("manipulator_paper.yaml"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("‖f‖ = 9.81: NOT an equilibrium, as the spec declares"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  note: the operating point is declared a non-equilibrium (operating_point.equilibrium: "
                       "false): ||f(x*, u*)|| = 9.81; the certificate's remainder delta must cover f(x*, u*)"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("WARNING"), std::string::npos) << r.out;
  const RunResult j = RunStabilis("check --json " + Problem("manipulator_paper.yaml"));
  ASSERT_EQ(j.exit_code, 0) << j.err;
  const nlohmann::json doc = nlohmann::json::parse(j.out);
  EXPECT_EQ(doc["ok"], true);
  EXPECT_EQ(doc["operating_point"]["is_equilibrium"], false);
  EXPECT_EQ(doc["operating_point"]["declared_equilibrium"], false);
  EXPECT_EQ(doc["operating_point"]["equilibrium_status"], "declared_non_equilibrium");
  ASSERT_EQ(doc["operating_point"]["warnings"].size(), 1u);
}

class CheckSpec : public ScratchDirTest {
 protected:
  RunResult Check(const std::string& text, const std::string& flags = "") {
    return RunStabilis("check " + flags + " " + WriteText("spec.yaml", text));
  }
};

// ẋ1 = x2, ẋ2 = u: controllable at any point, an equilibrium only where x2 = 0 and u = 0.
std::string Integrator(const std::string& operating_point) {
  return "stabilis: 1\nname: double_integrator\nstates: [x1, x2]\ninputs: [u]\ndynamics:\n  x1: x2\n  x2: u\n"
         "operating_point:\n" + operating_point;
}

TEST_F(CheckSpec, AnUndeclaredNonEquilibriumIsANegativeVerdict) {
  const std::string spec = Integrator("  states: [0, 0.5]\n  inputs: [0]\n");
  const RunResult r = Check(spec);
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("‖f‖ = 0.5: NOT an equilibrium (the remainder δ keeps f(x*, u*))"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  WARNING: the operating point is not an equilibrium: ||f(x*, u*)|| = 0.5, and the spec "
                       "does not declare it a non-equilibrium (operating_point.equilibrium: false); the certificate's "
                       "remainder delta must cover f(x*, u*) everywhere on the region (delta_bar >= 0.5), so its "
                       "ultimate bound cannot shrink below what ||f(x*, u*)|| alone gives"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("verdict: controllable\nverdict: NOT an equilibrium, and the spec does not declare a non-equilibrium"),
            std::string::npos)
      << r.out;
  const RunResult j = Check(spec, "--json");
  EXPECT_EQ(j.exit_code, 1) << j.err;
  const nlohmann::json doc = nlohmann::json::parse(j.out);
  EXPECT_EQ(doc["ok"], false);
  EXPECT_EQ(doc["controllability"]["controllable"], true);
  EXPECT_EQ(doc["operating_point"]["declared_equilibrium"], true);
  EXPECT_EQ(doc["operating_point"]["equilibrium_status"], "undeclared_non_equilibrium");
  ASSERT_EQ(doc["operating_point"]["warnings"].size(), 1u);
}

TEST_F(CheckSpec, ADeclarationThatIsNotNeededIsANote) {
  const RunResult r = Check(Integrator("  states: [0, 0]\n  inputs: [0]\n  equilibrium: false\n"));
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("‖f‖ = 0: an equilibrium\n  note: the spec declares the operating point a non-equilibrium "
                       "(operating_point.equilibrium: false), but it is an equilibrium"),
            std::string::npos)
      << r.out;
  const RunResult j = Check(Integrator("  states: [0, 0]\n  inputs: [0]\n  equilibrium: false\n"), "--json");
  EXPECT_EQ(j.exit_code, 0) << j.err;
  EXPECT_EQ(nlohmann::json::parse(j.out)["operating_point"]["equilibrium_status"], "declared_but_equilibrium");
}

TEST_F(CheckSpec, AnEquilibriumSaysNothingMore) {
  const RunResult j = Check(Integrator("  states: [1, 0]\n  inputs: [0]\n  equilibrium: true\n"), "--json");
  EXPECT_EQ(j.exit_code, 0) << j.err;
  const nlohmann::json doc = nlohmann::json::parse(j.out);
  EXPECT_EQ(doc["ok"], true);
  EXPECT_EQ(doc["operating_point"]["equilibrium_status"], "equilibrium");
  EXPECT_TRUE(doc["operating_point"]["warnings"].empty());
}

TEST_F(CheckSpec, ADeclarationThatIsNotABoolIsAPositionedError) {
  const RunResult r = Check(Integrator("  states: [0, 0.5]\n  inputs: [0]\n  equilibrium: no\n"));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, Path("spec.yaml") + ":11:16: error: operating_point equilibrium must be true or false, found 'no'\n");
}

// ẋ = −x + u with nothing held: x* = u* = c for every c.
TEST_F(CheckSpec, AnUnderdeterminedTrimSaysItIsNotUnique) {
  const std::string spec = "stabilis: 1\nname: lag\nstates: [x]\ninputs: [u]\ndynamics: {x: -x + u}\n"
                           "operating_point:\n  trim: {guess: {x: 1}}\n";
  const RunResult r = Check(spec);
  EXPECT_EQ(r.exit_code, 0) << "a warning, not a negative verdict\n" << r.out << r.err;
  EXPECT_NE(r.out.find("  WARNING: the operating point is not unique: trim solved 1 equation for 2 free unknowns "
                       "(x, u), whose Jacobian has rank 1"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("one point of a family with 1 free direction;"), std::string::npos) << r.out;
  const RunResult j = Check(spec, "--json");
  EXPECT_EQ(j.exit_code, 0) << j.err;
  const nlohmann::json doc = nlohmann::json::parse(j.out);
  EXPECT_EQ(doc["operating_point"]["trim"]["free_directions"], 1);
  EXPECT_EQ(doc["operating_point"]["trim"]["jacobian_rank"], 1);
  EXPECT_EQ(doc["operating_point"]["trim"]["free_unknowns"], nlohmann::json::array({"x", "u"}));
  // Holding u fixes x: unique, and nothing said.
  const RunResult unique = Check("stabilis: 1\nname: lag\nstates: [x]\ninputs: [u]\ndynamics: {x: -x + u}\n"
                                 "operating_point:\n  trim: {inputs: {u: 2}}\n", "--json");
  ASSERT_EQ(unique.exit_code, 0) << unique.err;
  const nlohmann::json u = nlohmann::json::parse(unique.out);
  EXPECT_EQ(u["operating_point"]["trim"]["free_directions"], 0);
  EXPECT_TRUE(u["operating_point"]["warnings"].empty());
}

// A trim inside the states' bounds lists the plant's other steady states with their stability.
TEST_F(CheckSpec, ATrimInBoundsListsTheOtherSteadyStates) {
  const std::string spec =
      "stabilis: 1\nname: square\nstates:\n  - {name: x, bounds: [-10, 10]}\ninputs: [u]\n"
      "dynamics: {x: x^2 - 4 + u}\noperating_point:\n  trim:\n    inputs: [0]\n    guess: {x: 3}\n";
  const RunResult r = Check(spec);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("a NOT stable steady state of the open loop (max Re of the eigenvalues of A = 4)"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("other steady states within the bounds (32 starts searched):\n    x = [-2], u = [0]: stable"),
            std::string::npos)
      << r.out;
  const RunResult j = Check(spec, "--json");
  const nlohmann::json doc = nlohmann::json::parse(j.out);
  const nlohmann::json& trim = doc["operating_point"]["trim"];
  EXPECT_FALSE(trim["stable"].get<bool>());
  ASSERT_EQ(trim["other_steady_states"].size(), 1u);
  EXPECT_TRUE(trim["other_steady_states"][0]["stable"].get<bool>());
  EXPECT_EQ(trim["multistart_starts"], 32);
}

TEST(CheckCommand, UncontrollablePlantExitsOne) {
  char path[] = "/tmp/stabilis_uncontrollable_XXXXXX.yaml";
  const int fd = mkstemps(path, 5);
  ASSERT_GE(fd, 0);
  const std::string text = R"(stabilis: 1
name: two_tanks
states: [x1, x2]
inputs: [u]
dynamics:
  x1: -x1 + u
  x2: -2*x2
operating_point: {states: [0, 0], inputs: [0]}
)";
  ASSERT_EQ(write(fd, text.data(), text.size()), static_cast<ssize_t>(text.size()));
  close(fd);
  const RunResult r = RunStabilis(std::string("check ") + path);
  std::remove(path);
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("NOT controllable"), std::string::npos) << r.out;
}

TEST(CheckCommand, BadSpecIsFileLineColumnAndExitTwo) {
  char path[] = "/tmp/stabilis_bad_XXXXXX.yaml";
  const int fd = mkstemps(path, 5);
  ASSERT_GE(fd, 0);
  const std::string text = "stabilis: 1\nname: bad\nstates: [x]\ninputs: [u]\ndynamics:\n  x: -x + w\n"
                           "operating_point: {states: [0], inputs: [0]}\n";
  ASSERT_EQ(write(fd, text.data(), text.size()), static_cast<ssize_t>(text.size()));
  close(fd);
  const RunResult r = RunStabilis(std::string("check --json ") + path);
  std::remove(path);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, std::string(path) + ":6:11: error: undeclared name 'w'\n");
}

// A mistake in a later stage's section is bad input for every command, check included: the
// whole spec is read before anything is computed.
TEST(CheckCommand, ALaterStagesSectionIsCheckedToo) {
  char path[] = "/tmp/stabilis_bad_XXXXXX.yaml";
  const int fd = mkstemps(path, 5);
  ASSERT_GE(fd, 0);
  const std::string text = "stabilis: 1\nname: bad\nstates: [x]\ninputs: [u]\ndynamics:\n  x: -x + u\n"
                           "operating_point: {states: [0], inputs: [0]}\n"
                           "simulation: {x0: 1, t_final: -1}\n";
  ASSERT_EQ(write(fd, text.data(), text.size()), static_cast<ssize_t>(text.size()));
  close(fd);
  const RunResult r = RunStabilis(std::string("check ") + path);
  std::remove(path);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_EQ(r.err.rfind(std::string(path) + ":8:", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("t_final"), std::string::npos) << r.err;
}

TEST(CheckCommand, UsageErrorsExitTwoAndHelpExitsZero) {
  EXPECT_EQ(RunStabilis("check").exit_code, 2);
  EXPECT_EQ(RunStabilis("frobnicate").exit_code, 2);
  EXPECT_EQ(RunStabilis("check --help").exit_code, 0);
  const RunResult version = RunStabilis("--version");
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_NE(version.out.find("stabilis "), std::string::npos);
  EXPECT_EQ(RunStabilis("check --version").exit_code, 0);
}

}  // namespace
}  // namespace stabilis::testing
