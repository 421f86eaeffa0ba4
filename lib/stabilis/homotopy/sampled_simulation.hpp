// The sampled homotopy controller in closed loop: the runtime's controller
// (runtime::BasicHomotopyController, the code an exported header runs, homotopy_controller.hpp
// in lib/stabilis/runtime) evaluating its model functions on the very tape `stabilis export`
// prints as C++ (HomotopySystem::tape(), bit-identical to the generated code), sampled with
// period Ts and a zero-order hold, around the plant ẋ = f(x) + g(x)u integrated between samples
// by Rodas4 (sim/rosenbrock.hpp) with its exact symbolic Jacobian. This is the closed loop a
// firmware build of the exported controller has, so `stabilis report` shows what the embedded
// controller does, next to the continuous law (homotopy_simulation.hpp) it approximates.
//
// At each sample t_k = k·Ts:
//   measured x̃_k = x(t_k) + σ ∘ ν_k        (ν_k standard Gaussian, seeded, held over the sample)
//   the homotopy controller sees x̃_k + offset(t_k) (a reference trajectory written as an offset
//   of its measurement; the inner loop and its decoupling see x̃_k)
//   without a cascade: u_k = controller.update(x̃_k + offset)     (the plant input)
//   with a cascade (homotopy.inner_loop, the paper's Sec. 5.2): the controller sees the outer
//     states of x̃_k and commands the inner states x_I (e.g. the currents, eq. (34));
//       r_k = controller.update((x̃_k + offset)_outer),   ν_j,k = PI_j(r_j,k − x̃_I,j,k)   (eq. (33))
//       u_k = g_I(x̃_k)⁻¹ (ν_k − f_I(x̃_k))                     (decoupling, cf. eq. (31))
//     where ẋ_I = f_I(x) + g_I(x)u are the inner states' rows of the plant, so that
//     ẋ_I = ν up to the measurement error: every term of f_I is cancelled, where the paper's
//     (31) cancels the cross-coupling only and leaves −x_I/τ₁ (and β φ_r/τ_r) to the PI.
//     PI_j is runtime::PIController (forward Euler), at the same Ts.
//   u_k is held on [t_k, t_{k+1}).
//
// The run is reproducible bit for bit on one machine (the noise generator is
// sim::DisturbanceSignal's). Not thread-safe per simulator (shared tape workspaces): one
// simulator per thread.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "stabilis/homotopy/homotopy_problem.hpp"
#include "stabilis/linalg/dense.hpp"
#include "stabilis/model/tape.hpp"
#include "stabilis/runtime/cascade_inner_loop.hpp"
#include "stabilis/runtime/homotopy_controller.hpp"

