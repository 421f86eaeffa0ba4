// The independent verifier on specs whose parameters carry ranges (verify_design.hpp, "robust"):
// the linear part proven over the box P by subdivision and refuted at a vertex, the remainder
// bound over P (the offset f(z*; p) of a point that is an equilibrium at the nominal p only
// included), and specs without ranges unchanged. References are computed with GiNaC's exact
// substitution, diff and evalf (the design path's tools) and Eigen's eigensolvers in double,
// independent of the verifier's own arithmetic.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "stabilis/certify/decrease_region.hpp"
#include "stabilis/certify/verify_design.hpp"
#include "stabilis/certify/verify_internal/ball.hpp"
#include "stabilis/certify/verify_internal/design_checks.hpp"
#include "stabilis/certify/verify_internal/expression_tree.hpp"
#include "stabilis/certify/verify_internal/remainder_prover.hpp"
#include "stabilis/model/spec.hpp"

namespace stabilis::certify::verify {
namespace {

// Two states, one input; a and b uncertain, g derived from b and entering B. f(0, 0; p) = 0 for
// every p. A_C(p) is affine in (a, b), so min over P of λ_min(N(p), R) is attained at a vertex
// (λ_min is concave along each coordinate line).
// `a_factor` multiplies a in A (e.g. "*exp(1/10)": A is then not rational).
// `x2_extra` is added to ẋ2 (e.g. " + a*x2/2": a then moves two entries of A together).
std::string RobustPairSpec(const std::string& a_range, const std::string& b_range,
                           const std::string& uncertainty = "", const std::string& a_factor = "",
                           const std::string& x2_extra = "") {
  return "stabilis: 1\n"
         "name: robust_pair\n"
         "parameters:\n"
         "  a: " + a_range + "\n"
         "  b: " + b_range + "\n"
         "  g: 2*b - 1/2\n"
         "states: [x1, x2]\n"
         "inputs: [u]\n"
         "dynamics:\n"
         "  x1: x2 - a" + a_factor + "*x1 + x1*x2/10\n"
         "  x2: -x1 + g*u - x2^2/5" + x2_extra + "\n"
         "operating_point:\n"
         "  states: [0, 0]\n"
         "  inputs: [0]\n" +
         uncertainty;
}
const char* kRangedA = "{value: 1, range: [0.6, 1.4]}";
const char* kRangedB = "{value: 1, range: [0.7, 1.3]}";

// One state; the operating point x = 0, u = 0 is an equilibrium only at b = 1.
const char* kOffsetSpec = R"(stabilis: 1
name: robust_offset
parameters:
  b: {value: 1, range: [0.8, 1.2]}
states: [x]
inputs: [u]
dynamics:
  x: b - 1 - x + u + x^2/10
operating_point:
  states: [0]
  inputs: [0]
)";

double RobustEval(const GiNaC::ex& e) { return GiNaC::ex_to<GiNaC::numeric>(GiNaC::evalf(e)).to_double(); }

// f's Jacobian [A B] at (x, u) and p (uncertain parameters' values by name; the others nominal),
// by GiNaC's diff, in double.
Eigen::MatrixXd RobustJacobian(const model::PlantSpec& spec, const std::map<std::string, double>& p) {
  GiNaC::exmap at;
  for (const auto& parameter : spec.parameters) {
    if (parameter.derived) continue;
    at[parameter.symbol] = p.count(parameter.name) ? GiNaC::ex(p.at(parameter.name)) : parameter.value;
  }
  for (const auto& parameter : spec.parameters) {  // derived ones from the base values above
    if (parameter.derived) at[parameter.symbol] = parameter.definition.subs(at);
  }
  std::vector<GiNaC::symbol> z;
  for (const auto& s : spec.states) z.push_back(s.symbol);
  for (const auto& s : spec.inputs) z.push_back(s.symbol);
  GiNaC::exmap origin;
  for (const auto& s : z) origin[s] = 0;
  Eigen::MatrixXd J(spec.n(), spec.n() + spec.m());
  for (int i = 0; i < spec.n(); ++i) {
    const GiNaC::ex fi = spec.dynamics[static_cast<std::size_t>(i)].subs(at).subs(at);
    for (std::size_t k = 0; k < z.size(); ++k) J(i, static_cast<Eigen::Index>(k)) = RobustEval(fi.diff(z[k]).subs(origin));
  }
  return J;
}

Eigen::MatrixXd RobustClosedLoop(const model::PlantSpec& spec, const std::map<std::string, double>& p,
                                 const Eigen::MatrixXd& K) {
  const Eigen::MatrixXd J = RobustJacobian(spec, p);
  return J.leftCols(spec.n()) - J.rightCols(spec.m()) * K;
}

// λ_min(N0, R) with N0 = −(A_CᵀR + RA_C + ψR): the largest φ at which N(p) ⪰ 0.
double RobustPhiAt(const Eigen::MatrixXd& A_C, const Eigen::MatrixXd& R, double psi) {
  const Eigen::MatrixXd N0 = -(A_C.transpose() * R + R * A_C + psi * R);
  return Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd>(N0, R, Eigen::EigenvaluesOnly).eigenvalues()(0);
}

// X ⊗ Y.
Eigen::MatrixXd RobustKron(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y) {
  Eigen::MatrixXd out(X.rows() * Y.rows(), X.cols() * Y.cols());
  for (Eigen::Index i = 0; i < X.rows(); ++i)
    for (Eigen::Index j = 0; j < X.cols(); ++j) out.block(i * Y.rows(), j * Y.cols(), Y.rows(), Y.cols()) = X(i, j) * Y;
  return out;
}

// R of A_CᵀR + RA_C + ψR = −I: vec(A_CᵀR + RA_C) = (I ⊗ A_Cᵀ + A_Cᵀ ⊗ I) vec R (column-major vec).
// Exactly symmetric.
Eigen::MatrixXd RobustLyapunov(const Eigen::MatrixXd& A_C, double psi) {
  const Eigen::Index n = A_C.rows();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd L = RobustKron(I, A_C.transpose()) + RobustKron(A_C.transpose(), I) +
                            psi * Eigen::MatrixXd::Identity(n * n, n * n);
  const Eigen::VectorXd rhs = -Eigen::Map<const Eigen::VectorXd>(I.data(), n * n);
  const Eigen::VectorXd v = L.fullPivLu().solve(rhs);
  const Eigen::MatrixXd R = Eigen::Map<const Eigen::MatrixXd>(v.data(), n, n);
  return (0.5 * (R + R.transpose())).eval();
}

// The vertices of the box of the named ranges.
std::vector<std::map<std::string, double>> RobustVertices(const std::vector<std::pair<std::string, std::pair<double, double>>>& box) {
  std::vector<std::map<std::string, double>> out;
  for (unsigned v = 0; v < (1u << box.size()); ++v) {
    std::map<std::string, double> p;
    for (std::size_t k = 0; k < box.size(); ++k) p[box[k].first] = ((v >> k) & 1u) ? box[k].second.second : box[k].second.first;
    out.push_back(p);
  }
  return out;
}

double RobustUp(double x) { return x * (1 + 1e-9) + 1e-300; }

// A complete continuous claim for `spec` at x* = 0, u* = 0 with gains K, shift ψ, the nominal R
// (S = I), the given φ, and the region at the largest level c = c0 / 2^k (k ≥ 0) for which the
// verifier's own δ̄(c) gives η < φ c; δ̄ is `delta_bar_override` when given (then the numbers
// derived from it follow it).
DesignClaim RobustClaimFor(const model::PlantSpec& spec, const Eigen::MatrixXd& K, double psi, double phi,
                           double c0, std::optional<double> delta_bar_override = std::nullopt) {
  const int n = spec.n(), m = spec.m();
  DesignClaim claim;
  claim.source = "robust.json";
  claim.spec_sha256 = spec.hash;
  claim.spec_design_sha256 = spec.design_hash;
  for (const auto& s : spec.states) claim.states.push_back(s.name);
  for (const auto& s : spec.inputs) claim.inputs.push_back(s.name);
  claim.x_star = Eigen::VectorXd::Zero(n);
  claim.u_star = Eigen::VectorXd::Zero(m);
  const Eigen::MatrixXd J = RobustJacobian(spec, {});
  claim.A = J.leftCols(n);
  claim.B = J.rightCols(m);
  claim.K = K;
  claim.A_C = claim.A - claim.B * K;
  claim.structure = "full";
  claim.mode = "gains";
  claim.mask.assign(static_cast<std::size_t>(m), std::vector<bool>(static_cast<std::size_t>(n), true));
  claim.has_uncertainty = true;
  claim.input_norm = spec.uncertainty.input_norm;
  claim.state_norm = spec.uncertainty.state_norm;
  claim.input = spec.uncertainty.input_components;
  claim.state = spec.uncertainty.state_components;

  ClaimedCertificate c;
  c.status = "certified";
  c.certified = true;
  c.psi = psi;
  c.R = RobustLyapunov(claim.A_C, psi);
  const Eigen::VectorXd lambda = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(c.R).eigenvalues();
  c.lambda_min_R = lambda(0) * 0.999;
  c.lambda_max_R = lambda(n - 1) * 1.001;
  c.mu = RobustUp(c.lambda_max_R / c.lambda_min_R);
  c.phi = phi;
  c.bound = "interval_proof";
  const DeltaBoundFunction delta = IndependentRemainderBound(spec, claim.x_star, claim.u_star, K, claim.A_C)(c.R, c.lambda_min_R);
  double level = c0;
  for (int k = 0; k < 40; ++k, level /= 2) {
    const DeltaBound d = delta(level);
    c.delta_bar = delta_bar_override.value_or(RobustUp(d.value));
    c.eta = RobustUp(c.lambda_max_R * c.delta_bar * c.delta_bar / psi);
    if (c.eta < 0.9 * phi * level) break;
  }
  c.c = level;
  c.eps = RobustUp(c.eta / (c.lambda_min_R * phi));
  c.radius = std::sqrt(level / c.lambda_max_R) * (1 - 1e-9);
  c.ultimate_c = RobustUp(c.eta / phi);
  c.attracting_c = level;
  claim.certificate = c;
  return claim;
}

const CheckResult* RobustFind(const DesignVerification& v, const std::string& name) {
  for (const CheckResult& check : v.report.checks) {
    if (check.name == name) return &check;
  }
  return nullptr;
}

struct RobustPair {
  Eigen::MatrixXd K = (Eigen::MatrixXd(1, 2) << 1, 2).finished();
  double psi = 0.5;
};

// The largest φ for which N(p) ⪰ 0 at every vertex of the box, in double.
double RobustPhiStar(const model::PlantSpec& spec, const Eigen::MatrixXd& K, const Eigen::MatrixXd& R, double psi,
                     const std::vector<std::pair<std::string, std::pair<double, double>>>& box) {
  double phi = std::numeric_limits<double>::infinity();
  for (const auto& p : RobustVertices(box)) phi = std::min(phi, RobustPhiAt(RobustClosedLoop(spec, p, K), R, psi));
  return phi;
}

TEST(RobustVerify, ACorrectRobustClaimIsVerifiedByTheJacobianVerticesOnOneBox) {
  const model::PlantSpec spec = model::ParsePlantSpec(RobustPairSpec(kRangedA, kRangedB), "pair.yaml");
  const RobustPair pair;
  const DesignClaim probe = RobustClaimFor(spec, pair.K, pair.psi, 0.1, 0.05);
  const double phi_star = RobustPhiStar(spec, pair.K, probe.certificate->R, pair.psi,
                                        {{"a", {0.6, 1.4}}, {"b", {0.7, 1.3}}});
  ASSERT_GT(phi_star, 0) << "the nominal R must certify the whole box for this test";
  // Each uncertain parameter moves one entry of [A B], so the box of the entries is exactly the
  // image of P and its vertices are P's: even a claim 1e-4 below the vertex minimum is proven on
  // the whole box at once, within a budget of one sub-box.
  for (double fraction : {0.9, 1 - 1e-4}) {
    const DesignClaim claim = RobustClaimFor(spec, pair.K, pair.psi, fraction * phi_star, 0.05);
    VerifyOptions one_box;
    one_box.robust_max_boxes = 1;
    const DesignVerification v = VerifyDesign(spec, claim, one_box);
    EXPECT_TRUE(v.report.verified()) << fraction << "\n" << v.report.FullReport();
    ASSERT_TRUE(v.robust_boxes.has_value());
    EXPECT_EQ(*v.robust_boxes, 1);
    const CheckResult* robust = RobustFind(v, "robust linear part");
    ASSERT_NE(robust, nullptr);
    EXPECT_EQ(robust->stage, Stage::kLinear);
    EXPECT_NE(robust->detail.find("a in [0.6, 1.4], b in [0.7, 1.3]"), std::string::npos) << robust->detail;
    EXPECT_NE(robust->detail.find("proven on 1 sub-boxes"), std::string::npos) << robust->detail;
  }
}

TEST(RobustVerify, EntriesThatMoveTogetherAreProvenOnOneBoxByTheCentredForm) {
  // a moves A(1,1) and A(2,2) together: the box of the entries (which forgets that) holds closed
  // loops no p gives. N is affine in (a, b), so the centred form's deviation is 0 and its vertex
  // test is exact: a claim 1e-4 below the vertex minimum is proven on the whole box at once.
  const model::PlantSpec spec =
      model::ParsePlantSpec(RobustPairSpec(kRangedA, kRangedB, "", "", " + a*x2/2"), "pair.yaml");
  const RobustPair pair;
  const DesignClaim probe = RobustClaimFor(spec, pair.K, pair.psi, 0.1, 0.05);
  const double phi_star = RobustPhiStar(spec, pair.K, probe.certificate->R, pair.psi,
                                        {{"a", {0.6, 1.4}}, {"b", {0.7, 1.3}}});
  ASSERT_GT(phi_star, 0);
  const DesignClaim tight = RobustClaimFor(spec, pair.K, pair.psi, (1 - 1e-4) * phi_star, 0.05);
  VerifyOptions one_box;
  one_box.robust_max_boxes = 1;
  const DesignVerification v = VerifyDesign(spec, tight, one_box);
  EXPECT_TRUE(v.report.verified()) << v.report.FullReport();
  EXPECT_EQ(v.robust_boxes, 1);
}

TEST(RobustVerify, ANonlinearDependenceNeedsTheSubdivisionAndRunsOutOfASmallBudget) {
  // a moves A(1,1) as -a^3 and A(2,2) as +a/10, in opposite senses: the box of the entries holds
  // the corner (-0.6^3, 0.14), least stable, which no a gives, and the centred form's deviation is
  // second order in the box's width, not 0, so a claim 1e-3 below the smallest λ_min(S'(p), R)
  // found on a 41 x 41 grid needs sub-boxes. (With -a^3 alone the entry's range is exact,
  // [-1.4^3, -0.6^3], and its vertex test proves the claim on one box.)
  const model::PlantSpec spec =
      model::ParsePlantSpec(RobustPairSpec(kRangedA, kRangedB, "", "^3", " + a*x2/10"), "pair.yaml");
  const RobustPair pair;
  const DesignClaim probe = RobustClaimFor(spec, pair.K, pair.psi, 0.1, 0.05);
  double phi_grid = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= 40; ++i) {
    for (int j = 0; j <= 40; ++j) {
      const std::map<std::string, double> p = {{"a", 0.6 + 0.8 * i / 40.0}, {"b", 0.7 + 0.6 * j / 40.0}};
      phi_grid = std::min(phi_grid, RobustPhiAt(RobustClosedLoop(spec, p, pair.K), probe.certificate->R, pair.psi));
    }
  }
  ASSERT_GT(phi_grid, 0);
  const DesignClaim tight = RobustClaimFor(spec, pair.K, pair.psi, (1 - 1e-3) * phi_grid, 0.05);
  const DesignVerification v = VerifyDesign(spec, tight);
  EXPECT_TRUE(v.report.verified()) << v.report.FullReport();
  ASSERT_TRUE(v.robust_boxes.has_value());
  EXPECT_GT(*v.robust_boxes, 1);
  ::testing::Test::RecordProperty("robust_boxes_at_1e-3", *v.robust_boxes);
  VerifyOptions small;
  small.robust_max_boxes = 1;
  const DesignVerification w = VerifyDesign(spec, tight, small);
  EXPECT_EQ(w.report.verdict, VerificationReport::Verdict::kNotProven) << w.report.FullReport();
  EXPECT_EQ(w.robust_boxes, 1);
  EXPECT_EQ(RobustFind(w, "robust linear part")->outcome, Outcome::kUnproven);
  EXPECT_NE(RobustFind(w, "robust linear part")->detail.find("not proven within robust_max_boxes = 1"), std::string::npos);
}

