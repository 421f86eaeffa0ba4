// Seeded disturbance signals for the seeds' robustness tests (Rubio 2018 Secs. 5.1.4, 5.2.4):
//
//   u = u_c + d_u(t),   ẋ = f(x, u) + d_x(t),   d(t) = a ∘ r_k  for t ∈ [k h, (k+1) h),
//
// with r_k drawn afresh every hold period h and held (zero-order hold). "rand" in the paper is
// MATLAB's uniform [0, 1] — a disturbance with mean a/2, not zero-mean noise (DESIGN.md); it is
// reproduced as written (kUniform01) and zero-mean uniform on [−1, 1] and standard Gaussian are
// offered beside it.
//
// Reproducibility: the whole sequence is drawn at construction from std::mt19937_64 (whose
// output the C++ standard fixes bit for bit) with hand-written conversions (53-bit uniform,
// Box–Muller), so one seed gives the same disturbance on every platform, and runs on different
// threads never share a generator. Input and state channels use independent streams derived
// from the seed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace stabilis::sim {

enum class Distribution { kUniform01, kUniformSymmetric, kGaussian };
std::string DistributionToString(Distribution d);
bool StringToDistribution(const std::string& text, Distribution* d);

struct DisturbanceChannel {
  Distribution distribution = Distribution::kUniform01;
  std::vector<double> amplitude;  // a_i per component (0: that component is undisturbed)
  double hold = 1e-3;             // h in s: a new draw every h
  bool active() const {
    for (double a : amplitude)
      if (a != 0) return true;
    return false;
  }
};

// One realisation of a channel on [0, t_final].
class DisturbanceSignal {
 public:
  DisturbanceSignal() = default;
  DisturbanceSignal(const DisturbanceChannel& channel, double t_final, std::uint64_t seed,
                    std::uint64_t stream);

  int dimension() const { return dimension_; }
  bool active() const { return active_; }
  double hold() const { return hold_; }
  // Index of the hold interval containing t (the last one for t ≥ t_final).
  long Interval(double t) const;
  long num_intervals() const { return intervals_; }
  // d(t) for t in interval k: `dimension()` values.
  const double* Value(long k) const { return values_.data() + k * dimension_; }

 private:
  int dimension_ = 0;
  bool active_ = false;
  double hold_ = 0;
  long intervals_ = 0;
  std::vector<double> values_;
};

}  // namespace stabilis::sim
