// `stabilis export DESIGN.json --format c-header|cpp-header|json -o FILE`: the gains, operating
// point, limits, sample period and certificate summary of a design, as something an embedded
// controller includes (lib/stabilis/report/export.hpp).
// `stabilis export SPEC.yaml --format cpp-header [--sample-period TS] -o FILE` for a plant spec
// with a `homotopy:` section: the generated model functions and parameters of the sampled
// homotopy controller (lib/stabilis/report/homotopy_export.hpp); a spec is recognised by its
// .yaml / .yml extension. Exit 0; 1 for a design that was not accepted (controller.accepted false:
// nothing is written unless --force, and then the banner says why); 2 on bad input (nothing is
// written then).
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli.hpp"
#include "pipeline.hpp"
#include "stabilis/model/error.hpp"
#include "stabilis/model/sha256.hpp"
#include "stabilis/report/design_json.hpp"
#include "stabilis/homotopy/homotopy_problem.hpp"
#include "stabilis/model/spec.hpp"
#include "stabilis/report/export.hpp"
#include "stabilis/report/homotopy_export.hpp"

namespace stabilis::cli {
namespace {

struct ExportArgs {
  std::string design;
  std::string format;
  std::string output;
  double sample_period = 0;  // homotopy specs only; 0: the spec's homotopy.sample_period
  bool json = false;         // print what was written as JSON (needs -o FILE)
  bool force = false;        // export a design that was not accepted (the banner says why)
};

bool IsPlantSpec(const std::string& path) {
  auto ends_with = [&](const std::string& suffix) {
    return path.size() >= suffix.size() && path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  return ends_with(".yaml") || ends_with(".yml");
}

bool ToStdout(const ExportArgs& args) { return args.output.empty() || args.output == "-"; }

void Emit(const ExportArgs& args, const std::string& text) {
  if (ToStdout(args)) {
    std::cout << text;
    return;
  }
  WriteFileAtomically(args.output, text);
  if (args.json) {
    PrintJson({{"output", args.output}, {"format", args.format}, {"bytes", text.size()},
               {"sha256", model::Sha256Hex(text)}});
  } else {
    std::cerr << "wrote " << args.output << "\n";
  }
}

int RunHomotopyExport(const ExportArgs& args) {
  if (args.format != "cpp-header") {
    throw InputError({args.design, 0, 0},
                     "a homotopy spec exports only as --format cpp-header, found '" + args.format + "'");
  }
  const model::PlantSpec spec = model::ReadPlantSpec(args.design);
  const homotopy::HomotopyProblem problem = homotopy::LoadHomotopyProblem(spec);
  const double Ts = args.sample_period > 0 ? args.sample_period : problem.settings.sample_period;
  report::HomotopyExportInput input{&problem, Ts, g_command_line};
  Emit(args, report::ExportHomotopyHeader(input));
  return kSuccess;
}

int RunExport(const ExportArgs& args) {
  if (args.json && ToStdout(args)) {
    throw InputError({args.design, 0, 0}, "--json describes the file written: it needs -o FILE (without it the "
                                          "export itself is printed on stdout)");
  }
  if (IsPlantSpec(args.design)) return RunHomotopyExport(args);
  std::ifstream in(args.design, std::ios::binary);
  if (!in) throw InputError({args.design, 0, 0}, "cannot read the file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string bytes = buffer.str();
  report::ExportFormat format;
  if (!report::StringToExportFormat(args.format, &format)) {
    throw InputError({args.design, 0, 0}, "--format must be c-header, cpp-header or json, found '" + args.format + "'");
  }
  const report::DesignArtifact doc = report::DesignArtifactFromText(bytes, args.design);
  if (!doc.controller.accepted && !args.force) {
    // A negative verdict, not bad input: the gains exist but do not meet their request.
    std::cerr << args.design << ": error: the design was not accepted ("
              << (doc.controller.message.empty() ? "controller.accepted is false" : doc.controller.message)
              << "); nothing exported (pass --force to export it with the reason in the banner)\n";
    return kNegativeVerdict;
  }
  report::ExportInput input{&doc, model::Sha256Hex(bytes), g_command_line};
  Emit(args, report::ExportDesign(input, format));
  return kSuccess;
}

}  // namespace

Command AddExportCommand(CLI::App& parent) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* app = parent.add_subcommand("export", "Export a design for the embedded runtime (C/C++ header or JSON)");
  app->add_option("DESIGN", args->design,
                  "design.json written by stabilis design, or a plant spec (.yaml) with a homotopy section")
      ->required();
  app->add_option("--format", args->format, "c-header | cpp-header | json")->required();
  app->add_option("-o,--output", args->output, "output file ('-' or none: stdout)");
  app->add_option(
         "--sample-period", args->sample_period,
         "homotopy specs: sample period Ts of the runtime controller, in the spec's time_unit "
         "(default: the spec's homotopy.sample_period, 1e-3 when absent)")
      ->check(CLI::PositiveNumber);
  app->add_flag("--json", args->json, "print {output, format, bytes, sha256} of the file written (needs -o)");
  app->add_flag("--force", args->force, "export a design that was not accepted (its banner says why)");
  return {app, [args] { return RunExport(*args); }};
}

}  // namespace stabilis::cli