TEST(RobustVerify, APhiAboveAVertexValueIsRefutedAtThatVertex) {
  const model::PlantSpec spec = model::ParsePlantSpec(RobustPairSpec(kRangedA, kRangedB), "pair.yaml");
  const RobustPair pair;
  const DesignClaim probe = RobustClaimFor(spec, pair.K, pair.psi, 0.1, 0.05);
  const Eigen::MatrixXd& R = probe.certificate->R;
  const double phi_star = RobustPhiStar(spec, pair.K, R, pair.psi, {{"a", {0.6, 1.4}}, {"b", {0.7, 1.3}}});
  const double phi_nominal = RobustPhiAt(probe.A_C, R, pair.psi);
  const double phi = 1.05 * phi_star;
  ASSERT_LT(phi, 0.999 * phi_nominal) << "the nominal checks must pass for this test";
  const DesignVerification v = VerifyDesign(spec, RobustClaimFor(spec, pair.K, pair.psi, phi, 0.05));
  EXPECT_EQ(v.report.verdict, VerificationReport::Verdict::kRefuted) << v.report.FullReport();
  EXPECT_EQ(v.report.first_failure_stage, Stage::kLinear);
  const CheckResult* robust = RobustFind(v, "robust linear part");
  ASSERT_NE(robust, nullptr);
  EXPECT_EQ(robust->outcome, Outcome::kDisproven);
  EXPECT_NE(robust->detail.find("exact LDL"), std::string::npos) << robust->detail;  // rational data
  // The named vertex is one where N(p) ⪰ 0 fails in double too.
  bool named_a_failing_vertex = false;
  for (const auto& p : RobustVertices({{"a", {0.6, 1.4}}, {"b", {0.7, 1.3}}})) {
    std::ostringstream a, b;
    a << "a = " << p.at("a") << " (";
    b << "b = " << p.at("b") << " (";
    if (robust->detail.find("vertex " + a.str()) != std::string::npos && robust->detail.find(b.str()) != std::string::npos) {
      named_a_failing_vertex = RobustPhiAt(RobustClosedLoop(spec, p, pair.K), R, pair.psi) < phi;
    }
  }
  EXPECT_TRUE(named_a_failing_vertex) << robust->detail;
}

