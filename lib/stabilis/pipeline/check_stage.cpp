#include "stabilis/pipeline/check_stage.hpp"

#include <fmt/core.h>
#include <fmt/format.h>

#include <algorithm>

#include "stabilis/design/designer.hpp"
#include "stabilis/pipeline/homotopy_target.hpp"
#include "stabilis/pipeline/point_findings.hpp"
#include "stabilis/report/json_values.hpp"
#include "stabilis/report/markdown.hpp"

namespace stabilis::pipeline {
namespace {

using nlohmann::json;

std::string FormatMatrix(const Eigen::MatrixXd& M, const std::string& indent) {
  std::vector<std::string> cells;
  size_t width = 0;
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    for (Eigen::Index j = 0; j < M.cols(); ++j) {
      cells.push_back(fmt::format("{:.6g}", M(i, j) == 0 ? 0.0 : M(i, j)));
      width = std::max(width, cells.back().size());
    }
  }
  std::string out;
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    out += indent + "[";
    for (Eigen::Index j = 0; j < M.cols(); ++j) {
      out += fmt::format(" {:>{}}", cells[i * M.cols() + j], width);
    }
    out += " ]\n";
  }
  return out;
}

std::string FormatVector(const Eigen::VectorXd& v) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) out += fmt::format("{}{:.10g}", i ? ", " : "", v(i));
  return out + "]";
}

std::string SymbolicMatrix(const model::ExprMatrix& M, model::TextFormat format,
                           const std::string& name, const std::vector<std::string>& rows,
                           const std::vector<std::string>& cols) {
  std::string out;
  for (int i = 0; i < M.rows; ++i) {
    for (int j = 0; j < M.cols; ++j) {
      if (M(i, j).is_zero()) continue;
      out += fmt::format("    {}[{},{}] (d f_{} / d {}) = {}\n", name, i + 1, j + 1, rows[i],
                         cols[j], model::PlantModel::ToText(M(i, j), format));
    }
  }
  return out.empty() ? "    (all zero)\n" : out;
}

json SymbolicJson(const model::ExprMatrix& M, model::TextFormat format) {
  json rows = json::array();
  for (int i = 0; i < M.rows; ++i) {
    json row = json::array();
    for (int j = 0; j < M.cols; ++j) row.push_back(model::PlantModel::ToText(M(i, j), format));
    rows.push_back(row);
  }
  return rows;
}

// What both renderings read, by reference.
struct Parts {
  const model::PlantSpec& spec;
  const model::PlantModel& pm;
  const analysis::OperatingPoint& op;
  const analysis::Linearization& lin;
  const analysis::ControllabilityReport& ctrb;
  const analysis::Spectrum& spectrum;
};
Parts PartsOf(const CheckResult& c) {
  return {c.plant.spec, *c.plant.model, c.plant.point, c.plant.lin, c.controllability, c.spectrum};
}

// ": no input (u) moves the mode at -2 of x2" in the spec's names, or "" when the staircase
// names no mode.
std::string CheckUncontrollableWords(const CheckResult& c) {
  const Eigen::VectorXcd& modes = c.controllability.staircase.uncontrollable_eigenvalues;
  if (c.controllability.controllable || modes.size() == 0) return {};
  return ": " + design::DescribeUncontrollableModes(c.plant.lin.A, c.plant.lin.B, modes, c.plant.model->state_names(),
                                                    c.plant.model->input_names());
}

// The operating point's findings (point_findings.hpp), each one line: what `check` prints as
// WARNING or note, and --json's operating_point.warnings.
struct PointFinding {
  bool warning;  // false: a note
  std::string text;
};
std::vector<PointFinding> PointFindings(const CheckResult& c) {
  std::vector<PointFinding> findings;
  if (!c.trim_failed()) {
    if (std::string text = EquilibriumFinding(c.plant); !text.empty()) {
      findings.push_back({EquilibriumStatusOf(c.plant) == EquilibriumStatus::kUndeclaredNonEquilibrium, text});
    }
    if (std::string text = NonUniqueTrimFinding(c.plant); !text.empty()) findings.push_back({true, text});
  }
  return findings;
}

}  // namespace

bool CheckResult::undeclared_non_equilibrium() const {
  return !trim_failed() && EquilibriumStatusOf(plant) == EquilibriumStatus::kUndeclaredNonEquilibrium;
}

bool CheckResult::homotopy_target_unreachable() const {
  return homotopy_target && TargetUnreachable(*homotopy_target);
}

CheckResult CheckPlant(model::PlantSpec spec) {
  CheckResult r{LoadPlant(std::move(spec), false), {}, {}, {}};
  r.spectrum = analysis::ComputeSpectrum(r.plant.lin.A);
  r.controllability = analysis::AnalyzeControllability(r.plant.lin.A, r.plant.lin.B);
  if (r.plant.homotopy) r.homotopy_target = DiagnoseHomotopyTarget(*r.plant.homotopy, r.plant.point);
  return r;
}

