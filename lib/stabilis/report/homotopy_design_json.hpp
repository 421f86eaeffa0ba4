// The homotopy design document (schema "stabilis.homotopy-design", version 1): the homotopy
// controller's settings (`controller`) and its outer loop's certificate (`certificate`, written
// since the outer-loop verification was added; lib/stabilis/report/design_json.md).
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "stabilis/certify/certificate.hpp"
#include "stabilis/homotopy/outer_loop_certificate.hpp"

namespace stabilis::report {

inline constexpr const char* kHomotopyDesignSchema = "stabilis.homotopy-design";

// The `certificate` section: status, certified, ψ, ψ_max, R, λ bounds, μ, φ and the verdict.
nlohmann::json OuterLoopCertificateToJson(const homotopy::OuterLoopCertificate& outer);

// The claim of a homotopy design document. @throws InputError naming the file and the field.
homotopy::OuterLoopClaim ParseOuterLoopClaim(const nlohmann::json& doc, const std::string& path);

}  // namespace stabilis::report