TEST(RobustVerify, NonRationalDataAreProvenAndRefutedInBallArithmetic) {
  // A(p) holds a·e^(1/10): no exact rational N(p) at any vertex, so a disproof there is Rump's
  // witness on the point enclosure, and the proof over the sub-boxes is unchanged.
  const model::PlantSpec spec =
      model::ParsePlantSpec(RobustPairSpec(kRangedA, kRangedB, "", "*exp(1/10)"), "pair.yaml");
  const RobustPair pair;
  const DesignClaim probe = RobustClaimFor(spec, pair.K, pair.psi, 0.1, 0.05);
  const Eigen::MatrixXd& R = probe.certificate->R;
  const double phi_star = RobustPhiStar(spec, pair.K, R, pair.psi, {{"a", {0.6, 1.4}}, {"b", {0.7, 1.3}}});
  ASSERT_GT(phi_star, 0);
  const DesignVerification good = VerifyDesign(spec, RobustClaimFor(spec, pair.K, pair.psi, 0.9 * phi_star, 0.05));
  EXPECT_TRUE(good.report.verified()) << good.report.FullReport();
  EXPECT_FALSE(good.exact_data);
  const DesignVerification bad = VerifyDesign(spec, RobustClaimFor(spec, pair.K, pair.psi, 1.05 * phi_star, 0.05));
  EXPECT_EQ(bad.report.verdict, VerificationReport::Verdict::kRefuted) << bad.report.FullReport();
  const CheckResult* robust = RobustFind(bad, "robust linear part");
  ASSERT_NE(robust, nullptr);
  EXPECT_EQ(robust->outcome, Outcome::kDisproven) << robust->detail;
  EXPECT_NE(robust->detail.find("fails at the vertex a = "), std::string::npos) << robust->detail;
  EXPECT_EQ(robust->detail.find("exact LDL"), std::string::npos) << robust->detail;
}

