#include "stabilis/homotopy/target_diagnosis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "stabilis/model/error.hpp"
#include "stabilis/model/plant_model.hpp"
#include "stabilis/model/tape.hpp"

namespace stabilis::homotopy {
namespace {

// x_k → the exact rational of the double x(k), for the symbols `symbols`.
GiNaC::exmap ExactPoint(const std::vector<GiNaC::symbol>& symbols, const Eigen::VectorXd& x) {
  GiNaC::exmap at;
  for (std::size_t k = 0; k < symbols.size(); ++k)
    at[symbols[k]] = model::ExactRational(x(static_cast<Eigen::Index>(k)));
  return at;
}

// False when some of `entries` is not a finite double at x (the symbols' values): a division by
// zero, a log of zero, an overflow. Evaluated by a Tape, which never throws; GiNaC's exact subs
// throws on an exact 1/0 and leaks the power it was building (LeakSanitizer finds it), so the
// exact evaluations below run only where this passed. True when the entries do not compile to
// doubles (the exact path decides then, as analysis/operating_point.cpp's check does).
bool FiniteInDoubles(const std::vector<GiNaC::ex>& entries, const std::vector<GiNaC::symbol>& symbols,
                     const Eigen::VectorXd& x) {
  try {
    const model::Tape tape = model::Tape::Compile(entries, symbols);
    std::vector<double> values(tape.num_outputs()), work(tape.workspace_size());
    tape.Evaluate(x.data(), values.data(), work.data());
    return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
  } catch (const std::exception&) {
    return true;
  }
}

// The m×m decoupling matrix at `at` (the exact point of x, the model's states' values), exactly
// and then as doubles; nullopt where some entry is not a finite real number.
std::optional<Eigen::MatrixXd> DecouplingAt(const FeedbackLinearization& fl, const std::vector<GiNaC::symbol>& symbols,
                                            const Eigen::VectorXd& x, const GiNaC::exmap& at) {
  if (!FiniteInDoubles(fl.A.entries, symbols, x)) return std::nullopt;
  try {
    Eigen::MatrixXd A(fl.A.rows, fl.A.cols);
    for (int j = 0; j < fl.A.rows; ++j) {
      for (int i = 0; i < fl.A.cols; ++i) A(j, i) = model::ToDouble(fl.A(j, i).subs(at));
    }
    if (!A.allFinite()) return std::nullopt;
    return A;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// The factors of `condition` (a product once factored; a power counts by its base) that are
// exactly zero at `at`.
std::vector<GiNaC::ex> VanishingFactors(const GiNaC::ex& condition, const GiNaC::exmap& at) {
  std::vector<GiNaC::ex> factors;
  if (GiNaC::is_a<GiNaC::mul>(condition)) {
    for (std::size_t k = 0; k < condition.nops(); ++k) factors.push_back(condition.op(k));
  } else {
    factors.push_back(condition);
  }
  std::vector<GiNaC::ex> zero;
  for (GiNaC::ex f : factors) {
    if (GiNaC::is_a<GiNaC::power>(f)) f = f.op(0);
    if (GiNaC::is_a<GiNaC::numeric>(f)) continue;
    try {
      if (GiNaC::normal(f.subs(at)).is_zero()) zero.push_back(f);
    } catch (const std::exception&) {
      // Undefined at the point: not a zero of the condition.
    }
  }
  return zero;
}

// For each of `factors`, the first state whose dynamics are input-free and a nonzero constant
// multiple of it: f_i(x) = c·factor, g_i ≡ 0 (see the header), so the factor is 0 wherever ẋ_i = 0.
std::vector<TargetDiagnosis::ForcedFactor> ForcedFactors(const AffineModel& plant,
                                                        const std::vector<GiNaC::ex>& factors) {
  std::vector<TargetDiagnosis::ForcedFactor> forced;
  for (const GiNaC::ex& factor : factors) {
    for (int i = 0; i < plant.n(); ++i) {
      bool input_free = true;
      for (int k = 0; k < plant.m() && input_free; ++k) input_free = plant.g(i, k).is_zero();
      const GiNaC::ex& f = plant.f[static_cast<std::size_t>(i)];
      if (!input_free || f.is_zero()) continue;
      try {
        const GiNaC::ex ratio = GiNaC::normal(f / factor);
        if (GiNaC::is_a<GiNaC::numeric>(ratio) && !ratio.is_zero()) {
          forced.push_back({factor, i});
          break;
        }
      } catch (const std::exception&) {
        // Not a ratio GiNaC can form: not known to be forced.
      }
    }
  }
  return forced;
}

}  // namespace

bool TargetDiagnosisOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& text) {
    if (error) *error = text;
    return false;
  };
  if (!(relative_tolerance >= 0 && relative_tolerance < 1)) {
    return fail("relative_tolerance = " + std::to_string(relative_tolerance) +
                " must be in [0, 1)");
  }
  if (!(absolute_tolerance >= 0))
    return fail("absolute_tolerance = " + std::to_string(absolute_tolerance) + " must be >= 0");
  if (!(output_tolerance >= 0))
    return fail("output_tolerance = " + std::to_string(output_tolerance) + " must be >= 0");
  return true;
}

const char* TargetStatusToString(TargetStatus status) {
  switch (status) {
    case TargetStatus::kRegular:
      return "regular";
    case TargetStatus::kSingular:
      return "singular";
    case TargetStatus::kNotEvaluable:
      return "not_evaluable";
  }
  return "unknown";
}

TargetDiagnosis DiagnoseTarget(const HomotopyProblem& problem, const Eigen::VectorXd& x_target,
                               const TargetDiagnosisOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw PreconditionError("DiagnoseTarget: " + error);
  if (x_target.size() != problem.spec.n()) {
    throw PreconditionError("DiagnoseTarget: the target needs one value per state of the spec");
  }
  TargetDiagnosis d;
  d.options = options;
  d.x = x_target;
  d.y_ref = problem.settings.y_ref;
  const int m = problem.model.m();
  d.y = Eigen::VectorXd::Constant(m, std::numeric_limits<double>::quiet_NaN());
  const GiNaC::exmap at = ExactPoint(problem.model.x, problem.OuterState(x_target));
  if (!FiniteInDoubles(problem.plant.h, problem.plant.x, x_target)) {
    d.message = "an output is not defined at the target";
    return d;
  }
  try {
    const GiNaC::exmap plant_at = ExactPoint(problem.plant.x, x_target);
    for (int j = 0; j < m; ++j)
      d.y(j) = model::ToDouble(problem.plant.h[static_cast<std::size_t>(j)].subs(plant_at));
  } catch (const std::exception&) {
    d.message = "an output is not defined at the target";
    return d;
  }
  d.on_target = d.y.allFinite();
  for (int j = 0; j < m && d.on_target; ++j) {
    d.on_target = std::fabs(d.y(j) - d.y_ref(j)) <=
                  options.output_tolerance * std::max(1.0, std::fabs(d.y_ref(j)));
  }
  const Eigen::VectorXd outer = problem.OuterState(x_target);
  const std::optional<Eigen::MatrixXd> A = DecouplingAt(problem.fl, problem.model.x, outer, at);
  if (!A) {
    d.message =
        "the decoupling matrix is not defined at the target (the model divides by zero there)";
    return d;
  }
  d.A = *A;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(d.A);
  d.singular_values = svd.singularValues();
  d.det_A = d.A.determinant();
  d.scale = d.singular_values(0);
  const Eigen::VectorXd outer0 = problem.OuterState(problem.settings.x0);
  if (const std::optional<Eigen::MatrixXd> A0 =
          DecouplingAt(problem.fl, problem.model.x, outer0, ExactPoint(problem.model.x, outer0))) {
    const double start = Eigen::JacobiSVD<Eigen::MatrixXd>(*A0).singularValues()(0);
    if (start > d.scale) {
      d.scale = start;
      d.scale_from_start = true;
    }
  }
  d.tolerance = std::max(options.relative_tolerance * d.scale, options.absolute_tolerance);
  d.rank = static_cast<int>((d.singular_values.array() > d.tolerance).count());
  d.status = d.rank < m ? TargetStatus::kSingular : TargetStatus::kRegular;
  if (d.singular()) {
    d.vanishing_factors = VanishingFactors(problem.fl.singular_condition, at);
    d.forced_factors = ForcedFactors(problem.plant, d.vanishing_factors);
  }
  return d;
}

}  // namespace stabilis::homotopy
