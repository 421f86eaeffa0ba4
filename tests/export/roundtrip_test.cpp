// The three export forms of one design hold the same doubles and drive the same controller:
// the C++ header (compiled in), the runtime JSON (runtime_json loader), the C header (a C99
// program that prints its numbers) and design.json itself. Generated at build time from
// tests/export/fuel_cell_embedded.yaml (tests/CMakeLists.txt).
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "fuel_cell_embedded.hpp"
#include "stabilis/model/sha256.hpp"
#include "stabilis/report/design_json.hpp"
#include "stabilis/runtime_json/load_state_feedback.hpp"

namespace {

namespace gen = stabilis_generated::fuel_cell_embedded;
using Params = gen::Params;

const std::string kDir = STABILIS_EXPORT_DIR;

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void ExpectSameParams(const Params& a, const Params& b) {
  for (int i = 0; i < gen::kInputs; ++i) {
    for (int j = 0; j < gen::kStates; ++j) EXPECT_TRUE(SameBits(a.K[i][j], b.K[i][j])) << i << "," << j;
    EXPECT_TRUE(SameBits(a.u_star[i], b.u_star[i]));
    EXPECT_TRUE(SameBits(a.u_min[i], b.u_min[i]));
    EXPECT_TRUE(SameBits(a.u_max[i], b.u_max[i]));
    EXPECT_TRUE(SameBits(a.rate_limit[i], b.rate_limit[i]));
  }
  for (int j = 0; j < gen::kStates; ++j) EXPECT_TRUE(SameBits(a.x_star[j], b.x_star[j]));
  EXPECT_TRUE(SameBits(a.sample_period, b.sample_period));
}

Params FromJson() {
  Params p{};
  std::string error;
  EXPECT_TRUE(stabilis::runtime_json::LoadStateFeedbackParams(
      nlohmann::json::parse(Slurp(kDir + "/fuel_cell_embedded.json")), &p, &error))
      << error;
  return p;
}

TEST(ExportRoundTrip, HeaderAndJsonHoldTheDesignsDoubles) {
  const Params json = FromJson();
  ExpectSameParams(gen::kParams, json);
  const auto doc = stabilis::report::ReadDesignArtifact(kDir + "/design.json");
  for (int i = 0; i < gen::kInputs; ++i) {
    for (int j = 0; j < gen::kStates; ++j) EXPECT_TRUE(SameBits(gen::kParams.K[i][j], doc.controller.K(i, j)));
    EXPECT_TRUE(SameBits(gen::kParams.u_max[i], doc.LimitsOrNone().u_max(i)));
  }
  // The spec's limits made it through: bounds on u1, u2, none on u3; rate limits on u1, u3.
  EXPECT_EQ(gen::kParams.u_min[0], -500);
  EXPECT_EQ(gen::kParams.u_max[1], 800.5);
  EXPECT_EQ(gen::kParams.u_max[2], stabilis::runtime::kUnlimited);
  EXPECT_EQ(gen::kParams.rate_limit[0], 2.5e6);
  EXPECT_EQ(gen::kParams.rate_limit[1], stabilis::runtime::kUnlimited);
  EXPECT_EQ(gen::kParams.sample_period, 1e-4);
  EXPECT_TRUE(gen::kCertificate.present);
  EXPECT_TRUE(gen::kCertificate.certified);
  ASSERT_TRUE(doc.certificate.has_value());
  EXPECT_TRUE(SameBits(gen::kCertificate.eps, doc.certificate->eps));
  EXPECT_TRUE(SameBits(gen::kCertificate.mu, doc.certificate->mu));
}

TEST(ExportRoundTrip, CHeaderHoldsTheSameDoubles) {
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(STABILIS_EXPORT_C99_DUMP, "r"), pclose);
  ASSERT_TRUE(pipe);
  std::string out;
  std::array<char, 4096> buffer;
  while (fgets(buffer.data(), buffer.size(), pipe.get())) out += buffer.data();
  std::istringstream lines(out);
  std::string line;
  int k_row = 0, period_lines = 0;
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::string name;
    words >> name;
    std::vector<double> values;
    std::string word;
    while (words >> word) values.push_back(std::strtod(word.c_str(), nullptr));
    const Params& p = gen::kParams;
    auto expect = [&](const double* v, int count) {
      ASSERT_EQ(static_cast<int>(values.size()), count) << line;
      for (int i = 0; i < count; ++i) EXPECT_TRUE(SameBits(values[i], v[i])) << line;
    };
    if (name == "K") expect(p.K[k_row++], gen::kStates);
    else if (name == "x_star") expect(p.x_star, gen::kStates);
    else if (name == "u_star") expect(p.u_star, gen::kInputs);
    else if (name == "u_min") expect(p.u_min, gen::kInputs);
    else if (name == "u_max") expect(p.u_max, gen::kInputs);
    else if (name == "rate_limit") expect(p.rate_limit, gen::kInputs);
    else if (name == "sample_period") expect(&p.sample_period, 1);
    else if (name == "certificate") {
      const auto& c = gen::kCertificate;
      const double v[6] = {c.psi, c.mu, c.phi, c.eps, c.region_c, c.region_radius};
      expect(v, 6);
    } else if (name == "certified") {
      EXPECT_EQ(line, "certified 1");
    } else if (name == "names") {
      EXPECT_EQ(line, "names x1 u3");
    } else if (name == "period_ok") {
      // The C header's period test agrees with the C++ runtime's refusal, call by call.
      const double ts = p.sample_period;
      const double elapsed[6] = {ts, ts * (1 + 5e-4), ts * (1 - 5e-4), ts * 1.01, 0.0, ts * 0.5};
      std::string expected = "period_ok";
      for (double e : elapsed) {
        gen::Controller c(gen::kParams);
        double x[gen::kStates] = {}, u[gen::kInputs] = {};
        expected += (c.update(x, u, e) & stabilis::runtime::kFaultWrongPeriod) ? " 0" : " 1";
      }
      EXPECT_EQ(line, expected);
      EXPECT_EQ(line, "period_ok 1 1 1 0 0 0");
      ++period_lines;
    }
  }
  EXPECT_EQ(k_row, gen::kInputs);
  EXPECT_EQ(period_lines, 1);
}

