// The report of a homotopy spec (a `homotopy` section and no `controller` section; Borisevich &
// Schullerus): the numbers in a typed model, then a renderer.
//
// BuildHomotopyReport computes everything a report shows: the problem (the whole spec read and
// checked first, scenarios included), whether the controller can come to rest at the target at all
// (the rank of the decoupling matrix there: printed first), the outer loop's certificate (re-proven by the verifier),
// every scenario of the spec's `scenarios` (homotopy::RunScenarios) and the α trade-off
// (homotopy::TuneAlpha, Remark 2). RenderHomotopyReport turns that model into report.md (plant,
// relative degrees, decoupling matrix and its singular set, controller and switching rule,
// certificate — after the runs that failed, and with what it does not cover in its verdict's line —,
// one subsection per scenario, α), SVG plots, design.json, alpha_tuning.json and
// summary.json (the numbers tests/reports compares). Nothing here depends on the spec's name.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "stabilis/homotopy/alpha_tuning.hpp"
#include "stabilis/homotopy/homotopy_problem.hpp"
#include "stabilis/homotopy/outer_loop_certificate.hpp"
#include "stabilis/homotopy/scenario_run.hpp"
#include "stabilis/homotopy/target_diagnosis.hpp"
#include "stabilis/model/spec.hpp"
#include "stabilis/pipeline/progress.hpp"
#include "stabilis/pipeline/report_files.hpp"

namespace stabilis::pipeline {

struct HomotopyReport {
  // Held by pointer: each ScenarioResult points at its scenario inside the problem.
  std::unique_ptr<const homotopy::HomotopyProblem> problem;
  // Whether the controller can come to rest at the target (homotopy_target.hpp); absent when the
  // spec's operating point is a trim that did not converge.
  std::optional<homotopy::TargetDiagnosis> target;
  homotopy::OuterLoopCertificate outer;
  std::vector<homotopy::ScenarioResult> scenarios;  // in the spec's order
  homotopy::AlphaTuningOptions tuning_options;
  homotopy::AlphaTuningResult tuning;

  // Every scenario met its demands (must_arrive, accuracy) and some α satisfies the |u| bound.
  bool ok() const;
};

// @throws InputError for a bad spec, with the position of the first problem, before anything is computed.
// `progress` (progress.hpp) hears the stages: the target and the outer loop's certificate, the
// scenarios, the choice of α.
HomotopyReport BuildHomotopyReport(const model::PlantSpec& spec, const Progress& progress = {});

// `command`: the command line, for the banner and the documents' generator field.
ReportFiles RenderHomotopyReport(const HomotopyReport& report, const std::string& command);

}  // namespace stabilis::pipeline
