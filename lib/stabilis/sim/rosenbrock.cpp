#include "stabilis/sim/rosenbrock.hpp"

#include "stabilis/model/error.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace stabilis::sim {
namespace {

// Hairer's rodas.f, METH = 1 (Hairer & Wanner §IV.7, Table 7.2): a_ij and c_ij of the
// transformed stages; a_6j = (a_5j, 1) and the solution weights m = (a_5j, 1, 1).
constexpr double a21 = 1.544000000000000;
constexpr double a31 = 0.9466785280815826, a32 = 0.2557011698983284;
constexpr double a41 = 3.314825187068521, a42 = 2.896124015972201, a43 = 0.9986419139977817;
constexpr double a51 = 1.221224509226641, a52 = 6.019134481288629, a53 = 12.53708332932087,
                 a54 = -0.6878860361058950;
constexpr double c21 = -5.668800000000000;
constexpr double c31 = -2.430093356833875, c32 = -0.2063599157091915;
constexpr double c41 = -0.1073529058151375, c42 = -9.594562251023355, c43 = -20.47028614809616;
constexpr double c51 = 7.496443313967647, c52 = -10.24680431464352, c53 = -33.99990352819905,
                 c54 = 11.70890893206160;
constexpr double c61 = 8.083246795921522, c62 = -7.981132988064893, c63 = -31.52159432874371,
                 c64 = 16.31930543123136, c65 = -6.058818238834054;

// Step-size controller (rodas.f defaults): safety factor and the bounds of h_new / h.
constexpr double kSafety = 0.9;
constexpr double kMinRatio = 0.2, kMaxRatio = 6.0;
constexpr double kRhsFailureRatio = 0.25;

bool AllFinite(const Eigen::VectorXd& v) { return v.allFinite(); }

}  // namespace

bool RosenbrockOptions::IsValid(int size, std::string* error) const {
  if (!(rtol > 0) || rtol >= 1) {
    *error = fmt::format("rtol = {} must be in (0, 1)", rtol);
    return false;
  }
  if (atol.size() != size) {
    *error = fmt::format("atol has {} entries for {} components", atol.size(), size);
    return false;
  }
  for (int i = 0; i < size; ++i) {
    if (!(atol(i) > 0) || !std::isfinite(atol(i))) {
      *error = fmt::format("atol[{}] = {} must be > 0 and finite", i, atol(i));
      return false;
    }
  }
  if (max_steps < 1) {
    *error = fmt::format("max_steps = {} must be >= 1", max_steps);
    return false;
  }
  return true;
}

std::string Rodas4::StatusToString(Status status) {
  switch (status) {
    case Status::kOk: return "ok";
    case Status::kStepSizeUnderflow: return "step size underflow";
    case Status::kTooManySteps: return "too many steps";
    case Status::kRhsNotFinite: return "the right-hand side is not finite at the current state";
  }
  return "?";
}

Rodas4::Rodas4(int size, const RosenbrockOptions& options)
    : n_(size), o_(options), J_(size, size), W_(size, size), lu_(size), f0_(size), stage_(size), rhs_(size),
      y_new_(size) {
  std::string error;
  if (size < 1 || !o_.IsValid(size, &error)) {
    throw PreconditionError("Rodas4: " + (size < 1 ? fmt::format("size = {} must be >= 1", size) : error));
  }
  for (auto& u : u_) u.resize(size);
}

// x = W⁻¹ b from P W = L U: x = P b, then L and U substitutions in place. Plain loops over the
// factors: at N ≈ 7 Eigen's general triangular solver costs about four times as much.
void Rodas4::Solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) const {
  const Eigen::MatrixXd& LU = lu_.matrixLU();
  const auto& p = lu_.permutationP().indices();
  for (int i = 0; i < n_; ++i) x(p(i)) = b(i);
  for (int i = 1; i < n_; ++i) {
    double v = x(i);
    for (int k = 0; k < i; ++k) v -= LU(i, k) * x(k);
    x(i) = v;
  }
  for (int i = n_ - 1; i >= 0; --i) {
    double v = x(i);
    for (int k = i + 1; k < n_; ++k) v -= LU(i, k) * x(k);
    x(i) = v / LU(i, i);
  }
}

double RosenbrockOptions::ErrorNorm(const double* y0, const double* y1, const double* e) const {
  const int n = static_cast<int>(atol.size());
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    const double s = atol(i) + rtol * std::max(std::fabs(y0[i]), std::fabs(y1[i]));
    const double r = e[i] / s;
    sum += r * r;
  }
  return std::sqrt(sum / n);
}

// h₀ = 0.01 ‖y‖ / ‖F(y)‖ in the error norm's weights (Hairer & Wanner I, §II.4, first part of
// HINIT); the controller corrects a poor guess within a few steps.
double Rodas4::InitialStep(RosenbrockSystem& system, const double* y, double span) {
  ++stats_.rhs_evaluations;
  if (!system.Rhs(y, f0_.data())) return 1e-6 * span;
  double d0 = 0, d1 = 0;
  for (int i = 0; i < n_; ++i) {
    const double s = o_.atol(i) + o_.rtol * std::fabs(y[i]);
    d0 += (y[i] / s) * (y[i] / s);
    d1 += (f0_(i) / s) * (f0_(i) / s);
  }
  d0 = std::sqrt(d0 / n_);
  d1 = std::sqrt(d1 / n_);
  const double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
  return std::min(h0, span);
}

