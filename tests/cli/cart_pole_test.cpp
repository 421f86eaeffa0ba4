// problems/cart_pole.yaml end to end (issue 21, "regions for unstable open loops"): the bundled
// cart-pole's design is certified by an interval proof and verified; its certified level keeps
// the share of the falsification level measured when the problem was added; the shape search the
// spec asks for (`S: optimize`) certifies a ball five times S = I's, and S = I a larger one than
// `S: scaled`; and the spec's x0 starts on the boundary of the certified region, where the report
// checks the claim.
//
// The measured figures (this build, Release), at the spec's psi = 0.5: S = I gives c = 6.9854e-4
// against c_f = 0.29271 (c/c_f = 2.386e-3) and the ball 5.678e-3; `S: scaled` the ball 4.304e-3;
// the searched shape (the best-conditioned R at decay 0.3 (psi_max - psi), kappa(R) = 145) gives
// c = 0.13780 against c_f = 24.544 (c/c_f = 5.615e-3, in radius 7.493e-2) and the ball 3.086e-2,
// 5.44x S = I's. The bounds below are 0.8 x those figures: a change that costs a fifth fails
// here. They are far below the targets (c >= 0.25 c_f, 0.5 in radius); the direct decrease
// proof with the same R meets them (its test below).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/cli_test_util.hpp"

namespace stabilis::testing {
namespace {

class CartPole : public ScratchDirTest {
 protected:
  // `design` of the bundled spec, once for the suite (ctest runs it as one process, see
  // STABILIS_SHARED_SETUP_SUITES_cli in tests/CMakeLists.txt): the tests that read it share it,
  // and write what they edit into their own scratch directory.
  static void SetUpTestSuite() {
    shared_ = std::filesystem::temp_directory_path() / ("stabilis_cart_pole_" + std::to_string(::getpid()));
    std::filesystem::remove_all(shared_);
    std::filesystem::create_directories(shared_);
    designed_ = new RunResult(RunStabilis("design " + Problem("cart_pole.yaml") + " -o " + (shared_ / "d").string()));
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(shared_);
    delete designed_;
    designed_ = nullptr;
  }
  static const RunResult& Designed() { return *designed_; }
  static std::string DesignedJson() { return (shared_ / "d" / "design.json").string(); }

  // The bundled spec with `from` replaced by `to`, written as NAME (empty, and a failure, when the
  // spec no longer holds `from`).
  std::string SpecWith(const std::string& from, const std::string& to, const std::string& name) {
    std::string spec = Slurp(Problem("cart_pole.yaml"));
    const std::size_t at = spec.find(from);
    if (at == std::string::npos) {
      ADD_FAILURE() << "the spec no longer holds '" << from << "'";
      return "";
    }
    return WriteText(name, spec.replace(at, from.size(), to));
  }

