// Tampering: every field of design.json that a certificate's claim depends on, altered alone so
// that the claim becomes false, must make `stabilis verify` answer REFUTED or NOT PROVEN, with
// the altered field among those its first failure names (the verifier trusts nothing but the
// spec and K). The honest document verifies first, so each failure is the edit's doing.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "cli/cli_test_util.hpp"

namespace stabilis::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Edit {
  std::string name;                 // for messages
  std::function<void(json&)> apply;
  std::string field;                // the design.json field the first failure must name
};

// The JSON value at `path` (object keys, or array indices written as numbers).
json& At(json& doc, const std::vector<std::string>& path) {
  json* v = &doc;
  for (const std::string& key : path) {
    if (!key.empty() && std::isdigit(static_cast<unsigned char>(key[0]))) v = &(*v)[std::stoul(key)];
    else v = &(*v)[key];
  }
  return *v;
}

// x·k for a JSON number.
std::function<void(json&)> Scale(std::vector<std::string> path, double k) {
  return [path, k](json& doc) { At(doc, path) = At(doc, path).get<double>() * k; };
}

std::function<void(json&)> Set(std::vector<std::string> path, json value) {
  return [path, value](json& doc) { At(doc, path) = value; };
}

// An older document's spec record (no design_sha256, so the file's hash is compared), with that
// hash changed.
void OlderSpecHashChanged(json& doc) {
  doc["spec"].erase("design_sha256");
  doc["spec"]["sha256"] = std::string(64, '0');
}

// The entry of largest magnitude of the matrix at doc[section][name], times k.
std::function<void(json&)> ScaleLargest(std::string section, std::string name, double k) {
  return [section, name, k](json& doc) {
    json& M = doc[section][name];
    std::size_t bi = 0, bj = 0;
    for (std::size_t i = 0; i < M.size(); ++i)
      for (std::size_t j = 0; j < M[i].size(); ++j)
        if (std::fabs(M[i][j].get<double>()) > std::fabs(M[bi][bj].get<double>())) bi = i, bj = j;
    M[bi][bj] = M[bi][bj].get<double>() * k;
  };
}

class Tamper : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("stabilis_tamper_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  json Verify(const json& doc, const std::string& spec, const std::string& name, int* exit_code) {
    std::ofstream(Path(name)) << doc.dump(1);
    const RunResult v = RunStabilis("verify --json --spec " + spec + " " + Path(name));
    *exit_code = v.exit_code;
    return json::parse(v.out, nullptr, false);
  }

  // The honest document verifies; each edit makes it REFUTED or NOT PROVEN naming edit.field.
  void ExpectEveryEditFails(const json& honest, const std::string& spec, const std::vector<Edit>& edits) {
    int code = -1;
    const json ok = Verify(honest, spec, "honest.json", &code);
    ASSERT_EQ(code, 0) << ok.dump(1);
    ASSERT_EQ(ok["verdict"], "VERIFIED");
    for (const Edit& e : edits) {
      json doc = honest;
      e.apply(doc);
      const json r = Verify(doc, spec, "tampered.json", &code);
      ASSERT_TRUE(r.is_object()) << e.name;
      EXPECT_EQ(code, 1) << e.name;
      const std::string verdict = r["verdict"];
      EXPECT_TRUE(verdict == "REFUTED" || verdict == "NOT PROVEN") << e.name << ": " << verdict;
      const auto fields = r["first_failure_fields"].get<std::vector<std::string>>();
      EXPECT_NE(std::find(fields.begin(), fields.end(), e.field), fields.end())
          << e.name << ": the first failure '" << r["first_failure"].get<std::string>() << "' names "
          << json(fields).dump() << ", not " << e.field;
    }
  }

  fs::path dir_;
};

