// Rubio 2018 Tables 2 and 4: RMSE (eq. (58)) of the proposed controller (PC) and the sliding-mode
// comparison (SMC) under the paper's robustness setup (Secs. 5.1.4, 5.2.4): x0 = 5·1, fuel cell
// over 1 s, manipulator over 10 s, u + 0.2 rand, ẋ = f + 5 rand, rand uniform on [0, 1]
// (held 1 ms here: the paper gives neither the rate nor a seed). Published:
//   fuel cell    PC 0.4238, SMC 2.2727        manipulator  PC 2.0022, SMC 14.1122
// What holds: PC beats SMC on every seed, for both plants. What does not: the fuel cell's PC
// value is below a lower bound that every admissible disturbance respects (proved below), so no
// rate or seed reproduces it; the manipulator's PC value is ~30% under the noise-free RMSE
// of the paper's own gains.
#include <gtest/gtest.h>

#include <cmath>

#include "stabilis/analysis/operating_point.hpp"
#include "stabilis/model/plant_model.hpp"
#include "stabilis/model/spec.hpp"
#include "stabilis/sim/closed_loop.hpp"
#include "stabilis/sim/monte_carlo.hpp"
#include "stabilis/sim/simulation_spec.hpp"

namespace stabilis::sim {
namespace {

struct Problem {
  model::PlantSpec spec;
  model::PlantModel model;
  analysis::OperatingPoint op;
  SimulationSpec sim;
  SlidingModeSpec smc;
  explicit Problem(const std::string& name)
      : spec(model::ReadPlantSpec(std::string(STABILIS_SOURCE_DIR) + "/problems/" + name + ".yaml")),
        model(spec),
        op(analysis::FindOperatingPoint(spec, model)),
        sim(*ReadSimulationSpec(spec)),
        smc(*ReadBaselineSpec(spec)) {}

