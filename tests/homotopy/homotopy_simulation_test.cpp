// Closed-loop runs of the homotopy controller (homotopy_simulation.hpp) on the fold of Sec. 2
// and the MIMO example of Sec. 5.1: plain FL fails at the limit point, the homotopy law
// reaches the root, Theorem 1's claim 1 along the run, the orientation of τ (eq. (14)), the
// core law against the runtime's, and "λ never arrives" as a status.
#include "stabilis/homotopy/homotopy_simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "homotopy_fixtures.hpp"
#include "stabilis/homotopy/homotopy_problem.hpp"
#include "stabilis/homotopy/linearizing_law.hpp"
#include "stabilis/runtime/homotopy_law.hpp"

namespace stabilis::homotopy {
namespace {

const double kFoldRoot = -1.3247179572447460;  // real root of x³ − x + 1
const double kLimitPoint = 1 / std::sqrt(3.0);

struct Loaded {
  HomotopyProblem problem;
  std::unique_ptr<HomotopySimulator> simulator;
  HomotopyRunOptions options;
};

Loaded Load(const std::string& name) {
  Loaded s;
  s.problem = LoadHomotopyProblem(model::ReadPlantSpec(testing::ProblemPath(name)));
  s.simulator =
      std::make_unique<HomotopySimulator>(s.problem.model, s.problem.fl, s.problem.settings.y_ref);
  s.options = RunOptionsFromSpec(s.problem);
  return s;
}

// The three conditions of eq. (14) at every recorded sample, and no sign flip of τ between
// consecutive samples.
void ExpectOrientedAlongTheRun(const HomotopyRunResult& r) {
  ASSERT_FALSE(r.samples.empty());
  const Eigen::VectorXd* previous = nullptr;
  for (const HomotopySample& s : r.samples) {
    const ControlEvaluation& e = s.control;
    ASSERT_EQ(e.kernel.status, KernelStatus::kOk) << "t = " << s.t;
    EXPECT_LE((e.A * e.kernel.tau).norm(), 1e-12 * e.A.norm()) << "t = " << s.t;
    EXPECT_NEAR(e.kernel.tau.norm(), 1.0, 1e-14) << "t = " << s.t;
    EXPECT_GT(e.det_oriented, 0) << "t = " << s.t;
    if (previous != nullptr) {
      EXPECT_GT(previous->dot(e.kernel.tau), 0.5) << "t = " << s.t;
    }
    previous = &e.kernel.tau;
  }
}

TEST(HomotopySimulation, PlainFeedbackLinearizationFailsAtTheFold) {
  Loaded s = Load("fold_scalar");
  s.options.start_mode = ControlMode::kPlain;
  s.options.t_final = 2;
  const HomotopyRunResult r = s.simulator->Run(s.options);
  EXPECT_EQ(r.status, HomotopyRunStatus::kSingularDecoupling) << r.BriefReport();
  // ẏ = −y from y(0) = 1 until h'(x) = 0 at x = 1/√3, where y = 1 − 2/(3√3).
  const double t_fail = -std::log(1 - 2 / (3 * std::sqrt(3.0)));
  EXPECT_NEAR(r.x_end(0), kLimitPoint, 1e-4) << r.message;
  EXPECT_NEAR(r.t_end, t_fail, 1e-3) << r.message;
  EXPECT_NE(r.message.find("plain feedback linearization fails"), std::string::npos);
  std::cout << "[measured] plain FL on the fold: " << r.BriefReport() << "\n";
}

TEST(HomotopySimulation, FoldReachesTheRealRoot) {
  Loaded s = Load("fold_scalar");
  s.options.t_final = 8;
  const HomotopyRunResult r = s.simulator->Run(s.options);
  ASSERT_EQ(r.status, HomotopyRunStatus::kArrived) << r.BriefReport();
  EXPECT_TRUE(r.arrived);
  EXPECT_EQ(r.Lambda_end(0), 1.0);
  EXPECT_NEAR(r.x_end(0), kFoldRoot, 1e-6);
  EXPECT_NEAR(r.y_end(0), 0.0, 1e-6);
  EXPECT_LT(r.landing_snap, 1e-6);
  // The path passes both limit points of h (x = ±1/√3, where plain FL fails) with τ oriented
  // and continuous. On H = (1 − λ)(x − 1) + λ h(x) = 0 (no drift: η = x − 1) the curve is
  // λ(x) = (1 − x)/(x³ − 2x + 2) with dλ/dx = x²(2x − 3)/(x³ − 2x + 2)²: λ is monotone and
  // its only stationary point is the inflection x = 0, where a_u = λ h'(x) + 1 − λ ∝ τ_λ
  // touches 0 without changing sign.
  double x_min = 1e300, a_min = 1e300, a_max = -1e300, x_at_a_min = 0;
  for (const auto& sample : r.samples) {
    x_min = std::min(x_min, sample.x(0));
    if (sample.control.A(0, 0) < a_min) x_at_a_min = sample.x(0);
    a_min = std::min(a_min, sample.control.A(0, 0));
    a_max = std::max(a_max, sample.control.A(0, 0));
  }
  EXPECT_LT(x_min, -kLimitPoint);
  EXPECT_GE(a_min, -1e-9);
  EXPECT_LT(a_min, 1e-3 * a_max);
  EXPECT_NEAR(x_at_a_min, 0.0, 1e-2);
  ExpectOrientedAlongTheRun(r);
  std::cout << "[measured] fold, alpha = 1: " << r.BriefReport()
            << "; |x_end - root| = " << std::fabs(r.x_end(0) - kFoldRoot) << ", landing snap "
            << r.landing_snap << "\n";
}

// Theorem 1, claim 1: H^(r) = v. Instantaneously (eq. (18)): ‖A[u; w] + B − v‖ at rounding
// level. Integrated: with v = −c₀H, H(t) = H(0) e^{−c₀ t}; from z(0) = 0 (the theorem) H ≡ 0,
// and from z(0) = 0.3 (H(0) = 0.3) the recorded H must follow the exponential to integration
// accuracy, through the homotopy, the landing and the plain law alike.
TEST(HomotopySimulation, TheLoopIsLinearInH) {
  Loaded s = Load("fold_scalar");
  s.options.t_final = 8;
  HomotopyRunResult r = s.simulator->Run(s.options);
  ASSERT_EQ(r.status, HomotopyRunStatus::kArrived) << r.BriefReport();
  EXPECT_LT(r.max_law_residual, 1e-13);
  double max_H = 0;
  for (const auto& sample : r.samples) max_H = std::max(max_H, std::fabs(sample.control.H(0)));
  EXPECT_LT(max_H, 1e-7);

  s.options.z0 = Eigen::VectorXd::Constant(1, 0.3);
  r = s.simulator->Run(s.options);
  ASSERT_EQ(r.status, HomotopyRunStatus::kArrived) << r.BriefReport();
  double worst = 0;
  for (const auto& sample : r.samples) {
    const double expected = 0.3 * std::exp(-sample.t);
    worst = std::max(worst, std::fabs(sample.control.H(0) - expected));
  }
  EXPECT_LT(worst / 0.3, 1e-6);
  // The derivative form: the recorded H's slope against the mean v over each output step
  // (second-order accurate), scaled by max |v|; steps containing a mode switch are skipped.
  // Differencing divides the integration error of H (~1e-8 at rtol 1e-9) by the 1 ms step.
  double slope_residual = 0, max_v = 0;
  for (size_t k = 0; k + 1 < r.samples.size(); ++k) {
    const auto& a = r.samples[k];
    const auto& b = r.samples[k + 1];
    max_v = std::max(max_v, std::fabs(a.control.v(0)));
    bool switched = a.mode != b.mode;
    for (const auto& e : r.events) switched = switched || (e.t > a.t && e.t <= b.t);
    if (switched || b.t <= a.t) continue;
    const double slope = (b.control.H(0) - a.control.H(0)) / (b.t - a.t);
    slope_residual =
        std::max(slope_residual, std::fabs(slope - 0.5 * (a.control.v(0) + b.control.v(0))));
  }
  EXPECT_LT(slope_residual / max_v, 1e-4);
  std::cout << "[measured] fold: max |A w + B - v| / scale = " << r.max_law_residual
            << ", H == 0 run: max |H| = " << max_H
            << ", z0 = 0.3 run: max |H - 0.3 e^-t| / 0.3 = " << worst / 0.3
            << ", max |dH/dt - v| / max|v| = " << slope_residual / max_v
            << " (lambda = 1 at t = " << r.t_arrival << ")\n";
}

TEST(HomotopySimulation, MimoExampleReachesZero) {
  Loaded s = Load("mimo_example");
  s.options.t_final = 3;
  const HomotopyRunResult r = s.simulator->Run(s.options);
  ASSERT_EQ(r.status, HomotopyRunStatus::kArrived) << r.BriefReport();
  EXPECT_LT(r.y_end.norm(), 1e-6);
  EXPECT_LT(r.max_law_residual, 1e-12);
  ExpectOrientedAlongTheRun(r);
  std::cout << "[measured] MIMO, alpha = 20, gain 100: " << r.BriefReport()
            << "; |y_end| = " << r.y_end.norm() << ", x_end = " << r.x_end.transpose() << "\n";
}

// Rule 2-3 are bumpless: [u; w] is continuous where the landing starts and where plain FL
// takes over; in plain FL the controller is the plain law of linearizing_law.hpp.
TEST(HomotopySimulation, LandingIsBumplessAndEndsInThePlainLaw) {
  Loaded s = Load("mimo_example");
  s.options.t_final = 1;
  const HomotopyRunResult r = s.simulator->Run(s.options);
  ASSERT_EQ(r.status, HomotopyRunStatus::kArrived) << r.BriefReport();
  ASSERT_EQ(r.events.size(), 2u);
  EXPECT_EQ(r.events[0].to, ControlMode::kLanding);
  EXPECT_EQ(r.events[1].to, ControlMode::kPlain);
  for (const auto& e : r.events) {
    EXPECT_LT(e.control_jump, 1e-6 * r.max_abs_u) << e.reason;
    std::cout << "[measured] MIMO switch at t = " << e.t << " (" << e.reason << "): control jump "
              << e.control_jump << "\n";
  }
  LinearizingLaw plain(s.problem.model, s.problem.fl);
  int compared = 0;
  for (const auto& sample : r.samples) {
    if (sample.mode != ControlMode::kPlain) continue;
    const LinearizingLawResult law = plain.Evaluate(sample.x, sample.control.v);
    ASSERT_EQ(law.status, LinearizingLawStatus::kOk);
    EXPECT_LE((law.u - sample.control.u()).norm(), 1e-12 * (1 + law.u.norm()));
    EXPECT_EQ(sample.control.w(), 0.0);
    ++compared;
  }
  EXPECT_GT(compared, 100);
}

// Rule 4: a measured-output step of −1.5 at t = 4 asks the fold for y = 1.5, which from the
// left branch lies beyond the limit point x = −1/√3: plain FL reaches |u| = u_max there, the
// homotopy restarts at λ = 0 from the current x and lands again on the root of
// x³ − x + 1 = 1.5 (x ≈ 1.19149). Continuing the old curve instead runs off to λ → ∞.
TEST(HomotopySimulation, LeavingPlainFeedbackLinearizationRestartsTheHomotopy) {
  Loaded s = Load("fold_scalar");
  s.options.t_final = 14;
  s.options.output_perturbation = [](double t) {
    return Eigen::VectorXd::Constant(1, t >= 4 ? -1.5 : 0.0);
  };
  const HomotopyRunResult r = s.simulator->Run(s.options);
  ASSERT_EQ(r.status, HomotopyRunStatus::kArrived) << r.BriefReport();
  EXPECT_EQ(r.arrivals, 2);
  EXPECT_EQ(r.restarts_at_zero, 1);
  EXPECT_NEAR(r.x_end(0), 1.1914878, 1e-6);
  EXPECT_NEAR(r.y_end(0), 1.5, 1e-6);
  for (const auto& e : r.events) {
    std::cout << "[measured] fold with step: t = " << e.t << ": " << ControlModeToString(e.from)
              << " -> " << ControlModeToString(e.to) << " (" << e.reason << "), jump "
              << e.control_jump << "\n";
  }
  s.options.switching.reentry = ReentryRule::kContinue;
  const HomotopyRunResult c = s.simulator->Run(s.options);
  EXPECT_EQ(c.status, HomotopyRunStatus::kNotArrivedInTime) << c.BriefReport();
  EXPECT_TRUE(c.arrived);
  EXPECT_EQ(c.arrivals, 1) << c.BriefReport();
  EXPECT_GT(c.lambda_max, 2) << c.BriefReport();
  std::cout << "[measured] fold with step, kContinue: " << c.BriefReport() << "\n";
}

TEST(HomotopySimulation, MimoExampleWithOutputPerturbation) {
  Loaded s = Load("mimo_example");
  s.options.t_final = 3;
  s.options.output_perturbation = [](double t) {
    Eigen::VectorXd dy(2);
    dy << 1, std::sin(20 * t);
    return dy;
  };
  const HomotopyRunResult r = s.simulator->Run(s.options);
  std::cout << "[measured] MIMO with dy = (1, sin 20t): " << r.BriefReport() << "\n";
  for (const auto& e : r.events) {
    std::cout << "  t = " << e.t << ": " << ControlModeToString(e.from) << " -> "
              << ControlModeToString(e.to) << " (" << e.reason << ")\n";
  }
  ASSERT_TRUE(r.arrived) << r.BriefReport();
  // The controller regulates the measured y + Δy: e = y + Δy is the tracking error it sees.
  double max_e1 = 0, max_e2 = 0, max_y = 0;
  for (const auto& sample : r.samples) {
    if (sample.t < r.t_arrival + 0.5) continue;
    max_e1 = std::max(max_e1, std::fabs(sample.y(0) + sample.dy(0)));
    max_e2 = std::max(max_e2, std::fabs(sample.y(1) + sample.dy(1)));
    max_y = std::max(max_y, sample.y.lpNorm<Eigen::Infinity>());
  }
  std::cout << "[measured] after lambda = 1 + 0.5 s: max|y1 + dy1| = " << max_e1
            << ", max|y2 + dy2| = " << max_e2 << ", max|y| = " << max_y << "\n";
  // Plain FL after arrival: (y + Δy)' = v = −100 (y + Δy) + Δy', so e₁ = y₁ + 1 → 0 (the true
  // y₁ → −1: a constant offset of the measurement cannot be told from the output) and
  // e₂ = y₂ + sin 20t → the response of s/(s + 100) to sin 20t, amplitude 20/√(100² + 20²).
  EXPECT_LT(max_e1, 1e-6);
  EXPECT_NEAR(max_e2, 20 / std::sqrt(100.0 * 100 + 20 * 20), 2e-3);
  EXPECT_LT(max_y, 1.0 + 1e-6);
}

// The core law (kernel_direction.hpp, signed minors + complete orthogonal decomposition) and the
// embedded one (runtime::HomotopyLaw, Householder QR of Aᵀ) on the A, B, v of a trajectory.
template <int M>
void ExpectSameLaw(const HomotopyRunResult& r, double alpha) {
  int compared = 0;
  for (const auto& s : r.samples) {
    const ControlEvaluation& e = s.control;
    if (e.mode != ControlMode::kHomotopy) continue;
    double A[M][M + 1], B[M], v[M];
    for (int j = 0; j < M; ++j) {
      for (int i = 0; i <= M; ++i) A[j][i] = e.A(j, i);
      B[j] = e.B(j);
      v[j] = e.v(j);
    }
    runtime::HomotopyLawOutput<M> out{};
    ASSERT_EQ(runtime::HomotopyLaw<M>(A, B, v, alpha, out), runtime::kFaultNone) << "t = " << s.t;
    const Eigen::Map<const Eigen::VectorXd> tau(out.tau, M + 1), w(out.w, M + 1);
    EXPECT_LE((tau - e.kernel.tau).norm(), 1e-12) << "t = " << s.t;
    EXPECT_LE((w - e.control).norm(), 1e-12 * e.control.norm()) << "t = " << s.t;
    ++compared;
  }
  EXPECT_GT(compared, 100);
}

TEST(HomotopySimulation, CoreAndRuntimeLawsAgreeAlongTheRuns) {
  Loaded fold = Load("fold_scalar");
  fold.options.t_final = 4;
  const HomotopyRunResult r1 = fold.simulator->Run(fold.options);
  ASSERT_TRUE(r1.arrived) << r1.BriefReport();
  ExpectSameLaw<1>(r1, fold.options.controller.alpha);
  Loaded mimo = Load("mimo_example");
  mimo.options.t_final = 1;
  const HomotopyRunResult r2 = mimo.simulator->Run(mimo.options);
  ASSERT_TRUE(r2.arrived) << r2.BriefReport();
  ExpectSameLaw<2>(r2, mimo.options.controller.alpha);
}

TEST(HomotopySimulation, SmallAlphaNeverArrives) {
  Loaded s = Load("mimo_example");
  s.options.controller.alpha = 0.5;
  s.options.t_final = 200;
  s.options.output_step = 1e-2;
  const HomotopyRunResult r = s.simulator->Run(s.options);
  std::cout << "[measured] MIMO, alpha = 0.5: " << r.BriefReport() << "\n";

  EXPECT_FALSE(r.arrived);
  EXPECT_TRUE(r.status == HomotopyRunStatus::kNeverArrives ||
              r.status == HomotopyRunStatus::kReturnedToZero)
      << r.BriefReport();
  EXPECT_LT(r.t_end, 200);
}

// Near the threshold (α ≈ 13.1 on the MIMO example) λ hovers just below 1 while x₁ crosses
// the limit point 1/√3 of h₁: slow, not "never" — the rest test must not fire.
TEST(HomotopySimulation, SlowArrivalNearTheThresholdIsNotNever) {
  Loaded s = Load("mimo_example");
  s.options.output_step = 1e-2;
  s.options.t_final = 25;
  s.options.controller.alpha = 13.2;
  const HomotopyRunResult slow = s.simulator->Run(s.options);
  EXPECT_EQ(slow.status, HomotopyRunStatus::kArrived) << slow.BriefReport();
  EXPECT_GT(slow.t_arrival, 10);
  EXPECT_LT(slow.y_end.norm(), 1e-6);
  s.options.controller.alpha = 13.0;
  s.options.t_final = 100;
  const HomotopyRunResult never = s.simulator->Run(s.options);
  EXPECT_EQ(never.status, HomotopyRunStatus::kNeverArrives) << never.BriefReport();
  std::cout << "[measured] MIMO, alpha = 13.2: " << slow.BriefReport()
            << "\n[measured] MIMO, alpha = 13.0: " << never.BriefReport() << "\n";
}

TEST(HomotopySimulation, InvalidOptionsNameTheField) {
  Loaded s = Load("fold_scalar");
  s.options.x0 = Eigen::VectorXd::Zero(2);
  try {
    s.simulator->Run(s.options);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("x0"), std::string::npos) << e.what();
  }
  s.options = RunOptionsFromSpec(s.problem);
  s.options.switching.leave_conditioning = 0.5;  // above enter_conditioning
  EXPECT_THROW(s.simulator->Run(s.options), std::invalid_argument);
  s.options = RunOptionsFromSpec(s.problem);
  s.options.controller.alpha = -1;
  EXPECT_THROW(s.simulator->Run(s.options), std::invalid_argument);
}

}  // namespace
}  // namespace stabilis::homotopy