TEST(ExportRoundTrip, BothPathsDriveTheSameCommands) {
  gen::Controller from_header(gen::kParams);
  gen::Controller from_json(FromJson());
  ASSERT_TRUE(from_header.valid());
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> d(-700, 700);  // reaches the u1, u2 bounds
  for (int k = 0; k < 5000; ++k) {
    double x[3] = {d(rng), d(rng), d(rng)};
    if (k % 97 == 0) x[k % 3] = std::numeric_limits<double>::quiet_NaN();
    double a[3], b[3];
    EXPECT_EQ(from_header.update(x, a), from_json.update(x, b));
    for (int i = 0; i < 3; ++i) ASSERT_TRUE(SameBits(a[i], b[i])) << k;
  }
  EXPECT_TRUE(from_header.faults() & stabilis::runtime::kFaultSaturated);
  EXPECT_TRUE(from_header.faults() & stabilis::runtime::kFaultRateLimited);
}

TEST(ExportRoundTrip, BannersNameTheDesignAndTheCommand) {
  const std::string hash = stabilis::model::Sha256Hex(Slurp(kDir + "/design.json"));
  for (const char* file : {"/fuel_cell_embedded.h", "/fuel_cell_embedded.hpp"}) {
    const std::string text = Slurp(kDir + file);
    EXPECT_NE(text.find("GENERATED by stabilis"), std::string::npos) << file;
    EXPECT_NE(text.find("sha256 " + hash), std::string::npos) << file;
    EXPECT_NE(text.find("stabilis export"), std::string::npos) << file;
    EXPECT_NE(text.find("interval_proof"), std::string::npos) << file;
    EXPECT_EQ(text.find("malloc"), std::string::npos) << file;
  }
  const auto json = nlohmann::json::parse(Slurp(kDir + "/fuel_cell_embedded.json"));
  EXPECT_EQ(json["design_sha256"], hash);
}

TEST(ExportRoundTrip, LoaderRejectsWrongShapesWithAMessage) {
  auto doc = nlohmann::json::parse(Slurp(kDir + "/fuel_cell_embedded.json"));
  stabilis::runtime::StateFeedbackParams<2, 3> wrong{};
  std::string error;
  EXPECT_FALSE(stabilis::runtime_json::LoadStateFeedbackParams(doc, &wrong, &error));
  EXPECT_NE(error.find("K[0]"), std::string::npos) << error;
  doc["u_min"][0] = "nan";
  Params p{};
  EXPECT_FALSE(stabilis::runtime_json::LoadStateFeedbackParams(doc, &p, &error));
  EXPECT_NE(error.find("u_min[0]"), std::string::npos) << error;
}

}  // namespace
