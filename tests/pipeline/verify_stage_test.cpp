// pipeline::VerifyDesignText: the verify stage on a document's text, as `report` runs it on the
// design.json it has just built and `verify` on a file: a state-feedback design, the same text
// with one gain changed, a homotopy outer-loop design, and text that is no design at all.
#include "stabilis/pipeline/verify_stage.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "stabilis/model/error.hpp"
#include "stabilis/pipeline/design_stage.hpp"

namespace stabilis::pipeline {
namespace {

std::string Problem(const std::string& name) { return std::string(STABILIS_SOURCE_DIR) + "/problems/" + name + ".yaml"; }

TEST(VerifyStage, ADesignsOwnTextIsVerifiedAndAChangedGainIsNot) {
  const LoadedPlant plant = LoadPlant(Problem("fuel_cell_certified"), true);
  const DesignOutcome outcome = ComputeDesign(plant, {});
  ASSERT_TRUE(outcome.certified);
  const std::string text = report::DesignArtifactToJson(outcome.artifact).dump(1);
  const VerifyStageResult honest = VerifyDesignText(plant.spec, text, "design.json");
  EXPECT_TRUE(honest.verified()) << honest.report.BriefReport();
  EXPECT_TRUE(honest.exact_data);
  EXPECT_EQ(SpecFileOfDesign(text, "design.json"), plant.spec.file);

  nlohmann::json edited = report::DesignArtifactToJson(outcome.artifact);
  edited["controller"]["K"][0][0] = edited["controller"]["K"][0][0].get<double>() * 1.001;
  const VerifyStageResult tampered = VerifyDesignText(plant.spec, edited.dump(1), "design.json");
  EXPECT_FALSE(tampered.verified());
}

TEST(VerifyStage, AHomotopyDesignGoesToTheOuterLoopVerifier) {
  // The design.json `stabilis report` wrote for the MIMO example, and the same with another
  // outer gain: the outer-loop verifier rebuilds A_C from the spec's gains and refuses it.
  const model::PlantSpec spec = model::ReadPlantSpec(Problem("mimo_example"));
  std::ifstream in(std::string(STABILIS_SOURCE_DIR) + "/reports/mimo_example/design.json");
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json doc = nlohmann::json::parse(text.str());
  doc["spec"]["sha256"] = spec.hash;  // the checked-in report may predate a comment in the spec
  const VerifyStageResult honest = VerifyDesignText(spec, doc.dump(1), "design.json");
  EXPECT_TRUE(honest.verified()) << honest.report.BriefReport();
  EXPECT_EQ(SpecFileOfDesign(doc.dump(1), "design.json"), "problems/mimo_example.yaml");
  doc["controller"]["outer_gain"] = {50};
  const VerifyStageResult edited = VerifyDesignText(spec, doc.dump(1), "design.json");
  EXPECT_FALSE(edited.verified());
  EXPECT_NE(edited.report.first_failure.find("outer_gain"), std::string::npos) << edited.report.first_failure;
}

TEST(VerifyStage, TextThatIsNoDesignIsBadInput) {
  const model::PlantSpec spec = model::ReadPlantSpec(Problem("fuel_cell"));
  EXPECT_THROW(VerifyDesignText(spec, "{\"schema\": \"stabilis.design\"}", "d.json"), InputError);
  EXPECT_THROW(VerifyDesignText(spec, "not json", "d.json"), InputError);
}

TEST(VerifyStage, AFileFindsItsSpecBesideItAndTheVerdictGoesToJson) {
  namespace fs = std::filesystem;
  const LoadedPlant plant = LoadPlant(Problem("fuel_cell_certified"), true);
  const DesignOutcome outcome = ComputeDesign(plant, {});
  ASSERT_TRUE(outcome.certified);
  const fs::path dir = fs::temp_directory_path() / ("stabilis_verify_file_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  fs::create_directories(dir);
  nlohmann::json doc = report::DesignArtifactToJson(outcome.artifact);
  doc["spec"]["file"] = "elsewhere/fuel_cell_certified.yaml";  // not there: the copy beside the design is used
  fs::copy_file(Problem("fuel_cell_certified"), dir / "fuel_cell_certified.yaml", fs::copy_options::overwrite_existing);
  std::ofstream(dir / "design.json") << doc.dump(1);
  const VerifyFileResult r = VerifyDesignFile((dir / "design.json").string(), "");
  EXPECT_EQ(fs::path(r.spec_path), dir / "fuel_cell_certified.yaml");
  EXPECT_TRUE(r.result.verified()) << r.result.report.BriefReport();
  const nlohmann::json j = VerifyStageResultToJson(r.result);
  EXPECT_EQ(j["verdict"], "VERIFIED");
  EXPECT_EQ(j["checks"].size(), r.result.report.checks.size());
  EXPECT_TRUE(j.contains("proven"));
  EXPECT_LE(j["proven"]["lambda_min_R_at_least"].get<double>(), j["proven"]["lambda_max_R_at_most"].get<double>());

  fs::remove(dir / "fuel_cell_certified.yaml");
  try {
    VerifyDesignFile((dir / "design.json").string(), "");
    ADD_FAILURE() << "no error without a spec";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot find the spec"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace stabilis::pipeline
