// The robust certificate through the design stage (issue 23): a spec with parameter ranges gets a
// certificate for every parameter in the box. Checked here against the plant re-linearised at
// parameter values written into the spec (an independent path: the spec reader and the
// linearisation at a nominal point, not the branch and bound), and against closed forms.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "stabilis/certify/lyapunov.hpp"
#include "stabilis/certify/robust_certificate.hpp"
#include "stabilis/certify/verify_design.hpp"
#include "stabilis/pipeline/design_stage.hpp"
#include "stabilis/pipeline/tune_stage.hpp"
#include "stabilis/report/design_json.hpp"
#include "stabilis/report/export.hpp"

namespace stabilis::pipeline {
namespace {

std::string ReadProblem(const std::string& name) {
  std::ifstream in(std::string(STABILIS_SOURCE_DIR) + "/problems/" + name);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string ReplaceOnce(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

// The fuel cell with VA, VC and Tm within 10 % (the issue's seed case), or with those three
// parameters set to the given values and no ranges.
const char* kTm = "Tm:  {value: 353, unit: K}";
const char* kVA = "VA:  {value: 6.495, unit: cm2}";
const char* kVC = "VC:  {value: 12.96, unit: cm2}";
std::string RobustFuelCell() {
  std::string s = ReadProblem("fuel_cell_certified.yaml");
  s = ReplaceOnce(s, kTm, "Tm:  {value: 353, unit: K, tolerance: 10%}");
  s = ReplaceOnce(s, kVA, "VA:  {value: 6.495, unit: cm2, tolerance: 10%}");
  return ReplaceOnce(s, kVC, "VC:  {value: 12.96, unit: cm2, tolerance: 10%}");
}
std::string Digits(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", x);
  return text;
}
std::string FuelCellAt(const Eigen::Vector3d& p) {  // (Tm, VA, VC)
  std::string s = ReadProblem("fuel_cell_certified.yaml");
  s = ReplaceOnce(s, kTm, "Tm:  {value: " + Digits(p(0)) + ", unit: K}");
  s = ReplaceOnce(s, kVA, "VA:  {value: " + Digits(p(1)) + ", unit: cm2}");
  return ReplaceOnce(s, kVC, "VC:  {value: " + Digits(p(2)) + ", unit: cm2}");
}

// λ_min(S′(p), R) with A, B of the plant whose spec has p written in (not the robust code path).
double PhiAt(const Eigen::Vector3d& p, const Eigen::MatrixXd& K, const Eigen::MatrixXd& R, double psi) {
  const LoadedPlant plant = LoadPlant(model::ParsePlantSpec(FuelCellAt(p), "at_p.yaml"), true);
  const Eigen::MatrixXd A_C = plant.lin.A - plant.lin.B * K;
  const Eigen::MatrixXd S = -(A_C.transpose() * R + R * A_C + psi * R);
  return Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (S + S.transpose()), R, Eigen::EigenvaluesOnly)
      .eigenvalues()(0);
}

struct RobustFixture : ::testing::Test {
  static void SetUpTestSuite() {
    plant = new LoadedPlant(LoadPlant(model::ParsePlantSpec(RobustFuelCell(), "robust.yaml"), true));
    outcome = new DesignOutcome(ComputeDesign(*plant, {}));
  }
  static void TearDownTestSuite() {
    delete outcome;
    delete plant;
  }
  static LoadedPlant* plant;
  static DesignOutcome* outcome;
};
LoadedPlant* RobustFixture::plant = nullptr;
DesignOutcome* RobustFixture::outcome = nullptr;

// The fixture's tests run as one ctest entry, designing once (tests/CMakeLists.txt,
// STABILIS_SHARED_SETUP_SUITES_pipeline); a test that needs only the spec does not use the fixture.
TEST(RobustBox, TheBoxIsTheSpecsRanges) {
  const LoadedPlant loaded = LoadPlant(model::ParsePlantSpec(RobustFuelCell(), "robust.yaml"), true);
  const LoadedPlant* plant = &loaded;
  const certify::ParameterBox box = UncertainParameterBox(plant->spec);
  ASSERT_EQ(box.names, (std::vector<std::string>{"Tm", "VA", "VC"}));
  EXPECT_LE(box.lower(0), 317.7);
  EXPECT_GT(box.lower(0), 317.7 * (1 - 1e-15));
  EXPECT_GE(box.upper(2), 14.256);
  EXPECT_LT(box.upper(2), 14.256 * (1 + 1e-15));
  EXPECT_EQ(box.nominal(1), 6.495);
}

TEST_F(RobustFixture, CertifiedForTheBoxWithPhiBelowEveryPointsValue) {
  ASSERT_TRUE(outcome->certificate);
  const certify::Certificate& c = *outcome->certificate;
  ASSERT_TRUE(c.certified) << c.message;
  ASSERT_TRUE(c.robust);
  EXPECT_LT(c.phi, c.robust->phi_nominal);
  EXPECT_LE(c.phi, c.robust->linear.phi_lower);
  // Converged: the bound is within the requested gap of the smallest value found.
  EXPECT_LE(c.robust->linear.phi_upper - c.robust->linear.phi_lower, 1.01e-3 * c.robust->linear.phi_upper);
  // At the vertices and at seeded random points of the box, φ is below λ_min(S′(p), R) computed
  // from the plant linearised with p written into the spec.
  const certify::ParameterBox& box = c.robust->box;
  std::vector<Eigen::Vector3d> points;
  for (int v = 0; v < 8; ++v) {
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k) p(k) = (v >> k) & 1 ? box.upper(k) * (1 - 1e-15) : box.lower(k) * (1 + 1e-15);
    points.push_back(p);
  }
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0, 1);
  for (int i = 0; i < 12; ++i) {
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k) p(k) = box.lower(k) + unit(rng) * (box.upper(k) - box.lower(k));
    points.push_back(p);
  }
  double smallest = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& p : points) {
    const double value = PhiAt(p, outcome->design.K, c.R, c.psi);
    EXPECT_LE(c.phi, value) << p.transpose();
    smallest = std::min(smallest, value);
  }
  // The worst vertex (Tm low, VA low, VC high: the slowest loop) is within 0.2 % of the claim.
  EXPECT_LT(smallest, c.phi * 1.002);
}

