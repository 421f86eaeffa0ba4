// `stabilis report` as a library call: the numbers of a report in a typed model, then a renderer
// into report.md, SVG plots, design.json, simulation.json and summary.json (in memory).
//
// For a state-feedback spec (a `controller` section), BuildStateFeedbackReport runs the whole
// pipeline: controllability of the exact linearization, the design stage (gains, certificate,
// design.json), the independent verifier on design.json's text as written, ε(ψ) over (0, ψ_max)
// by the interval proof, and, when the spec has a `simulation` section, the simulate stage on
// that same document. A homotopy spec gets homotopy_report.hpp's report. MakeReport picks.
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "stabilis/analysis/controllability.hpp"
#include "stabilis/certify/psi_tuning.hpp"
#include "stabilis/model/spec.hpp"
#include "stabilis/pipeline/design_stage.hpp"
#include "stabilis/pipeline/plant.hpp"
#include "stabilis/pipeline/progress.hpp"
#include "stabilis/pipeline/report_files.hpp"
#include "stabilis/pipeline/robust_study.hpp"
#include "stabilis/pipeline/sampled_study.hpp"
#include "stabilis/pipeline/simulate_stage.hpp"
#include "stabilis/pipeline/verify_stage.hpp"

namespace stabilis::pipeline {

struct ReportRequest {
  int seeds = 0;  // Monte Carlo runs; ≤ 0: the spec's
  Progress progress;  // the stages (design, verify, the ε_T(ψ) scan, simulation, sampled study) and their steps
  std::string command;  // the command line, for the banner and the documents' generator field
};

struct StateFeedbackReport {
  LoadedPlant plant;
  DesignOutcome design;  // its controllability is the report's
  std::string design_text;                        // design.json as written
  std::optional<VerifyStageResult> verification;  // of design_text; when a certificate was computed
  std::optional<certify::PsiTuningResult> eps_of_psi;  // likewise: ε(ψ) sampled over (0, ψ_max)
  std::optional<SimulationOutcome> simulation;    // when the spec has a simulation section
  std::optional<SampledStudy> sampled_study;      // when the design has a sampled certificate
  // When the certificate is robust (the spec has parameter ranges): the certificate on the box
  // scaled from 0 to past the margin, and the runs on plants drawn from the box.
  std::vector<certify::RobustScalePoint> robust_scan;
  std::optional<RobustStudy> robust_study;

  // The design met its request and, when it has a certificate, the verifier proves design.json.
  bool ok() const;
};

// @throws InputError for a bad spec or a trim failure (before anything is computed).
StateFeedbackReport BuildStateFeedbackReport(LoadedPlant plant, const ReportRequest& request);
ReportFiles RenderStateFeedbackReport(const StateFeedbackReport& report, const std::string& command);

struct RenderedReport {
  ReportFiles files;
  bool ok = false;  // the report's ok(): exit 0 for the CLI, else 1
};

// The homotopy report for a homotopy spec, the state-feedback report otherwise.
// @throws InputError as the two builders do.
RenderedReport MakeReport(const model::PlantSpec& spec, const ReportRequest& request);

}  // namespace stabilis::pipeline
