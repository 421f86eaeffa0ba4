// `stabilis report SPEC -o DIR`: the report of pipeline::MakeReport (report_stage.hpp) —
// design + verify + ε(ψ) + simulate + baseline for a state-feedback spec, the homotopy report for
// a homotopy spec — rendered in memory and written at the end (each file atomically), so a
// failure leaves DIR as it was. Exit 0; 1 when the design is not accepted or not verified (a
// homotopy spec: a scenario fails its demands, or no α meets the |u| bound); 2 on bad input.
#include "cli.hpp"
#include "pipeline.hpp"
#include "stabilis/pipeline/report_stage.hpp"

namespace stabilis::cli {
namespace {

struct ReportArgs {
  std::string spec, out_dir;
  int seeds = 0;
  bool json = false;
};

int RunReport(const ReportArgs& args) {
  pipeline::ReportRequest request;
  request.seeds = args.seeds;
  request.progress = TerminalProgress();
  request.command = g_command_line;
  const pipeline::RenderedReport report = pipeline::MakeReport(model::ReadPlantSpec(args.spec), request);
  const int code = report.ok ? kSuccess : kNegativeVerdict;
  WriteReportFiles(args.out_dir, report.files, args.json, code);
  return code;
}

}  // namespace

Command AddReportCommand(CLI::App& parent) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* app = parent.add_subcommand("report", "Design, verify, simulate and write report.md with SVG plots");
  app->add_option("SPEC", args->spec, "plant spec (YAML)")->required();
  app->add_option("-o,--output", args->out_dir, "folder for the report")->required();
  app->add_option("--seeds", args->seeds, "Monte Carlo runs (default: the spec's)")->check(CLI::Range(1, 1000000));
  app->add_flag("--json", args->json, "print {out_dir, files, exit_code, summary} on stdout");
  return {app, [args] { return RunReport(*args); }};
}

}  // namespace stabilis::cli
