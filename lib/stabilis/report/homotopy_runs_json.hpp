// The JSON of homotopy runs, as summary.json (`stabilis report`) and simulation.json
// (`stabilis simulate` on a homotopy spec) write them: one object per scenario
// (homotopy/scenario_run.hpp) with the run's status, arrival, end state and bounds, its switching
// events (continuous) or fault bits (sampled), and what the scenario measured. And the recorded
// samples of a run as CSV.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "stabilis/homotopy/homotopy_problem.hpp"
#include "stabilis/homotopy/homotopy_simulation.hpp"
#include "stabilis/homotopy/sampled_simulation.hpp"
#include "stabilis/homotopy/scenario_run.hpp"

namespace stabilis::report {

inline constexpr const char* kHomotopySimulationSchema = "stabilis.homotopy-simulation";

// {status, arrived, t_arrival, t_end, x_end, y_end, lambda_end, lambda_max, max_abs_u, max_u_ratio,
//  arrivals, restarts_at_zero, events: [{t, from, to}]}
nlohmann::json HomotopyRunToJson(const homotopy::HomotopyRunResult& run);
// {status, sample_period, arrived, t_arrival, lambda_end, x_end, y_end, max_abs_u,
//  max_abs_command, faults, arrivals, restarts}
nlohmann::json SampledRunToJson(const homotopy::SampledRunResult& run);
// The run's object plus simulator, and (as the scenario asks) max_abs_measured_error,
// accuracy {label: {error, tolerance, meets, track_error}} and max_gap_to_continuous.
nlohmann::json ScenarioResultToJson(const homotopy::ScenarioResult& result);
// {schema, schema_version, spec {file, name, sha256}, scenarios {name: ScenarioResultToJson}}
nlohmann::json HomotopySimulationToJson(const homotopy::HomotopyProblem& problem,
                                        const std::vector<homotopy::ScenarioResult>& results);
// t, λ, the simulated model's states, the outputs and the inputs, one row per recorded sample
// (continuous: the controller's model and its inputs; sampled: the whole plant and its inputs).
std::string ScenarioTrajectoryCsv(const homotopy::HomotopyProblem& problem, const homotopy::ScenarioResult& result);

}  // namespace stabilis::report
