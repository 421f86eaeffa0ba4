// The induction motor start of Borisevich & Schullerus Sec. 5.3 with the full voltage-input
// model (problems/induction_motor.yaml, relative degrees (2, 2)): from φ_r ≈ 0, where A(x) is
// singular, speed ramp to 100 rad/s within 2 s, flux 0.31 Wb, load 2 N·m, Gaussian noise of
// variance 0.005 A² on the measured currents. The paper reports 0.2 % speed and 2 % flux
// accuracy; the numbers measured here are printed and checked with the margin stated.
//
// Our set-up (not the paper's, which uses an inner current loop and PI outer loops): the
// ramp enters as a measured-output offset Δy₂(t) = 100 − ramp(t) (the controller regulates
// y₂ + Δy₂ − 100 = y₂ − ramp(t), with no feed-forward of the ramp's slope, hence a lag of
// c₁·50/c₀ rad/s during the ramp); the noise is held for 1 ms (ZOH, seeded).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include "homotopy_fixtures.hpp"
#include "stabilis/homotopy/homotopy_problem.hpp"
#include "stabilis/homotopy/homotopy_simulation.hpp"

namespace stabilis::homotopy {
namespace {

struct MotorRun {
  HomotopyRunResult result;
  double ramp_lag = 0;     // max |speed − ramp| on [0, 2] s (rad/s)
  double speed_error = 0;  // max |speed − 100| / 100 on the last second
  double flux_error = 0;   // max |φ_r − 0.31| / 0.31 on the last second
};

MotorRun RunMotor(double noise_variance, std::vector<double> gains, double phi0,
                  bool plain_only = false) {
  const HomotopyProblem p =
      LoadHomotopyProblem(model::ReadPlantSpec(testing::ProblemPath("induction_motor")));
  HomotopySimulator simulator(p.model, p.fl, p.settings.y_ref);
  HomotopyRunOptions o = RunOptionsFromSpec(p);
  if (!gains.empty()) o.controller.outer_gain = gains;
  o.x0(1) = phi0;
  o.t_final = 4;
  if (plain_only) o.start_mode = ControlMode::kPlain;
  o.output_perturbation = [](double t) {
    Eigen::VectorXd d(2);
    d << 0, 100 - 100 * std::min(t / 2, 1.0);
    return d;
  };
  if (noise_variance > 0) {
    const double hold = 1e-3;
    std::mt19937_64 rng(7);
    std::normal_distribution<double> normal(0, std::sqrt(noise_variance));
    std::vector<double> noise(2 * (static_cast<size_t>(o.t_final / hold) + 2));
    for (double& e : noise) e = normal(rng);
    o.perturbation_hold = hold;
    o.state_perturbation = [noise, hold](double t) {
      const auto k = static_cast<size_t>(t / hold + 1e-9);
      Eigen::VectorXd d = Eigen::VectorXd::Zero(4);  // (ω, φ_r, i_sd, i_sq): currents only
      d(2) = noise[2 * k];
      d(3) = noise[2 * k + 1];
      return d;
    };
  }
  MotorRun run;
  run.result = simulator.Run(o);
  for (const auto& s : run.result.samples) {
    const double speed = s.x(0) / 2, flux = s.x(1);  // ω is electrical, p = 2
    if (s.t <= 2) run.ramp_lag = std::max(run.ramp_lag, std::fabs(speed - 50 * s.t));
    if (s.t >= o.t_final - 1) {
      run.speed_error = std::max(run.speed_error, std::fabs(speed - 100) / 100);
      run.flux_error = std::max(run.flux_error, std::fabs(flux - 0.31) / 0.31);
    }
  }
  return run;
}

void Print(const char* what, const MotorRun& r) {
  std::cout << "[measured] motor, " << what << ": " << r.result.BriefReport()
            << "\n[measured]   ramp lag " << r.ramp_lag << " rad/s, last second: speed error "
            << 100 * r.speed_error << " %, flux error " << 100 * r.flux_error << " %\n";
}

TEST(MotorSimulation, StartsFromZeroFluxAndSettlesExactlyWithoutNoise) {
  for (const double phi0 : {1e-3, 1e-9}) {
    const MotorRun r = RunMotor(0, {}, phi0);
    ASSERT_EQ(r.result.status, HomotopyRunStatus::kArrived) << r.result.BriefReport();
    EXPECT_LT(r.result.t_arrival, 0.5);
    EXPECT_LT(r.speed_error, 1e-8);
    EXPECT_LT(r.flux_error, 1e-8);
    EXPECT_LT(r.ramp_lag, 5.5);  // c₁·slope/c₀ = 40·50/400 = 5 rad/s
    EXPECT_LT(r.result.max_abs_u, 400);
    Print(phi0 > 1e-6 ? "phi_r(0) = 1 mWb, no noise" : "phi_r(0) = 1 nWb, no noise", r);
  }
  // Plain FL alone also starts from 1 mWb (A(x) is small, not singular) but needs voltages far
  // beyond u_max = 400 V at t = 0, since u = A(x)⁻¹(v − B) with A ∝ φ_r.
  const MotorRun plain = RunMotor(0, {}, 1e-3, true);
  EXPECT_EQ(plain.result.status, HomotopyRunStatus::kCompleted) << plain.result.BriefReport();
  EXPECT_GT(plain.result.max_abs_u, 1000);
  EXPECT_GT(plain.result.max_u_ratio, 1);
  Print("plain FL alone from phi_r(0) = 1 mWb", plain);
}

TEST(MotorSimulation, CurrentNoiseOfThePaper) {
  const MotorRun spec_gains = RunMotor(0.005, {}, 1e-3);
  ASSERT_EQ(spec_gains.result.status, HomotopyRunStatus::kArrived)
      << spec_gains.result.BriefReport();
  Print("noise 0.005 A^2, outer gains (400, 40)", spec_gains);
  EXPECT_LT(spec_gains.speed_error, 3.5e-3);  // measured 0.23 %: above the paper's 0.2 %
  EXPECT_LT(spec_gains.flux_error, 0.02);     // measured 1.9 %
  const MotorRun faster = RunMotor(0.005, {900, 60}, 1e-3);
  ASSERT_EQ(faster.result.status, HomotopyRunStatus::kArrived) << faster.result.BriefReport();
  Print("noise 0.005 A^2, outer gains (900, 60)", faster);
  EXPECT_LT(faster.speed_error, 2e-3);  // the paper's 0.2 % (measured 0.14 %)
  EXPECT_LT(faster.flux_error, 0.02);   // the paper's 2 % (measured 1.0 %)
  EXPECT_LT(faster.result.max_abs_u, 400);
}

}  // namespace
}  // namespace stabilis::homotopy