namespace stabilis::homotopy {

// Storage of the simulated runtime controller: larger problems are refused.
inline constexpr int kSampledMaxStates = 16, kSampledMaxOutputs = 4, kSampledMaxCompanion = 16,
                     kSampledMaxRelativeDegree = 8;

using RuntimeParams =
    runtime::BasicHomotopyControllerParams<kSampledMaxOutputs, kSampledMaxRelativeDegree>;

// The runtime controller's parameters for sample period Ts: α, the outer gains, u_max and σ_ref
// from the problem, the switching thresholds at the continuous simulator's defaults. The one
// source of what `stabilis export` writes and what the sampled simulator runs.
// @throws InputError (at the homotopy section) unless Ts > 0 is finite and α·Ts < 1 (one
//         sample may not move more than a unit path length along the continuation curve), or
//         when the problem has more outputs or a larger r_max than the storage above.
RuntimeParams RuntimeControllerParams(const HomotopyProblem& problem, double Ts);

// A cascade's inner loop (homotopy.inner_loop; runtime/cascade_inner_loop.hpp): its model
// functions x → (f_I(x), g_I(x) row-major) as a tape over the plant state, and its parameters
// for sample period Ts. The one source of what the export prints and the simulator runs.
// @throws InputError (at the homotopy section) when the problem is not a cascade, when g_I is not
//         square (one plant input per inner state) or larger than the storage above.
model::Tape InnerLoopTape(const HomotopyProblem& problem);
using InnerLoopParams = runtime::BasicCascadeInnerParams<kSampledMaxOutputs>;
InnerLoopParams RuntimeInnerLoopParams(const HomotopyProblem& problem, double Ts);

struct SampledRunOptions {
  double sample_period = 0;  // Ts, s; 0: the spec's homotopy.sample_period
  double t_final = 10;       // s
  Eigen::VectorXd x0;        // plant state (spec order); empty: the spec's
  // Offset of the state the homotopy controller sees (n values, spec order; e.g. a speed
  // ramp as an offset of the measured speed: the controller then regulates the speed to the
  // ramp), or empty. The inner loop of a cascade does not see it.
  std::function<Eigen::VectorXd(double)> reference_offset;
  // Measured-output perturbation Δy(t) (m values) given to the homotopy controller at each
  // sample (runtime update's dy; the paper's Sec. 5.1 test), or empty.
  std::function<Eigen::VectorXd(double)> output_perturbation;
  Eigen::VectorXd noise_stddev;  // n, ≥ 0: Gaussian measurement noise per state; empty: none
  std::uint64_t seed = 1;
  double rtol = 1e-9, atol = 1e-11;  // plant integrator (Rodas4)
  int record_every = 1;              // keep every k-th sample (the last one always)
  double divergence_norm = 1e8;      // max |x_i| above this: kDiverged
  bool IsValid(int n, std::string* error) const;
};

enum class SampledRunStatus {
  kCompleted,          // ran to t_final
  kDiverged,           // max |x_i| > divergence_norm
  kIntegratorFailure,  // Rodas4 failed between two samples (message says why)
};
const char* SampledRunStatusToString(SampledRunStatus status);

struct SampledSample {
  double t = 0;
  runtime::HomotopyMode mode = runtime::HomotopyMode::kHomotopy;
  double lambda = 0;
  Eigen::VectorXd x;        // plant state at t (before the update)
  Eigen::VectorXd y;        // h(x), unshifted
  Eigen::VectorXd command;  // the homotopy controller's u (the inner references in a cascade)
  Eigen::VectorXd u;        // the plant input held from t
  unsigned faults = 0;      // of this sample (runtime fault bits, both loops)
};

struct SampledRunResult {
  SampledRunStatus status = SampledRunStatus::kIntegratorFailure;
  std::string message;
  double sample_period = 0;
  bool arrived = false;
  double t_arrival = -1;     // first sample in plain FL (λ ≡ 1); −1: never
  double t_end = 0;
  Eigen::VectorXd x_end, y_end;
  double lambda_end = 0;
  int arrivals = 0, restarts = 0;
  unsigned faults = 0;        // OR over the run
  double max_abs_u = 0;       // plant input, over the samples
  double max_abs_command = 0; // homotopy controller's output, over the samples
  long samples_run = 0, steps = 0, rejected = 0;
  std::vector<SampledSample> samples;  // every record_every-th
  std::string BriefReport(const std::string& time_unit = "s") const;  // times in time_unit
};

class SampledHomotopySimulator {
 public:
  // @throws InputError when the problem does not fit the storage above, or a cascade's g_I is
  // not square (one plant input per inner state).
  explicit SampledHomotopySimulator(const HomotopyProblem& problem);
  ~SampledHomotopySimulator();
  SampledHomotopySimulator(const SampledHomotopySimulator&) = delete;
  SampledHomotopySimulator& operator=(const SampledHomotopySimulator&) = delete;

  // @throws PreconditionError for invalid options (message names the field); InputError
  // from RuntimeControllerParams for a sample period the controller cannot use.
  SampledRunResult Run(const SampledRunOptions& options);

 private:
  struct Compiled;
  const HomotopyProblem& problem_;
  std::unique_ptr<Compiled> c_;
};

}  // namespace stabilis::homotopy
