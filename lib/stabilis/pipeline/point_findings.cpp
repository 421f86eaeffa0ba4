#include "stabilis/pipeline/point_findings.hpp"

#include <fmt/core.h>
#include <fmt/format.h>

namespace stabilis::pipeline {

EquilibriumStatus EquilibriumStatusOf(const LoadedPlant& plant) {
  const bool declared = plant.spec.operating_point.declared_equilibrium;
  if (plant.point.is_equilibrium) {
    return declared ? EquilibriumStatus::kEquilibrium : EquilibriumStatus::kDeclaredButEquilibrium;
  }
  return declared ? EquilibriumStatus::kUndeclaredNonEquilibrium : EquilibriumStatus::kDeclaredNonEquilibrium;
}

const char* EquilibriumStatusToString(EquilibriumStatus status) {
  switch (status) {
    case EquilibriumStatus::kEquilibrium: return "equilibrium";
    case EquilibriumStatus::kDeclaredNonEquilibrium: return "declared_non_equilibrium";
    case EquilibriumStatus::kUndeclaredNonEquilibrium: return "undeclared_non_equilibrium";
    case EquilibriumStatus::kDeclaredButEquilibrium: return "declared_but_equilibrium";
  }
  return "?";
}

std::string EquilibriumFinding(const LoadedPlant& plant) {
  const double norm = plant.point.residual_norm;
  // δ(0) = f(x*, u*): see the header.
  const std::string cost = fmt::format(
      "the certificate's remainder delta must cover f(x*, u*) everywhere on the region (delta_bar >= {:.3g}), so "
      "its ultimate bound cannot shrink below what ||f(x*, u*)|| alone gives, and the closed loop settles away "
      "from x*",
      norm);
  switch (EquilibriumStatusOf(plant)) {
    case EquilibriumStatus::kEquilibrium: return {};
    case EquilibriumStatus::kUndeclaredNonEquilibrium:
      return fmt::format(
          "the operating point is not an equilibrium: ||f(x*, u*)|| = {:.3g}, and the spec does not declare it a "
          "non-equilibrium (operating_point.equilibrium: false); {}",
          norm, cost);
    case EquilibriumStatus::kDeclaredNonEquilibrium:
      return fmt::format(
          "the operating point is declared a non-equilibrium (operating_point.equilibrium: false): "
          "||f(x*, u*)|| = {:.3g}; {}",
          norm, cost);
    case EquilibriumStatus::kDeclaredButEquilibrium:
      return fmt::format(
          "the spec declares the operating point a non-equilibrium (operating_point.equilibrium: false), but it is "
          "an equilibrium (||f(x*, u*)|| = {:.3g}): the declaration is not needed",
          norm);
  }
  return {};
}

std::string NonUniqueTrimFinding(const LoadedPlant& plant) {
  const analysis::TrimSummary& trim = plant.point.trim;
  if (!trim.attempted || trim.free_directions == 0) return {};
  const int k = static_cast<int>(trim.free_names.size());
  return fmt::format(
      "the operating point is not unique: trim solved {} equation{} for {} free unknown{} ({}), whose Jacobian has "
      "rank {} (singular values <= {:.3g} count as zero), so x*, u* is one point of a family with {} free "
      "direction{}; trim returned the one it reached from its guess (fix more of them in operating_point.trim to "
      "choose)",
      plant.spec.n(), plant.spec.n() == 1 ? "" : "s", k, k == 1 ? "" : "s", fmt::join(trim.free_names, ", "),
      trim.jacobian_rank, trim.rank_tolerance, trim.free_directions, trim.free_directions == 1 ? "" : "s");
}

}  // namespace stabilis::pipeline
