// Issue #17: the spec's `time_unit:` (default s) is the unit every command prints for the plant's
// time (time constants, finite times, run lengths), and a bad value is a positioned input error.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <regex>

#include "cli/cli_test_util.hpp"

namespace stabilis::testing {
namespace {

// A plant whose time runs in minutes (rates per minute), certified, with a simulation.
const char* kMinutes = R"(stabilis: 1
name: minutes
time_unit: min
states:
  - {name: T, unit: K}
  - {name: CA, unit: mol/L}
inputs:
  - {name: Tc, unit: K}
  - {name: q, unit: L/min}
dynamics:
  T: -(T - 350) + (Tc - 300)
  CA: -2*(CA - 0.5) + (q - 1)
operating_point:
  states: [350, 0.5]
  inputs: [300, 1]
uncertainty:
  input: [0.01, 0.01]
controller:
  structure: {Tc: [T], q: [CA]}
  gains: {Tc: {T: 1}, q: {CA: 2}}
certificate:
  psi: 0.1
  S: identity
simulation:
  x0: [352, 0.6]
  t_final: 5
  output_step: 1e-2
  seed: 1
  monte_carlo: 1
)";

// "0.5 s", "[s]": a time figure in seconds.
bool SaysSeconds(const std::string& text) {
  return text.find("[s]") != std::string::npos || std::regex_search(text, std::regex("[0-9] s\\b"));
}

class TimeUnit : public ScratchDirTest {};

TEST_F(TimeUnit, CheckDesignAndSimulateSayMinutes) {
  const std::string spec = WriteText("spec.yaml", kMinutes);
  const RunResult check = RunStabilis("check " + spec);
  ASSERT_EQ(check.exit_code, 0) << check.err;
  EXPECT_NE(check.out.find("time: t [min]"), std::string::npos) << check.out;
  EXPECT_FALSE(SaysSeconds(check.out)) << check.out;
  const RunResult check_json = RunStabilis("check --json " + spec);
  ASSERT_EQ(check_json.exit_code, 0) << check_json.err;
  EXPECT_EQ(nlohmann::json::parse(check_json.out)["time_unit"], "min");

  const RunResult design = RunStabilis("design " + spec + " -o " + Path("out"));
  ASSERT_EQ(design.exit_code, 0) << design.err << design.out;
  EXPECT_NE(design.out.find("τ = 0.25 min"), std::string::npos) << design.out;
  EXPECT_NE(design.out.find("τ = 0.5 min"), std::string::npos) << design.out;
  EXPECT_NE(design.out.find(" min it is inside"), std::string::npos) << "the guarantee's finite time\n" << design.out;
  EXPECT_FALSE(SaysSeconds(design.out)) << design.out;
  EXPECT_EQ(nlohmann::json::parse(Slurp(Path("out/design.json")))["spec"]["time_unit"], "min");

  const RunResult simulate = RunStabilis("simulate " + spec);
  ASSERT_EQ(simulate.exit_code, 0) << simulate.err << simulate.out;
  EXPECT_NE(simulate.out.find("over 5 min"), std::string::npos) << simulate.out;
  EXPECT_FALSE(SaysSeconds(simulate.out)) << simulate.out;
}

// tune --param sample_period: the table's Ts and the largest certified Ts in the spec's unit.
TEST_F(TimeUnit, TuneSaysMinutes) {
  std::string text = kMinutes;
  text.replace(text.find("  gains: {Tc: {T: 1}, q: {CA: 2}}\n"), 34, "  gains: {Tc: {T: 1}, q: {CA: 2}}\n  sample_period: 0.01\n");
  const RunResult tune = RunStabilis("tune " + WriteText("spec.yaml", text) + " --param sample_period");
  ASSERT_EQ(tune.exit_code, 0) << tune.err << tune.out;
  EXPECT_NE(tune.out.find("Ts [min]"), std::string::npos) << tune.out;
  EXPECT_NE(tune.out.find("largest certified Ts: "), std::string::npos) << tune.out;
  EXPECT_FALSE(SaysSeconds(tune.out)) << tune.out;
}

// A homotopy spec in minutes: the runs' messages (plain FL's failure time, the landing, the
// sampled runs), the α tuning and the report's tables say minutes. The fold's scenario captions
// are the spec's own text and stay as written, so they are cut before the check.
TEST_F(TimeUnit, HomotopyRunsSayMinutes) {
  std::string text = Slurp(Problem("fold_scalar.yaml"));
  text.replace(text.find("name: fold_scalar"), 17, "name: fold_minutes\ntime_unit: min");
  text = text.substr(0, text.find("\nscenarios:")) +
         "\nscenarios:\n  plain_fl: {controller: plain, duration: 2}\n  homotopy: {duration: 8}\n"
         "  sampled: {simulator: sampled, duration: 8}\n";
  const std::string spec = WriteText("fold.yaml", text);
  const RunResult sim = RunStabilis("simulate " + spec);
  EXPECT_NE(sim.out.find(" min"), std::string::npos) << sim.out;
  EXPECT_FALSE(SaysSeconds(sim.out)) << sim.out;
  const RunResult tune = RunStabilis("tune " + spec + " --param alpha");
  ASSERT_EQ(tune.exit_code, 0) << tune.out << tune.err;
  EXPECT_NE(tune.out.find("reaches lambda = 1 at t = 0.269388 min"), std::string::npos) << tune.out;
  EXPECT_FALSE(SaysSeconds(tune.out)) << tune.out;
  const RunResult report = RunStabilis("report " + spec + " -o " + Path("r"));
  const std::string md = Slurp(Path("r/report.md"));
  ASSERT_FALSE(md.empty()) << report.err;
  EXPECT_NE(md.find("plain feedback linearization fails at t = 0.48597067 min"), std::string::npos) << md;
  EXPECT_NE(md.find("landing over "), std::string::npos);
  EXPECT_FALSE(SaysSeconds(md)) << md;
}

TEST_F(TimeUnit, SecondsByDefault) {
  std::string text = kMinutes;
  text.replace(text.find("time_unit: min\n"), 15, "");
  const RunResult design = RunStabilis("design " + WriteText("spec.yaml", text));
  ASSERT_EQ(design.exit_code, 0) << design.err;
  EXPECT_NE(design.out.find("τ = 0.5 s"), std::string::npos) << design.out;
}

TEST_F(TimeUnit, ANumberOrEmptyTextIsAPositionedError) {
  for (const auto& [value, message] : {std::pair<std::string, std::string>{"3", "found the number 3"},
                                       {"\"\"", "found empty text"}}) {
    std::string text = kMinutes;
    text.replace(text.find("time_unit: min"), 14, "time_unit: " + value);
    const std::string spec = WriteText("bad.yaml", text);
    const RunResult r = RunStabilis("check " + spec);
    EXPECT_EQ(r.exit_code, 2) << value;
    EXPECT_NE(r.err.find(spec + ":3:12: error: time_unit must be the name of the unit of time t"), std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_EQ(r.out, "");
  }
}

}  // namespace
}  // namespace stabilis::testing
