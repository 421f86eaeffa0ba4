#include "stabilis/homotopy/homotopy_controller.hpp"

#include "stabilis/model/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace stabilis::homotopy {
namespace {

constexpr double kNotANumber = std::numeric_limits<double>::quiet_NaN();
constexpr double kSingularConditioning = 1e-14;  // c(A_u) at or below: no square solve

}  // namespace

const char* ControlModeToString(ControlMode mode) {
  switch (mode) {
    case ControlMode::kHomotopy:
      return "homotopy";
    case ControlMode::kLanding:
      return "landing";
    case ControlMode::kPlain:
      return "plain";
  }
  return "unknown";
}

const char* ControlStatusToString(ControlStatus status) {
  switch (status) {
    case ControlStatus::kOk:
      return "ok";
    case ControlStatus::kRankDeficient:
      return "rank_deficient";
    case ControlStatus::kSingularSquare:
      return "singular_square";
    case ControlStatus::kNonFinite:
      return "non_finite";
  }
  return "unknown";
}

bool ControllerParameters::IsValid(int r_max, std::string* error) const {
  auto bad = [&](const std::string& what) {
    if (error) *error = "ControllerParameters: " + what;
    return false;
  };
  if (!(alpha > 0) || !std::isfinite(alpha)) {
    return bad("alpha = " + std::to_string(alpha) + " must be > 0 and finite");
  }
  if (static_cast<int>(outer_gain.size()) != r_max) {
    return bad("outer_gain has " + std::to_string(outer_gain.size()) +
               " entries, r_max = " + std::to_string(r_max));
  }
  for (double c : outer_gain) {
    if (!std::isfinite(c)) return bad("outer_gain entries must be finite");
  }
  if (!(outer_integral_gain >= 0) || !std::isfinite(outer_integral_gain)) {
    return bad("outer_integral_gain = " + std::to_string(outer_integral_gain) + " must be >= 0 and finite");
  }
  if (!(sigma_ref > 0) || !std::isfinite(sigma_ref)) {
    return bad("sigma_ref = " + std::to_string(sigma_ref) + " must be > 0 and finite");
  }
  std::string inner;
  if (!kernel.IsValid(&inner)) return bad(inner);
  return true;
}

double Conditioning(const Eigen::MatrixXd& M, double sigma_ref) {
  if (!M.allFinite()) return 0;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(M);
  const Eigen::VectorXd& s = svd.singularValues();
  return s(s.size() - 1) / std::max(s(0), sigma_ref);
}

HomotopyController::HomotopyController(HomotopySystem* system,
                                       const ControllerParameters& parameters)
    : system_(system), parameters_(parameters) {
  std::string error;
  if (system == nullptr) throw PreconditionError("HomotopyController: no system");
  if (!parameters.IsValid(system->r_max(), &error)) {
    throw PreconditionError("HomotopyController: " + error);
  }
}

void HomotopyController::Evaluate(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& z,
                                  const Eigen::VectorXd& Lambda, ControlMode mode,
                                  const LandingProfile* landing, double t_landing,
                                  const Eigen::VectorXd* dy, ControlEvaluation* out,
                                  const Eigen::VectorXd* xi) {
  HomotopySystem& hs = *system_;
  const int m = hs.m(), r_max = hs.r_max();
  ControlEvaluation& e = *out;
  e.mode = mode;
  e.status = ControlStatus::kOk;
  hs.Evaluate(x, z, Lambda, &e.A, &e.B, &e.H);
  if (dy != nullptr) {  // the controller measures y + Δy (see the header)
    for (int j = 0; j < m; ++j) {
      const int r = hs.r()[static_cast<size_t>(j)];
      e.H(hs.z_index(j, 0)) += Lambda(0) * (*dy)(j);
      for (int k = 1; k < r; ++k) e.H(hs.z_index(j, k)) += Lambda(k) * (*dy)(j);
      if (r == r_max) {
        e.A(j, m) += (*dy)(j);
      } else {
        e.B(j) += Lambda(r) * (*dy)(j);
      }
    }
  }
  e.v.resize(m);
  for (int j = 0; j < m; ++j) {
    double vj = 0;
    for (int k = 0; k < hs.r()[static_cast<size_t>(j)]; ++k) {
      vj -= parameters_.outer_gain[static_cast<size_t>(k)] * e.H(hs.z_index(j, k));
    }
    if (xi != nullptr && parameters_.outer_integral_gain != 0) vj -= parameters_.outer_integral_gain * (*xi)(j);
    e.v(j) = vj;
  }
  e.control = Eigen::VectorXd::Constant(m + 1, kNotANumber);
  e.law_residual = kNotANumber;
  e.det_oriented = kNotANumber;
  if (!e.A.allFinite() || !e.B.allFinite() || !e.H.allFinite()) {
    e.status = ControlStatus::kNonFinite;
    e.kernel = ComputeKernelDirection(e.A, parameters_.kernel);
    e.conditioning = 0;
    return;
  }
  const Eigen::MatrixXd A_u = e.A.leftCols(m);
  e.conditioning = Conditioning(A_u, parameters_.sigma_ref);
  e.kernel = ComputeKernelDirection(e.A, parameters_.kernel);
  if (e.kernel.status == KernelStatus::kOk) {
    Eigen::MatrixXd bordered(m + 1, m + 1);
    bordered << e.A, e.kernel.tau.transpose();
    e.det_oriented = bordered.determinant();
  }

  if (mode == ControlMode::kHomotopy) {
    if (e.kernel.status != KernelStatus::kOk) {
      e.status = e.kernel.status == KernelStatus::kNonFinite ? ControlStatus::kNonFinite
                                                             : ControlStatus::kRankDeficient;
      return;
    }
    e.control = parameters_.alpha * e.kernel.tau + PseudoInverseTerm(e.A, e.v - e.B);
  } else {
    if (e.conditioning <= kSingularConditioning) {
      e.status = ControlStatus::kSingularSquare;
      return;
    }
    double w = 0;
    if (mode == ControlMode::kLanding) w = landing->Value(t - t_landing, r_max);
    e.control.head(m) = A_u.partialPivLu().solve(e.v - e.B - e.A.col(m) * w);
    e.control(m) = w;
    if (!e.control.allFinite()) {
      e.status = ControlStatus::kNonFinite;
      return;
    }
  }
  const double scale =
      std::max({e.v.lpNorm<Eigen::Infinity>(), e.B.lpNorm<Eigen::Infinity>(),
                e.A.lpNorm<Eigen::Infinity>() * e.control.lpNorm<Eigen::Infinity>(),
                std::numeric_limits<double>::min()});
  e.law_residual = (e.A * e.control + e.B - e.v).lpNorm<Eigen::Infinity>() / scale;
}

}  // namespace stabilis::homotopy
