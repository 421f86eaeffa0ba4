#include "stabilis/pipeline/homotopy_target.hpp"

#include <fmt/core.h>
#include <fmt/format.h>

#include <vector>

#include "stabilis/model/plant_model.hpp"
#include "stabilis/report/json_values.hpp"

namespace stabilis::pipeline {
namespace {

namespace hm = stabilis::homotopy;

std::string TargetNumber(double v) { return fmt::format("{:.6g}", v == 0 ? 0.0 : v); }

// "(a, b)", or "a" for one value (as TargetNames prints one name).
std::string TargetTuple(const Eigen::VectorXd& v) {
  std::vector<std::string> parts;
  for (Eigen::Index i = 0; i < v.size(); ++i) parts.push_back(TargetNumber(v(i)));
  return parts.size() == 1 ? parts[0] : "(" + fmt::format("{}", fmt::join(parts, ", ")) + ")";
}

std::string TargetNames(const std::vector<std::string>& names) {
  return names.size() == 1 ? names[0] : "(" + fmt::format("{}", fmt::join(names, ", ")) + ")";
}

// [a] for 1×1, [[a, b], [c, d]] otherwise.
std::string TargetMatrix(const Eigen::MatrixXd& A) {
  std::vector<std::string> rows;
  for (Eigen::Index j = 0; j < A.rows(); ++j) {
    std::vector<std::string> cells;
    for (Eigen::Index i = 0; i < A.cols(); ++i) cells.push_back(TargetNumber(A(j, i)));
    rows.push_back(fmt::format("[{}]", fmt::join(cells, ", ")));
  }
  if (rows.size() == 1) return rows.front();
  return fmt::format("[{}]", fmt::join(rows, ", "));
}

std::vector<std::string> StateNames(const hm::HomotopyProblem& problem) {
  std::vector<std::string> names;
  for (const auto& s : problem.spec.states) names.push_back(s.name);
  return names;
}

// The parts both renderings print, each one sentence without a final newline.
struct TargetWords {
  std::string headline;  // what it means for the controller
  std::string point;     // where x* is and whether it is on the target
  std::string numbers;   // A(x*), σ, det, rank and the tolerance
  std::string det_A;     // the singular set's equation, det A(x)'s numerator factored (singular only)
  std::string factors;   // its factors that vanish at x* (may be empty)
  std::string why;       // why the controller cannot rest there (TargetWarning only)
};

std::string FactorList(const std::vector<GiNaC::ex>& factors) {
  std::vector<std::string> f;
  for (const auto& e : factors) f.push_back(model::PlantModel::ToText(e));
  return fmt::format("{}", fmt::join(f, ", "));
}

TargetWords Words(const hm::TargetDiagnosis& d, const hm::HomotopyProblem& problem) {
  TargetWords w;
  const auto& outputs = problem.plant.output_names;
  const auto& inputs = problem.model.input_names;
  w.point = fmt::format("x* (the operating point) = {} = {}; {} = {}, set point y_ref = {}",
                        TargetNames(StateNames(problem)), TargetTuple(d.x), TargetNames(outputs),
                        TargetTuple(d.y), TargetTuple(d.y_ref));
  if (!d.on_target) {
    w.point += " — the operating point is NOT on the target y = y_ref: this judges the operating point";
  }
  const int m = d.m();
  if (d.status == hm::TargetStatus::kNotEvaluable) {
    w.headline = fmt::format(
        "the decoupling matrix A(x) is not defined at the target ({}): no controller of the homotopy "
        "family can come to rest there",
        d.message);
  } else {
    w.headline =
        d.singular_at_every_equilibrium()
            ? "the target lies in the singular set of the decoupling matrix A(x), and so does every "
              "equilibrium of the plant: no controller of the homotopy family can come to rest at y = y_ref"
        : d.singular()
            ? "the operating point lies in the singular set of the decoupling matrix A(x): no controller of "
              "the homotopy family can come to rest at this point (at another point with the same outputs "
              "where A is regular it may; the runs show where they end)"
            : "plain feedback linearization is defined at the target (A(x*) has full rank): the "
              "controller can come to rest there";
    w.numbers = fmt::format(
        "A(x*) = {} ({} {}, {} {}), singular values {}, det A(x*) = {}: rank {} of {} (a "
        "singular value counts as zero at or below {} = max({:g} × {}, {:g}), where {} is the larger "
        "of σ_max(A) at x* and at the start x0 = {})",
        TargetMatrix(d.A), m == 1 ? "row" : "rows", TargetNames(outputs), m == 1 ? "column" : "columns",
        TargetNames(inputs), TargetTuple(d.singular_values),
        TargetNumber(d.det_A), d.rank, m, TargetNumber(d.tolerance), d.options.relative_tolerance,
        TargetNumber(d.scale), d.options.absolute_tolerance, TargetNumber(d.scale),
        TargetTuple(problem.settings.x0));
  }
  if (hm::TargetStatus::kSingular == d.status) {
    w.det_A = model::PlantModel::ToText(problem.fl.singular_condition);
    if (!d.vanishing_factors.empty()) {
      w.factors = fmt::format("{} {} {} exactly 0 at x*", d.vanishing_factors.size() == 1 ? "its factor" : "its factors",
                              FactorList(d.vanishing_factors), d.vanishing_factors.size() == 1 ? "is" : "are");
    }
  }
  const std::string ends =
      "A successful homotopy run ends at λ = 1 in plain feedback linearization u = A(x)⁻¹(v − B(x))";
  if (d.singular_at_every_equilibrium()) {
    std::vector<std::string> reasons;
    for (const auto& forced : d.forced_factors) {
      const std::string& state = problem.spec.states[static_cast<std::size_t>(forced.state)].name;
      reasons.push_back(fmt::format("the dynamics of {} are a multiple of {} with no input in them, so {} = 0 "
                                    "wherever the plant is at rest",
                                    state, model::PlantModel::ToText(forced.factor),
                                    model::PlantModel::ToText(forced.factor)));
    }
    w.why = fmt::format("{}, which is defined at no equilibrium: {}, and det A(x) has that factor", ends,
                        fmt::join(reasons, "; "));
  } else if (TargetWarning(d)) {
    w.why = ends + ", which is not defined at x*: near x* a run can only leave λ = 1 again, or never reach "
                   "it. This judges x* only; no factor of det A(x) is known to vanish at every equilibrium, so "
                   "another point with the same outputs where A is regular is not excluded";
  }
  return w;
}

}  // namespace

std::optional<hm::TargetDiagnosis> DiagnoseHomotopyTarget(const hm::HomotopyProblem& problem,
                                                          const analysis::OperatingPoint& point) {
  if (point.trim.attempted && !point.trim.converged) return std::nullopt;
  return hm::DiagnoseTarget(problem, point.x);
}

std::optional<hm::TargetDiagnosis> DiagnoseHomotopyTarget(const hm::HomotopyProblem& problem) {
  const model::PlantModel plant(problem.spec);
  return DiagnoseHomotopyTarget(problem, analysis::FindOperatingPoint(problem.spec, plant));
}

bool TargetUnreachable(const hm::TargetDiagnosis& d) {
  return d.status == hm::TargetStatus::kNotEvaluable || d.singular_at_every_equilibrium();
}

bool TargetWarning(const hm::TargetDiagnosis& d) { return d.status != hm::TargetStatus::kRegular; }

std::string TargetDiagnosisToText(const hm::TargetDiagnosis& d, const hm::HomotopyProblem& problem) {
  const TargetWords w = Words(d, problem);
  std::string out = "homotopy target:\n";
  out += (TargetWarning(d) ? "  WARNING: " : "  ") + w.headline + "\n";
  out += "  " + w.point + "\n";
  if (!w.numbers.empty()) out += "  " + w.numbers + "\n";
  if (!w.det_A.empty()) {
    out += "  singular set (det A(x) = 0): " + w.det_A + " = 0" + (w.factors.empty() ? "" : "; " + w.factors) + "\n";
  }
  if (!w.why.empty()) out += "  " + w.why + "\n";
  return out;
}

std::string TargetDiagnosisToMarkdown(const hm::TargetDiagnosis& d, const hm::HomotopyProblem& problem) {
  const TargetWords w = Words(d, problem);
  std::string md = "## Target\n\n";
  if (TargetWarning(d)) {
    md += "**WARNING: " + w.headline + ".** " + w.why + ".\n\n";
  } else {
    md += "Plain " + w.headline.substr(std::string("plain ").size()) + ".\n\n";
  }
  md += "- " + w.point + ".\n";
  if (!w.numbers.empty()) md += "- " + w.numbers + ".\n";
  if (!w.det_A.empty()) {
    md += "- Singular set (det A(x) = 0): `" + w.det_A + " = 0`" + (w.factors.empty() ? "" : "; " + w.factors) + ".\n";
  }
  return md + "\n";
}

nlohmann::json TargetDiagnosisToJson(const hm::TargetDiagnosis& d, const hm::HomotopyProblem& problem) {
  nlohmann::json j = {{"status", hm::TargetStatusToString(d.status)},
                      {"reachable", !TargetUnreachable(d)},
                      {"states", StateNames(problem)},
                      {"x", report::VectorToJson(d.x)},
                      {"outputs", problem.plant.output_names},
                      {"y", report::VectorToJson(d.y)},
                      {"y_ref", report::VectorToJson(d.y_ref)},
                      {"on_target", d.on_target},
                      {"decoupling_inputs", problem.model.input_names}};
  if (d.status == hm::TargetStatus::kNotEvaluable) {
    j["message"] = d.message;
    return j;
  }
  j["A"] = report::MatrixToJson(d.A);
  j["singular_values"] = report::VectorToJson(d.singular_values);
  j["det_A"] = report::DoubleToJson(d.det_A);
  j["rank"] = d.rank;
  j["m"] = d.m();
  j["tolerance"] = report::DoubleToJson(d.tolerance);
  j["relative_tolerance"] = d.options.relative_tolerance;
  j["absolute_tolerance"] = d.options.absolute_tolerance;
  j["scale"] = report::DoubleToJson(d.scale);
  j["scale_from"] = d.scale_from_start ? "start" : "target";
  nlohmann::json factors = nlohmann::json::array();
  for (const auto& e : d.vanishing_factors) factors.push_back(model::PlantModel::ToText(e));
  j["vanishing_factors"] = factors;
  nlohmann::json forced = nlohmann::json::array();
  for (const auto& f : d.forced_factors) {
    forced.push_back({{"factor", model::PlantModel::ToText(f.factor)},
                      {"state", problem.spec.states[static_cast<std::size_t>(f.state)].name}});
  }
  j["singular_at_every_equilibrium"] = forced;
  return j;
}

}  // namespace stabilis::pipeline
