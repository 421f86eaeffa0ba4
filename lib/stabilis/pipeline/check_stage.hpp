// `stabilis check` as a library call: the spec parsed and every stage's section checked, the
// operating point (explicit or trim; whether it is the equilibrium the spec says it is, and
// whether a trim's solution is unique: point_findings.hpp), the exact linearization, the spectrum of A and the
// controllability verdict three ways (Kalman rank as Rubio 2018 eq. (8)-(9), orthogonal
// staircase, PBH margin); and its two renderings, the JSON document of `check --json` and the
// text `check` prints.
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>

#include "stabilis/analysis/controllability.hpp"
#include "stabilis/analysis/spectrum.hpp"
#include "stabilis/homotopy/target_diagnosis.hpp"
#include "stabilis/model/plant_model.hpp"
#include "stabilis/pipeline/plant.hpp"

namespace stabilis::pipeline {

struct CheckResult {
  LoadedPlant plant;  // the trim need not have converged: see trim_failed()
  analysis::Spectrum spectrum;  // of A
  analysis::ControllabilityReport controllability;
  // A homotopy spec's target (homotopy_target.hpp): the rank of the decoupling matrix at the
  // operating point; absent for other specs and when the trim failed.
  std::optional<homotopy::TargetDiagnosis> homotopy_target;

  bool trim_failed() const { return plant.point.trim.attempted && !plant.point.trim.converged; }
  // f(x*, u*) ≠ 0 at a point that was found, and the spec does not declare a non-equilibrium
  // (operating_point.equilibrium: false): see point_findings.hpp for what it costs.
  bool undeclared_non_equilibrium() const;
  // A homotopy spec whose target the homotopy controller cannot come to rest at (its decoupling
  // matrix is singular or undefined there): a negative verdict, like an uncontrollable plant.
  bool homotopy_target_unreachable() const;
  // Controllable at an operating point that was found and is what the spec says it is, and, for a
  // homotopy spec, a target its controller can come to rest at.
  bool ok() const {
    return !trim_failed() && !undeclared_non_equilibrium() && controllability.controllable &&
           !homotopy_target_unreachable();
  }
};

// @throws InputError for a bad spec (any section), before anything is computed.
CheckResult CheckPlant(model::PlantSpec spec);

struct CheckRendering {
  bool symbolic = false;  // also f, ∂f/∂x, ∂f/∂u symbolically
  model::TextFormat format = model::TextFormat::kPlain;
};

nlohmann::json CheckToJson(const CheckResult& check, const CheckRendering& rendering = {});
std::string CheckToText(const CheckResult& check, const CheckRendering& rendering = {});

// The controllability parts of both renderings, shared with `stabilis ctrb`: the "controllability"
// object of `check --json`, and the text from "controllability:" (the report's Summary()) to the
// "verdict: ..." line, ending in a newline.
nlohmann::json ControllabilityToJson(const analysis::ControllabilityReport& ctrb);
// `explanation` (": no input moves ...", in the spec's names) follows "verdict: NOT controllable".
std::string ControllabilityToText(const analysis::ControllabilityReport& ctrb, const std::string& explanation = "");

}  // namespace stabilis::pipeline
