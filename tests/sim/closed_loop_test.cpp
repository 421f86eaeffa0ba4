// ClosedLoopSimulator with CVODE (named explicitly where `auto` would pick ExpRK4): closed forms,
// reproducibility, the sampled controller. Rodas4 and ExpRK4: closed_loop_one_step_test.cpp.
#include "stabilis/sim/closed_loop.hpp"

#include <gtest/gtest.h>
#include <unsupported/Eigen/KroneckerProduct>
#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <cstring>
#include <limits>

#include "sim/linear_loop.hpp"
#include "stabilis/model/spec.hpp"

namespace stabilis::sim {
namespace {

using test_plants::Feedback;
using test_plants::Linear;

TEST(ClosedLoop, MatchesTheMatrixExponentialOfALinearLoop) {
  Linear p;
  const Eigen::Matrix2d A_C = p.A - p.B * p.K;
  ClosedLoopSimulator sim(p.model, Eigen::Vector2d::Zero());
  RuntimeStateFeedback c(Feedback(p.K));
  SimulationOptions o;
  o.t_final = 2;
  o.output_step = 0.01;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  const Eigen::Vector2d x0(1, -0.5);
  const SimulationResult r = sim.Run(c, x0, o, 1);
  ASSERT_EQ(r.status, SimulationResult::Status::kOk) << r.message;
  ASSERT_EQ(r.trajectory.size(), 201u);
  double worst = 0;
  for (size_t k = 0; k < r.trajectory.size(); ++k) {
    const double t = r.trajectory.t[k];
    const Eigen::Vector2d exact = (A_C * t).exp() * x0;
    const Eigen::Vector2d got(r.trajectory.X(k, 0), r.trajectory.X(k, 1));
    worst = std::max(worst, (got - exact).norm() / x0.norm());
    EXPECT_NEAR(r.trajectory.U(k, 0), -(p.K * got)(0), 1e-12 * (1 + std::fabs(r.trajectory.U(k, 0))));
  }
  EXPECT_LT(worst, 1e-7);
  // ISE over [0, T] = x0'(P − Φ'PΦ)x0 with A_C'P + PA_C = −I and Φ = e^{A_C T}.
  Eigen::Matrix4d kron = Eigen::kroneckerProduct(Eigen::Matrix2d::Identity(), A_C.transpose()) +
                         Eigen::kroneckerProduct(A_C.transpose(), Eigen::Matrix2d::Identity());
  const Eigen::Vector4d p_vec = kron.lu().solve(-Eigen::Vector4d(1, 0, 0, 1));
  const Eigen::Map<const Eigen::Matrix2d> P(p_vec.data());
  const Eigen::Matrix2d Phi = (A_C * 2.0).exp();
  const double ise = x0.dot((P - Phi.transpose() * P * Phi) * x0);
  EXPECT_NEAR(r.ise, ise, 1e-8 * ise);
  EXPECT_NEAR(r.rmse, std::sqrt(r.ise / 2), 1e-15);
}

TEST(ClosedLoop, SampledControllerIsAZeroOrderHold) {
  Linear p;
  const double ts = 1e-3;
  ClosedLoopSimulator sim(p.model, Eigen::Vector2d::Zero());
  RuntimeStateFeedback c(Feedback(p.K, ts));
  SimulationOptions o;
  o.t_final = 0.2;
  o.output_step = ts;
  o.rtol = 1e-11;
  o.atol = 1e-13;
  o.integrator = Integrator::kCvode;
  const Eigen::Vector2d x0(1, -0.5);
  const SimulationResult r = sim.Run(c, x0, o, 1);
  ASSERT_EQ(r.status, SimulationResult::Status::kOk) << r.message;
  // Exact discretisation: x_{k+1} = Φ x_k + Γ u_k with Φ = e^{A Ts}, Γ = ∫ e^{A s} ds B.
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  M.topLeftCorner<2, 2>() = p.A * ts;
  M.topRightCorner<2, 1>() = p.B * ts;
  const Eigen::Matrix3d E = M.exp();
  Eigen::Vector2d x = x0;
  for (size_t k = 0; k + 1 < r.trajectory.size(); ++k) {
    const double u = -(p.K * x)(0);
    EXPECT_NEAR(r.trajectory.U(k, 0), u, 1e-8 * (1 + std::fabs(u)));
    x = E.topLeftCorner<2, 2>() * x + E.topRightCorner<2, 1>() * u;
    EXPECT_NEAR(r.trajectory.X(k + 1, 0), x(0), 1e-8 * (1 + x.norm())) << k;
    EXPECT_NEAR(r.trajectory.X(k + 1, 1), x(1), 1e-8 * (1 + x.norm())) << k;
  }
  EXPECT_GE(r.stats.segments, 200);
  EXPECT_EQ(r.integrator, Integrator::kCvode);
}

TEST(ClosedLoop, SameSeedSameBitsOtherSeedOtherRun) {
  Linear p;
  ClosedLoopSimulator sim(p.model, Eigen::Vector2d::Zero());
  RuntimeStateFeedback c(Feedback(p.K));
  SimulationOptions o;
  o.t_final = 0.5;
  o.input.amplitude = {0.2};
  o.input.hold = 1e-3;
  o.state.amplitude = {5, 5};
  o.state.hold = 1e-3;
  o.integrator = Integrator::kCvode;
  const Eigen::Vector2d x0(1, 1);
  const auto a = sim.Run(c, x0, o, 42), b = sim.Run(c, x0, o, 42), other = sim.Run(c, x0, o, 43);
  ASSERT_EQ(a.trajectory.x.size(), b.trajectory.x.size());
  EXPECT_EQ(0, std::memcmp(a.trajectory.x.data(), b.trajectory.x.data(), a.trajectory.x.size() * sizeof(double)));
  EXPECT_EQ(a.ise, b.ise);
  EXPECT_NE(a.ise, other.ise);
  EXPECT_EQ(a.integrator, Integrator::kCvode);
}

TEST(ClosedLoop, DivergenceIsReportedNotHidden) {
  Linear p;
  ClosedLoopSimulator sim(p.model, Eigen::Vector2d::Zero());
  RuntimeStateFeedback c(Feedback(Eigen::RowVector2d(0, -100)));  // destabilising
  SimulationOptions o;
  o.t_final = 100;
  o.divergence_norm = 1e6;
  const auto r = sim.Run(c, Eigen::Vector2d(1, 1), o, 1);
  EXPECT_EQ(r.status, SimulationResult::Status::kDiverged);
  EXPECT_LT(r.t_end, 100);
  EXPECT_NE(r.message.find("left"), std::string::npos) << r.message;
}

TEST(ClosedLoop, InvalidOptionsNameTheField) {
  Linear p;
  ClosedLoopSimulator sim(p.model, Eigen::Vector2d::Zero());
  RuntimeStateFeedback c(Feedback(p.K));
  SimulationOptions o;
  o.output_step = 0;
  try {
    sim.Run(c, Eigen::Vector2d(1, 1), o, 1);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("output_step"), std::string::npos);
  }
}

}  // namespace
}  // namespace stabilis::sim
