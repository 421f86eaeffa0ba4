// The `scenarios` section of a homotopy spec: the experiments `stabilis report` runs, written in
// the problem's YAML instead of chosen by the problem's name. Each entry is one simulation of the
// controller of the `homotopy` section, in file order:
//
//   scenarios:
//     homotopy:                     # the key names the run in summary.json and its plot files
//       caption: "…"                # optional text printed under the run's results
//       simulator: continuous       # continuous (default: CVODE on the model the controller is
//                                   #   designed on; a cascade's inner loop ideal) | sampled (the
//                                   #   runtime controller at homotopy.sample_period, zero-order
//                                   #   hold, around the whole plant)
//       controller: homotopy        # homotopy (default) | plain: plain feedback linearization (5)
//                                   #   from t = 0 (continuous only)
//       duration: 4                 # s, required
//       x0: {phi_r: 1e-3}           # optional start, as homotopy.x0 (default homotopy.x0)
//       outer_gain: [900, 60]       # optional outer gains instead of homotopy.outer_gain
//                                   #   (continuous only; Hurwitz as there)
//       output_offset:              # optional Δy(t) added to the measured outputs, per output
//         y2: {table: [[0, speed_ref], [2, 0]]}
//       measured_state_offset:      # optional offset of the states the homotopy controller
//         omega: {table: [[0, p*speed_ref], [2, 0]]}   # sees (sampled only; not the inner loop)
//       noise:                      # optional Gaussian noise on measured states
//         states: [i_sd, i_sq]      #   states of the simulated model
//         variance: 0.005           #   or stddev:
//         hold: 1e-3                #   continuous: each draw held this long (required there);
//                                   #   sampled: a new draw every sample (no hold)
//         seed: 7
//       plots: true                 # optional (default false): y, u, λ (and σ_min or x) plots
//       must_arrive: true           # optional (default false): the report fails (exit 1) unless
//                                   #   λ reaches 1 (and a sampled run completes)
//       measured_error_after_arrival: 0.5   # optional: max |y_j + Δy_j| from this long after
//                                   #   λ = 1 to the end
//       compare_to: homotopy        # optional (sampled only): max ‖x − x_continuous‖∞ against
//                                   #   an earlier continuous scenario at their common instants
//       accuracy:                   # optional steady-state accuracy table
//         window: 1                 #   the last `window` seconds of the run
//         quantities:
//           - label: speed          #   a name for the table
//             value: y2             #   an expression of the outputs (and parameters)
//             reference: speed_ref  #   its set point (≠ 0): errors are relative to it
//             tolerance: 2e-3       #   relative: max |value − reference|/|reference| ≤ this
//             track: {table: [[0, 0], [2, speed_ref]]}  # optional: also the max absolute
//             track_until: 2        #   deviation from this signal for t ≤ track_until
//
// A signal (output_offset, measured_state_offset, track) is a number, an expression of t and the
// parameters ("sin(20*t)"), or {table: [[t0, v0], [t1, v1], …]}: linear between the points
// (times strictly increasing), v0 before t0 and the last value after the last time. Numbers may
// be expressions of parameters throughout.
//
// Without a `scenarios` section the report runs three: plain_fl (plain FL, 4 s), homotopy (4 s,
// plots, must arrive) and sampled (4 s, plots, must arrive, compared to homotopy).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "stabilis/linalg/dense.hpp"
#include "stabilis/model/error.hpp"
#include "stabilis/model/spec.hpp"
#include "stabilis/model/tape.hpp"

namespace stabilis::homotopy {

struct HomotopySpec;

// A scalar signal of time. Evaluation is not thread-safe (one workspace per object; copies
// have their own).
class TimeSignal {
 public:
  static TimeSignal Constant(double value);
  // An expression of the symbol `t` only (parameters already substituted).
  static TimeSignal Expression(const GiNaC::ex& e, const GiNaC::symbol& t);
  // Piecewise linear through (times[k], values[k]), times strictly increasing, held outside.
  static TimeSignal Table(std::vector<double> times, std::vector<double> values);

  double operator()(double t) const;

 private:
  enum class Kind { kConstant, kExpression, kTable };
  Kind kind_ = Kind::kConstant;
  double constant_ = 0;
  model::Tape tape_;
  mutable std::vector<double> workspace_;
  std::vector<double> times_, values_;
};

// A vector signal: one optional TimeSignal per component (absent: 0). Empty when the scenario
// has none, so that a simulator option can stay unset.
struct VectorSignal {
  std::vector<std::optional<TimeSignal>> components;
  bool empty() const { return components.empty(); }
  Eigen::VectorXd operator()(double t) const;
};

enum class ScenarioSimulator { kContinuous, kSampled };
enum class ScenarioController { kHomotopy, kPlain };
const char* ScenarioSimulatorToString(ScenarioSimulator s);
const char* ScenarioControllerToString(ScenarioController c);

struct ScenarioNoise {
  std::vector<int> states;  // indices into the simulated model's states (the outer model of a
                            // cascade for continuous runs, the whole plant for sampled ones)
  std::vector<std::string> state_names;
  double stddev = 0;        // > 0
  double hold = 0;          // continuous: > 0; sampled: 0 (a draw per sample)
  std::uint64_t seed = 1;
};

struct AccuracyQuantity {
  std::string label;
  std::string value_text;  // as written
  model::Tape value;       // inputs: the m outputs y (unshifted), output: the quantity
  double reference = 0;    // ≠ 0
  double tolerance = 0;    // relative, > 0
  std::optional<TimeSignal> track;
  double track_until = 0;  // s
  // The quantity at outputs y (m values). Not thread-safe (one workspace per object).
  double Evaluate(const Eigen::VectorXd& y) const;
  mutable std::vector<double> workspace;  // the tape's scratch
};

struct ScenarioAccuracy {
  double window = 1;  // s, > 0
  std::vector<AccuracyQuantity> quantities;
};

struct Scenario {
  std::string name;  // the key
  std::string caption;
  ScenarioSimulator simulator = ScenarioSimulator::kContinuous;
  ScenarioController controller = ScenarioController::kHomotopy;
  double duration = 0;                    // s, > 0
  std::optional<Eigen::VectorXd> x0;      // whole plant state (spec order)
  std::vector<double> outer_gain;         // empty: the spec's
  VectorSignal output_offset;             // m components or empty
  VectorSignal measured_state_offset;     // n (plant) components or empty; sampled only
  std::optional<ScenarioNoise> noise;
  bool plots = false;
  bool must_arrive = false;
  double measured_error_after_arrival = -1;  // s, < 0: not asked for
  std::string compare_to;                 // sampled only: an earlier continuous scenario
  std::optional<ScenarioAccuracy> accuracy;
  SourcePosition where;
};

// Reads and checks the spec's `scenarios` (or gives the three defaults above). `settings` is
// the checked `homotopy` section; `r_max` the largest relative degree (outer_gain's length);
// `model_states` the state names of the model the continuous simulator runs (the outer model
// of a cascade).
// @throws InputError with the offending entry's position: unknown or missing keys, a duration
//         or hold ≤ 0, an unknown state or output, a key that does not apply to the simulator,
//         a non-Hurwitz outer_gain, a compare_to that names no earlier continuous scenario, an
//         expression with unknown symbols, a table whose times do not increase.
std::vector<Scenario> ReadScenarios(const model::PlantSpec& spec, const HomotopySpec& settings, int r_max,
                                    const std::vector<std::string>& model_states);

}  // namespace stabilis::homotopy
