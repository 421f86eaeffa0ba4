// The moving form of the robust certificate (issue 23: "if the operating point moves with p, use
// the trimmed point"; certify/moving_equilibrium.hpp). Krawczyk's enclosure against closed forms
// and Newton's points, and the whole design of a pendulum whose trimmed torque holds it at
// 0.5 rad only at the nominal mass: certified about x_e(m), proven by the verifier, and the
// document's equilibrium box, its removal and its displacement each caught when edited.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "stabilis/certify/certified_pick.hpp"
#include "stabilis/certify/moving_equilibrium.hpp"
#include "stabilis/certify/robust_certificate.hpp"
#include "stabilis/certify/verify_design.hpp"
#include "stabilis/pipeline/design_stage.hpp"
#include "stabilis/pipeline/tune_stage.hpp"
#include "stabilis/report/design_json.hpp"
#include "stabilis/report/export.hpp"
#include "stabilis/model/plant_model.hpp"
#include "stabilis/sim/closed_loop.hpp"
#include "stabilis/sim/controller.hpp"

namespace stabilis::pipeline {
namespace {

// ẋ = −x − x³ + u + p with u = −K x (x* = u* = 0): the loop's equilibrium solves (1 + K) x + x³ = p.
certify::ClosedLoopModel CubicLoop(double k, double p_lo, double p_hi) {
  certify::ClosedLoopModel model;
  const GiNaC::symbol x("x"), u("u"), p("p");
  model.x = {x};
  model.u = {u};
  model.f = {-x - GiNaC::pow(x, 3) + u};
  model.f_uncertain = {-x - GiNaC::pow(x, 3) + u + p};
  model.x_star = Eigen::VectorXd::Zero(1);
  model.u_star = Eigen::VectorXd::Zero(1);
  model.K = Eigen::MatrixXd::Constant(1, 1, k);
  model.A_C = Eigen::MatrixXd::Constant(1, 1, -1 - k);
  model.parameters.names = {"p"};
  model.parameters.symbols = {p};
  model.parameters.nominal = Eigen::VectorXd::Zero(1);
  model.parameters.lower = Eigen::VectorXd::Constant(1, p_lo);
  model.parameters.upper = Eigen::VectorXd::Constant(1, p_hi);
  return model;
}

// The root of (1 + K) x + x³ = p by bisection (monotone in x).
double CubicRoot(double k, double p) {
  double lo = -10, hi = 10;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    ((1 + k) * mid + mid * mid * mid < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

TEST(MovingEquilibrium, KrawczykHoldsEveryEquilibriumOfTheBoxAndLittleMore) {
  const double k = 1.0;
  const certify::ClosedLoopModel model = CubicLoop(k, -0.5, 0.5);
  const certify::EquilibriumEnclosure e = certify::EncloseEquilibrium(model, model.parameters);
  ASSERT_TRUE(e.enclosed) << e.detail;
  // x_e is increasing in p: the true range is [x_e(−0.5), x_e(0.5)].
  const double lo = CubicRoot(k, -0.5), hi = CubicRoot(k, 0.5);
  EXPECT_LE(e.lower(0), lo);
  EXPECT_GE(e.upper(0), hi);
  // Krawczyk over the whole box loses the dependence on p: its half-width r is the fixed point of
  // r = |Y F(x̃; P)| + |1 − Y ∂F/∂x(X)| r = 0.25 + 1.5 r³, r = 0.2847, against the true 0.2428.
  EXPECT_LE(e.upper(0) - e.lower(0), 1.18 * (hi - lo));
  EXPECT_GE(e.displacement, std::max(-e.lower(0), e.upper(0)));
  EXPECT_NEAR(e.offset, 0.5, 1e-12);  // sup |f(x*, u*; p)| = sup |p|
  // Newton's point at interior parameters, against the closed form.
  const certify::LoopEquilibrium loop(model);
  for (double p : {-0.5, -0.1, 0.0, 0.3, 0.5}) {
    bool converged = false;
    const Eigen::VectorXd x = loop.At(Eigen::VectorXd::Constant(1, p), &converged);
    EXPECT_TRUE(converged);
    EXPECT_NEAR(x(0), CubicRoot(k, p), 1e-14) << p;
    EXPECT_GE(x(0), e.lower(0));
    EXPECT_LE(x(0), e.upper(0));
  }
}

TEST(MovingEquilibrium, ALoopWithoutAUniqueEquilibriumIsNotEnclosed) {
  // K = −1: F(x; p) = −x³ + p has ∂F/∂x = 0 at x = 0 (p = 0), where Newton's method starts.
  certify::ClosedLoopModel model = CubicLoop(-1.0, -0.5, 0.5);
  const certify::EquilibriumEnclosure e = certify::EncloseEquilibrium(model, model.parameters);
  EXPECT_FALSE(e.enclosed);
  EXPECT_FALSE(e.detail.empty());
  EXPECT_TRUE(std::isinf(e.displacement));
  // The moving form then proves nothing (no bound is finite), rather than a fixed-form claim.
  model.moving_equilibrium = true;
  const certify::RemainderBounder bounder(model, Eigen::MatrixXd::Identity(1, 1));
  const certify::DeltaBound d = bounder.Prove(1e-4);
  EXPECT_FALSE(d.bounded);
  EXPECT_NE(d.detail.find("moving equilibrium"), std::string::npos) << d.detail;
}

TEST(MovingEquilibrium, TheRemainderHasNoConstantTermAndTheLinearPartIsAtTheEquilibrium) {
  const double k = 1.0;
  certify::ClosedLoopModel model = CubicLoop(k, -0.5, 0.5);
  const Eigen::MatrixXd R = Eigen::MatrixXd::Identity(1, 1);
  // The fixed form carries sup |p| = 0.5 in δ̄; the moving form only the second-order term,
  // which vanishes with the level.
  const certify::RemainderBounder fixed(model, R);
  model.moving_equilibrium = true;
  const certify::RemainderBounder moving(model, R);
  EXPECT_GE(fixed.Prove(1e-6).value, 0.5);
  const certify::DeltaBound small = moving.Prove(1e-6);
  ASSERT_TRUE(small.bounded) << small.detail;
  // |δ(e; p)| = |3 x_e e² + e³| ≤ (3·0.25 + 0.001)·1e-6 on |e| ≤ 1e-3.
  EXPECT_LE(small.value, 1e-6);
  EXPECT_GE(small.value, 0.7295e-6);  // the true sup: 3·x_e(0.5)·1e-6 + 1e-9, x_e(0.5) = 0.24283
  // A_C(p) = −(1 + K) − 3 x_e(p)² at the loop's equilibrium; with ψ = 1 and R = 1,
  // λ_min(S′(p), R) = −2 A_C(p) − ψ = 3 + 6 x_e(p)², whose infimum over the box is 3 (p = 0). The
  // bound over the box of x_e (not subdivided) may lose its x_e² ≥ 0, never more.
  const certify::RobustLinearBound linear = certify::BoundRobustLinear(model, R, 1.0, model.parameters);
  ASSERT_TRUE(linear.bounded) << linear.detail;
  EXPECT_LE(linear.phi_lower, 3.0);
  EXPECT_GE(linear.phi_lower, 3.0 - 6 * 0.26 * 0.26);
  EXPECT_NEAR(linear.phi_upper, 3.0, 1e-9);  // the nominal point p = 0, where x_e = 0
}

// The pendulum of tests/cli/specs/pendulum_mass_range.yaml, designed once.
struct MovingPendulum : ::testing::Test {
  static void SetUpTestSuite() {
    plant = new LoadedPlant(
        LoadPlant(std::string(STABILIS_SOURCE_DIR) + "/tests/cli/specs/pendulum_mass_range.yaml", true));
    outcome = new DesignOutcome(ComputeDesign(*plant, {}));
  }
  static void TearDownTestSuite() {
    delete outcome;
    delete plant;
  }
  static nlohmann::json Document() { return report::DesignArtifactToJson(outcome->artifact); }
  static certify::verify::DesignVerification Verify(const nlohmann::json& doc) {
    const report::DesignArtifact parsed = report::DesignArtifactFromText(doc.dump(), "moving.json");
    return certify::verify::VerifyDesign(plant->spec, report::ClaimOf(parsed, "moving.json"));
  }
  static std::string Failing(const certify::verify::DesignVerification& v) {
    for (const auto& check : v.report.checks) {
      if (check.outcome != certify::verify::Outcome::kProven) return check.name + ": " + check.detail;
    }
    return "";
  }
  static LoadedPlant* plant;
  static DesignOutcome* outcome;
};
LoadedPlant* MovingPendulum::plant = nullptr;
DesignOutcome* MovingPendulum::outcome = nullptr;

TEST_F(MovingPendulum, CertifiedAboutTheLoopsOwnEquilibriumWhereTheFixedFormFails) {
  ASSERT_TRUE(outcome->certificate.has_value());
  const certify::Certificate& c = *outcome->certificate;
  ASSERT_TRUE(c.certified) << c.message;
  ASSERT_TRUE(c.robust && c.robust->equilibrium);
  const certify::MovingEquilibriumRecord& e = *c.robust->equilibrium;
  // f(x*, u*; m) = τ* (1/(m l²) − 1/(m0 l²)): at m = 0.45, τ* = m0 g l sin 0.5.
  const double tau = 0.5 * 9.81 * 0.3 * std::sin(0.5);
  EXPECT_NEAR(c.robust->residual_norm, tau * (1 / (0.45 * 0.09) - 1 / (0.5 * 0.09)), 1e-6);
  // The fixed form cannot hold it: δ̄ ≥ 1.74 against the nominal certificate's δ̄ budget.
  EXPECT_LT(c.delta_bar, c.robust->residual_norm);
  // Each plant's own equilibrium, by simulation from x* (not Newton's): inside the proven box.
  for (double m : {0.45, 0.5, 0.55}) {
    const model::PlantModel p(plant->spec.AtUncertainValues({m}));
    const sim::ClosedLoopSimulator simulator(p, outcome->artifact.x_star);
    sim::SimulationOptions o;
    o.t_final = 20;
    o.record = true;
    const report::DesignLimits limits = outcome->artifact.LimitsOrNone();
    sim::RuntimeStateFeedback controller({outcome->artifact.controller.K, outcome->artifact.x_star,
                                          outcome->artifact.u_star, limits.u_min, limits.u_max, limits.rate_limit, 0.0});
    const sim::SimulationResult r = simulator.Run(controller, outcome->artifact.x_star, o, 1);
    ASSERT_EQ(r.status, sim::SimulationResult::Status::kOk) << r.message;
    const std::size_t last = r.trajectory.size() - 1;
    for (int k = 0; k < 2; ++k) {
      const double shift = r.trajectory.X(last, k) - outcome->artifact.x_star(k);
      EXPECT_GE(shift, e.lower(k) - 1e-9) << "m = " << m;
      EXPECT_LE(shift, e.upper(k) + 1e-9) << "m = " << m;
    }
  }
  // The angle moves by up to τ*·Δ(1/m)/(l² K_θ): a few hundredths of a radian, inside the region.
  EXPECT_GT(e.displacement, 0.01);
  EXPECT_LT(e.displacement, c.region_radius);
}

TEST_F(MovingPendulum, TheVerifierProvesItCatchesEachEditOfTheEquilibriumAndTheHeaderSaysSo) {
  const nlohmann::json honest = Document();
  ASSERT_TRUE(honest["certificate"]["robust"].contains("equilibrium"));
  const certify::verify::DesignVerification v = Verify(honest);
  EXPECT_TRUE(v.report.verified()) << Failing(v);
  // The direct decrease proof is claimed about x_e(p) too, and proven for every p of the box.
  ASSERT_TRUE(honest["certificate"].contains("decrease"));
  EXPECT_GT(honest["certificate"]["decrease"]["c"].get<double>(), 10 * honest["certificate"]["region"]["c"].get<double>());
  bool decrease_proven = false;
  for (const auto& check : v.report.checks) {
    if (check.name == "decrease: the Jacobian condition over Omega_c") {
      decrease_proven = check.outcome == certify::verify::Outcome::kProven &&
                        check.detail.find("every p in the box") != std::string::npos &&
                        check.detail.find("z_e(p) + Me") != std::string::npos;
    }
  }
  EXPECT_TRUE(decrease_proven);
  // Beyond the Jacobian condition's level, the shell about x_e(p) (the shift over its proven box),
  // which takes the level from 37 to 89 (0.28 of the falsification level), proven by the verifier.
  const nlohmann::json& decrease = honest["certificate"]["decrease"];
  ASSERT_GT(decrease["inner_c"].get<double>(), 0.0);
  EXPECT_GT(decrease["c"].get<double>(), 2 * decrease["inner_c"].get<double>());
  EXPECT_GE(decrease["c"].get<double>(), 0.25 * honest["certificate"]["region"]["falsification_c"].get<double>())
      << "issue 21's target";
  bool shell_proven = false;
  for (const auto& check : v.report.checks) {
    if (check.detail.find("f(z_e(p) + Me; p) - f(z_e(p); p)") != std::string::npos) {
      shell_proven = check.outcome == certify::verify::Outcome::kProven;
    }
  }
  EXPECT_TRUE(shell_proven) << v.report.FullReport();
  // The box shrunk so that it misses the equilibria of the light bob: Krawczyk's test fails.
  nlohmann::json shrunk = honest;
  auto& e = shrunk["certificate"]["robust"]["equilibrium"];
  e["upper"][0] = 0.5 * e["upper"][0].get<double>();
  const certify::verify::DesignVerification s = Verify(shrunk);
  EXPECT_FALSE(s.report.verified());
  EXPECT_NE(Failing(s).find("moving equilibrium"), std::string::npos) << Failing(s);
  // The section dropped: the claim is about x* again, and δ̄ does not cover the offset.
  nlohmann::json dropped = honest;
  dropped["certificate"]["robust"].erase("equilibrium");
  const certify::verify::DesignVerification d = Verify(dropped);
  EXPECT_FALSE(d.report.verified());
  // The displacement understated.
  nlohmann::json understated = honest;
  understated["certificate"]["robust"]["equilibrium"]["displacement"] =
      0.5 * honest["certificate"]["robust"]["equilibrium"]["displacement"].get<double>();
  const certify::verify::DesignVerification u = Verify(understated);
  EXPECT_FALSE(u.report.verified());
  EXPECT_NE(Failing(u).find("displacement"), std::string::npos) << Failing(u);
  // The exported header says the region is about the loop's own equilibrium.
  const std::string header = report::ExportDesign({&outcome->artifact, "0", "test"}, report::ExportFormat::kCHeader);
  EXPECT_NE(header.find("e = x - x_e(p)"), std::string::npos);
  EXPECT_EQ(header.find("e = x - x_star"), std::string::npos);
  EXPECT_NE(header.find("|x_e(p) - x_star| <="), std::string::npos);
}


// The certified gain pick scores its candidates as `design` certifies them: about x*, then about
// x_e(p). On this spec no candidate is certified about x* (the offset is ≥ 1.7 rad/s² for every K),
// so a pick that tried the form about x* alone would find no certified point at all.
// The pendulum's spec and its gains without a certificate (the tests below need no design's).
LoadedPlant Pendulum() {
  return LoadPlant(std::string(STABILIS_SOURCE_DIR) + "/tests/cli/specs/pendulum_mass_range.yaml", true);
}

// A short margin pick (24 evaluations, no restarts) with gains in [0, 100].
certify::CertifiedPickOptions MarginPick() {
  certify::CertifiedPickOptions options;
  options.objective = certify::CertifiedObjective::kMaxRobustMargin;
  options.bounds.gain_lower = 0;
  options.bounds.gain_upper = 100;
  options.max_evaluations = 24;
  options.restarts = 0;
  return options;
}

TEST(MovingPendulumPick, TheCertifiedPickScoresItsCandidatesAboutTheLoopsOwnEquilibrium) {
  const LoadedPlant loaded = Pendulum();
  const LoadedPlant* plant = &loaded;
  DesignRequest gains_only;
  gains_only.certificate = false;
  const DesignOutcome designed = ComputeDesign(loaded, gains_only);
  const certify::CertifiedPickOptions options = MarginPick();
  const design::Design& d = designed.design;
  const double psi = 0.0;  // ψ_max/2 at the start
  const certify::CertifiedPickResult r = certify::PickCertifiedGains(
      MakeClosedLoopModel(*plant, d), plant->lin.A, plant->lin.B, d.mask, d.K, psi, Eigen::MatrixXd::Identity(2, 2),
      options);
  ASSERT_TRUE(r.certificate.certified) << r.message;
  ASSERT_TRUE(r.certificate.robust && r.certificate.robust->equilibrium) << "not the moving form";
  // The returned point is certified on the spec's box, so its margin is at least 1 (the design's
  // own ψ with S = I is not: its R is a common one from the semidefinite search, which the pick
  // does not run per candidate).
  EXPECT_GE(r.objective_after, 1.0) << r.message;
  EXPECT_GE(r.objective_after, r.objective_before) << r.message;
  // The returned certificate holds on the spec's box about x_e(p) for the returned K.
  certify::ClosedLoopModel loop = MakeClosedLoopModel(*plant, d);
  loop.K = r.K;
  loop.A_C = plant->lin.A - plant->lin.B * r.K;
  loop.moving_equilibrium = true;
  certify::CertificateOptions o;
  o.psi = r.psi;
  o.estimate = false;
  o.common_lyapunov = certify::CertificateOptions::CommonSearch::kOff;
  EXPECT_TRUE(certify::CertifyClosedLoop(loop, Eigen::MatrixXd::Identity(2, 2), o).certified);
}

// The pick with a bound on where the loop rests: the unconstrained pick's proven shift of θ_e(m)
// from x*, halved, is a limit it must then meet, proven by the enclosure of the returned K and
// holding at Newton's equilibria of the lightest and heaviest bob.
TEST(MovingPendulumPick, ShiftLimitsBoundWhereThePickedLoopRestsOverTheBox) {
  const LoadedPlant loaded = Pendulum();
  DesignRequest gains_only;
  gains_only.certificate = false;
  const design::Design d = ComputeDesign(loaded, gains_only).design;
  const certify::ClosedLoopModel model = MakeClosedLoopModel(loaded, d);
  certify::CertifiedPickOptions options = MarginPick();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(2, 2);
  const auto pick = [&](const certify::CertifiedPickOptions& o) {
    return certify::PickCertifiedGains(model, loaded.lin.A, loaded.lin.B, d.mask, d.K, 0.0, I, o);
  };
  const auto theta_shift = [&](const Eigen::MatrixXd& K) {
    certify::ClosedLoopModel loop = model;
    loop.K = K;
    loop.A_C = loaded.lin.A - loaded.lin.B * K;
    const certify::EquilibriumEnclosure e = certify::EncloseEquilibrium(loop, loop.parameters);
    EXPECT_TRUE(e.enclosed) << e.detail;
    return std::max(-e.lower(0), e.upper(0));
  };
  const certify::CertifiedPickResult free = pick(options);
  ASSERT_TRUE(free.certificate.certified) << free.message;
  EXPECT_EQ(free.equilibrium_shift.size(), 0);  // not asked for
  const double free_shift = theta_shift(free.K);
  ASSERT_GT(free_shift, 0.0);

  options.equilibrium_shift_limits = Eigen::Vector2d(0.5 * free_shift, std::numeric_limits<double>::infinity());
  const certify::CertifiedPickResult held = pick(options);
  ASSERT_TRUE(held.certificate.certified) << held.message;
  ASSERT_EQ(held.equilibrium_shift.size(), 2);
  EXPECT_LE(held.equilibrium_shift(0), 0.5 * free_shift) << held.message;
  EXPECT_LE(theta_shift(held.K), 0.5 * free_shift * (1 + 1e-12));
  EXPECT_NE(held.message.find("theta"), std::string::npos) << held.message;
  certify::ClosedLoopModel loop = model;
  loop.K = held.K;
  loop.A_C = loaded.lin.A - loaded.lin.B * held.K;
  const certify::LoopEquilibrium rest(loop);
  for (double m : {loop.parameters.lower(0), loop.parameters.upper(0)}) {
    bool converged = false;
    const Eigen::VectorXd x_e = rest.At(Eigen::VectorXd::Constant(1, m), &converged);
    ASSERT_TRUE(converged);
    EXPECT_LE(std::abs(x_e(0) - loop.x_star(0)), held.equilibrium_shift(0)) << m;
  }

  // A limit no gain within the bounds meets: nothing is returned as certified.
  options.equilibrium_shift_limits(0) = 1e-9;
  const certify::CertifiedPickResult none = pick(options);
  EXPECT_FALSE(none.certificate.certified);
  EXPECT_NE(none.message.find("shift limits"), std::string::npos) << none.message;
}

// `tune --param psi` searches ψ about x_e(p) when no ψ certifies the form about x* (none does
// here), and the tuned design is certified and verified about x_e(p) like `design`'s.
TEST(MovingPendulumTune, TuningPsiSearchesAboutTheLoopsOwnEquilibriumWhenTheFixedFormHasNone) {
  const LoadedPlant plant = Pendulum();
  TuneRequest request;
  request.parameter = TuneParameter::kPsi;
  const TuneOutcome tuned = TuneDesign(plant, request);
  ASSERT_TRUE(tuned.psi && tuned.psi->ok) << (tuned.psi ? tuned.psi->message : "no psi search");
  ASSERT_TRUE(tuned.ok()) << (tuned.certificate ? tuned.certificate->message : "no certificate");
  EXPECT_TRUE(tuned.certificate->robust && tuned.certificate->robust->equilibrium);
  EXPECT_DOUBLE_EQ(tuned.certificate->psi, tuned.psi->psi_best);
  const report::DesignArtifact parsed =
      report::DesignArtifactFromText(report::DesignArtifactToJson(tuned.artifact).dump(), "tuned.json");
  const certify::verify::DesignVerification v = certify::verify::VerifyDesign(plant.spec, report::ClaimOf(parsed, "tuned.json"));
  EXPECT_TRUE(v.report.verified()) << v.report.first_failure;
}

}  // namespace
}  // namespace stabilis::pipeline
