// Matrix Market I/O: exact round trips, every accepted layout, and file:line:col on bad files.
#include "stabilis/model/matrix_market.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <random>
#include <unistd.h>
#include <string>

#include "stabilis/model/error.hpp"

namespace stabilis::model {
namespace {

using Eigen::MatrixXd;

// Parses `text` and expects an InputError at line:col whose message contains `fragment`.
void ExpectError(const std::string& text, int line, int col, const std::string& fragment) {
  try {
    ParseMatrixMarket(text, "m.mtx");
    ADD_FAILURE() << "no InputError for:\n" << text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, "m.mtx");
    EXPECT_EQ(e.where().line, line) << e.what();
    EXPECT_EQ(e.where().column, col) << e.what();
    EXPECT_NE(e.message().find(fragment), std::string::npos) << e.what();
  }
}

std::filesystem::path TempPath(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("stabilis_mm_test_" + std::to_string(::getpid()) + "_" + name);
}

TEST(MatrixMarket, WriteReadRoundTripsDoublesExactly) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MatrixXd M(7, 5);
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 7; ++i) M(i, j) = u(rng) * std::pow(10.0, (i * 37 + j * 11) % 600 - 300);
  M(0, 0) = 0.1;
  M(1, 0) = -0.0;
  M(2, 0) = std::numeric_limits<double>::denorm_min();
  M(3, 0) = std::numeric_limits<double>::max();
  M(4, 0) = -std::numeric_limits<double>::min();
  M(5, 0) = 1.0 / 3.0;
  const auto path = TempPath("roundtrip.mtx");
  WriteMatrixMarket(path.string(), M, "written by a test\nsecond line");
  const MatrixXd back = ReadMatrixMarket(path.string());
  ASSERT_EQ(back.rows(), 7);
  ASSERT_EQ(back.cols(), 5);
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 7; ++i) EXPECT_EQ(back(i, j), M(i, j)) << i << "," << j;
  EXPECT_TRUE(std::signbit(back(1, 0)));
  // No temporary file is left behind, and the text starts with the banner and the comment.
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(path.parent_path()))
    if (entry.path().filename().string().rfind(path.filename().string(), 0) == 0) ++files;
  EXPECT_EQ(files, 1u);
  const std::string text = FormatMatrixMarket(M.topLeftCorner(1, 1), "hello");
  EXPECT_EQ(text, "%%MatrixMarket matrix array real general\n% hello\n1 1\n0.1\n");
  std::filesystem::remove(path);
}

TEST(MatrixMarket, ArrayGeneralIsColumnMajor) {
  const MatrixXd M = ParseMatrixMarket("%%MatrixMarket matrix array real general\n% c\n\n2 3\n1\n2\n3\n4\n5\n6\n");
  MatrixXd expected(2, 3);
  expected << 1, 3, 5, 2, 4, 6;
  EXPECT_EQ(M, expected);
}

TEST(MatrixMarket, ArraySymmetricStoresLowerTriangle) {
  const MatrixXd M = ParseMatrixMarket("%%MatrixMarket matrix array real symmetric\n3 3\n1\n2\n3\n4\n5\n6\n");
  MatrixXd expected(3, 3);
  expected << 1, 2, 3, 2, 4, 5, 3, 5, 6;
  EXPECT_EQ(M, expected);
}

TEST(MatrixMarket, CoordinateGeneralAndSymmetric) {
  const MatrixXd G = ParseMatrixMarket(
      "%%MatrixMarket matrix coordinate real general\r\n% comment\r\n2 2 3\r\n1 1 1.5\r\n2 1 -2e-3\r\n1 1 +0.5\r\n");
  MatrixXd g(2, 2);
  g << 2.0, 0.0, -2e-3, 0.0;  // the repeated (1,1) entry is summed
  EXPECT_EQ(G, g);
  const MatrixXd S =
      ParseMatrixMarket("%%MATRIXMARKET Matrix Coordinate Integer Symmetric\n3 3 3\n1 1 4\n3 1 -1\n2 2 7\n");
  MatrixXd s(3, 3);
  s << 4, 0, -1, 0, 7, 0, -1, 0, 0;
  EXPECT_EQ(S, s);
}

TEST(MatrixMarket, EmptyMatrix) {
  EXPECT_EQ(ParseMatrixMarket("%%MatrixMarket matrix array real general\n0 0\n").size(), 0);
}

