// The `scenarios` section (lib/stabilis/homotopy/scenario_spec.hpp): positioned errors for what a
// scenario cannot mean, its signals, the defaults, and what RunScenarios measures on a plant
// whose answers are known (ẋ = u, y = x: the homotopy controller regulates the measured y + Δy).
#include "stabilis/homotopy/scenario_spec.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "stabilis/homotopy/homotopy_problem.hpp"
#include "stabilis/homotopy/scenario_run.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::homotopy {
namespace {

// Lines 1-11; `scenarios:` starts on line 12.
const char* kBase = R"(stabilis: 1
name: h
states: [x]
inputs: [u]
parameters: {a: 0.5}
dynamics: [u]
outputs: [x]
homotopy:
  alpha: 2
  outer_gain: 1
  x0: [1]
)";
constexpr const char* kOperatingPoint = "operating_point: {states: [0], inputs: [0]}\n";

HomotopyProblem LoadScenarios(const std::string& scenarios) {
  return LoadHomotopyProblem(model::ParsePlantSpec(std::string(kBase) + scenarios + kOperatingPoint, "s.yaml"));
}

void ExpectError(const std::string& scenarios, int line, const std::string& fragment) {
  try {
    LoadScenarios(scenarios);
    ADD_FAILURE() << "no error for:\n" << scenarios;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().line, line) << e.what();
    EXPECT_NE(e.message().find(fragment), std::string::npos) << e.what();
  }
}

TEST(Scenarios, ErrorsArePositioned) {
  ExpectError("scenarios:\n  run:\n    plots: true\n", 14, "needs 'duration'");
  ExpectError("scenarios:\n  run: {duration: 0}\n", 13, "duration must be > 0");
  ExpectError("scenarios:\n  run: {duration: 1, speed: 2}\n", 13, "unknown key 'speed'");
  ExpectError("scenarios:\n  run: {duration: 1e5}\n", 13, "duration must be <= 1e4 s");
  ExpectError("scenarios:\n  run: {duration: 1, noise: {states: [x], stddev: 1, hold: 1e-300}}\n", 13,
              "hold must be >= 1e-6 s");
  ExpectError("scenarios:\n  run: {duration: 1, simulator: discrete}\n", 13, "'continuous' or 'sampled'");
  ExpectError("scenarios:\n  run: {duration: 1, controller: pid}\n", 13, "'homotopy' or 'plain'");
  ExpectError("scenarios:\n  run: {duration: 1, simulator: sampled, controller: plain}\n", 13,
              "applies to continuous runs only");
  ExpectError("scenarios:\n  run: {duration: 1, simulator: sampled, outer_gain: 3}\n", 13,
              "applies to continuous runs only");
  ExpectError("scenarios:\n  run: {duration: 1, measured_state_offset: {x: 1}}\n", 13,
              "applies to sampled runs only");
  ExpectError("scenarios:\n  run: {duration: 1, outer_gain: -1}\n", 13, "Hurwitz");
  ExpectError("scenarios:\n  run: {duration: 1, output_offset: {z: 1}}\n", 13, "not a declared output");
  ExpectError("scenarios:\n  run: {duration: 1, output_offset: {y1: \"sin(w*t)\"}}\n", 13, "w");
  ExpectError("scenarios:\n  run:\n    duration: 1\n    output_offset: {y1: {table: [[0, 1], [0, 2]]}}\n", 15,
              "increase strictly");
  ExpectError("scenarios:\n  run: {duration: 1, noise: {states: [x], variance: 1}}\n", 13, "needs 'hold'");
  ExpectError("scenarios:\n  run: {duration: 1, simulator: sampled, noise: {states: [x], stddev: 1, hold: 1}}\n",
              13, "no 'hold'");
  ExpectError("scenarios:\n  run: {duration: 1, noise: {states: [q], stddev: 1, hold: 1}}\n", 13,
              "'q' is not a state");
  ExpectError("scenarios:\n  run: {duration: 1, noise: {states: [x], stddev: 1, variance: 1, hold: 1}}\n", 13,
              "exactly one of");
  ExpectError("scenarios:\n  run: {duration: 1, noise: {states: [x], stddev: 1, hold: 1, seed: 1.5}}\n", 13,
              "seed must be an integer");
  ExpectError("scenarios:\n  run: {duration: 1, simulator: sampled, compare_to: other}\n", 13,
              "not an earlier continuous scenario");
  ExpectError("scenarios:\n  run: {duration: 1, must_arrive: yes}\n", 13, "true or false");
  ExpectError("scenarios:\n  run/1: {duration: 1}\n", 13, "letters, digits and '_'");
  ExpectError("scenarios:\n  run:\n    duration: 1\n    accuracy: {quantities: [{label: e, value: y1 + q, "
              "reference: 1, tolerance: 1}]}\n",
              15, "q");
  ExpectError("scenarios:\n  run:\n    duration: 1\n    accuracy: {quantities: [{label: e, value: y1, "
              "reference: 0, tolerance: 1}]}\n",
              15, "reference must be nonzero");
  ExpectError("scenarios:\n  run:\n    duration: 1\n    accuracy: {quantities: [{label: e, value: y1, "
              "reference: 1, tolerance: 1, track: 0}]}\n",
              15, "go together");
  ExpectError("scenarios: [1]\n", 12, "must be a mapping");
}

