// The `controller` section of a plant spec (format: problems/README.md, "controller").
//
//   controller:
//     structure: {u1: [x1], u2: [x2], u3: [x3]}   # main-state mask | full | auto
//     gains: {u1: {x1: 1}, u2: {x2: 2}, u3: {x3: 10}}   # exactly one of gains,
//     # eigenvalues: [-56.15, -451.8, -453.0]           # eigenvalues (complex: "-1+2i")
//     # pick: {objective: max_decay, gain_bounds: [0, 1000], ...}   # or pick
//     sample_period: 0.001        # optional: Ts in s of the embedded controller (0: continuous)
//     rate_limits: {u1: 50}       # optional: |du/dt| bound per input, units/s (needs Ts > 0)
//
// Command magnitude limits are the inputs' own `bounds` in the plant part of the spec.
//
// Read from the spec's own text so that every mistake has its position; the plant part of
// the spec was checked before (model::ReadPlantSpec).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "stabilis/design/gain_mask.hpp"
#include "stabilis/design/pick.hpp"
#include "stabilis/linalg/dense.hpp"
#include "stabilis/model/spec.hpp"

namespace stabilis::design {

enum class StructureKind { kMask, kFull, kAuto };
enum class DesignMode { kGains, kEigenvalues, kPick };
std::string StructureKindToString(StructureKind kind);
std::string DesignModeToString(DesignMode mode);
// The inverses; false (and *out untouched) for any other text.
bool StringToStructureKind(const std::string& text, StructureKind* out);
bool StringToDesignMode(const std::string& text, DesignMode* out);

struct ControllerSpec {
  StructureKind structure = StructureKind::kFull;
  GainMask mask;  // for kMask (kFull and kAuto are resolved against A, B by the designer)
  DesignMode mode = DesignMode::kGains;
  Eigen::MatrixXd gains;         // kGains: m×n
  Eigen::VectorXcd eigenvalues;  // kEigenvalues
  PickOptions pick;              // kPick (objective, bounds, limits)
  // kPick with a certified objective ("min_certified_eps" | "max_certified_region" |
  // "max_robust_margin", the last for specs with parameter ranges only): the
  // certify stage optimises gains and ψ jointly, starting from the `pick.objective` design
  // (largest decay margin). Empty for the spectral objectives.
  std::string certified_objective;
  // With a certified objective on a spec with ranges: the largest |x_e(p) − x*|_k allowed, per
  // state, over the box (+inf where unlimited; empty when not given). The closed loop of a plant
  // off its nominal parameters rests at x_e(p), not x*; a pick that softens the gains lets it
  // drift, and these bound it (proven by the equilibrium's enclosure, moving_equilibrium.hpp).
  Eigen::VectorXd equilibrium_shift_limits;
  double sample_period = 0;      // s; 0 = continuous
  Eigen::VectorXd rate_limits;   // m entries, +inf where unlimited (empty until read)
  SourcePosition where;          // of the section, for messages
  SourcePosition mode_where;     // of the gains / eigenvalues / pick entry
};

// nullopt when the spec has no `controller` section. @throws InputError.
std::optional<ControllerSpec> ReadControllerSpec(const model::PlantSpec& spec);

}  // namespace stabilis::design