TEST(MatrixMarket, HeaderErrors) {
  ExpectError("MatrixMarket matrix array real general\n1 1\n1\n", 1, 1, "banner");
  ExpectError("%%MatrixMarket matrix array real\n1 1\n1\n", 1, 1, "5 words");
  ExpectError("%%MatrixMarket vector array real general\n1 1\n1\n", 1, 16, "object 'matrix'");
  ExpectError("%%MatrixMarket matrix dense real general\n1 1\n1\n", 1, 23, "format");
  ExpectError("%%MatrixMarket matrix array complex general\n1 1\n1 0\n", 1, 29, "field");
  ExpectError("%%MatrixMarket matrix array real hermitian\n1 1\n1\n", 1, 34, "symmetry");
  ExpectError("%%MatrixMarket matrix array real general\n2 x\n", 2, 3, "number of columns");
  ExpectError("%%MatrixMarket matrix array real symmetric\n2 3\n1\n", 2, 1, "square");
  ExpectError("%%MatrixMarket matrix array real general\n-1 2\n", 2, 1, "non-negative");
}

TEST(MatrixMarket, CountErrors) {
  ExpectError("%%MatrixMarket matrix array real general\n2 2\n1\n2\n3\n", 6, 1, "expected 4 values, found 3");
  ExpectError("%%MatrixMarket matrix array real general\n1 2\n1\n2\n3\n", 5, 1, "more data");
  ExpectError("%%MatrixMarket matrix coordinate real general\n2 2 2\n1 1 1\n", 4, 1, "expected 2 entries, found 1");
  ExpectError("%%MatrixMarket matrix coordinate real general\n2 2 1\n1 1 1\n2 2 2\n", 4, 1, "more data");
}

TEST(MatrixMarket, EntryErrors) {
  ExpectError("%%MatrixMarket matrix coordinate real general\n2 2 1\n3 1 1\n", 3, 1, "row index 3 out of range");
  ExpectError("%%MatrixMarket matrix coordinate real general\n2 2 1\n1  0 1\n", 3, 4, "column index 0 out of range");
  ExpectError("%%MatrixMarket matrix coordinate real symmetric\n2 2 1\n1 2 1\n", 3, 1, "above the diagonal");
  ExpectError("%%MatrixMarket matrix array real general\n1 2\n1.5\n2,5\n", 4, 1, "found '2,5'");
  ExpectError("%%MatrixMarket matrix array real general\n1 2\n1.5\n  nan\n", 4, 3, "finite");
  ExpectError("%%MatrixMarket matrix array real general\n1 1\n-inf\n", 3, 1, "finite");
  ExpectError("%%MatrixMarket matrix array real general\n1 1\n1e999\n", 3, 1, "out of the double range");
  ExpectError("%%MatrixMarket matrix coordinate real general\n2 2 1\n1.5 1 1\n", 3, 1, "row index");
  // Two signs are no number (found by fuzzing: "+-1" used to be read as -1).
  ExpectError("%%MatrixMarket matrix array real general\n1 1\n+-1\n", 3, 1, "found '+-1'");
  ExpectError("%%MatrixMarket matrix array real general\n1 1\n++1\n", 3, 1, "found '++1'");
  ExpectError("%%MatrixMarket matrix array real general\n+-1 1\n", 2, 1, "found '+-1'");
  EXPECT_EQ(ParseMatrixMarket("%%MatrixMarket matrix array real general\n+1 1\n+2.5\n", "m.mtx")(0, 0), 2.5);
}

TEST(MatrixMarket, FileErrors) {
  try {
    ReadMatrixMarket("/nonexistent/dir/a.mtx");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, "/nonexistent/dir/a.mtx");
    EXPECT_NE(e.message().find("cannot open"), std::string::npos);
  }
  EXPECT_THROW(WriteMatrixMarket("/nonexistent/dir/r.mtx", MatrixXd::Identity(2, 2)), InputError);
  MatrixXd bad = MatrixXd::Identity(2, 2);
  bad(1, 0) = std::nan("");
  EXPECT_THROW(FormatMatrixMarket(bad), PreconditionError);
  // A parse error in a file names the file.
  const auto path = TempPath("bad.mtx");
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("%%MatrixMarket matrix array real general\n1 1\nabc\n", f);
    std::fclose(f);
  }
  try {
    ReadMatrixMarket(path.string());
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path.string() + ":3:1: error:", 0), 0u) << e.what();
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace stabilis::model
