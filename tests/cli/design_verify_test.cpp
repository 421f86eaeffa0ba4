// End to end: design → design.json → independent verify, and the failure paths of both.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli/cli_test_util.hpp"
#include "stabilis/linalg/dense.hpp"

namespace stabilis::testing {
namespace {

namespace fs = std::filesystem;

using DesignVerify = ScratchDirTest;

TEST_F(DesignVerify, FuelCellAtPsiOneTenthHasNoRegionAndIsNotVerified) {
  // The paper's ψ = 0.1 with its disturbances (0.2 on each input, 5 on each state): η(c) =
  // λ_max(R) δ̄(c)²/ψ stays above φ·c on every level, so there is no certificate to verify: the
  // design claims nothing, and verify says so (not REFUTED: nothing it states is false).
  const RunResult d = RunStabilis("design " + Problem("fuel_cell.yaml") + " -o " + Path("a"));
  EXPECT_EQ(d.exit_code, 1) << d.out << d.err;
  EXPECT_NE(d.out.find("no_region"), std::string::npos) << d.out;
  const RunResult v = RunStabilis("verify " + Path("a/design.json"));
  EXPECT_EQ(v.exit_code, 1) << v.out;
  EXPECT_NE(v.out.find("NOT CERTIFIED"), std::string::npos) << v.out;
  EXPECT_EQ(v.out.find("VERIFIED"), std::string::npos);
  EXPECT_EQ(v.out.find("REFUTED"), std::string::npos);
}

TEST_F(DesignVerify, FuelCellAtPsi38IsCertifiedAndVerifiedExactly) {
  const RunResult d = RunStabilis("design " + Problem("fuel_cell.yaml") + " --psi 38 -o " + Path("b"));
  ASSERT_EQ(d.exit_code, 0) << d.out << d.err;
  const nlohmann::json doc = nlohmann::json::parse(testing::Slurp(Path("b/design.json")));
  EXPECT_EQ(doc["schema"], "stabilis.design");
  EXPECT_TRUE(doc["certificate"]["certified"].get<bool>());
  EXPECT_EQ(doc["certificate"]["bound"], "interval_proof");
  const RunResult v = RunStabilis("verify --json " + Path("b/design.json"));
  ASSERT_EQ(v.exit_code, 0) << v.out << v.err;
  const nlohmann::json report = nlohmann::json::parse(v.out);
  EXPECT_EQ(report["verdict"], "VERIFIED");
  EXPECT_EQ(report["method"], "exact");
  EXPECT_LE(report["proven"]["mu_at_most"].get<double>(), doc["certificate"]["mu"].get<double>());
}

TEST_F(DesignVerify, TamperedCertificatesAreRefuted) {
  ASSERT_EQ(RunStabilis("design " + Problem("fuel_cell.yaml") + " --psi 38 -o " + Path("c")).exit_code, 0);
  const nlohmann::json doc = nlohmann::json::parse(testing::Slurp(Path("c/design.json")));
  auto write = [&](const nlohmann::json& j, const std::string& name) {
    std::ofstream(Path(name)) << j.dump(1);
    return Path(name);
  };
  nlohmann::json phi = doc;
  phi["certificate"]["phi"] = doc["certificate"]["phi"].get<double>() * 1.001;  // overstated
  nlohmann::json psi = doc;
  psi["certificate"]["psi"] = 200.0;  // past ψ_max = 112.3
  nlohmann::json r = doc;
  r["certificate"]["R"][2][2] = doc["certificate"]["R"][2][2].get<double>() * 0.5;  // R nudged off
  nlohmann::json k = doc;
  k["controller"]["K"][2][2] = 1.0;  // gains changed after the fact
  for (const auto& [j, name] : {std::pair{phi, "phi.json"}, {psi, "psi.json"}, {r, "r.json"}, {k, "k.json"}}) {
    const RunResult v = RunStabilis("verify --spec " + Problem("fuel_cell.yaml") + " " + write(j, name));
    EXPECT_EQ(v.exit_code, 1) << name << "\n" << v.out;
    EXPECT_NE(v.out.find("REFUTED"), std::string::npos) << name;
  }
}

TEST_F(DesignVerify, ADifferentSpecIsRefuted) {
  ASSERT_EQ(RunStabilis("design " + Problem("fuel_cell.yaml") + " --psi 38 -o " + Path("d")).exit_code, 0);
  const RunResult v = RunStabilis("verify --spec " + Problem("fuel_cell_eigenvalues.yaml") + " " + Path("d/design.json"));
  EXPECT_EQ(v.exit_code, 1) << v.out;
  EXPECT_NE(v.out.find("spec hash"), std::string::npos) << v.out;
}

TEST_F(DesignVerify, BadDesignJsonIsExitTwoWithPosition) {
  std::ofstream(Path("bad.json")) << "{\n  \"schema\": \"stabilis.design\",\n  oops\n}\n";
  const RunResult v = RunStabilis("verify " + Path("bad.json"));
  EXPECT_EQ(v.exit_code, 2);
  EXPECT_EQ(v.err.rfind(Path("bad.json") + ":3:", 0), 0u) << v.err;
}

TEST_F(DesignVerify, StructuredEigenvaluesGiveBackThePaperGains) {
  const RunResult d = RunStabilis("design --json --no-certificate " + Problem("fuel_cell_eigenvalues.yaml"));
  ASSERT_EQ(d.exit_code, 0) << d.err;
  const nlohmann::json doc = nlohmann::json::parse(d.out);
  EXPECT_TRUE(doc["controller"]["structured_placement"]["reachable"].get<bool>());
  // Any of the 3! pole-to-input pairings places this spectrum; all have the mask's diagonal form.
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < 3; ++i) {
      if (i != j) {
        EXPECT_EQ(doc["controller"]["K"][j][i].get<double>(), 0.0);
      }
    }
  }
}

