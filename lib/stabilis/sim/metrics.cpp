#include "stabilis/sim/metrics.hpp"

#include <cmath>

namespace stabilis::sim {

RunMetrics ComputeMetrics(const SimulationResult& run, const Eigen::VectorXd& x_star,
                          const MetricsOptions& options, const CertificateClaim* claim) {
  RunMetrics m;
  m.rmse = run.rmse;
  m.max_abs_u = run.max_abs_u;
  const Trajectory& tr = run.trajectory;
  const int n = tr.n;
  if (tr.size() == 0) return m;
  Eigen::VectorXd e0(n), e(n);
  for (int i = 0; i < n; ++i) e0(i) = tr.X(0, i) - x_star(i);
  const double band = options.settling_band * e0.norm();
  m.settled = run.status == SimulationResult::Status::kOk;
  m.settling_time = 0;
  double overshoot = 0;
  const bool check = claim && claim->certified && claim->c > 0;
  if (check) {
    m.initial_in_region = e0.dot(claim->R * e0) <= claim->c;
    m.claim_checked = m.initial_in_region;
  }
  const double e0_sq = e0.squaredNorm();
  for (size_t k = 0; k < tr.size(); ++k) {
    for (int i = 0; i < n; ++i) {
      e(i) = tr.X(k, i) - x_star(i);
      if (e0(i) != 0) overshoot = std::max(overshoot, -std::copysign(1.0, e0(i)) * e(i) / std::fabs(e0(i)));
    }
    if (e.norm() > band) m.settling_time = k + 1 < tr.size() ? tr.t[k + 1] : tr.t[k];
    if (m.claim_checked) {
      m.max_region_level = std::max(m.max_region_level, e.dot(claim->R * e) / claim->c);
      const double envelope = claim->mu * std::exp(-claim->phi * tr.t[k]) * e0_sq + claim->eps;
      m.max_envelope_ratio = std::max(m.max_envelope_ratio, e.squaredNorm() / envelope);
    }
  }
  if (m.settling_time >= tr.t.back() && e.norm() > band) m.settled = false;
  if (!m.settled) m.settling_time = tr.t.back();
  m.overshoot_percent = 100 * overshoot;
  m.claim_held = m.claim_checked && m.max_region_level <= 1 && m.max_envelope_ratio <= 1;
  return m;
}

}  // namespace stabilis::sim
