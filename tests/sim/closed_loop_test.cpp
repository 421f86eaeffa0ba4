// ClosedLoopSimulator (closed_loop.hpp) with each of its integrators. CVODE, Rodas4 and the
// exponential ExpRK4 pass the same closed forms of a linear loop (its ISE too), the exact
// zero-order-hold recursion, bit reproducibility and the divergence status; the one-step
// integrators also agree with a tight CVODE reference on the seeds' noisy manipulator run and
// report their own failures. Then the `auto` choice, the spec key and invalid options.
#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <cstring>
#include <limits>
#include <regex>
#include <stdexcept>
#include <string>

#include "stabilis/analysis/operating_point.hpp"
#include "stabilis/model/error.hpp"
#include "stabilis/model/plant_model.hpp"
#include "stabilis/model/spec.hpp"
#include "stabilis/sim/closed_loop.hpp"
#include "stabilis/sim/controller.hpp"
#include "stabilis/sim/simulation_spec.hpp"

namespace stabilis::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

class ClosedLoopEveryIntegrator : public testing::TestWithParam<Integrator> {};

// Global error over local tolerance that each integrator keeps on the linear loop below. The
// one-step methods keep 10; CVODE's BDF controls each step's local error only, and its global
// error reaches about 23 rtol here (the ISE at rtol 1e-10).
double GlobalErrorFactor(Integrator integrator) { return integrator == Integrator::kCvode ? 100 : 10; }
class ClosedLoopOneStep : public testing::TestWithParam<Integrator> {};

// The stiff linear plant (eigenvalues of A_C about −1 and −1000, non-normal) and an unlimited
// continuous or sampled state feedback for it.
constexpr const char* kLinear = R"(stabilis: 1
name: linear
states: [{name: x1}, {name: x2}]
inputs: [{name: u1}]
dynamics:
  x1: -x1 + 50*x2
  x2: 3*x1 - 2*x2 + u1
operating_point:
  states: [0, 0]
  inputs: [0]
)";

struct Linear {
  model::PlantSpec spec = model::ParsePlantSpec(kLinear, "linear.yaml");
  model::PlantModel model{spec};
  Eigen::Matrix2d A{{-1, 50}, {3, -2}};
  Eigen::Vector2d B{0, 1};
  Eigen::RowVector2d K{{5, 1000}};
};

// u = u* − K(x − x*) without limits; sampled with period ts when ts > 0.
StateFeedbackData Feedback(const Eigen::MatrixXd& K, const Eigen::VectorXd& x_star, const Eigen::VectorXd& u_star,
                           double ts = 0) {
  StateFeedbackData d;
  d.K = K;
  d.x_star = x_star;
  d.u_star = u_star;
  d.u_min = Eigen::VectorXd::Constant(K.rows(), -kInf);
  d.u_max = Eigen::VectorXd::Constant(K.rows(), kInf);
  d.rate_limit = Eigen::VectorXd::Constant(K.rows(), kInf);
  d.sample_period = ts;
  return d;
}
StateFeedbackData Feedback(const Eigen::MatrixXd& K, double ts = 0) {
  return Feedback(K, Eigen::VectorXd::Zero(K.cols()), Eigen::VectorXd::Zero(K.rows()), ts);
}