TEST(RobustVerify, TheHoldsRemainderCoversEveryPlantOfTheBox) {
  // The sampled certificate keeps the nominal Φ; ζ = f(z; p) − A e − B v must then carry each
  // plant's departure from A, B. At the vertex a = 1.4, b = 1.3 (g = 2.1 against 1.5) that departure
  // is first order in e: on a small level it dwarfs the nominal ζ̄ (second order), and the
  // verifier's ζ̄ over the box must still hold it.
  const RobustPair pair;
  const model::PlantSpec ranged = model::ParsePlantSpec(RobustPairSpec(kRangedA, kRangedB), "pair.yaml");
  const model::PlantSpec nominal = model::ParsePlantSpec(RobustPairSpec("1", "1"), "pair.yaml");
  const Eigen::VectorXd x_star = Eigen::VectorXd::Zero(2), u_star = Eigen::VectorXd::Zero(1);
  const Eigen::MatrixXd A = (Eigen::MatrixXd(2, 2) << -1, 1, -1, 0).finished();
  const Eigen::MatrixXd B = (Eigen::MatrixXd(2, 1) << 0, 1.5).finished();
  const Eigen::MatrixXd A_C = A - B * pair.K;
  const Eigen::MatrixXd R = Eigen::MatrixXd::Identity(2, 2);
  const double Ts = 0.01, c = 1e-4;
  const std::vector<double> r{0.005, 0.005};  // Ts sup|f| over the hold's box is below 5e-4
  const auto zeta = [&](const model::PlantSpec& spec) {
    return IndependentHoldBound(spec, x_star, u_star, pair.K, A_C, Ts)(R, 1.0)(c, r);
  };
  const auto [zeta_ranged, ranged_encloses] = zeta(ranged);
  const auto [zeta_nominal, nominal_encloses] = zeta(nominal);
  ASSERT_TRUE(ranged_encloses && nominal_encloses);
  // ‖ζ‖ at points of Ω_c (e = √c (cos t, sin t)), v = −K e, for the box's vertices.
  double largest = 0;
  for (double a : {0.6, 1.4})
    for (double b : {0.7, 1.3})
      for (int k = 0; k < 64; ++k) {
        const double t = 2 * M_PI * k / 64;
        const Eigen::Vector2d e(std::sqrt(c) * std::cos(t), std::sqrt(c) * std::sin(t));
        const double v = -(pair.K * e)(0), g = 2 * b - 0.5;
        const Eigen::Vector2d f(e(1) - a * e(0) + e(0) * e(1) / 10, -e(0) + g * v - e(1) * e(1) / 5);
        const Eigen::Vector2d z = f - A * e - B * Eigen::VectorXd::Constant(1, v);
        largest = std::max(largest, z.norm());
      }
  EXPECT_GT(largest, 10 * zeta_nominal);  // the nominal bound would not hold the box's plants
  EXPECT_GE(zeta_ranged, largest);
}

