// Inputs found by the fuzz targets (tools/fuzz/, results in tools/fuzz/RESULTS.md), and the
// fuzzers' seed corpora, fed to the four input readers: each must parse or throw InputError
// naming the file -- never crash, hang, or throw anything else.
//
//   tests/fuzz_regressions/<target>/*   inputs that crashed, hung or exhausted memory once
//   tools/fuzz/corpus/<target>/*        the seed corpus of each target
#include <gtest/gtest.h>

#include <algorithm>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "stabilis/model/error.hpp"
#include "stabilis/model/expression.hpp"
#include "stabilis/model/matrix_market.hpp"
#include "stabilis/model/spec.hpp"
#include "stabilis/report/design_json.hpp"

namespace stabilis {
namespace {

namespace fs = std::filesystem;

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

// Every regular file of tests/fuzz_regressions/<target>/ and tools/fuzz/corpus/<target>/.
std::vector<fs::path> Inputs(const std::string& target) {
  const fs::path root = STABILIS_SOURCE_DIR;
  std::vector<fs::path> files;
  for (const fs::path& dir : {root / "tests" / "fuzz_regressions" / target,
                              root / "tools" / "fuzz" / "corpus" / target}) {
    if (!fs::is_directory(dir)) continue;
    for (const auto& entry : fs::directory_iterator(dir)) {
      if (entry.is_regular_file()) files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Runs `read`; fails the test unless it succeeds or throws InputError naming `file`.
// Returns whether it threw InputError.
bool ExpectParsesOrInputError(const std::string& file, const std::function<void()>& read) {
  try {
    read();
    return false;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, file) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind(file + ":", 0), 0u) << e.what();
    return true;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "an exception other than InputError: " << e.what();
  } catch (...) {
    ADD_FAILURE() << "a non-std exception";
  }
  return false;
}

TEST(FuzzRegressions, Spec) {
  const auto files = Inputs("spec");
  ASSERT_FALSE(files.empty());
  for (const auto& path : files) {
    SCOPED_TRACE(path.string());
    const std::string text = ReadBytes(path);
    ExpectParsesOrInputError("fuzz.yaml", [&] { (void)model::ParsePlantSpec(text, "fuzz.yaml"); });
  }
}

// The symbol table of tools/fuzz/fuzz_expression.cpp.
std::optional<GiNaC::ex> LookUp(const std::string& name, const SourcePosition& at) {
  static const std::map<std::string, GiNaC::ex> symbols = [] {
    std::map<std::string, GiNaC::ex> table;
    for (const char* n : {"x1", "x2", "x3", "x4", "x5", "x6", "u1", "u2", "u3", "p",
                          "Rm", "Tm", "VA", "VC", "Nm", "Fm", "Pop", "Ac", "Kr",
                          "J1", "J2", "J3", "J13", "M", "g", "m1", "m2", "m3"}) {
      table[n] = GiNaC::symbol(n);
    }
    table["half"] = GiNaC::numeric(1, 2);
    return table;
  }();
  if (name == "forbidden") throw InputError(at, "'forbidden' may not be used here");
  auto found = symbols.find(name);
  if (found == symbols.end()) return std::nullopt;
  return found->second;
}

TEST(FuzzRegressions, Expression) {
  const model::SymbolLookup lookup = LookUp;
  const auto files = Inputs("expression");
  ASSERT_FALSE(files.empty());
  for (const auto& path : files) {
    SCOPED_TRACE(path.string());
    const std::string text = ReadBytes(path);
    ExpectParsesOrInputError("fuzz.expr", [&] {
      (void)model::ParseExpression(text, {"fuzz.expr", 3, 7}, lookup);
    });
    ExpectParsesOrInputError("fuzz.expr", [&] { (void)model::ParseExactDecimal(text); });
  }
}

TEST(FuzzRegressions, MatrixMarket) {
  const auto files = Inputs("matrix_market");
  ASSERT_FALSE(files.empty());
  for (const auto& path : files) {
    SCOPED_TRACE(path.string());
    const std::string text = ReadBytes(path);
    ExpectParsesOrInputError("fuzz.mtx", [&] { (void)model::ParseMatrixMarket(text, "fuzz.mtx"); });
  }
}

TEST(FuzzRegressions, DesignJson) {
  const auto files = Inputs("design_json");
  ASSERT_FALSE(files.empty());
  for (const auto& path : files) {
    SCOPED_TRACE(path.string());
    const std::string text = ReadBytes(path);
    ExpectParsesOrInputError("design.json",
                             [&] { (void)report::DesignArtifactFromText(text, "design.json"); });
  }
}

// The bundled seeds are valid documents: they must parse (so a regression that turns good input
// into an error is caught too). Error-path seeds are named err_*.
TEST(FuzzRegressions, SeedCorporaOfValidInputsParse) {
  const fs::path corpus = fs::path(STABILIS_SOURCE_DIR) / "tools" / "fuzz" / "corpus";
  for (const auto& entry : fs::directory_iterator(corpus / "spec")) {
    SCOPED_TRACE(entry.path().string());
    EXPECT_FALSE(ExpectParsesOrInputError("fuzz.yaml", [&] {
      (void)model::ParsePlantSpec(ReadBytes(entry.path()), "fuzz.yaml");
    }));
  }
  const model::SymbolLookup lookup = LookUp;
  for (const auto& entry : fs::directory_iterator(corpus / "expression")) {
    SCOPED_TRACE(entry.path().string());
    EXPECT_FALSE(ExpectParsesOrInputError("fuzz.expr", [&] {
      (void)model::ParseExpression(ReadBytes(entry.path()), {"fuzz.expr", 3, 7}, lookup);
    }));
  }
  for (const auto& entry : fs::directory_iterator(corpus / "matrix_market")) {
    if (entry.path().filename().string().rfind("err_", 0) == 0) continue;
    SCOPED_TRACE(entry.path().string());
    EXPECT_FALSE(ExpectParsesOrInputError("fuzz.mtx", [&] {
      (void)model::ParseMatrixMarket(ReadBytes(entry.path()), "fuzz.mtx");
    }));
  }
  for (const auto& entry : fs::directory_iterator(corpus / "design_json")) {
    SCOPED_TRACE(entry.path().string());
    EXPECT_FALSE(ExpectParsesOrInputError("design.json", [&] {
      (void)report::DesignArtifactFromText(ReadBytes(entry.path()), "design.json");
    }));
  }
}

}  // namespace
}  // namespace stabilis
