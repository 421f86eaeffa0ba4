#include "stabilis/pipeline/plant.hpp"

#include <memory>
#include <utility>

#include "stabilis/certify/certificate_spec.hpp"
#include "stabilis/design/controller_spec.hpp"
#include "stabilis/homotopy/homotopy_problem.hpp"
#include "stabilis/sim/simulation_spec.hpp"

namespace stabilis::pipeline {

LoadedPlant LoadPlant(const std::string& spec_path, bool require_trim_success) {
  return LoadPlant(model::ReadPlantSpec(spec_path), require_trim_success);
}

std::shared_ptr<const homotopy::HomotopyProblem> CheckStageSections(const model::PlantSpec& spec) {
  design::ReadControllerSpec(spec);
  certify::ReadCertificateSpec(spec);
  sim::ReadSimulationSpec(spec);
  sim::ReadBaselineSpec(spec);
  if (!homotopy::IsHomotopySpec(spec)) return nullptr;
  return std::make_shared<const homotopy::HomotopyProblem>(homotopy::LoadHomotopyProblem(spec));
}

LoadedPlant LoadPlant(model::PlantSpec spec, bool require_trim_success) {
  std::shared_ptr<const homotopy::HomotopyProblem> problem = CheckStageSections(spec);
  LoadedPlant p;
  p.homotopy = std::move(problem);
  p.spec = std::move(spec);
  p.model = std::make_unique<model::PlantModel>(p.spec);
  p.point = analysis::FindOperatingPoint(p.spec, *p.model);
  if (require_trim_success && p.point.trim.attempted && !p.point.trim.converged) {
    throw InputError(p.spec.operating_point.where, p.point.trim.message);
  }
  p.lin = analysis::Linearize(*p.model, p.point);
  if (!p.point.trim.attempted || p.point.trim.converged) CertificateSpecOf(p);  // `S: scaled` needs every scale
  return p;
}

certify::CertificateSpec CertificateSpecOf(const LoadedPlant& p) {
  certify::CertificateSpec c = certify::ReadCertificateSpec(p.spec);
  certify::ResolveCertificateSpec(p.spec, p.point.x, &c);
  return c;
}

}  // namespace stabilis::pipeline
