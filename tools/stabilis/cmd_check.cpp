// `stabilis check SPEC`: parse the spec, find the operating point, linearize exactly, and
// judge controllability three ways (Kalman rank as Rubio 2018 eq. (8)-(9), orthogonal
// staircase, PBH margin). Exit 0 when controllable, 1 when not, 2 on bad input.
#include <fmt/core.h>
#include <fmt/format.h>

#include <iostream>
#include <sstream>

#include "cli.hpp"
#include "stabilis/analysis/controllability.hpp"
#include "stabilis/analysis/linearization.hpp"
#include "stabilis/analysis/operating_point.hpp"
#include "stabilis/analysis/spectrum.hpp"
#include "stabilis/model/plant_model.hpp"
#include "stabilis/pipeline/plant.hpp"
#include "stabilis/model/spec.hpp"
#include "stabilis/report/json_values.hpp"

namespace stabilis::cli {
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

std::string FormatComplex(std::complex<double> z) {
  if (z.imag() == 0) return fmt::format("{:.6g}", z.real());
  return fmt::format("{:.6g} {} {:.6g}i", z.real(), z.imag() < 0 ? '-' : '+', std::abs(z.imag()));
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

struct CheckArgs {
  std::string spec;
  bool json = false;
  bool symbolic = false;
  bool latex = false;
};

int RunCheck(const CheckArgs& args) {
  const model::PlantSpec spec = model::ReadPlantSpec(args.spec);
  pipeline::CheckStageSections(spec);
  const model::PlantModel plant(spec);
  const analysis::OperatingPoint op = analysis::FindOperatingPoint(spec, plant);
  const analysis::Linearization lin = analysis::Linearize(plant, op);
  const analysis::Spectrum spectrum = analysis::ComputeSpectrum(lin.A);
  const analysis::ControllabilityReport ctrb = analysis::AnalyzeControllability(lin.A, lin.B);
  const model::TextFormat format = args.latex ? model::TextFormat::kLatex : model::TextFormat::kPlain;
  const bool trim_failed = op.trim.attempted && !op.trim.converged;

  if (args.json) {
    json doc;
    doc["command"] = "check";
    doc["spec"] = {{"file", spec.file}, {"name", spec.name}, {"title", spec.title},
                   {"sha256", spec.hash}};
    doc["states"] = plant.state_names();
    doc["inputs"] = plant.input_names();
    doc["operating_point"] = {
        {"kind", op.trim.attempted ? "trim" : "explicit"},
        {"x", report::VectorToJson(op.x)},
        {"u", report::VectorToJson(op.u)},
        {"residual", report::VectorToJson(op.residual)},
        {"residual_norm", report::DoubleToJson(op.residual_norm)},
        {"is_equilibrium", op.is_equilibrium},
        {"exact", op.exact}};
    if (op.trim.attempted) {
      doc["operating_point"]["trim"] = {{"converged", op.trim.converged},
                                        {"iterations", op.trim.iterations},
                                        {"initial_residual", op.trim.initial_residual},
                                        {"final_residual", op.trim.final_residual},
                                        {"message", op.trim.message}};
    }
    doc["A"] = report::MatrixToJson(lin.A);
    doc["B"] = report::MatrixToJson(lin.B);
    doc["linearization_exact"] = lin.exact;
    if (args.symbolic) {
      doc["symbolic"] = {{"format", args.latex ? "latex" : "plain"},
                         {"f", json::array()},
                         {"dfdx", SymbolicJson(plant.dfdx_symbolic(), format)},
                         {"dfdu", SymbolicJson(plant.dfdu_symbolic(), format)}};
      for (const auto& fi : plant.f_symbolic()) {
        doc["symbolic"]["f"].push_back(model::PlantModel::ToText(fi, format));
      }
    }
    doc["eigenvalues_A"] = report::ComplexVectorToJson(spectrum.Eigenvalues());
    doc["controllability"] = {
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
        {"summary", ctrb.Summary()}};
    PrintJson(doc);
  } else {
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
    out += fmt::format("\noperating point ({}):\n", op.trim.attempted ? "trim" : "explicit");
    if (op.trim.attempted) out += "  " + op.trim.message + fmt::format(" ({} iterations)\n", op.trim.iterations);
    out += "  x* = " + FormatVector(op.x) + "\n";
    out += "  u* = " + FormatVector(op.u) + "\n";
    out += "  f(x*, u*) = " + FormatVector(op.residual) +
           fmt::format("   ‖f‖ = {:.3g}: {}\n", op.residual_norm,
                       op.is_equilibrium ? "an equilibrium"
                                         : "NOT an equilibrium (the remainder δ keeps f(x*, u*))");
    out += fmt::format("\nlinearization ({}):\n", lin.exact ? "exact, rational entries" : "exact symbolic, evaluated");
    out += "  A = ∂f/∂x(x*, u*)\n" + FormatMatrix(lin.A, "    ");
    out += "  B = ∂f/∂u(x*, u*)\n" + FormatMatrix(lin.B, "    ");
    if (args.symbolic) {
      out += "\nsymbolic model:\n";
      for (int i = 0; i < plant.n(); ++i) {
        out += fmt::format("    d{}/dt = {}\n", plant.state_names()[i],
                           model::PlantModel::ToText(plant.f_symbolic()[i], format));
      }
      out += "  ∂f/∂x (nonzero entries):\n" +
             SymbolicMatrix(plant.dfdx_symbolic(), format, "A", plant.state_names(), plant.state_names());
      out += "  ∂f/∂u (nonzero entries):\n" +
             SymbolicMatrix(plant.dfdu_symbolic(), format, "B", plant.state_names(), plant.input_names());
    }
    out += "\neigenvalues of A:";
    for (const auto& mode : spectrum.modes) out += " " + FormatComplex(mode.eigenvalue) + ";";
    out += "\n\ncontrollability:\n" + ctrb.Summary();
    if (out.back() != '\n') out += "\n";
    out += ctrb.controllable ? "verdict: controllable\n" : "verdict: NOT controllable\n";
    std::cout << out;
  }
  if (trim_failed) {
    std::cerr << spec.file << ": error: " << op.trim.message << "\n";
    return kNegativeVerdict;
  }
  return ctrb.controllable ? kSuccess : kNegativeVerdict;
}

}  // namespace

Command AddCheckCommand(CLI::App& parent) {
  auto args = std::make_shared<CheckArgs>();
  CLI::App* app = parent.add_subcommand(
      "check", "Parse a plant spec, find its operating point, linearize it and judge controllability");
  app->add_option("SPEC", args->spec, "plant spec (YAML)")->required();
  app->add_flag("--json", args->json, "print one JSON document on stdout");
  app->add_flag("--symbolic", args->symbolic, "also print f, ∂f/∂x and ∂f/∂u symbolically");
  app->add_flag("--latex", args->latex, "symbolic output in LaTeX (with --symbolic)");
  return {app, [args] { return RunCheck(*args); }};
}

}  // namespace stabilis::cli
