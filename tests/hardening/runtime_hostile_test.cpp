// The embedded runtime (lib/stabilis/runtime) under hostile measurements and parameters (issue #8):
// NaN, ±Inf, ±1e308 / DBL_MAX, denormals and −0 fed to StateFeedback<N, M>, PIController and
// HomotopyLaw<M>. Properties checked for every step:
//   * the command is finite and inside [u_min, u_max] (and the rate limit), whatever came in;
//   * a non-finite input raises kFaultNonFiniteInput and holds the last command, an overflowing
//     law raises kFaultNonFiniteCommand and holds it, and the flags are sticky until cleared;
//   * ordinary-but-extreme numbers (denormals, −0) are numbers: the law's value, no fault.
// Run under the sanitizer build (cmake/StabilisSanitizers.cmake) these also prove the absence of
// UB (signed overflow, float-cast overflow, out-of-bounds) on those paths.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "stabilis/runtime/runtime.hpp"

namespace stabilis::runtime {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDenorm = std::numeric_limits<double>::denorm_min();

// Non-finite values, then finite values that are extreme but legal.
const std::vector<double> kNonFinite = {kNaN, -kNaN, kInf, -kInf,
                                        std::numeric_limits<double>::signaling_NaN()};
const std::vector<double> kExtremeFinite = {1e308, -1e308, DBL_MAX, -DBL_MAX, kDenorm,
                                            -kDenorm, DBL_MIN, 4.9e-320, -0.0, 0.0};

StateFeedbackParams<3, 2> Params() {
  StateFeedbackParams<3, 2> p{};
  const double K[2][3] = {{1.5, -2, 0.25}, {0, 3, -1}};
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 3; ++j) p.K[i][j] = K[i][j];
  p.x_star[0] = 1;
  p.x_star[1] = -2;
  p.x_star[2] = 0.5;
  p.u_star[0] = 0.3;
  p.u_star[1] = -0.7;
  p.u_min[0] = -5;
  p.u_max[0] = 5;
  p.u_min[1] = -kInf;  // one input without limits: the overflow guard alone must hold it
  p.u_max[1] = kInf;
  p.rate_limit[0] = 100;
  p.rate_limit[1] = kUnlimited;
  p.sample_period = 1e-3;
  return p;
}

bool Finite2(const double (&u)[2]) { return std::isfinite(u[0]) && std::isfinite(u[1]); }

TEST(RuntimeHostile, StateFeedbackHoldsOnEveryNonFiniteMeasurement) {
  const auto p = Params();
  for (double bad : kNonFinite) {
    for (int position = 0; position < 3; ++position) {
      StateFeedback<3, 2> c(p);
      double x[3] = {0.5, -1, 1}, u[2];
      ASSERT_EQ(c.update(x, u) & kFaultCommandHeld, 0u);
      const double held[2] = {u[0], u[1]};
      x[position] = bad;
      EXPECT_EQ(c.update(x, u), kFaultNonFiniteInput) << bad << " at " << position;
      EXPECT_EQ(u[0], held[0]);
      EXPECT_EQ(u[1], held[1]);
      EXPECT_TRUE(c.faults() & kFaultNonFiniteInput);
      c.clear_faults();
      EXPECT_EQ(c.faults(), kFaultNone);
    }
  }
}

TEST(RuntimeHostile, StateFeedbackOverflowIsACommandFaultNotAnInfiniteCommand) {
  const auto p = Params();
  for (double huge : {1e308, -1e308, DBL_MAX, -DBL_MAX}) {
    for (int position = 0; position < 3; ++position) {
      StateFeedback<3, 2> c(p);
      double x[3] = {p.x_star[0], p.x_star[1], p.x_star[2]}, u[2];
      ASSERT_EQ(c.update(x, u), kFaultNone);
      const double held[2] = {u[0], u[1]};
      x[position] = huge;
      const unsigned f = c.update(x, u);
      ASSERT_TRUE(Finite2(u)) << huge << " at " << position;
      // Input 1 has no limits and x_position enters it with a gain of magnitude ≥ 1 (or 0):
      // the product either overflows (held) or is finite and huge (then input 0 saturates).
      if (f & kFaultNonFiniteCommand) {
        EXPECT_EQ(u[0], held[0]);
        EXPECT_EQ(u[1], held[1]);
      } else {
        EXPECT_LE(std::fabs(u[0]), 5.0);
      }
      EXPECT_FALSE(f & kFaultNonFiniteInput);
    }
  }
}

