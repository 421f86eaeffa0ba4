// The design stage (lib/stabilis/pipeline/design_stage.hpp) on every bundled problem: the design
// artifact reads back from its design.json unchanged (report/design_json.hpp's one ToJson/FromJson
// pair); whatever it calls certified, the independent verifier proves on the document it writes;
// and the region inequality η < φ·c holds in exact arithmetic on the stored doubles (checked here
// with GiNaC's rationals, not the verifier's code).
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "stabilis/certify/verify_design.hpp"
#include "stabilis/pipeline/design_stage.hpp"
#include "stabilis/pipeline/tune_stage.hpp"
#include "stabilis/report/design_json.hpp"

namespace stabilis::pipeline {
namespace {

namespace fs = std::filesystem;

GiNaC::numeric Exact(double x) { return certify::verify::ExactFromDouble(x); }

// Equal bit for bit (a NaN equals a NaN of the same bits; -0 does not equal +0).
template <typename Derived>
bool SameBits(const Eigen::DenseBase<Derived>& a, const Eigen::DenseBase<Derived>& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      if (std::memcmp(&a.derived().coeffRef(i, j), &b.derived().coeffRef(i, j), sizeof(a(i, j))) != 0) return false;
    }
  }
  return true;
}
bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool SameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

// Every field design.json records, compared between the artifact a stage built and the one read
// back from its document.
void ExpectSameArtifact(const report::DesignArtifact& a, const report::DesignArtifact& b) {
  EXPECT_EQ(a.generator.command, b.generator.command);
  EXPECT_EQ(a.generator.version, b.generator.version);
  EXPECT_EQ(a.spec.file, b.spec.file);
  EXPECT_EQ(a.spec.title, b.spec.title);
  EXPECT_EQ(a.spec.sha256, b.spec.sha256);
  EXPECT_EQ(a.spec.design_sha256, b.spec.design_sha256);
  EXPECT_EQ(a.spec.time_unit, b.spec.time_unit);
  EXPECT_EQ(a.states, b.states);
  EXPECT_EQ(a.inputs, b.inputs);
  EXPECT_TRUE(SameBits(a.x_star, b.x_star));
  EXPECT_TRUE(SameBits(a.u_star, b.u_star));
  EXPECT_TRUE(SameBits(a.residual, b.residual));
  EXPECT_EQ(a.is_equilibrium, b.is_equilibrium);
  EXPECT_TRUE(SameBits(a.A, b.A));
  EXPECT_TRUE(SameBits(a.B, b.B));
  EXPECT_EQ(a.linearization_exact, b.linearization_exact);
  const report::ControllerRecord &c = a.controller, &d = b.controller;
  EXPECT_EQ(c.structure, d.structure);
  EXPECT_EQ(c.mode, d.mode);
  EXPECT_TRUE(c.mask == d.mask);
  EXPECT_EQ(c.mask_rule, d.mask_rule);
  EXPECT_TRUE(SameBits(c.K, d.K));
  EXPECT_EQ(c.accepted, d.accepted);
  EXPECT_EQ(c.message, d.message);
  EXPECT_TRUE(SameBits(c.requested_eigenvalues, d.requested_eigenvalues));
  ASSERT_EQ(c.placement.has_value(), d.placement.has_value());
  if (c.placement) {
    EXPECT_EQ(c.placement->path, d.placement->path);
    EXPECT_TRUE(SameBits(c.placement->achieved, d.placement->achieved));
    EXPECT_TRUE(SameBits(c.placement->eigenvector_condition, d.placement->eigenvector_condition));
    EXPECT_EQ(c.placement->repeated_poles.size(), d.placement->repeated_poles.size());
    EXPECT_EQ(c.placement->message, d.placement->message);
  }
  ASSERT_EQ(c.structured.has_value(), d.structured.has_value());
  if (c.structured) {
    EXPECT_TRUE(SameBits(c.structured->residual_max, d.structured->residual_max));
  }
  ASSERT_EQ(c.pick.has_value(), d.pick.has_value());
  if (c.pick) {
    EXPECT_TRUE(SameBits(c.pick->objective_after, d.pick->objective_after));
  }
  ASSERT_EQ(c.certified_pick.has_value(), d.certified_pick.has_value());
  if (c.certified_pick) {
    EXPECT_TRUE(SameBits(c.certified_pick->result.psi, d.certified_pick->result.psi));
  }
  EXPECT_TRUE(SameBits(a.A_C, b.A_C));
  EXPECT_TRUE(SameBits(a.spectrum.Eigenvalues(), b.spectrum.Eigenvalues()));
  ASSERT_EQ(a.limits.has_value(), b.limits.has_value());
  if (a.limits) {
    EXPECT_TRUE(SameBits(a.limits->u_min, b.limits->u_min));
    EXPECT_TRUE(SameBits(a.limits->u_max, b.limits->u_max));
    EXPECT_TRUE(SameBits(a.limits->rate_limit, b.limits->rate_limit));
    EXPECT_TRUE(SameBits(a.limits->sample_period, b.limits->sample_period));
  }
  ASSERT_EQ(a.uncertainty.has_value(), b.uncertainty.has_value());
  if (a.uncertainty) {
    EXPECT_TRUE(SameBits(a.uncertainty->input_norm, b.uncertainty->input_norm));
    EXPECT_TRUE(SameBits(a.uncertainty->state_components, b.uncertainty->state_components));
  }
  ASSERT_EQ(a.certificate.has_value(), b.certificate.has_value());
  if (a.certificate) {
    const certify::Certificate &x = *a.certificate, &y = *b.certificate;
    EXPECT_EQ(x.status, y.status);
    EXPECT_EQ(x.certified, y.certified);
    EXPECT_EQ(x.bound, y.bound);
    EXPECT_EQ(x.eta_form, y.eta_form);
    EXPECT_TRUE(SameBits(x.R, y.R));
    EXPECT_TRUE(SameBits(x.S, y.S));
    for (auto field : {&certify::Certificate::psi, &certify::Certificate::psi_max, &certify::Certificate::mu,
                       &certify::Certificate::phi, &certify::Certificate::eta, &certify::Certificate::eps,
                       &certify::Certificate::lambda_min_R, &certify::Certificate::lambda_max_R,
                       &certify::Certificate::region_c, &certify::Certificate::region_radius,
                       &certify::Certificate::ultimate_c, &certify::Certificate::delta_bar,
                       &certify::Certificate::region_c_proof, &certify::Certificate::lyapunov_residual}) {
      EXPECT_TRUE(SameBits(x.*field, y.*field));
    }
    if (x.region_c > 0) {  // the descent is recorded with a region
      EXPECT_TRUE(SameBits(x.chain, y.chain));
      EXPECT_TRUE(SameBits(x.finite_time, y.finite_time));
      EXPECT_TRUE(SameBits(x.final_box, y.final_box));
      EXPECT_TRUE(SameBits(x.attracting_c, y.attracting_c));
    }
    EXPECT_EQ(x.proof, y.proof);
    EXPECT_EQ(x.verification, y.verification);
  }
  ASSERT_EQ(a.sampled_certificate.has_value(), b.sampled_certificate.has_value());
  if (a.sampled_certificate) {
    const certify::SampledCertificate &x = *a.sampled_certificate, &y = *b.sampled_certificate;
    EXPECT_EQ(x.status, y.status);
    EXPECT_EQ(x.certified, y.certified);
    EXPECT_TRUE(SameBits(x.R, y.R));
    for (auto field : {&certify::SampledCertificate::sample_period, &certify::SampledCertificate::contraction,
                       &certify::SampledCertificate::hold_gain, &certify::SampledCertificate::zeta_bar,
                       &certify::SampledCertificate::region_c, &certify::SampledCertificate::ultimate_c,
                       &certify::SampledCertificate::finite_time, &certify::SampledCertificate::largest_sample_period}) {
      EXPECT_TRUE(SameBits(x.*field, y.*field));
    }
    EXPECT_TRUE(SameBits(x.chain, y.chain));
    ASSERT_EQ(x.chain_excursion.size(), y.chain_excursion.size());
    for (std::size_t k = 0; k < x.chain_excursion.size(); ++k) {
      EXPECT_TRUE(SameBits(x.chain_excursion[k], y.chain_excursion[k]));
    }
    EXPECT_TRUE(SameBits(x.final_box, y.final_box));
  }
  EXPECT_EQ(a.warnings, b.warnings);
  EXPECT_EQ(a.tuning.has_value(), b.tuning.has_value());
}