TEST_P(ClosedLoopEveryIntegrator, MatchesTheMatrixExponentialOfALinearLoop) {
  Linear p;
  const Eigen::Matrix2d A_C = p.A - p.B * p.K;
  ClosedLoopSimulator sim(p.model, Eigen::Vector2d::Zero());
  RuntimeStateFeedback c(Feedback(p.K));
  const Eigen::Vector2d x0(1, -0.5);
  for (double rtol : {1e-6, 1e-8, 1e-10}) {
    SimulationOptions o;
    o.t_final = 2;
    o.output_step = 0.01;
    o.rtol = rtol;
    o.atol = rtol * 1e-2;
    o.integrator = GetParam();
    const SimulationResult r = sim.Run(c, x0, o, 1);
    ASSERT_EQ(r.status, SimulationResult::Status::kOk) << r.message;
    ASSERT_EQ(r.integrator, GetParam());
    ASSERT_EQ(r.trajectory.size(), 201u);
    double worst = 0;
    for (size_t k = 0; k < r.trajectory.size(); ++k) {
      const double t = r.trajectory.t[k];
      EXPECT_NEAR(t, 0.01 * k, 1e-14);
      const Eigen::Vector2d exact = (A_C * t).exp() * x0;
      const Eigen::Vector2d got(r.trajectory.X(k, 0), r.trajectory.X(k, 1));
      worst = std::max(worst, (got - exact).norm() / x0.norm());
      EXPECT_NEAR(r.trajectory.U(k, 0), -(p.K * got)(0), 1e-12 * (1 + std::fabs(r.trajectory.U(k, 0))));
    }
    EXPECT_LT(worst, GlobalErrorFactor(GetParam()) * rtol) << "rtol " << rtol;
    // ISE over [0, T] = x0'(P − Φ'PΦ)x0 with A_C'P + PA_C = −I and Φ = e^{A_C T}.
    const Eigen::Matrix2d Phi = (A_C * 2.0).exp();
    Eigen::Matrix2d P;  // A_C'P + PA_C = −I by vectorisation
    {
      Eigen::Matrix4d L = Eigen::Matrix4d::Zero();
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j)
          for (int k = 0; k < 2; ++k) {
            L(i + 2 * j, k + 2 * j) += A_C(k, i);  // (A_C' P)_ij = Σ_k A_C(k,i) P(k,j)
            L(i + 2 * j, i + 2 * k) += A_C(k, j);  // (P A_C)_ij = Σ_k P(i,k) A_C(k,j)
          }
      const Eigen::Vector4d p_vec = L.lu().solve(-Eigen::Vector4d(1, 0, 0, 1));
      P = Eigen::Map<const Eigen::Matrix2d>(p_vec.data());
    }
    const double ise = x0.dot((P - Phi.transpose() * P * Phi) * x0);
    EXPECT_NEAR(r.ise, ise, GlobalErrorFactor(GetParam()) * rtol * ise) << "rtol " << rtol;
    EXPECT_NEAR(r.rmse, std::sqrt(r.ise / 2), 1e-15);
  }
}

TEST_P(ClosedLoopEveryIntegrator, SampledControllerIsAZeroOrderHold) {
  Linear p;
  const double ts = 1e-3;
  ClosedLoopSimulator sim(p.model, Eigen::Vector2d::Zero());
  RuntimeStateFeedback c(Feedback(p.K, ts));
  SimulationOptions o;
  o.t_final = 0.2;
  o.output_step = ts;
  o.rtol = 1e-11;  // the recursion is checked to 1e-8: 100 rtol, CVODE's global error factor
  o.atol = 1e-13;
  o.integrator = GetParam();
  const Eigen::Vector2d x0(1, -0.5);
  const SimulationResult r = sim.Run(c, x0, o, 1);
  ASSERT_EQ(r.status, SimulationResult::Status::kOk) << r.message;
  EXPECT_EQ(r.integrator, GetParam());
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
}

// The seeds' manipulator run (problems/manipulator.yaml, the paper's gains, x0 = 5·1, 10 s,
// u + 0.2 rand, ẋ₂,₄,₆ + 5 rand held 1 ms: 10⁴ breakpoints).
struct Manipulator {
  model::PlantSpec spec = model::ReadPlantSpec(std::string(STABILIS_SOURCE_DIR) + "/problems/manipulator.yaml");
  model::PlantModel model{spec};
  analysis::OperatingPoint op = analysis::FindOperatingPoint(spec, model);
  ClosedLoopSimulator simulator{model, op.x};
  Eigen::VectorXd x0 = Eigen::VectorXd::Constant(6, 5.0);
  RuntimeStateFeedback Controller() const {
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(3, 6);
    K(0, 0) = K(0, 1) = 200;
    K(1, 2) = K(1, 3) = 500;
    K(2, 4) = K(2, 5) = 600;
    return RuntimeStateFeedback(Feedback(K, op.x, op.u));
  }
  static SimulationOptions Noisy(double rtol, Integrator integrator) {
    SimulationOptions o;
    o.t_final = 10;
    o.output_step = 10;
    o.rtol = rtol;
    o.atol = rtol * 1e-2;
    o.integrator = integrator;
    o.input.amplitude = {0.2, 0.2, 0.2};
    o.state.amplitude = {0, 5, 0, 5, 0, 5};
    return o;
  }
};