TEST(RuntimeHostile, StateFeedbackDenormalsAndSignedZerosAreOrdinaryNumbers) {
  auto p = Params();
  for (int i = 0; i < 2; ++i) {  // no limits: compare with the bare law
    p.u_min[i] = -kInf;
    p.u_max[i] = kInf;
    p.rate_limit[i] = kUnlimited;
  }
  for (double value : {kDenorm, -kDenorm, 4.9e-320, DBL_MIN, -0.0, 0.0}) {
    StateFeedback<3, 2> c(p);
    double x[3] = {value, value, value}, u[2];
    EXPECT_EQ(c.update(x, u), kFaultNone) << value;
    for (int i = 0; i < 2; ++i) {
      double expected = p.u_star[i];
      for (int j = 0; j < 3; ++j) expected -= p.K[i][j] * (x[j] - p.x_star[j]);
      EXPECT_EQ(u[i], expected);
    }
  }
  // x = x* with −0 in place of +0 gives exactly u* (−0 − 0 = −0, K·(−0) = ∓0, u* − 0 = u*).
  p.x_star[0] = 0;
  StateFeedback<3, 2> c(p);
  double x[3] = {-0.0, p.x_star[1], p.x_star[2]}, u[2];
  EXPECT_EQ(c.update(x, u), kFaultNone);
  EXPECT_EQ(u[0], p.u_star[0]);
  EXPECT_EQ(u[1], p.u_star[1]);
}

TEST(RuntimeHostile, StateFeedbackRandomHostileStreamKeepsEveryInvariant) {
  const auto p = Params();
  StateFeedback<3, 2> c(p);
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> normal(-3, 3);
  std::uniform_int_distribution<int> kind(0, 9);
  double last[2] = {c.last_command()[0], c.last_command()[1]};
  long held = 0, steps = 200000;
  for (long k = 0; k < steps; ++k) {
    double x[3], u[2];
    bool non_finite = false;
    for (double& xi : x) {
      const int what = kind(rng);
      if (what == 0) {
        xi = kNonFinite[rng() % kNonFinite.size()];
        non_finite = true;
      } else if (what == 1) {
        xi = kExtremeFinite[rng() % kExtremeFinite.size()];
      } else {
        xi = normal(rng);
      }
    }
    const unsigned f = c.update(x, u);
    ASSERT_TRUE(Finite2(u)) << "step " << k;
    ASSERT_GE(u[0], p.u_min[0]);
    ASSERT_LE(u[0], p.u_max[0]);
    ASSERT_LE(std::fabs(u[0] - last[0]), p.rate_limit[0] * p.sample_period * (1 + 1e-15));
    ASSERT_EQ(non_finite, (f & kFaultNonFiniteInput) != 0) << "step " << k;
    if (f & kFaultCommandHeld) {
      ASSERT_EQ(u[0], last[0]);
      ASSERT_EQ(u[1], last[1]);
      ++held;
    }
    ASSERT_EQ(u[0], c.last_command()[0]);
    last[0] = u[0];
    last[1] = u[1];
  }
  EXPECT_GT(held, steps / 10);  // the stream really was hostile
}

