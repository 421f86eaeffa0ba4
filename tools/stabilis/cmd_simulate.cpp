// `stabilis simulate SPEC [--design DESIGN.json] [--seeds N] [--x0 "v1,…"] [--t-final T] [-o DIR]`:
// the designed controller (the runtime library's code, fed from design.json) and the spec's
// sliding-mode baseline in closed loop with the plant under the spec's disturbances; a recorded
// run and a Monte Carlo over N seeds. --x0 and --t-final replace simulation.x0 and .t_final for
// this run (a design.json stays the spec's: neither is part of the design hash); simulation.json's
// setup records the values used and, in `overridden`, the spec's values they replaced. Writes
// DIR/simulation.json, DIR/trajectory.csv (and baseline_trajectory.csv).
// Exit 0; 1 when a nominal run diverged or the solver failed; 2 on bad input (a malformed
// override: "--x0:1:COL: error: …").
// For a homotopy spec (a `homotopy` section and no `controller`): the spec's scenarios
// (homotopy/scenario_spec.hpp), continuous and sampled, written as DIR/simulation.json
// (report/homotopy_runs_json.hpp) and DIR/SCENARIO.csv; exit 1 when a must_arrive scenario fails.
// The target's diagnosis (pipeline/homotopy_target.hpp) is printed first, and is simulation.json's
// "target"; it does not change the exit code, which the runs decide.
#include <fmt/core.h>

#include <iostream>
#include <map>
#include <optional>

#include "cli.hpp"
#include "pipeline.hpp"
#include "stabilis/pipeline/design_stage.hpp"
#include "stabilis/pipeline/homotopy_target.hpp"
#include "stabilis/pipeline/simulate_stage.hpp"
#include "stabilis/homotopy/scenario_run.hpp"
#include "stabilis/report/homotopy_runs_json.hpp"

