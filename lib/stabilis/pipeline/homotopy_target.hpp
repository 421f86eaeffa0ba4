// The diagnosis of a homotopy spec's target (homotopy/target_diagnosis.hpp) where a user first
// meets it: `check` (text and --json), `simulate` on a homotopy spec, and the top of the homotopy
// report. The target is the spec's operating point (explicit, or found by trim); this file finds
// it, runs the diagnosis and renders it in the spec's names.
//
// A target in the singular set of the decoupling matrix (or where the matrix is undefined) is a
// negative verdict of `check` (exit 1, like an uncontrollable plant): the spec asks for a
// homotopy controller to come to rest at y_ref, and no controller of that family can rest there.
// `simulate` and `report` print it first and keep their exit codes, which their runs decide.
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>

#include "stabilis/analysis/operating_point.hpp"
#include "stabilis/homotopy/homotopy_problem.hpp"
#include "stabilis/homotopy/target_diagnosis.hpp"

namespace stabilis::pipeline {

// At `point` (the check's operating point); nullopt when it is a trim that did not converge
// (there is no target to judge; the check says why).
std::optional<homotopy::TargetDiagnosis> DiagnoseHomotopyTarget(const homotopy::HomotopyProblem& problem,
                                                                const analysis::OperatingPoint& point);
// The same after finding the spec's operating point (analysis::FindOperatingPoint).
std::optional<homotopy::TargetDiagnosis> DiagnoseHomotopyTarget(const homotopy::HomotopyProblem& problem);

// No run of the homotopy family can come to rest at y = y_ref: A is singular at every equilibrium
// (TargetDiagnosis::singular_at_every_equilibrium), or not defined at the target. A negative
// verdict of `check` (exit 1).
bool TargetUnreachable(const homotopy::TargetDiagnosis& diagnosis);
// Something to warn about: TargetUnreachable, or A singular at the operating point only (a run
// cannot rest there; whether it rests at another point with the same outputs, the runs show).
bool TargetWarning(const homotopy::TargetDiagnosis& diagnosis);

// The block `check` and `simulate` print: "homotopy target:" and indented lines, the first a
// WARNING when TargetWarning, each line ending in a newline.
std::string TargetDiagnosisToText(const homotopy::TargetDiagnosis& diagnosis,
                                  const homotopy::HomotopyProblem& problem);
// The report's section "## Target" (markdown, ends with a blank line).
std::string TargetDiagnosisToMarkdown(const homotopy::TargetDiagnosis& diagnosis,
                                      const homotopy::HomotopyProblem& problem);
// `check --json`'s "homotopy_target" and simulation.json's "target": status, reachable, the point,
// A(x*), its singular values, determinant, rank and the tolerance with its parts, in spec names.
nlohmann::json TargetDiagnosisToJson(const homotopy::TargetDiagnosis& diagnosis,
                                     const homotopy::HomotopyProblem& problem);

}  // namespace stabilis::pipeline
