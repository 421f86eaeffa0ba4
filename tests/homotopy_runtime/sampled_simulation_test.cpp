// SampledHomotopySimulator (homotopy/sampled_simulation.hpp): the runtime controller over the
// tape the export prints, around the plant integrated by Rodas4 — what `stabilis report` shows
// as the embedded controller.
//   * it is the exported controller: replaying the recorded measurements through the header's
//     HomotopyController<Model> gives the same commands bit for bit, and for the motor cascade
//     the header's InnerLoop gives the same plant inputs (voltages) bit for bit;
//   * the fold reaches the real root of x³ − x + 1 (1e-6), the MIMO example y = 0;
//   * the motor with the paper's cascade (inner PI current loops, outer homotopy loop) starts
//     from φ_r ≈ 0 and meets the paper's accuracy (speed ≤ 0.2 %, flux ≤ 2 %) with current
//     noise of variance 0.005 A² on a fixed seed;
//   * bad options are refused by name.
#include "stabilis/homotopy/sampled_simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <iostream>

#include "fold_scalar.hpp"
#include "induction_motor_cascade.hpp"
#include "homotopy_runtime_fixtures.hpp"
#include "mimo_example.hpp"
#include "stabilis/homotopy/homotopy_problem.hpp"
#include "stabilis/homotopy/homotopy_simulation.hpp"
#include "stabilis/model/error.hpp"
#include "stabilis/model/spec.hpp"

