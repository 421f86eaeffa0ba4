// Hostile plant specs (issue #8): each input must give a positioned error
// "FILE:LINE:COL: error: ..." (an InputError; exit code 2 on the CLI, nothing written) or a
// correct result, in bounded time and memory. Bounds enforced by the readers (and what they cost):
//   * expressions nest at most 256 levels deep (expression.cpp), so 10^5 '(' cannot overflow the
//     stack of the recursive-descent parser;
//   * one dynamics/output expression has at most 20 000 nodes, all together 100 000, and a spec at
//     most 1000 states and 1000 inputs (spec.cpp): the exact Jacobians and GiNaC's normal() grow
//     with these (a 1 MB sum of distinct terms took hours; 10^4 states gigabytes);
//   * exact numbers stay below 65 536 bits (expression.cpp, spec.cpp);
//   * the model must be a finite real double at the operating point, with its Jacobians
//     (analysis/operating_point.cpp), checked before anything is computed there;
//   * a file must be UTF-8 (spec.cpp), since its text ends up in JSON.
// The wall-time limits asserted below are generous (sanitizer build on a loaded 2-core machine);
// tests/hardening/README.md lists the measured times.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <string>

#include "cli/cli_test_util.hpp"
#include "stabilis/analysis/linearization.hpp"
#include "stabilis/analysis/operating_point.hpp"
#include "stabilis/model/plant_model.hpp"
#include "stabilis/model/spec.hpp"

