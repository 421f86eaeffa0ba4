// Disturbance channels: the paper's uniform [0, 1] "rand" and the zero-mean options have the
// stated moments, are held over their period, and are reproducible from a seed.
#include "stabilis/sim/disturbance.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace stabilis::sim {
namespace {

struct Moments {
  double mean = 0, variance = 0, min = 1e300, max = -1e300;
};

Moments Of(const DisturbanceSignal& s, int component) {
  Moments m;
  const long n = s.num_intervals();
  for (long k = 0; k < n; ++k) m.mean += s.Value(k)[component];
  m.mean /= n;
  for (long k = 0; k < n; ++k) {
    const double v = s.Value(k)[component];
    m.variance += (v - m.mean) * (v - m.mean);
    m.min = std::min(m.min, v);
    m.max = std::max(m.max, v);
  }
  m.variance /= n - 1;
  return m;
}

DisturbanceChannel Channel(Distribution d, double amplitude) {
  DisturbanceChannel c;
  c.distribution = d;
  c.amplitude = {amplitude, 0.0};
  c.hold = 1e-3;
  return c;
}

// 10⁵ draws: the standard error of the mean is σ/√N ≈ 0.003σ; tolerances are 5 of those.
TEST(Disturbance, PapersRandIsUniformOnZeroToAmplitude) {
  const DisturbanceSignal s(Channel(Distribution::kUniform01, 5), 100, 7, 1);
  const Moments m = Of(s, 0);
  const double sigma = 5 / std::sqrt(12.0);
  EXPECT_NEAR(m.mean, 2.5, 5 * sigma / std::sqrt(s.num_intervals()));  // not zero-mean
  EXPECT_NEAR(m.variance, sigma * sigma, 0.02 * sigma * sigma);
  EXPECT_GE(m.min, 0);
  EXPECT_LT(m.max, 5);
  EXPECT_EQ(Of(s, 1).max, 0);  // amplitude 0: that component is undisturbed
}

TEST(Disturbance, SymmetricAndGaussianOptionsAreZeroMean) {
  const DisturbanceSignal u(Channel(Distribution::kUniformSymmetric, 2), 100, 7, 1);
  const Moments mu = Of(u, 0);
  EXPECT_NEAR(mu.mean, 0, 5 * (2 / std::sqrt(3.0)) / std::sqrt(u.num_intervals()));
  EXPECT_NEAR(mu.variance, 4.0 / 3, 0.02 * 4 / 3);
  EXPECT_GE(mu.min, -2);
  const DisturbanceSignal g(Channel(Distribution::kGaussian, 0.5), 100, 7, 1);
  const Moments mg = Of(g, 0);
  EXPECT_NEAR(mg.mean, 0, 5 * 0.5 / std::sqrt(g.num_intervals()));
  EXPECT_NEAR(mg.variance, 0.25, 0.02 * 0.25);
  // Fourth moment of a Gaussian: 3σ⁴ (a uniform would give 1.8σ⁴).
  double m4 = 0;
  for (long k = 0; k < g.num_intervals(); ++k) m4 += std::pow(g.Value(k)[0], 4);
  EXPECT_NEAR(m4 / g.num_intervals() / (0.25 * 0.25), 3.0, 0.1);
}

TEST(Disturbance, HeldOverItsPeriodAndReproducible) {
  const DisturbanceChannel c = Channel(Distribution::kUniform01, 1);
  const DisturbanceSignal a(c, 1, 42, 1), b(c, 1, 42, 1), other_seed(c, 1, 43, 1), other_stream(c, 1, 42, 2);
  EXPECT_EQ(a.Interval(0.0005), 0);
  EXPECT_EQ(a.Interval(0.0015), 1);
  EXPECT_EQ(a.num_intervals(), 1001);
  int same_seed = 0, same_other = 0, same_stream = 0;
  for (long k = 0; k < a.num_intervals(); ++k) {
    same_seed += a.Value(k)[0] == b.Value(k)[0];
    same_other += a.Value(k)[0] == other_seed.Value(k)[0];
    same_stream += a.Value(k)[0] == other_stream.Value(k)[0];
  }
  EXPECT_EQ(same_seed, a.num_intervals());
  EXPECT_EQ(same_other, 0);
  EXPECT_EQ(same_stream, 0);
  // Successive draws are uncorrelated (lag-1 correlation within 5/√N).
  const Moments m = Of(a, 0);
  double lag = 0;
  for (long k = 1; k < a.num_intervals(); ++k) lag += (a.Value(k)[0] - m.mean) * (a.Value(k - 1)[0] - m.mean);
  lag /= (a.num_intervals() - 1) * m.variance;
  EXPECT_LT(std::fabs(lag), 5 / std::sqrt(a.num_intervals()));
}

}  // namespace
}  // namespace stabilis::sim