namespace stabilis::homotopy {
namespace {

using testing::SameBits;

// Replays the simulator's recorded measurements through the exported controller.
template <class Ns>
void ExpectSameCommandsAsTheExportedController(const std::string& name, double t_final) {
  using Model = typename Ns::Model;
  constexpr int N = Model::kStates, M = Model::kInputs;
  const HomotopyProblem problem = testing::LoadBundled(name);
  SampledHomotopySimulator simulator(problem);
  SampledRunOptions o;
  o.sample_period = Ns::kParams.sample_period;
  o.t_final = t_final;
  const SampledRunResult run = simulator.Run(o);
  ASSERT_EQ(run.status, SampledRunStatus::kCompleted) << run.BriefReport();
  ASSERT_EQ(static_cast<long>(run.samples.size()), run.samples_run);
  typename Ns::Controller exported(Ns::kParams);
  long compared = 0, plain = 0;
  for (const SampledSample& s : run.samples) {
    double x[N], u[M];
    for (int i = 0; i < N; ++i) x[i] = s.x(i);
    exported.update(x, u);
    for (int i = 0; i < M; ++i) {
      ASSERT_TRUE(SameBits(u[i], s.command(i)))
          << name << " t = " << s.t << ": exported " << u[i] << ", simulated " << s.command(i);
    }
    ++compared;
    plain += exported.mode() == runtime::HomotopyMode::kPlain;
  }
  EXPECT_GT(plain, 0) << name << ": the replay never reached plain FL";
  std::cout << "[measured] " << name << ": " << compared
            << " commands of the exported header equal the simulator's bit for bit; "
            << run.BriefReport() << "\n";
}

TEST(SampledSimulation, IsTheExportedControllerBitForBit) {
  ExpectSameCommandsAsTheExportedController<stabilis_generated::fold_scalar::Export>("fold_scalar",
                                                                                    4.0);
  ExpectSameCommandsAsTheExportedController<stabilis_generated::mimo_example::Export>(
      "mimo_example", 1.0);
}

// The paper's Sec. 5.3 speed ramp 0 → 100 rad/s in 2 s, entered as an offset of the measured
// (electrical, p = 2) speed, so the controller regulates ω/p to the ramp.
Eigen::VectorXd MotorRamp(double t) {
  Eigen::VectorXd d = Eigen::VectorXd::Zero(4);
  d(0) = 2 * (100 - 100 * std::min(t / 2, 1.0));
  return d;
}

TEST(SampledSimulation, IsTheExportedCascadeBitForBitInBothLoops) {
  using Ns = stabilis_generated::induction_motor_cascade::Export;
  constexpr int N = Ns::InnerModel::kStates, NO = Ns::Model::kStates, M = Ns::Model::kInputs;
  static_assert(Ns::InnerModel::kInputs == M, "one inner state per outer command");
  const HomotopyProblem problem = testing::LoadBundled("induction_motor_cascade");
  SampledHomotopySimulator simulator(problem);
  SampledRunOptions o;
  o.t_final = 0.05;  // 500 samples at the spec's Ts = 1e-4 s; λ = 1 at 12.0 ms
  o.reference_offset = MotorRamp;
  const SampledRunResult run = simulator.Run(o);
  ASSERT_EQ(run.status, SampledRunStatus::kCompleted) << run.BriefReport();
  ASSERT_TRUE(run.arrived) << run.BriefReport();
  ASSERT_EQ(Ns::kParams.sample_period, run.sample_period);
  typename Ns::Controller outer(Ns::kParams);
  typename Ns::InnerLoop inner(Ns::kInnerParams);
  ASSERT_TRUE(inner.valid());
  long compared = 0;
  for (const SampledSample& s : run.samples) {
    double x[N], xo[NO], r[M] = {}, u[M] = {};
    for (int i = 0; i < N; ++i) x[i] = s.x(i);
    const Eigen::VectorXd offset = MotorRamp(s.t);
    for (int i = 0; i < NO; ++i) xo[i] = x[Ns::kOuterStates[i]] + offset(Ns::kOuterStates[i]);
    outer.update(xo, r);
    inner.update(r, x, u);
    for (int j = 0; j < M; ++j) {
      ASSERT_TRUE(SameBits(r[j], s.command(j))) << "t = " << s.t << ": reference " << j;
      ASSERT_TRUE(SameBits(u[j], s.u(j))) << "t = " << s.t << ": exported " << u[j] << ", simulated " << s.u(j);
    }
    ++compared;
  }
  EXPECT_EQ(compared, 501);
  std::cout << "[measured] induction_motor_cascade: " << compared
            << " current references and voltages of the exported header equal the simulator's bit for bit; "
            << run.BriefReport() << "\n";
}

// A PI outer loop (homotopy.outer_integral_gain; the runtime's ξ by forward Euler, the continuous
// simulator's as an ODE state): the sampled run converges to the continuous one at first order.
TEST(SampledSimulation, PiOuterLoopConvergesToTheContinuousOne) {
  HomotopyProblem p = testing::LoadBundled("fold_scalar");
  p.settings.outer_integral_gain = 0.2;
  HomotopySimulator continuous_simulator(p.model, p.fl, p.settings.y_ref);
  HomotopyRunOptions co = RunOptionsFromSpec(p);
  co.t_final = 5;
  co.output_step = 1e-3;
  const HomotopyRunResult continuous = continuous_simulator.Run(co);
  ASSERT_TRUE(continuous.arrived) << continuous.BriefReport();
  SampledHomotopySimulator simulator(p);
  double gap[2] = {0, 0};
  const double periods[2] = {1e-3, 1e-4};
  for (int i = 0; i < 2; ++i) {
    SampledRunOptions o;
    o.sample_period = periods[i];
    o.t_final = 5;
    const SampledRunResult run = simulator.Run(o);
    ASSERT_EQ(run.status, SampledRunStatus::kCompleted) << run.BriefReport();
    ASSERT_TRUE(run.arrived) << run.BriefReport();
    for (const HomotopySample& c : continuous.samples) {
      const long k = std::lround(c.t / periods[i]);
      if (k >= static_cast<long>(run.samples.size())) break;
      gap[i] = std::max(gap[i], std::fabs(run.samples[static_cast<size_t>(k)].x(0) - c.x(0)));
    }
  }
  std::cout << "[measured] fold with k_I = 0.2: max |x_sampled - x_continuous| = " << gap[0] << " (Ts = 1e-3), "
            << gap[1] << " (Ts = 1e-4)\n";
  EXPECT_LT(gap[1], gap[0] / 5);
  EXPECT_LT(gap[0], 1e-2);
}

// The paper's Sec. 5.1 robustness test, Δy = (1, sin 20t) on the MIMO example, with the runtime
// controller given Δy at each sample: it converges to the continuous run with the same Δy at
// first order in Ts (both feed Δy into H, A and B the same way; neither feeds back its
// derivatives).
TEST(SampledSimulation, OutputPerturbationConvergesToTheContinuousRun) {
  const HomotopyProblem p = testing::LoadBundled("mimo_example");
  auto dy = [](double t) { return Eigen::Vector2d(1, std::sin(20 * t)).eval(); };
  HomotopySimulator continuous_simulator(p.model, p.fl, p.settings.y_ref);
  HomotopyRunOptions co = RunOptionsFromSpec(p);
  co.t_final = 1;
  co.output_step = 1e-3;
  co.output_perturbation = [&](double t) { return Eigen::VectorXd(dy(t)); };
  const HomotopyRunResult continuous = continuous_simulator.Run(co);
  ASSERT_NE(continuous.samples.size(), 0u) << continuous.BriefReport();
  SampledHomotopySimulator simulator(p);
  double gap[2] = {0, 0}, unperturbed_gap = 0;
  const double periods[2] = {1e-3, 1e-4};
  for (int i = 0; i < 2; ++i) {
    SampledRunOptions o;
    o.sample_period = periods[i];
    o.t_final = 1;
    o.output_perturbation = [&](double t) { return Eigen::VectorXd(dy(t)); };
    const SampledRunResult run = simulator.Run(o);
    ASSERT_EQ(run.status, SampledRunStatus::kCompleted) << run.BriefReport();
    SampledRunOptions plain = o;
    plain.output_perturbation = nullptr;
    const SampledRunResult without = simulator.Run(plain);
    for (const HomotopySample& c : continuous.samples) {
      const long k = std::lround(c.t / periods[i]);
      if (k >= static_cast<long>(run.samples.size())) break;
      gap[i] = std::max(gap[i], (run.samples[static_cast<size_t>(k)].x - c.x).cwiseAbs().maxCoeff());
      if (i == 1) {
        unperturbed_gap = std::max(unperturbed_gap,
                                   (without.samples[static_cast<size_t>(k)].x - c.x).cwiseAbs().maxCoeff());
      }
    }
  }
  std::cout << "[measured] mimo_example with Δy = (1, sin 20t): max |x_sampled - x_continuous| = " << gap[0]
            << " (Ts = 1e-3), " << gap[1] << " (Ts = 1e-4); without Δy given to the runtime: " << unperturbed_gap
            << "\n";
  EXPECT_LT(gap[1], gap[0] / 5);
  EXPECT_GT(unperturbed_gap, 100 * gap[1]);  // Δy matters: ignoring it is far off
}

// Rule 6 on the runtime: the MIMO example with α = 5 (the continuous run never arrives for
// α ≤ 13: the plant rests at an equilibrium with y ≠ y_ref while η grows) raises
// kFaultNeverArrives; the spec's α = 20 arrives and does not.
TEST(SampledSimulation, RuntimeSaysWhenLambdaWillNeverArrive) {
  HomotopyProblem slow = testing::LoadBundled("mimo_example");
  slow.settings.alpha = 5;
  SampledHomotopySimulator simulator(slow);
  SampledRunOptions o;
  o.t_final = 10;
  o.record_every = 100;
  const SampledRunResult never = simulator.Run(o);
  ASSERT_EQ(never.status, SampledRunStatus::kCompleted) << never.BriefReport();
  EXPECT_FALSE(never.arrived) << never.BriefReport();
  EXPECT_NE(never.faults & runtime::kFaultNeverArrives, 0u) << never.BriefReport();
  double first = -1;  // when the runtime first said so
  for (const SampledSample& s : never.samples)
    if (first < 0 && (s.faults & runtime::kFaultNeverArrives)) first = s.t;
  std::cout << "[measured] mimo_example, alpha = 5: kFaultNeverArrives first recorded at t = " << first << " s; "
            << never.BriefReport() << "\n";
  const HomotopyProblem normal = testing::LoadBundled("mimo_example");
  SampledHomotopySimulator fast(normal);
  o.t_final = 3;
  const SampledRunResult arrives = fast.Run(o);
  EXPECT_TRUE(arrives.arrived);
  EXPECT_EQ(arrives.faults & runtime::kFaultNeverArrives, 0u);
}

TEST(SampledSimulation, FoldReachesTheRootAndMimoTheSetPoint) {
  {
    const HomotopyProblem p = testing::LoadBundled("fold_scalar");
    SampledHomotopySimulator simulator(p);
    SampledRunOptions o;
    o.sample_period = 1e-3;
    o.t_final = 20;
    const SampledRunResult r = simulator.Run(o);
    ASSERT_EQ(r.status, SampledRunStatus::kCompleted) << r.BriefReport();
    EXPECT_TRUE(r.arrived);
    EXPECT_NEAR(r.x_end(0), testing::kFoldRoot, 1e-6);
    EXPECT_EQ(r.lambda_end, 1.0);
    EXPECT_NEAR(r.t_arrival, 2.694, 0.01);  // the continuous run: 2.6939 s
    EXPECT_EQ(r.faults, 0u);
  }
  {
    const HomotopyProblem p = testing::LoadBundled("mimo_example");
    SampledHomotopySimulator simulator(p);
    SampledRunOptions o;
    o.sample_period = 1e-4;
    o.t_final = 2;
    o.record_every = 100;
    const SampledRunResult r = simulator.Run(o);
    ASSERT_EQ(r.status, SampledRunStatus::kCompleted) << r.BriefReport();
    EXPECT_TRUE(r.arrived);
    EXPECT_LT(r.y_end.cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_NEAR(r.t_arrival, 0.4197, 2e-3);  // continuous: 0.4196 s
  }
}

struct MotorAccuracy {
  SampledRunResult run;
  double speed_error = 0, flux_error = 0;  // max relative errors over the last second
  double ramp_lag = 0;                     // max |speed − ramp| on [0, 2] s, rad/s
};

// The paper's Sec. 5.3 test: speed ramp 0 → 100 rad/s in 2 s (entered as an offset of the
// measured speed, so the controller regulates ω/p to the ramp), flux 0.31 Wb, load 2 N·m,
// Gaussian noise of variance `variance` A² on the measured currents.
MotorAccuracy RunMotor(double variance, double t_final = 4, double alpha = 0) {
  HomotopyProblem p = testing::LoadBundled("induction_motor_cascade");
  if (alpha > 0) p.settings.alpha = alpha;
  SampledHomotopySimulator simulator(p);
  SampledRunOptions o;
  o.t_final = t_final;
  o.record_every = 10;
  o.seed = 7;
  o.reference_offset = MotorRamp;
  if (variance > 0) {
    o.noise_stddev = Eigen::VectorXd::Zero(4);
    o.noise_stddev(2) = o.noise_stddev(3) = std::sqrt(variance);
  }
  MotorAccuracy a;
  a.run = simulator.Run(o);
  for (const SampledSample& s : a.run.samples) {
    const double speed = s.x(0) / 2, flux = s.x(1);
    if (s.t <= 2) a.ramp_lag = std::max(a.ramp_lag, std::fabs(speed - 50 * s.t));
    if (s.t >= t_final - 1) {
      a.speed_error = std::max(a.speed_error, std::fabs(speed - 100) / 100);
      a.flux_error = std::max(a.flux_error, std::fabs(flux - 0.31) / 0.31);
    }
  }
  std::cout << "[measured] motor cascade, noise variance " << variance << ": "
            << a.run.BriefReport() << "\n[measured]   ramp lag " << a.ramp_lag
            << " rad/s; last second: speed error " << 100 * a.speed_error << " %, flux error "
            << 100 * a.flux_error << " %\n";
  return a;
}

TEST(SampledSimulation, MotorCascadeMeetsThePapersAccuracyWithCurrentNoise) {
  const MotorAccuracy clean = RunMotor(0);
  ASSERT_EQ(clean.run.status, SampledRunStatus::kCompleted) << clean.run.BriefReport();
  EXPECT_TRUE(clean.run.arrived);
  EXPECT_LT(clean.speed_error, 1e-4);
  EXPECT_LT(clean.flux_error, 1e-4);
  const MotorAccuracy noisy = RunMotor(0.005);
  ASSERT_EQ(noisy.run.status, SampledRunStatus::kCompleted) << noisy.run.BriefReport();
  EXPECT_TRUE(noisy.run.arrived);
  EXPECT_LE(noisy.speed_error, 0.002);  // the paper's 0.2 %
  EXPECT_LE(noisy.flux_error, 0.02);    // and 2 %
  // The spec's 400 V inverter limit is active at the start (the unlimited loop commands 4.56 kV)
  // and respected: the voltages never exceed it, the saturation is reported.
  EXPECT_LE(clean.run.max_abs_u, 400.0);
  EXPECT_NE(clean.run.faults & runtime::kFaultSaturated, 0u);
  EXPECT_NEAR(clean.run.t_arrival, 0.0120, 2e-4);
}

// The paper's λ̇(0) = 1 (α = 1, and α = 10) never arrives on the cascade: the load turns the
// unfluxed motor backwards and τ moves the companion η₂ (i_sq ≈ α) instead of λ.
TEST(SampledSimulation, MotorCascadeStallsWithThePapersSlowAlpha) {
  for (double alpha : {1.0, 10.0}) {
    const MotorAccuracy slow = RunMotor(0, 0.3, alpha);
    ASSERT_EQ(slow.run.status, SampledRunStatus::kCompleted) << slow.run.BriefReport();
    EXPECT_FALSE(slow.run.arrived) << "alpha = " << alpha;
    EXPECT_LT(slow.run.lambda_end, 0.1) << "alpha = " << alpha;
    EXPECT_LT(slow.run.x_end(0), 0) << "alpha = " << alpha;  // turning backwards
  }
}

TEST(SampledSimulation, RefusesBadOptionsByName) {
  const HomotopyProblem p = testing::LoadBundled("fold_scalar");
  SampledHomotopySimulator simulator(p);
  SampledRunOptions o;
  o.t_final = -1;
  try {
    simulator.Run(o);
    FAIL() << "accepted t_final = -1";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("t_final"), std::string::npos) << e.what();
  }
  o = SampledRunOptions();
  o.noise_stddev = Eigen::VectorXd::Constant(1, -1);
  EXPECT_THROW(simulator.Run(o), std::invalid_argument);
  o = SampledRunOptions();
  o.sample_period = 2.0;  // α·Ts = 2 ≥ 1, as the export refuses it
  EXPECT_THROW(simulator.Run(o), InputError);
}

}  // namespace
}  // namespace stabilis::homotopy
