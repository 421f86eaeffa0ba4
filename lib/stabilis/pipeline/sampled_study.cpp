#include "stabilis/pipeline/sampled_study.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <fmt/core.h>

#include "stabilis/pipeline/simulate_stage.hpp"
#include "stabilis/sim/closed_loop.hpp"
#include "stabilis/sim/controller.hpp"
#include "stabilis/sim/simulation_spec.hpp"

namespace stabilis::pipeline {
namespace {


sim::RuntimeStateFeedback ControllerAt(const report::DesignArtifact& d, double Ts) {
  const report::DesignLimits limits = d.LimitsOrNone();
  return sim::RuntimeStateFeedback({d.controller.K, d.x_star, d.u_star, limits.u_min, limits.u_max, limits.rate_limit, Ts});
}

}  // namespace

SampledStudy StudySampledLoop(const LoadedPlant& p, const report::DesignArtifact& d,
                              const certify::SampledCertificate& s, int runs) {
  SampledStudy out;
  const int n = p.spec.n();
  const sim::ClosedLoopSimulator simulator(*p.model, d.x_star);
  const std::optional<sim::SimulationSpec> spec = sim::ReadSimulationSpec(p.spec);
  sim::SimulationOptions options = spec ? spec->options : sim::SimulationOptions();
  options.input = {};
  options.state = {};
  options.record = true;
  options.max_steps = 50000000;  // a breakpoint every period

  // A start on ∂Ω_c (the sampled ellipsoid) in a seeded direction; the noise-free runs use the first.
  std::mt19937_64 rng(1);
  std::normal_distribution<double> normal;
  auto boundary_start = [&](Eigen::VectorXd* e) {
    for (int k = 0; k < n; ++k) (*e)(k) = normal(rng);
    *e *= std::sqrt(s.region_c / e->dot(s.R * *e)) * (1 - 1e-6);
  };
  // Without an R (no solution at this Ts) the noise-free runs start from the simulation's x0, or a
  // small step in every state.
  Eigen::VectorXd e0(n);
  if (s.R.rows() == n && s.region_c > 0) {
    boundary_start(&e0);
  } else if (spec && spec->x0.size() == n && (spec->x0 - d.x_star).norm() > 0) {
    e0 = spec->x0 - d.x_star;
  } else {
    e0 = Eigen::VectorXd::Constant(n, 1e-3);
  }

  if (s.certified) {
    out.checked = true;
    sim::SimulationOptions o = options;
    o.output_step = s.sample_period / 4;
    // The box after the descent is checked where the integrator resolves it; then the runs last
    // through the descent and 50 periods more.
    out.box_checked = s.final_box.size() == n && s.final_box.minCoeff() > 1e3 * o.atol;
    if (out.box_checked) o.t_final = std::max(o.t_final, s.finite_time + 50 * s.sample_period);
    out.t_final = o.t_final;
    out.disturbances = UseCertifiedDisturbances(p.spec, spec, s.sample_period, ", held one period", &o);
    for (int run = 0; run < runs; ++run) {
      Eigen::VectorXd e(n);
      if (run == 0) e = e0; else boundary_start(&e);
      sim::RuntimeStateFeedback controller = ControllerAt(d, s.sample_period);
      const sim::SimulationResult r = simulator.Run(controller, d.x_star + e, o, 1000 + static_cast<std::uint64_t>(run));
      ++out.runs;
      if (r.status != sim::SimulationResult::Status::kOk && out.failure.empty()) out.failure = r.message;
      bool inside = r.status == sim::SimulationResult::Status::kOk;
      const sim::Trajectory& tr = r.trajectory;
      for (std::size_t k = 0; k < tr.size() && inside; ++k) {
        Eigen::VectorXd ek(n);
        for (int i = 0; i < n; ++i) ek(i) = tr.X(k, i) - d.x_star(i);
        if (k % 4 == 0 && k > 0) {  // the start lies on the boundary by construction
          const double level = ek.dot(s.R * ek) / s.region_c;
          out.max_level_ratio = std::max(out.max_level_ratio, level);
          inside = level <= 1 + 1e-9;
        }
        // After the descent, at every recorded instant (a hold that starts at or after finite_time).
        if (out.box_checked && tr.t[k] >= s.finite_time + s.sample_period * (1 + 1e-9)) {
          for (int i = 0; i < n; ++i) {
            const double ratio = std::abs(ek(i)) / s.final_box(i);
            out.max_box_ratio = std::max(out.max_box_ratio, ratio);
            inside = inside && ratio <= 1 + 1e-9;
          }
        }
      }
      out.held += inside;
    }
  }

  // The period at which the noise-free loop stops converging.
  // Converging: the run neither diverges nor fails, and ‖e‖ at its end is below both its start and
  // its value at half time (so a mode near the stability limit, decaying slowly, still counts).
  auto converges = [&](double Ts) {
    sim::SimulationOptions o = options;
    o.record = false;
    o.t_final = std::max(options.t_final, 2000 * Ts);
    auto end_error = [&](double t_final) {
      o.t_final = t_final;
      sim::RuntimeStateFeedback controller = ControllerAt(d, Ts);
      const sim::SimulationResult r = simulator.Run(controller, d.x_star + e0, o, 1);
      return r.status == sim::SimulationResult::Status::kOk ? (r.x_end - d.x_star).norm()
                                                            : std::numeric_limits<double>::infinity();
    };
    const double full = o.t_final;
    const double half_error = end_error(0.5 * full), end = end_error(full);
    return std::isfinite(end) && end < half_error && end < e0.norm();
  };
  double lo = s.largest_sample_period > 0 ? s.largest_sample_period : s.sample_period;
  if (!converges(lo)) return out;
  const double start = lo;
  double hi = 2 * lo;
  while (hi < 1e3 * start && converges(hi)) lo = hi, hi *= 2;
  if (hi >= 1e3 * start) return out;
  while (hi / lo > 1.01) {
    const double mid = std::sqrt(lo * hi);
    (converges(mid) ? lo : hi) = mid;
  }
  out.converging_period = lo;
  out.diverging_period = hi;
  if (s.largest_sample_period > 0) out.ratio = s.largest_sample_period / hi;
  return out;
}

}  // namespace stabilis::pipeline
