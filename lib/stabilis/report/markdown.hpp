// Text pieces every report and every document writer shares: numbers for prose and tables,
// Markdown cells and matrices, and the `generator` and `spec` fields that every JSON document
// Stabilis writes carries (design.json, simulation.json, alpha_tuning.json, export manifests).
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "stabilis/linalg/dense.hpp"
#include "stabilis/model/spec.hpp"

namespace stabilis::report {

// A number for a report's text and tables: six significant digits ("{:.6g}").
std::string Num(double value);

// `text` escaped for a Markdown table cell ('|' → "\|").
std::string MarkdownCell(const std::string& text);

// A Markdown table of M with row and column labels (entries by Num).
// @pre rows.size() == M.rows(), cols.size() == M.cols().
std::string MatrixMarkdown(const Eigen::MatrixXd& M, const std::vector<std::string>& rows,
                           const std::vector<std::string>& cols);

// {"program": "stabilis", "version": STABILIS_VERSION, "command": command}.
nlohmann::json GeneratorToJson(const std::string& command);

// {"file", "name", "sha256", "design_sha256"} of the spec a document was made from (the file's
// hash and model::SpecDesignHash).
nlohmann::json SpecReferenceToJson(const model::PlantSpec& spec);

}  // namespace stabilis::report
