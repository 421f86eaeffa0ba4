#include "stabilis/report/markdown.hpp"

#include <fmt/core.h>

namespace stabilis::report {

std::string Num(double value) { return fmt::format("{:.6g}", value); }

std::string MarkdownCell(const std::string& text) {
  std::string s;
  for (char c : text) {
    if (c == '|') s += '\\';
    s += c;
  }
  return s;
}

std::string MatrixMarkdown(const Eigen::MatrixXd& M, const std::vector<std::string>& rows,
                           const std::vector<std::string>& cols) {
  std::string s = "| |";
  for (const auto& c : cols) s.append(" ").append(c).append(" |");
  s += "\n|---|";
  for (size_t j = 0; j < cols.size(); ++j) s += "---|";
  s += "\n";
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    s.append("| ").append(rows[i]).append(" |");
    for (Eigen::Index j = 0; j < M.cols(); ++j) s.append(" ").append(Num(M(i, j))).append(" |");
    s += "\n";
  }
  return s;
}

nlohmann::json GeneratorToJson(const std::string& command) {
  return {{"program", "stabilis"}, {"version", STABILIS_VERSION}, {"command", command}};
}

nlohmann::json SpecReferenceToJson(const model::PlantSpec& spec) {
  return {{"file", spec.file}, {"name", spec.name}, {"sha256", spec.hash}, {"design_sha256", spec.design_hash}};
}

}  // namespace stabilis::report