TEST(RobustVerify, TheDerivedParameterFollowsItsUncertainBase) {
  // Only b is uncertain, and it enters the plant only through g = 2b − 1/2 in B: a verifier that
  // froze g at its nominal value would see one A_C for the whole box and accept a φ that fails at
  // b's ends.
  const model::PlantSpec spec = model::ParsePlantSpec(RobustPairSpec("1", kRangedB), "pair.yaml");
  const RobustPair pair;
  const DesignClaim probe = RobustClaimFor(spec, pair.K, pair.psi, 0.1, 0.05);
  const Eigen::MatrixXd& R = probe.certificate->R;
  const double phi_star = RobustPhiStar(spec, pair.K, R, pair.psi, {{"b", {0.7, 1.3}}});
  const double phi_nominal = RobustPhiAt(probe.A_C, R, pair.psi);
  ASSERT_LT(phi_star, 0.9 * phi_nominal);
  const double phi = 0.5 * (phi_star + phi_nominal);
  const DesignVerification v = VerifyDesign(spec, RobustClaimFor(spec, pair.K, pair.psi, phi, 0.05));
  EXPECT_EQ(v.report.verdict, VerificationReport::Verdict::kRefuted) << v.report.FullReport();
  const CheckResult* robust = RobustFind(v, "robust linear part");
  ASSERT_NE(robust, nullptr);
  EXPECT_EQ(robust->outcome, Outcome::kDisproven);
  EXPECT_NE(robust->detail.find("vertex b = "), std::string::npos) << robust->detail;
}

TEST(RobustVerify, TheSameClaimAgainstAWiderRangeIsNotVerified) {
  const model::PlantSpec narrow = model::ParsePlantSpec(RobustPairSpec(kRangedA, kRangedB), "pair.yaml");
  const model::PlantSpec wide =
      model::ParsePlantSpec(RobustPairSpec("{value: 1, range: [0.05, 1.4]}", kRangedB), "pair.yaml");
  const RobustPair pair;
  const DesignClaim probe = RobustClaimFor(narrow, pair.K, pair.psi, 0.1, 0.05);
  const Eigen::MatrixXd& R = probe.certificate->R;
  const double phi_star = RobustPhiStar(narrow, pair.K, R, pair.psi, {{"a", {0.6, 1.4}}, {"b", {0.7, 1.3}}});
  const double phi = 0.9 * phi_star;
  ASSERT_LT(RobustPhiStar(wide, pair.K, R, pair.psi, {{"a", {0.05, 1.4}}, {"b", {0.7, 1.3}}}), phi);
  DesignClaim claim = RobustClaimFor(narrow, pair.K, pair.psi, phi, 0.05);
  ASSERT_TRUE(VerifyDesign(narrow, claim).report.verified());
  // The document names the wider spec (its hashes): only the box differs, and the verifier takes
  // the box from the spec.
  claim.spec_sha256 = wide.hash;
  claim.spec_design_sha256 = wide.design_hash;
  const DesignVerification v = VerifyDesign(wide, claim);
  EXPECT_FALSE(v.report.verified());
  EXPECT_EQ(v.report.first_failure_stage, Stage::kLinear) << v.report.FullReport();
  EXPECT_NE(v.report.first_failure.find("robust linear part"), std::string::npos) << v.report.first_failure;
  EXPECT_NE(v.report.first_failure.find("a in [0.05, 1.4]"), std::string::npos) << v.report.first_failure;
}

TEST(RobustVerify, AnOffsetAwayFromTheNominalParameterEntersDeltaBar) {
  const model::PlantSpec spec = model::ParsePlantSpec(kOffsetSpec, "offset.yaml");
  const Eigen::MatrixXd K = (Eigen::MatrixXd(1, 1) << 4).finished();
  const double psi = 1.0, phi = 8.0;  // A_C = −5 for every b: N = (9 − φ) R
  const DesignClaim claim = RobustClaimFor(spec, K, psi, phi, 0.2);
  const ClaimedCertificate& c = *claim.certificate;
  // sup over b ∈ [0.8, 1.2] of |f(0, 0; b)| = |b − 1| is 0.2 (at the nominal b it is 0).
  const DeltaBoundFunction bound = IndependentRemainderBound(spec, claim.x_star, claim.u_star, K, claim.A_C)(c.R, c.lambda_min_R);
  const DeltaBound at_c = bound(c.c);
  ASSERT_TRUE(at_c.bounded);
  EXPECT_GE(at_c.value, 0.2);
  EXPECT_GE(bound(0.0).value, 0.2);
  EXPECT_LE(bound(0.0).value, 0.2 * (1 + 1e-8));  // a tight offset (Arb radii carry 30 bits): no e, no disturbances
  EXPECT_NE(at_c.detail.find("D = 0"), std::string::npos) << at_c.detail;
  const DesignVerification v = VerifyDesign(spec, claim);
  EXPECT_TRUE(v.report.verified()) << v.report.FullReport();
  EXPECT_GE(v.residual_norm, 0.2);
  ASSERT_TRUE(v.delta_bar_proven.has_value());
  EXPECT_GE(*v.delta_bar_proven, 0.2);
  EXPECT_EQ(v.robust_boxes, 1);  // A_C does not depend on b: one box suffices

  // δ̄ below the offset (η and the rest consistent with it) on a level so small that the second
  // order term is negligible (|x| <= 0.095, x^2/10 < 1e-3): at the nominal b it would hold, over
  // the box it does not, and it is not verified.
  const DesignClaim low = RobustClaimFor(spec, K, psi, phi, 0.001, 0.15);
  ASSERT_EQ(low.certificate->c, 0.001);
  const DesignVerification w = VerifyDesign(spec, low);
  EXPECT_EQ(w.report.verdict, VerificationReport::Verdict::kNotProven) << w.report.FullReport();
  const CheckResult* covered = RobustFind(w, "delta_bar covers |f(x*, u*)|");
  ASSERT_NE(covered, nullptr);
  EXPECT_EQ(covered->outcome, Outcome::kUnproven) << covered->detail;
  EXPECT_NE(covered->detail.find("parameter box"), std::string::npos) << covered->detail;
  EXPECT_EQ(RobustFind(w, "delta_bar >= sup |delta| over Omega_c")->outcome, Outcome::kUnproven);
  // The same claim for the spec without the range is verified: the range alone makes the difference.
  std::string text = kOffsetSpec;
  text.replace(text.find("{value: 1, range: [0.8, 1.2]}"), std::string("{value: 1, range: [0.8, 1.2]}").size(), "1");
  const model::PlantSpec nominal = model::ParsePlantSpec(text, "offset.yaml");
  DesignClaim same = low;
  same.spec_sha256 = nominal.hash;
  same.spec_design_sha256 = nominal.design_hash;
  EXPECT_TRUE(VerifyDesign(nominal, same).report.verified());
}

