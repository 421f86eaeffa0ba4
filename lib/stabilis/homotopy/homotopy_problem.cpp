#include "stabilis/homotopy/homotopy_problem.hpp"

#include <cmath>
#include <limits>

#include "stabilis/model/error.hpp"
#include "stabilis/model/plant_model.hpp"

namespace stabilis::homotopy {
namespace {

// σ_max of A(x) at the explicit operating point (else x0); 1 when not usable.
double ReferenceScale(const model::PlantSpec& spec, const AffineModel& model,
                      const FeedbackLinearization& fl, const Eigen::VectorXd& x0) {
  Eigen::VectorXd x = x0;
  const auto& op = spec.operating_point;
  if (op.kind == model::OperatingPointSpec::Kind::kExplicit &&
      static_cast<int>(op.x.size()) == model.n()) {
    const GiNaC::exmap values = spec.ParameterValues();
    try {
      for (int k = 0; k < model.n(); ++k) {
        x(k) = model::ToDouble(op.x[static_cast<size_t>(k)].subs(values));
      }
    } catch (const std::exception&) {
      x = x0;
    }
  }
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

HomotopyProblem LoadHomotopyProblem(const model::PlantSpec& spec) {
  HomotopyProblem p;
  p.spec = spec;
  const AffineModel raw = MakeAffineModel(spec);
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
  p.sigma_ref = ReferenceScale(spec, p.model, p.fl, p.settings.x0);
  return p;
}

HomotopyRunOptions RunOptionsFromSpec(const HomotopyProblem& problem) {
  HomotopyRunOptions o;
  o.controller.alpha = problem.settings.alpha;
  o.controller.outer_gain = problem.settings.outer_gain;
  o.controller.sigma_ref = problem.sigma_ref;
  o.x0 = problem.settings.x0;
  o.u_max = problem.settings.u_max;
  return o;
}

}  // namespace stabilis::homotopy