TEST(RuntimeHostile, StateFeedbackRejectsHostileParameters) {
  using Mutation = void (*)(StateFeedbackParams<3, 2>&, double);
  const std::vector<Mutation> mutations = {
      [](StateFeedbackParams<3, 2>& p, double v) { p.K[1][2] = v; },
      [](StateFeedbackParams<3, 2>& p, double v) { p.x_star[1] = v; },
      [](StateFeedbackParams<3, 2>& p, double v) { p.u_star[0] = v; },
      [](StateFeedbackParams<3, 2>& p, double v) { p.sample_period = v; },
  };
  for (const Mutation& mutate : mutations) {
    for (double bad : kNonFinite) {
      auto p = Params();
      mutate(p, bad);
      StateFeedback<3, 2> c(p);
      EXPECT_FALSE(c.valid());
      double x[3] = {1, 2, 3}, u[2] = {kNaN, kNaN};
      EXPECT_EQ(c.update(x, u), kFaultBadParameters);
      EXPECT_EQ(u[0], 0.0);
      EXPECT_EQ(u[1], 0.0);
    }
  }
  // NaN limits, a limit pair that only admits ±Inf, a NaN or non-positive rate limit.
  for (auto [lo, hi] : std::vector<std::pair<double, double>>{
           {kNaN, 1}, {-1, kNaN}, {kInf, kInf}, {-kInf, -kInf}, {2, 1}}) {
    auto p = Params();
    p.u_min[1] = lo;
    p.u_max[1] = hi;
    EXPECT_FALSE((StateFeedback<3, 2>(p).valid())) << lo << " " << hi;
  }
  for (double rate : {kNaN, 0.0, -1.0, -kInf}) {
    auto p = Params();
    p.rate_limit[0] = rate;
    EXPECT_FALSE((StateFeedback<3, 2>(p).valid())) << rate;
  }
}

TEST(RuntimeHostile, StateFeedbackResetIgnoresNonFiniteCommands) {
  const auto p = Params();
  StateFeedback<3, 2> c(p);
  const double bad[2] = {kNaN, -kInf};
  c.reset(bad);
  EXPECT_EQ(c.last_command()[0], p.u_star[0]);  // u* clipped
  EXPECT_EQ(c.last_command()[1], p.u_star[1]);
  const double huge[2] = {1e308, -1e308};
  c.reset(huge);
  EXPECT_EQ(c.last_command()[0], p.u_max[0]);  // clipped to the limits
  EXPECT_EQ(c.last_command()[1], -1e308);      // no limits: finite, kept
}

PIParams PI() {
  PIParams p;
  p.kp = 2;
  p.ki = 5;
  p.kt = 2.5;
  p.sample_period = 1e-2;
  p.u_min = -10;
  p.u_max = 10;
  return p;
}

TEST(RuntimeHostile, PIHoldsAndFreezesOnNonFiniteReferenceOrMeasurement) {
  for (double bad : kNonFinite) {
    for (int which = 0; which < 2; ++which) {
      PIController c(PI());
      unsigned f = 0;
      const double before = c.update(1, 0.5, &f);
      ASSERT_EQ(f, kFaultNone);
      const double integral = c.integral();
      const double u = which == 0 ? c.update(bad, 0.5, &f) : c.update(1, bad, &f);
      EXPECT_EQ(f, kFaultNonFiniteInput);
      EXPECT_EQ(u, before);
      EXPECT_EQ(c.integral(), integral);
    }
  }
}

TEST(RuntimeHostile, PIOverflowIsHeldAndTheIntegratorStaysFinite) {
  PIController c(PI());
  unsigned f = 0;
  // r − y overflows to +Inf: the command would be Inf.
  const double u0 = c.update(1e308, -1e308, &f);
  EXPECT_EQ(f, kFaultNonFiniteCommand);
  EXPECT_TRUE(std::isfinite(u0));
  EXPECT_TRUE(std::isfinite(c.integral()));
  // Finite but huge error: the command saturates; the integrator update may overflow, then it
  // keeps its old value; in every case it stays finite and the command stays in the limits.
  for (double r : {DBL_MAX, -DBL_MAX, 1e300, -1e300, kDenorm, -0.0}) {
    const double u = c.update(r, 0, &f);
    EXPECT_TRUE(std::isfinite(u)) << r;
    EXPECT_LE(std::fabs(u), 10.0);
    EXPECT_TRUE(std::isfinite(c.integral())) << r;
  }
  // It recovers: a small error brings the command back inside the limits eventually.
  c.reset(0, 0, 0);
  EXPECT_EQ(c.update(0, 0, &f), 0.0);
  EXPECT_EQ(f, kFaultNone);
}

