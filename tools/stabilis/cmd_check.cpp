// `stabilis check SPEC`: parse the spec, find the operating point, linearize exactly, and
// judge controllability three ways (pipeline::CheckPlant, check_stage.hpp). Exit 0 when
// controllable, 1 when not, when trim fails (the error is printed on stderr) or when the point is
// not an equilibrium and the spec does not declare it one (operating_point.equilibrium: false),
// or, for a homotopy spec, when its controller cannot come to rest at y = y_ref (the decoupling
// matrix is singular at every equilibrium, or undefined at the target: pipeline/
// homotopy_target.hpp; singular at the operating point only is a WARNING); 2 on bad input.
#include <iostream>

#include "cli.hpp"
#include "stabilis/pipeline/check_stage.hpp"

namespace stabilis::cli {
namespace {

struct CheckArgs {
  std::string spec;
  bool json = false;
  bool symbolic = false;
  bool latex = false;
};

int RunCheck(const CheckArgs& args) {
  const pipeline::CheckResult check = pipeline::CheckPlant(model::ReadPlantSpec(args.spec));
  const pipeline::CheckRendering rendering{args.symbolic,
                                           args.latex ? model::TextFormat::kLatex : model::TextFormat::kPlain};
  if (args.json) {
    PrintJson(pipeline::CheckToJson(check, rendering));
  } else {
    std::cout << pipeline::CheckToText(check, rendering);
  }
  if (check.trim_failed()) {
    std::cerr << check.plant.spec.file << ": error: " << check.plant.point.trim.message << "\n";
  }
  return check.ok() ? kSuccess : kNegativeVerdict;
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