Rodas4::Status Rodas4::Integrate(RosenbrockSystem& system, double t, double t_end, double* y, double* h,
                                 double* t_reached) {
  Eigen::Map<Eigen::VectorXd> y0(y, n_);
  bool have_f0 = false, have_jacobian = false;  // F(y₀), J(y₀) stay valid across rejections
  double h_prop = *h;
  if (!(h_prop > 0)) {
    h_prop = InitialStep(system, y, t_end - t);
    have_f0 = AllFinite(f0_);
  }
  bool rejected_last = false;
  Status status = Status::kOk;
  while (t < t_end) {
    if (stats_.steps + stats_.rejected >= o_.max_steps) {
      status = Status::kTooManySteps;
      break;
    }
    // Land exactly on t_end; split a remainder of less than two steps evenly.
    const double remaining = t_end - t;
    double hs = h_prop;
    bool lands = false;
    if (1.0001 * hs >= remaining) {
      hs = remaining;
      lands = true;
    } else if (2 * hs > remaining) {
      hs = remaining / 2;
    }
    const bool clipped = hs < h_prop;
    if (hs <= 16 * std::numeric_limits<double>::epsilon() * std::max(std::fabs(t), std::fabs(t_end))) {
      status = Status::kStepSizeUnderflow;
      break;
    }

    bool finite = true;
    if (!have_f0) {
      ++stats_.rhs_evaluations;
      finite = system.Rhs(y, f0_.data());
      have_f0 = true;
      if (!finite) {  // F is not finite at an accepted point: no step size can help
        status = Status::kRhsNotFinite;
        break;
      }
    }
    if (!have_jacobian) {
      system.Jacobian(y, J_);
      ++stats_.jacobian_evaluations;
      have_jacobian = true;
    }
    W_ = -J_;
    W_.diagonal().array() += 1.0 / (hs * kGamma);
    lu_.compute(W_);
    ++stats_.factorizations;
    const double inv_h = 1.0 / hs;
    auto stage = [&](int i) {  // u_i = W⁻¹ rhs_, rhs_ = F(stage_) + (Σ c_ij u_j) / h set by the caller
      Solve(rhs_, u_[i]);
    };
    auto f = [&]() {
      ++stats_.rhs_evaluations;
      return system.Rhs(stage_.data(), rhs_.data());
    };

    rhs_ = f0_;
    stage(0);
    stage_ = y0 + a21 * u_[0];
    finite = f();
    if (finite) {
      rhs_ += (c21 * inv_h) * u_[0];
      stage(1);
      stage_ = y0 + a31 * u_[0] + a32 * u_[1];
      finite = f();
    }
    if (finite) {
      rhs_ += inv_h * (c31 * u_[0] + c32 * u_[1]);
      stage(2);
      stage_ = y0 + a41 * u_[0] + a42 * u_[1] + a43 * u_[2];
      finite = f();
    }
    if (finite) {
      rhs_ += inv_h * (c41 * u_[0] + c42 * u_[1] + c43 * u_[2]);
      stage(3);
      stage_ = y0 + a51 * u_[0] + a52 * u_[1] + a53 * u_[2] + a54 * u_[3];
      finite = f();
    }
    if (finite) {
      rhs_ += inv_h * (c51 * u_[0] + c52 * u_[1] + c53 * u_[2] + c54 * u_[3]);
      stage(4);
      stage_ += u_[4];  // ŷ₁, the embedded order-3 solution
      finite = f();
    }
    double err = std::numeric_limits<double>::infinity();
    if (finite) {
      rhs_ += inv_h * (c61 * u_[0] + c62 * u_[1] + c63 * u_[2] + c64 * u_[3] + c65 * u_[4]);
      stage(5);
      y_new_ = stage_ + u_[5];
      if (AllFinite(y_new_)) err = o_.ErrorNorm(y, y_new_.data(), u_[5].data());
    }

    if (!finite || !std::isfinite(err)) {  // F not finite in a stage, or a singular W
      ++stats_.rejected;
      h_prop = hs * kRhsFailureRatio;
      rejected_last = true;
      continue;
    }
    const double raw = err > 0 ? kSafety * std::pow(err, -0.25) : kMaxRatio;
    double ratio = std::clamp(raw, kMinRatio, kMaxRatio);
    if (err <= 1) {
      if (have_accepted_) {  // Gustafsson's predictive controller (Hairer & Wanner §IV.8 (8.21))
        const double gus = (h_accepted_ / hs) * std::pow(err * err / err_accepted_, 0.25) / kSafety;
        ratio = std::min(ratio, 1.0 / std::clamp(gus, 1.0 / kMaxRatio, 1.0 / kMinRatio));
      }
      h_accepted_ = hs;
      err_accepted_ = std::max(1e-2, err);
      have_accepted_ = true;
      if (rejected_last) ratio = std::min(ratio, 1.0);
      double h_next = hs * ratio;
      // A step clipped to a stop says nothing against the longer proposal when its error
      // extrapolates (err ∝ h⁴) to an acceptable one there.
      if (clipped) h_next = std::max(h_next, std::min(h_prop, hs * raw));
      h_prop = h_next;
      y0 = y_new_;
      t = lands ? t_end : t + hs;
      ++stats_.steps;
      rejected_last = false;
      have_f0 = have_jacobian = false;
    } else {
      ++stats_.rejected;
      h_prop = hs * std::min(ratio, 1.0);
      rejected_last = true;
    }
  }
  *h = h_prop;
  *t_reached = t;
  return status;
}

}  // namespace stabilis::sim
