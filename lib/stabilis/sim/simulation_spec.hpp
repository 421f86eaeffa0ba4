// The `simulation` and `baseline` sections of a plant spec (format: problems/README.md):
//
//   simulation:
//     x0: [5, 5, 5]              # initial state (a number: every state)
//     t_final: 1                 # s
//     output_step: 1e-3          # s, recorded grid
//     rtol: 1e-8                 # integrator tolerances
//     atol: 1e-10
//     integrator: auto           # auto | cvode | rosenbrock | exponential (closed_loop.hpp;
//                                # auto: exponential when the run has breakpoints, else CVODE)
//     disturbances:              # Rubio 2018 Secs. 5.1.4 / 5.2.4: u + 0.2 rand, ẋ = f + 5 rand
//       input: {distribution: uniform01, amplitude: 0.2, hold: 1e-3}
//       state: {distribution: uniform01, amplitude: 5, hold: 1e-3, channels: [x2, x4, x6]}
//     seed: 1                    # first seed; run k of a Monte Carlo uses seed + k
//     monte_carlo: 100           # runs for the statistics
//     settling_band: 0.02        # of ‖e(0)‖
//     published: {proposed: 0.4238, baseline: 2.2727, source: "Table 2"}   # for the report
//
//   baseline:                    # the seeds' comparison controller (controller.hpp)
//     sliding_mode:
//       surfaces: {u1: {x1: 0.175}, u2: {x2: 0.35}, u3: {x3: 1.75}}
//       switching_gain: 1        # ρ per input (a number: every input)
//       boundary_layer: 1        # Φ per input
#pragma once

#include <cstdint>
#include <optional>

#include "stabilis/linalg/dense.hpp"
#include "stabilis/model/spec.hpp"
#include "stabilis/sim/closed_loop.hpp"
#include "stabilis/sim/controller.hpp"
#include "stabilis/sim/metrics.hpp"

namespace stabilis::sim {

struct SimulationSpec {
  Eigen::VectorXd x0;
  SimulationOptions options;
  std::uint64_t seed = 1;
  int monte_carlo = 100;
  MetricsOptions metrics;
  // The paper's RMSE for this setup, for the report's comparison (`published:` entry).
  std::optional<double> published_proposed, published_baseline;
  std::string published_source;
  std::string published_note;  // the spec author's explanation of any difference
  SourcePosition where;
};

// nullopt when the spec has no `simulation` section. @throws InputError.
std::optional<SimulationSpec> ReadSimulationSpec(const model::PlantSpec& spec);

struct SlidingModeSpec {
  Eigen::MatrixXd C;  // m×n
  Eigen::VectorXd rho, phi;
  SourcePosition where;
};

// nullopt when the spec has no `baseline` section. @throws InputError.
std::optional<SlidingModeSpec> ReadBaselineSpec(const model::PlantSpec& spec);

}  // namespace stabilis::sim