namespace stabilis::cli {
namespace {

struct SimulateArgs {
  std::string spec, design, out_dir;
  int seeds = 0;
  std::optional<std::string> x0, t_final;  // the option texts, when given
  bool json = false;
};

std::string Line(const char* name, const pipeline::ControllerRuns& r) {
  const auto& mc = r.monte_carlo;
  return fmt::format("  {:<14} RMSE {:.4f} (noise-free {:.4f}; {} seeds: {:.4f} ± {:.4f}, [{:.4f}, {:.4f}])  "
                     "max|u| {:.4g}  settled {}/{}\n",
                     name, r.nominal.rmse, r.noise_free.rmse, mc.runs, mc.rmse.mean, mc.rmse.std, mc.rmse.min,
                     mc.rmse.max, r.nominal.max_abs_u, mc.settled, mc.runs);
}

int RunHomotopySimulate(const SimulateArgs& args, const model::PlantSpec& spec) {
  if (!args.design.empty()) {
    throw InputError({args.design, 0, 0}, "a homotopy spec is simulated from its own 'homotopy' section; --design "
                                          "takes a state-feedback design.json");
  }
  if (args.seeds > 0) {
    throw InputError({args.spec, 0, 0}, "--seeds: a homotopy spec's noise and seeds are part of its scenarios");
  }
  if (args.x0 || args.t_final) {
    throw InputError({args.x0 ? "--x0" : "--t-final", 0, 0},
                     "a homotopy spec's starts and durations are part of its scenarios");
  }
  const homotopy::HomotopyProblem problem = homotopy::LoadHomotopyProblem(spec);
  const std::optional<homotopy::TargetDiagnosis> target = pipeline::DiagnoseHomotopyTarget(problem);
  const std::vector<homotopy::ScenarioResult> results = homotopy::RunScenarios(problem);
  nlohmann::json doc = report::HomotopySimulationToJson(problem, results);
  if (target) doc["target"] = pipeline::TargetDiagnosisToJson(*target, problem);
  bool ok = true;
  for (const auto& r : results) ok = ok && r.ok();
  if (!args.out_dir.empty()) {
    std::map<std::string, std::string> files{{"simulation.json", doc.dump(1) + "\n"}};
    for (const auto& r : results) files[r.scenario->name + ".csv"] = report::ScenarioTrajectoryCsv(problem, r);
    WriteFilesInto(args.out_dir, files);
  }
  if (args.json) {
    PrintJson(doc);
    return ok ? kSuccess : kNegativeVerdict;
  }
  std::string text = target ? pipeline::TargetDiagnosisToText(*target, problem) + "\n" : std::string();
  text += fmt::format("scenarios of {}:\n", spec.name);
  for (const auto& r : results) {
    const auto& j = doc["scenarios"][r.scenario->name];
    text += fmt::format("  {:<28} {:<10} {:<20} {}{}\n", r.scenario->name, j["simulator"].get<std::string>(),
                        j["status"].get<std::string>(),
                        r.arrived() ? fmt::format("lambda = 1 at t = {:.4g} {}", j["t_arrival"].get<double>(), spec.time_unit)
                                    : std::string("lambda never 1"),
                        r.ok() ? "" : "  (must arrive: FAILED)");
  }
  std::cout << text;
  return ok ? kSuccess : kNegativeVerdict;
}

int RunSimulate(const SimulateArgs& args) {
  const model::PlantSpec spec = model::ReadPlantSpec(args.spec);
  if (homotopy::IsHomotopySpec(spec)) return RunHomotopySimulate(args, spec);
  const LoadedPlant p = LoadPlant(args.spec, true);
  pipeline::SimulateRequest request{args.seeds, args.json ? nullptr : TerminalProgress(), g_command_line,
                                    pipeline::ParseSimulationOverrides(p.spec, args.x0, args.t_final)};
  report::DesignArtifact design;
  if (!args.design.empty()) {
    design = report::ReadDesignArtifact(args.design);
    pipeline::RequireDesignOfSpec(design, p.spec, args.design);
  } else {
    pipeline::DesignRequest design_request;
    design_request.command = g_command_line;
    design = pipeline::ComputeDesign(p, design_request).artifact;
  }
  const pipeline::SimulationOutcome out = pipeline::RunSimulations(p, design, request);
  const bool ok = out.ok();
  if (!args.out_dir.empty()) {
    std::map<std::string, std::string> files{{"simulation.json", out.document.dump(1) + "\n"},
                                             {"trajectory.csv", pipeline::TrajectoryCsv(out.proposed.nominal.trajectory, p)}};
    if (out.baseline) files["baseline_trajectory.csv"] = pipeline::TrajectoryCsv(out.baseline->nominal.trajectory, p);
    WriteFilesInto(args.out_dir, files);
  }
  if (args.json) {
    PrintJson(out.document);
    return ok ? kSuccess : kNegativeVerdict;
  }
  std::string text = fmt::format("simulation of {} from {} over {:g} {}{} (seed {}):\n", p.spec.name,
                                 request.overrides.x0 ? "--x0" : "x0", out.spec.options.t_final, p.spec.time_unit,
                                 request.overrides.t_final ? " (--t-final)" : "", out.spec.seed);
  text += Line("proposed", out.proposed);
  if (out.baseline) text += Line("sliding mode", *out.baseline);
  const auto& m = out.proposed.nominal_metrics;
  if (m.claim_checked) {
    text += fmt::format("  certificate: e(0) in the region; max e'Re/c = {:.3g}, max |e|^2/envelope = {:.3g}: {}\n",
                        m.max_region_level, m.max_envelope_ratio, m.claim_held ? "held" : "VIOLATED");
  } else {
    text += "  certificate: not checked (no certified region, or x0 outside it)\n";
  }
  if (!ok) text += "  a nominal run did not finish: " + out.proposed.nominal.message + "\n";
  std::cout << text;
  return ok ? kSuccess : kNegativeVerdict;
}

}  // namespace

Command AddSimulateCommand(CLI::App& parent) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* app = parent.add_subcommand("simulate", "Simulate the designed controller and the baseline, with Monte Carlo");
  app->add_option("SPEC", args->spec, "plant spec (YAML) with a simulation section, or a homotopy spec")->required();
  app->add_option("--design", args->design, "design.json (default: design from the spec now)");
  app->add_option("--seeds", args->seeds, "Monte Carlo runs (default: the spec's monte_carlo)")->check(CLI::Range(1, 1000000));
  app->add_option("--x0", args->x0, "initial state for this run instead of simulation.x0: \"v1,v2,...\" (one per state, or one for all)");
  app->add_option("--t-final", args->t_final, "duration for this run instead of simulation.t_final (> 0)");
  app->add_option("-o,--output", args->out_dir, "folder for simulation.json and the trajectories");
  app->add_flag("--json", args->json, "print simulation.json on stdout");
  return {app, [args] { return RunSimulate(*args); }};
}

}  // namespace stabilis::cli
