// CLI contract of simulate, export and report: results on good input, exit 2 with a positioned
// error and nothing written on bad input.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

#include "cli/cli_test_util.hpp"

namespace stabilis::testing {
namespace {

namespace fs = std::filesystem;

fs::path Scratch(const std::string& name) {
  const fs::path dir = fs::path(STABILIS_BINARY_DIR) / "cli-scratch" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(SimulateCommand, WritesTheRunsAndTheCertificateCheck) {
  const fs::path dir = Scratch("simulate");
  const RunResult r = RunStabilis("simulate " + Problem("fuel_cell_certified.yaml") + " --seeds 2 --json -o " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["schema"], "stabilis.simulation");
  EXPECT_EQ(doc["proposed"]["monte_carlo"]["runs"], 2);
  EXPECT_TRUE(doc["proposed"]["nominal_metrics"]["certificate_check"]["held"].get<bool>());
  EXPECT_TRUE(fs::exists(dir / "trajectory.csv"));
  EXPECT_TRUE(fs::exists(dir / "simulation.json"));
}

TEST(SimulateCommand, SpecWithoutSimulationSectionIsBadInput) {
  const fs::path dir = Scratch("simulate-bad");
  const RunResult r = RunStabilis("simulate " + Problem("fuel_cell_eigenvalues.yaml") + " -o " + dir.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("fuel_cell_eigenvalues.yaml:1:1: error: the spec has no 'simulation' section"), std::string::npos)
      << r.err;
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(SimulateCommand, RefusesADesignOfAnotherSpec) {
  const fs::path dir = Scratch("simulate-hash");
  ASSERT_EQ(RunStabilis("design " + Problem("fuel_cell.yaml") + " --psi 38.2 -o " + dir.string()).exit_code, 0);
  const RunResult r = RunStabilis("simulate " + Problem("fuel_cell_certified.yaml") + " --design " +
                                  (dir / "design.json").string() + " --seeds 1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("another version of the spec"), std::string::npos) << r.err;
}

// `text` with its one occurrence of `from` replaced by `to`.
std::string Replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

void WriteFile(const fs::path& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

// issue 17, "No override of a start": a design stays its spec's when only the experiments or the
// comments change, and stops being it when anything the design depends on changes.
TEST(SimulateCommand, ADesignIsItsSpecsUntilWhatItDependsOnChanges) {
  const fs::path dir = Scratch("simulate-design-hash");
  const std::string original = Slurp(Problem("fuel_cell.yaml"));
  WriteFile(dir / "fuel_cell.yaml", original);
  ASSERT_EQ(RunStabilis("design " + (dir / "fuel_cell.yaml").string() + " --psi 38.2 -o " + dir.string()).exit_code, 0);
  const std::string design = (dir / "design.json").string();
  const auto doc = nlohmann::json::parse(Slurp(design));
  ASSERT_TRUE(doc["spec"].contains("design_sha256"));
  EXPECT_EQ(doc["spec"]["design_sha256"].get<std::string>().size(), 64u);
  const RunResult honest = RunStabilis("verify --spec " + (dir / "fuel_cell.yaml").string() + " " + design);
  ASSERT_EQ(honest.exit_code, 0) << honest.out;

  struct Case {
    const char* what;
    std::string text;
    bool same_design;
  };
  const Case cases[] = {
      {"simulation.x0", Replaced(original, "  x0: 5\n", "  x0: [4, 3, 2]\n"), true},
      {"simulation.t_final", Replaced(original, "  t_final: 1\n", "  t_final: 0.5\n"), true},
      {"a comment", original + "\n# edited after the design\n", true},
      {"the baseline", Replaced(original, "switching_gain: [0.875, 1.75, 8.75]", "switching_gain: [1, 1.75, 8.75]"), true},
      {"a parameter", Replaced(original, "{value: 353, unit: K}", "{value: 354, unit: K}"), false},
      {"the dynamics", Replaced(original, "Rm*Tm/VC*2*Kr*Ac*u3 + ", "Rm*Tm/VC*2*Kr*Ac*u3*1.01 + "), false},
      {"the controller", Replaced(original, "u3: {x3: 10}", "u3: {x3: 11}"), false},
      {"the uncertainty", Replaced(original, "  state: [5, 5, 5]\n", "  state: [5, 5, 6]\n"), false},
  };
  for (const Case& c : cases) {
    const std::string spec = (dir / "edited.yaml").string();
    WriteFile(spec, c.text);
    const RunResult sim = RunStabilis("simulate " + spec + " --design " + design + " --seeds 1");
    const RunResult verify = RunStabilis("verify --spec " + spec + " " + design);
    if (c.same_design) {
      EXPECT_EQ(sim.exit_code, 0) << c.what << "\n" << sim.err;
      EXPECT_EQ(verify.exit_code, 0) << c.what << "\n" << verify.out;
    } else {
      EXPECT_EQ(sim.exit_code, 2) << c.what;
      EXPECT_NE(sim.err.find("another version of the spec"), std::string::npos) << c.what << "\n" << sim.err;
      EXPECT_EQ(verify.exit_code, 1) << c.what << "\n" << verify.out;
      EXPECT_NE(verify.out.find("spec hash"), std::string::npos) << c.what << "\n" << verify.out;
    }
  }

  // The file's hash is informational once the design hash is there: changing it alone changes nothing.
  auto file_hash_changed = doc;
  file_hash_changed["spec"]["sha256"] = std::string(64, '0');
  WriteFile(dir / "file_hash.json", file_hash_changed.dump(1));
  EXPECT_EQ(RunStabilis("verify --spec " + (dir / "fuel_cell.yaml").string() + " " + (dir / "file_hash.json").string())
                .exit_code,
            0);
}

TEST(SimulateCommand, ADocumentWithoutTheDesignHashIsComparedByTheFilesHash) {
  const fs::path dir = Scratch("simulate-older-design");
  const std::string original = Slurp(Problem("fuel_cell.yaml"));
  WriteFile(dir / "fuel_cell.yaml", original);
  WriteFile(dir / "x0.yaml", Replaced(original, "  x0: 5\n", "  x0: 4\n"));
  ASSERT_EQ(RunStabilis("design " + (dir / "fuel_cell.yaml").string() + " --psi 38.2 -o " + dir.string()).exit_code, 0);
  auto doc = nlohmann::json::parse(Slurp((dir / "design.json").string()));
  doc["spec"].erase("design_sha256");
  const std::string older = (dir / "older.json").string();
  WriteFile(older, doc.dump(1));
  EXPECT_EQ(RunStabilis("simulate " + (dir / "fuel_cell.yaml").string() + " --design " + older + " --seeds 1").exit_code, 0);
  EXPECT_EQ(RunStabilis("verify --spec " + (dir / "fuel_cell.yaml").string() + " " + older).exit_code, 0);
  const RunResult sim = RunStabilis("simulate " + (dir / "x0.yaml").string() + " --design " + older + " --seeds 1");
  EXPECT_EQ(sim.exit_code, 2);
  EXPECT_NE(sim.err.find("another version of the spec"), std::string::npos) << sim.err;
  EXPECT_NE(sim.err.find("no spec.design_sha256"), std::string::npos) << sim.err;
  const RunResult verify = RunStabilis("verify --spec " + (dir / "x0.yaml").string() + " " + older);
  EXPECT_EQ(verify.exit_code, 1) << verify.out;
  EXPECT_NE(verify.out.find("spec hash"), std::string::npos) << verify.out;
}

TEST(SimulateCommand, StartAndDurationOverridesChangeTheRunAndAreRecorded) {
  const fs::path dir = Scratch("simulate-overrides");
  const RunResult plain = RunStabilis("simulate " + Problem("fuel_cell.yaml") + " --seeds 1 --json");
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  const auto before = nlohmann::json::parse(plain.out);
  EXPECT_TRUE(before["setup"]["overridden"].empty());
  EXPECT_EQ(before["setup"]["x0"], nlohmann::json::parse("[5, 5, 5]"));

  const RunResult r = RunStabilis("simulate " + Problem("fuel_cell.yaml") +
                                  " --seeds 1 --x0 \"-1, 2,3\" --t-final 0.5 --json -o " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["setup"]["x0"], nlohmann::json::parse("[-1, 2, 3]"));
  EXPECT_EQ(doc["setup"]["t_final"], 0.5);
  EXPECT_EQ(doc["setup"]["overridden"]["x0"], nlohmann::json::parse("[5, 5, 5]"));
  EXPECT_EQ(doc["setup"]["overridden"]["t_final"], 1.0);
  EXPECT_EQ(doc["proposed"]["nominal"]["t_end"], 0.5);
  EXPECT_NE(doc["proposed"]["nominal"]["rmse"], before["proposed"]["nominal"]["rmse"]);
  EXPECT_EQ(nlohmann::json::parse(Slurp((dir / "simulation.json").string())), doc);

  // One value is every state's, as in the spec; the text output names the override.
  const RunResult one = RunStabilis("simulate " + Problem("fuel_cell.yaml") + " --seeds 1 --x0 2 --t-final=0.25");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  EXPECT_NE(one.out.find("from --x0 over 0.25 s (--t-final)"), std::string::npos) << one.out;
}

TEST(SimulateCommand, BadOverridesArePositionedArgumentErrors) {
  const fs::path dir = Scratch("simulate-bad-overrides");
  struct Case {
    std::string arguments, error;
  };
  const Case cases[] = {
      {"--x0 \"1,2\"", "--x0:1:4: error: 2 values given, expected 3 (one per state: x1, x2, x3)"},
      {"--x0 \"1,2,3,4\"", "--x0:1:7: error: 4 values given, expected 3"},
      {"--x0 \"1, abc,3\"", "--x0:1:4: error: expected a number (such as -0.5 or 1e3), found 'abc'"},
      {"--x0 \"1,2x,3\"", "--x0:1:4: error: unexpected 'x' in the number '2x'"},
      {"--x0 \"1,,3\"", "--x0:1:3: error: expected a number (such as -0.5 or 1e3), found an empty item"},
      {"--x0 \"1,inf,3\"", "--x0:1:3: error: a number must be finite, found 'inf'"},
      {"--t-final 0", "--t-final:1:1: error: t_final must be > 0, found 0"},
      {"--t-final=-1", "--t-final:1:1: error: t_final must be > 0, found -1"},
      {"--t-final abc", "--t-final:1:1: error: expected a number (such as -0.5 or 1e3), found 'abc'"},
      {"--t-final \"1, 2\"", "--t-final:1:4: error: expected one number (the duration), found 2"},
  };
  for (const Case& c : cases) {
    const RunResult r = RunStabilis("simulate " + Problem("fuel_cell.yaml") + " --seeds 1 " + c.arguments + " -o " +
                                    dir.string());
    EXPECT_EQ(r.exit_code, 2) << c.arguments << "\n" << r.err;
    EXPECT_EQ(r.err.rfind(c.error, 0), 0u) << c.arguments << "\n" << r.err;
    EXPECT_TRUE(fs::is_empty(dir)) << c.arguments;
  }
  const RunResult homotopy = RunStabilis("simulate " + Problem("fold_scalar.yaml") + " --x0 1");
  EXPECT_EQ(homotopy.exit_code, 2);
  EXPECT_NE(homotopy.err.find("--x0: error: a homotopy spec's starts"), std::string::npos) << homotopy.err;
}

TEST(ExportCommand, BadFormatWritesNothing) {
  const fs::path dir = Scratch("export-bad");
  ASSERT_EQ(RunStabilis("design " + Problem("fuel_cell.yaml") + " --psi 38.2 -o " + dir.string()).exit_code, 0);
  const RunResult r = RunStabilis("export " + (dir / "design.json").string() + " --format rust -o " + (dir / "g.rs").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--format must be c-header, cpp-header or json"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "g.rs"));
}

TEST(ExportCommand, BrokenDesignJsonIsPositioned) {
  const fs::path dir = Scratch("export-json");
  {
    std::ofstream out(dir / "design.json");
    out << "{\n  \"schema\": \"stabilis.design\",\n  oops\n}\n";
  }
  const RunResult r = RunStabilis("export " + (dir / "design.json").string() + " --format json -o " +
                                  (dir / "out.json").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("design.json:3:"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out.json"));
}

TEST(ReportCommand, NeedsAnOutputFolder) {
  const RunResult r = RunStabilis("report " + Problem("fuel_cell.yaml"));
  EXPECT_EQ(r.exit_code, 2);
}

TEST(ReportCommand, JsonListsTheFilesAndTheSummary) {
  const fs::path dir = Scratch("report-json");
  const RunResult r = RunStabilis("report " + Problem("fold_scalar.yaml") + " --json -o " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["exit_code"], 0);
  EXPECT_EQ(doc["summary"]["spec"], "fold_scalar");
  EXPECT_TRUE(doc["summary"]["scenarios"]["homotopy"]["arrived"].get<bool>());
  ASSERT_FALSE(doc["files"].empty());
  for (const auto& name : doc["files"]) EXPECT_TRUE(fs::exists(dir / name.get<std::string>())) << name;
}

TEST(ExportCommand, JsonDescribesTheFileWrittenAndNeedsOne) {
  const fs::path dir = Scratch("export-json-flag");
  ASSERT_EQ(RunStabilis("design " + Problem("fuel_cell.yaml") + " --psi 38.2 -o " + dir.string()).exit_code, 0);
  const std::string design = (dir / "design.json").string();
  const RunResult r = RunStabilis("export " + design + " --format c-header --json -o " + (dir / "g.h").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["bytes"].get<std::size_t>(), Slurp((dir / "g.h").string()).size());
  EXPECT_EQ(doc["format"], "c-header");
  const RunResult to_stdout = RunStabilis("export " + design + " --format c-header --json");
  EXPECT_EQ(to_stdout.exit_code, 2);
  EXPECT_NE(to_stdout.err.find("needs -o FILE"), std::string::npos) << to_stdout.err;
  EXPECT_TRUE(to_stdout.out.empty());
}

TEST(SimulateCommand, RunsTheScenariosOfAHomotopySpec) {
  const fs::path dir = Scratch("simulate-homotopy");
  const RunResult r = RunStabilis("simulate " + Problem("fold_scalar.yaml") + " --json -o " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["schema"], "stabilis.homotopy-simulation");
  EXPECT_EQ(doc["scenarios"]["plain_fl"]["status"], "singular_decoupling");  // the fold stops plain FL
  EXPECT_TRUE(doc["scenarios"]["homotopy"]["arrived"].get<bool>());
  EXPECT_EQ(doc["scenarios"]["sampled"]["simulator"], "sampled");
  for (const char* file : {"simulation.json", "plain_fl.csv", "homotopy.csv", "sampled.csv"}) {
    EXPECT_TRUE(fs::exists(dir / file)) << file;
  }
  EXPECT_EQ(Slurp((dir / "homotopy.csv").string()).rfind("t,lambda,x,y,u\n", 0), 0u);
  const RunResult seeds = RunStabilis("simulate " + Problem("fold_scalar.yaml") + " --seeds 3");
  EXPECT_EQ(seeds.exit_code, 2);
  EXPECT_NE(seeds.err.find("part of its scenarios"), std::string::npos) << seeds.err;
}

}  // namespace
}  // namespace stabilis::testing

namespace stabilis::testing {
namespace {

// A folder that cannot be created is bad input (exit 2, "DIR: error: ..."), not an internal error.
TEST(OutputFolders, UncreatableFolderIsBadInput) {
  const fs::path dir = Scratch("uncreatable");
  { std::ofstream(dir / "a_file") << "x"; }
  for (const std::string& out : {std::string("/proc/stabilis_out"), (dir / "a_file").string()}) {
    const RunResult r = RunStabilis("design " + Problem("fuel_cell.yaml") + " --no-certificate -o " + out);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(r.err.rfind(out + ": error: ", 0), 0u) << r.err;
  }
}

}  // namespace
}  // namespace stabilis::testing