// What every certified state-feedback design claims.
std::vector<Edit> CertificateEdits() {
  const std::string c = "certificate", r = "region";
  return {
      {"psi raised", Scale({c, "psi"}, 1.001), "certificate.psi"},
      {"psi lowered", Scale({c, "psi"}, 1 / 1.001), "certificate.psi"},
      {"R entry halved", Scale({c, "R", "0", "0"}, 0.5), "certificate.R"},
      {"R made asymmetric",
       [](json& doc) {
         json& R = doc["certificate"]["R"];
         R[0][1] = R[0][1].get<double>() + 1e-3 * R[0][0].get<double>();
       },
       "certificate.R"},
      {"lambda_min_R raised", Scale({c, "lambda_min_R"}, 1.001), "certificate.lambda_min_R"},
      {"lambda_max_R lowered", Scale({c, "lambda_max_R"}, 1 / 1.001), "certificate.lambda_max_R"},
      {"mu lowered", Scale({c, "mu"}, 1 / 1.001), "certificate.mu"},
      {"phi raised", Scale({c, "phi"}, 1.001), "certificate.phi"},
      {"eta / 10", Scale({c, "eta"}, 0.1), "certificate.eta"},
      {"eps / 10", Scale({c, "eps"}, 0.1), "certificate.eps"},
      {"delta_bar / 10", Scale({c, "delta_bar"}, 0.1), "certificate.delta_bar"},
      {"region c x 10", Scale({c, r, "c"}, 10), "certificate.region.c"},
      {"region c / 10", Scale({c, r, "c"}, 0.1), "certificate.region.c"},
      {"radius raised", Scale({c, r, "radius"}, 1.01), "certificate.region.radius"},
      {"ultimate_c lowered", Scale({c, r, "ultimate_c"}, 1 / 1.01), "certificate.region.ultimate_c"},
      {"attracting_c / 10", Scale({c, r, "attracting_c"}, 0.1), "certificate.region.attracting_c"},
      {"chain reordered", Scale({c, r, "chain", "1"}, 2.0), "certificate.region.chain"},
      {"finite_time / 10", Scale({c, r, "finite_time"}, 0.1), "certificate.region.finite_time"},
      {"stay_radius lowered", Scale({c, r, "stay_radius"}, 1 / 1.01), "certificate.region.stay_radius"},
      {"final_radius lowered", Scale({c, r, "final_radius"}, 1 / 1.01), "certificate.region.final_radius"},
      {"final_box lowered", Scale({c, r, "final_box", "0"}, 1 / 1.1), "certificate.region.final_box"},
      {"attracting_delta_bar / 10", Scale({c, r, "attracting_delta_bar"}, 0.1),
       "certificate.region.attracting_delta_bar"},
      {"eps_attracting / 10", Scale({c, r, "eps_attracting"}, 0.1), "certificate.region.eps_attracting"},
      {"bound an estimate", Set({c, "bound"}, "estimate"), "certificate.bound"},
      {"eta quadratic", Set({c, "eta_form"}, "quadratic"), "certificate.eta_form"},
      {"certified false", Set({c, "certified"}, false), "certificate.certified"},
      {"status no_region", Set({c, "status"}, "no_region"), "certificate.status"},
      {"K changed", ScaleLargest("controller", "K", 1.01), "controller.K"},
      {"uncertainty state halved", Scale({"uncertainty", "state_norm"}, 0.5), "uncertainty"},
      {"input limit changed", Set({"limits", "u_max", "0"}, 1e3), "limits.u_max"},
      {"lower limit changed", Set({"limits", "u_min", "0"}, -1e3), "limits.u_min"},
      {"rate limit changed", Set({"limits", "rate_limit", "0"}, 10.0), "limits.rate_limit"},
      {"sample period changed", Set({"limits", "sample_period"}, 0.5), "limits.sample_period"},
      {"spec design hash", Set({"spec", "design_sha256"}, std::string(64, '0')), "spec.design_sha256"},
      {"older document's spec hash", OlderSpecHashChanged, "spec.sha256"},
      {"A_C changed", ScaleLargest("closed_loop", "A_C", 1.01), "closed_loop.A_C"},
      {"B changed", ScaleLargest("linearization", "B", 1.01), "linearization.B"},
      {"residual changed", Set({"operating_point", "residual", "0"}, 1.0), "operating_point.residual"},
      {"state renamed", Set({"plant", "states", "0"}, "y"), "plant.states"},
  };
}

