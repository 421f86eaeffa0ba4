#include "stabilis/homotopy/internal/homotopy_loop.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace stabilis::homotopy::internal {

HomotopyLoop::HomotopyLoop(HomotopyController& controller, const model::Tape& plant,
                           const HomotopyRunOptions& options, int n_xi)
    : controller(&controller),
      plant(&plant),
      options(&options),
      n(controller.system().n()),
      m(controller.system().m()),
      nz(controller.system().nz()),
      r_max(controller.system().r_max()),
      n_xi(n_xi),
      plain_only(options.start_mode == ControlMode::kPlain),
      mode(plain_only ? ControlMode::kPlain : ControlMode::kHomotopy),
      u_max(options.u_max.size() == m
                ? options.u_max
                : Eigen::VectorXd::Constant(m, std::numeric_limits<double>::infinity())),
      plant_out_(plant.num_outputs(), 0.0),
      plant_work_(plant.workspace_size(), 0.0) {}

void HomotopyLoop::EvaluateAt(double t, const double* s, ControlMode at_mode) {
  x = Eigen::Map<const Eigen::VectorXd>(s, n);
  if (options->state_perturbation) {  // the controller measures x + n(t)
    if (options->perturbation_hold <= 0) dx = options->state_perturbation(t);
    x += dx;
  }
  z = Eigen::Map<const Eigen::VectorXd>(s + n, nz);
  L = Eigen::Map<const Eigen::VectorXd>(s + n + nz, r_max);
  if (n_xi > 0) xi = Eigen::Map<const Eigen::VectorXd>(s + n + nz + r_max, n_xi);
  const bool perturbed = static_cast<bool>(options->output_perturbation);
  if (perturbed) dy = options->output_perturbation(t);
  controller->Evaluate(t, x, z, L, at_mode, &landing, t_landing, perturbed ? &dy : nullptr, &eval,
                       n_xi > 0 ? &xi : nullptr);
}

double HomotopyLoop::URatio(const ControlEvaluation& e) const {
  if (e.status != ControlStatus::kOk) return std::numeric_limits<double>::infinity();
  double ratio = 0;
  for (int i = 0; i < m; ++i) {
    if (std::isfinite(u_max(i))) ratio = std::max(ratio, std::fabs(e.control(i)) / u_max(i));
  }
  return ratio;
}

void HomotopyLoop::EvaluatePlainAt(double t, const double* s) {
  s_plain_.assign(s, s + n + nz + r_max + n_xi);
  s_plain_[static_cast<size_t>(n + nz)] = 1;
  for (int l = 1; l < r_max; ++l) s_plain_[static_cast<size_t>(n + nz + l)] = 0;
  ControlEvaluation keep = eval;
  EvaluateAt(t, s_plain_.data(), ControlMode::kPlain);
  std::swap(plain, eval);
  eval = std::move(keep);
}

void HomotopyLoop::EvaluatePlant(const double* s) {
  plant->Evaluate(s, plant_out_.data(), plant_work_.data());
}

double HomotopyLoop::PlantDerivative(int k, const Eigen::VectorXd& control) const {
  double xdot = plant_out_[static_cast<size_t>(k)];
  for (int i = 0; i < m; ++i) xdot += plant_out_[static_cast<size_t>(n + k * m + i)] * control(i);
  return xdot;
}

Eigen::Map<const Eigen::VectorXd> HomotopyLoop::PlantOutput() const {
  return Eigen::Map<const Eigen::VectorXd>(plant_out_.data() + n + n * m, m);
}

bool HomotopyLoop::Rhs(double t, const double* s, double* ds) {
  EvaluateAt(t, s, mode);
  if (eval.status != ControlStatus::kOk) {
    last_failure = eval.status;
    return false;  // recoverable: CVODE retries with a smaller step
  }
  EvaluatePlant(s);
  for (int k = 0; k < n; ++k) ds[k] = PlantDerivative(k, eval.control);
  controller->system().ControllerDerivative(z, L, eval.control, &z_dot, &L_dot);
  if (mode == ControlMode::kPlain) L_dot.setZero();  // λ ≡ 1, derivatives 0
  for (int k = 0; k < nz; ++k) ds[n + k] = z_dot(k);
  for (int l = 0; l < r_max; ++l) ds[n + nz + l] = L_dot(l);
  const HomotopySystem& hs = controller->system();
  for (int j = 0; j < n_xi; ++j) ds[n + nz + r_max + j] = eval.H(hs.z_index(j, 0));  // ξ' = H^(0)
  for (int k = 0; k < dimension(); ++k) {
    if (!std::isfinite(ds[k])) {
      last_failure = ControlStatus::kNonFinite;
      return false;
    }
  }
  return true;
}

bool HomotopyLoop::Roots(double t, const double* s, double* g) {
  const SwitchingOptions& sw = options->switching;
  if (mode == ControlMode::kHomotopy) {
    const double lambda = s[n + nz];
    g[0] = lambda;
    g[1] = lambda - (1 - sw.landing_band);
    g[2] = lambda - (1 + sw.landing_band);
    return true;
  }
  EvaluateAt(t, s, mode);
  const double threshold = plain_only ? sw.singular_conditioning : sw.leave_conditioning;
  g[0] = eval.conditioning - threshold;
  if (mode == ControlMode::kLanding) EvaluatePlainAt(t, s);
  const ControlEvaluation& bounded = mode == ControlMode::kLanding ? plain : eval;
  for (int i = 0; i < m; ++i) {
    const double u = bounded.control(i);
    g[1 + i] = plain_only || !std::isfinite(u_max(i)) ? 1.0
               : std::isfinite(u)                     ? u_max(i) - std::fabs(u)
                                                      : -1.0;
  }
  return true;
}

void HomotopyLoop::RootDirections(int* direction) const {
  for (int i = 0; i < num_roots(); ++i) direction[i] = -1;
  if (mode == ControlMode::kHomotopy) direction[1] = +1;
}

}  // namespace stabilis::homotopy::internal
