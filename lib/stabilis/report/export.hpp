// `stabilis export`: a design.json turned into what an embedded controller includes.
//
//   c-header    C99 header: one const struct with K, x*, u*, limits, Ts and the certificate
//               summary, self-contained (only <math.h> for INFINITY), nothing that allocates.
//   cpp-header  C++17 header: a constexpr stabilis::runtime::StateFeedbackParams<N, M> and the
//               certificate summary, for the runtime library (lib/stabilis/runtime).
//   json        schema "stabilis.runtime" v1, read by the optional loader
//               stabilis/runtime_json/load_state_feedback.hpp (desktop / ROS use).
//
// Every number is written with 17 significant digits, so the three forms hold the same doubles
// bit for bit. Each output starts with a banner: generated, by which command, from which design
// (SHA-256 of the design.json bytes) and spec.
#pragma once

#include <string>
#include <vector>

#include "stabilis/report/design_json.hpp"

namespace stabilis::report {

enum class ExportFormat { kCHeader, kCppHeader, kJson };
std::string ExportFormatToString(ExportFormat format);
bool StringToExportFormat(const std::string& text, ExportFormat* format);

inline constexpr const char* kRuntimeSchema = "stabilis.runtime";
inline constexpr int kRuntimeSchemaVersion = 1;

struct ExportInput {
  const DesignArtifact* design = nullptr;
  std::string design_sha256;  // of the design.json bytes
  std::string command;        // the command line, for the banner
};

// {"a", "b"}: names as a C/C++ initializer of string literals (each JSON-escaped, which is a
// valid C string literal for printable names).
std::string NameInitializer(const std::vector<std::string>& names);

// The identifier stem used in generated names: the spec's name in lower case with every
// character outside [a-z0-9_] replaced by '_' (and a leading '_' before a digit).
std::string ExportIdentifier(const std::string& spec_name);

// @throws InputError when the design cannot be embedded (non-finite gains or operating point).
std::string ExportDesign(const ExportInput& input, ExportFormat format);

}  // namespace stabilis::report
