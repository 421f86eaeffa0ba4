// The CVODE driver (sim/internal/cvode_integrator.hpp) on small ODEs with known solutions: it
// reaches tout, reports a root function's zero with its direction and honours the direction
// filter, re-reads the roots at a restart, sums CVODE's counters over restarts, and says where
// and why it stopped.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "stabilis/model/error.hpp"
#include "stabilis/sim/internal/cvode_integrator.hpp"

namespace stabilis::sim::internal {
namespace {

using Status = AdvanceResult::Status;

// ẏ = −y (y(t) = y₀ e^{−t}); roots g₀ = y − 1/2 and, with two_roots, g₁ = y − 1/4.
class Decay final : public OdeSystem {
 public:
  int dimension() const override { return 1; }
  bool Rhs(double t, const double* y, double* dy) override {
    if (t > fail_after) return false;
    dy[0] = -y[0];
    return true;
  }
  bool has_jacobian() const override { return jacobian; }
  void Jacobian(double, const double*, double* J) override { J[0] = -1; }
  int num_roots() const override { return two_roots ? 2 : 1; }
  bool Roots(double, const double* y, double* g) override {
    g[0] = y[0] - 0.5;
    if (two_roots) g[1] = y[0] - 0.25;
    return true;
  }
  void RootDirections(int* direction) const override {
    for (int i = 0; i < num_roots(); ++i) direction[i] = root_direction;
  }
  int root_direction = 0;
  bool two_roots = false, jacobian = false;
  double fail_after = INFINITY;
};

CvodeOptions Tight() {
  CvodeOptions o;
  o.rtol = 1e-10;
  o.atol = {1e-12};
  return o;
}

TEST(CvodeIntegrator, ReachesToutOnTheExactSolution) {
  for (bool jacobian : {false, true}) {
    Decay s;
    s.jacobian = jacobian;
    s.root_direction = +1;  // y only falls: no root is reported
    double y = 1;
    CvodeIntegrator cvode(s, &y, 0.0, Tight());
    std::string message;
    ASSERT_TRUE(cvode.BeginSegment(0, 3, &message));
    const AdvanceResult r = cvode.AdvanceTo(3);
    EXPECT_EQ(r.status, Status::kReached);
    EXPECT_DOUBLE_EQ(r.t, 3);
    EXPECT_NEAR(y, std::exp(-3.0), 1e-7 * std::exp(-3.0));
    SimulationStats stats;
    cvode.AddStats(&stats);
    EXPECT_GT(stats.steps, 0);
    EXPECT_GT(stats.rhs_evaluations, stats.steps);
    EXPECT_GT(stats.jacobian_evaluations, 0);  // CVODE counts difference-quotient Jacobians too
  }
}

TEST(CvodeIntegrator, ReportsAFallingRootWithItsTimeAndDirection) {
  Decay s;
  double y = 1;
  CvodeIntegrator cvode(s, &y, 0.0, Tight());
  cvode.SetStopTime(3);
  AdvanceResult r = cvode.AdvanceTo(3);
  ASSERT_EQ(r.status, Status::kRoot);
  EXPECT_NEAR(r.t, std::log(2.0), 1e-8);
  ASSERT_EQ(r.roots.size(), 1u);
  EXPECT_EQ(r.roots[0], -1);
  r = cvode.AdvanceTo(3);  // goes on past the root
  EXPECT_EQ(r.status, Status::kReached);
  EXPECT_DOUBLE_EQ(r.t, 3);
}

TEST(CvodeIntegrator, RestartReadsTheRootFunctionsAgain) {
  Decay s;
  double y = 1;
  CvodeIntegrator cvode(s, &y, 0.0, Tight());
  cvode.SetStopTime(3);
  ASSERT_EQ(cvode.AdvanceTo(3).status, Status::kRoot);  // y = 1/2 at ln 2
  s.two_roots = true;
  std::string message;
  const double t_root = std::log(2.0);
  ASSERT_TRUE(cvode.Restart(t_root, 0.0, &message)) << message;
  cvode.SetStopTime(3);
  const AdvanceResult r = cvode.AdvanceTo(3);
  ASSERT_EQ(r.status, Status::kRoot);
  EXPECT_NEAR(r.t, std::log(4.0), 1e-7);
  ASSERT_EQ(r.roots.size(), 2u);
  EXPECT_EQ(r.roots[0], 0);
  EXPECT_EQ(r.roots[1], -1);
}

TEST(CvodeIntegrator, CountsStepsOverRestartsAndEnforcesTheRunBudget) {
  Decay s;
  s.root_direction = +1;
  double y = 1;
  CvodeOptions o = Tight();
  CvodeIntegrator cvode(s, &y, 0.0, o);
  std::string message;
  long segments = 0;
  for (double t = 0; t < 3; t += 0.5, ++segments) {
    ASSERT_TRUE(cvode.BeginSegment(t, t + 0.5, &message)) << message;
    ASSERT_EQ(cvode.AdvanceTo(t + 0.5).status, Status::kReached);
  }
  EXPECT_NEAR(y, std::exp(-3.0), 1e-7);
  SimulationStats stats;
  cvode.AddStats(&stats);
  EXPECT_GT(stats.steps, segments);  // every segment's steps, not the last one's

  double y2 = 1;
  o.max_steps = 2 * stats.steps / 3;  // enough for any one segment, not for the run
  CvodeIntegrator limited(s, &y2, 0.0, o);
  bool stopped = false;
  for (double t = 0; t < 3 && !stopped; t += 0.5) {
    if (!limited.BeginSegment(t, t + 0.5, &message)) {
      stopped = true;
      break;
    }
    ASSERT_EQ(limited.AdvanceTo(t + 0.5).status, Status::kReached);
  }
  EXPECT_TRUE(stopped);
  EXPECT_NE(message.find("more than"), std::string::npos) << message;
}

TEST(CvodeIntegrator, SaysWhereAndWhyItStopped) {
  Decay s;
  s.root_direction = +1;
  s.fail_after = 0.5;  // the right-hand side fails from there on, however small the step
  double y = 1;
  CvodeOptions o = Tight();
  o.max_steps = 1000;  // CVODE creeps up to t = 0.5 with ever smaller steps: stop it early
  CvodeIntegrator cvode(s, &y, 0.0, o);
  std::string message;
  ASSERT_TRUE(cvode.BeginSegment(0, 2, &message));
  const AdvanceResult r = cvode.AdvanceTo(2);
  ASSERT_EQ(r.status, Status::kFailed);
  EXPECT_TRUE(r.failed());
  EXPECT_LE(r.t, 0.5 + 1e-9);
  EXPECT_GT(r.t, 0.4);
  EXPECT_NE(r.message.find("CVODE stopped at t = "), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("CV_"), std::string::npos) << r.message;
  EXPECT_TRUE(std::isfinite(y));
}

TEST(CvodeIntegrator, AtolTakesOneValueOrOnePerComponent) {
  Decay s;
  double y = 1;
  CvodeOptions o = Tight();
  o.atol = {1e-12, 1e-12};
  EXPECT_THROW(CvodeIntegrator(s, &y, 0.0, o), PreconditionError);
}

}  // namespace
}  // namespace stabilis::sim::internal