TEST(RuntimeHostile, PIResetRefusesANonFiniteIntegrator) {
  PIParams p = PI();
  p.kp = 1e300;
  PIController c(p);
  unsigned f = 0;
  c.update(0, 0, &f);
  c.reset(1, 1e10, -1e10);  // integral = 1 − 1e300·2e10 = −Inf: refused, nothing changes
  EXPECT_TRUE(std::isfinite(c.integral()));
  EXPECT_EQ(c.update(0, 0, &f), 0.0);
  EXPECT_EQ(f, kFaultNone);  // not stuck on kFaultNonFiniteCommand
  for (double bad : kNonFinite) {
    c.reset(bad, 0, 0);
    c.reset(0, bad, 0);
    c.reset(0, 0, bad);
    EXPECT_TRUE(std::isfinite(c.integral()));
  }
}

TEST(RuntimeHostile, PIRejectsHostileParameters) {
  using Mutation = void (*)(PIParams&, double);
  const std::vector<Mutation> mutations = {
      [](PIParams& p, double v) { p.kp = v; }, [](PIParams& p, double v) { p.ki = v; },
      [](PIParams& p, double v) { p.kt = v; },
      [](PIParams& p, double v) { p.sample_period = v; }};
  for (const Mutation& mutate : mutations) {
    for (double bad : kNonFinite) {
      PIParams p = PI();
      mutate(p, bad);
      PIController c(p);
      EXPECT_FALSE(c.valid());
      unsigned f = 0;
      EXPECT_EQ(c.update(1, 0, &f), 0.0);
      EXPECT_EQ(f, kFaultBadParameters);
    }
  }
  for (auto [lo, hi] : std::vector<std::pair<double, double>>{
           {kNaN, 1}, {-1, kNaN}, {kInf, kInf}, {-kInf, -kInf}, {1, -1}}) {
    PIParams p = PI();
    p.u_min = lo;
    p.u_max = hi;
    EXPECT_FALSE(PIController(p).valid()) << lo << " " << hi;
  }
}

// --- HomotopyLaw<M> ----------------------------------------------------------------------------

template <int M>
bool Untouched(const HomotopyLawOutput<M>& out) {
  for (int i = 0; i <= M; ++i)
    if (out.w[i] != 42 || out.tau[i] != 42) return false;
  return out.conditioning == 42;
}

template <int M>
HomotopyLawOutput<M> Sentinel() {
  HomotopyLawOutput<M> out;
  for (int i = 0; i <= M; ++i) out.w[i] = out.tau[i] = 42;
  out.conditioning = 42;
  return out;
}

TEST(RuntimeHostile, HomotopyLawRejectsNonFiniteDataAndLeavesTheOutputAlone) {
  const double A0[2][3] = {{1, 2, 0}, {0, 1, -1}}, B0[2] = {0.5, -1}, v0[2] = {1, 2};
  for (double bad : kNonFinite) {
    for (int where = 0; where < 6 + 2 + 2; ++where) {
      double A[2][3], B[2] = {B0[0], B0[1]}, v[2] = {v0[0], v0[1]};
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 3; ++j) A[i][j] = A0[i][j];
      if (where < 6) A[where / 3][where % 3] = bad;
      else if (where < 8) B[where - 6] = bad;
      else v[where - 8] = bad;
      auto out = Sentinel<2>();
      EXPECT_EQ(HomotopyLaw<2>(A, B, v, 1.0, out), kFaultNonFiniteInput) << bad << " @" << where;
      EXPECT_TRUE(Untouched(out));
    }
    auto out = Sentinel<2>();
    EXPECT_EQ(HomotopyLaw<2>(A0, B0, v0, bad, out), kFaultBadParameters);
    EXPECT_TRUE(Untouched(out));
  }
}

// A τ = 0 relative to ‖A‖, ‖τ‖ = 1, A w = v − B relative to its size.
template <int M>
void ExpectSolves(const double (&A)[M][M + 1], const double (&B)[M], const double (&v)[M],
                  double alpha, const HomotopyLawOutput<M>& out, double scale_w) {
  double tnorm = 0;
  for (int i = 0; i <= M; ++i) tnorm += out.tau[i] * out.tau[i];
  EXPECT_NEAR(tnorm, 1.0, 1e-14);
  for (int i = 0; i < M; ++i) {
    long double at = 0, aw = 0, amax = 0;
    for (int j = 0; j <= M; ++j) {
      at += static_cast<long double>(A[i][j]) * out.tau[j];
      aw += static_cast<long double>(A[i][j]) * (out.w[j] - alpha * out.tau[j]);
      amax = std::max<long double>(amax, std::fabs(A[i][j]));
    }
    EXPECT_LE(std::fabs(static_cast<double>(at / amax)), 1e-14);
    const long double rhs = static_cast<long double>(v[i]) - B[i];
    EXPECT_LE(std::fabs(static_cast<double>((aw - rhs) / (amax * scale_w))), 1e-13);
  }
}