TEST_F(RobustFixture, DeltaBarCoversTheRemainderAtEveryParameter) {
  const certify::Certificate& c = *outcome->certificate;
  ASSERT_TRUE(c.certified);
  const certify::ParameterBox& box = c.robust->box;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(0, 1);
  std::normal_distribution<double> normal(0, 1);
  const Eigen::LLT<Eigen::MatrixXd> llt(c.R);
  const Eigen::MatrixXd K = outcome->design.K;
  double worst = 0;
  for (int i = 0; i < 6; ++i) {
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k) p(k) = box.lower(k) + unit(rng) * (box.upper(k) - box.lower(k));
    const LoadedPlant at_p = LoadPlant(model::ParsePlantSpec(FuelCellAt(p), "at_p.yaml"), true);
    const Eigen::MatrixXd A_C = at_p.lin.A - at_p.lin.B * K;
    for (int j = 0; j < 20; ++j) {
      // e on the boundary of Ω_c: eᵀRe = c.
      Eigen::VectorXd w(3);
      for (int k = 0; k < 3; ++k) w(k) = normal(rng);
      const Eigen::VectorXd e =
          llt.matrixU().solve(w / w.norm()) * std::sqrt(c.region_c) * (1 - 1e-12);
      GiNaC::exmap point;
      for (int k = 0; k < 3; ++k) point[at_p.model->x()[static_cast<std::size_t>(k)]] = at_p.point.x(k) + e(k);
      const Eigen::VectorXd u = at_p.point.u - K * e;
      for (int k = 0; k < 3; ++k) point[at_p.model->u()[static_cast<std::size_t>(k)]] = u(k);
      Eigen::VectorXd f(3);
      for (int k = 0; k < 3; ++k) {
        f(k) = GiNaC::ex_to<GiNaC::numeric>(at_p.model->f()[static_cast<std::size_t>(k)].subs(point).evalf()).to_double();
      }
      // ‖δ‖ with the state disturbance aligned with the remainder is at least this.
      const double delta = (f - A_C * e).norm() + plant->spec.uncertainty.state_norm;
      EXPECT_LE(delta, c.delta_bar) << p.transpose();
      worst = std::max(worst, delta);
    }
  }
  // The bound is not vacuous: the sampled boundary reaches a fair share of it.
  EXPECT_GT(worst, 0.2 * c.delta_bar) << worst << " of " << c.delta_bar;
}