  // `verify --json --spec SPEC` of `doc` written as NAME, expected to fail (exit 1) with a first
  // failure that names certificate.decrease.c; its JSON.
  nlohmann::json VerifyRefusingTheDecreaseLevel(const std::string& spec, const nlohmann::json& doc,
                                                const std::string& name) {
    const RunResult e = RunStabilis("verify --json --spec " + spec + " " + WriteText(name, doc.dump(1)));
    EXPECT_EQ(e.exit_code, 1) << e.out << e.err;
    const nlohmann::json refused = nlohmann::json::parse(e.out);
    const auto fields = refused["first_failure_fields"].get<std::vector<std::string>>();
    EXPECT_NE(std::find(fields.begin(), fields.end(), "certificate.decrease.c"), fields.end()) << e.out;
    return refused;
  }
  static inline std::filesystem::path shared_;
  static inline RunResult* designed_ = nullptr;
};

// The certificate section of `stabilis design SPEC -o DIR`'s design.json (exit 0 expected).
nlohmann::json CartPoleCertificate(const std::string& spec, const std::string& dir) {
  const RunResult d = RunStabilis("design " + spec + " -o " + dir);
  EXPECT_EQ(d.exit_code, 0) << d.out << d.err;
  return nlohmann::json::parse(Slurp(dir + "/design.json"))["certificate"];
}

TEST_F(CartPole, DesignIsCertifiedByAnIntervalProofAndVerified) {
  const RunResult& d = Designed();
  ASSERT_EQ(d.exit_code, 0) << d.out << d.err;
  EXPECT_NE(d.out.find("certificate: certified"), std::string::npos) << d.out;
  EXPECT_NE(d.out.find("falsification level"), std::string::npos) << d.out;
  const nlohmann::json doc = nlohmann::json::parse(Slurp(DesignedJson()));
  const nlohmann::json& c = doc["certificate"];
  EXPECT_TRUE(c["certified"].get<bool>());
  EXPECT_EQ(c["status"], "certified");
  EXPECT_EQ(c["bound"], "interval_proof");
  EXPECT_GT(c["region"]["c"].get<double>(), 0.0);
  EXPECT_GT(c["region"]["radius"].get<double>(), 0.0);
  // The placed spectrum is the issue's, -5, -4, -3, -2 (real), to the placement's accuracy.
  const nlohmann::json& modes = doc["closed_loop"]["spectrum"]["modes"];
  ASSERT_EQ(modes.size(), 4u);
  for (std::size_t k = 0; k < modes.size(); ++k) {
    EXPECT_NEAR(modes[k]["re"].get<double>(), -5.0 + static_cast<double>(k), 1e-9);
    EXPECT_EQ(modes[k]["im"].get<double>(), 0.0);
  }
  const RunResult v = RunStabilis("verify --json --spec " + Problem("cart_pole.yaml") + " " + DesignedJson());
  ASSERT_EQ(v.exit_code, 0) << v.out << v.err;
  EXPECT_EQ(nlohmann::json::parse(v.out)["verdict"], "VERIFIED");
  const RunResult text = RunStabilis("verify " + DesignedJson());
  EXPECT_EQ(text.exit_code, 0);
  EXPECT_EQ(text.out.rfind("VERIFIED", 0), 0u) << text.out;
}

TEST_F(CartPole, CertifiedLevelKeepsItsShareOfTheFalsificationLevel) {
  ASSERT_EQ(Designed().exit_code, 0) << Designed().err;
  const nlohmann::json c = nlohmann::json::parse(Slurp(DesignedJson()))["certificate"];
  const double level = c["region"]["c"].get<double>();
  const double falsification = c["region"]["falsification_c"].get<double>();
  ASSERT_GT(falsification, 0.0) << "the scan found no level with V' >= 0";
  EXPECT_GT(c["region"]["falsification_scanned_to"].get<double>(), level);
  // Soundness (sampled): no failing level inside the certified one.
  EXPECT_LT(level, falsification);
  const double ratio = level / falsification;
  EXPECT_GE(ratio, 0.8 * 5.615e-3) << "c/c_f = " << ratio;
  EXPECT_GE(std::sqrt(ratio), 0.8 * 7.493e-2) << "radius ratio = " << std::sqrt(ratio);
}

// The direct decrease proof (certify/decrease_region.hpp) with the same R. The Jacobian condition
// holds to inner_c = 3.5896 (26.05x the Rubio route's 0.13780, 0.156 of c_f; sub-boxes in the three
// components of z the cart-pole's Jacobian depends on, theta, theta_dot, F), below its sampled limit
// -(J'R + RJ) >= (theta + phi')R at every point, c = 3.8. The shell beyond it (decrease_shell.hpp)
// reaches c = 12.608, 0.5477 of c_f = 23.02 (0.740 in radius; issue 21's target 0.25), within the designer's
// 4000 sub-boxes per level (8000 reach 17.64, 0.72), at the rate phi' = phi/10 = 0.105 with the Young
// weight theta = phi'; measured with this build, the bounds are 0.8x. Sound against the sampled falsification level, proven by the
// verifier with the rest of the document; an edited document is not: a level beyond c_f, an inner
// level beyond the Jacobian condition's limit, or no inner level at all (the Jacobian condition
// claimed on the whole Omega_c).
TEST_F(CartPole, TheDirectDecreaseProofReachesHalfTheFalsificationLevel) {
  const RunResult& d = Designed();
  ASSERT_EQ(d.exit_code, 0) << d.out << d.err;
  EXPECT_NE(d.out.find("decrease proof: "), std::string::npos) << d.out;
  EXPECT_NE(d.out.find("on the shell 3.59 <= e'Re <= "), std::string::npos) << d.out;
  const nlohmann::json c = nlohmann::json::parse(Slurp(DesignedJson()))["certificate"];
  ASSERT_TRUE(c.contains("decrease")) << c.dump(1);
  const nlohmann::json& dec = c["decrease"];
  const double level = dec["c"].get<double>(), inner = dec["inner_c"].get<double>();
  const double rubio = c["region"]["c"].get<double>(), falsification = c["region"]["falsification_c"].get<double>();
  EXPECT_LT(level, falsification) << "sampled V' >= 0 inside the proven region";
  EXPECT_GE(inner / rubio, 0.8 * 26.05);
  EXPECT_LE(inner, 3.8) << "beyond the sampled limit of the Jacobian condition";
  EXPECT_GE(level / falsification, 0.8 * 0.5477);
  EXPECT_GE(level / falsification, 0.25) << "issue 21's target";
  EXPECT_GT(dec["shell_boxes"].get<int>(), 0);
  EXPECT_NEAR(dec["phi"].get<double>(), 0.1 * c["phi"].get<double>(), 1e-8);
  EXPECT_EQ(dec["theta"].get<double>(), dec["phi"].get<double>()) << "no disturbance: the Young weight is phi'";
  EXPECT_LT(dec["ultimate_c"].get<double>(), 1e-20) << "no disturbance: only the residual's rounding";
  const RunResult v = RunStabilis("verify --json --spec " + Problem("cart_pole.yaml") + " " + DesignedJson());
  ASSERT_EQ(v.exit_code, 0) << v.out << v.err;
  const nlohmann::json verdict = nlohmann::json::parse(v.out);
  EXPECT_EQ(verdict["verdict"], "VERIFIED");
  bool reduced = false, shell = false;
  for (const nlohmann::json& check : verdict["checks"]) {
    if (check["name"] == "decrease: the Jacobian condition over Omega_c") {
      reduced = check["detail"].get<std::string>().find("3 components of z that df/dz depends on: theta, theta_dot, F") !=
                std::string::npos;
    }
    if (check["name"] == "decrease: V' <= -phi' V + eta on the shell beyond the Jacobian condition") {
      shell = check["outcome"] == "proven";
    }
  }
  EXPECT_TRUE(reduced) << v.out;
  EXPECT_TRUE(shell) << v.out;
  const nlohmann::json original = nlohmann::json::parse(Slurp(DesignedJson()));
  // Past c_f (where sampled V' >= 0) the verifier's shell proof must not prove it.
  nlohmann::json doc = original;
  doc["certificate"]["decrease"]["c"] = 1.1 * falsification;
  nlohmann::json refused = VerifyRefusingTheDecreaseLevel(Problem("cart_pole.yaml"), doc, "beyond.json");
  EXPECT_TRUE(refused["verdict"] == "NOT PROVEN" || refused["verdict"] == "REFUTED") << refused.dump(1);
  // The Jacobian condition past its own limit, and on the whole region.
  for (const double edited : {1.5 * inner, 0.0}) {
    doc = original;
    doc["certificate"]["decrease"]["inner_c"] = edited;
    const RunResult e = RunStabilis("verify --json --spec " + Problem("cart_pole.yaml") + " " +
                                    WriteText("inner.json", doc.dump(1)));
    EXPECT_EQ(e.exit_code, 1) << "inner_c = " << edited << ": " << e.out;
    refused = nlohmann::json::parse(e.out);
    EXPECT_EQ(refused["first_failure"].get<std::string>().rfind("decrease: the Jacobian condition over Omega_c", 0), 0u)
        << refused.dump(1);
  }
}

// An input bound caps the decrease region where the law would clip: |F| <= 8 N allows
// c <= 8^2 / (k R^-1 k') = 1.36 (k R^-1 k' = 47.08 with this R), below the unbounded 2.25 and above
// the Rubio route's 0.138. The designer stops at that level; a document that claims 2.25 there (the
// Jacobian condition holds up to it) is refused by the input-bound check alone.
TEST_F(CartPole, AnInputBoundCapsTheDecreaseRegionAndTheVerifierHoldsIt) {
  const std::string bounded = SpecWith("description: horizontal force on the cart}",
                                       "description: horizontal force on the cart, bounds: [-8, 8]}", "cart_pole_bounded.yaml");
  ASSERT_FALSE(bounded.empty());
  const RunResult d = RunStabilis("design " + bounded + " -o " + Path("b"));
  ASSERT_EQ(d.exit_code, 0) << d.out << d.err;
  nlohmann::json doc = nlohmann::json::parse(Slurp(Path("b/design.json")));
  const nlohmann::json& c = doc["certificate"];
  ASSERT_TRUE(c.contains("decrease")) << c.dump(1);
  const double level = c["decrease"]["c"].get<double>();
  EXPECT_TRUE(c["decrease"]["limited_by_cap"].get<bool>()) << c["decrease"].dump(1);
  EXPECT_LE(level, 64.0 / 47.0);
  EXPECT_GE(level, 0.9 * 64.0 / 47.1);
  const RunResult v = RunStabilis("verify --json --spec " + bounded + " " + Path("b/design.json"));
  ASSERT_EQ(v.exit_code, 0) << v.out << v.err;
  EXPECT_EQ(nlohmann::json::parse(v.out)["verdict"], "VERIFIED");

  doc["certificate"]["decrease"]["c"] = 2.25;
  const nlohmann::json r = VerifyRefusingTheDecreaseLevel(bounded, doc, "b/edited.json");
  EXPECT_EQ(r["verdict"], "NOT PROVEN") << r.dump(1);
  EXPECT_EQ(r["first_failure"].get<std::string>().rfind("the law stays within the bounds of F on the decrease region", 0), 0u)
      << r.dump(1);
}

// `S: optimize`: S = I first, every candidate recorded, the chosen one the certified candidate
// with the largest ball, that ball the certificate's, and 5.44x S = I's (measured).
TEST_F(CartPole, ShapeSearchCertifiesAFiveTimesLargerBallThanSEqualsI) {
  const RunResult& d = Designed();
  ASSERT_EQ(d.exit_code, 0) << d.out << d.err;
  EXPECT_NE(d.out.find("shape search: 6 shapes tried"), std::string::npos) << d.out;
  const nlohmann::json c = nlohmann::json::parse(Slurp(DesignedJson()))["certificate"];
  ASSERT_TRUE(c["certified"].get<bool>());
  const nlohmann::json& search = c["shape_search"];
  const nlohmann::json& candidates = search["candidates"];
  ASSERT_EQ(candidates.size(), 6u);
  EXPECT_EQ(candidates[0]["rule"], "S = I");
  EXPECT_EQ(candidates[0]["status"], "certified");
  const int chosen = search["chosen"].get<int>();
  ASSERT_GT(chosen, 0) << "S = I kept";
  double largest = 0.0;
  for (const nlohmann::json& k : candidates) {
    if (k["status"] == "certified") largest = std::max(largest, k["region_radius"].get<double>());
  }
  const double radius = c["region"]["radius"].get<double>();
  EXPECT_EQ(candidates[static_cast<std::size_t>(chosen)]["region_radius"].get<double>(), largest);
  EXPECT_EQ(radius, largest);
  EXPECT_NEAR(search["radius_gain"].get<double>(), radius / candidates[0]["region_radius"].get<double>(), 1e-12);
  EXPECT_GE(search["radius_gain"].get<double>(), 0.8 * 5.44);
  EXPECT_GE(radius, 0.8 * 3.086e-2);
  // The chosen R is a plain claim to the verifier: it proves the stored R, whatever chose it.
  const RunResult v = RunStabilis("verify --json " + DesignedJson());
  ASSERT_EQ(v.exit_code, 0) << v.out << v.err;
  EXPECT_EQ(nlohmann::json::parse(v.out)["verdict"], "VERIFIED");
}

TEST_F(CartPole, IdentityShapeCertifiesALargerBallThanScaled) {
  const std::string identity_spec = SpecWith("  S: optimize\n", "  S: identity\n", "cart_pole_identity.yaml");
  const std::string scaled_spec = SpecWith("  S: optimize\n", "  S: scaled\n", "cart_pole_scaled.yaml");
  ASSERT_FALSE(identity_spec.empty() || scaled_spec.empty());
  const double with_identity = CartPoleCertificate(identity_spec, Path("i"))["region"]["radius"];
  const double with_scaled = CartPoleCertificate(scaled_spec, Path("s"))["region"]["radius"];
  ASSERT_GT(with_scaled, 0.0);
  // Measured 5.678e-3 / 4.304e-3 = 1.32 at the spec's ψ = 0.5.
  EXPECT_GT(with_identity, 1.15 * with_scaled) << with_identity << " against " << with_scaled;
}

TEST_F(CartPole, SimulationStartsOnTheBoundaryOfTheCertifiedRegion) {
  ASSERT_EQ(Designed().exit_code, 0) << Designed().err;
  const RunResult s = RunStabilis("simulate --json " + Problem("cart_pole.yaml") + " --design " + DesignedJson());
  ASSERT_EQ(s.exit_code, 0) << s.out << s.err;
  const nlohmann::json check =
      nlohmann::json::parse(s.out)["proposed"]["nominal_metrics"]["certificate_check"];
  ASSERT_TRUE(check["checked"].get<bool>()) << check.dump();
  EXPECT_TRUE(check["initial_in_region"].get<bool>());
  EXPECT_TRUE(check["held"].get<bool>());
  // eᵀRe/c starts at 0.998 and only falls: the start lies on the boundary, within 1 %.
  EXPECT_GT(check["max_region_level"].get<double>(), 0.99);
  EXPECT_LE(check["max_region_level"].get<double>(), 1.0);
}

}  // namespace
}  // namespace stabilis::testing
