// The design stage as a function, shared by `design`, `simulate` and `report`: gains from the
// spec's controller section, the certificate, and the design.json document.
#pragma once

#include <nlohmann/json.hpp>

#include <optional>

#include "pipeline.hpp"
#include "stabilis/certify/certificate.hpp"
#include "stabilis/certify/region.hpp"
#include "stabilis/design/designer.hpp"

namespace stabilis::cli {

struct DesignRequest {
  double psi = 0;                  // > 0 overrides the spec's certificate.psi
  bool allow_approximate = false;  // accept an unreachable structured spectrum's closest K
  bool certificate = true;         // run the certify stage
};

struct DesignOutcome {
  design::Design design;
  std::optional<certify::Certificate> certificate;
  nlohmann::json document;  // design.json
  bool accepted = false;    // the design met its request
  bool certified = false;   // no certificate asked, or it holds
};

// @throws InputError (no controller section, bad sections).
DesignOutcome ComputeDesign(const LoadedPlant& plant, const DesignRequest& request);

// The closed loop the certify stage works on (f, K, x*, u*, the spec's disturbance bounds).
certify::ClosedLoopModel MakeClosedLoopModel(const LoadedPlant& p, const design::Design& d);

// `options` with the independent verifier wired in (certify::CertificateOptions::
// independent_bound and ::prove): the certificate is certified only when `stabilis verify`
// proves the design.json that would be written.
certify::CertificateOptions ProvingOptions(const LoadedPlant& p, const design::Design& d,
                                           certify::CertificateOptions options);

}  // namespace stabilis::cli
