// The homotopy design document (schema "stabilis.homotopy-design", version 1): the homotopy
// controller's settings (`controller`) and its outer loop's certificate (`certificate`, written
// since the outer-loop verification was added; lib/stabilis/report/design_json.md).
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "stabilis/certify/certificate.hpp"
#include "stabilis/homotopy/alpha_tuning.hpp"
#include "stabilis/homotopy/homotopy_problem.hpp"
#include "stabilis/homotopy/outer_loop_certificate.hpp"

namespace stabilis::report {

inline constexpr const char* kHomotopyDesignSchema = "stabilis.homotopy-design";

// The `certificate` section: status, certified, ψ, ψ_max, R, λ bounds, μ, φ and the verdict.
nlohmann::json OuterLoopCertificateToJson(const homotopy::OuterLoopCertificate& outer);

// The whole homotopy design document: generator, spec, `controller` (the law's settings, the
// spec's α and the tuned one when `tune` is given and ok) and `certificate`.
nlohmann::json HomotopyDesignToJson(const homotopy::HomotopyProblem& problem, const homotopy::OuterLoopCertificate& outer,
                                    const homotopy::AlphaTuningResult* tune, const std::string& command);

// One point of the α trade-off curve (alpha_tuning.json's curve, the report's summary.json).
nlohmann::json AlphaSampleToJson(const homotopy::AlphaSample& sample);

// alpha_tuning.json: generator, spec and `tuning` (param "alpha", objective, optimizer,
// evaluations, ok, the spec's α, u_max, the curve, the message; alpha_best and best when ok).
nlohmann::json AlphaTuningToJson(const homotopy::HomotopyProblem& problem, const homotopy::AlphaTuningResult& tune,
                                 const std::string& command);

// The claim of a homotopy design document. @throws InputError naming the file and the field.
homotopy::OuterLoopClaim ParseOuterLoopClaim(const nlohmann::json& doc, const std::string& path);

}  // namespace stabilis::report