TEST_F(DesignVerify, UnreachableStructuredSpectrumExitsOneUnlessAllowed) {
  std::string spec = testing::Slurp(Problem("fuel_cell_eigenvalues.yaml"));
  const std::string from = "eigenvalues: [";
  spec.replace(spec.find(from), spec.find(']', spec.find(from)) - spec.find(from) + 1,
               "eigenvalues: [-100+50i, -100-50i, -30]");
  std::ofstream(Path("complex.yaml")) << spec;
  const RunResult strict = RunStabilis("design --no-certificate " + Path("complex.yaml"));
  EXPECT_EQ(strict.exit_code, 1) << strict.out << strict.err;
  EXPECT_NE(strict.out.find("not reachable"), std::string::npos) << strict.out;
  EXPECT_EQ(RunStabilis("design --no-certificate --allow-approximate " + Path("complex.yaml")).exit_code, 0);
}

TEST_F(DesignVerify, TuneEigenvaluesImprovesTheDecayMarginWithinBounds) {
  const RunResult t = RunStabilis("tune --json --param eigenvalues " + Problem("manipulator_pick.yaml"));
  ASSERT_LE(t.exit_code, 1) << t.err;  // 1: no region with the paper's disturbances
  const nlohmann::json doc = nlohmann::json::parse(t.out);
  const auto& tuning = doc["tuning"];
  EXPECT_EQ(tuning["param"], "eigenvalues");
  EXPECT_TRUE(tuning["bounds_respected"].get<bool>());
  // Largest decay: the objective is the spectral abscissa's negative, so it grows.
  EXPECT_GT(tuning["objective_after"].get<double>(), tuning["objective_before"].get<double>());
  for (const auto& row : doc["controller"]["K"]) {
    for (const auto& k : row) {
      EXPECT_GE(k.get<double>(), 0.0);
      EXPECT_LE(k.get<double>(), 1000.0);
    }
  }
  EXPECT_LT(doc["closed_loop"]["spectrum"]["spectral_abscissa"].get<double>(), 0.0);
}

TEST_F(DesignVerify, TunePsiFindsAnInteriorOptimumThatVerifies) {
  const RunResult t = RunStabilis("tune --json --param psi " + Problem("fuel_cell.yaml") + " -o " + Path("t"));
  ASSERT_EQ(t.exit_code, 0) << t.err;
  const nlohmann::json doc = nlohmann::json::parse(t.out);
  EXPECT_TRUE(doc["tuning"]["interior_minimum"].get<bool>());  // Rubio's Remark 2 does not hold
  const double psi = doc["tuning"]["psi_best"].get<double>();
  EXPECT_GT(psi, 1.0);
  EXPECT_LT(psi, doc["tuning"]["psi_max"].get<double>());
  EXPECT_EQ(RunStabilis("verify " + Path("t/design.json")).exit_code, 0);
}