namespace stabilis::model {
namespace {

namespace fs = std::filesystem;

// A one-state, one-input spec whose dynamics is DYN (line 10, column 6) and whose parameter `a`
// is PARAM (line 4, column 6).
std::string Spec(const std::string& dynamics, const std::string& param = "2") {
  return "stabilis: 1\n"
         "name: hostile\n"
         "parameters:\n"
         "  a: " + param + "\n"
         "states:\n"
         "  - x\n"
         "inputs:\n"
         "  - u\n"
         "dynamics:\n"
         "  x: " + dynamics + "\n"
         "operating_point:\n"
         "  states: [0]\n"
         "  inputs: [0]\n";
}
constexpr int kDynamicsLine = 10, kDynamicsColumn = 6, kParamLine = 4, kParamColumn = 6;

double Seconds(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The full front of the pipeline, as every command runs it (tools/stabilis/pipeline.cpp).
void Load(const std::string& text) {
  const PlantSpec spec = ParsePlantSpec(text, "hostile.yaml");
  const PlantModel plant(spec);
  const analysis::OperatingPoint op = analysis::FindOperatingPoint(spec, plant);
  analysis::Linearize(plant, op);
}

// Expects an InputError naming hostile.yaml at (line, column) — column 0: any — whose message
// contains `fragment`, within `max_seconds`.
void ExpectError(const std::string& text, int line, int column, const std::string& fragment,
                 double max_seconds = 60) {
  bool thrown = false;
  const double t = Seconds([&] {
    try {
      Load(text);
    } catch (const InputError& e) {
      thrown = true;
      EXPECT_EQ(e.where().file, "hostile.yaml") << e.what();
      EXPECT_EQ(e.where().line, line) << e.what();
      if (column > 0) {
        EXPECT_EQ(e.where().column, column) << e.what();
      }
      EXPECT_GT(e.where().column, 0) << e.what();
      EXPECT_NE(e.message().find(fragment), std::string::npos) << e.what();
      const std::string prefix = "hostile.yaml:" + std::to_string(line) + ":";
      EXPECT_EQ(std::string(e.what()).rfind(prefix, 0), 0u) << e.what();
    }
  });
  EXPECT_TRUE(thrown) << "no InputError for a spec of " << text.size() << " bytes";
  EXPECT_LT(t, max_seconds);
}

// --- size ----------------------------------------------------------------------------------------

TEST(HostileSpec, MegabyteSumOfOneNameIsExactAndFast) {
  std::string sum = "x";
  while (sum.size() < (1u << 20)) sum += " + x";
  const long terms = static_cast<long>((sum.size() - 1) / 4 + 1);
  PlantSpec spec;
  const double t = Seconds([&] { spec = ParsePlantSpec(Spec(sum), "hostile.yaml"); });
  EXPECT_TRUE((spec.dynamics[0] - terms * spec.states[0].symbol).is_zero()) << spec.dynamics[0];
  EXPECT_LT(t, 30);  // was quadratic (a position computed from the start per name): minutes
}

TEST(HostileSpec, MegabyteSumOfDistinctTermsIsRefusedWithItsPosition) {
  std::string sum = "sin(1*x)";
  for (int k = 2; sum.size() < (1u << 20); ++k) sum += " + sin(" + std::to_string(k) + "*x)";
  ExpectError(Spec(sum), kDynamicsLine, kDynamicsColumn, "too large: more than 20000 nodes", 30);
}

TEST(HostileSpec, LargestAcceptedExpressionStaysCheap) {
  // Just under the node limit: sin(k*x) is 4 nodes (function, product, name, number).
  std::string sum = "sin(1*x)";
  for (int k = 2; k <= 4900; ++k) sum += " + sin(" + std::to_string(k) + "*x)";
  const double t = Seconds([&] { Load(Spec(sum + " + u")); });
  EXPECT_LT(t, 120);
}

TEST(HostileSpec, TooManyStatesAreRefusedAtTheFirstOneTooMany) {
  std::string text = "stabilis: 1\nname: hostile\nstates:\n";
  for (int i = 0; i < 10000; ++i) text += "  - x" + std::to_string(i) + "\n";
  text += "inputs: [u]\ndynamics: []\noperating_point: {states: [], inputs: [0]}\n";
  // the 1001st state is on line 4 + 1000
  ExpectError(text, 4 + 1000, 5, "too many states: at most 1000", 30);
}

TEST(HostileSpec, ThousandStatesParse) {
  std::string text = "stabilis: 1\nname: wide\nstates:\n";
  for (int i = 0; i < 1000; ++i) text += "  - x" + std::to_string(i) + "\n";
  text += "inputs: [u]\ndynamics:\n";
  for (int i = 0; i < 1000; ++i) {
    text += "  - -x" + std::to_string(i) + " + x" + std::to_string((i + 1) % 1000) + "/10 + u\n";
  }
  text += "operating_point: {states: [";
  for (int i = 0; i < 1000; ++i) text += i ? ", 0" : "0";
  text += "], inputs: [0]}\n";
  PlantSpec spec;
  const double t = Seconds([&] { spec = ParsePlantSpec(text, "wide.yaml"); });
  EXPECT_EQ(spec.n(), 1000);
  EXPECT_LT(t, 60);
}

// --- nesting ---------------------------------------------------------------------------------------

TEST(HostileSpec, HundredThousandParenthesesDoNotOverflowTheStack) {
  const std::string deep = std::string(100000, '(') + "x" + std::string(100000, ')');
  // The 257th '(' is where the limit strikes: column 6 + 256.
  ExpectError(Spec(deep), kDynamicsLine, kDynamicsColumn + 256, "nested too deeply", 10);
}

TEST(HostileSpec, DeepUnarySignsFunctionsAndPowersAreRefused) {
  ExpectError(Spec(std::string(100000, '-') + "x"), kDynamicsLine, 0, "nested too deeply", 10);
  std::string calls;
  for (int i = 0; i < 100000; ++i) calls += "sin(";
  calls += "x" + std::string(100000, ')');
  ExpectError(Spec(calls), kDynamicsLine, 0, "nested too deeply", 10);
  std::string tower = "x";
  for (int i = 0; i < 50000; ++i) tower += "^x";
  ExpectError(Spec(tower), kDynamicsLine, 0, "nested too deeply", 10);
}

TEST(HostileSpec, DeeplyNestedYamlIsASyntaxError) {
  const std::string seq = "stabilis: 1\nname: n\nstates: " + std::string(100000, '[') +
                          std::string(100000, ']') + "\n";
  ExpectError(seq, 3, 0, "YAML syntax", 10);
  std::string map = "stabilis: 1\nname: n\nstates: ";
  for (int i = 0; i < 100000; ++i) map += "{a: ";
  map += "1" + std::string(100000, '}') + "\n";
  ExpectError(map, 3, 0, "YAML syntax", 10);
}

// --- numbers ---------------------------------------------------------------------------------------

TEST(HostileSpec, HugeExponentsAreRefusedWhereTheyAppear) {
  ExpectError(Spec("x^1e308"), kDynamicsLine, kDynamicsColumn + 2, "exponent too large");
  ExpectError(Spec("x^(-1e308)"), kDynamicsLine, 0, "exponent too large");
  ExpectError(Spec("2^(10^400) + u"), kDynamicsLine, 0, "exponent too large");
  ExpectError(Spec("10^1e10*x + u"), kDynamicsLine, 0, "exponent too large");
  // 10^400 is a legal exact number, but A = ∂f/∂x = 10^400 is no double: refused at the dynamics.
  const std::string no_double = "cannot be evaluated at the operating point";  // (f = 10^400·0 is NaN in doubles)
  ExpectError(Spec("10^400*x + u"), kDynamicsLine, kDynamicsColumn, no_double);
  ExpectError(Spec("1e400*x + u"), kDynamicsLine, kDynamicsColumn, no_double);
  ExpectError(Spec("exp(1000)*x + u"), kDynamicsLine, kDynamicsColumn, no_double);
  ExpectError(Spec("a*a*x + u", "1e300"), kDynamicsLine, kDynamicsColumn, no_double);
}

TEST(HostileSpec, TinyNumbersAreExactNotErrors) {
  // 10^-400 underflows a double but is an exact rational: A rounds to 0 (correctly), no error.
  const PlantSpec spec = ParsePlantSpec(Spec("-a*x + u", "1e-400"), "hostile.yaml");
  const PlantModel plant(spec);
  const analysis::Linearization lin =
      analysis::Linearize(plant, analysis::FindOperatingPoint(spec, plant));
  EXPECT_EQ(lin.A(0, 0), 0.0);
  EXPECT_TRUE(lin.exact);
  EXPECT_EQ(lin.A_exact(0, 0), -GiNaC::pow(GiNaC::numeric(10), -400));
}

TEST(HostileSpec, DivisionByZeroAtTheOperatingPointIsPositioned) {
  ExpectError(Spec("-x + u/x"), kDynamicsLine, kDynamicsColumn, "cannot be evaluated at the operating point");
  ExpectError(Spec("log(x) + u"), kDynamicsLine, kDynamicsColumn, "cannot be evaluated at the operating point");
  ExpectError(Spec("x^(-1) + u"), kDynamicsLine, kDynamicsColumn, "cannot be evaluated at the operating point");
  // f is defined at 0 but its derivative 1/(2 sqrt(x)) is not.
  ExpectError(Spec("sqrt(x) + u"), kDynamicsLine, kDynamicsColumn, "the derivative by 'x'");
  // Complex at the point.
  ExpectError(Spec("sqrt(x - 1) + u"), kDynamicsLine, kDynamicsColumn, "cannot be evaluated at the operating point");
  // Identically zero divisors are caught while parsing, at the divisor.
  ExpectError(Spec("-x + u/(x - x)"), kDynamicsLine, kDynamicsColumn + 7, "identically zero");
  // The same model at a point where it is defined is fine.
  const std::string at_one = "stabilis: 1\nname: ok\nstates: [x]\ninputs: [u]\ndynamics: {x: -x + u/x}\n"
                             "operating_point: {states: [1], inputs: [1]}\n";
  EXPECT_NO_THROW(Load(at_one));
}

TEST(HostileSpec, NonFiniteParametersArePositioned) {
  for (const char* bad : {".nan", ".NaN", "nan", ".inf", "-.inf", "+.inf", "inf"}) {
    ExpectError(Spec("-a*x + u", bad), kParamLine, kParamColumn, "must be finite");
  }
  for (const char* huge : {"1e400", "1e308*10", "10^400"}) {
    ExpectError(Spec("-a*x + u", huge), kParamLine, kParamColumn, "not a finite real number");
  }
  ExpectError(Spec("-a*x + u", "1/0"), kParamLine, kParamColumn + 2, "identically zero");
  ExpectError(Spec("-a*x + u", "sqrt(-1)"), kParamLine, kParamColumn, "not a finite real number");
  ExpectError(Spec("-a*x + u", "log(0)"), kParamLine, kParamColumn, "undefined");
  // CLN's evalf says exp(10^3000) = 1 and sin(10^400) = 0; in doubles both are not finite.
  for (const char* wrong : {"exp(10^3000)", "sin(10^400)"}) {
    ExpectError(Spec("-a*x + u", wrong), kParamLine, kParamColumn, "not a finite real number");
  }
}

TEST(HostileSpec, NonFiniteBoundsAndOperatingPointsArePositioned) {
  std::string text = Spec("-x + u");
  const std::string bounded = "  - {name: u, bounds: [-.inf, .nan]}\n";
  text.replace(text.find("  - u\n"), 6, bounded);
  ExpectError(text, 8, 0, "must be finite");
  std::string point = Spec("-x + u");
  point.replace(point.find("states: [0]"), 11, "states: [1e400]");
  ExpectError(point, 12, 0, "not a finite real number");
}

// --- bytes -----------------------------------------------------------------------------------------

TEST(HostileSpec, NonUtf8BytesArePositioned) {
  const std::string bad = "\xff\xfe";
  // In a state name (line 6, column 6: after "  - x"), a title, an expression, a unit.
  std::string name = Spec("-x + u");
  name.replace(name.find("  - x\n"), 6, "  - x" + bad + "\n");
  ExpectError(name, 6, 6, "not valid UTF-8");
  std::string title = Spec("-x + u");
  title.replace(title.find("name: hostile\n"), 14, "name: hostile\ntitle: \"t" + bad + "\"\n");
  ExpectError(title, 3, 10, "not valid UTF-8");
  ExpectError(Spec("-x + \xe9u"), kDynamicsLine, kDynamicsColumn + 5, "not valid UTF-8");
  // Truncated, overlong and surrogate sequences are not UTF-8 either.
  for (const char* seq : {"\xc3", "\xc0\xaf", "\xed\xa0\x80", "\xf4\x90\x80\x80"}) {
    ExpectError(Spec(std::string("-x + u # ") + seq), kDynamicsLine, 0, "not valid UTF-8");
  }
  // Valid UTF-8 that is not an identifier is an ordinary positioned error.
  std::string greek = Spec("-x + u");
  greek.replace(greek.find("  - x\n"), 6, "  - \xce\xb1\n");
  ExpectError(greek, 6, 5, "must be an identifier");
  // Valid UTF-8 in free text is fine.
  std::string ok = Spec("-x + u");
  ok.replace(ok.find("name: hostile\n"), 14, "name: hostile\ntitle: \"\xce\xb1 \xe2\x86\x92 \xf0\x9f\x94\xa5\"\n");
  EXPECT_NO_THROW(Load(ok));
}

// --- the CLI: exit codes and files ----------------------------------------------------------------

std::string Binary() { return std::string(STABILIS_BINARY_DIR) + "/bin/stabilis"; }

class HostileCli : public ::testing::Test {
 protected:
  void SetUp() override {
    // test_hardening has no build dependency on the CLI (tests/CMakeLists.txt gives that only
    // to test_cli and test_reports): without the binary there is nothing to run.
    if (access(Binary().c_str(), X_OK) != 0) GTEST_SKIP() << "no " << Binary();
    dir_ = fs::path(STABILIS_BINARY_DIR) / ("hardening_" + std::to_string(getpid()) + "_" +
                                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }
  std::string Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }
  // Files in dir_ other than `keep` (e.g. left-over temporaries).
  std::vector<std::string> Others(const std::vector<std::string>& keep) const {
    std::vector<std::string> found;
    for (const auto& entry : fs::directory_iterator(dir_)) {
      const std::string name = entry.path().filename().string();
      if (std::find(keep.begin(), keep.end(), name) == keep.end()) found.push_back(name);
    }
    return found;
  }
  // A design.json of the fuel cell (exit 0 or 1: the paper's disturbances certify no region).
  std::string Design() {
    const auto r = testing::RunStabilis("design " + testing::Problem("fuel_cell.yaml") + " -o " +
                                        (dir_ / "design").string());
    EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.err;
    return (dir_ / "design" / "design.json").string();
  }
  fs::path dir_;
};

TEST_F(HostileCli, BadSpecsExitTwoWithAPositionedErrorAndWriteNothing) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"div0.yaml", Spec("-x + u/x")},
      {"overflow.yaml", Spec("10^400*x + u")},
      {"deep.yaml", Spec(std::string(100000, '(') + "x" + std::string(100000, ')'))},
      {"nan.yaml", Spec("-a*x + u", ".nan")},
      {"utf8.yaml", Spec("-x + \xe9u")},
  };
  for (const auto& [name, text] : cases) {
    const std::string spec = Write(name, text);
    for (const std::string command : {"check", "design"}) {
      const fs::path out = dir_ / ("out_" + name);
      const auto r = testing::RunStabilis(std::string(command) + " " + spec +
                                          (std::string(command) == "design" ? " -o " + out.string() : ""));
      EXPECT_EQ(r.exit_code, 2) << command << " " << name << ": " << r.err;
      EXPECT_EQ(r.err.rfind(spec + ":", 0), 0u) << r.err;  // FILE:LINE:COL: error: ...
      EXPECT_NE(r.err.find(": error: "), std::string::npos) << r.err;
      EXPECT_FALSE(fs::exists(out / "design.json")) << name;
    }
  }
}

