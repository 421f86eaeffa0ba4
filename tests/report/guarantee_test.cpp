// The headline guarantee (report/guarantee.hpp): the certificate's own region, and the direct
// decrease proof's region when that is larger and its ultimate level lies inside the certificate's
// Ω_c — with the entry time into Ω_c added to the certificate's finite time.
#include "stabilis/report/guarantee.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

namespace stabilis::report {
namespace {

model::PlantSpec OneState() {
  model::PlantSpec spec;
  model::Variable x;
  x.name = "x";
  x.unit = "m";
  spec.states = {x};
  return spec;
}

// λ_min(R) = 4: Ω_c = {4e² ≤ 1} is the ball 0.5, and the certificate's own numbers.
certify::Certificate Certified() {
  certify::Certificate c;
  c.certified = true;
  c.lambda_min_R = c.lambda_max_R = 4.0;
  c.region_c = 1.0;
  c.region_radius = 0.5;
  c.stay_radius = 0.5;
  c.finite_time = 3.0;
  c.final_radius = 1e-3;
  c.final_box = Eigen::VectorXd::Constant(1, 1e-3);
  return c;
}

std::string Number(double x) {  // as the headline prints it ({:.4g})
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", x);
  return text;
}

TEST(Guarantee, TheCertificatesOwnRegionWithoutADecreaseRecord) {
  const std::string text = GuaranteeHeadline(Certified(), OneState());
  EXPECT_NE(text.find("from every start with ||x - x*|| <= 0.5 m, the error stays within ||x - x*|| <= 0.5 m; after 3 s"),
            std::string::npos)
      << text;
  EXPECT_EQ(text.find("direct decrease"), std::string::npos) << text;
}

// Ω_d = {4e² ≤ 16} (ball 2) with V̇ ≤ −φ′V + η, η/φ′ = 0.01: from Ω_d, V reaches c = 1 within
// ln((16 − 0.01)/(1 − 0.01))/φ′, then the certificate's 3 s.
TEST(Guarantee, StartsFromTheDecreaseRegionWhenItIsLargerAndAddsItsEntryTime) {
  certify::Certificate c = Certified();
  certify::DecreaseRecord d;
  d.rate = 0.5;
  d.region_c = 16.0;
  d.region_radius = 2.0;
  d.ultimate_c = 0.01;
  c.decrease = d;
  const std::string text = GuaranteeHeadline(c, OneState());
  const double time = 3.0 + std::log((16.0 - 0.01) / (1.0 - 0.01)) / 0.5;
  EXPECT_NE(text.find("from every start with ||x - x*|| <= 2 m, the error stays within ||x - x*|| <= " +
                      Number(std::sqrt(16.0 / 4.0)) + " m; after " + Number(time) + " s"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("Starts beyond the certificate's own ball (||x - x*|| <= 0.5 m) rest on the direct decrease proof."),
            std::string::npos)
      << text;

  // Not when the decrease proof's ultimate level lies outside Ω_c (it would not hand over), nor
  // when its region is the smaller one.
  for (const auto& [region, ultimate] : {std::pair{16.0, 1.5}, std::pair{0.5, 0.01}}) {
    c.decrease->region_c = region;
    c.decrease->ultimate_c = ultimate;
    EXPECT_NE(GuaranteeHeadline(c, OneState()).find("from every start with ||x - x*|| <= 0.5 m"), std::string::npos)
        << region << ", " << ultimate;
  }
}

}  // namespace
}  // namespace stabilis::report
