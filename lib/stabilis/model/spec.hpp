// Plant specs: the YAML file a control engineer writes (format: problems/README.md).
//
// ReadPlantSpec parses and checks the plant (header, parameters, states, inputs, dynamics,
// outputs, operating point, uncertainty) and the top-level keys, so that every mistake is
// reported as "FILE:LINE:COL: error: ..." (an InputError) and nothing downstream ever sees a
// half-valid plant. The later stages' sections are checked by their readers on the same parsed
// tree, all of them before anything is computed: pipeline::LoadPlant (controller, certificate,
// simulation, baseline) and homotopy::LoadHomotopyProblem (homotopy, scenarios). Expressions are exact GiNaC expressions over the symbols held
// here; parameters keep their names (for symbolic display, e.g. Rubio 2018 eq. (46)) and their
// exact values (decimals read as rationals) side by side.
#pragma once

#include <ginac/ginac.h>

#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "stabilis/model/error.hpp"

namespace stabilis::model {

namespace internal {
struct ParsedSpecText;  // the YAML tree of a spec's text (model/internal/yaml_helpers.hpp)
}

struct Bounds {
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
};

struct Variable {
  std::string name;
  std::string unit;         // free text, may be empty
  std::string description;  // free text, may be empty
  std::optional<Bounds> bounds;
  GiNaC::symbol symbol;
  SourcePosition where;
};

// The interval a parameter's true value is known to lie in (`range: [lo, hi]` or
// `tolerance: 5%`, base parameters only): exact bounds, lower ≤ value ≤ upper, lower < upper.
// A derived parameter inherits the ranges of the parameters it uses through its definition,
// which is kept exactly (PlantSpec::UncertainSubstitution).
struct ParameterRange {
  GiNaC::ex lower, upper;  // exact numbers
  std::string given;       // as written, for people: "range [340, 366]" or "tolerance 5%"
  SourcePosition where;    // the `range` or `tolerance` entry
};

struct Parameter {
  std::string name;
  std::string unit;
  GiNaC::symbol symbol;
  GiNaC::ex definition;  // a number, or an expression of other parameters' symbols
  GiNaC::ex value;       // exact value with every parameter resolved (rational if the data are)
  bool derived = false;
  std::optional<ParameterRange> range;  // base parameters only
  SourcePosition where;
};

struct OperatingPointSpec {
  enum class Kind { kExplicit, kTrim };
  Kind kind = Kind::kExplicit;
  // Explicit: every state and input has a value. Trim: `fixed` holds the values held fixed
  // (all states and possibly some inputs); the rest are solved for from `guess` (default 0).
  std::vector<GiNaC::ex> x;  // exact, one per state (explicit) or empty entries for free ones
  std::vector<GiNaC::ex> u;
  std::vector<bool> x_free, u_free;  // trim only
  std::vector<double> x_guess, u_guess;
  // `equilibrium:` (default true). false declares an explicit point that is meant not to be an
  // equilibrium, f(x*, u*) ≠ 0 (Rubio 2018 linearizes the manipulator at x = 0, u = 0, where
  // gravity gives ẋ₆ = g): `check` then accepts it, and the remainder δ carries f(x*, u*).
  // Undeclared, such a point is a negative verdict of `check`. A trim may not declare false.
  bool declared_equilibrium = true;
  SourcePosition where;
  SourcePosition guess_where;  // trim: its `guess` (the `trim` entry when there is none)
};

// Bounds on the disturbances of Rubio 2018 Sec. 5 (u + d_u, ẋ = f + d_x): Euclidean-norm bounds
// and, when given per channel, the componentwise magnitudes (the paper's vector δ̄).
struct UncertaintySpec {
  double input_norm = 0;   // ‖d_u‖₂ ≤ input_norm
  double state_norm = 0;   // ‖d_x‖₂ ≤ state_norm
  std::vector<double> input_components;  // |d_u,i| ≤ ., empty when given as a norm
  std::vector<double> state_components;
  SourcePosition where;
};

struct PlantSpec {
  int format_version = 1;
  std::string file;  // path as given
  std::string name, title, source;
  std::string hash;  // SHA-256 of the file's bytes, hex (any edit changes it)
  // SHA-256 of only what a design depends on (model/design_hash.hpp: the tree without the
  // experiment and presentation sections), hex: what ties a design.json to its spec.
  std::string design_hash;
  // `time_unit:` (default "s"): the unit of the plant's time t, free text ("min" for a model whose
  // rates are per minute). Only labels use it (τ, t axes, finite times, run lengths); no number
  // is converted.
  std::string time_unit = "s";
  std::vector<Parameter> parameters;  // in file order
  std::vector<Variable> states, inputs;
  std::vector<GiNaC::ex> dynamics;    // f, one per state, over state/input/parameter symbols
  std::vector<SourcePosition> dynamics_where;
  std::vector<std::string> output_names;
  std::vector<GiNaC::ex> outputs;     // h(x), may be empty
  OperatingPointSpec operating_point;
  UncertaintySpec uncertainty;
  std::string notes;
  std::string raw_text;  // the file's bytes (for sections read by later stages, e.g. controller)
  std::vector<std::string> sections;  // the top-level keys present, in file order
  // The YAML tree of raw_text as the reader parsed it, which the later stages' section readers
  // reuse (empty for a spec put together in code: they parse raw_text then).
  std::shared_ptr<const internal::ParsedSpecText> parsed;

  bool HasSection(const std::string& key) const;

  // Substitution taking every parameter symbol to its exact value.
  GiNaC::exmap ParameterValues() const;
  // The parameters with a range, in file order (indices into `parameters`); empty for a spec
  // without uncertain parameters.
  std::vector<size_t> UncertainParameters() const;
  // Substitution taking every parameter to its exact value except the uncertain ones, which stay
  // symbols; a derived parameter that depends on them becomes its definition over their symbols
  // (the dependence kept exactly). Equal to ParameterValues() without uncertain parameters.
  GiNaC::exmap UncertainSubstitution() const;
  // This spec with the uncertain parameters at `values` (one per UncertainParameters() entry, each
  // the exact value of the double) and every derived parameter's value recomputed from them; the
  // ranges are dropped (the copy describes one plant of the box). The hashes and text stay those
  // of this spec. @throws PreconditionError for a wrong count or a non-finite value.
  PlantSpec AtUncertainValues(const std::vector<double>& values) const;
  int n() const { return static_cast<int>(states.size()); }
  int m() const { return static_cast<int>(inputs.size()); }
};

// Reads and checks a spec file. @throws InputError with the position of the first problem.
PlantSpec ReadPlantSpec(const std::string& path);
// Same, from text already in memory (`path` is used in messages only).
PlantSpec ParsePlantSpec(const std::string& text, const std::string& path);

}  // namespace stabilis::model