TEST_F(Tamper, EveryFieldOfTheCertifiedFuelCellIsChecked) {
  const RunResult d = RunStabilis("design " + Problem("fuel_cell_certified.yaml") + " -o " + Path("d"));
  ASSERT_EQ(d.exit_code, 0) << d.out << d.err;
  const json doc = json::parse(Slurp(Path("d/design.json")));
  std::vector<Edit> edits = CertificateEdits();
  edits.push_back({"x* moved", Set({"operating_point", "x", "0"}, 1.0), "operating_point.x"});
  edits.push_back({"u* moved", Set({"operating_point", "u", "1"}, 0.5), "operating_point.u"});
  edits.push_back({"uncertainty input lowered", Scale({"uncertainty", "input", "0"}, 0.5), "uncertainty"});
  // The direct decrease proof's claim (certify/decrease_region.hpp), with its own rate and level.
  ASSERT_TRUE(doc["certificate"].contains("decrease")) << "the fuel cell's design has a direct decrease proof";
  const std::string c = "certificate", dec = "decrease";
  edits.push_back({"decrease c x 10", Scale({c, dec, "c"}, 10), "certificate.decrease.c"});
  edits.push_back({"decrease phi' x 5", Scale({c, dec, "phi"}, 5), "certificate.decrease.phi"});
  edits.push_back({"decrease eta / 10", Scale({c, dec, "eta"}, 0.1), "certificate.decrease.eta"});
  edits.push_back({"decrease theta / 10", Scale({c, dec, "theta"}, 0.1), "certificate.decrease.theta"});
  edits.push_back({"decrease w_bar / 10", Scale({c, dec, "w_bar"}, 0.1), "certificate.decrease.w_bar"});
  edits.push_back({"decrease ultimate_c lowered", Scale({c, dec, "ultimate_c"}, 1 / 1.01), "certificate.decrease.ultimate_c"});
  edits.push_back({"decrease eps lowered", Scale({c, dec, "eps"}, 1 / 1.01), "certificate.decrease.eps"});
  edits.push_back({"decrease radius raised", Scale({c, dec, "radius"}, 1.01), "certificate.decrease.radius"});
  ExpectEveryEditFails(doc, Problem("fuel_cell_certified.yaml"), edits);
}

// The robust certificate (issue 23): every claim now holds for all (Tm, VA, VC) in the spec's box,
// so a claim true at the nominal parameters only must fail too: φ raised to the nominal φ (the
// nominal checks pass it; only the proof over the box refutes it), and δ̄ lowered to just below the
// verifier's bound over the box. The verifier takes the box from the spec, never from the
// document's informational `robust` section, so editing that section changes nothing.
TEST_F(Tamper, EveryFieldOfTheRobustFuelCellIsChecked) {
  const RunResult d = RunStabilis("design " + Problem("fuel_cell_robust.yaml") + " -o " + Path("d"));
  ASSERT_EQ(d.exit_code, 0) << d.out << d.err;
  const json doc = json::parse(Slurp(Path("d/design.json")));
  ASSERT_TRUE(doc["certificate"].contains("robust"));
  const double phi_nominal = doc["certificate"]["robust"]["phi_nominal"].get<double>();
  ASSERT_GT(phi_nominal, doc["certificate"]["phi"].get<double>() * 1.2);
  std::vector<Edit> edits = CertificateEdits();
  edits.push_back({"phi raised to the nominal phi", Set({"certificate", "phi"}, phi_nominal), "certificate.phi"});
  edits.push_back({"phi raised halfway to the nominal phi",
                   Set({"certificate", "phi"}, 0.5 * (phi_nominal + doc["certificate"]["phi"].get<double>())),
                   "certificate.phi"});
  edits.push_back({"delta_bar lowered by 1e-3", Scale({"certificate", "delta_bar"}, 1 - 1e-3), "certificate.delta_bar"});
  // The direct decrease proof over the box (its Jacobian condition for every p, w_bar with
  // f(x*, u*; p) and the disturbances over it). A level or a rate raised is refused too, but only
  // after the verifier's whole sub-box budget (tens of seconds): the nominal twin above holds those.
  ASSERT_TRUE(doc["certificate"].contains("decrease")) << "the robust fuel cell's design has a direct decrease proof";
  const std::string c = "certificate", dec = "decrease";
  edits.push_back({"decrease w_bar / 10", Scale({c, dec, "w_bar"}, 0.1), "certificate.decrease.w_bar"});
  edits.push_back({"decrease eta / 10", Scale({c, dec, "eta"}, 0.1), "certificate.decrease.eta"});
  // The shell over the parameter box (0.53 of c_f): its level raised 1.5x (w_bar still covers it)
  // is not proven by the verifier's own subdivision of (w, p), about a second.
  ASSERT_GT(doc[c][dec]["inner_c"].get<double>(), 0) << "the robust fuel cell's decrease region has a shell";
  edits.push_back({"decrease c raised 1.5x past the shell", Scale({c, dec, "c"}, 1.5), "certificate.decrease.c"});
  ExpectEveryEditFails(doc, Problem("fuel_cell_robust.yaml"), edits);
  // The informational robust section: shrinking the box it reports, or deleting it, leaves the
  // claim what it was (still VERIFIED: the spec's box is what is proven).
  json shrunk = doc;
  for (json& p : shrunk["certificate"]["robust"]["parameters"]) p["lower"] = p["upper"] = p["nominal"];
  int code = -1;
  EXPECT_EQ(Verify(shrunk, Problem("fuel_cell_robust.yaml"), "shrunk.json", &code)["verdict"], "VERIFIED");
  json removed = doc;
  removed["certificate"].erase("robust");
  EXPECT_EQ(Verify(removed, Problem("fuel_cell_robust.yaml"), "removed.json", &code)["verdict"], "VERIFIED");
  // The nominal spec (the same plant without ranges) is a different spec: the design hash says so.
  const json other = Verify(doc, Problem("fuel_cell_certified.yaml"), "other.json", &code);
  EXPECT_EQ(code, 1);
  EXPECT_EQ(other["first_failure_fields"][0], "spec.design_sha256") << other.dump(1);
}

