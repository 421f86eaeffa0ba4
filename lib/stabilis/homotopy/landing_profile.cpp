#include "stabilis/homotopy/landing_profile.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace stabilis::homotopy {
namespace {

// k!/(k − l)! (0 when l > k): the l-th derivative of σ^k at σ = 1.
double FallingFactorial(int k, int l) {
  if (l > k) return 0;
  double f = 1;
  for (int i = 0; i < l; ++i) f *= k - i;
  return f;
}

// q^(l)(σ) for q = Σ a_k σ^k.
double Derivative(const Eigen::VectorXd& a, double sigma, int l) {
  double value = 0;
  for (int k = static_cast<int>(a.size()) - 1; k >= l; --k) {
    value = value * sigma + a(k) * FallingFactorial(k, l);
  }
  return value;
}

// Coefficients of q on [0, 1] for the duration T (see the header for the conditions).
Eigen::VectorXd Coefficients(const Eigen::VectorXd& Lambda, double w0, double T) {
  const int r = static_cast<int>(Lambda.size());
  Eigen::VectorXd a = Eigen::VectorXd::Zero(2 * r + 2);
  double scale = 1, factorial = 1;  // T^l, l!
  for (int l = 0; l <= r; ++l) {
    if (l > 0) {
      scale *= T;
      factorial *= l;
    }
    a(l) = scale * (l < r ? Lambda(l) : w0) / factorial;
  }
  Eigen::MatrixXd M(r + 1, r + 1);
  Eigen::VectorXd rhs(r + 1);
  for (int l = 0; l <= r; ++l) {
    double known = 0;
    for (int k = 0; k <= r; ++k) known += a(k) * FallingFactorial(k, l);
    rhs(l) = (l == 0 ? 1.0 : 0.0) - known;
    for (int j = 0; j <= r; ++j) M(l, j) = FallingFactorial(r + 1 + j, l);
  }
  a.tail(r + 1) = M.fullPivLu().solve(rhs);
  return a;
}

}  // namespace

LandingProfile LandingProfile::Plan(const Eigen::VectorXd& Lambda, double w0, double max_duration) {
  LandingProfile best;
  const int r = static_cast<int>(Lambda.size());
  best.r_ = r;
  const double gap = 1 - Lambda(0);
  const double speed = r == 1 ? w0 : Lambda(1);
  if (!(r >= 1) || !Lambda.allFinite() || !std::isfinite(w0)) {
    best.message_ = "landing: the lambda chain is not finite";
    return best;
  }
  if (!(speed * gap > 0)) {
    best.message_ = "landing: lambda is not moving toward 1";
    return best;
  }
  const double T0 = std::fabs(gap / speed);
  std::vector<double> candidates;
  for (int k = -4; k <= 16; ++k) {
    const double T = T0 * std::pow(2.0, k / 4.0);
    if (T <= max_duration) candidates.push_back(T);
  }
  if (std::isfinite(max_duration)) {
    for (int k = 0; k <= 8; ++k) {
      const double T = max_duration * std::pow(2.0, -k / 4.0);
      if (T < T0 * std::pow(2.0, -1.0)) candidates.push_back(T);
    }
  }
  std::sort(candidates.begin(), candidates.end());
  constexpr int kSamples = 256;
  for (const double T : candidates) {
    const Eigen::VectorXd a = Coefficients(Lambda, w0, T);
    if (!a.allFinite()) continue;
    bool monotone = true;
    double max_w = 0;
    for (int i = 0; i <= kSamples && monotone; ++i) {
      const double sigma = static_cast<double>(i) / kSamples;
      monotone = gap * Derivative(a, sigma, 1) >= -1e-12 * std::fabs(gap);
      max_w = std::max(max_w, std::fabs(Derivative(a, sigma, r)) / std::pow(T, r));
    }
    if (!monotone) continue;
    if (!best.ok_ || max_w < 0.99 * best.max_w_) {
      best.ok_ = true;
      best.T_ = T;
      best.max_w_ = max_w;
      best.a_ = a;
    }
  }
  best.message_ = best.ok_ ? "landing planned" : "landing: no duration gives a monotone profile";
  return best;
}

double LandingProfile::Value(double s, int k) const {
  if (!ok_) return std::nan("");
  const double sigma = std::clamp(s / T_, 0.0, 1.0);
  return Derivative(a_, sigma, k) / std::pow(T_, k);
}

}  // namespace stabilis::homotopy
