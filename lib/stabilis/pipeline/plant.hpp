// The front of the pipeline every stage starts with: spec → model → operating point → exact
// linearization (DESIGN.md, "Pipeline").
#pragma once

#include <memory>
#include <string>

#include "stabilis/analysis/linearization.hpp"
#include "stabilis/analysis/operating_point.hpp"
#include "stabilis/certify/certificate_spec.hpp"
#include "stabilis/homotopy/homotopy_problem.hpp"
#include "stabilis/model/plant_model.hpp"
#include "stabilis/model/spec.hpp"

namespace stabilis::pipeline {

struct LoadedPlant {
  model::PlantSpec spec;
  std::unique_ptr<model::PlantModel> model;
  analysis::OperatingPoint point;
  analysis::Linearization lin;
  // A homotopy spec's problem (homotopy::IsHomotopySpec), as CheckStageSections loaded it; null
  // for any other spec.
  std::shared_ptr<const homotopy::HomotopyProblem> homotopy;
};

// Reads every later stage's section the spec has (controller, certificate, simulation, baseline;
// homotopy and scenarios through homotopy::LoadHomotopyProblem) so that a mistake in any of them is reported before anything is computed, whichever command
// runs. Returns the homotopy problem of a homotopy spec (null for any other), so that it is loaded
// once. @throws InputError with the first problem's position.
std::shared_ptr<const homotopy::HomotopyProblem> CheckStageSections(const model::PlantSpec& spec);

// CheckStageSections, then the operating point (trim) and the linearization.
// @throws InputError for a bad spec, and when trim fails (there is no point to design at).
LoadedPlant LoadPlant(const std::string& spec_path, bool require_trim_success);
// The same for a spec already parsed (e.g. from text).
LoadedPlant LoadPlant(model::PlantSpec spec, bool require_trim_success);

// The spec's certificate section at the plant's operating point (`S: scaled` resolved there).
// @throws InputError at `S:` when a state has no scale (LoadPlant has checked this already for a
// point that was found).
certify::CertificateSpec CertificateSpecOf(const LoadedPlant& p);

}  // namespace stabilis::pipeline
