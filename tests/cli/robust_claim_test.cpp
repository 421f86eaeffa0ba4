// A robust claim whose φ over the box is the minimum itself (issue 23): the designer's branch and
// bound is sharp enough to reach the minimum of λ_min(S′(p), R), attained at a vertex of the box,
// and a claim there is unprovable for the verifier (N(p) = S′(p) − φR is singular at the vertex).
// The designer then steps the claimed φ down (1e-6, 1e-3, 1e-2, 5e-2 below its bound) until the
// verifier proves it. Measured on this spec: the bound 0.48764, claimed 0.48320 (1 % below),
// VERIFIED; before the ladder (at most 1e-3 below), not_provable.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "cli/cli_test_util.hpp"

namespace stabilis::testing {
namespace {

using RobustClaim = ScratchDirTest;

TEST_F(RobustClaim, APhiAtTheBoxsMinimumIsClaimedBelowItAndVerified) {
  const std::string spec = std::string(STABILIS_SOURCE_DIR) + "/tests/cli/specs/mass_chain_vertex_minimum.yaml";
  const RunResult d = RunStabilis("design " + spec + " -o " + Path("d"));
  ASSERT_EQ(d.exit_code, 0) << d.out << d.err;
  const nlohmann::json c = nlohmann::json::parse(Slurp(Path("d/design.json")))["certificate"];
  ASSERT_TRUE(c["certified"].get<bool>()) << c["message"];
  const double bound = c["robust"]["phi_lower"].get<double>(), phi = c["phi"].get<double>();
  EXPECT_LT(phi, bound * (1 - 1e-3)) << "claimed at the second step or above";
  EXPECT_GE(phi, bound * (1 - 5e-2) * (1 - 1e-9)) << "below the ladder's last step";
  const RunResult v = RunStabilis("verify --json " + Path("d/design.json"));
  ASSERT_EQ(v.exit_code, 0) << v.out << v.err;
  EXPECT_EQ(nlohmann::json::parse(v.out)["verdict"], "VERIFIED");
}

}  // namespace
}  // namespace stabilis::testing