// The embedded fuel cell (issue 22): the design certifies the sampled loop at the spec's Ts and
// verify proves it; tune --param sample_period writes the trade-off curve up to the largest
// certified Ts, which lies below the held loop's stability limit 2/max|lambda(BK)| (A = 0 here).
TEST_F(DesignVerify, SampledFuelCellIsCertifiedAndItsPeriodTunable) {
  const RunResult d = RunStabilis("design " + Problem("fuel_cell_embedded.yaml") + " -o " + Path("s"));
  ASSERT_EQ(d.exit_code, 0) << d.out << d.err;
  EXPECT_NE(d.out.find("sampled certificate (zero-order hold, Ts = 0.0002 s): certified"), std::string::npos) << d.out;
  const nlohmann::json doc = nlohmann::json::parse(testing::Slurp(Path("s/design.json")));
  const auto& s = doc["sampled_certificate"];
  ASSERT_EQ(s["status"], "certified") << s.dump(1);
  const RunResult v = RunStabilis("verify --json " + Path("s/design.json"));
  ASSERT_EQ(v.exit_code, 0) << v.out;
  const nlohmann::json verdict = nlohmann::json::parse(v.out);
  int sampled_checks = 0;
  for (const auto& c : verdict["checks"]) sampled_checks += c["stage"] == "sampled";
  EXPECT_GE(sampled_checks, 12) << v.out;

  Eigen::MatrixXd A(3, 3), B(3, 3), K(3, 3);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      A(i, j) = doc["linearization"]["A"][i][j].get<double>();
      B(i, j) = doc["linearization"]["B"][i][j].get<double>();
      K(i, j) = doc["controller"]["K"][i][j].get<double>();
    }
  ASSERT_EQ(A.norm(), 0.0);
  const double limit = 2.0 / (B * K).eigenvalues().cwiseAbs().maxCoeff();
  const double largest = s["largest_sample_period"].get<double>();
  EXPECT_LT(largest, limit);
  EXPECT_GT(largest, 0.9 * limit);

  const RunResult t = RunStabilis("tune --json --param sample_period --points 5 " + Problem("fuel_cell_embedded.yaml") +
                                  " -o " + Path("t"));
  ASSERT_EQ(t.exit_code, 0) << t.err;
  const nlohmann::json tuning = nlohmann::json::parse(t.out);
  EXPECT_DOUBLE_EQ(tuning["largest_sample_period"].get<double>(), largest);
  ASSERT_EQ(tuning["curve"].size(), 5u);
  for (const auto& pt : tuning["curve"]) EXPECT_EQ(pt["status"], "certified") << pt.dump();
  EXPECT_TRUE(fs::exists(Path("t/sample_period.svg")));
  // tune --param psi tunes ψ for the gains design ships (the spec's certified pick), so its design
  // keeps the sampled certificate; it used to re-design K without the pick, too fast for 0.2 ms.
  const RunResult tp = RunStabilis("tune --json --param psi " + Problem("fuel_cell_embedded.yaml"));
  ASSERT_EQ(tp.exit_code, 0) << tp.err;
  const nlohmann::json tuned = nlohmann::json::parse(tp.out);
  EXPECT_EQ(tuned["controller"]["K"], doc["controller"]["K"]);
  EXPECT_EQ(tuned["sampled_certificate"]["status"], "certified");
  EXPECT_EQ(tuned["certificate"]["status"], "certified");
  // Beyond the largest certified period nothing is claimed.
  std::string spec = testing::Slurp(Problem("fuel_cell_embedded.yaml"));
  spec.replace(spec.find("sample_period: 2e-4"), 19, "sample_period: 2e-3");
  std::ofstream(Path("slow.yaml")) << spec;
  const RunResult slow = RunStabilis("design " + Path("slow.yaml"));
  EXPECT_EQ(slow.exit_code, 1) << slow.out;
  EXPECT_NE(slow.out.find("no_solution"), std::string::npos) << slow.out;
}

TEST_F(DesignVerify, CertifiedPickShrinksTheProvenUltimateBound) {
  const RunResult d = RunStabilis("design " + Problem("fuel_cell_certified.yaml") + " -o " + Path("p"));
  ASSERT_EQ(d.exit_code, 0) << d.out << d.err;
  const nlohmann::json doc = nlohmann::json::parse(testing::Slurp(Path("p/design.json")));
  const auto& pick = doc["controller"]["certified_pick"];
  EXPECT_EQ(pick["objective"], "min_certified_eps");
  EXPECT_LT(pick["objective_after"].get<double>(), pick["objective_before"].get<double>());
  EXPECT_EQ(doc["certificate"]["bound"], "interval_proof");
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < 3; ++i) {
      const double k = doc["controller"]["K"][j][i].get<double>();
      if (i == j) {
        EXPECT_GE(k, 0.1);
        EXPECT_LE(k, 100.0);
      } else {
        EXPECT_EQ(k, 0.0);
      }
    }
  }
  EXPECT_EQ(RunStabilis("verify " + Path("p/design.json")).exit_code, 0);
}

TEST_F(DesignVerify, LyapCommandSolvesAndRefusesTooLargePsi) {
  std::ofstream(Path("A.mtx")) << "%%MatrixMarket matrix array real general\n2 2\n-2\n0\n1\n-3\n";
  const RunResult ok = RunStabilis("lyap --json --a " + Path("A.mtx") + " --psi 1 -o " + Path("R.mtx"));
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  const nlohmann::json j = nlohmann::json::parse(ok.out);
  EXPECT_LE(j["scaled_residual"].get<double>(), 1e-14);
  EXPECT_NEAR(j["psi_max"].get<double>(), 4.0, 1e-12);
  EXPECT_TRUE(fs::exists(Path("R.mtx")));
  const RunResult refused = RunStabilis("lyap --a " + Path("A.mtx") + " --psi 5 -o " + Path("R2.mtx"));
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_FALSE(fs::exists(Path("R2.mtx")));
  std::ofstream(Path("bad.mtx")) << "%%MatrixMarket matrix array real general\n2 2\n-2\nx\n1\n-3\n";
  const RunResult bad = RunStabilis("lyap --a " + Path("bad.mtx") + " -o " + Path("R3.mtx"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(bad.err.rfind(Path("bad.mtx") + ":4:", 0), 0u) << bad.err;
}

}  // namespace
}  // namespace stabilis::testing
