// The --poles list of `stabilis place`: every spelling of a real or complex number, and the
// 1-based column of each mistake.
#include "stabilis/model/pole_list.hpp"

#include <gtest/gtest.h>

#include <complex>
#include <string>
#include <vector>

#include "stabilis/model/error.hpp"

namespace stabilis::model {
namespace {

using C = std::complex<double>;

void ExpectPoleError(const std::string& text, int column, const std::string& fragment) {
  try {
    ParsePoleList(text, "--poles");
    ADD_FAILURE() << "no InputError for '" << text << "'";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, "--poles");
    EXPECT_EQ(e.where().line, 1);
    EXPECT_EQ(e.where().column, column) << e.what();
    EXPECT_NE(e.message().find(fragment), std::string::npos) << e.what();
  }
}

TEST(PoleList, ReadsRealAndComplexSpellings) {
  const Eigen::VectorXcd p =
      ParsePoleList("-1, -2.5e1,-3+4i, -3-4i , 2j,-2j, -1 + i, -1 - i, +5", "--poles");
  ASSERT_EQ(p.size(), 9);
  EXPECT_EQ(p(0), C(-1, 0));
  EXPECT_EQ(p(1), C(-25, 0));
  EXPECT_EQ(p(2), C(-3, 4));
  EXPECT_EQ(p(3), C(-3, -4));
  EXPECT_EQ(p(4), C(0, 2));
  EXPECT_EQ(p(5), C(0, -2));
  EXPECT_EQ(p(6), C(-1, 1));
  EXPECT_EQ(p(7), C(-1, -1));
  EXPECT_EQ(p(8), C(5, 0));
  const Eigen::VectorXcd e = ParsePoleList("-1e-3+2.5E+2i,-1e-3-2.5E+2i", "--poles");
  EXPECT_EQ(e(0), C(-1e-3, 250));
  EXPECT_EQ(e(1), C(-1e-3, -250));
  EXPECT_EQ(ParsePoleList("i,-i", "--poles")(1), C(0, -1));
}

TEST(PoleList, MistakesNameTheirColumn) {
  ExpectPoleError("-1,,-2", 4, "empty item");
  ExpectPoleError("-1,-2,", 7, "empty item");
  ExpectPoleError("-1, x", 5, "expected a number");
  ExpectPoleError("-1, -2y", 7, "unexpected 'y'");
  ExpectPoleError("-1, 4i-3", 6, "the imaginary unit goes last");
  ExpectPoleError("-1, 2i3", 6, "the imaginary unit goes last");
  ExpectPoleError("-1, --2", 6, "expected a number");
  ExpectPoleError("-1, nan", 5, "must be finite");
  ExpectPoleError("-1, 1e999", 5, "out of the double range");
  ExpectPoleError("-1, -3+4i, -3-5i", 5, "'-3+4i' has no conjugate");
  ExpectPoleError("-3+4i, -3+4i, -3-4i", 8, "has no conjugate");
}

// The real lists of `simulate --x0` / `--t-final`.
TEST(RealList, ReadsNumbersWithTheirColumns) {
  const RealList list = ParseRealList(" -1, +2.5 ,1e-3", "--x0");
  ASSERT_EQ(list.values.size(), 3);
  EXPECT_EQ(list.values(0), -1.0);
  EXPECT_EQ(list.values(1), 2.5);
  EXPECT_EQ(list.values(2), 1e-3);
  EXPECT_EQ(list.columns, (std::vector<int>{2, 6, 12}));
}

TEST(RealList, MistakesNameTheirColumn) {
  auto expect_error = [](const std::string& text, int column, const std::string& fragment) {
    try {
      ParseRealList(text, "--x0");
      ADD_FAILURE() << "no error for '" << text << "'";
    } catch (const InputError& e) {
      EXPECT_EQ(e.where().file, "--x0");
      EXPECT_EQ(e.where().line, 1);
      EXPECT_EQ(e.where().column, column) << e.what();
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expect_error("", 1, "empty item");
  expect_error("1,,2", 3, "empty item");
  expect_error("1, x", 4, "expected a number");
  expect_error("1, 2y", 5, "unexpected 'y'");
  expect_error("1, --2", 4, "expected a number");
  expect_error("1, +-2", 4, "expected a number");
  expect_error("1, nan", 4, "must be finite");
  expect_error("1, 1e999", 4, "out of the double range");
}

}  // namespace
}  // namespace stabilis::model