std::vector<std::string> ProblemsWithAController() {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(fs::path(STABILIS_SOURCE_DIR) / "problems")) {
    if (entry.path().extension() != ".yaml") continue;
    std::ifstream in(entry.path());
    std::stringstream text;
    text << in.rdbuf();
    if (text.str().find("\ncontroller:") != std::string::npos) names.push_back(entry.path().stem());
  }
  std::sort(names.begin(), names.end());
  return names;
}

class EveryBundledProblem : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryBundledProblem, CertifiedMeansTheVerifierProvesIt) {
  const std::string path = std::string(STABILIS_SOURCE_DIR) + "/problems/" + GetParam() + ".yaml";
  const LoadedPlant plant = LoadPlant(path, true);
  const DesignOutcome outcome = ComputeDesign(plant, {});
  ASSERT_TRUE(outcome.certificate.has_value());
  const certify::Certificate& c = *outcome.certificate;
  // The document holds the artifact: read back, it is the same, and it writes the same document.
  const nlohmann::json written = report::DesignArtifactToJson(outcome.artifact);
  const report::DesignArtifact doc = report::DesignArtifactFromText(written.dump(1), GetParam());
  ExpectSameArtifact(outcome.artifact, doc);
  EXPECT_EQ(report::DesignArtifactToJson(doc), written);
  const certify::verify::DesignClaim claim = report::ClaimOf(doc, GetParam());
  const certify::verify::DesignVerification v = certify::verify::VerifyDesign(plant.spec, claim);
  ASSERT_TRUE(claim.certificate.has_value());
  EXPECT_EQ(claim.certificate->certified, c.certified);
  if (!c.certified) {
    // A design that claims nothing is not refuted either: its linear numbers are true.
    EXPECT_EQ(v.report.verdict, certify::verify::VerificationReport::Verdict::kNotCertified)
        << v.report.FullReport();
    return;
  }
  EXPECT_TRUE(v.report.verified()) << v.report.FullReport();
  EXPECT_EQ(c.verification, v.report.BriefReport());
  const auto& k = *claim.certificate;
  EXPECT_LT(Exact(k.eta), Exact(k.phi) * Exact(k.c)) << "eta >= phi c on the stored numbers";
  EXPECT_GE(Exact(k.eta), Exact(k.lambda_max_R) * Exact(k.delta_bar) * Exact(k.delta_bar) / Exact(k.psi));
  EXPECT_GE(Exact(k.eps), Exact(k.eta) / (Exact(k.lambda_min_R) * Exact(k.phi)));
  ASSERT_GE(k.chain.size(), 1u);
  EXPECT_EQ(k.chain.front(), k.c);
  EXPECT_EQ(k.chain.back(), k.attracting_c);
  // What the report's certificate section says of the two bounds: the headline's ball after the
  // finite time, √(a/λ_min(R)), contains the finite-time bound's ball √ε_T (η(a) < φa).
  EXPECT_GE(c.final_radius * c.final_radius, c.eps_attracting);
  // Issue 21: the falsification level was scanned, lies above the certified level (a sampled
  // soundness check with no interval arithmetic in it), and reads back.
  EXPECT_GT(c.falsification_scanned_to, c.region_c);
  if (c.falsification_c > 0) {
    EXPECT_GT(c.falsification_c, c.region_c) << "sampled V' >= 0 inside the region";
  }
  EXPECT_EQ(doc.certificate->falsification_c, c.falsification_c);
}

