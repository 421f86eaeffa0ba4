// `stabilis place`: the gain it writes places eig(A − B K) where asked (to a tolerance scaled by
// the data and κ(X)), in Matrix Market and .npy; exit 1 for a request the pair cannot take; exit 2
// and nothing written for every kind of bad input, with the argument's column for bad poles.
#include <gtest/gtest.h>
#include <unistd.h>

#include <complex>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <vector>

#include "cli/cli_test_util.hpp"
#include "stabilis/linalg/dense.hpp"
#include "stabilis/model/matrix_file.hpp"
#include "stabilis/model/npy.hpp"

namespace stabilis::testing {
namespace {

namespace fs = std::filesystem;
using Eigen::MatrixXd;

using PlaceCommand = ScratchDirTest;

// A 4-state, 2-input pair, controllable, with an unstable open loop.
void FourByFour(MatrixXd* A, MatrixXd* B) {
  *A = MatrixXd(4, 4);
  *A << 0.5, 1, 0, -2, 0, -1, 3, 0.25, 1.5, 0, 0.2, 1, -0.7, 2, 0, 0.1;
  *B = MatrixXd(4, 2);
  *B << 1, 0, 0, 0, 0.5, 1, 0, 2;
}

const std::vector<std::complex<double>> kFourPoles = {{-1, 0}, {-2, 0}, {-3, 4}, {-3, -4}};

// Every requested pole has an eigenvalue of A − B K within a Bauer–Fike tolerance: κ(X) times a
// small multiple of the rounding in forming A − B K, u (‖A‖ + ‖B‖ ‖K‖); each eigenvalue used once.
void ExpectPlaced(const MatrixXd& A, const MatrixXd& B, const MatrixXd& K,
                  const std::vector<std::complex<double>>& poles, double kappa) {
  ASSERT_EQ(K.rows(), B.cols());
  ASSERT_EQ(K.cols(), A.rows());
  const Eigen::VectorXcd eig = Eigen::EigenSolver<MatrixXd>(A - B * K).eigenvalues();
  const double scale = A.norm() + B.norm() * K.norm();
  const double tolerance = 64.0 * A.rows() * std::numeric_limits<double>::epsilon() * kappa * scale;
  std::vector<bool> used(static_cast<std::size_t>(eig.size()), false);
  for (const auto& p : poles) {
    Eigen::Index best = -1;
    for (Eigen::Index k = 0; k < eig.size(); ++k)
      if (!used[k] && (best < 0 || std::abs(eig(k) - p) < std::abs(eig(best) - p))) best = k;
    ASSERT_GE(best, 0);
    used[best] = true;
    EXPECT_LE(std::abs(eig(best) - p), tolerance) << "pole " << p << " came out at " << eig(best);
  }
}

TEST_F(PlaceCommand, PlacesAComplexPairAndWritesMatrixMarket) {
  MatrixXd A, B;
  FourByFour(&A, &B);
  const RunResult run =
      RunStabilis("place --json --a " + Write("A.mtx", A) + " --b " + Write("B.mtx", B) +
                  " --poles \"-1,-2,-3+4i,-3-4i\" -o " + Path("K.mtx"));
  ASSERT_EQ(run.exit_code, 0) << run.err << run.out;
  const nlohmann::json j = nlohmann::json::parse(run.out);
  EXPECT_EQ(j["command"], "place");
  EXPECT_TRUE(j["success"].get<bool>());
  EXPECT_EQ(j["path"], "eigenvectors");
  EXPECT_EQ(j["method"], "tits_yang");
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_EQ(j["output"], Path("K.mtx"));
  EXPECT_TRUE(j["warnings"].empty()) << j.dump();
  const double kappa = j["eigenvector_condition"].get<double>();
  EXPECT_GE(kappa, 1.0);
  EXPECT_LT(kappa, 1e6);
  EXPECT_LT(j["max_relative_pole_error"].get<double>(), 1e-10);
  ASSERT_EQ(j["achieved"].size(), 4u);
  EXPECT_NEAR(j["achieved"][2][1].get<double>(), 4.0, 1e-9);  // matched to the requested order
  const MatrixXd K = model::ReadMatrixFile(Path("K.mtx"));
  ExpectPlaced(A, B, K, kFourPoles, kappa);
  for (Eigen::Index i = 0; i < K.rows(); ++i)
    for (Eigen::Index jj = 0; jj < K.cols(); ++jj) EXPECT_EQ(K(i, jj), j["K"][i][jj].get<double>());
}

TEST_F(PlaceCommand, ReadsAndWritesNpyAndReadsAOneDimensionalBAsAColumn) {
  MatrixXd A, B;
  FourByFour(&A, &B);
  const Eigen::VectorXd b = B.col(1);
  // b as a 1-D array of shape (4,): written by hand, as numpy.save writes a vector.
  std::string header = "{'descr': '<f8', 'fortran_order': False, 'shape': (4,), }";
  header.append((64 - (10 + header.size() + 1) % 64) % 64, ' ');
  header += '\n';
  std::string bytes =
      std::string("\x93NUMPY\x01\x00", 8) + static_cast<char>(header.size()) + '\0' + header;
  for (Eigen::Index k = 0; k < 4; ++k)
    bytes.append(reinterpret_cast<const char*>(&b(k)), 8);  // little-endian host
  const std::string b_path = WriteText("b.npy", bytes);
  const RunResult run =
      RunStabilis("place --a " + Write("A.npy", A) + " --b " + b_path +
                  " --poles \"-1, -2, -3 + 4i, -3 - 4i\" --method KNV0 -o " + Path("K.npy"));
  ASSERT_EQ(run.exit_code, 0) << run.err << run.out;
  EXPECT_NE(run.out.find("achieved"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("kappa(X)"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("max relative pole error"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("-3 + 4i"), std::string::npos) << run.out;
  const MatrixXd K = model::ReadNpy(Path("K.npy"));
  ASSERT_EQ(K.rows(), 1);
  // Single input: K is unique, its eigenvectors are fixed; κ(X) from the JSON of a second run.
  const RunResult json = RunStabilis("place --json --a " + Path("A.npy") + " --b " + b_path +
                                     " --poles=-1,-2,-3+4i,-3-4i");
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const nlohmann::json j = nlohmann::json::parse(json.out);
  EXPECT_EQ(j["output"], "");
  ExpectPlaced(A, b, K, kFourPoles, j["eigenvector_condition"].get<double>());
}

TEST_F(PlaceCommand, RepeatedPolesTakeTheSchurPathAndUnstablePolesAreWarnedAbout) {
  MatrixXd A, B;
  FourByFour(&A, &B);
  const std::string a = Write("A.mtx", A), b = Write("b.mtx", B.col(0));
  const RunResult schur =
      RunStabilis("place --json --a " + a + " --b " + b + " --poles -2,-2,-2,-2");
  ASSERT_EQ(schur.exit_code, 0) << schur.err;
  const nlohmann::json j = nlohmann::json::parse(schur.out);
  EXPECT_EQ(j["path"], "schur");
  EXPECT_TRUE(j["defective"].get<bool>());
  ASSERT_EQ(j["warnings"].size(), 1u);
  EXPECT_NE(j["warnings"][0].get<std::string>().find("Schur method"), std::string::npos)
      << j.dump();

  const RunResult unstable =
      RunStabilis("place --a " + a + " --b " + Write("B.mtx", B) + " --poles 1,-2,-3,-4");
  ASSERT_EQ(unstable.exit_code, 0) << unstable.err;
  EXPECT_NE(
      unstable.err.find("stabilis place: warning: requested spectrum is unstable (Re >= 0): 1;"),
      std::string::npos)
      << unstable.err;
}

TEST_F(PlaceCommand, AnUncontrollableModeThatIsNotRequestedExitsOneAndWritesNothing) {
  MatrixXd A = MatrixXd::Zero(3, 3), B(3, 1);
  A.diagonal() << -1, -2, 5;
  B << 1, 1, 0;  // the mode 5 is uncontrollable
  const std::string a = Write("A.mtx", A), b = Write("B.mtx", B);
  const RunResult run =
      RunStabilis("place --a " + a + " --b " + b + " --poles -1,-2,-3 -o " + Path("K.mtx"));
  EXPECT_EQ(run.exit_code, 1) << run.err << run.out;
  EXPECT_NE(run.err.find("uncontrollable"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(Path("K.mtx")));
  const RunResult json =
      RunStabilis("place --json --a " + a + " --b " + b + " --poles -1,-2,-3 -o " + Path("K.mtx"));
  EXPECT_EQ(json.exit_code, 1);
  const nlohmann::json j = nlohmann::json::parse(json.out);
  EXPECT_FALSE(j["success"].get<bool>());
  ASSERT_EQ(j["uncontrollable_modes"].size(), 1u);
  EXPECT_NEAR(j["uncontrollable_modes"][0][0].get<double>(), 5.0, 1e-12);
  EXPECT_FALSE(fs::exists(Path("K.mtx")));
  // Requested, the uncontrollable mode stays where it is and the rest is placed.
  const RunResult kept =
      RunStabilis("place --a " + a + " --b " + b + " --poles -3,-4,5 -o " + Path("K.mtx"));
  EXPECT_EQ(kept.exit_code, 0) << kept.err;
  EXPECT_TRUE(fs::exists(Path("K.mtx")));
}

TEST_F(PlaceCommand, BadInputExitsTwoWithAPositionAndWritesNothing) {
  MatrixXd A, B;
  FourByFour(&A, &B);
  const std::string a = Write("A.mtx", A), b = Write("B.mtx", B), k = Path("K.mtx");
  const std::string poles = " --poles -1,-2,-3,-4 -o " + k;
  struct Case {
    std::string arguments, error_prefix, fragment;
  };
  const std::vector<Case> cases = {
      {"--a " + Write("A34.mtx", A.topRows(3)) + " --b " + b + poles,
       Path("A34.mtx") + ": error: ", "square"},
      {"--a " + a + " --b " + Write("B3.mtx", B.topRows(3)) + poles,
       Path("B3.mtx") + ": error: ", "4 rows"},
      {"--a " + a + " --b " + b + " --poles -1,-2,-3 -o " + k,
       "--poles: error: ", "3 poles given, expected 4"},
      {"--a " + a + " --b " + b + " --poles=-1,-2,-3x,-4 -o " + k,
       "--poles:1:9: error: ", "unexpected 'x'"},
      {"--a " + a + " --b " + b + " --poles=-1,-2,-3+1i,-4 -o " + k,
       "--poles:1:7: error: ", "no conjugate"},
      {"--a " + a + " --b " + b + " --method simplex" + poles, "--method: error: ", "knv0"},
      {"--a " + WriteText("nan.mtx", "%%MatrixMarket matrix array real general\n1 1\nnan\n") +
           " --b " + b + poles,
       Path("nan.mtx") + ":3:1: error: ", "finite"},
      {"--a " + a + " --b " + WriteText("B.txt", "1 2\n") + poles,
       Path("B.txt") + ": error: ", "(.npy)"},
      {"--a " + Path("missing.npy") + " --b " + b + poles,
       Path("missing.npy") + ": error: ", "cannot open"},
      {"--a " + WriteText("bad.npy", "\x93NUMPY\x01") + " --b " + b + poles,
       Path("bad.npy") + ": error: ", "truncated"},
  };
  for (const Case& c : cases) {
    const RunResult run = RunStabilis("place " + c.arguments);
    EXPECT_EQ(run.exit_code, 2) << c.arguments << "\n" << run.err << run.out;
    EXPECT_EQ(run.err.rfind(c.error_prefix, 0), 0u) << run.err;
    EXPECT_NE(run.err.find(c.fragment), std::string::npos) << run.err;
    EXPECT_TRUE(run.out.empty()) << run.out;
    EXPECT_FALSE(fs::exists(k)) << c.arguments;
  }
}

}  // namespace
}  // namespace stabilis::testing
