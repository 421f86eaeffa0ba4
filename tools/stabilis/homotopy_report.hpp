// `stabilis report SPEC -o DIR` for a spec with a `homotopy` section and no `controller`
// section (Borisevich & Schullerus): plant, relative degrees, decoupling matrix and its
// singular set, the outer loop's certificate, the spec's scenarios (run by
// homotopy::RunScenarios, one subsection each), the α trade-off, plots (SVG) and summary.json
// (the numbers tests/reports/reports_test.cpp compares).
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "stabilis/homotopy/alpha_tuning.hpp"
#include "stabilis/model/spec.hpp"

namespace stabilis::cli {

// Writes DIR/report.md, DIR/*.svg, DIR/design.json, DIR/alpha_tuning.json and DIR/summary.json
// (rendered in memory, each written atomically at the end; `print_json`: cli::WriteReportFiles' document
// on stdout). Exit 0; 1 when a scenario marked
// must_arrive does not reach λ = 1 (or a sampled one fails) or no α satisfies the |u| bound.
// @throws InputError for a bad spec (the whole spec, scenarios included, is read first).
int RunHomotopyReport(const std::string& spec_path, const std::string& out_dir, bool print_json);

// One point of the α trade-off curve as written to alpha_tuning.json and summary.json.
nlohmann::json AlphaSampleToJson(const homotopy::AlphaSample& sample);

}  // namespace stabilis::cli