TEST_F(RobustFixture, TheMarginHoldsBelowAndFailsAboveAndACommonRPerScaleExtendsIt) {
  const certify::Certificate& c = *outcome->certificate;
  ASSERT_TRUE(c.robust && c.robust->margin);
  const certify::RobustMargin& m = *c.robust->margin;
  EXPECT_GT(m.margin, 1.0);
  EXPECT_FALSE(m.at_least);
  EXPECT_GT(m.failed_at, m.margin);
  EXPECT_LT(m.failed_at, m.margin * 1.01);
  EXPECT_FALSE(m.limiting_parameter.empty());
  ASSERT_EQ(m.parameter_margins.size(), 3u);
  for (double each : m.parameter_margins) EXPECT_GE(each, m.margin * 0.99);
  // Re-certified with the same K and ψ on the scaled boxes (no prover: the designer's proof).
  certify::ClosedLoopModel model = MakeClosedLoopModel(*plant, outcome->design);
  certify::CertificateOptions options;
  options.psi = c.psi;
  options.common_lyapunov = certify::CertificateOptions::CommonSearch::kOff;  // the margin is the same R's: no search for another
  model.parameters = c.robust->box.Scaled(0.95 * m.margin);
  EXPECT_TRUE(certify::CertifyClosedLoop(model, c.S, options).certified);
  model.parameters = c.robust->box.Scaled(1.05 * m.failed_at);
  EXPECT_FALSE(certify::CertifyClosedLoop(model, c.S, options).certified);

  // A common R searched per scale extends it. With the R of S = I the margin of these gains is
  // about 4x the ±10 % ranges; a common R found by the semidefinite program for each scaled box
  // reaches 5.43x (ψ stays the pick's: it is given).
  ASSERT_TRUE(c.robust->margin->common);
  const certify::CommonRobustMargin& common = *c.robust->margin->common;
  EXPECT_GT(common.margin, 1.3 * c.robust->margin->margin);
  EXPECT_GE(common.margin, 5.0);
  EXPECT_LT(common.margin, 5.9);
  EXPECT_GT(common.failed_at, common.margin);
}

TEST_F(RobustFixture, DesignJsonCarriesTheRobustPartAndReadsBack) {
  const nlohmann::json j = report::DesignArtifactToJson(outcome->artifact);
  ASSERT_TRUE(j["certificate"].contains("robust"));
  EXPECT_EQ(j["certificate"]["robust"]["parameters"].size(), 3u);
  EXPECT_EQ(j["certificate"]["robust"]["parameters"][0]["name"], "Tm");
  const report::DesignArtifact back = report::DesignArtifactFromJson(j, "robust.json");
  EXPECT_EQ(report::DesignArtifactToJson(back), j);
  // And `design` says it in words.
  const std::string text = DesignOutcomeToText(*outcome, *plant);
  EXPECT_NE(text.find("robust: for every parameter in Tm in [317.7, 388.3]"), std::string::npos) << text;
  EXPECT_NE(text.find("margin: "), std::string::npos) << text;
}

// The closed form: ẋ = −a x + b u with u = −k x; A_C(a, b) = −a − b k, so with R from the nominal
// values λ_min(S′(p), R) = 2(a + b k) − ψ and φ_P = 2(a_lo + b_lo k) − ψ, at (a_lo, b_lo).
TEST(RobustLinearClosedForm, ScalarPlantGivesItsLowerCorner) {
  const std::string text = R"(stabilis: 1
name: scalar
parameters:
  a: {value: 2, range: [1.5, 3]}
  b: {value: 1, tolerance: 20%}
  c: a*b
states: [x]
inputs: [u]
dynamics:
  x: -a*x + b*u + c*x^2 - c*x^2
operating_point:
  states: [0]
  inputs: [0]
controller:
  gains: {u: {x: 4}}
certificate:
  psi: 1
)";
  const LoadedPlant plant = LoadPlant(model::ParsePlantSpec(text, "scalar.yaml"), true);
  const DesignOutcome o = ComputeDesign(plant, {});
  ASSERT_TRUE(o.certificate && o.certificate->robust);
  const certify::RobustLinearBound& b = o.certificate->robust->linear;
  const double truth = 2 * (1.5 + 0.8 * 4) - 1;
  EXPECT_LE(b.phi_lower, truth);
  EXPECT_GT(b.phi_lower, truth * (1 - 1e-9));
  EXPECT_NEAR(b.worst_point(0), 1.5, 1e-12);
  EXPECT_NEAR(b.worst_point(1), 0.8, 1e-12);
  EXPECT_NEAR(o.certificate->robust->phi_nominal, 2 * (2 + 4) - 1, 1e-6);
}