TEST_F(HostileCli, ExportIntoMissingOrUnwritableFoldersFailsCleanly) {
  const std::string design = Design();
  for (const std::string& target : {(dir_ / "missing" / "gains.h").string(), std::string("/proc/stabilis_gains.h"),
                                    (dir_ / "design").string() /* a folder */}) {
    const auto r = testing::RunStabilis("export " + design + " --format c-header -o " + target);
    EXPECT_EQ(r.exit_code, 2) << target << ": " << r.err;
    EXPECT_EQ(r.err.rfind(target + ": error: ", 0), 0u) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir_ / "missing"));
  EXPECT_EQ(Others({"design"}), std::vector<std::string>{});
  EXPECT_EQ(fs::directory_iterator(dir_ / "design")->path().filename(), "design.json");
}

TEST_F(HostileCli, ExportOntoASymlinkReplacesTheLinkNotItsTarget) {
  const std::string design = Design();
  const fs::path target = dir_ / "target.h", link = dir_ / "link.h", dangling = dir_ / "dangling.h";
  Write("target.h", "keep me\n");
  fs::create_symlink(target, link);
  fs::create_symlink(dir_ / "nowhere.h", dangling);
  for (const fs::path& out : {link, dangling}) {
    const auto r = testing::RunStabilis("export " + design + " --format c-header -o " + out.string());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_FALSE(fs::is_symlink(out));  // rename(2) replaced the link itself, atomically
    EXPECT_NE(testing::Slurp(out.string()).find("GENERATED by stabilis"), std::string::npos);
  }
  EXPECT_EQ(testing::Slurp(target.string()), "keep me\n");
  EXPECT_FALSE(fs::exists(dir_ / "nowhere.h"));
}