// Irrational A and B (sin, cos of 0.5 rad), a trimmed torque and a bounded input: the verifier
// works on the stored A_C with the mismatch in δ̄, and the trim's free input is checked through
// the residual it leaves.
TEST_F(Tamper, EveryFieldOfATrimmedPendulumIsChecked) {
  const std::string spec = std::string(STABILIS_SOURCE_DIR) + "/tests/cli/specs/pendulum_trim.yaml";
  const RunResult d = RunStabilis("design " + spec + " --psi 1 -o " + Path("d"));
  ASSERT_EQ(d.exit_code, 0) << d.out << d.err;
  const json doc = json::parse(Slurp(Path("d/design.json")));
  std::vector<Edit> edits = CertificateEdits();
  // The pendulum's K came from eigenvalues, so "K changed" is caught by A_C; x* is fixed by the
  // trim, u* is the trim's free value.
  edits.push_back({"x* moved", Set({"operating_point", "x", "0"}, 0.6), "operating_point.x"});
  edits.push_back({"trimmed u* moved", Scale({"operating_point", "u", "0"}, 1.001), "operating_point.u"});
  edits.push_back({"A changed", Scale({"linearization", "A", "1", "0"}, 1.001), "linearization.A"});
  edits.push_back({"uncertainty input lowered", Scale({"uncertainty", "input_norm"}, 0.5), "uncertainty"});
  ExpectEveryEditFails(doc, spec, edits);
}

TEST_F(Tamper, NoRegionMadeCertifiedIsRefuted) {
  ASSERT_EQ(RunStabilis("design " + Problem("fuel_cell.yaml") + " -o " + Path("d")).exit_code, 1);
  json doc = json::parse(Slurp(Path("d/design.json")));
  ASSERT_EQ(doc["certificate"]["status"], "no_region");
  doc["certificate"]["certified"] = true;
  int code = -1;
  const json r = Verify(doc, Problem("fuel_cell.yaml"), "claims.json", &code);
  EXPECT_EQ(code, 1);
  EXPECT_EQ(r["verdict"], "REFUTED") << r.dump(1);
  // Claimed without a status, the zero region itself is refuted.
  doc["certificate"]["status"] = "certified";
  const json s = Verify(doc, Problem("fuel_cell.yaml"), "claims.json", &code);
  EXPECT_EQ(code, 1);
  EXPECT_EQ(s["verdict"], "REFUTED") << s.dump(1);
  const auto fields = s["first_failure_fields"].get<std::vector<std::string>>();
  EXPECT_NE(std::find(fields.begin(), fields.end(), "certificate.region.c"), fields.end()) << s.dump(1);
}