TEST(RobustVerify, TheBoundCoversDeltaAtRandomPointsOfTheBoundaryAndTheBox) {
  const model::PlantSpec spec = model::ParsePlantSpec(
      RobustPairSpec(kRangedA, kRangedB, "uncertainty:\n  input: 0.05\n  state: 0.02\n"), "pair.yaml");
  const RobustPair pair;
  const DesignClaim claim = RobustClaimFor(spec, pair.K, pair.psi, 0.1, 0.05);
  const Eigen::MatrixXd& R = claim.certificate->R;
  const double r_lo = claim.certificate->lambda_min_R;
  const DeltaBoundFunction bound = IndependentRemainderBound(spec, claim.x_star, claim.u_star, pair.K, claim.A_C)(R, r_lo);
  // The nominal prover of the same spec without ranges, for comparison.
  const model::PlantSpec nominal_spec = model::ParsePlantSpec(
      RobustPairSpec("1", "1", "uncertainty:\n  input: 0.05\n  state: 0.02\n"), "pair.yaml");
  const DeltaBoundFunction nominal =
      IndependentRemainderBound(nominal_spec, claim.x_star, claim.u_star, pair.K, claim.A_C)(R, r_lo);

  GiNaC::symbol a_value("a_value"), b_value("b_value");
  const Eigen::MatrixXd U = Eigen::LLT<Eigen::MatrixXd>(R).matrixU();
  std::mt19937_64 rng(20261224);
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  bool exceeds_nominal = false;  // some sampled |delta| lies above the nominal bound
  for (double c : {0.01, 0.05, 0.2}) {
    const DeltaBound d = bound(c);
    ASSERT_TRUE(d.bounded) << d.detail;
    EXPECT_GE(d.value, nominal(c).value);
    double largest = 0;
    for (int sample = 0; sample < 400; ++sample) {
      const std::map<std::string, double> p = {{"a", 0.6 + 0.8 * unit(rng)}, {"b", 0.7 + 0.6 * unit(rng)}};
      Eigen::Vector2d w(gauss(rng), gauss(rng));
      const Eigen::Vector2d e = std::sqrt(c) * U.triangularView<Eigen::Upper>().solve(w / w.norm());  // eᵀRe = c
      const double du = 0.05 * std::sqrt(unit(rng)) * (unit(rng) < 0.5 ? -1 : 1);
      Eigen::Vector2d dx(gauss(rng), gauss(rng));
      dx *= 0.02 * unit(rng) / dx.norm();
      // δ = f(z* + Me + (0, d_u); p) + d_x − A_C(p) e, by GiNaC's evaluation in double.
      const double u = -(pair.K * e)(0) + du;
      GiNaC::exmap at;
      at[spec.states[0].symbol] = e(0);
      at[spec.states[1].symbol] = e(1);
      at[spec.inputs[0].symbol] = u;
      for (const auto& parameter : spec.parameters) {
        if (!parameter.derived) at[parameter.symbol] = p.at(parameter.name);
      }
      for (const auto& parameter : spec.parameters) {
        if (parameter.derived) at[parameter.symbol] = parameter.definition.subs(at);
      }
      Eigen::Vector2d f;
      for (int i = 0; i < 2; ++i) f(i) = RobustEval(spec.dynamics[static_cast<std::size_t>(i)].subs(at).subs(at));
      const Eigen::Vector2d delta = f + dx - RobustClosedLoop(spec, p, pair.K) * e;
      largest = std::max(largest, delta.norm());
      ASSERT_LE(delta.norm(), d.value * (1 + 1e-12)) << "c = " << c << ", a = " << p.at("a") << ", b = " << p.at("b");
    }
    EXPECT_GT(largest, 0.0);
    exceeds_nominal = exceeds_nominal || largest > nominal(c).value;
  }
  // The samples are not too easy: the nominal bound (B at the nominal g only) fails to cover them.
  EXPECT_TRUE(exceeds_nominal);
}