TEST_F(HostileCli, AFailedWriteLeavesNoPartialFile) {
  const std::string design = Design();
  // A file-size limit of 1 KiB (SIGXFSZ ignored, so write() fails with EFBIG): the JSON export is
  // larger, the write fails half way, and neither the output nor the temporary may remain.
  const std::string out = (dir_ / "gains.json").string();
  const std::string command = "sh -c \"trap '' XFSZ; ulimit -f 1; exec " + Binary() + " export " +
                              design + " --format json -o " + out + "\" >" + (dir_ / "log").string() +
                              " 2>&1";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2) << testing::Slurp((dir_ / "log").string());
  EXPECT_NE(testing::Slurp((dir_ / "log").string()).find(out + ": error: writing failed"), std::string::npos);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(Others({"design", "log"}), std::vector<std::string>{});
}

// A folder that cannot be created is bad input (exit 2, "DIR: error: ..."), not an internal
// error: every command creates its -o folder through CreateOutputFolder (tools/stabilis/cli.hpp).
TEST_F(HostileCli, DesignIntoAnUncreatableFolderExitsTwo) {
  for (const std::string& out : {std::string("/proc/stabilis_out"), Design() /* a file */}) {
    const auto r = testing::RunStabilis("design " + testing::Problem("fuel_cell.yaml") + " -o " + out);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(r.err.rfind(out + ": error: ", 0), 0u) << r.err;
  }
}

}  // namespace
}  // namespace stabilis::model
