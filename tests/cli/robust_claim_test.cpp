// A robust claim whose φ over the box is the minimum itself (issue 23): the designer's branch and
// bound (its centred form, second order in the sub-box's width) reaches the minimum of
// λ_min(S′(p), R), attained at a vertex of the box, and claims φ 1e-6 below it. The verifier's
// enclosure of N(p) = S′(p) − φR entry by entry, and its Jacobian-vertex form, are first order:
// they left this claim NOT PROVEN within 4096 sub-boxes however far φ was lowered (5 % tried). Its
// own centred form (robust_checks.cpp, ProveByCentredForm) proves it. Measured on this spec: the
// bound 0.488079, claimed 0.488079 (1e-6 below), VERIFIED; before, not_provable.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "cli/cli_test_util.hpp"

namespace stabilis::testing {
namespace {

using RobustClaim = ScratchDirTest;

TEST_F(RobustClaim, APhiAtTheBoxsVertexMinimumIsVerified) {
  const std::string spec = std::string(STABILIS_SOURCE_DIR) + "/tests/cli/specs/mass_chain_vertex_minimum.yaml";
  const RunResult d = RunStabilis("design " + spec + " -o " + Path("d"));
  ASSERT_EQ(d.exit_code, 0) << d.out << d.err;
  const nlohmann::json c = nlohmann::json::parse(Slurp(Path("d/design.json")))["certificate"];
  ASSERT_TRUE(c["certified"].get<bool>()) << c["message"];
  const double bound = c["robust"]["phi_lower"].get<double>(), phi = c["phi"].get<double>();
  EXPECT_LT(phi, bound);
  EXPECT_GE(phi, bound * (1 - 1e-6) * (1 - 1e-9)) << "claimed further below the bound than the margin";
  const RunResult v = RunStabilis("verify --json " + Path("d/design.json"));
  ASSERT_EQ(v.exit_code, 0) << v.out << v.err;
  EXPECT_EQ(nlohmann::json::parse(v.out)["verdict"], "VERIFIED");
}

}  // namespace
}  // namespace stabilis::testing
