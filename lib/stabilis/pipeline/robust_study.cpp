#include "stabilis/pipeline/robust_study.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "stabilis/certify/moving_equilibrium.hpp"
#include "stabilis/model/plant_model.hpp"
#include "stabilis/pipeline/design_stage.hpp"
#include "stabilis/pipeline/simulate_stage.hpp"
#include "stabilis/sim/closed_loop.hpp"
#include "stabilis/sim/controller.hpp"
#include "stabilis/sim/simulation_spec.hpp"

namespace stabilis::pipeline {
RobustStudy StudyRobustLoop(const LoadedPlant& p, const report::DesignArtifact& d, const certify::Certificate& c,
                            int random_draws) {
  RobustStudy out;
  if (!c.certified || !c.robust || !(c.region_c > 0) || !std::isfinite(c.region_c)) return out;
  const int n = p.spec.n();
  const certify::ParameterBox& box = c.robust->box;
  const int k = box.size();
  // The draws, strictly inside the box's doubles (its ends were rounded outward by an ulp).
  std::vector<Eigen::VectorXd> draws;
  const Eigen::VectorXd lo = box.lower + 1e-12 * (box.upper - box.lower);
  const Eigen::VectorXd hi = box.upper - 1e-12 * (box.upper - box.lower);
  const long vertices = std::min(1L << std::min(k, 6), 64L);
  for (long v = 0; v < vertices; ++v) {
    Eigen::VectorXd q = lo;
    for (int i = 0; i < k; ++i)
      if ((v >> i) & 1) q(i) = hi(i);
    draws.push_back(q);
  }
  out.vertices = static_cast<int>(draws.size());
  Eigen::VectorXd tightest = c.robust->linear.worst_point;
  if (tightest.size() == k) {
    tightest = tightest.cwiseMax(lo).cwiseMin(hi);
    draws.push_back(tightest);
    out.tightest_point = tightest;
  }
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> unit(0, 1);
  std::normal_distribution<double> normal;
  for (int r = 0; r < random_draws; ++r) {
    Eigen::VectorXd q(k);
    for (int i = 0; i < k; ++i) q(i) = lo(i) + unit(rng) * (hi(i) - lo(i));
    draws.push_back(q);
  }

  const std::optional<sim::SimulationSpec> spec = sim::ReadSimulationSpec(p.spec);
  sim::SimulationOptions o = spec ? spec->options : sim::SimulationOptions();
  o.input = {};
  o.state = {};
  o.record = true;
  out.box_checked = c.final_box.size() == n && c.final_box.minCoeff() > 1e3 * o.atol;
  if (out.box_checked) o.t_final = std::max(o.t_final, 1.5 * c.finite_time);
  out.t_final = o.t_final;
  const double hold = spec && spec->options.state.active() ? spec->options.state.hold : o.output_step;
  out.disturbances = UseCertifiedDisturbances(p.spec, spec, hold, "", &o);
  const report::DesignLimits limits = d.LimitsOrNone();
  // The moving form's claim is about x − x_e(p): each run starts from x_e(p) + e and is measured
  // against x_e(p) (Newton's, in floating point, as every simulated number is).
  std::optional<certify::LoopEquilibrium> moving;
  if (c.robust->equilibrium) {
    design::Design gains;
    gains.K = d.controller.K;
    gains.A_C = p.lin.A - p.lin.B * gains.K;
    moving.emplace(MakeClosedLoopModel(p, gains));
  }
  out.checked = true;
  for (std::size_t run = 0; run < draws.size(); ++run) {
    std::vector<double> values(draws[run].data(), draws[run].data() + k);
    const model::PlantModel plant(p.spec.AtUncertainValues(values));
    const sim::ClosedLoopSimulator simulator(plant, d.x_star);
    const Eigen::VectorXd centre = moving ? moving->At(draws[run]) : d.x_star;
    Eigen::VectorXd e(n);
    for (int i = 0; i < n; ++i) e(i) = normal(rng);
    e *= std::sqrt(c.region_c / e.dot(c.R * e)) * (1 - 1e-6);
    sim::RuntimeStateFeedback controller({d.controller.K, d.x_star, d.u_star, limits.u_min, limits.u_max,
                                          limits.rate_limit, 0.0});
    const sim::SimulationResult r = simulator.Run(controller, centre + e, o, 5000 + run);
    ++out.runs;
    if (r.status != sim::SimulationResult::Status::kOk && out.failure.empty()) out.failure = r.message;
    bool inside = r.status == sim::SimulationResult::Status::kOk;
    double level_ratio = 0, box_ratio = 0;
    const sim::Trajectory& tr = r.trajectory;
    for (std::size_t s = 1; s < tr.size(); ++s) {
      Eigen::VectorXd es(n);
      for (int i = 0; i < n; ++i) es(i) = tr.X(s, i) - centre(i);
      level_ratio = std::max(level_ratio, es.dot(c.R * es) / c.region_c);
      if (out.box_checked && tr.t[s] >= c.finite_time) {
        for (int i = 0; i < n; ++i) box_ratio = std::max(box_ratio, std::abs(es(i)) / c.final_box(i));
      }
    }
    inside = inside && level_ratio <= 1 + 1e-9 && (!out.box_checked || box_ratio <= 1 + 1e-9);
    out.held += inside;
    out.max_level_ratio = std::max(out.max_level_ratio, level_ratio);
    out.max_box_ratio = std::max(out.max_box_ratio, box_ratio);
    if (out.tightest_point.size() == k && static_cast<long>(run) == vertices) {
      out.tightest_level_ratio = level_ratio;
      out.tightest_box_ratio = box_ratio;
    }
  }
  return out;
}

}  // namespace stabilis::pipeline
