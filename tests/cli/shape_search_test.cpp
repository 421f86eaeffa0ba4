// `certificate.S: optimize` (issue 21, "optimise the shape") on the paper's plants: the search
// keeps S = I as its baseline and fallback, proposes R by a semidefinite program, and proves each
// candidate; what it picks is an ordinary claim that `stabilis verify` proves from the spec, K
// and the stored R.
//
// Measured (this build, Release): the paper's fuel cell at its psi = 0.1 with S = I certifies no
// region (eta(c) >= phi c on every level); the best-conditioned R (kappa(R) = 1) at every decay
// tried certifies the ball 379.2 Pa, the chosen one at 0.3 (psi_max - psi). The paper's
// manipulator at psi = 0.1 certifies no region with any shape: the enclosure of f2's second
// derivatives is unbounded above the smallest level, whatever R's shape.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/cli_test_util.hpp"

namespace stabilis::testing {
namespace {

class ShapeSearch : public ScratchDirTest {
 protected:
  // problems/NAME.yaml with its `S: identity` replaced by `S: optimize`.
  std::string OptimizedSpec(const std::string& name) const {
    std::string spec = Slurp(Problem(name + ".yaml"));
    const std::string identity = "  S: identity\n";
    const std::size_t at = spec.find(identity);
    EXPECT_NE(at, std::string::npos) << name << " no longer picks S = I";
    if (at != std::string::npos) spec.replace(at, identity.size(), "  S: optimize\n");
    return WriteText(name + "_optimize.yaml", spec);
  }
};

TEST_F(ShapeSearch, ThePapersFuelCellIsCertifiedAtItsPsiWithASearchedShape) {
  const std::string spec = OptimizedSpec("fuel_cell");
  const RunResult d = RunStabilis("design " + spec + " -o " + Path("f"));
  ASSERT_EQ(d.exit_code, 0) << d.out << d.err;
  EXPECT_NE(d.out.find("S = I certified no ball"), std::string::npos) << d.out;
  const nlohmann::json c = nlohmann::json::parse(Slurp(Path("f/design.json")))["certificate"];
  ASSERT_TRUE(c["certified"].get<bool>()) << c["message"];
  EXPECT_EQ(c["psi"].get<double>(), 0.1);
  const nlohmann::json& search = c["shape_search"];
  EXPECT_EQ(search["candidates"][0]["status"], "no_region");
  EXPECT_GT(search["chosen"].get<int>(), 0);
  EXPECT_EQ(search["radius_gain"].get<double>(), 0.0);
  EXPECT_GE(c["region"]["radius"].get<double>(), 0.8 * 379.2);
  const RunResult v = RunStabilis("verify --json " + Path("f/design.json"));
  ASSERT_EQ(v.exit_code, 0) << v.out << v.err;
  EXPECT_EQ(nlohmann::json::parse(v.out)["verdict"], "VERIFIED");
}

TEST_F(ShapeSearch, WithNoShapeCertifiedSEqualsIStaysAndSaysSo) {
  const std::string spec = OptimizedSpec("manipulator");
  const RunResult d = RunStabilis("design " + spec + " -o " + Path("m"));
  EXPECT_EQ(d.exit_code, 1) << d.out << d.err;  // designed, not certified
  const nlohmann::json c = nlohmann::json::parse(Slurp(Path("m/design.json")))["certificate"];
  EXPECT_FALSE(c["certified"].get<bool>());
  EXPECT_EQ(c["S_rule"], "S = I");
  const nlohmann::json& search = c["shape_search"];
  EXPECT_EQ(search["chosen"].get<int>(), 0);
  EXPECT_EQ(search["radius_gain"].get<double>(), 0.0);
  for (const nlohmann::json& k : search["candidates"]) EXPECT_NE(k["status"], "certified") << k.dump();
}

// `tune --param region`: ψ and the shape together. On the cart-pole it finds (measured) the ball
// 3.077e-2 at ψ = 0.704 (0.176 ψ_max); the spec's ψ = 0.5 with `S: optimize` gives 3.086e-2, which
// the grid and the golden section between its points do not land on (the ball is flat in ψ there).
TEST_F(ShapeSearch, TuneRegionChoosesPsiAndTheShapeForTheLargestBall) {
  const RunResult t = RunStabilis("tune " + Problem("cart_pole.yaml") + " --param region -o " + Path("t"));
  ASSERT_EQ(t.exit_code, 0) << t.out << t.err;
  EXPECT_NE(t.out.find("largest certified ball"), std::string::npos) << t.out;
  const nlohmann::json doc = nlohmann::json::parse(Slurp(Path("t/design.json")));
  const nlohmann::json& tuning = doc["tuning"];
  EXPECT_EQ(tuning["param"], "region");
  EXPECT_TRUE(tuning["ok"].get<bool>());
  EXPECT_EQ(tuning["evaluations"].get<int>(), 14);
  const double psi = tuning["psi_best"].get<double>(), psi_max = tuning["psi_max"].get<double>();
  EXPECT_GT(psi, 0.0);
  EXPECT_LT(psi, psi_max);
  double best = 0.0, previous = 0.0;
  for (const nlohmann::json& point : tuning["curve"]) {
    EXPECT_GE(point[0].get<double>(), previous);  // sorted by psi
    previous = point[0].get<double>();
    best = std::max(best, point[1].get<double>());
  }
  EXPECT_EQ(tuning["objective_best"].get<double>(), best);
  const nlohmann::json& c = doc["certificate"];
  ASSERT_TRUE(c["certified"].get<bool>());
  EXPECT_EQ(c["psi"].get<double>(), psi);
  EXPECT_TRUE(c.contains("shape_search"));
  EXPECT_GE(c["region"]["radius"].get<double>(), 0.8 * 3.077e-2);
  const RunResult v = RunStabilis("verify --json " + Path("t/design.json"));
  ASSERT_EQ(v.exit_code, 0) << v.out << v.err;
  EXPECT_EQ(nlohmann::json::parse(v.out)["verdict"], "VERIFIED");
}

}  // namespace
}  // namespace stabilis::testing

namespace stabilis::testing {
namespace {

// The semidefinite programs' digits used to follow OpenBLAS's thread count (the cart-pole's
// certified level 0.1378066 with two threads, 0.1378034 with one); the same spec must give the same
// certificate on every machine.
TEST_F(ShapeSearch, TheCertificateDoesNotDependOnTheBlasThreadCount) {
  const char* before = std::getenv("OPENBLAS_NUM_THREADS");
  const std::string saved = before ? before : "";
  nlohmann::json certificates[2];
  const char* counts[2] = {"1", "2"};
  for (int k = 0; k < 2; ++k) {
    ::setenv("OPENBLAS_NUM_THREADS", counts[k], 1);
    const std::string out = Path(std::string("t") + counts[k]);
    const RunResult d = RunStabilis("design " + Problem("cart_pole.yaml") + " -o " + out);
    ASSERT_EQ(d.exit_code, 0) << d.out << d.err;
    certificates[k] = nlohmann::json::parse(Slurp(out + "/design.json"))["certificate"];
  }
  if (before) ::setenv("OPENBLAS_NUM_THREADS", saved.c_str(), 1);
  else ::unsetenv("OPENBLAS_NUM_THREADS");
  ASSERT_GT(certificates[0]["shape_search"]["chosen"].get<int>(), 0);  // an R from the program
  EXPECT_EQ(certificates[0], certificates[1]);
}

}  // namespace
}  // namespace stabilis::testing
