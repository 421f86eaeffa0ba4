// report/design_json.hpp's one pair, DesignArtifactToJson / DesignArtifactFromJson, on an artifact
// built by hand with every optional section the bundled designs do not all have (a Schur-path
// placement with repeated poles, a structured placement, a pick, a certified pick, ψ and
// eigenvalue tuning, limits with infinities, componentwise uncertainty), and the reader's errors.
// tests/pipeline/design_stage_test.cpp does the same on every bundled problem's computed design.
#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "stabilis/model/error.hpp"
#include "stabilis/report/design_json.hpp"

namespace stabilis::report {
namespace {

using nlohmann::json;
constexpr double kInf = std::numeric_limits<double>::infinity();

DesignArtifact EverySection() {
  DesignArtifact a;
  a.generator = {"stabilis", "9.9", "stabilis design x.yaml"};
  a.spec = {"x.yaml", "x", "A title", "abc123", "def456", "min"};
  a.states = {"p", "q"};
  a.inputs = {"v"};
  a.x_star = Eigen::Vector2d(1.5, -0.25);
  a.u_star = Eigen::VectorXd::Constant(1, 3.0);
  a.residual = Eigen::Vector2d(0.0, 1e-300);
  a.is_equilibrium = true;  // not the default, so that a reader that skips it is caught
  a.A = (Eigen::Matrix2d() << 0, 1, -2, -3).finished();
  a.B = Eigen::Vector2d(0, 1);
  a.linearization_exact = true;
  ControllerRecord& c = a.controller;
  c.structure = design::StructureKind::kAuto;
  c.mode = design::DesignMode::kEigenvalues;
  c.mask = design::GainMask::Constant(1, 2, true);
  c.mask(0, 0) = false;
  c.mask_rule = "v <- q";
  c.K = (Eigen::MatrixXd(1, 2) << 0.1, 1.0 / 3.0).finished();
  c.accepted = false;
  c.message = "not reached";
  c.requested_eigenvalues = Eigen::Vector2cd(std::complex<double>(-1, 2), std::complex<double>(-1, -2));
  design::PolePlacementResult& p = c.placement.emplace();
  p.path = design::PlacementPath::kSchur;
  p.fallback_reason = "repeated pole";
  p.achieved = c.requested_eigenvalues;
  p.max_relative_pole_error = 2.5e-7;
  p.eigenvector_condition = kInf;
  p.abs_det_X = 0;
  p.iterations = 7;
  p.converged = true;
  p.message = "Schur";
  p.repeated_poles.push_back({{-1, 2}, 2, 1, {2}});
  p.defective = true;
  p.jordan_rank_tolerance = 1e-9;
  p.char_poly_relative_error = 3.6e-16;
  design::StructuredPlacementResult& s = c.structured.emplace();
  s.achieved = p.achieved;
  s.max_relative_pole_error = 0.1;
  s.residual_norm = 0.2;
  s.residual_max = 0.3;
  s.reachable = true;
  s.starts_used = 12;
  s.iterations = 340;
  s.message = "closest";
  design::PickResult& pick = c.pick.emplace();
  pick.objective = design::PickObjective::kMinGainNorm;
  pick.optimizer = "NLopt";
  pick.evaluations = 99;
  pick.objective_before = 4;
  pick.objective_after = 2;
  pick.abscissa_before = -1;
  pick.abscissa_after = -0.5;
  pick.bounds_respected = true;
  pick.improved = true;
  pick.message = "picked";
  CertifiedPickRecord& cp = c.certified_pick.emplace();
  cp.objective = "min_eps";
  cp.result.optimizer = "COBYLA";
  cp.result.evaluations = 150;
  cp.result.objective_before = kInf;
  cp.result.objective_after = 12.5;
  cp.result.improved = true;
  cp.result.psi = 0.75;
  cp.result.message = "certified";
  a.A_C = a.A - a.B * c.K;
  a.spectrum.modes = {{{-1, 2}, 0.447, 1, 2.236}, {{-1, -2}, 0.447, 1, 2.236}};
  a.spectrum.spectral_abscissa = -1;
  a.limits = DesignLimits{Eigen::VectorXd::Constant(1, -kInf), Eigen::VectorXd::Constant(1, 5.0),
                          Eigen::VectorXd::Constant(1, kInf), 1e-3};
  model::UncertaintySpec& u = a.uncertainty.emplace();
  u.input_norm = 0.5;
  u.state_norm = 0.25;
  u.input_components = {0.5};
  u.state_components = {0.2, 0.15};
  certify::Certificate& cert = a.certificate.emplace();
  cert.status = certify::Certificate::Status::kCertified;
  cert.certified = true;
  cert.bound = certify::Certificate::Bound::kIntervalProof;
  cert.R = (Eigen::Matrix2d() << 2, 0.5, 0.5, 1).finished();
  cert.S = Eigen::Matrix2d::Identity();
  cert.psi = 1;
  cert.psi_max = 2;
  cert.region_c = 4;
  cert.region_radius = 1.2;
  cert.chain = {4, 2, 1};
  cert.attracting_c = 1;
  cert.finite_time = 0.5;
  cert.final_box = Eigen::Vector2d(0.7, 0.9);
  cert.verification = "VERIFIED (exact)";
  cert.proof = "term by term";
  certify::ShapeSearch& search = cert.shape_search.emplace();
  search.candidates.push_back({"S = I", 0.0, 8.5, "no_region", 0.0, 0.0, 0.0});
  search.candidates.push_back({"SDP R", 0.25, 1.5, "certified", 4.0, 1.2, 1.5});
  search.candidates.push_back({"SDP R, no solve", 0.5, 0.0, "", 0.0, 0.0, 0.0});
  search.chosen = 1;
  certify::SampledCertificate& sc = a.sampled_certificate.emplace();
  sc.status = certify::SampledCertificate::Status::kNoRegion;
  sc.sample_period = 1e-3;
  sc.R = cert.R;
  sc.contraction = 0.9;
  sc.excursion = Eigen::Vector2d(1e-3, 2e-3);
  sc.chain = {3, 1};
  sc.chain_excursion = {sc.excursion, Eigen::Vector2d(5e-4, 1e-3)};
  sc.final_box = Eigen::Vector2d(0.1, 0.2);
  sc.largest_sample_period = 2e-3;
  TuningRecord& t = a.tuning.emplace();
  t.param = "psi";
  t.objective = "min_eps";
  t.optimizer = "Brent";
  t.evaluations = 40;
  t.ok = true;
  t.psi_best = 0.75;
  t.objective_best = 12.5;
  t.psi_max = 2;
  t.interior_minimum = true;
  t.curve = {{0.5, 20}, {0.75, 12.5}, {1.5, kInf}};
  t.message = "interior";
  a.warnings = {"one", "two"};
  return a;
}

TEST(DesignArtifact, EverySectionReadsBackAndWritesTheSameDocument) {
  const DesignArtifact a = EverySection();
  const json written = DesignArtifactToJson(a);
  const DesignArtifact b = DesignArtifactFromText(written.dump(1), "every.json");
  EXPECT_EQ(DesignArtifactToJson(b), written);
  // The typed fields themselves, where a slip in one of the pair would show.
  EXPECT_EQ(b.generator.version, "9.9");
  ASSERT_TRUE(b.certificate && b.certificate->shape_search);
  ASSERT_EQ(b.certificate->shape_search->candidates.size(), 3u);
  EXPECT_EQ(b.certificate->shape_search->chosen, 1);
  EXPECT_EQ(b.certificate->shape_search->candidates[1].stay_radius, 1.5);
  EXPECT_EQ(b.certificate->shape_search->candidates[2].status, "");
  EXPECT_EQ(b.spec.title, "A title");
  EXPECT_EQ(b.spec.design_sha256, "def456");
  EXPECT_EQ(b.spec.time_unit, "min");
  EXPECT_EQ(b.residual(1), 1e-300);
  EXPECT_TRUE(b.is_equilibrium);
  EXPECT_TRUE(b.linearization_exact);
  EXPECT_EQ(b.controller.structure, design::StructureKind::kAuto);
  EXPECT_EQ(b.controller.mode, design::DesignMode::kEigenvalues);
  EXPECT_TRUE(b.controller.mask == a.controller.mask);
  EXPECT_EQ(b.controller.K(0, 1), 1.0 / 3.0);
  EXPECT_FALSE(b.controller.accepted);
  EXPECT_EQ(b.controller.requested_eigenvalues(1), std::complex<double>(-1, -2));
  ASSERT_TRUE(b.controller.placement);
  EXPECT_EQ(b.controller.placement->path, design::PlacementPath::kSchur);
  EXPECT_EQ(b.controller.placement->fallback_reason, "repeated pole");
  EXPECT_EQ(b.controller.placement->eigenvector_condition, kInf);
  ASSERT_EQ(b.controller.placement->repeated_poles.size(), 1u);
  EXPECT_EQ(b.controller.placement->repeated_poles[0].jordan_block_sizes, std::vector<int>{2});
  EXPECT_TRUE(b.controller.placement->defective);
  ASSERT_TRUE(b.controller.structured);
  EXPECT_EQ(b.controller.structured->starts_used, 12);
  ASSERT_TRUE(b.controller.pick);
  EXPECT_EQ(b.controller.pick->objective, design::PickObjective::kMinGainNorm);
  ASSERT_TRUE(b.controller.certified_pick);
  EXPECT_EQ(b.controller.certified_pick->result.objective_before, kInf);
  EXPECT_EQ(b.controller.certified_pick->result.psi, 0.75);
  EXPECT_EQ(b.spectrum.modes[1].eigenvalue, std::complex<double>(-1, -2));
  ASSERT_TRUE(b.limits);
  EXPECT_EQ(b.limits->u_min(0), -kInf);
  EXPECT_EQ(b.limits->sample_period, 1e-3);
  ASSERT_TRUE(b.uncertainty);
  EXPECT_EQ(b.uncertainty->state_components, (std::vector<double>{0.2, 0.15}));
  ASSERT_TRUE(b.certificate);
  EXPECT_EQ(b.certificate->bound, certify::Certificate::Bound::kIntervalProof);
  EXPECT_EQ(b.certificate->chain, (std::vector<double>{4, 2, 1}));
  EXPECT_EQ(b.certificate->final_box(1), 0.9);
  ASSERT_TRUE(b.sampled_certificate);
  EXPECT_EQ(b.sampled_certificate->status, certify::SampledCertificate::Status::kNoRegion);
  ASSERT_EQ(b.sampled_certificate->chain_excursion.size(), 2u);
  EXPECT_EQ(b.sampled_certificate->chain_excursion[1](0), 5e-4);
  ASSERT_TRUE(b.tuning);
  EXPECT_EQ(b.tuning->curve.size(), 3u);
  EXPECT_EQ(b.tuning->curve[2].second, kInf);
  EXPECT_TRUE(b.tuning->interior_minimum);
  EXPECT_EQ(b.warnings, a.warnings);
}

TEST(DesignArtifact, EigenvalueTuningReadsBack) {
  DesignArtifact a = EverySection();
  TuningRecord t;
  t.param = "eigenvalues";
  t.objective = "max_decay";
  t.optimizer = "ISRES";
  t.evaluations = 3000;
  t.objective_before = 0.5;
  t.objective_after = 1.25;
  t.bounds_respected = true;
  a.tuning = t;
  const json written = DesignArtifactToJson(a);
  const DesignArtifact b = DesignArtifactFromJson(written, "tuned.json");
  EXPECT_EQ(DesignArtifactToJson(b), written);
  EXPECT_EQ(b.tuning->objective_after, 1.25);
  EXPECT_TRUE(b.tuning->bounds_respected);
  EXPECT_FALSE(written["tuning"].contains("curve"));
}

// The claim the verifier reads follows what the document records: a certificate without a
// region records no descent, so none is claimed even if the computation left one in memory.
TEST(DesignArtifact, TheClaimHasADescentOnlyWithARegion) {
  DesignArtifact a = EverySection();
  certify::verify::DesignClaim claim = ClaimOf(a, "a.json");
  ASSERT_TRUE(claim.certificate);
  EXPECT_EQ(claim.certificate->chain, (std::vector<double>{4, 2, 1}));
  ASSERT_TRUE(claim.certificate->finite_time);
  EXPECT_EQ(*claim.certificate->finite_time, 0.5);
  EXPECT_TRUE(claim.has_limits);
  EXPECT_EQ(claim.structure, "auto");
  ASSERT_EQ(claim.mask.size(), 1u);
  EXPECT_EQ(claim.mask[0], (std::vector<bool>{false, true}));
  a.certificate->region_c = 0;
  claim = ClaimOf(a, "a.json");
  EXPECT_TRUE(claim.certificate->chain.empty());
  EXPECT_FALSE(claim.certificate->finite_time);
  EXPECT_TRUE(claim.certificate->final_box.empty());
  const certify::verify::DesignClaim read = ClaimOf(AsWritten(a), "a.json");
  EXPECT_TRUE(read.certificate->chain.empty());
  EXPECT_FALSE(read.certificate->finite_time);
  // Without a limits section, no bounds and a continuous controller.
  a.limits.reset();
  const DesignLimits none = AsWritten(a).LimitsOrNone();
  EXPECT_EQ(none.u_max(0), kInf);
  EXPECT_EQ(none.sample_period, 0);
  EXPECT_FALSE(ClaimOf(a, "a.json").has_limits);
}

// The reader's errors name the field.
std::string ReadError(const json& doc) {
  try {
    (void)DesignArtifactFromJson(doc, "bad.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(DesignArtifact, ABadFieldIsAnInputErrorNamingIt) {
  const json good = DesignArtifactToJson(EverySection());
  json doc = good;
  doc["certificate"]["status"] = "proven";
  EXPECT_NE(ReadError(doc).find("certificate.status': unknown value 'proven'"), std::string::npos) << ReadError(doc);
  doc = good;
  doc["controller"]["placement"]["path"] = "qr";
  EXPECT_NE(ReadError(doc).find("controller.placement.path"), std::string::npos) << ReadError(doc);
  doc = good;
  doc["controller"].erase("mode");
  EXPECT_NE(ReadError(doc).find("controller.mode': missing"), std::string::npos) << ReadError(doc);
  doc = good;
  doc["controller"]["mask"] = json::array({json::array({true, false, true})});
  EXPECT_NE(ReadError(doc).find("controller.mask"), std::string::npos) << ReadError(doc);
  doc = good;
  doc["tuning"]["param"] = "alpha";
  EXPECT_NE(ReadError(doc).find("tuning.param"), std::string::npos) << ReadError(doc);
  doc = good;
  doc["tuning"]["evaluations"] = 1e300;
  EXPECT_NE(ReadError(doc).find("tuning.evaluations': must be an integer"), std::string::npos) << ReadError(doc);
  doc = good;
  doc["sampled_certificate"]["region"].erase("excursions");
  EXPECT_NE(ReadError(doc).find("sampled_certificate.region.excursions': missing"), std::string::npos)
      << ReadError(doc);
  doc = good;
  doc["certificate"]["shape_search"]["chosen"] = 3;
  EXPECT_NE(ReadError(doc).find("certificate.shape_search.chosen': must index a candidate"), std::string::npos)
      << ReadError(doc);
  // A region claimed without its descent (an early version-1 document) is refused, not half-checked.
  doc = good;
  doc["certificate"]["region"].erase("finite_time");
  EXPECT_NE(ReadError(doc).find("certificate.region.finite_time': missing"), std::string::npos) << ReadError(doc);
  doc = good;
  doc["certificate"]["region"]["final_box"] = json::array();
  EXPECT_NE(ReadError(doc).find("certificate.region.final_box': needs one entry per state"), std::string::npos)
      << ReadError(doc);
  doc = good;
  doc["controller"]["placement"]["repeated_poles"][0]["pole"] = json::array({1.0});
  EXPECT_NE(ReadError(doc).find("controller.placement.repeated_poles[].pole"), std::string::npos) << ReadError(doc);
}

// Informational fields of earlier documents may be missing: the artifact then holds defaults.
TEST(DesignArtifact, InformationalFieldsAreOptionalOnReading) {
  json doc = DesignArtifactToJson(EverySection());
  doc.erase("generator");
  doc.erase("warnings");
  doc.erase("tuning");
  doc["closed_loop"].erase("spectrum");
  doc["controller"]["placement"].erase("char_poly_relative_error");
  doc["certificate"].erase("verification");
  doc["certificate"]["region"].erase("c_estimate");
  doc["sampled_certificate"].erase("largest_sample_period");
  const DesignArtifact b = DesignArtifactFromJson(doc, "old.json");
  EXPECT_TRUE(b.generator.command.empty());
  EXPECT_TRUE(b.spectrum.modes.empty());
  EXPECT_EQ(b.controller.placement->char_poly_relative_error, 0);
  EXPECT_FALSE(b.tuning);
  EXPECT_EQ(b.sampled_certificate->largest_sample_period, 0);
}

}  // namespace
}  // namespace stabilis::report