TEST(Scenarios, AStateFeedbackSpecCannotHaveThem) {
  const std::string text = R"(stabilis: 1
name: s
states: [x]
inputs: [u]
dynamics: [u]
operating_point: {states: [0], inputs: [0]}
scenarios:
  run: {duration: 1}
)";
  try {
    model::ParsePlantSpec(text, "s.yaml");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().line, 8) << e.what();
    EXPECT_NE(e.message().find("'simulation'"), std::string::npos) << e.what();
  }
}

TEST(Scenarios, WithoutASectionThreeDefaultsRun) {
  const HomotopyProblem p = LoadScenarios("");
  ASSERT_EQ(p.scenarios.size(), 3u);
  EXPECT_EQ(p.scenarios[0].name, "plain_fl");
  EXPECT_EQ(p.scenarios[0].controller, ScenarioController::kPlain);
  EXPECT_EQ(p.scenarios[1].name, "homotopy");
  EXPECT_TRUE(p.scenarios[1].must_arrive);
  EXPECT_EQ(p.scenarios[2].simulator, ScenarioSimulator::kSampled);
  EXPECT_EQ(p.scenarios[2].compare_to, "homotopy");
}

TEST(Scenarios, SignalsAreNumbersExpressionsOfTimeAndTables) {
  const HomotopyProblem p = LoadScenarios(
      "scenarios:\n"
      "  a: {duration: 1, output_offset: {y1: 2*a}}\n"
      "  b: {duration: 1, output_offset: {y1: \"a*sin(20*t)\"}}\n"
      "  c: {duration: 1, output_offset: {y1: {table: [[1, 0], [3, a*4]]}}}\n");
  ASSERT_EQ(p.scenarios.size(), 3u);
  const auto at = [&](int k, double t) { return p.scenarios[static_cast<std::size_t>(k)].output_offset(t)(0); };
  EXPECT_EQ(at(0, 0.3), 1.0);
  for (double t : {0.0, 0.01, 0.37, 2.5}) EXPECT_EQ(at(1, t), 0.5 * std::sin(20 * t)) << t;
  EXPECT_EQ(at(2, 0.0), 0.0);  // held before the first point
  EXPECT_EQ(at(2, 2.0), 1.0);  // linear between
  EXPECT_EQ(at(2, 2.5), 1.5);
  EXPECT_EQ(at(2, 9.0), 2.0);  // held after the last
}

TEST(Scenarios, RunsMeasureWhatTheyAskFor) {
  // ẋ = u, y = x, outer loop v = −(y + Δy): with Δy = a = 0.5 the loop settles at y = −0.5.
  const HomotopyProblem p = LoadScenarios(
      "scenarios:\n"
      "  offset:\n"
      "    duration: 12\n"
      "    output_offset: {y1: a}\n"
      "    measured_error_after_arrival: 8\n"
      "    must_arrive: true\n"
      "    accuracy:\n"
      "      window: 1\n"
      "      quantities:\n"
      "        - {label: y, value: y1, reference: -a, tolerance: 1e-3, track: -a, track_until: 1}\n"
      "  sampled:\n"
      "    simulator: sampled\n"
      "    duration: 12\n"
      "    output_offset: {y1: a}\n"
      "    compare_to: offset\n"
      "    must_arrive: true\n"
      "  noisy: {duration: 2, noise: {states: [x], stddev: 0.1, hold: 0.01, seed: 3}}\n"
      "  noisy_again: {duration: 2, noise: {states: [x], stddev: 0.1, hold: 0.01, seed: 3}}\n"
      "  other_seed: {duration: 2, noise: {states: [x], stddev: 0.1, hold: 0.01, seed: 4}}\n");
  const std::vector<ScenarioResult> r = RunScenarios(p);
  ASSERT_EQ(r.size(), 5u);
  ASSERT_TRUE(r[0].continuous);
  EXPECT_TRUE(r[0].ok()) << r[0].continuous->message;
  EXPECT_NEAR(r[0].continuous->y_end(0), -0.5, 1e-3);
  ASSERT_EQ(r[0].max_abs_measured_error.size(), 1u);
  EXPECT_LT(r[0].max_abs_measured_error[0], 1e-3);
  ASSERT_EQ(r[0].accuracy.size(), 1u);
  EXPECT_TRUE(r[0].accuracy[0].meets()) << r[0].accuracy[0].error;
  EXPECT_NEAR(r[0].accuracy[0].track_error, 1.5, 1e-6);  // |y(0) − (−0.5)| = 1.5 at t = 0
  ASSERT_TRUE(r[1].sampled);
  EXPECT_TRUE(r[1].ok()) << r[1].sampled->message;
  ASSERT_TRUE(r[1].gap_to_continuous);
  EXPECT_LT(*r[1].gap_to_continuous, 1e-2);  // O(Ts) with Ts = 1e-3
  EXPECT_EQ(r[2].continuous->x_end, r[3].continuous->x_end);  // the same seed: the same run
  EXPECT_NE(r[2].continuous->x_end, r[4].continuous->x_end);
}

}  // namespace
}  // namespace stabilis::homotopy