TEST_P(ClosedLoopOneStep, NoisyManipulatorAgreesWithATightCvodeReference) {
  Manipulator p;
  RuntimeStateFeedback c = p.Controller();
  static const SimulationResult ref = [&] {  // about 2 s: computed once for both integrators
    SimulationOptions tight = Manipulator::Noisy(1e-12, Integrator::kCvode);
    tight.max_steps = 100000000;  // about 10⁶ steps: CVODE restarts 10⁴ times at order 1
    return p.simulator.Run(c, p.x0, tight, 1);
  }();
  ASSERT_EQ(ref.status, SimulationResult::Status::kOk) << ref.message;
  for (double rtol : {1e-6, 1e-8}) {
    const SimulationResult r = p.simulator.Run(c, p.x0, Manipulator::Noisy(rtol, GetParam()), 1);
    ASSERT_EQ(r.status, SimulationResult::Status::kOk) << r.message;
    EXPECT_EQ(r.integrator, GetParam());
    EXPECT_EQ(r.stats.segments, 10000);
    // x(T) is near x* (|x*| ≈ 1): errors relative to max(1, |x|).
    const double x_error = (r.x_end - ref.x_end).cwiseAbs().maxCoeff() / std::max(1.0, ref.x_end.cwiseAbs().maxCoeff());
    const double rmse_error = std::fabs(r.rmse - ref.rmse) / ref.rmse;
    std::printf("%s rtol %g: |x(T) - ref| / max(1, |x|) = %.3g, |RMSE - ref| / RMSE = %.3g, %ld steps\n",
                IntegratorToString(GetParam()).c_str(), rtol, x_error, rmse_error, r.stats.steps);
    EXPECT_LT(x_error, 10 * rtol) << "rtol " << rtol;
    EXPECT_LT(rmse_error, 10 * rtol) << "rtol " << rtol;
  }
}

TEST_P(ClosedLoopEveryIntegrator, SameSeedSameBitsOtherSeedOtherRun) {
  Manipulator p;
  RuntimeStateFeedback c = p.Controller();
  SimulationOptions o = Manipulator::Noisy(1e-6, GetParam());
  o.t_final = 1;
  o.output_step = 1e-3;
  const auto a = p.simulator.Run(c, p.x0, o, 42), b = p.simulator.Run(c, p.x0, o, 42),
             other = p.simulator.Run(c, p.x0, o, 43);
  ASSERT_EQ(a.status, SimulationResult::Status::kOk) << a.message;
  ASSERT_EQ(a.trajectory.x.size(), b.trajectory.x.size());
  EXPECT_EQ(0, std::memcmp(a.trajectory.x.data(), b.trajectory.x.data(), a.trajectory.x.size() * sizeof(double)));
  EXPECT_EQ(a.ise, b.ise);
  EXPECT_EQ(a.stats.steps, b.stats.steps);
  EXPECT_NE(a.ise, other.ise);
}

TEST_P(ClosedLoopEveryIntegrator, DivergenceIsReportedNotHidden) {
  Linear p;
  ClosedLoopSimulator sim(p.model, Eigen::Vector2d::Zero());
  RuntimeStateFeedback c(Feedback(Eigen::RowVector2d(0, -100)));  // destabilising
  SimulationOptions o;
  o.t_final = 100;
  o.divergence_norm = 1e6;
  o.integrator = GetParam();
  const auto r = sim.Run(c, Eigen::Vector2d(1, 1), o, 1);
  EXPECT_EQ(r.status, SimulationResult::Status::kDiverged);
  EXPECT_LT(r.t_end, 100);
  EXPECT_NE(r.message.find("left"), std::string::npos) << r.message;
  EXPECT_TRUE(std::regex_search(r.message, std::regex("[0-9] s\\b"))) << "seconds by default: " << r.message;
  // Issue #17: the spec's time_unit reaches the run's messages.
  o.time_unit = "min";
  const auto in_minutes = sim.Run(c, Eigen::Vector2d(1, 1), o, 1);
  EXPECT_EQ(in_minutes.t_end, r.t_end) << "the unit changes no number";
  EXPECT_NE(in_minutes.message.find(" min"), std::string::npos) << in_minutes.message;
  EXPECT_FALSE(std::regex_search(in_minutes.message, std::regex("[0-9] s\\b"))) << in_minutes.message;
  EXPECT_NE(c.Describe("min").find("continuous"), std::string::npos);
  RuntimeStateFeedback sampled(Feedback(Eigen::RowVector2d(0, -100), 0.5));
  EXPECT_NE(sampled.Describe("min").find("every 0.5 min"), std::string::npos) << sampled.Describe("min");
}

TEST_P(ClosedLoopOneStep, TooManyStepsIsASolverFailure) {
  Manipulator p;
  RuntimeStateFeedback c = p.Controller();
  SimulationOptions o = Manipulator::Noisy(1e-8, GetParam());
  o.max_steps = 500;
  const auto r = p.simulator.Run(c, p.x0, o, 1);
  EXPECT_EQ(r.status, SimulationResult::Status::kSolverFailure);
  EXPECT_NE(r.message.find("too many steps"), std::string::npos) << r.message;
  EXPECT_LT(r.t_end, 10);
  EXPECT_LE(r.stats.steps + r.stats.error_test_failures, 500);
  o.time_unit = "min";
  const auto in_minutes = p.simulator.Run(c, p.x0, o, 1);
  EXPECT_NE(in_minutes.message.find(" min"), std::string::npos) << in_minutes.message;
  EXPECT_FALSE(std::regex_search(in_minutes.message, std::regex("[0-9] s\\b"))) << in_minutes.message;
}

