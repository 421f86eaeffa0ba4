#include "stabilis/sim/disturbance.hpp"

#include <cmath>
#include <random>

namespace stabilis::sim {
namespace {

// SplitMix64 finaliser: decorrelates (seed, stream) pairs into generator seeds.
std::uint64_t Mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// Uniform on [0, 1): the top 53 bits of one draw.
double Uniform01(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }

}  // namespace

std::string DistributionToString(Distribution d) {
  switch (d) {
    case Distribution::kUniform01: return "uniform01";
    case Distribution::kUniformSymmetric: return "uniform_symmetric";
    case Distribution::kGaussian: return "gaussian";
  }
  return "?";
}

bool StringToDistribution(const std::string& text, Distribution* d) {
  for (Distribution c : {Distribution::kUniform01, Distribution::kUniformSymmetric, Distribution::kGaussian}) {
    if (text == DistributionToString(c)) {
      *d = c;
      return true;
    }
  }
  return false;
}

DisturbanceSignal::DisturbanceSignal(const DisturbanceChannel& channel, double t_final,
                                     std::uint64_t seed, std::uint64_t stream)
    : dimension_(static_cast<int>(channel.amplitude.size())), active_(channel.active()), hold_(channel.hold) {
  if (!active_) return;
  intervals_ = static_cast<long>(std::ceil(t_final / hold_)) + 1;
  values_.assign(static_cast<size_t>(intervals_) * dimension_, 0.0);
  std::mt19937_64 g(Mix(seed ^ Mix(stream)));
  for (long k = 0; k < intervals_; ++k) {
    for (int i = 0; i < dimension_; ++i) {
      double r = 0;
      switch (channel.distribution) {
        case Distribution::kUniform01: r = Uniform01(g); break;
        case Distribution::kUniformSymmetric: r = 2 * Uniform01(g) - 1; break;
        case Distribution::kGaussian: {
          const double u1 = 1.0 - Uniform01(g);  // (0, 1]: log is finite
          const double u2 = Uniform01(g);
          r = std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);
          break;
        }
      }
      values_[static_cast<size_t>(k) * dimension_ + i] = channel.amplitude[i] * r;
    }
  }
}

long DisturbanceSignal::Interval(double t) const {
  if (!active_ || t <= 0) return 0;
  const long k = static_cast<long>(std::floor(t / hold_));
  return k < intervals_ ? k : intervals_ - 1;
}

}  // namespace stabilis::sim