INSTANTIATE_TEST_SUITE_P(Problems, EveryBundledProblem, ::testing::ValuesIn(ProblemsWithAController()),
                         [](const auto& info) { return info.param; });

// Hostile numbers in any numeric field of a certified document (NaN, ±inf, 0, negative, huge,
// subnormal) give a verdict, never a crash: FLINT aborts on a rational from NaN or a division by
// zero, so the verifier must test before it converts.
// The direct decrease proof on a spring chain (n = 6, the Jacobian a function of the three
// positions): the level the designer's centred branch and bound reaches is proven by the
// verifier's own centred form over the same components, with no retry at a lower level.
TEST(DecreaseOnAChain, TheVerifiersCentredFormProvesTheDesignersLevel) {
  const LoadedPlant plant = LoadPlant(std::string(STABILIS_SOURCE_DIR) + "/tests/cli/specs/spring_chain_3.yaml", true);
  const DesignOutcome outcome = ComputeDesign(plant, {});
  ASSERT_TRUE(outcome.certificate && outcome.certificate->certified);
  const certify::Certificate& c = *outcome.certificate;
  ASSERT_TRUE(c.decrease.has_value());
  // 1.813 (0.14 of the falsification level 12.96); the verifier without the centred form proved
  // only the retry at 0.7 of it (1.27).
  EXPECT_GT(c.decrease->region_c, 1.7);
  EXPECT_EQ(c.decrease->subdivided_in, "q1, q2, q3");
  const report::DesignArtifact doc =
      report::DesignArtifactFromText(report::DesignArtifactToJson(outcome.artifact).dump(), "chain.json");
  const certify::verify::DesignVerification v = certify::verify::VerifyDesign(plant.spec, report::ClaimOf(doc, "chain"));
  EXPECT_TRUE(v.report.verified());
}

