// Running the scenarios of a homotopy spec (scenario_spec.hpp): each one becomes the options of
// the continuous simulator (homotopy_simulation.hpp) or of the sampled runtime controller
// (sampled_simulation.hpp), and its results are measured as the scenario asks (measured-output
// error after arrival, steady-state accuracy, gap to a continuous run). What `stabilis report`
// prints for a homotopy problem, computed without rendering anything.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "stabilis/homotopy/homotopy_problem.hpp"
#include "stabilis/homotopy/homotopy_simulation.hpp"
#include "stabilis/homotopy/sampled_simulation.hpp"
#include "stabilis/homotopy/scenario_spec.hpp"
#include "stabilis/linalg/dense.hpp"

namespace stabilis::homotopy {

struct AccuracyResult {
  std::string label;
  double error = 0;        // max |value − reference|/|reference| over the last `window` s (NaN: no
                           // steady state to judge: a sampled run that failed or never arrived)
  double track_error = 0;  // max |value − track(t)| for t ≤ track_until (NaN when not asked)
  double tolerance = 0;
  bool meets() const { return error <= tolerance; }  // false for NaN
};

struct ScenarioResult {
  const Scenario* scenario = nullptr;        // into the problem's scenarios
  std::optional<HomotopyRunResult> continuous;  // exactly one of the two
  std::optional<SampledRunResult> sampled;
  std::vector<double> max_abs_measured_error;  // m values when asked for (empty when not, or
                                               // when λ never reached 1)
  std::vector<AccuracyResult> accuracy;        // when asked for
  std::optional<double> gap_to_continuous;     // compare_to: max ‖x − x_continuous‖∞
  bool arrived() const;
  // Passes its must_arrive (always true without one).
  bool ok() const;
  // The run failed: it diverged, its integrator or its control law failed, λ stalled or fell back
  // to 0, or it missed its must_arrive (!ok()). A run that ended on time with λ still moving
  // (not_arrived_in_time) and was not asked to arrive has not failed. What every verdict near the
  // runs (the outer-loop certificate's) must be read against.
  bool failed() const;
};

// Continuous-run options of a scenario (the spec's defaults where it says nothing).
HomotopyRunOptions ContinuousOptions(const HomotopyProblem& problem, const Scenario& scenario);
// Sampled-run options of a scenario.
SampledRunOptions SampledOptions(const HomotopyProblem& problem, const Scenario& scenario);

// Runs every scenario of `problem` in order (compare_to reads an earlier result).
// @throws PreconditionError / InputError from the simulators (invalid options).
std::vector<ScenarioResult> RunScenarios(const HomotopyProblem& problem);

}  // namespace stabilis::homotopy
