#include "stabilis/homotopy/homotopy_problem.hpp"

#include <cmath>
#include <limits>

#include "stabilis/model/error.hpp"
#include "stabilis/model/plant_model.hpp"

namespace stabilis::homotopy {
namespace {

// σ_max of A(x) at the explicit operating point (else x0); 1 when not usable. `x0` is the
// spec's whole state; `outer` picks the model's states from it (all of them without a cascade).
double ReferenceScale(const model::PlantSpec& spec, const AffineModel& model,
                      const FeedbackLinearization& fl, const Eigen::VectorXd& x0,
                      const std::vector<int>& outer) {
  Eigen::VectorXd full = x0;
  const auto& op = spec.operating_point;
  if (op.kind == model::OperatingPointSpec::Kind::kExplicit &&
      static_cast<int>(op.x.size()) == spec.n()) {
    const GiNaC::exmap values = spec.ParameterValues();
    try {
      for (int k = 0; k < spec.n(); ++k) {
        full(k) = model::ToDouble(op.x[static_cast<size_t>(k)].subs(values));
      }
    } catch (const std::exception&) {
      full = x0;
    }
  }
  Eigen::VectorXd x(model.n());
  for (int k = 0; k < model.n(); ++k) x(k) = full(outer[static_cast<size_t>(k)]);
  GiNaC::exmap at;
  for (int k = 0; k < model.n(); ++k) at[model.x[static_cast<size_t>(k)]] = x(k);
  const int m = model.m();
  Eigen::MatrixXd A(m, m);
  try {
    for (int j = 0; j < m; ++j) {
      for (int i = 0; i < m; ++i) A(j, i) = model::ToDouble(fl.A(j, i).subs(at));
    }
  } catch (const std::exception&) {
    return 1;
  }
  if (!A.allFinite()) return 1;
  const double s = Eigen::JacobiSVD<Eigen::MatrixXd>(A).singularValues()(0);
  return s > 0 && std::isfinite(s) ? s : 1;
}

}  // namespace

bool IsHomotopySpec(const model::PlantSpec& spec) {
  return spec.HasSection("homotopy") && !spec.HasSection("controller");
}

HomotopyProblem LoadHomotopyProblem(const model::PlantSpec& spec) {
  HomotopyProblem p;
  p.spec = spec;
  const std::vector<int> inner = ReadInnerLoopStates(spec);
  const AffineModel raw = inner.empty() ? MakeAffineModel(spec) : MakeCascadeAffineModel(spec, inner);
  p.plant = inner.empty() ? raw : MakeAffineModel(spec);
  for (int k = 0; k < spec.n(); ++k) {
    bool in = false;
    for (int i : inner) in = in || i == k;
    if (!in) p.outer_states.push_back(k);
  }
  const FeedbackLinearization raw_fl = AnalyzeFeedbackLinearization(raw);
  if (raw_fl.status == FeedbackLinearizationStatus::kNoRelativeDegree) {
    throw InputError({spec.file, 0, 0},
                     "LoadHomotopyProblem: an output is not influenced by any input within n "
                     "derivatives (no relative degree, eq. (2))");
  }
  p.settings = ReadHomotopySpec(spec, raw_fl.max_degree);
  const Eigen::VectorXd& y_ref = p.settings.y_ref;
  p.model = ShiftOutputs(raw, std::vector<double>(y_ref.data(), y_ref.data() + y_ref.size()));
  p.fl = AnalyzeFeedbackLinearization(p.model);
  p.scenarios = ReadScenarios(spec, p.settings, raw_fl.max_degree, p.model.state_names);
  p.sigma_ref = ReferenceScale(spec, p.model, p.fl, p.settings.x0, p.outer_states);
  return p;
}

Eigen::VectorXd HomotopyProblem::OuterState(const Eigen::VectorXd& x) const {
  Eigen::VectorXd outer(static_cast<Eigen::Index>(outer_states.size()));
  for (std::size_t k = 0; k < outer_states.size(); ++k) outer(static_cast<Eigen::Index>(k)) = x(outer_states[k]);
  return outer;
}

HomotopyRunOptions RunOptionsFromSpec(const HomotopyProblem& problem) {
  HomotopyRunOptions o;
  o.controller.alpha = problem.settings.alpha;
  o.controller.outer_gain = problem.settings.outer_gain;
  o.controller.outer_integral_gain = problem.settings.outer_integral_gain;
  o.controller.sigma_ref = problem.sigma_ref;
  o.x0 = problem.OuterState(problem.settings.x0);
  o.u_max = problem.settings.u_max;
  o.time_unit = problem.spec.time_unit;
  return o;
}

}  // namespace stabilis::homotopy
