#include "stabilis/sim/controller.hpp"

#include "stabilis/model/error.hpp"

#include <fmt/core.h>

#include <cmath>
#include <stdexcept>

#include "stabilis/runtime/fault.hpp"
#include "stabilis/runtime/state_feedback.hpp"

namespace stabilis::sim {
namespace {

std::vector<double> Copy(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

}  // namespace

RuntimeStateFeedback::RuntimeStateFeedback(const StateFeedbackData& d)
    : n_(static_cast<int>(d.K.cols())), m_(static_cast<int>(d.K.rows())), ts_(d.sample_period) {
  if (d.x_star.size() != n_ || d.u_star.size() != m_ || d.u_min.size() != m_ || d.u_max.size() != m_ ||
      d.rate_limit.size() != m_) {
    throw PreconditionError("RuntimeStateFeedback: sizes of x*, u*, limits do not match K");
  }
  K_.resize(static_cast<size_t>(n_) * m_);
  for (int i = 0; i < m_; ++i)
    for (int j = 0; j < n_; ++j) K_[static_cast<size_t>(i) * n_ + j] = d.K(i, j);
  x_star_ = Copy(d.x_star);
  u_star_ = Copy(d.u_star);
  u_min_ = Copy(d.u_min);
  u_max_ = Copy(d.u_max);
  rate_ = Copy(d.rate_limit);
  const runtime::StateFeedbackView view{K_.data(), x_star_.data(), u_star_.data(), u_min_.data(),
                                        u_max_.data(), rate_.data(), ts_, n_, m_};
  if (!runtime::IsValid(view)) {
    throw PreconditionError(
        "RuntimeStateFeedback: the design is not valid for the runtime (non-finite gains or operating "
        "point, u_min > u_max, or rate limits without a sample period)");
  }
  Reset();
}

void RuntimeStateFeedback::Reset() {
  last_.resize(static_cast<size_t>(m_));
  for (int i = 0; i < m_; ++i) last_[i] = std::fmin(std::fmax(u_star_[i], u_min_[i]), u_max_[i]);
}

unsigned RuntimeStateFeedback::Update(const double* x, double* u) {
  const runtime::StateFeedbackView view{K_.data(), x_star_.data(), u_star_.data(), u_min_.data(),
                                        u_max_.data(), rate_.data(), ts_, n_, m_};
  return runtime::StateFeedbackStep(view, x, last_.data(), u);
}

void RuntimeStateFeedback::Jacobian(const double* x, double* dudx) const {
  for (int i = 0; i < m_; ++i) {
    double raw = u_star_[i];
    for (int j = 0; j < n_; ++j) raw -= K_[static_cast<size_t>(i) * n_ + j] * (x[j] - x_star_[j]);
    const bool active = raw < u_min_[i] || raw > u_max_[i];
    for (int j = 0; j < n_; ++j) dudx[i * n_ + j] = active ? 0.0 : -K_[static_cast<size_t>(i) * n_ + j];
  }
}

std::unique_ptr<Controller> RuntimeStateFeedback::Clone() const {
  auto c = std::make_unique<RuntimeStateFeedback>(*this);
  c->Reset();
  return c;
}

std::string RuntimeStateFeedback::Describe(const std::string& time_unit) const {
  return ts_ > 0 ? fmt::format(
                       "runtime state feedback u = u* - K(x - x*), sampled every {:g} {} "
                       "(zero-order hold)",
                       ts_, time_unit)
                 : "runtime state feedback u = u* - K(x - x*), continuous";
}

SlidingModeController::SlidingModeController(const SlidingModeData& d) : d_(d) {
  const auto m = d.C.rows(), n = d.C.cols();
  if (d.rho.size() != m || d.phi.size() != m || d.x_star.size() != n || d.u_star.size() != m ||
      d.u_min.size() != m || d.u_max.size() != m) {
    throw PreconditionError("SlidingModeController: sizes do not match the surface matrix");
  }
  for (Eigen::Index j = 0; j < m; ++j) {
    if (!(d.rho(j) > 0) || !(d.phi(j) > 0) || !std::isfinite(d.rho(j)) || !std::isfinite(d.phi(j))) {
      throw PreconditionError("SlidingModeController: rho and phi must be finite and > 0");
    }
  }
}

unsigned SlidingModeController::Update(const double* x, double* u) {
  const int nn = n(), mm = m();
  unsigned faults = runtime::kFaultNone;
  for (int j = 0; j < mm; ++j) {
    double s = 0;
    for (int i = 0; i < nn; ++i) s += d_.C(j, i) * (x[i] - d_.x_star(i));
    const double z = std::fmax(-1.0, std::fmin(1.0, s / d_.phi(j)));
    const double raw = d_.u_star(j) - d_.rho(j) * z;
    u[j] = std::fmin(std::fmax(raw, d_.u_min(j)), d_.u_max(j));
    if (u[j] != raw) faults |= runtime::kFaultSaturated;
    if (!std::isfinite(s)) {
      u[j] = d_.u_star(j);
      faults |= runtime::kFaultNonFiniteInput;
    }
  }
  return faults;
}

void SlidingModeController::Jacobian(const double* x, double* dudx) const {
  const int nn = n(), mm = m();
  for (int j = 0; j < mm; ++j) {
    double s = 0;
    for (int i = 0; i < nn; ++i) s += d_.C(j, i) * (x[i] - d_.x_star(i));
    const double raw = d_.u_star(j) - d_.rho(j) * std::fmax(-1.0, std::fmin(1.0, s / d_.phi(j)));
    const bool linear = std::fabs(s) < d_.phi(j) && raw >= d_.u_min(j) && raw <= d_.u_max(j);
    for (int i = 0; i < nn; ++i) dudx[j * nn + i] = linear ? -d_.rho(j) / d_.phi(j) * d_.C(j, i) : 0.0;
  }
}

std::unique_ptr<Controller> SlidingModeController::Clone() const {
  return std::make_unique<SlidingModeController>(*this);
}

std::string SlidingModeController::Describe(const std::string&) const {
  return "boundary-layer sliding mode u_j = u*_j - rho_j sat(s_j/Phi_j), s = C (x - x*)";
}

}  // namespace stabilis::sim