// A stiffness known within ±33 % (k in [4, 8], ẍ + ẋ + (k + 4)x = u − 4x… with K = [4, 0]): at
// ψ = 1/4 the R of S = I fails at k = 8, and a common R exists (closed-loop A_C(k) = [[0, 1],
// [−(k + 4), −1]], affine in k, so the LMIs at the two vertices hold on the whole box; the largest
// common shift is about 0.36 by tests/certify/common_lyapunov_test.cpp's grid).
std::string SpringSpec(const std::string& range, const std::string& certificate) {
  return "stabilis: 1\n"
         "name: spring\n"
         "parameters:\n"
         "  k: {value: 6, range: " +
         range +
         "}\n"
         "states: [x1, x2]\n"
         "inputs: [u1]\n"
         "dynamics:\n"
         "  x1: x2\n"
         "  x2: -k*x1 - x2 - x1^3/10 + u1\n"
         "operating_point:\n"
         "  states: [0, 0]\n"
         "  inputs: [0]\n"
         "controller:\n"
         "  gains: [[4, 0]]\n" +
         certificate;
}
Eigen::MatrixXd SpringClosedLoop(double k) {
  Eigen::MatrixXd A(2, 2);
  A << 0, 1, -(k + 4), -1;
  return A;
}
double SpringPhi(double k, const Eigen::MatrixXd& R, double psi) {
  const Eigen::MatrixXd A = SpringClosedLoop(k);
  const Eigen::MatrixXd S = -(A.transpose() * R + R * A + psi * R);
  return Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (S + S.transpose()), R,
                                                                   Eigen::EigenvaluesOnly)
      .eigenvalues()(0);
}

TEST(CommonLyapunovDesign, TheSpecsRFailsOnTheBoxAndTheProgramsRIsProvenAndVerified) {
  // The premise, independently of the design path: the R of S = I at k = 6 fails at both ends.
  const certify::LyapunovSolution nominal =
      certify::SolveShiftedLyapunov(SpringClosedLoop(6), Eigen::MatrixXd::Identity(2, 2), 0.25);
  ASSERT_LT(SpringPhi(4, nominal.R, 0.25), -0.15);
  ASSERT_LT(SpringPhi(8, nominal.R, 0.25), -0.05);

  const LoadedPlant plant = LoadPlant(
      model::ParsePlantSpec(SpringSpec("[4, 8]", "certificate:\n  psi: 0.25\n"), "spring.yaml"),
      true);
  const DesignOutcome o = ComputeDesign(plant, {});
  ASSERT_TRUE(o.certificate);
  const certify::Certificate& c = *o.certificate;
  ASSERT_TRUE(c.certified) << c.message;
  EXPECT_NE(c.verification.find("VERIFIED"), std::string::npos) << c.verification;
  ASSERT_TRUE(c.robust && c.robust->common_lyapunov);
  const certify::CommonLyapunovRecord& record = *c.robust->common_lyapunov;
  EXPECT_EQ(c.psi, 0.25);
  EXPECT_FALSE(record.psi_changed);
  EXPECT_NEAR(record.shift_max, 0.3595, 0.01);
  EXPECT_NEAR(record.beta, 0.5 * (record.shift_max - 0.25), 1e-12);
  EXPECT_NE(c.S_rule.find("semidefinite program"), std::string::npos) << c.S_rule;
  // S is the one the stored R solves at the nominal k, and it is positive definite.
  const Eigen::MatrixXd A6 = SpringClosedLoop(6);
  const Eigen::MatrixXd S_of_R = -(A6.transpose() * c.R + c.R * A6 + c.psi * c.R);
  EXPECT_LT((S_of_R - c.S).norm(), 1e-9 * c.S.norm());
  EXPECT_EQ(Eigen::LLT<Eigen::MatrixXd>(c.S).info(), Eigen::Success);
  // φ is below λ_min(S′(k), R) on a fine grid of k, and the grid's minimum (at k = 8) is within
  // 0.1 % of it: the program's decay β is reached exactly at the vertex where the LMI binds.
  double smallest = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= 400; ++i) {
    const double k = 4 + 4.0 * i / 400;
    const double value = SpringPhi(k, c.R, c.psi);
    EXPECT_LE(c.phi, value) << k;
    smallest = std::min(smallest, value);
  }
  EXPECT_LT(smallest, c.phi * 1.001);
  EXPECT_NEAR(smallest, record.beta, 0.02 * record.beta);
  // design.json carries the record and reads back; the text says where the time went.
  const nlohmann::json j = report::DesignArtifactToJson(o.artifact);
  EXPECT_EQ(j["certificate"]["robust"]["common_lyapunov"]["samples"], record.samples);
  EXPECT_EQ(report::DesignArtifactToJson(report::DesignArtifactFromJson(j, "spring.json")), j);
  // The margin with a common R searched per scale is at least this R's, and a design of the spec
  // with the ranges scaled just below it certifies (what the number promises).
  ASSERT_TRUE(c.robust->margin && c.robust->margin->common);
  const certify::CommonRobustMargin& common = *c.robust->margin->common;
  EXPECT_GE(common.margin, c.robust->margin->margin);
  EXPECT_FALSE(common.at_least);
  const double s = 0.97 * common.margin;
  const std::string scaled_range = "[" + Digits(6 - 2 * s) + ", " + Digits(6 + 2 * s) + "]";
  const DesignOutcome wider = ComputeDesign(
      LoadPlant(model::ParsePlantSpec(SpringSpec(scaled_range, "certificate:\n  psi: 0.25\n"), "wider.yaml"), true),
      {});
  EXPECT_TRUE(wider.certificate && wider.certificate->certified) << scaled_range;
  const std::string text = DesignOutcomeToText(o, plant);
  EXPECT_NE(text.find("R from a semidefinite program"), std::string::npos) << text;
  EXPECT_NE(text.find("robust timing: linear proof"), std::string::npos) << text;
}

