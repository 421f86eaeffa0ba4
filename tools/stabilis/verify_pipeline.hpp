// The verify stage as a function, shared by `verify` and `report`.
#pragma once

#include <string>

#include "stabilis/certify/verify_certificate.hpp"

namespace stabilis::cli {

struct VerifyOutcome {
  certify::verify::VerificationReport report;
  bool verified = false;
  std::string method;     // "exact" / "rigorous"
  bool exact_data = false;  // A and B were exact rationals
  std::string spec_path;
};

// Re-checks design_path's certificate against its spec (spec_override: another path, or
// empty). method: auto | exact | rigorous. @throws InputError for unreadable inputs.
VerifyOutcome VerifyDesignFile(const std::string& design_path, const std::string& spec_override,
                               const std::string& method);

}  // namespace stabilis::cli
