// ExponentialRK4 on its own (exponential.hpp): the φ-functions and the Euler-path Gramian
// against Eigen's matrix exponential of augmented matrices, exactness on a stiff linear system
// with constant forcing (state and squared deviation), the observed order with a frozen linear
// part, the error estimate's order, the squared deviation against a tight Rodas4 quadrature,
// and the failure statuses. Allocation: rosenbrock_allocation_test.cpp.
#include "stabilis/sim/exponential.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>

#include "sim/one_step_systems.hpp"

namespace stabilis::sim {
namespace {

using test_systems::Nonlinear;
using test_systems::Tolerances;

// φ₀ … φ_K(Z) as the top block row of exp([Z I 0 …; 0 0 I …; …; 0 … 0]) (Saad 1992).
std::vector<Eigen::MatrixXd> PhiByAugmentedExp(const Eigen::MatrixXd& Z, int K) {
  const int n = static_cast<int>(Z.rows());
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero((K + 1) * n, (K + 1) * n);
  M.topLeftCorner(n, n) = Z;
  for (int k = 0; k < K; ++k) M.block(k * n, (k + 1) * n, n, n).setIdentity();
  const Eigen::MatrixXd E = M.exp();
  std::vector<Eigen::MatrixXd> phi;
  for (int k = 0; k <= K; ++k) phi.push_back(E.block(0, k * n, n, n));
  return phi;
}

Eigen::MatrixXd RandomStiff(int n, double scale, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  Eigen::MatrixXd Z(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) Z(i, j) = g(rng);
  Z.diagonal().array() -= 2;  // mostly stable, non-normal
  return scale * Z;
}

double Relative(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / b.norm();
}

TEST(PhiFunctions, MatchTheAugmentedMatrixExponential) {
  for (double scale : {1e-3, 0.3, 2.0, 40.0, 1e3}) {
    const Eigen::MatrixXd Z = RandomStiff(5, scale, 7);
    PhiFunctions phi(5);
    const int s = phi.Compute(Z);
    EXPECT_GE(s, 1);
    const auto exact = PhiByAugmentedExp(Z, PhiFunctions::kMaxPhi);
    const auto half = PhiByAugmentedExp(0.5 * Z, 3);
    // The squaring amplifies rounding by about 2^s · ‖Z‖-dependent growth; 1e-11 holds to ‖Z‖ ≈
    // 10⁴.
    for (int k = 0; k <= PhiFunctions::kMaxPhi; ++k) {
      EXPECT_LT(Relative(phi.phi(k), exact[k]), 1e-11) << "phi_" << k << " at scale " << scale;
    }
    for (int k = 1; k <= 3; ++k)
      EXPECT_LT(Relative(phi.half(k), half[k]), 1e-11) << "half phi_" << k;
  }
}

TEST(PhiFunctions, ScalarClosedForms) {
  for (double z : {-800.0, -3.0, -1e-4, 0.0, 2.0}) {
    PhiFunctions phi(1);
    phi.Compute(Eigen::MatrixXd::Constant(1, 1, z));
    // φ₁ = (e^z − 1)/z, φ₂ = (e^z − 1 − z)/z², by series where z is small.
    const double phi1 = std::fabs(z) < 1e-3 ? 1 + z / 2 + z * z / 6 : std::expm1(z) / z;
    const double phi2 =
        std::fabs(z) < 1e-3 ? 0.5 + z / 6 + z * z / 24 : (std::expm1(z) - z) / (z * z);
    EXPECT_NEAR(phi.phi(0)(0, 0), std::exp(z), 1e-14 * std::max(1.0, std::exp(z)));
    EXPECT_NEAR(phi.phi(1)(0, 0), phi1, 1e-13 * std::fabs(phi1));
    EXPECT_NEAR(phi.phi(2)(0, 0), phi2, 1e-13 * std::fabs(phi2));
  }
}

// ∫₀^T g(t) dt by 5-point Gauss–Legendre on `pieces` equal subintervals (Van Loan's block
// exponential is no reference here: its e^{−Aᵀt} overflows for a stiff stable A).
template <class Value, class Integrand>
Value GaussLegendre(double T, int pieces, Integrand g) {
  static const double x[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                              0.9061798459386640};
  static const double w[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                              0.4786286704993665, 0.2369268850561891};
  const double len = T / pieces;
  Value sum = g(0.0);
  sum *= 0.0;
  for (int p = 0; p < pieces; ++p)
    for (int k = 0; k < 5; ++k) sum += (0.5 * len * w[k]) * g(len * (p + 0.5 + 0.5 * x[k]));
  return sum;
}

// θ φ₁(θZ) as the top-right block of exp(θ [Z I; 0 0]).
Eigen::MatrixXd ThetaPhi1(const Eigen::MatrixXd& Z, double theta) {
  const int n = static_cast<int>(Z.rows());
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  M.topLeftCorner(n, n) = theta * Z;
  M.topRightCorner(n, n) = theta * Eigen::MatrixXd::Identity(n, n);
  return M.exp().topRightCorner(n, n);
}

Eigen::MatrixXd GramianByQuadrature(const Eigen::MatrixXd& Z, double upper) {
  return GaussLegendre<Eigen::MatrixXd>(upper, 400, [&](double theta) -> Eigen::MatrixXd {
    const Eigen::MatrixXd W = ThetaPhi1(Z, theta);
    return W.transpose() * W;
  });
}

TEST(EulerPathGramian, MatchesAQuadratureOfItsIntegrand) {
  for (double scale : {1e-3, 0.5, 3.0, 60.0}) {
    const Eigen::MatrixXd Z = RandomStiff(4, scale, 11);
    EulerPathGramian g(4);
    g.Compute(Z);
    EXPECT_LT(Relative(g.gram, GramianByQuadrature(Z, 1.0)), 1e-10) << "scale " << scale;
    EXPECT_LT(Relative(g.half_gram, GramianByQuadrature(Z, 0.5)), 1e-10) << "scale " << scale;
    EXPECT_LT((g.gram - g.gram.transpose()).norm(), 1e-15 * g.gram.norm());
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(g.gram).eigenvalues().minCoeff(), 0);
  }
}

// ẏ = A y + b, eigenvalues −1, −10, −1000 (non-normal), constant forcing.
class ForcedLinear final : public RosenbrockSystem {
 public:
  Eigen::Matrix3d A{{-1, 20, 0}, {0, -10, 5}, {3, 0, -1000}};
  Eigen::Vector3d b{1, -2, 50};
  bool Rhs(const double* y, double* dy) override {
    Eigen::Map<Eigen::Vector3d> out(dy);
    out = A * Eigen::Map<const Eigen::Vector3d>(y) + b;
    return true;
  }
  void Jacobian(const double*, Eigen::MatrixXd& J) override { J = A; }
};

TEST(ExponentialRK4, ExactOnAStiffForcedLinearSystemWithOneStepPerStop) {
  ForcedLinear s;
  const Eigen::Vector3d y0(1, -2, 3), c(0.5, 0, -0.1);
  ExponentialRK4 method(3, Tolerances(3, 1e-6, 1e-8));
  method.IntegrateSquaredDeviation(c, 1e-12);
  Eigen::Vector3d y = y0;
  double h = 0, t = 0;
  for (int k = 1; k <= 20; ++k) {  // stops every 10 ms: h λ = −10 on the fast mode
    ASSERT_EQ(method.Integrate(s, t, 0.01 * k, y.data(), &h, &t), ExponentialRK4::Status::kOk);
    ASSERT_EQ(t, 0.01 * k);
  }
  EXPECT_EQ(method.stats().steps, 20);  // the remainder is zero: nothing to refine
  EXPECT_EQ(method.stats().rejected, 0);
  EXPECT_EQ(method.stats().refreshes, 1);
  // The exact flow y(t) = y₀ + t φ₁(tA)(A y₀ + b) and ∫₀^0.2 ‖y − c‖² by fine quadrature.
  auto exact = [&](double time) -> Eigen::Vector3d {
    return y0 + ThetaPhi1(s.A, time) * (s.A * y0 + s.b);
  };
  const Eigen::Vector3d w = exact(0.2);
  const double ise = GaussLegendre<double>(
      0.2, 4000, [&](double time) { return (exact(time) - c).squaredNorm(); });
  EXPECT_LT((y - w).norm(), 1e-12 * w.norm());
  EXPECT_NEAR(method.squared_deviation(), ise, 1e-11 * ise);
}

// Fixed steps: a tolerance no step can fail and a proposal longer than every interval, so each
// call takes exactly one step; L stays J(y(0)) throughout (only a too-short step checks it).
Eigen::Vector2d FixedSteps(double h, int steps, long* refreshes) {
  Nonlinear s;
  ExponentialRK4 method(2, Tolerances(2, 0.5, 1e6));
  Eigen::Vector2d y(1, 1);
  double t = 0;
  for (int k = 0; k < steps; ++k) {
    double proposal = 1e9;
    EXPECT_EQ(method.Integrate(s, t, (k + 1) * h, y.data(), &proposal, &t),
              ExponentialRK4::Status::kOk);
  }
  EXPECT_EQ(method.stats().steps, steps);
  *refreshes = method.stats().refreshes;
  return y;
}

TEST(ExponentialRK4, ObservedOrderIsFourWithAFrozenLinearPart) {
  double previous = 0;
  for (int steps : {8, 16, 32, 64}) {
    long refreshes = 0;
    const double err = (FixedSteps(1.0 / steps, steps, &refreshes) - Nonlinear::Exact(1)).norm();
    EXPECT_EQ(refreshes, 1);  // the stiff order holds for any L, a stale one included
    if (previous > 0) {
      EXPECT_NEAR(std::log2(previous / err), 4.0, 0.3)
          << steps << " steps: errors " << previous << " -> " << err;
    }
    previous = err;
  }
}

TEST(ExponentialRK4, LocalErrorEstimateIsOfOrderFour) {
  // e = h b₄ (D₄ − D₆) estimates the order-3 solution's local error: O(h⁴). Dividing rtol by
  // 16 = 2⁴ should double the number of steps. The stops are far apart, so the steps are set by
  // the controller (its factors of two) and not by the stops.
  Nonlinear s;
  long steps[2];
  int i = 0;
  for (double rtol : {1e-7, 1e-7 / 16}) {
    ExponentialRK4 method(2, Tolerances(2, rtol, 1e-14));
    Eigen::Vector2d y(1, 1);
    double h = 0, t = 0;
    ASSERT_EQ(method.Integrate(s, 0, 16, y.data(), &h, &t), ExponentialRK4::Status::kOk);
    EXPECT_LT((y - Nonlinear::Exact(16)).norm(), 1e3 * rtol * Nonlinear::Exact(16).norm());
    steps[i++] = method.stats().steps;
  }
  EXPECT_NEAR(static_cast<double>(steps[1]) / steps[0], 2.0, 0.5) << steps[0] << " -> " << steps[1];
}

// The nonlinear system with q̇ = ‖y − c‖² appended, for Rodas4's reference quadrature.
class WithQuadrature final : public RosenbrockSystem {
 public:
  Eigen::Vector2d c{0.2, -0.1};
  bool Rhs(const double* y, double* dy) override {
    inner.Rhs(y, dy);
    dy[2] = (Eigen::Vector2d(y[0], y[1]) - c).squaredNorm();
    return true;
  }
  void Jacobian(const double* y, Eigen::MatrixXd& J) override {
    Eigen::MatrixXd Ji(2, 2);
    inner.Jacobian(y, Ji);
    J.setZero();
    J.topLeftCorner(2, 2) = Ji;
    J(2, 0) = 2 * (y[0] - c(0));
    J(2, 1) = 2 * (y[1] - c(1));
  }
  Nonlinear inner;
};

TEST(ExponentialRK4, SquaredDeviationWithinTheToleranceOfATightQuadrature) {
  WithQuadrature q;
  RosenbrockOptions tight = Tolerances(3, 1e-13, 1e-15);
  tight.max_steps = 10000000;
  Rodas4 reference(3, tight);
  double yr[3] = {1, 1, 0}, h = 0, t = 0;
  ASSERT_EQ(reference.Integrate(q, 0, 5, yr, &h, &t), Rodas4::Status::kOk);
  for (double rtol : {1e-6, 1e-8, 1e-10}) {
    ExponentialRK4 method(2, Tolerances(2, rtol, rtol * 1e-2));
    method.IntegrateSquaredDeviation(q.c, rtol * 1e-2);
    Eigen::Vector2d y(1, 1);
    double he = 0, te = 0;
    for (int k = 1; k <= 50; ++k)
      ASSERT_EQ(method.Integrate(q.inner, te, 0.1 * k, y.data(), &he, &te),
                ExponentialRK4::Status::kOk);
    EXPECT_LT(std::fabs(method.squared_deviation() - yr[2]), 10 * rtol * yr[2]) << "rtol " << rtol;
  }
}

TEST(ExponentialRK4, InvalidOptionsAndCentersAreRefused) {
  RosenbrockOptions o = Tolerances(2, 1e-8, 1e-10);
  o.atol(1) = 0;
  EXPECT_THROW(ExponentialRK4(2, o), std::invalid_argument);
  ExponentialRK4 method(2, Tolerances(2, 1e-8, 1e-10));
  EXPECT_THROW(method.IntegrateSquaredDeviation(Eigen::Vector3d::Zero(), 1e-10),
               std::invalid_argument);
  EXPECT_THROW(method.IntegrateSquaredDeviation(Eigen::Vector2d::Zero(), 0), std::invalid_argument);
}

}  // namespace
}  // namespace stabilis::sim