const char* kBlowUp = R"(stabilis: 1
name: blow_up
states: [{name: x1}]
inputs: [{name: u1}]
dynamics:
  x1: x1^2 + u1
operating_point:
  states: [0]
  inputs: [0]
)";

TEST_P(ClosedLoopOneStep, FiniteTimeBlowUpIsASolverFailure) {
  const model::PlantSpec spec = model::ParsePlantSpec(kBlowUp, "blow_up.yaml");
  const model::PlantModel plant(spec);
  ClosedLoopSimulator sim(plant, Eigen::VectorXd::Zero(1));
  RuntimeStateFeedback c(Feedback(Eigen::MatrixXd::Zero(1, 1)));
  SimulationOptions o;
  o.t_final = 2;
  o.output_step = 2;  // no output stop near the blow-up at t = 1
  o.divergence_norm = kInf;
  o.integrator = GetParam();
  const auto r = sim.Run(c, Eigen::VectorXd::Ones(1), o, 1);
  EXPECT_EQ(r.status, SimulationResult::Status::kSolverFailure) << r.message;
  EXPECT_NE(r.message.find(GetParam() == Integrator::kRosenbrock ? "Rodas4" : "ExpRK4"), std::string::npos)
      << r.message;
  EXPECT_LT(r.t_end, 1.0 + 1e-6);  // the numerical blow-up time is within the tolerance of 1
}

std::string IntegratorName(const testing::TestParamInfo<Integrator>& info) { return IntegratorToString(info.param); }

INSTANTIATE_TEST_SUITE_P(Integrators, ClosedLoopEveryIntegrator,
                         testing::Values(Integrator::kCvode, Integrator::kRosenbrock, Integrator::kExponential),
                         IntegratorName);
INSTANTIATE_TEST_SUITE_P(Integrators, ClosedLoopOneStep,
                         testing::Values(Integrator::kRosenbrock, Integrator::kExponential), IntegratorName);

TEST(ClosedLoopIntegrator, AutoPicksExponentialOnlyWithBreakpoints) {
  SimulationOptions o;
  EXPECT_EQ(o.Resolve(0), Integrator::kCvode);
  EXPECT_EQ(o.Resolve(1e-3), Integrator::kExponential);
  o.state.amplitude = {0, 1};
  EXPECT_EQ(o.Resolve(0), Integrator::kExponential);
  o.state.amplitude = {0, 0};  // present but zero: no breakpoints
  EXPECT_EQ(o.Resolve(0), Integrator::kCvode);
  o.integrator = Integrator::kRosenbrock;
  EXPECT_EQ(o.Resolve(0), Integrator::kRosenbrock);
  o.integrator = Integrator::kCvode;
  EXPECT_EQ(o.Resolve(1e-3), Integrator::kCvode);
  o.integrator = Integrator::kExponential;
  EXPECT_EQ(o.Resolve(0), Integrator::kExponential);
  for (Integrator i : {Integrator::kAuto, Integrator::kCvode, Integrator::kRosenbrock, Integrator::kExponential}) {
    Integrator back = Integrator::kAuto;
    EXPECT_TRUE(StringToIntegrator(IntegratorToString(i), &back));
    EXPECT_EQ(back, i);
  }
}

std::string Spec(const std::string& integrator_line) {
  return std::string(kLinear) + "simulation:\n  x0: 1\n  t_final: 1\n" + integrator_line;
}

TEST(ClosedLoopIntegrator, SpecKeyReadsAndRejectsWithAPosition) {
  EXPECT_EQ(ReadSimulationSpec(model::ParsePlantSpec(Spec(""), "s.yaml"))->options.integrator, Integrator::kAuto);
  EXPECT_EQ(ReadSimulationSpec(model::ParsePlantSpec(Spec("  integrator: cvode\n"), "s.yaml"))->options.integrator,
            Integrator::kCvode);
  EXPECT_EQ(
      ReadSimulationSpec(model::ParsePlantSpec(Spec("  integrator: rosenbrock\n"), "s.yaml"))->options.integrator,
      Integrator::kRosenbrock);
  EXPECT_EQ(
      ReadSimulationSpec(model::ParsePlantSpec(Spec("  integrator: exponential\n"), "s.yaml"))->options.integrator,
      Integrator::kExponential);
  for (const char* bad : {"  integrator: rk45\n", "  integrator: [cvode]\n"}) {
    try {
      ReadSimulationSpec(model::ParsePlantSpec(Spec(bad), "s.yaml"));
      FAIL() << bad;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("s.yaml:14:15"), std::string::npos) << what;
      EXPECT_NE(what.find("auto"), std::string::npos) << what;
    }
  }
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
