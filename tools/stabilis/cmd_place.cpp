// `stabilis place --a A --b B --poles "-1,-2,-3+4i,-3-4i" [--method YT|KNV0] [--json] [-o K]`: the
// bare robust pole placement design::PlacePoles (Tits–Yang / KNV, Schur fallback), matrices in
// .mtx or .npy (by extension); K (u = −K x) written to -o, as .npy when it ends so, on success only.
// Exit 0 placed (K written), 1 not placed: an uncontrollable mode of (A, B) is not among the
// poles, or both paths failed numerically (nothing written); 2 bad input (nothing written).
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <iostream>

#include "cli.hpp"
#include "stabilis/analysis/spectrum.hpp"
#include "stabilis/design/designer.hpp"
#include "stabilis/design/pole_placement.hpp"
#include "stabilis/model/error.hpp"
#include "stabilis/model/matrix_file.hpp"
#include "stabilis/model/pole_list.hpp"
#include "stabilis/report/json_values.hpp"

namespace stabilis::cli {
namespace {

struct PlaceArgs {
  std::string a, b, poles, method = "tits_yang", out;
  bool json = false;
};

// Exit 1 without a gain: the pair cannot take the request, or the placement failed numerically.
int PlaceRefused(const PlaceArgs& args, const std::string& why, const Eigen::VectorXcd& modes) {
  if (args.json) {
    PrintJson({{"command", "place"},
               {"success", false},
               {"message", why},
               {"uncontrollable_modes", report::ComplexVectorToJson(modes)},
               {"output", ""}});
  } else {
    std::cerr << "stabilis place: " << why << "\nK not written\n";
  }
  return kNegativeVerdict;
}

std::string PlaceText(const design::PolePlacementResult& r, const PlaceArgs& args) {
  std::string out = fmt::format("placed {} poles of A - B K (u = -K x), {} path: {}\n",
                                r.requested.size(), design::ToString(r.path), r.message);
  out += fmt::format("  {:>28}  {:>28}  {:>10}\n", "requested", "achieved", "rel. error");
  const double pole_floor = 1.5e-8 * r.requested.cwiseAbs().maxCoeff();  // √ε max|λ|, as PlacePoles
  for (Eigen::Index k = 0; k < r.requested.size(); ++k) {
    const std::complex<double> want = r.requested(k), got = r.achieved(k);
    out += fmt::format("  {:>28}  {:>28}  {:>10.2e}\n", analysis::EigenvalueToString(want),
                       analysis::EigenvalueToString(got),
                       std::abs(got - want) / std::max({std::abs(want), pole_floor, 1e-300}));
  }
  out += fmt::format("max relative pole error {:.3g}, characteristic polynomial error {:.3g}\n",
                     r.max_relative_pole_error, r.char_poly_relative_error);
  out += fmt::format("eigenvector condition kappa(X) = {:.4g}, |det X| = {:.4g}{}\n",
                     r.eigenvector_condition, r.abs_det_X,
                     r.defective ? " (defective: A - B K is not diagonalisable)" : "");
  out += fmt::format("{} sweeps, {}\n", r.iterations,
                     r.converged ? "converged" : "NOT converged (K still placed)");
  out += "K =\n";
  for (Eigen::Index i = 0; i < r.K.rows(); ++i) {
    for (Eigen::Index j = 0; j < r.K.cols(); ++j)
      out += fmt::format(" {:>14.8g}", r.K(i, j) + 0.0);  // no "-0"
    out += "\n";
  }
  if (!args.out.empty())
    out += fmt::format("wrote K ({}×{}) to {}\n", r.K.rows(), r.K.cols(), args.out);
  return out;
}

int RunPlace(const PlaceArgs& args) {
  const MatrixPair pair = ReadMatrixPair(args.a, args.b);
  const Eigen::VectorXcd poles = model::ParsePoleList(args.poles, "--poles");
  if (poles.size() != pair.A.rows())
    throw InputError({"--poles", 0, 0},
                     fmt::format("{} poles given, expected {} (one per state of the {}×{} A)",
                                 poles.size(), pair.A.rows(), pair.A.rows(), pair.A.rows()));
  design::PolePlacementOptions options;
  if (!design::StringToPolePlacementMethod(args.method, &options.method))
    throw InputError({"--method", 0, 0},
                     "expected tits_yang (also YT, TY) or knv0, found '" + args.method + "'");

  design::PolePlacementResult r;
  try {
    r = design::PlacePoles(pair.A, pair.B, poles, options);
  } catch (const design::UncontrollableModeError& e) {
    return PlaceRefused(args, e.what(), e.modes());
  }
  if (!r.success) return PlaceRefused(args, r.message, Eigen::VectorXcd());
  const std::vector<std::string> warnings = design::PlacementWarnings(r);
  for (const std::string& w : warnings) std::cerr << "stabilis place: warning: " << w << "\n";
  if (!args.out.empty()) {
    WriteFileAtomically(args.out, model::FormatMatrixFile(args.out, r.K,
                                                          "K with u = -K x placing " + args.poles +
                                                              "; written by stabilis place"));
  }
  if (!args.json) {
    std::cout << PlaceText(r, args);
    return kSuccess;
  }
  PrintJson({{"command", "place"},
             {"success", true},
             {"n", pair.A.rows()},
             {"m", pair.B.cols()},
             {"method", design::ToString(options.method)},
             {"path", design::ToString(r.path)},
             {"fallback_reason", r.fallback_reason},
             {"message", r.message},
             {"requested", report::ComplexVectorToJson(r.requested)},
             {"achieved", report::ComplexVectorToJson(r.achieved)},
             {"max_relative_pole_error", report::DoubleToJson(r.max_relative_pole_error)},
             {"char_poly_relative_error", report::DoubleToJson(r.char_poly_relative_error)},
             {"eigenvector_condition", report::DoubleToJson(r.eigenvector_condition)},
             {"abs_det_X", report::DoubleToJson(r.abs_det_X)},
             {"iterations", r.iterations},
             {"converged", r.converged},
             {"defective", r.defective},
             {"unstable_requested", report::ComplexVectorToJson(Eigen::Map<const Eigen::VectorXcd>(
                                        r.unstable_requested.data(),
                                        static_cast<Eigen::Index>(r.unstable_requested.size())))},
             {"warnings", warnings},
             {"K", report::MatrixToJson(r.K)},
             {"output", args.out}});
  return kSuccess;
}

}  // namespace

Command AddPlaceCommand(CLI::App& parent) {
  auto args = std::make_shared<PlaceArgs>();
  CLI::App* app = parent.add_subcommand(
      "place",
      "Place the poles of A - B K (u = -K x) by robust eigenvector assignment (Tits-Yang or KNV "
      "method 0, "
      "Schur fallback); A and B in Matrix Market (.mtx) or NumPy (.npy, a 1-D array is a column)");
  app->add_option("--a", args->a, "A, n×n (.mtx or .npy)")->required();
  app->add_option("--b", args->b, "B, n×m (.mtx or .npy)")->required();
  app->add_option("--poles", args->poles,
                  "n poles, e.g. \"-1,-2,-3+4i,-3-4i\" (complex ones in conjugate pairs)")
      ->required();
  app->add_option("--method", args->method, "tits_yang (YT, TY; default) or knv0");
  app->add_option("-o,--output", args->out,
                  "where to write K (m×n; .npy if the name ends so, else Matrix Market)");
  app->add_flag("--json", args->json, "print one JSON document on stdout");
  return {app, [args] { return RunPlace(*args); }};
}

}  // namespace stabilis::cli
