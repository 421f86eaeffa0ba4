// The verdicts a user reads (issue #17, "Verdicts and exit codes"): a design that claims nothing
// is NOT CERTIFIED, a no_region design says how far its best level missed, an uncontrollable
// plant is a negative verdict (exit 1) in the spec's names, and a design that was not accepted
// is refused by export (unless --force) and named by verify.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli/cli_test_util.hpp"

namespace stabilis::testing {
namespace {

namespace fs = std::filesystem;

std::string VerdictSpec(const std::string& name) {
  return std::string(STABILIS_SOURCE_DIR) + "/tests/cli/specs/" + name;
}

using Verdicts = ScratchDirTest;

TEST_F(Verdicts, ADesignWithoutACertificateSectionIsNotCertifiedNotRefuted) {
  const RunResult d = RunStabilis("design --no-certificate " + Problem("fuel_cell.yaml") + " -o " + Path("a"));
  ASSERT_EQ(d.exit_code, 0) << d.out << d.err;
  ASSERT_FALSE(nlohmann::json::parse(Slurp(Path("a/design.json"))).contains("certificate"));
  const RunResult v = RunStabilis("verify " + Path("a/design.json"));
  EXPECT_EQ(v.exit_code, 1) << v.out << v.err;
  EXPECT_NE(v.out.find("NOT CERTIFIED: the design claims no certified region"), std::string::npos) << v.out;
  EXPECT_EQ(v.out.find("REFUTED"), std::string::npos) << v.out;
  const RunResult j = RunStabilis("verify --json " + Path("a/design.json"));
  EXPECT_EQ(j.exit_code, 1);
  EXPECT_EQ(nlohmann::json::parse(j.out)["verdict"], "NOT CERTIFIED");
}

// The paper's ψ = 0.1 and disturbances: no level holds. The headline says by how much the best
// one missed instead of printing eta = 0 and eps = 0, and design.json records it.
TEST_F(Verdicts, NoRegionSaysTheSmallestRatioAndItsLevel) {
  const RunResult d = RunStabilis("design " + Problem("fuel_cell.yaml") + " -o " + Path("b"));
  ASSERT_EQ(d.exit_code, 1) << d.out << d.err;
  EXPECT_NE(d.out.find("no_region"), std::string::npos) << d.out;
  EXPECT_NE(d.out.find("the smallest eta(c)/(phi*c) is "), std::string::npos) << d.out;
  EXPECT_EQ(d.out.find("eta=0"), std::string::npos) << d.out;
  nlohmann::json doc = nlohmann::json::parse(Slurp(Path("b/design.json")));
  const nlohmann::json& region = doc["certificate"]["region"];
  ASSERT_TRUE(region.contains("min_eta_ratio")) << region.dump(1);
  EXPECT_GE(region["min_eta_ratio"].get<double>(), 1.0);  // no level holds
  EXPECT_GT(region["min_eta_ratio_c"].get<double>(), 0.0);
  // A document written before these fields is still read.
  doc["certificate"]["region"].erase("min_eta_ratio");
  doc["certificate"]["region"].erase("min_eta_ratio_c");
  std::ofstream(Path("old.json")) << doc.dump(1);
  const RunResult v = RunStabilis("verify " + Path("old.json") + " --spec " + Problem("fuel_cell.yaml"));
  EXPECT_EQ(v.exit_code, 1) << v.out << v.err;
  EXPECT_NE(v.out.find("NOT CERTIFIED"), std::string::npos) << v.out;
}

// The manipulator's remainder has a pole (x3^2 in a denominator) inside the box of every level
// above the first: the headline says that this, not the ratio, is what ended the scan.
TEST_F(Verdicts, NoRegionSaysWhenTheScanEndedOnAnUnboundedRemainder) {
  const RunResult d = RunStabilis("design " + Problem("manipulator.yaml"));
  ASSERT_EQ(d.exit_code, 1) << d.out << d.err;
  EXPECT_NE(d.out.find("the smallest eta(c)/(phi*c) is "), std::string::npos) << d.out;
  EXPECT_NE(d.out.find("above it delta_bar has no bound"), std::string::npos) << d.out;
  EXPECT_NE(d.out.find("f2 (d x2/dt)"), std::string::npos) << d.out;  // the component, by its state
}

// An uncontrollable mode left out of the requested spectrum: a negative verdict (exit 1, not 2),
// said with the spec's names — no internal function names, no u1/x2 indices.
TEST_F(Verdicts, AnUncontrollablePlantIsANegativeVerdictInTheSpecsNames) {
  const std::string spec = VerdictSpec("uncontrollable_tanks.yaml");
  for (const std::string& command : {"design " + spec + " -o " + Path("c"), "tune " + spec + " --param psi",
                                     "report " + spec + " -o " + Path("r")}) {
    const RunResult r = RunStabilis(command);
    EXPECT_EQ(r.exit_code, 1) << command << "\n" << r.out << r.err;
    EXPECT_NE(r.err.find("not controllable"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("no input (valve) moves the mode at -2 of level_b"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("PlacePoles"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("u1"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("x2"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
  }
  EXPECT_FALSE(fs::exists(Path("c/design.json")));
  const RunResult design_json = RunStabilis("design --json " + spec);
  EXPECT_EQ(design_json.exit_code, 1);
  const nlohmann::json verdict = nlohmann::json::parse(design_json.out);  // one document, nothing else
  EXPECT_EQ(verdict["verdict"], "not controllable");
  EXPECT_NE(verdict["message"].get<std::string>().find("level_b"), std::string::npos);
  const RunResult check = RunStabilis("check " + spec);
  EXPECT_EQ(check.exit_code, 1) << check.out << check.err;
  EXPECT_NE(check.out.find("verdict: NOT controllable: no input (valve) moves the mode at -2 of level_b"),
            std::string::npos)
      << check.out;
  const RunResult json = RunStabilis("check --json " + spec);
  EXPECT_EQ(nlohmann::json::parse(json.out)["controllability"]["explanation"],
            "no input (valve) moves the mode at -2 of level_b");
}

// An unreachable structured spectrum: design.json says accepted: false. export refuses it without
// --force, and with it writes the reason into the banner; verify names it on a line of its own.
TEST_F(Verdicts, ADesignNotAcceptedIsRefusedByExportAndNamedByVerify) {
  std::string spec = Slurp(Problem("fuel_cell_eigenvalues.yaml"));
  const std::string from = "eigenvalues: [";
  spec.replace(spec.find(from), spec.find(']', spec.find(from)) - spec.find(from) + 1,
               "eigenvalues: [-100+50i, -100-50i, -30]");
  std::ofstream(Path("complex.yaml")) << spec;
  const RunResult d = RunStabilis("design --no-certificate " + Path("complex.yaml") + " -o " + Path("d"));
  ASSERT_EQ(d.exit_code, 1) << d.out << d.err;
  // design says so once, as its last line before the file it wrote.
  const std::size_t said = d.out.find("design NOT accepted: ");
  ASSERT_NE(said, std::string::npos) << d.out;
  EXPECT_EQ(d.out.find("design NOT accepted: ", said + 1), std::string::npos) << d.out;
  const std::string design = Path("d/design.json");
  ASSERT_FALSE(nlohmann::json::parse(Slurp(design))["controller"]["accepted"].get<bool>());

  const RunResult refused = RunStabilis("export " + design + " --format cpp-header -o " + Path("k.hpp"));
  EXPECT_EQ(refused.exit_code, 1) << refused.out << refused.err;
  EXPECT_NE(refused.err.find("not accepted"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("--force"), std::string::npos) << refused.err;
  EXPECT_EQ(std::count(refused.err.begin(), refused.err.end(), '\n'), 1) << refused.err;
  EXPECT_FALSE(fs::exists(Path("k.hpp")));

  for (const char* format : {"cpp-header", "c-header"}) {
    const RunResult forced =
        RunStabilis("export " + design + " --force --format " + format + " -o " + Path("k_" + std::string(format)));
    ASSERT_EQ(forced.exit_code, 0) << forced.err;
    const std::string header = Slurp(Path("k_" + std::string(format)));
    const std::string banner = header.substr(0, header.find("#"));
    EXPECT_NE(banner.find("design NOT ACCEPTED, exported anyway (--force): "), std::string::npos) << banner;
    EXPECT_NE(banner.find("not reachable"), std::string::npos) << banner;
  }
  const RunResult forced_json = RunStabilis("export " + design + " --force --format json -o " + Path("k.json"));
  ASSERT_EQ(forced_json.exit_code, 0) << forced_json.err;
  EXPECT_TRUE(nlohmann::json::parse(Slurp(Path("k.json"))).contains("not_accepted"));

  const RunResult v = RunStabilis("verify " + design + " --spec " + Path("complex.yaml"));
  EXPECT_EQ(v.exit_code, 1) << v.out << v.err;  // no certificate: NOT CERTIFIED, as before
  EXPECT_NE(v.out.find("design NOT accepted: "), std::string::npos) << v.out;
  EXPECT_NE(v.out.find("NOT CERTIFIED"), std::string::npos) << v.out;
  const nlohmann::json j = nlohmann::json::parse(RunStabilis("verify --json " + design + " --spec " +
                                                             Path("complex.yaml")).out);
  EXPECT_FALSE(j["design_accepted"].get<bool>());
  EXPECT_NE(j["not_accepted_reason"].get<std::string>().find("not reachable"), std::string::npos);
  EXPECT_EQ(j["verdict"], "NOT CERTIFIED");
}

}  // namespace
}  // namespace stabilis::testing
