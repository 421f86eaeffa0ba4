// The design stage (lib/stabilis/pipeline/design_stage.hpp) on every bundled problem: whatever it
// calls certified, the independent verifier proves on the document it writes, and the region
// inequality η < φ·c holds in exact arithmetic on the stored doubles (checked here with GiNaC's
// rationals, not the verifier's code).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "stabilis/certify/verify_design.hpp"
#include "stabilis/pipeline/design_stage.hpp"
#include "stabilis/report/design_json.hpp"

namespace stabilis::pipeline {
namespace {

namespace fs = std::filesystem;

GiNaC::numeric Exact(double x) { return certify::verify::ExactFromDouble(x); }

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
  const report::DesignDocument doc = report::ParseDesignDocument(outcome.document.dump(1), GetParam());
  const certify::verify::DesignVerification v = certify::verify::VerifyDesign(plant.spec, doc.claim);
  ASSERT_TRUE(doc.claim.certificate.has_value());
  EXPECT_EQ(doc.claim.certificate->certified, c.certified);
  if (!c.certified) {
    // A design that claims nothing is not refuted either: its linear numbers are true.
    EXPECT_EQ(v.report.verdict, certify::verify::VerificationReport::Verdict::kNotCertified)
        << v.report.FullReport();
    return;
  }
  EXPECT_TRUE(v.report.verified()) << v.report.FullReport();
  EXPECT_EQ(c.verification, v.report.BriefReport());
  const auto& k = *doc.claim.certificate;
  EXPECT_LT(Exact(k.eta), Exact(k.phi) * Exact(k.c)) << "eta >= phi c on the stored numbers";
  EXPECT_GE(Exact(k.eta), Exact(k.lambda_max_R) * Exact(k.delta_bar) * Exact(k.delta_bar) / Exact(k.psi));
  EXPECT_GE(Exact(k.eps), Exact(k.eta) / (Exact(k.lambda_min_R) * Exact(k.phi)));
  ASSERT_GE(k.chain.size(), 1u);
  EXPECT_EQ(k.chain.front(), k.c);
  EXPECT_EQ(k.chain.back(), k.attracting_c);
}

INSTANTIATE_TEST_SUITE_P(Problems, EveryBundledProblem, ::testing::ValuesIn(ProblemsWithAController()),
                         [](const auto& info) { return info.param; });

// Hostile numbers in any numeric field of a certified document (NaN, ±inf, 0, negative, huge,
// subnormal) give a verdict, never a crash: FLINT aborts on a rational from NaN or a division by
// zero, so the verifier must test before it converts.
TEST(VerifyDesignHostile, EveryNumericFieldTakesAnyValue) {
  const LoadedPlant plant = LoadPlant(std::string(STABILIS_SOURCE_DIR) + "/problems/fuel_cell_certified.yaml", true);
  const DesignOutcome outcome = ComputeDesign(plant, {});
  ASSERT_TRUE(outcome.certified);
  const nlohmann::json honest = outcome.document;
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
                               key == "/certificate/region/c_estimate";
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
        const report::DesignDocument parsed = report::ParseDesignDocument(doc.dump(), "hostile.json");
        const certify::verify::DesignVerification v = certify::verify::VerifyDesign(plant.spec, parsed.claim);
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