TEST(RobustVerify, ASpecWithoutRangesGivesTheNominalResults) {
  const model::PlantSpec spec = model::ParsePlantSpec(RobustPairSpec("1", "1"), "pair.yaml");
  ASSERT_TRUE(spec.UncertainParameters().empty());
  const RobustPair pair;
  const DesignClaim claim = RobustClaimFor(spec, pair.K, pair.psi, 0.1, 0.05);
  const DesignVerification v = VerifyDesign(spec, claim);
  EXPECT_TRUE(v.report.verified()) << v.report.FullReport();
  EXPECT_FALSE(v.robust_boxes.has_value());
  EXPECT_EQ(RobustFind(v, "robust linear part"), nullptr);
  // The designer's independent bound is the nominal prover's, to the last bit.
  const ClaimedCertificate& c = *claim.certificate;
  std::vector<GiNaC::symbol> variables;
  for (const auto& s : spec.states) variables.push_back(s.symbol);
  for (const auto& s : spec.inputs) variables.push_back(s.symbol);
  std::map<GiNaC::ex, GiNaC::ex, GiNaC::ex_is_less> parameters;
  for (const auto& p : spec.parameters) parameters[p.symbol] = p.definition;
  const internal::ExpressionTree f = internal::ExpressionTree::Compile(spec.dynamics, variables, parameters);
  const std::vector<internal::Real> z(3, internal::Real(internal::Rational(0)));
  const internal::PointLinearization lin = internal::LinearizeAt(f, z);
  std::vector<std::vector<internal::Real>> A_C(2, std::vector<internal::Real>(2));
  for (std::size_t i = 0; i < 2; ++i)
    for (std::size_t k = 0; k < 2; ++k)
      A_C[i][k] = lin.J[i][k] - lin.J[i][2] * internal::Real(internal::Rational::FromDouble(pair.K(0, static_cast<Eigen::Index>(k))));
  const internal::RemainderProver reference(f, z, pair.K, A_C, c.R, c.lambda_min_R, {});
  EXPECT_FALSE(reference.robust());
  const DeltaBoundFunction bound = IndependentRemainderBound(spec, claim.x_star, claim.u_star, pair.K, claim.A_C)(c.R, c.lambda_min_R);
  for (double level : {0.01, 0.05, 0.3}) {
    EXPECT_EQ(bound(level).value, reference.Bound(level).value);
    EXPECT_EQ(bound(level).detail, reference.Bound(level).detail);
  }
}

// The verifier's shell proof (decrease_shell_checks.cpp) over a parameter range: ẋ = a x² + u with
// a in [0.5, 2], u = −3x, R = 2, κ = 1/2. h(e; a) = 2re(a e² − 3e) + κre² ≤ 0 exactly for
// e ≤ (3 − κ/2)/a, so the level r((3 − κ/2)/2)² holds for every a of the box and four times it
// for the nominal a = 1 alone: a shell past the box's limit is not proven for the ranged spec,
// whose nominal twin proves it.
TEST(RobustVerify, TheShellProofHoldsForEveryParameterOfTheBoxAndNoFurther) {
  const std::string text = "stabilis: 1\nname: ranged_square\nparameters:\n  a: A\nstates: [x]\ninputs: [u]\n"
                           "dynamics:\n  x: a*x^2 + u\noperating_point:\n  states: [0]\n  inputs: [0]\n";
  const auto with = [&](const std::string& a) { return std::string(text).replace(text.find("A\n"), 1, a); };
  const model::PlantSpec ranged = model::ParsePlantSpec(with("{value: 1, range: [0.5, 2]}"), "square.yaml");
  const model::PlantSpec nominal = model::ParsePlantSpec(with("1"), "square.yaml");
  const Eigen::MatrixXd K = Eigen::MatrixXd::Constant(1, 1, 3.0), A_C = -K, R = Eigen::MatrixXd::Constant(1, 1, 2.0);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(1);
  const internal::LoopUnderTest loop = internal::MakeLoop(ranged, zero, zero, K, A_C);
  const internal::LoopUnderTest loop_nominal = internal::MakeLoop(nominal, zero, zero, K, A_C);
  ASSERT_TRUE(loop.robust());
  ASSERT_FALSE(loop_nominal.robust());
  const double kappa = 0.5, limit = 2.0 * std::pow((3.0 - kappa / 2) / 2, 2);
  std::string detail;
  EXPECT_TRUE(internal::ProveDecreaseShell(loop, K, R, 0.1 * limit, 0.98 * limit, kappa, 20000, &detail)) << detail;
  EXPECT_NE(detail.find("for every p in the box, proven on"), std::string::npos) << detail;
  EXPECT_FALSE(internal::ProveDecreaseShell(loop, K, R, 0.1 * limit, 1.02 * limit, kappa, 20000, &detail)) << detail;
  EXPECT_TRUE(internal::ProveDecreaseShell(loop_nominal, K, R, 0.1 * limit, 1.02 * limit, kappa, 20000, &detail))
      << detail;
  EXPECT_TRUE(internal::ProveDecreaseShell(loop_nominal, K, R, 0.1 * limit, 3.9 * limit, kappa, 20000, &detail))
      << detail;
  EXPECT_FALSE(internal::ProveDecreaseShell(loop_nominal, K, R, 0.1 * limit, 4.1 * limit, kappa, 20000, &detail))
      << detail;
}