// The sampled certificate (issue 22) of the embedded fuel cell: every number it claims, and the
// period it is for.
TEST_F(Tamper, EveryFieldOfTheSampledFuelCellIsChecked) {
  const std::string spec = std::string(STABILIS_SOURCE_DIR) + "/tests/export/fuel_cell_embedded.yaml";
  const RunResult d = RunStabilis("design " + spec + " -o " + Path("d"));
  ASSERT_EQ(d.exit_code, 0) << d.out << d.err;
  const json doc = json::parse(Slurp(Path("d/design.json")));
  ASSERT_EQ(doc["sampled_certificate"]["status"], "certified") << doc["sampled_certificate"].dump(1);
  const std::string s = "sampled_certificate", r = "region";
  const std::vector<Edit> edits = {
      {"sampled R entry halved", Scale({s, "R", "0", "0"}, 0.5), "sampled_certificate.R"},
      {"sampled lambda_min_R raised", Scale({s, "lambda_min_R"}, 1.001), "sampled_certificate.lambda_min_R"},
      {"sampled lambda_max_R lowered", Scale({s, "lambda_max_R"}, 1 / 1.001), "sampled_certificate.lambda_max_R"},
      {"sampled mu lowered", Scale({s, "mu"}, 1 / 1.001), "sampled_certificate.mu"},
      {"contraction lowered", Scale({s, "contraction"}, 1 / 1.001), "sampled_certificate.contraction"},
      {"log_norm negative", Set({s, "log_norm"}, -1.0), "sampled_certificate.log_norm"},
      {"hold_gain lowered", Scale({s, "hold_gain"}, 1 / 1.01), "sampled_certificate.hold_gain"},
      {"zeta_bar / 10", Scale({s, "zeta_bar"}, 0.1), "sampled_certificate.zeta_bar"},
      {"excursion / 10", Scale({s, "excursion", "0"}, 0.1), "sampled_certificate.excursion"},
      {"sampled c x 10", Scale({s, r, "c"}, 10), "sampled_certificate.region.c"},
      {"sampled radius raised", Scale({s, r, "radius"}, 1.01), "sampled_certificate.region.radius"},
      {"sampled chain reordered", Scale({s, r, "chain", "1"}, 2.0), "sampled_certificate.region.chain"},
      {"a level's excursion / 10", Scale({s, r, "excursions", "1", "0"}, 0.1), "sampled_certificate.region.excursions"},
      {"excursions dropped", Set({s, r, "excursions"}, json::array()), "sampled_certificate.region.excursions"},
      {"sampled attracting_c / 10", Scale({s, r, "attracting_c"}, 0.1), "sampled_certificate.region.attracting_c"},
      {"sampled finite_time / 10", Scale({s, r, "finite_time"}, 0.1), "sampled_certificate.region.finite_time"},
      {"sampled ultimate_c lowered", Scale({s, r, "ultimate_c"}, 1 / 1.01), "sampled_certificate.region.ultimate_c"},
      {"sampled final_box / 2", Scale({s, r, "final_box", "0"}, 0.5), "sampled_certificate.region.final_box"},
      {"sampled period doubled", Scale({s, "sample_period"}, 2.0), "sampled_certificate.sample_period"},
      {"sampled status no_region", Set({s, "status"}, "no_region"), "sampled_certificate.status"},
      {"sampled certified false", Set({s, "certified"}, false), "sampled_certificate.certified"},
  };
  ExpectEveryEditFails(doc, spec, edits);
}

// The homotopy outer loop: A_C comes from the spec's gains, not the document.
TEST_F(Tamper, EveryFieldOfAHomotopyOuterLoopIsChecked) {
  const json doc = json::parse(Slurp(std::string(STABILIS_SOURCE_DIR) + "/reports/mimo_example/design.json"));
  const std::string c = "certificate";
  ExpectEveryEditFails(doc, Problem("mimo_example.yaml"),
                       {
                           {"outer gain", Scale({"controller", "outer_gain", "0"}, 1.01), "controller.outer_gain"},
                           {"integral gain", Set({"controller", "outer_integral_gain"}, 5.0),
                            "controller.outer_integral_gain"},
                           {"relative degree", Set({"controller", "relative_degrees", "0"}, 2),
                            "controller.relative_degrees"},
                           {"alpha", Scale({"controller", "alpha_spec"}, 2.0), "controller.alpha_spec"},
                           {"psi raised", Scale({c, "psi"}, 1.001), "certificate.psi"},
                           {"R entry halved", Scale({c, "R", "0", "0"}, 0.5), "certificate.R"},
                           {"lambda_min_R raised", Scale({c, "lambda_min_R"}, 1.001), "certificate.lambda_min_R"},
                           {"lambda_max_R lowered", Scale({c, "lambda_max_R"}, 1 / 1.001), "certificate.lambda_max_R"},
                           {"mu lowered", Scale({c, "mu"}, 1 / 1.001), "certificate.mu"},
                           {"phi raised", Scale({c, "phi"}, 1.001), "certificate.phi"},
                           {"status", Set({c, "status"}, "no_region"), "certificate.status"},
                           {"spec design hash", Set({"spec", "design_sha256"}, std::string(64, '0')),
                            "spec.design_sha256"},
                           {"older document's spec hash", OlderSpecHashChanged, "spec.sha256"},
                       });
}

}  // namespace
}  // namespace stabilis::testing