nlohmann::json ControllabilityToJson(const analysis::ControllabilityReport& ctrb) {
  return {
    {"controllable", ctrb.controllable},
    {"tests_disagree", ctrb.tests_disagree},
    {"kalman", {{"rank", ctrb.kalman.rank},
                {"singular_values", report::VectorToJson(ctrb.kalman.singular_values)},
                {"tolerance", ctrb.kalman.tolerance}}},
    {"staircase", {{"controllable_dimension", ctrb.staircase.controllable_dimension},
                   {"block_sizes", ctrb.staircase.block_sizes},
                   {"controllability_indices", ctrb.staircase.controllability_indices},
                   {"tolerance", ctrb.staircase.tolerance}}},
    {"pbh", {{"margin", ctrb.pbh.margin},
             {"worst_eigenvalue", {ctrb.pbh.worst_eigenvalue.real(), ctrb.pbh.worst_eigenvalue.imag()}},
             {"distance_estimate", ctrb.pbh.distance_estimate}}},
    {"nearly_uncontrollable", ctrb.nearly_uncontrollable},
    {"distance_to_uncontrollability", report::DoubleToJson(ctrb.distance_to_uncontrollability)},
    {"distance_measure", analysis::ToString(ctrb.distance_measure)},
    {"distance_threshold", report::DoubleToJson(ctrb.distance_threshold)},
    {"summary", ctrb.Summary()}};
}

std::string ControllabilityToText(const analysis::ControllabilityReport& ctrb, const std::string& explanation) {
  std::string out = "controllability:\n" + ctrb.Summary();
  if (out.back() != '\n') out += "\n";
  out += ctrb.controllable ? "verdict: controllable\n" : "verdict: NOT controllable" + explanation + "\n";
  return out;
}

nlohmann::json CheckToJson(const CheckResult& check, const CheckRendering& rendering) {
  const auto& [spec, pm, op, lin, ctrb, spectrum] = PartsOf(check);
  const model::TextFormat format = rendering.format;
  json doc;
  doc["command"] = "check";
  doc["ok"] = check.ok();  // exit 0
  doc["spec"] = {{"file", spec.file}, {"name", spec.name}, {"title", spec.title},
                 {"sha256", spec.hash}, {"design_sha256", spec.design_hash}};
  doc["states"] = pm.state_names();
  doc["inputs"] = pm.input_names();
  doc["time_unit"] = spec.time_unit;  // the spec's `time_unit:` (default "s")
  doc["operating_point"] = {
      {"kind", op.trim.attempted ? "trim" : "explicit"},
      {"x", report::VectorToJson(op.x)},
      {"u", report::VectorToJson(op.u)},
      {"residual", report::VectorToJson(op.residual)},
      {"residual_norm", report::DoubleToJson(op.residual_norm)},
      {"is_equilibrium", op.is_equilibrium},
      {"declared_equilibrium", spec.operating_point.declared_equilibrium},
      {"equilibrium_status", EquilibriumStatusToString(EquilibriumStatusOf(check.plant))},
      {"exact", op.exact}};
  json findings = json::array();
  for (const PointFinding& f : PointFindings(check)) findings.push_back(f.text);
  doc["operating_point"]["warnings"] = findings;
  if (op.trim.attempted) {
    doc["operating_point"]["trim"] = {{"converged", op.trim.converged},
                                      {"iterations", op.trim.iterations},
                                      {"initial_residual", op.trim.initial_residual},
                                      {"final_residual", op.trim.final_residual},
                                      {"message", op.trim.message},
                                      {"free_unknowns", op.trim.free_names},
                                      {"jacobian_rank", op.trim.jacobian_rank},
                                      {"rank_tolerance", op.trim.rank_tolerance},
                                      {"free_directions", op.trim.free_directions},
                                      {"method", op.trim.method},
                                      {"stable", op.trim.stable},
                                      {"spectral_abscissa", report::DoubleToJson(op.trim.spectral_abscissa)},
                                      {"multistart_starts", op.trim.multistart_starts}};
    json others = json::array();
    for (const analysis::SteadyState& s : op.trim.other_steady_states) {
      others.push_back({{"x", report::VectorToJson(s.x)},
                        {"u", report::VectorToJson(s.u)},
                        {"stable", s.stable},
                        {"spectral_abscissa", report::DoubleToJson(s.spectral_abscissa)}});
    }
    doc["operating_point"]["trim"]["other_steady_states"] = others;
  }
  doc["A"] = report::MatrixToJson(lin.A);
  doc["B"] = report::MatrixToJson(lin.B);
  doc["linearization_exact"] = lin.exact;
  if (rendering.symbolic) {
    doc["symbolic"] = {{"format", rendering.format == model::TextFormat::kLatex ? "latex" : "plain"},
                       {"f", json::array()},
                       {"dfdx", SymbolicJson(pm.dfdx_symbolic(), format)},
                       {"dfdu", SymbolicJson(pm.dfdu_symbolic(), format)}};
    for (const auto& fi : pm.f_symbolic()) {
      doc["symbolic"]["f"].push_back(model::PlantModel::ToText(fi, format));
    }
  }
  doc["eigenvalues_A"] = report::ComplexVectorToJson(spectrum.Eigenvalues());
  doc["controllability"] = ControllabilityToJson(ctrb);
  if (!ctrb.controllable) {
    const std::string words = CheckUncontrollableWords(check);
    doc["controllability"]["explanation"] = words.empty() ? "" : words.substr(2);
  }
  if (check.homotopy_target) doc["homotopy_target"] = TargetDiagnosisToJson(*check.homotopy_target, *check.plant.homotopy);
  return doc;
}