// The verifier's shell proof in the moving form (twin of DecreaseRegion.TheShellInTheMovingForm…,
// decrease_region_test.cpp): ẋ = x² + u + b, b in [−1/2, 1/2], u = −3x, R = 2, κ = 1/2. About the
// loop's own equilibrium x_e(b) = (3 − √(9 − 4b))/2, h(e; b) = 2re²(2x_e + e − 3 + κ/2) ≤ 0 exactly
// for e ≤ 3 − κ/2 − 2x_e(b). With the shift over a box Ξ ⊇ [x_e(−1/2), x_e(1/2)] the verifier proves
// the level below the limit at Ξ's upper end, and not beyond the limit at x_e(1/2); the same spec
// about x* (g = e² − 3e, b cancels) goes on to e = 3 − κ/2.
TEST(RobustVerify, TheShellProofInTheMovingFormHoldsAboutEveryEquilibriumOfTheBox) {
  const model::PlantSpec spec = model::ParsePlantSpec(
      "stabilis: 1\nname: shifted_square\nparameters:\n  b: {value: 0, range: [-0.5, 0.5]}\nstates: [x]\n"
      "inputs: [u]\ndynamics:\n  x: x^2 + u + b\noperating_point:\n  states: [0]\n  inputs: [0]\n",
      "shifted.yaml");
  const Eigen::MatrixXd K = Eigen::MatrixXd::Constant(1, 1, 3.0), A_C = -K, R = Eigen::MatrixXd::Constant(1, 1, 2.0);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(1);
  const internal::LoopUnderTest fixed = internal::MakeLoop(spec, zero, zero, K, A_C);
  internal::LoopUnderTest moving = fixed;
  const double x_e_low = (3 - std::sqrt(9 + 4 * 0.5)) / 2, x_e_high = (3 - std::sqrt(9 - 4 * 0.5)) / 2;
  const double xi_lo = -0.17, xi_hi = 0.18;
  ASSERT_LT(xi_lo, x_e_low);
  ASSERT_GT(xi_hi, x_e_high);
  moving.equilibrium_shift = {internal::Ball::Union(internal::Ball(xi_lo), internal::Ball(xi_hi))};
  ASSERT_TRUE(moving.moving());
  const double kappa = 0.5, r = 2;
  const auto limit = [&](double xi) { return r * std::pow(3 - kappa / 2 - 2 * xi, 2); };
  std::string detail;
  EXPECT_TRUE(internal::ProveDecreaseShell(moving, K, R, 0.1 * limit(xi_hi), 0.98 * limit(xi_hi), kappa, 20000,
                                           &detail))
      << detail;
  EXPECT_NE(detail.find("f(z_e(p) + Me; p) - f(z_e(p); p)"), std::string::npos) << detail;
  EXPECT_NE(detail.find("proven on"), std::string::npos) << detail;
  EXPECT_FALSE(internal::ProveDecreaseShell(moving, K, R, 0.1 * limit(xi_hi), 1.02 * limit(x_e_high), kappa, 20000,
                                            &detail))
      << detail;
  EXPECT_TRUE(internal::ProveDecreaseShell(fixed, K, R, 0.1 * limit(xi_hi), 1.02 * limit(x_e_high), kappa, 20000, &detail))
      << detail;
}

// The verifier's twin of DecreaseShell.SubBoxesThroughTheOriginAreCutAlongTheirWidestCoordinate
// (decrease_region_test.cpp): ẋ1 = x1² + u beside five linear states, R = I, a thin shell below h's
// limit e1 < 3 − κ/2 within 3,000 sub-boxes (without the widest cut of the boxes through the origin
// it runs out of them), and one beyond it not proven.
TEST(RobustVerify, TheShellProofCutsSubBoxesThroughTheOriginAlongTheirWidestCoordinate) {
  const model::PlantSpec spec = model::ParsePlantSpec(
      "stabilis: 1\nname: square_and_five\nstates: [x1, x2, x3, x4, x5, x6]\ninputs: [u]\ndynamics:\n"
      "  x1: x1^2 + u\n  x2: -x2\n  x3: -x3\n  x4: -x4\n  x5: -x5\n  x6: -x6\n"
      "operating_point:\n  states: [0, 0, 0, 0, 0, 0]\n  inputs: [0]\n",
      "square.yaml");
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(1, 6);
  K(0, 0) = 3;
  Eigen::MatrixXd A_C = -Eigen::MatrixXd::Identity(6, 6);
  A_C(0, 0) = -3;
  const Eigen::VectorXd x_star = Eigen::VectorXd::Zero(6), u_star = Eigen::VectorXd::Zero(1);
  const internal::LoopUnderTest loop = internal::MakeLoop(spec, x_star, u_star, K, A_C);
  const Eigen::MatrixXd R = Eigen::MatrixXd::Identity(6, 6);
  const double kappa = 0.5, limit = std::pow(3 - kappa / 2, 2);
  std::string detail;
  int boxes = -1;
  EXPECT_TRUE(internal::ProveDecreaseShell(loop, K, R, 0.2 * limit, 0.3 * limit, kappa, 3000, &detail, &boxes))
      << detail;
  EXPECT_GT(boxes, 1);
  EXPECT_LE(boxes, 3000);
  EXPECT_FALSE(internal::ProveDecreaseShell(loop, K, R, 0.2 * limit, 1.05 * limit, kappa, 3000, &detail)) << detail;
}

// The shell budgets double per state beyond four, up to their ceilings, and the verifier's is
// twice the designer's in every dimension (what the designer proves within its budget, the
// verifier, taking 1.0-1.15x its sub-boxes on the bundled shells, proves within its own).
TEST(RobustVerify, TheShellBudgetsGrowWithTheStatesAndTheVerifiersIsTwiceTheDesigners) {
  const VerifyOptions verifier;
  const certify::DecreaseRegionOptions designer;
  const std::vector<std::pair<int, int>> expected = {{1, 8000}, {4, 8000}, {5, 16000}, {6, 32000}, {8, 32000}};
  for (const auto& [n, boxes] : expected) {
    EXPECT_EQ(verifier.DecreaseShellBoxesFor(n), boxes) << n;
    EXPECT_EQ(verifier.DecreaseShellBoxesFor(n), 2 * designer.ShellBoxesFor(n)) << n;
  }
  VerifyOptions small;
  small.decrease_shell_max_boxes = 100;
  small.decrease_shell_max_boxes_ceiling = 50;  // below the base: the base
  EXPECT_EQ(small.DecreaseShellBoxesFor(9), 100);
}

TEST(RobustVerify, TheBoxBudgetMustBePositive) {
  VerifyOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error));
  options.robust_max_boxes = 0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("robust_max_boxes = 0"), std::string::npos) << error;
}

}  // namespace
}  // namespace stabilis::certify::verify
