// The simulate stage as a function, shared by `simulate` and `report`: the designed controller
// (the runtime's own code, from design.json) and the spec's baseline in closed loop with the
// plant, one recorded run at the spec's seed and a Monte Carlo over seeds.
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>

#include "pipeline.hpp"
#include "stabilis/report/design_json.hpp"
#include "stabilis/sim/closed_loop.hpp"
#include "stabilis/sim/monte_carlo.hpp"
#include "stabilis/sim/simulation_spec.hpp"

namespace stabilis::cli {

struct ControllerRuns {
  std::string description;
  sim::SimulationResult nominal;  // recorded, at the spec's seed
  sim::RunMetrics nominal_metrics;
  sim::SimulationResult noise_free;
  sim::MonteCarloResult monte_carlo;
};

struct SimulationOutcome {
  sim::SimulationSpec spec;
  ControllerRuns proposed;
  std::optional<ControllerRuns> baseline;
  nlohmann::json document;  // simulation.json (schema stabilis.simulation v1)
};

// runs ≤ 0: the spec's monte_carlo count. progress: draw a progress bar on stderr when it is
// a terminal. @throws InputError when the spec has no simulation section or sizes mismatch.
SimulationOutcome RunSimulations(const LoadedPlant& plant, const report::DesignDocument& design, int runs,
                                 bool progress);

// "t,x1,...,xn,u1,...,um" rows with 17 significant digits.
std::string TrajectoryCsv(const sim::Trajectory& trajectory, const LoadedPlant& plant);

}  // namespace stabilis::cli
