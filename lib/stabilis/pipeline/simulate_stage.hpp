// The simulate stage of a state-feedback design, shared by `simulate`, `report` and library
// users: the designed controller (the runtime's own code, fed from design.json) and the spec's
// sliding-mode baseline in closed loop with the plant; one recorded run at the spec's seed, one
// noise-free run and a Monte Carlo over seeds; and simulation.json (schema stabilis.simulation
// v1, the fields below).
#pragma once

#include <nlohmann/json.hpp>

#include <functional>
#include <optional>
#include <string>

#include "stabilis/pipeline/plant.hpp"
#include "stabilis/pipeline/progress.hpp"
#include "stabilis/report/design_json.hpp"
#include "stabilis/sim/closed_loop.hpp"
#include "stabilis/sim/monte_carlo.hpp"
#include "stabilis/sim/simulation_spec.hpp"

namespace stabilis::pipeline {

struct ControllerRuns {
  std::string description;
  sim::SimulationResult nominal;  // recorded, at the spec's seed
  sim::RunMetrics nominal_metrics;
  sim::SimulationResult noise_free;
  sim::MonteCarloResult monte_carlo;
};

// What the simulated runs may say about the design's certificate: the claim to check along each
// run, or none (with the reason in `scope`).
struct ClaimCoverage {
  std::optional<sim::CertificateClaim> claim;
  std::string scope;  // simulation.json's proposed.certificate_scope
};

// The certificate covers disturbances with ‖d_u‖ ≤ uncertainty.input_norm and ‖d_x‖ ≤
// uncertainty.state_norm; a simulated channel outside that class (larger amplitudes, or
// Gaussian: unbounded) is not what it speaks of, and no claim is checked.
// Whether a simulated disturbance channel lies in the class a certificate assumes: bounded
// (Gaussian noise never is) with ‖amplitudes‖₂ ≤ bound.
bool ChannelWithinBound(const sim::DisturbanceChannel& channel, double bound);

// Uniform symmetric draws on `dimension` channels whose norm stays within `bound`, held for
// `hold`: a disturbance in the class a certificate assumes.
sim::DisturbanceChannel UniformWithinBound(double bound, int dimension, double hold);

// Sets options->input and ->state to disturbances in the class a certificate assumes: the
// simulation section's channels when both lie in it, otherwise uniform draws of the spec's bounds
// held for `hold`. Returns what was chosen in words (`hold_words` follows the uniform case's,
// e.g. ", held one period").
std::string UseCertifiedDisturbances(const model::PlantSpec& spec, const std::optional<sim::SimulationSpec>& simulation,
                                     double hold, const std::string& hold_words, sim::SimulationOptions* options);

ClaimCoverage CertificateClaimFor(const model::PlantSpec& spec, const report::DesignArtifact& design,
                                  const sim::SimulationOptions& options);

// A start and a duration that replace the simulation section's x0 and t_final for one run
// (`simulate --x0 "v1,…" --t-final T`): the spec, and so the design made from it, stay as they are
// (x0 and t_final are not part of the design hash, model/design_hash.hpp).
struct SimulationOverrides {
  std::optional<Eigen::VectorXd> x0;  // n entries
  std::optional<double> t_final;      // > 0, in the spec's time unit
};

// Parses the overrides' option texts against the plant: x0 one value per state (or one value for
// every state, as the spec's x0 may be written), t_final one number > 0; an absent text is no
// override (an empty one is an error). @throws InputError at {"--x0", 1, column} or
// {"--t-final", 1, column}: a malformed or non-finite number, the wrong count (at the first extra
// value, or past the end), t_final ≤ 0.
SimulationOverrides ParseSimulationOverrides(const model::PlantSpec& spec, const std::optional<std::string>& x0_text,
                                             const std::optional<std::string>& t_final_text);

struct SimulateRequest {
  // Monte Carlo runs; ≤ 0: the spec's monte_carlo count. Without any disturbance (both channels
  // inactive) every seed gives the same run, and the Monte Carlo is one run whatever is asked.
  int runs = 0;
  // Called after each Monte Carlo run with a label ("proposed (Monte Carlo)"), runs done and total
  // (progress.hpp).
  Progress progress;
  std::string command;  // the command line, for simulation.json's generator field
  // Replaces the simulation section's x0 / t_final; simulation.json's setup holds the values used
  // and `overridden` the spec's values they replaced.
  SimulationOverrides overrides;
};

struct SimulationOutcome {
  sim::SimulationSpec spec;
  ControllerRuns proposed;
  std::optional<ControllerRuns> baseline;
  nlohmann::json document;  // simulation.json

  // Both nominal runs finished (the integrator did not fail and the state stayed finite).
  bool ok() const;
};

// @throws InputError (naming `design_name`) when the design was made from another version of the
// spec: its spec.design_sha256 is not the spec's design hash (model/design_hash.hpp: what a design
// depends on changed), or, in a document without one, its spec.sha256 is not the file's hash. Its
// gains, operating point and certificate may then not be this plant's.
void RequireDesignOfSpec(const report::DesignArtifact& design, const model::PlantSpec& spec,
                         const std::string& design_name);

// @throws InputError when the spec has no simulation section, the design's sizes are not the
// plant's, or the overrides do not fit the plant or the section's other settings.
SimulationOutcome RunSimulations(const LoadedPlant& plant, const report::DesignArtifact& design,
                                 const SimulateRequest& request);

// "t,x1,...,xn,u1,...,um" rows with 17 significant digits.
std::string TrajectoryCsv(const sim::Trajectory& trajectory, const LoadedPlant& plant);

}  // namespace stabilis::pipeline
