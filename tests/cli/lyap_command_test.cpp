// `stabilis lyap` on the hard inputs of issue 16: an accurate ill-conditioned R is written (and
// refused under --strict), S symmetric to rounding is symmetrized with a note, an S asymmetric
// beyond rounding is refused with its asymmetry, and S = −I is solved with R reported not definite.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>

#include "cli/cli_test_util.hpp"
#include "stabilis/linalg/dense.hpp"
#include "stabilis/model/matrix_market.hpp"

namespace stabilis::testing {
namespace {

namespace fs = std::filesystem;

class LyapCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("stabilis_lyap_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const Eigen::MatrixXd& M) const {
    const std::string path = (dir_ / name).string();
    model::WriteMatrixMarket(path, M);
    return path;
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

// −I + N with N strictly upper triangular, entries 1e2…1e4: condition estimate ≫ 1e12, every
// eigenvalue −1, R accurate to u after refinement.
Eigen::MatrixXd NonNormal(int n) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> exponent(2.0, 4.0);
  Eigen::MatrixXd A = -Eigen::MatrixXd::Identity(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < j; ++i) A(i, j) = std::pow(10.0, exponent(rng));
  return A;
}

TEST_F(LyapCommand, AccurateIllConditionedRIsWrittenAndStrictRefusesIt) {
  const std::string a = Write("A.mtx", NonNormal(20));
  const RunResult run = RunStabilis("lyap --json --a " + a + " -o " + Path("R.mtx"));
  ASSERT_EQ(run.exit_code, 0) << run.err << run.out;
  const nlohmann::json j = nlohmann::json::parse(run.out);
  EXPECT_EQ(j["status"], "ill_conditioned");
  EXPECT_TRUE(j["accurate"].get<bool>());
  EXPECT_LE(j["forward_error_estimate"].get<double>(), 1e-15);
  EXPECT_GE(j["refinement_steps"].get<int>(), 1);
  const std::string message = j["message"];
  EXPECT_NE(message.find("far from normal"), std::string::npos) << message;
  EXPECT_EQ(message.find("near the boundary"), std::string::npos) << message;
  EXPECT_TRUE(fs::exists(Path("R.mtx")));
  EXPECT_EQ(j["output"], Path("R.mtx"));

  const RunResult strict = RunStabilis("lyap --strict --a " + a + " -o " + Path("R2.mtx"));
  EXPECT_EQ(strict.exit_code, 1) << strict.err;
  EXPECT_FALSE(fs::exists(Path("R2.mtx")));
  EXPECT_NE(strict.err.find("--strict"), std::string::npos) << strict.err;
}

TEST_F(LyapCommand, SymmetricToRoundingIsSymmetrizedWithANote) {
  Eigen::MatrixXd S = Eigen::MatrixXd::Identity(3, 3);
  S(0, 1) = 0.3;
  S(1, 0) = std::nextafter(0.3, 1.0);
  Eigen::MatrixXd A(3, 3);
  A << -2, 1, 0, 0, -3, 1, 0.5, 0, -1;
  const std::string a = Write("A.mtx", A), s = Write("S.mtx", S);
  const RunResult run = RunStabilis("lyap --json --a " + a + " --s " + s + " -o " + Path("R.mtx"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = nlohmann::json::parse(run.out);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_GT(j["s_asymmetry"].get<double>(), 0.0);
  EXPECT_NE(j["note"].get<std::string>().find("symmetrized"), std::string::npos) << j.dump();
  EXPECT_TRUE(fs::exists(Path("R.mtx")));

  S(1, 0) = 0.3 + 1e-9;
  const RunResult refused = RunStabilis("lyap --a " + a + " --s " + Write("S2.mtx", S) + " -o " + Path("R2.mtx"));
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("symmetric to rounding"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("1e-09"), std::string::npos) << refused.err;  // the largest |S_ij − S_ji|
  EXPECT_FALSE(fs::exists(Path("R2.mtx")));
}

TEST_F(LyapCommand, NegativeSIsSolvedAndRIsReportedNotDefinite) {
  Eigen::MatrixXd A(2, 2);
  A << -2, 1, 0, -3;
  const RunResult run = RunStabilis("lyap --json --a " + Write("A.mtx", A) + " --s " +
                                    Write("S.mtx", -Eigen::MatrixXd::Identity(2, 2)) + " -o " + Path("R.mtx"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = nlohmann::json::parse(run.out);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_FALSE(j["r_positive_definite"].get<bool>());
  EXPECT_TRUE(fs::exists(Path("R.mtx")));
}

}  // namespace
}  // namespace stabilis::testing
