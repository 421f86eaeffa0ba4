// `stabilis ctrb`: the verdict as an exit code, the same controllability wording as `stabilis
// check`, the uncontrollable eigenvalue printed, [B AB … Aⁿ⁻¹B] written, .npy read; and
// `stabilis lyap` reading and writing .npy.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli/cli_test_util.hpp"
#include "stabilis/analysis/controllability.hpp"
#include "stabilis/linalg/dense.hpp"
#include "stabilis/model/matrix_file.hpp"
#include "stabilis/pipeline/check_stage.hpp"

namespace stabilis::testing {
namespace {

namespace fs = std::filesystem;
using Eigen::MatrixXd;

using CtrbCommand = ScratchDirTest;

TEST_F(CtrbCommand, ControllablePairExitsZeroWithCheckWordingAndWritesTheKalmanMatrix) {
  MatrixXd A(4, 4), B(4, 2);
  A << 0.5, 1, 0, -2, 0, -1, 3, 0.25, 1.5, 0, 0.2, 1, -0.7, 2, 0, 0.1;
  B << 1, 0, 0, 0, 0.5, 1, 0, 2;
  const RunResult run = RunStabilis("ctrb --a " + Write("A.mtx", A) + " --b " + Write("B.npy", B) +
                                    " -o " + Path("C.npy"));
  ASSERT_EQ(run.exit_code, 0) << run.err << run.out;
  // The controllability section is check's, word for word.
  const std::string section =
      pipeline::ControllabilityToText(analysis::AnalyzeControllability(A, B));
  EXPECT_NE(run.out.find("\n\n" + section), std::string::npos) << run.out << "\n---\n" << section;
  EXPECT_NE(run.out.find("verdict: controllable\n"), std::string::npos);
  EXPECT_NE(run.out.find("Kalman rank of [B, AB, ..., A^(n-1)B]: 4 of 4"), std::string::npos)
      << run.out;
  EXPECT_NE(run.out.find("PBH margin"), std::string::npos);
  const MatrixXd C = model::ReadMatrixFile(Path("C.npy"));
  ASSERT_EQ(C.rows(), 4);
  ASSERT_EQ(C.cols(), 8);
  MatrixXd expected(4, 8);
  expected << B, A * B, A * A * B, A * A * A * B;
  EXPECT_LE((C - expected).norm(), 1e-14 * expected.norm());
}

TEST_F(CtrbCommand, UncontrollablePairExitsOneAndNamesTheUncontrollableEigenvalue) {
  MatrixXd A = MatrixXd::Zero(3, 3), B(3, 1);
  A.diagonal() << -1, -2, -3.5;
  B << 1, 1, 0;
  const std::string a = Write("A.mtx", A), b = Write("B.mtx", B);
  const RunResult run = RunStabilis("ctrb --a " + a + " --b " + b);
  EXPECT_EQ(run.exit_code, 1) << run.err << run.out;
  EXPECT_NE(run.out.find("uncontrollable modes: -3.5"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("verdict: NOT controllable"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("2 of 3 states controllable"), std::string::npos) << run.out;

  const RunResult json = RunStabilis("ctrb --json --a " + a + " --b " + b + " -o " + Path("C.mtx"));
  EXPECT_EQ(json.exit_code, 1) << json.err;
  const nlohmann::json j = nlohmann::json::parse(json.out);
  EXPECT_EQ(j["command"], "ctrb");
  EXPECT_EQ(j["exit_code"], 1);
  const nlohmann::json& c = j["controllability"];
  EXPECT_FALSE(c["controllable"].get<bool>());
  EXPECT_EQ(c["kalman"]["rank"], 2);
  EXPECT_EQ(c["staircase"]["controllable_dimension"], 2);
  EXPECT_EQ(c["staircase"]["block_sizes"], nlohmann::json::array({1, 1}));
  EXPECT_EQ(c["staircase"]["controllability_indices"], nlohmann::json::array({2}));
  ASSERT_EQ(c["staircase"]["uncontrollable_eigenvalues"].size(), 1u);
  EXPECT_NEAR(c["staircase"]["uncontrollable_eigenvalues"][0][0].get<double>(), -3.5, 1e-12);
  EXPECT_LT(c["pbh"]["margin"].get<double>(), 1e-12);
  EXPECT_EQ(j["eigenvalues_A"].size(), 3u);
  // A negative verdict is not an error: ℂ is still written.
  EXPECT_EQ(model::ReadMatrixFile(Path("C.mtx")).cols(), 3);
}

TEST_F(CtrbCommand, BadInputExitsTwoAndWritesNothing) {
  const std::string a = Write("A.mtx", MatrixXd::Identity(3, 3));
  const RunResult rows = RunStabilis("ctrb --a " + a + " --b " +
                                     Write("B.mtx", MatrixXd::Ones(2, 1)) + " -o " + Path("C.mtx"));
  EXPECT_EQ(rows.exit_code, 2);
  EXPECT_EQ(rows.err.rfind(Path("B.mtx") + ": error: B must have 3 rows", 0), 0u) << rows.err;
  EXPECT_FALSE(fs::exists(Path("C.mtx")));
  const RunResult square = RunStabilis("ctrb --a " + Write("A23.npy", MatrixXd::Ones(2, 3)) +
                                       " --b " + Path("B.mtx") + " -o " + Path("C.mtx"));
  EXPECT_EQ(square.exit_code, 2);
  EXPECT_NE(square.err.find("A must be square"), std::string::npos) << square.err;
  EXPECT_FALSE(fs::exists(Path("C.mtx")));
  const RunResult usage = RunStabilis("ctrb --a " + a);  // --b is required
  EXPECT_EQ(usage.exit_code, 2);
}

TEST_F(CtrbCommand, LyapReadsAndWritesNpy) {
  MatrixXd A(3, 3);
  A << -2, 1, 0, 0, -3, 1, 0.5, 0, -1;
  const RunResult run = RunStabilis("lyap --a " + Write("A.npy", A) + " -o " + Path("R.npy"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const MatrixXd R = model::ReadMatrixFile(Path("R.npy"));
  ASSERT_EQ(R.rows(), 3);
  const MatrixXd residual = A.transpose() * R + R * A + MatrixXd::Identity(3, 3);
  EXPECT_LE(residual.norm(), 1e-13 * (1 + 2 * A.norm() * R.norm()));
}

}  // namespace
}  // namespace stabilis::testing
