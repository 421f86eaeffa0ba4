// `stabilis ctrb --a A --b B [--json] [-o C]`: controllability of the pair (A, B) three ways,
// analysis::AnalyzeControllability (Kalman rank, Rubio 2018 eq. (8); orthogonal staircase, which
// decides; PBH margin and distance estimate), printed with the words `stabilis check` uses
// (pipeline::ControllabilityToText / ControllabilityToJson). Matrices in Matrix Market or .npy.
// -o writes the controllability matrix ℂ = [B AB … Aⁿ⁻¹B] (n × nm; .npy if the name ends so, else
// Matrix Market), whatever the verdict. Exit 0 controllable, 1 not controllable, 2 bad input.
#include <fmt/core.h>

#include <iostream>

#include "cli.hpp"
#include "stabilis/analysis/controllability.hpp"
#include "stabilis/analysis/spectrum.hpp"
#include "stabilis/model/matrix_file.hpp"
#include "stabilis/pipeline/check_stage.hpp"
#include "stabilis/report/json_values.hpp"

namespace stabilis::cli {
namespace {

struct CtrbArgs {
  std::string a, b, out;
  bool json = false;
};

int RunCtrb(const CtrbArgs& args) {
  const MatrixPair pair = ReadMatrixPair(args.a, args.b);
  const Eigen::MatrixXd& A = pair.A;
  const Eigen::MatrixXd& B = pair.B;
  const analysis::ControllabilityReport ctrb = analysis::AnalyzeControllability(A, B);
  const analysis::Spectrum spectrum = analysis::ComputeSpectrum(A);
  if (!args.out.empty()) {
    const std::string comment = fmt::format(
        "controllability matrix [B AB ... A^{}B] of a {}x{} A and a {}x{} B; "
        "written by stabilis ctrb",
        A.rows() - 1, A.rows(), A.cols(), B.rows(), B.cols());
    WriteFileAtomically(args.out,
                        model::FormatMatrixFile(args.out, analysis::ControllabilityMatrix(A, B), comment));
  }
  const int code = ctrb.controllable ? kSuccess : kNegativeVerdict;
  if (args.json) {
    nlohmann::json doc = {{"command", "ctrb"},
                          {"n", A.rows()},
                          {"m", B.cols()},
                          {"eigenvalues_A", report::ComplexVectorToJson(spectrum.Eigenvalues())},
                          {"controllability", pipeline::ControllabilityToJson(ctrb)},
                          {"output", args.out},
                          {"exit_code", code}};
    doc["controllability"]["staircase"]["uncontrollable_eigenvalues"] =
        report::ComplexVectorToJson(ctrb.staircase.uncontrollable_eigenvalues);
    PrintJson(doc);
    return code;
  }
  std::string out = fmt::format("pair (A, B): {} states, {} input{}\neigenvalues of A:", A.rows(),
                                B.cols(), B.cols() == 1 ? "" : "s");
  for (const auto& mode : spectrum.modes)
    out.append(" ").append(analysis::EigenvalueToString(mode.eigenvalue)).append(";");
  out += "\n\n" + pipeline::ControllabilityToText(ctrb);
  if (!args.out.empty())
    out += fmt::format("wrote the controllability matrix ({}×{}) to {}\n", A.rows(),
                       A.rows() * B.cols(), args.out);
  std::cout << out;
  return code;
}

}  // namespace

Command AddCtrbCommand(CLI::App& parent) {
  auto args = std::make_shared<CtrbArgs>();
  CLI::App* app = parent.add_subcommand("ctrb",
                                        "Controllability of (A, B): Kalman rank, orthogonal "
                                        "staircase (decides), PBH margin and distance to "
                                        "uncontrollability; A and B in Matrix Market (.mtx) or "
                                        "NumPy (.npy, a 1-D array is a column)");
  app->add_option("--a", args->a, "A, n×n (.mtx or .npy)")->required();
  app->add_option("--b", args->b, "B, n×m (.mtx or .npy)")->required();
  app->add_option(
      "-o,--output", args->out,
      "where to write [B AB ... A^(n-1)B] (n×nm; .npy if the name ends so, else Matrix Market)");
  app->add_flag("--json", args->json, "print one JSON document on stdout");
  return {app, [args] { return RunCtrb(*args); }};
}

}  // namespace stabilis::cli
