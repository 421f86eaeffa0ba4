// `stabilis export DESIGN.json --format c-header|cpp-header|json -o FILE`: the gains, operating
// point, limits, sample period and certificate summary of a design, as something an embedded
// controller includes (lib/stabilis/report/export.hpp). Exit 0, or 2 on bad input (nothing
// is written then).
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli.hpp"
#include "pipeline.hpp"
#include "stabilis/model/error.hpp"
#include "stabilis/model/sha256.hpp"
#include "stabilis/report/design_json.hpp"
#include "stabilis/report/export.hpp"

namespace stabilis::cli {
namespace {

struct ExportArgs {
  std::string design;
  std::string format;
  std::string output;
};

int RunExport(const ExportArgs& args) {
  std::ifstream in(args.design, std::ios::binary);
  if (!in) throw InputError({args.design, 0, 0}, "cannot read the file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string bytes = buffer.str();
  report::ExportFormat format;
  if (!report::StringToExportFormat(args.format, &format)) {
    throw InputError({args.design, 0, 0}, "--format must be c-header, cpp-header or json, found '" + args.format + "'");
  }
  const report::DesignDocument doc = report::ParseDesignDocument(bytes, args.design);
  report::ExportInput input{&doc, model::Sha256Hex(bytes), g_command_line};
  const std::string text = report::ExportDesign(input, format);
  if (args.output.empty() || args.output == "-") {
    std::cout << text;
  } else {
    WriteFileAtomically(args.output, text);
    std::cerr << "wrote " << args.output << "\n";
  }
  return kSuccess;
}

}  // namespace

Command AddExportCommand(CLI::App& parent) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* app = parent.add_subcommand("export", "Export a design for the embedded runtime (C/C++ header or JSON)");
  app->add_option("DESIGN", args->design, "design.json written by stabilis design")->required();
  app->add_option("--format", args->format, "c-header | cpp-header | json")->required();
  app->add_option("-o,--output", args->output, "output file ('-' or none: stdout)");
  return {app, [args] { return RunExport(*args); }};
}

}  // namespace stabilis::cli