// The same without reduced coordinates: every fuel-cell state enters the Jacobian, and four
// parameter ranges join the state coordinates. The verifier's centred form over (e, p) proves the
// designer's level 4.73e4; with the ball and vertex forms alone it refused it after its whole
// budget and proved only the retry at 0.7 of it (3.31e4). Beyond it the shell over (w, p) reaches
// 9.41e5, 0.74 of the falsification level, and the verifier's own subdivision proves it (the
// design stage would otherwise have fallen back and said so in limited_by).
TEST(DecreaseOverRanges, TheVerifiersCentredFormInTheStatesAndParametersProvesTheDesignersLevel) {
  const LoadedPlant plant = LoadPlant(std::string(STABILIS_SOURCE_DIR) + "/tests/cli/specs/fuel_cell_four_ranges.yaml", true);
  const DesignOutcome outcome = ComputeDesign(plant, {});
  ASSERT_TRUE(outcome.certificate && outcome.certificate->certified) << outcome.certificate->message;
  const certify::Certificate& c = *outcome.certificate;
  ASSERT_TRUE(c.robust && c.decrease.has_value());
  EXPECT_TRUE(c.decrease->subdivided_in.empty()) << c.decrease->subdivided_in;  // the state coordinates
  EXPECT_EQ(c.decrease->limited_by.find("verifier"), std::string::npos) << c.decrease->limited_by;
  EXPECT_GT(c.decrease->inner_c, 4.5e4);
  EXPECT_GT(c.decrease->region_c, 10 * c.decrease->inner_c) << c.decrease->limited_by;
  ASSERT_GT(c.falsification_c, 0);
  EXPECT_LT(c.decrease->region_c, c.falsification_c) << "sampled V' >= 0 inside the proven region";
  EXPECT_GE(c.decrease->region_c / c.falsification_c, 0.8 * 0.7446);
  EXPECT_GE(c.decrease->region_c / c.falsification_c, 0.25) << "issue 21's target";
}

TEST(VerifyDesignHostile, EveryNumericFieldTakesAnyValue) {
  const LoadedPlant plant = LoadPlant(std::string(STABILIS_SOURCE_DIR) + "/problems/fuel_cell_certified.yaml", true);
  const DesignOutcome outcome = ComputeDesign(plant, {});
  ASSERT_TRUE(outcome.certified);
  const nlohmann::json honest = report::DesignArtifactToJson(outcome.artifact);
  // Every numeric leaf under these sections, as a JSON pointer.
  std::vector<nlohmann::json::json_pointer> leaves;
  const nlohmann::json flat = honest.flatten();
  for (auto it = flat.begin(); it != flat.end(); ++it) {
    const std::string key = it.key();
    const bool wanted = key.rfind("/certificate/", 0) == 0 || key.rfind("/operating_point/", 0) == 0 ||
                        key.rfind("/controller/K", 0) == 0 || key.rfind("/limits/", 0) == 0 ||
                        key.rfind("/uncertainty/", 0) == 0;
    // Fields the verifier takes as given (design_json.md): not part of the claim.
    const bool informational = key.rfind("/certificate/S/", 0) == 0 || key == "/certificate/psi_max" ||
                               key == "/certificate/lyapunov_residual" || key == "/certificate/region/c_proof" ||
                               key == "/certificate/region/c_estimate" ||
                               key == "/certificate/region/falsification_c" ||
                               key == "/certificate/region/falsification_scanned_to" ||
                               key == "/certificate/decrease/boxes" || key == "/certificate/decrease/boxes_outside" ||
                               key == "/certificate/decrease/levels" || key == "/certificate/decrease/shell_boxes" ||
                               key == "/certificate/decrease/shell_boxes_outside";
    if (wanted && !informational && it.value().is_number()) leaves.emplace_back(key);
  }
  ASSERT_GT(leaves.size(), 40u);
  const std::vector<nlohmann::json> values = {"nan", "inf", "-inf", 0.0, -1.0, 1e308, 5e-324};
  int runs = 0;
  for (const auto& leaf : leaves) {
    for (const nlohmann::json& value : values) {
      nlohmann::json doc = honest;
      doc[leaf] = value;
      try {
        const report::DesignArtifact parsed = report::DesignArtifactFromText(doc.dump(), "hostile.json");
        const certify::verify::DesignVerification v =
            certify::verify::VerifyDesign(plant.spec, report::ClaimOf(parsed, "hostile.json"));
        // Nothing hostile verifies, except the honest value itself and values that keep the claim
        // true (a larger ε, a radius of 0, ...).
        if (v.report.verified()) {
          EXPECT_TRUE(value == honest[leaf] || (value.is_number() && value.get<double>() >= 0))
              << leaf << " = " << value;
        }
      } catch (const InputError&) {
        // A document the reader refuses (e.g. limits with u_min > u_max) is bad input: exit 2.
      }
      ++runs;
    }
  }
  EXPECT_EQ(runs, static_cast<int>(leaves.size() * values.size()));
}