TEST(CommonLyapunovDesign, AFreePsiIsBalancedWithTheDecayBelowTheLargestCommonShift) {
  // ψ not given: the search sets ψ = β = 0.45·s_max (ψ_max/2 = 0.5 would be beyond s_max ≈ 0.36).
  const LoadedPlant plant =
      LoadPlant(model::ParsePlantSpec(SpringSpec("[4, 8]", ""), "spring.yaml"), true);
  const DesignOutcome o = ComputeDesign(plant, {});
  ASSERT_TRUE(o.certificate && o.certificate->certified) << o.certificate->message;
  const certify::Certificate& c = *o.certificate;
  ASSERT_TRUE(c.robust && c.robust->common_lyapunov);
  EXPECT_TRUE(c.robust->common_lyapunov->psi_changed);
  EXPECT_NEAR(c.robust->common_lyapunov->psi_requested, 0.5, 1e-9);
  EXPECT_NEAR(c.psi, 0.45 * c.robust->common_lyapunov->shift_max, 1e-12);
  EXPECT_NEAR(c.robust->common_lyapunov->beta, c.psi, 1e-12);
  for (double k : {4.0, 6.0, 8.0}) EXPECT_LE(c.phi, SpringPhi(k, c.R, c.psi));
}

TEST(CommonLyapunovDesign, WithoutACommonRTheMessageSaysWhy) {
  // k in [2, 10]: A_C at the two vertices has no common quadratic Lyapunov function (the
  // Shorten–Narendra test of common_lyapunov_test.cpp fails for w = 6 and w = 14).
  const LoadedPlant plant = LoadPlant(
      model::ParsePlantSpec(SpringSpec("[2, 10]", "certificate:\n  psi: 0.25\n"), "spring.yaml"),
      true);
  const DesignOutcome o = ComputeDesign(plant, {});
  ASSERT_TRUE(o.certificate);
  EXPECT_FALSE(o.certificate->certified);
  EXPECT_NE(o.certificate->message.find(
                "the search for a common R: the semidefinite program finds no common R"),
            std::string::npos)
      << o.certificate->message;
  ASSERT_TRUE(o.certificate->robust);
  EXPECT_FALSE(o.certificate->robust->common_lyapunov);
}

