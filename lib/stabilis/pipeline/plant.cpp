#include "stabilis/pipeline/plant.hpp"

#include <utility>

namespace stabilis::pipeline {

LoadedPlant LoadPlant(const std::string& spec_path, bool require_trim_success) {
  return LoadPlant(model::ReadPlantSpec(spec_path), require_trim_success);
}

LoadedPlant LoadPlant(model::PlantSpec spec, bool require_trim_success) {
  LoadedPlant p;
  p.spec = std::move(spec);
  p.model = std::make_unique<model::PlantModel>(p.spec);
  p.point = analysis::FindOperatingPoint(p.spec, *p.model);
  if (require_trim_success && p.point.trim.attempted && !p.point.trim.converged) {
    throw InputError(p.spec.operating_point.where, p.point.trim.message);
  }
  p.lin = analysis::Linearize(*p.model, p.point);
  return p;
}

}  // namespace stabilis::pipeline