std::string CheckToText(const CheckResult& check, const CheckRendering& rendering) {
  const auto& [spec, pm, op, lin, ctrb, spectrum] = PartsOf(check);
  const model::TextFormat format = rendering.format;
  std::string out;
  out += fmt::format("plant {}{}\n", spec.name, spec.title.empty() ? "" : " — " + spec.title);
  out += fmt::format("spec  {} (sha256 {})\n", spec.file, spec.hash.substr(0, 16));
  auto list = [](const std::vector<model::Variable>& vars) {
    std::string s;
    for (const auto& v : vars) {
      s += (s.empty() ? "" : ", ") + v.name + (v.unit.empty() ? "" : " [" + v.unit + "]");
    }
    return s;
  };
  out += fmt::format("states ({}): {}\n", spec.n(), list(spec.states));
  out += fmt::format("inputs ({}): {}\n", spec.m(), list(spec.inputs));
  out += fmt::format("time: t [{}]\n", spec.time_unit);
  out += fmt::format("\noperating point ({}):\n", op.trim.attempted ? "trim" : "explicit");
  if (op.trim.attempted) out += "  " + op.trim.message + fmt::format(" ({} iterations)\n", op.trim.iterations);
  out += "  x* = " + FormatVector(op.x) + "\n";
  out += "  u* = " + FormatVector(op.u) + "\n";
  if (op.trim.attempted && op.trim.converged) {
    out += fmt::format("  a {} steady state of the open loop (max Re of the eigenvalues of A = {:.4g})\n",
                       op.trim.stable ? "stable" : "NOT stable", op.trim.spectral_abscissa);
  }
  if (op.trim.multistart_starts > 0) {
    out += fmt::format("  other steady states within the bounds ({} starts searched){}\n", op.trim.multistart_starts,
                       op.trim.other_steady_states.empty() ? ": none found" : ":");
    for (const analysis::SteadyState& s : op.trim.other_steady_states) {
      out += "    x = " + FormatVector(s.x) + ", u = " + FormatVector(s.u) +
             fmt::format(": {} (max Re λ(A) = {:.4g})\n", s.stable ? "stable" : "NOT stable", s.spectral_abscissa);
    }
  }
  const EquilibriumStatus status = EquilibriumStatusOf(check.plant);
  out += "  f(x*, u*) = " + FormatVector(op.residual) +
         fmt::format("   ‖f‖ = {:.3g}: {}\n", op.residual_norm,
                     op.is_equilibrium ? "an equilibrium"
                     : status == EquilibriumStatus::kDeclaredNonEquilibrium
                         ? "NOT an equilibrium, as the spec declares (the remainder δ keeps f(x*, u*))"
                         : "NOT an equilibrium (the remainder δ keeps f(x*, u*))");
  for (const PointFinding& f : PointFindings(check)) out += (f.warning ? "  WARNING: " : "  note: ") + f.text + "\n";
  if (check.homotopy_target) out += "\n" + TargetDiagnosisToText(*check.homotopy_target, *check.plant.homotopy);
  out += fmt::format("\nlinearization ({}):\n", lin.exact ? "exact, rational entries" : "exact symbolic, evaluated");
  out += "  A = ∂f/∂x(x*, u*)\n" + FormatMatrix(lin.A, "    ");
  out += "  B = ∂f/∂u(x*, u*)\n" + FormatMatrix(lin.B, "    ");
  if (rendering.symbolic) {
    out += "\nsymbolic model:\n";
    for (int i = 0; i < pm.n(); ++i) {
      out += fmt::format("    d{}/dt = {}\n", pm.state_names()[i],
                         model::PlantModel::ToText(pm.f_symbolic()[i], format));
    }
    out += "  ∂f/∂x (nonzero entries):\n" +
           SymbolicMatrix(pm.dfdx_symbolic(), format, "A", pm.state_names(), pm.state_names());
    out += "  ∂f/∂u (nonzero entries):\n" +
           SymbolicMatrix(pm.dfdu_symbolic(), format, "B", pm.state_names(), pm.input_names());
  }
  out += "\neigenvalues of A:";
  for (const auto& mode : spectrum.modes) out.append(" ").append(analysis::EigenvalueToString(mode.eigenvalue)).append(";");
  out += "\n\n" + ControllabilityToText(ctrb, CheckUncontrollableWords(check));
  if (check.undeclared_non_equilibrium()) {
    out += "verdict: NOT an equilibrium, and the spec does not declare a non-equilibrium (see the WARNING "
           "above); add 'equilibrium: false' under operating_point if that is meant\n";
  }
  if (check.homotopy_target_unreachable()) {
    out += "verdict: the homotopy controller cannot come to rest at y = y_ref (see the WARNING under "
           "'homotopy target')\n";
  }
  return out;
}

}  // namespace stabilis::pipeline