TEST(RuntimeHostile, HomotopyLawIsScaleInvariantFromDenormalTo1e308) {
  // The same well-conditioned A at scales 2^k: τ must be the same vector bit for bit (the law
  // scales by powers of two) and w (α = 0: the least-norm term alone) the unscaled w / 2^k.
  // Before that scaling, entries near 1e200 were reported singular (‖column‖² overflowed) and
  // entries near 1e-310 gave NaN commands with no fault.
  const double A0[2][3] = {{3, -1, 2}, {1, 4, -2}}, B[2] = {0.25, -0.5}, v[2] = {1, 1};
  HomotopyLawOutput<2> ref{};
  ASSERT_EQ(HomotopyLaw<2>(A0, B, v, 0.0, ref), kFaultNone);
  for (int k : {-1060, -1040, -1020, -1000, -700, -300, 0, 300, 700, 1000, 1020}) {
    double A[2][3];
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 3; ++j) A[i][j] = std::ldexp(A0[i][j], k);
    auto out = Sentinel<2>();
    const unsigned f = HomotopyLaw<2>(A, B, v, 0.0, out);
    if (k < -1020) {  // w ≈ 2^-k · 0.3 is beyond DBL_MAX: refused, not Inf
      EXPECT_EQ(f, kFaultNonFiniteCommand) << k;
      EXPECT_TRUE(Untouched(out));
      continue;
    }
    ASSERT_EQ(f, kFaultNone) << "scale 2^" << k;
    for (int i = 0; i < 3; ++i) EXPECT_EQ(out.tau[i], ref.tau[i]) << k;
    EXPECT_EQ(out.conditioning, ref.conditioning);
    for (int i = 0; i < 3; ++i) {
      const double expected = std::ldexp(ref.w[i], -k);
      EXPECT_NEAR(out.w[i], expected, 1e-14 * std::fabs(expected) + 1e-321) << k;
    }
    ExpectSolves<2>(A, B, v, 0.0, out, std::ldexp(1.0, -k));
  }
  // With α ≠ 0 at an extreme scale the command stays finite and A τ = 0.
  double A[2][3];
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 3; ++j) A[i][j] = std::ldexp(A0[i][j], 1020);
  HomotopyLawOutput<2> out{};
  ASSERT_EQ(HomotopyLaw<2>(A, B, v, 0.5, out), kFaultNone);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(out.tau[i], ref.tau[i]);
}

TEST(RuntimeHostile, HomotopyLawOverflowingResultIsACommandFault) {
  const double A[2][3] = {{1, 0, 0}, {0, 1, 0}};
  const double B[2] = {-1e308, 0}, v[2] = {1e308, 0};  // v − B = 2e308: w not representable
  auto out = Sentinel<2>();
  EXPECT_EQ(HomotopyLaw<2>(A, B, v, 1.0, out), kFaultNonFiniteCommand);
  EXPECT_TRUE(Untouched(out));
  const double B1[2] = {0, 0}, v1[2] = {1, 1};
  EXPECT_EQ(HomotopyLaw<2>(A, B1, v1, DBL_MAX, out), kFaultNone);  // α τ = (0, 0, DBL_MAX)
  EXPECT_TRUE(std::isfinite(out.w[2]));
  const double B2[2] = {0, 0}, v2[2] = {1e307, 1e307};
  EXPECT_EQ(HomotopyLaw<2>(A, B2, v2, 1.0, out), kFaultNone);  // w = (1e307, 1e307, ±1)
  EXPECT_EQ(out.w[0], 1e307);
  // At DBL_MAX itself the reflector products (2·v) overflow although w would be representable:
  // refused as a command fault, never an infinite command.
  const double v_max[2] = {DBL_MAX, DBL_MAX};
  auto out_max = Sentinel<2>();
  const unsigned f_max = HomotopyLaw<2>(A, B2, v_max, 1.0, out_max);
  EXPECT_TRUE(f_max == kFaultNone || (f_max == kFaultNonFiniteCommand && Untouched(out_max)));
  if (f_max == kFaultNone) {
    EXPECT_TRUE(std::isfinite(out_max.w[0]));
  }
  // τ = ±(1, 0, −1)/√2, least-norm term (0.75e308, 0, 0.75e308): α τ with α = DBL_MAX pushes
  // one entry to ≈ 2e308.
  const double A3[2][3] = {{1, 0, 1}, {0, 1, 0}}, v3[2] = {1.5e308, 0};
  auto out3 = Sentinel<2>();
  EXPECT_EQ(HomotopyLaw<2>(A3, B2, v3, DBL_MAX, out3), kFaultNonFiniteCommand);
  EXPECT_TRUE(Untouched(out3));
}