  StateFeedbackData Feedback(const Eigen::MatrixXd& K) const {
    const double inf = std::numeric_limits<double>::infinity();
    return {K, op.x, op.u, Eigen::VectorXd::Constant(spec.m(), -inf), Eigen::VectorXd::Constant(spec.m(), inf),
            Eigen::VectorXd::Constant(spec.m(), inf), 0.0};
  }
  SlidingModeData Baseline() const {
    const double inf = std::numeric_limits<double>::infinity();
    return {smc.C, smc.rho, smc.phi, op.x, op.u, Eigen::VectorXd::Constant(spec.m(), -inf),
            Eigen::VectorXd::Constant(spec.m(), inf)};
  }
};

TEST(PaperTables, FuelCellTable2) {
  const Problem p("fuel_cell");
  const Eigen::MatrixXd K = Eigen::Vector3d(1, 2, 10).asDiagonal();  // Sec. 5.1.2
  const ClosedLoopSimulator simulator(p.model, p.op.x);
  RuntimeStateFeedback pc(p.Feedback(K));
  SlidingModeController smc(p.Baseline());
  MonteCarloOptions mc;
  mc.runs = 20;
  const MonteCarloResult a = RunMonteCarlo(simulator, pc, p.sim.x0, p.sim.options, mc);
  const MonteCarloResult b = RunMonteCarlo(simulator, smc, p.sim.x0, p.sim.options, mc);
  ASSERT_EQ(a.failed, 0);
  ASSERT_EQ(b.failed, 0);
  for (int k = 0; k < mc.runs; ++k) EXPECT_LT(a.rmse_per_run[k], b.rmse_per_run[k]) << "seed " << k + 1;

  // Lower bound for every disturbance with d_u ∈ [0, 0.2]³, d_x ∈ [0, 5]³ (any rate, any seed).
  // Eq. (43) with u = −Kx + d_u: ẋ3 = −a(t) x3 + (b33 d_u3 + d_x3), where
  //   b33 = c·2KrAc (c = RmTm/VC),  a(t) = 10 b33 + c(−2x2 + d_u2 + 2KrAc(d_u3 − 10x3))/Pop.
  // The forcing is ≥ 0, so x3(t) ≥ 5 exp(−∫a) > 0, and while |x2|, |x3| ≤ 50 (checked on the
  // runs below), a(t) ≤ a_max = 10 b33 + c(100 + 0.2 + 2KrAc(0.2 + 500))/Pop. Hence
  //   RMSE² ≥ (1/T) ∫₀ᵀ x3² dt ≥ 25 (1 − e^{−2 a_max T}) / (2 a_max T).
  auto param = [&](const char* name) {
    for (const auto& q : p.spec.parameters)
      if (q.name == name) return model::ToDouble(q.value);
    return std::nan("");
  };
  const double c = param("Rm") * param("Tm") / param("VC"), KrAc = param("Kr") * param("Ac"), Pop = param("Pop");
  const double b33 = c * 2 * KrAc;
  EXPECT_NEAR(10 * b33, 56.1497, 1e-3);  // the slow closed-loop eigenvalue
  const double a_max = 10 * b33 + c * (100 + 0.2 + 2 * KrAc * (0.2 + 500)) / Pop;
  const double T = p.sim.options.t_final;
  const double bound = std::sqrt(25 * (1 - std::exp(-2 * a_max * T)) / (2 * a_max * T));
  EXPECT_GT(bound, 0.47);
  EXPECT_GT(bound, 0.4238 * 1.1);  // the published PC value is out of reach by > 10 %
  SimulationOptions record = p.sim.options;
  for (int seed = 1; seed <= 3; ++seed) {
    const SimulationResult r = simulator.Run(pc, p.sim.x0, record, seed);
    for (size_t k = 0; k < r.trajectory.size(); ++k) {
      ASSERT_LE(std::fabs(r.trajectory.X(k, 1)), 50);
      ASSERT_LE(std::fabs(r.trajectory.X(k, 2)), 50);
    }
  }
  EXPECT_GE(a.rmse.min, bound);
  // Our figures (1 ms hold): PC 0.582 ± 0.001, SMC 1.66 ± 0.01 over 20 seeds.
  EXPECT_NEAR(a.rmse.mean, 0.582, 0.01);
  EXPECT_NEAR(b.rmse.mean, 1.66, 0.05);
}

TEST(PaperTables, ManipulatorTable4) {
  const Problem p("manipulator");
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(3, 6);  // Sec. 5.2.2
  K(0, 0) = K(0, 1) = 200;
  K(1, 2) = K(1, 3) = 500;
  K(2, 4) = K(2, 5) = 600;
  const ClosedLoopSimulator simulator(p.model, p.op.x);
  RuntimeStateFeedback pc(p.Feedback(K));
  SlidingModeController smc(p.Baseline());
  MonteCarloOptions mc;
  mc.runs = 4;
  const MonteCarloResult a = RunMonteCarlo(simulator, pc, p.sim.x0, p.sim.options, mc);
  const MonteCarloResult b = RunMonteCarlo(simulator, smc, p.sim.x0, p.sim.options, mc);
  ASSERT_EQ(a.failed, 0);
  ASSERT_EQ(b.failed, 0);
  for (int k = 0; k < mc.runs; ++k) EXPECT_LT(a.rmse_per_run[k], b.rmse_per_run[k]) << "seed " << k + 1;
  // The paper's gains leave three modes at ≈ −1 (Rubio's printed eigenvalues are not those of
  // his gains: tests/certify/seed_numbers_test.cpp): six states decaying like 5e^{−t} give
  // RMSE ≈ √(6·25/(2·10)) = 2.74 by themselves. Measured: PC 2.937 ± 0.001, noise-free 2.927.
  EXPECT_NEAR(a.rmse.mean, 2.937, 0.01);
  EXPECT_GT(a.rmse.min, 2.0022 * 1.4);
  SimulationOptions clean = p.sim.options;
  clean.input.amplitude.assign(3, 0.0);
  clean.state.amplitude.assign(6, 0.0);
  const SimulationResult free = simulator.Run(pc, p.sim.x0, clean, 1);
  EXPECT_NEAR(free.rmse, 2.927, 0.005);
  EXPECT_NEAR(b.rmse.mean, 4.10, 0.05);  // SMC (the paper: 14.1122)
}

}  // namespace
}  // namespace stabilis::sim