// The same answer in every process: GiNaC orders terms by address-seeded hashes, and the verifier
// must not inherit that (it compiles sums and products in a canonical order).
TEST(VerifyDesignDeterminism, TheVerdictDoesNotDependOnTheProcess) {
  const std::string spec = std::string(STABILIS_SOURCE_DIR) + "/tests/cli/specs/pendulum_trim.yaml";
  const std::string dir = (fs::temp_directory_path() / ("stabilis_det_" + std::to_string(::getpid()))).string();
  const std::string bin = std::string(STABILIS_BINARY_DIR) + "/bin/stabilis";
  ASSERT_EQ(std::system((bin + " design " + spec + " --psi 1 -o " + dir + " > /dev/null").c_str()), 0);
  std::string first;
  for (int run = 0; run < 4; ++run) {
    const std::string out = dir + "/verify" + std::to_string(run) + ".json";
    ASSERT_EQ(std::system((bin + " verify --json " + dir + "/design.json > " + out).c_str()), 0) << run;
    std::ifstream in(out);
    std::stringstream text;
    text << in.rdbuf();
    if (run == 0) first = text.str();
    EXPECT_EQ(text.str(), first) << "run " << run;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace stabilis::pipeline

namespace stabilis::pipeline {
namespace {

// Issue #17: tune's progress (pipeline/progress.hpp) counts every ψ evaluation against a fixed
// budget, ends at the budget, then names the last stage; the tuned numbers do not depend on
// whether anyone listens.
TEST(TuneProgress, CountsEveryPsiEvaluationAndChangesNothing) {
  const LoadedPlant plant = LoadPlant(std::string(STABILIS_SOURCE_DIR) + "/problems/fuel_cell.yaml", true);
  struct Call {
    std::string label;
    int done, total;
  };
  std::vector<Call> calls;
  TuneRequest request;
  request.parameter = TuneParameter::kPsi;
  request.progress = [&calls](const std::string& label, int done, int total) { calls.push_back({label, done, total}); };
  const TuneOutcome listened = TuneDesign(plant, request);
  const TuneOutcome quiet = TuneDesign(plant, {TuneParameter::kPsi, certify::PsiObjective::kMinimizeEps, "", {}});
  ASSERT_TRUE(listened.psi && quiet.psi);
  EXPECT_EQ(listened.psi->psi_best, quiet.psi->psi_best);
  EXPECT_EQ(listened.psi->evaluations, quiet.psi->evaluations);

  ASSERT_GE(calls.size(), 3u);
  const int budget = calls.front().total;
  EXPECT_GT(budget, 0);
  int steps = 0, last = 0;
  for (const Call& c : calls) {
    if (c.total == 0) continue;  // a stage
    EXPECT_EQ(c.label, "tune psi");
    EXPECT_EQ(c.total, budget);
    EXPECT_GE(c.done, last) << "never backwards";
    last = c.done;
    ++steps;
  }
  EXPECT_EQ(last, budget) << "the bar ends full";
  EXPECT_EQ(steps, listened.psi->evaluations + 1) << "one call per evaluation, and the closing one";
  EXPECT_EQ(calls.back().label, "certify the chosen psi");
  EXPECT_EQ(calls.back().total, 0);
}

}  // namespace
}  // namespace stabilis::pipeline
