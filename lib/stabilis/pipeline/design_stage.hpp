// The design stage as a library call, shared by `design`, `tune`, `simulate`, `report` and the
// soak: gains from the spec's controller section, the certificate — certified only when the
// independent verifier proves the design.json that is written — and that document.
#pragma once

#include <nlohmann/json.hpp>

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "stabilis/analysis/controllability.hpp"
#include "stabilis/certify/certificate.hpp"
#include "stabilis/certify/certificate_spec.hpp"
#include "stabilis/certify/certified_pick.hpp"
#include "stabilis/certify/region.hpp"
#include "stabilis/certify/sampled_certificate.hpp"
#include "stabilis/design/designer.hpp"
#include "stabilis/pipeline/plant.hpp"
#include "stabilis/report/design_json.hpp"

namespace stabilis::pipeline {

struct DesignRequest {
  double psi = 0;                  // > 0 overrides the spec's certificate.psi
  bool allow_approximate = false;  // accept an unreachable structured spectrum's closest K
  bool certificate = true;         // run the certify stage
  std::string command;             // the command line, for design.json's generator field
};

struct DesignOutcome {
  design::Design design;
  std::optional<certify::Certificate> certificate;
  std::optional<certify::SampledCertificate> sampled;  // controller.sample_period > 0: the zero-order-hold loop
  report::DesignArtifact artifact;  // design.json is report::DesignArtifactToJson(artifact)
  bool accepted = false;    // the design met its request
  bool certified = false;   // no certificate asked, or it holds (and the sampled one, when there is one)
  analysis::ControllabilityReport controllability;  // of the exact linearization (A, B)
  std::vector<std::string> warnings;  // DesignStageWarnings, also design.json's `warnings`
};

// The certificate of `loop` with the spec's shape: S as the spec gives it, or, for
// `certificate.S: optimize`, the shape search's choice (certify/shape_search.hpp).
certify::Certificate CertifyWithTheSpecsShape(const certify::ClosedLoopModel& loop, const certify::CertificateSpec& spec,
                                              const certify::CertificateOptions& options);

// What a user should be warned about in a design (one line each, in the spec's names): the
// designer's (design::DesignWarnings: an unstable requested spectrum, a Schur-path placement and
// the closed loop's Jordan structure), a controllable plant within √u·‖[A B]‖_F of an
// uncontrollable one, an operating point that is not an equilibrium (saying whether the spec
// declares it one), a trim whose solution is not unique (point_findings.hpp), and states whose
// scales differ by 100× or more under S = I (certify::MixedScaleNote of `certificate`, the
// spec's certificate section as the stage read it: CertificateSpecOf).
std::vector<std::string> DesignStageWarnings(const LoadedPlant& plant, const design::Design& design,
                                             const analysis::ControllabilityReport& controllability,
                                             const certify::CertificateSpec& certificate);

// Designer options that speak the spec's language: its state and input names for messages.
design::DesignOptions DesignOptionsFor(const LoadedPlant& plant);

// @throws design::UncontrollablePlantError (a negative verdict: a mode no input moves is not
// requested), InputError (no controller section, bad sections).
DesignOutcome ComputeDesign(const LoadedPlant& plant, const DesignRequest& request);

// What `stabilis design` prints: K, the closed-loop spectrum, the certificates in words (the
// guarantee headline first), and whether the design was accepted.
std::string DesignOutcomeToText(const DesignOutcome& outcome, const LoadedPlant& plant);

// The closed loop the certify stage works on (f, K, x*, u*, the spec's disturbance and input
// bounds, and the robust form's f over the uncertain parameters with their box when the spec has
// ranges).
certify::ClosedLoopModel MakeClosedLoopModel(const LoadedPlant& p, const design::Design& d);
// The certified pick's gains as the design: K, A_C = A − BK, the spectrum, and accepted and the
// message from the pick (ψ is the caller's to take, from pick.psi when certified).
void AdoptCertifiedPick(const certify::CertifiedPickResult& pick, const LoadedPlant& p, design::Design* d);
// The box of the spec's parameter ranges, in spec order, its exact ends rounded outward to doubles
// (empty without ranges).
certify::ParameterBox UncertainParameterBox(const model::PlantSpec& spec);

// `options` with the independent verifier wired in (certify::CertificateOptions::
// independent_bound and ::prove): the certificate is certified only when `stabilis verify`
// proves the design.json that would be written (with `command` as its generator). `p` and `d`
// must outlive the options. `moving` (may be null): the moving form's loop (ClosedLoopModel::
// moving_equilibrium, d's gains), whose box of x_e(p) the verifier's bound then runs over.
certify::CertificateOptions ProvingOptions(const LoadedPlant& p, const design::Design& d,
                                           certify::CertificateOptions options, const std::string& command,
                                           const certify::ClosedLoopModel* moving = nullptr);

// `certify(loop, options)` about x*; with ranges, when that is not certified and x* moves with p,
// the same about each plant's own equilibrium x_e(p) (certify::MovingFormOf), which is kept when it is
// certified — then *loop becomes the moving form, for the margin and whatever follows. The
// options are ProvingOptions(p, d, copt, command) for the form tried.
certify::Certificate CertifyAboutTheEquilibrium(
    certify::ClosedLoopModel* loop, const LoadedPlant& p, const design::Design& d, const certify::CertificateOptions& copt,
    const std::string& command,
    const std::function<certify::Certificate(const certify::ClosedLoopModel&, const certify::CertificateOptions&)>& certify);

// The sampled twin of ProvingOptions: certified only when the verifier proves the
// sampled_certificate section that would be written.
certify::SampledCertificateOptions SampledProvingOptions(const LoadedPlant& p, const design::Design& d,
                                                        certify::SampledCertificateOptions options,
                                                        const std::string& command);

// The sampled certificate `design` and `tune` write for the loop of d at the controller's period:
// about x* (in the fixed form, even when the continuous certificate is about x_e(p)), proven with
// SampledProvingOptions; with ranges each plant's departure from the nominal Φ is in ζ̄.
certify::SampledCertificate CertifySampledAsDesigned(const LoadedPlant& p, const design::Design& d,
                                                     const certify::ClosedLoopModel& loop, const std::string& command);

}  // namespace stabilis::pipeline
