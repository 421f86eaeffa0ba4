// `stabilis lyap --a A.mtx [--s S.mtx] [--psi X] [--strict] -o R.mtx`: the bare shifted Lyapunov
// solver A_Cᵀ R + R A_C + ψ R = −S (Rubio 2018 eq. (15)), Matrix Market or .npy in and out (by
// extension, model::ReadMatrixFile), S = I by default.
//
// R is written when it is accurate: status ok, or ill_conditioned with a forward error estimate
// (after refinement) within LyapunovOptions::max_forward_error = 1e-8; the message on stderr names
// the cause and the estimate. --strict restores the old refusal of every ill-conditioned R.
// S must be symmetric to rounding (‖S − Sᵀ‖_F ≤ 4 n u ‖S‖_F): such an S is symmetrized with a note;
// S need not be definite (S = −I or indefinite S are solved, and R's definiteness is reported).
// Exit 0 R solved (and written), 1 no solution (some Re λ ≥ −ψ/2), numerical failure or an R not
// accurate enough (or ill-conditioned under --strict), 2 bad input.
#include <fmt/core.h>

#include <iostream>

#include "cli.hpp"
#include "stabilis/certify/lyapunov.hpp"
#include "stabilis/linalg/dense.hpp"
#include "stabilis/model/error.hpp"
#include "stabilis/model/matrix_file.hpp"

namespace stabilis::cli {
namespace {

struct LyapArgs {
  std::string a, s, out;
  double psi = 0;
  bool json = false;
  bool strict = false;
};

// Refuses an S that is not symmetric to rounding (the library's tolerance), with the numbers.
void CheckSymmetricToRounding(const std::string& path, const Eigen::MatrixXd& S) {
  const double norm = S.norm();
  const Eigen::MatrixXd D = S - S.transpose();
  const double asymmetry = norm > 0.0 ? D.norm() / norm : 0.0;
  const double tolerance = certify::LyapunovSymmetryTolerance(S.rows());
  if (asymmetry <= tolerance) return;
  Eigen::Index i = 0, j = 0;
  const double worst = D.cwiseAbs().maxCoeff(&i, &j);
  throw InputError({path, 0, 0},
                   fmt::format("S must be symmetric to rounding: ||S - S^T||_F / ||S||_F = {:.3g} exceeds 4 n u = "
                               "{:.3g} (largest |S_ij - S_ji| = {:.3g} at i = {}, j = {})",
                               asymmetry, tolerance, worst, i + 1, j + 1));
}

int RunLyap(const LyapArgs& args) {
  const Eigen::MatrixXd A = model::ReadMatrixFile(args.a);
  if (A.rows() != A.cols()) throw InputError({args.a, 0, 0}, fmt::format("A must be square, is {}×{}", A.rows(), A.cols()));
  Eigen::MatrixXd S = Eigen::MatrixXd::Identity(A.rows(), A.rows());
  if (!args.s.empty()) {
    S = model::ReadMatrixFile(args.s);
    if (S.rows() != A.rows() || S.cols() != A.rows()) {
      throw InputError({args.s, 0, 0}, fmt::format("S must be {0}×{0} like A", A.rows()));
    }
    CheckSymmetricToRounding(args.s, S);
  }
  const certify::LyapunovSolution sol = certify::SolveShiftedLyapunov(A, S, args.psi);
  const bool write = args.strict ? sol.ok() : sol.usable();
  const bool has_r = sol.R.size() > 0 && sol.R.allFinite();
  const bool r_definite = has_r && Eigen::LLT<Eigen::MatrixXd>(sol.R).info() == Eigen::Success;
  std::string definiteness;
  if (has_r && !r_definite)
    definiteness = "R is not positive definite (no Lyapunov certificate; S = -I or an indefinite S gives such an R)";
  if (write && !args.out.empty()) {
    const std::string text = model::FormatMatrixFile(
        args.out, sol.R, fmt::format("R solving A'R + RA + psi R = -S, psi = {:.17g}; written by stabilis lyap", args.psi));
    WriteFileAtomically(args.out, text);
  }
  std::string withheld;
  if (!write && has_r)
    withheld = args.strict && sol.usable()
                   ? "R not written: --strict refuses an ill-conditioned R"
                   : fmt::format("R not written: its forward error estimate {:.2g} is above the accepted {:.2g}",
                                 sol.forward_error_estimate, certify::LyapunovOptions{}.max_forward_error);
  if (args.json) {
    PrintJson({{"command", "lyap"},
               {"n", A.rows()},
               {"psi", args.psi},
               {"strict", args.strict},
               {"status", certify::LyapunovStatusToString(sol.status)},
               {"accurate", sol.accurate},
               {"scaled_residual", sol.scaled_residual},
               {"sep_estimate", sol.sep_estimate},
               {"condition_estimate", sol.condition_estimate},
               {"forward_error_estimate", sol.forward_error_estimate},
               {"refinement_steps", sol.refinement_steps},
               {"balanced", sol.balanced},
               {"spectral_abscissa", sol.spectral_abscissa},
               {"psi_max", sol.psi_max},
               {"eigenvalue_tolerance", sol.eigenvalue_tolerance},
               {"s_asymmetry", sol.s_asymmetry},
               {"r_positive_definite", r_definite},
               {"method", certify::LyapunovMethodToString(sol.method_used)},
               {"message", sol.message},
               {"note", sol.note},
               {"withheld", withheld},
               {"output", write ? args.out : ""}});
  } else {
    std::cerr << sol.BriefReport() << "\n";
    if (!definiteness.empty()) std::cerr << definiteness << "\n";
    if (!withheld.empty()) std::cerr << withheld << "\n";
  }
  return write ? kSuccess : kNegativeVerdict;
}

}  // namespace

Command AddLyapCommand(CLI::App& parent) {
  auto args = std::make_shared<LyapArgs>();
  CLI::App* app = parent.add_subcommand(
      "lyap",
      "Solve A'R + RA + psi R = -S (Matrix Market or .npy in and out). Balanced Bartels-Stewart with iterative "
      "refinement; an ill-conditioned R is written when its forward error estimate is <= 1e-8 (see --strict). "
      "S must be symmetric to rounding (4 n u, then symmetrized with a note) and need not be definite.");
  app->add_option("--a", args->a, "A (Matrix Market .mtx or NumPy .npy)")->required();
  app->add_option("--s", args->s,
                  "S (.mtx or .npy, symmetric to rounding; default I; S = -I or indefinite S give an R that is not "
                  "positive definite)");
  app->add_option("--psi", args->psi, "shift psi >= 0 (default 0)")->check(CLI::NonNegativeNumber);
  app->add_option("-o,--output", args->out, "where to write R (.npy if the name ends so, else Matrix Market)");
  app->add_flag("--strict", args->strict,
                "refuse (exit 1, nothing written) any ill-conditioned R, however accurate its refined estimate");
  app->add_flag("--json", args->json, "print one JSON document on stdout");
  return {app, [args] { return RunLyap(*args); }};
}

}  // namespace stabilis::cli