// A small plant with ranges under the sampled controller: x1' = x2 − a x1 + x1 x2/10,
// x2' = −x1 + g u − x2²/5 with g = 2b − 1/2, held at Ts = 0.01 with K = [1 2].
std::string SampledPair(const std::string& a_range) {
  return "stabilis: 1\nname: sampled_pair\nparameters:\n  a: " + a_range +
         "\n  b: {value: 1, range: [0.98, 1.02]}\n  g: 2*b - 1/2\nstates: [x1, x2]\ninputs: [u]\n"
         "dynamics:\n  x1: x2 - a*x1 + x1*x2/10\n  x2: -x1 + g*u - x2^2/5\n"
         "operating_point: {states: [0, 0], inputs: [0]}\n"
         "controller: {gains: [[1, 2]], sample_period: 0.01}\n";
}

// The zero-order-hold certificate over the ranges (sampled_certificate.hpp): Φ at the nominal
// plant, each plant's departure in ζ̄. `design` certifies it, the verifier proves it from the
// spec's box, and the same document against a spec whose range of a is wider is not verified:
// its excursion and its ζ̄ no longer cover the plants of the box.
TEST(SampledOverRanges, CertifiedForTheBoxAndNotForAWiderOne) {
  const LoadedPlant plant = LoadPlant(model::ParsePlantSpec(SampledPair("{value: 1, range: [0.98, 1.02]}"), "pair.yaml"), true);
  const DesignOutcome outcome = ComputeDesign(plant, {});
  ASSERT_TRUE(outcome.sampled.has_value());
  const certify::SampledCertificate& s = *outcome.sampled;
  ASSERT_TRUE(s.certified) << s.message << " / " << s.verification;
  EXPECT_NE(s.message.find("for every parameter in the box"), std::string::npos) << s.message;
  for (const std::string& w : outcome.warnings) EXPECT_EQ(w.find("sampled"), std::string::npos) << w;
  // The header the controller embeds names the box for both certificates.
  const std::string header = report::ExportDesign({&outcome.artifact, "0", "test"}, report::ExportFormat::kCHeader);
  EXPECT_NE(header.find("for every parameter in the spec's box: a in [0.98, 1.02], b in [0.98, 1.02]"), std::string::npos)
      << header;
  EXPECT_NE(header.find("for every parameter in the same box (Phi at the nominal parameters)"), std::string::npos) << header;

  const nlohmann::json doc = report::DesignArtifactToJson(outcome.artifact);
  const auto verify = [&](const model::PlantSpec& spec) {
    report::DesignArtifact parsed = report::DesignArtifactFromText(doc.dump(), "pair.json");
    certify::verify::DesignClaim claim = report::ClaimOf(parsed, "pair.json");
    claim.spec_sha256 = spec.hash;  // the document names this spec: only the box differs
    claim.spec_design_sha256 = spec.design_hash;
    claim.certificate.reset();      // the sampled section alone
    return certify::verify::VerifyDesign(spec, claim);
  };
  const certify::verify::DesignVerification held = verify(plant.spec);
  EXPECT_TRUE(held.report.verified()) << held.report.FullReport();
  // `tune` writes the same sampled certificate as `design`.
  TuneRequest psi;
  psi.parameter = TuneParameter::kPsi;
  const TuneOutcome tuned = TuneDesign(plant, psi);
  ASSERT_TRUE(tuned.sampled.has_value());
  EXPECT_TRUE(tuned.sampled->certified) << tuned.sampled->message;
  EXPECT_EQ(tuned.sampled->region_c, s.region_c);  // the same K and period: the same certificate
  const model::PlantSpec wide = model::ParsePlantSpec(SampledPair("{value: 1, range: [0.5, 1.5]}"), "pair.yaml");
  const certify::verify::DesignVerification v = verify(wide);
  EXPECT_FALSE(v.report.verified());
  // The hold's enclosure and ζ̄ are both taken over the spec's box: neither holds for the wider one.
  for (const auto& check : v.report.checks) {
    if (check.name == "hold excursion" || check.name.rfind("zeta_bar", 0) == 0) {
      EXPECT_NE(check.outcome, certify::verify::Outcome::kProven) << check.name << ": " << check.detail;
    }
  }
}

}  // namespace
}  // namespace stabilis::pipeline
