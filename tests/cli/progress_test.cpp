// Issue #17: long commands show their progress on a terminal — a line per stage and a bar for
// the counted ones (Monte Carlo, ψ and Ts evaluations) — and nothing extra when stderr is not a
// terminal. The terminal is a pseudo-terminal from util-linux's `script`, the binary's stdout
// goes to a file, so what `script` records is stderr alone.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "cli_test_util.hpp"

namespace stabilis::testing {
namespace {

class Progress : public ScratchDirTest {
 protected:
  void SetUp() override {
    ScratchDirTest::SetUp();
    if (std::system("script -qec true /dev/null >/dev/null 2>&1") != 0) {
      GTEST_SKIP() << "no pseudo-terminal here (util-linux's script could not open one)";
    }
  }
  // stderr of `stabilis arguments` on a pseudo-terminal (stdout to a file, read into *out).
  std::string OnATerminal(const std::string& arguments, std::string* out = nullptr) {
    const std::string command = "script -qec '" + std::string(STABILIS_BINARY_DIR) + "/bin/stabilis " + arguments +
                                " >" + Path("stdout") + "' /dev/null >" + Path("terminal") + " 2>&1";
    EXPECT_EQ(std::system(command.c_str()), 0) << command;
    if (out) *out = Slurp(Path("stdout"));
    return Slurp(Path("terminal"));
  }
};

TEST_F(Progress, TuneDrawsABarOnATerminalAndNothingElsewhere) {
  const std::string arguments = "tune " + Problem("fuel_cell.yaml") + " --param psi";
  std::string out;
  const std::string terminal = OnATerminal(arguments, &out);
  EXPECT_NE(terminal.find("\rtune psi"), std::string::npos) << terminal;
  EXPECT_NE(terminal.find("[##############################]"), std::string::npos) << "the bar ends full:\n" << terminal;
  EXPECT_NE(terminal.find("certify the chosen psi ..."), std::string::npos) << terminal;
  const RunResult piped = RunStabilis(arguments);
  ASSERT_EQ(piped.exit_code, 0) << piped.err;
  EXPECT_EQ(piped.err, "") << "not a terminal: nothing extra";
  EXPECT_EQ(out, piped.out) << "the progress never reaches stdout";
}

TEST_F(Progress, TuneAlphaCountsItsSimulations) {
  const std::string terminal = OnATerminal("tune " + Problem("fold_scalar.yaml") + " --param alpha");
  EXPECT_NE(terminal.find("\rtune alpha"), std::string::npos) << terminal;
  EXPECT_NE(terminal.find("[##############################] 43/43"), std::string::npos)
      << "13 curve points + 30 refinement evaluations, ending full:\n" << terminal;
  EXPECT_EQ(RunStabilis("tune " + Problem("fold_scalar.yaml") + " --param alpha").err, "");
}

TEST_F(Progress, ReportNamesItsStagesAndCountsTheScan) {
  const std::string terminal =
      OnATerminal("report " + std::string(STABILIS_SOURCE_DIR) + "/tests/cli/specs/pendulum_trim.yaml -o " + Path("r"));
  std::size_t at = 0;
  for (const char* stage : {"design and certificate ...", "independent verification ...", "\reps_T(psi) scan"}) {
    const std::size_t next = terminal.find(stage, at);
    EXPECT_NE(next, std::string::npos) << "'" << stage << "' after the stages before it in:\n" << terminal;
    if (next != std::string::npos) at = next;
  }
  const RunResult piped = RunStabilis("report " + std::string(STABILIS_SOURCE_DIR) +
                                      "/tests/cli/specs/pendulum_trim.yaml -o " + Path("r2"));
  ASSERT_EQ(piped.exit_code, 0) << piped.err;
  EXPECT_EQ(piped.err, "");
}

}  // namespace
}  // namespace stabilis::testing
