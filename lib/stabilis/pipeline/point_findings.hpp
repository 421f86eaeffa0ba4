// What a user is told about an operating point, in the words that `check`, `design`, `tune` and
// the report share: whether f(x*, u*) = 0 matches what the spec says it should be
// (operating_point.equilibrium, default true), and whether a trim's solution is unique.
//
// A non-equilibrium is not an error of the mathematics (Rubio 2018 linearizes the manipulator at
// x = 0, u = 0, where gravity gives ẋ₆ = g), but it costs the certificate: δ(0) = f(x*, u*), so
// the remainder bound δ̄ over any region is at least ‖f(x*, u*)‖, η = λ_max(R) δ̄²/ψ > 0, and the
// ultimate bound ε = η/(λ_min(R) φ) cannot shrink below what ‖f(x*, u*)‖ alone gives. A spec that
// means such a point says so; one that does not gets a negative verdict from `check`.
#pragma once

#include <string>

#include "stabilis/pipeline/plant.hpp"

namespace stabilis::pipeline {

enum class EquilibriumStatus {
  kEquilibrium,               // f(x*, u*) ≈ 0 (analysis::OperatingPoint::is_equilibrium), as declared
  kDeclaredNonEquilibrium,    // f(x*, u*) ≠ 0, and the spec says `equilibrium: false`
  kUndeclaredNonEquilibrium,  // f(x*, u*) ≠ 0, and the spec does not say so: a negative verdict
  kDeclaredButEquilibrium,    // the spec says `equilibrium: false`, but f(x*, u*) ≈ 0
};

EquilibriumStatus EquilibriumStatusOf(const LoadedPlant& plant);
// "equilibrium", "declared_non_equilibrium", "undeclared_non_equilibrium",
// "declared_but_equilibrium" (check --json's operating_point.equilibrium_status).
const char* EquilibriumStatusToString(EquilibriumStatus status);

// One line, or "" for kEquilibrium: ‖f(x*, u*)‖ and what it does to the certificate
// (kUndeclaredNonEquilibrium, kDeclaredNonEquilibrium), or that the declaration is not needed.
std::string EquilibriumFinding(const LoadedPlant& plant);

// One line, or "" when the trim's solution is isolated (analysis::TrimSummary::free_directions
// is 0) or there was no trim: the operating point is not unique, and how many free directions
// its family has, in the spec's names.
std::string NonUniqueTrimFinding(const LoadedPlant& plant);

}  // namespace stabilis::pipeline