TEST(RuntimeHostile, HomotopyLawDenormalAndZeroMatricesAreSingularOrSolved) {
  const double B[1] = {0}, v[1] = {0};
  const double zero[1][2] = {{0.0, -0.0}};
  auto out = Sentinel<1>();
  EXPECT_EQ(HomotopyLaw<1>(zero, B, v, 1.0, out), kFaultSingular);
  EXPECT_TRUE(Untouched(out));
  // A denormal, v = B: w = α τ exactly representable; τ ⟂ A.
  const double tiny[1][2] = {{kDenorm, -kDenorm}};
  ASSERT_EQ(HomotopyLaw<1>(tiny, B, v, 1.0, out), kFaultNone);
  EXPECT_NEAR(out.tau[0], out.tau[1], 1e-15);
  EXPECT_NEAR(std::fabs(out.tau[0]), std::sqrt(0.5), 1e-15);
  // Rank-one-by-a-denormal: the second row is 2^-1074 times the first: singular.
  const double almost[2][3] = {{1, 2, 3}, {kDenorm, 0, 0}}, B2[2] = {0, 0}, v2[2] = {1, 1};
  auto out2 = Sentinel<2>();
  EXPECT_EQ(HomotopyLaw<2>(almost, B2, v2, 1.0, out2), kFaultSingular);
  EXPECT_TRUE(Untouched(out2));
  // −0 entries behave as +0.
  const double signed_zero[1][2] = {{-0.0, 2}};
  const double plain_zero[1][2] = {{0.0, 2}};
  HomotopyLawOutput<1> a{}, b{};
  ASSERT_EQ(HomotopyLaw<1>(signed_zero, B, v, 1.0, a), kFaultNone);
  ASSERT_EQ(HomotopyLaw<1>(plain_zero, B, v, 1.0, b), kFaultNone);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(a.w[i], b.w[i]);
    EXPECT_EQ(a.tau[i], b.tau[i]);
  }
}

TEST(RuntimeHostile, HomotopyLawRandomExtremeMatricesNeverGiveANonFiniteCommand) {
  std::mt19937_64 rng(88);
  std::uniform_real_distribution<double> mantissa(-1, 1);
  std::uniform_int_distribution<int> exponent(-1074, 1023);
  long solved = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    double A[3][4], B[3], v[3];
    const int base = exponent(rng);
    for (auto& row : A)
      for (double& a : row) a = std::ldexp(mantissa(rng), base);
    for (double& b : B) b = std::ldexp(mantissa(rng), exponent(rng));
    for (double& x : v) x = std::ldexp(mantissa(rng), exponent(rng));
    HomotopyLawOutput<3> out = Sentinel<3>();
    const unsigned f = HomotopyLaw<3>(A, B, v, mantissa(rng), out);
    if (f == kFaultNone) {
      ++solved;
      for (int i = 0; i < 4; ++i) {
        ASSERT_TRUE(std::isfinite(out.w[i])) << trial;
        ASSERT_TRUE(std::isfinite(out.tau[i])) << trial;
      }
    } else {
      ASSERT_TRUE(f == kFaultSingular || f == kFaultNonFiniteCommand) << f;
      ASSERT_TRUE(Untouched(out));
    }
  }
  EXPECT_GT(solved, 5000);
}

}  // namespace
}  // namespace stabilis::runtime
