// reports/ is what the code produces, and nothing in it depends on a problem's name: each
// checked-in report is regenerated into the build folder (tools/make_reports.sh's command for one
// problem) from a copy of its spec whose `name:` is changed, and its summary.json compared with
// the checked-in one — the name to the copy's, numbers to a relative 1e-6 (the figures are
// deterministic per seed; the tolerance absorbs libm / BLAS differences between machines),
// everything else exactly. Regenerate after an intended change with tools/make_reports.sh and
// commit reports/.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json Load(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return json::parse(s.str());
}

void Compare(const json& want, const json& got, const std::string& where, std::vector<std::string>* diffs) {
  if (want.is_number() && got.is_number()) {
    const double a = want.get<double>(), b = got.get<double>();
    if (std::fabs(a - b) > 1e-6 * std::max(std::fabs(a), std::fabs(b)) + 1e-12) {
      diffs->push_back(where + ": checked in " + want.dump() + ", produced " + got.dump());
    }
  } else if (want.is_object() && got.is_object()) {
    for (auto it = want.begin(); it != want.end(); ++it) {
      if (!got.contains(it.key())) {
        diffs->push_back(where + "." + it.key() + ": missing from the produced report");
      } else {
        Compare(it.value(), got[it.key()], where + "." + it.key(), diffs);
      }
    }
    for (auto it = got.begin(); it != got.end(); ++it) {
      if (!want.contains(it.key())) diffs->push_back(where + "." + it.key() + ": not in the checked-in report");
    }
  } else if (want.is_array() && got.is_array() && want.size() == got.size()) {
    for (size_t i = 0; i < want.size(); ++i) Compare(want[i], got[i], where + "[" + std::to_string(i) + "]", diffs);
  } else if (want != got) {
    diffs->push_back(where + ": checked in " + want.dump() + ", produced " + got.dump());
  }
}

// Issue 21's target on the bundled problems, from the design the test has just produced: the
// direct decrease proof's level (proven by the verifier in the design stage) against the sampled
// falsification level of the same R, at least 0.8x its value measured with this build and at
// least 0.25 where the target is met. Every proven level lies below the falsification level (a
// sampled V' >= 0 inside it would mean an unsound proof). The robust manipulators (the moving
// form at ±20 %, where the shell proves nothing within its budget) miss the target; their figures
// are held at 0.8x.
void ExpectTheDecreaseLevelsShare(const std::string& name, const json& design) {
  const std::map<std::string, double> measured = {
      {"cart_pole", 0.5477},           {"fuel_cell_certified", 0.8452}, {"fuel_cell_embedded", 0.8452},
      {"fuel_cell_robust", 0.5537},    {"manipulator_embedded", 0.7856}, {"manipulator_robust", 0.001181},
      {"manipulator_robust_tuned", 0.005137}};
  const json c = design.value("certificate", json::object());
  const double falsification = c.value("region", json::object()).value("falsification_c", 0.0);
  const bool decrease = c.contains("decrease") && c["decrease"].is_object();
  const auto it = measured.find(name);
  if (it != measured.end()) {
    ASSERT_TRUE(decrease && falsification > 0) << name << ": no decrease record or no falsification level";
  }
  if (!decrease || !(falsification > 0)) return;
  const double share = c["decrease"]["c"].get<double>() / falsification;
  EXPECT_LT(share, 1.0) << name << ": sampled V' >= 0 inside the proven decrease region";
  if (it == measured.end()) return;
  EXPECT_GE(share, 0.8 * it->second) << name;
  if (it->second >= 0.25) {
    EXPECT_GE(share, 0.25) << name << ": issue 21's target";
  }
}

class ReportsUpToDate : public ::testing::TestWithParam<std::string> {};

TEST_P(ReportsUpToDate, SummaryMatchesWhatTheCodeProduces) {
  const std::string name = GetParam();
  const fs::path check = fs::path(STABILIS_BINARY_DIR) / "reports-check";
  const fs::path out = check / name;
  // The renamed copy sits at the same relative path (problems/NAME.yaml) under its own root, so
  // that everything but the name and the file's hash is what the original gives.
  const std::string renamed = "renamed_" + name;
  {
    std::ifstream in(fs::path(STABILIS_SOURCE_DIR) / "problems" / (name + ".yaml"));
    std::stringstream text;
    text << in.rdbuf();
    std::string spec = text.str();
    const std::string key = "\nname: " + name + "\n";
    const std::size_t at = spec.find(key);
    ASSERT_NE(at, std::string::npos) << "problems/" << name << ".yaml has no line 'name: " << name << "'";
    spec.replace(at, key.size(), "\nname: " + renamed + "\n");
    fs::create_directories(check / "renamed" / "problems");
    std::ofstream(check / "renamed" / "problems" / (name + ".yaml")) << spec;
  }
  const std::string command = "cd " + (check / "renamed").string() + " && " + STABILIS_BINARY_DIR +
                              "/bin/stabilis report problems/" + name + ".yaml -o " + out.string() + " > /dev/null";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) <= 1) << command;
  std::vector<std::string> diffs;
  json produced = Load(out / "summary.json");
  EXPECT_EQ(produced.value("spec", ""), renamed);
  produced["spec"] = name;
  Compare(Load(fs::path(STABILIS_SOURCE_DIR) / "reports" / name / "summary.json"), produced, name, &diffs);
  std::string all;
  for (const auto& d : diffs) all += "  " + d + "\n";
  EXPECT_TRUE(diffs.empty()) << "reports/" << name << " is stale (run tools/make_reports.sh):\n" << all;
  for (const char* file : {"report.md", "design.json"}) EXPECT_TRUE(fs::exists(out / file)) << file;
  ExpectTheDecreaseLevelsShare(name, Load(out / "design.json"));
}

std::vector<std::string> CheckedInReports() {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(fs::path(STABILIS_SOURCE_DIR) / "reports")) {
    if (entry.is_directory() && fs::exists(entry.path() / "summary.json")) names.push_back(entry.path().filename());
  }
  std::sort(names.begin(), names.end());
  return names;
}

INSTANTIATE_TEST_SUITE_P(Reports, ReportsUpToDate, ::testing::ValuesIn(CheckedInReports()),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

// Every checked-in design that calls itself certified is VERIFIED by `stabilis verify` against its
// spec, and one that does not is NOT CERTIFIED (never REFUTED: what it does state is true).
class CheckedInDesigns : public ::testing::TestWithParam<std::string> {};

TEST_P(CheckedInDesigns, VerifyAgreesWithWhatTheyClaim) {
  const std::string name = GetParam();
  const fs::path design = fs::path(STABILIS_SOURCE_DIR) / "reports" / name / "design.json";
  const json doc = Load(design);
  const bool certified = doc.contains("certificate") && doc["certificate"]["certified"].get<bool>();
  const fs::path out = fs::path(STABILIS_BINARY_DIR) / ("verify-" + name + ".json");
  const std::string command = std::string(STABILIS_BINARY_DIR) + "/bin/stabilis verify --json --spec " +
                              STABILIS_SOURCE_DIR + "/problems/" + name + ".yaml " + design.string() + " > " +
                              out.string();
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status)) << command;
  const json verdict = Load(out);
  fs::remove(out);
  EXPECT_EQ(WEXITSTATUS(status), certified ? 0 : 1) << verdict.dump(1);
  EXPECT_EQ(verdict["verdict"], certified ? "VERIFIED" : "NOT CERTIFIED") << verdict.dump(1);
}

INSTANTIATE_TEST_SUITE_P(Reports, CheckedInDesigns, ::testing::ValuesIn(CheckedInReports()),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

}  // namespace
