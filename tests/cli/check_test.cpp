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

TEST(CheckCommand, NonEquilibriumIsReported) {
  const RunResult r = RunStabilis("check " + Problem("manipulator_paper.yaml"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("NOT an equilibrium"), std::string::npos) << r.out;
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
