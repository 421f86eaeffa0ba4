#include "stabilis/homotopy/affine_model.hpp"

#include "stabilis/model/error.hpp"

#include <yaml-cpp/yaml.h>

#include <stdexcept>

#include "stabilis/model/internal/yaml_helpers.hpp"

namespace stabilis::homotopy {
namespace {

std::string Text(const GiNaC::ex& e) { return model::PlantModel::ToText(e); }

// Position of the `outputs` section (the spec keeps no position for it), else the file.
SourcePosition OutputsWhere(const model::PlantSpec& spec) {
  try {
    const YAML::Node node = model::yaml::SpecRoot(spec)["outputs"];
    if (node) return model::yaml::Where(spec.file, node);
  } catch (const YAML::Exception&) {
    // The spec reader has parsed this text already; fall through to the file position.
  }
  return {spec.file, 0, 0};
}

}  // namespace

std::vector<GiNaC::ex> AffineModel::g_column(int i) const {
  std::vector<GiNaC::ex> column(static_cast<size_t>(n()));
  for (int k = 0; k < n(); ++k) column[static_cast<size_t>(k)] = g(k, i);
  return column;
}

namespace {

// Splits f_k (the dynamics of state `row` of the spec, stored as row k of `a`) into
// a.f[k] + Σ_i a.g(k, i) a.u[i], after checking that it is affine in a.u.
void SplitAffine(const model::PlantSpec& spec, int row, const GiNaC::ex& fk, int k,
                 AffineModel& a) {
  const int m = a.m();
  const std::string state = "'" + a.state_names[static_cast<size_t>(k)] + "'";
  const SourcePosition& where = spec.dynamics_where[static_cast<size_t>(row)];
  GiNaC::exmap u_zero;
  for (const auto& ui : a.u) u_zero[ui] = 0;
  for (int i = 0; i < m; ++i) {
    const GiNaC::ex gi = GiNaC::normal(fk.diff(a.u[static_cast<size_t>(i)]));
    for (int j = i; j < m; ++j) {
      const GiNaC::ex second = GiNaC::normal(gi.diff(a.u[static_cast<size_t>(j)]));
      if (second.is_zero()) continue;
      const std::string ui = a.input_names[static_cast<size_t>(i)];
      const std::string uj = a.input_names[static_cast<size_t>(j)];
      const std::string what =
          i == j ? "the input '" + ui + "' enters the dynamics of " + state + " non-affinely"
                 : "the inputs '" + ui + "' and '" + uj + "' enter the dynamics of " + state +
                       " as a product";
      throw InputError(where, "MakeAffineModel: " + what + " (d^2 f/d" + ui + " d" + uj + " = " +
                                  Text(second) +
                                  "); the homotopy method needs x' = f(x) + sum_i g_i(x) u_i "
                                  "(Borisevich & Schullerus eq. (1))");
    }
    a.g(k, i) = gi;
  }
  a.f[static_cast<size_t>(k)] = GiNaC::normal(fk.subs(u_zero));
  // Safeguard: f_k must be recovered exactly (catches functions whose second derivative
  // GiNaC cannot decide, e.g. abs(u)).
  GiNaC::ex rebuilt = a.f[static_cast<size_t>(k)];
  for (int i = 0; i < m; ++i) rebuilt += a.g(k, i) * a.u[static_cast<size_t>(i)];
  if (!GiNaC::normal(fk - rebuilt).is_zero()) {
    throw InputError(where, "MakeAffineModel: the dynamics of " + state +
                                " are not affine in the inputs (f(x,0) + sum_i df/du_i u_i "
                                "differs from f by " +
                                Text(GiNaC::normal(fk - rebuilt)) + ")");
  }
}

void CheckSquare(const model::PlantSpec& spec, std::size_t outputs, int inputs) {
  if (static_cast<int>(outputs) != inputs) {
    throw InputError(OutputsWhere(spec),
                     "MakeAffineModel: feedback linearization needs as many outputs as inputs "
                     "(Borisevich & Schullerus eq. (1)); found " +
                         std::to_string(outputs) + " outputs and " + std::to_string(inputs) +
                         " inputs");
  }
}

}  // namespace

AffineModel MakeAffineModel(const model::PlantSpec& spec) {
  const model::PlantModel plant(spec);
  AffineModel a;
  a.x = plant.x();
  a.u = plant.u();
  a.state_names = plant.state_names();
  a.input_names = plant.input_names();
  a.output_names = spec.output_names;
  a.h = plant.h();
  const int n = plant.n(), m = plant.m();
  CheckSquare(spec, a.h.size(), m);
  a.g = model::ExprMatrix(n, m);
  a.f.resize(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) SplitAffine(spec, k, plant.f()[static_cast<size_t>(k)], k, a);
  return a;
}

AffineModel MakeCascadeAffineModel(const model::PlantSpec& spec, const std::vector<int>& inner) {
  const model::PlantModel plant(spec);
  const int n = plant.n();
  std::vector<bool> is_inner(static_cast<size_t>(n), false);
  for (int i : inner) is_inner.at(static_cast<size_t>(i)) = true;
  AffineModel a;
  for (int i : inner) {
    a.u.push_back(plant.x()[static_cast<size_t>(i)]);
    a.input_names.push_back(plant.state_names()[static_cast<size_t>(i)]);
  }
  std::vector<int> rows;
  for (int k = 0; k < n; ++k) {
    if (is_inner[static_cast<size_t>(k)]) continue;
    rows.push_back(k);
    a.x.push_back(plant.x()[static_cast<size_t>(k)]);
    a.state_names.push_back(plant.state_names()[static_cast<size_t>(k)]);
  }
  a.output_names = spec.output_names;
  a.h = plant.h();
  CheckSquare(spec, a.h.size(), static_cast<int>(inner.size()));
  for (std::size_t j = 0; j < a.h.size(); ++j) {
    for (std::size_t i = 0; i < a.u.size(); ++i) {
      if (!GiNaC::normal(a.h[j].diff(a.u[i])).is_zero()) {
        throw InputError(OutputsWhere(spec),
                         "MakeCascadeAffineModel: output '" + a.output_names[j] +
                             "' depends on the inner-loop state '" + a.input_names[i] +
                             "'; the outer loop needs outputs of the outer states only");
      }
    }
  }
  a.g = model::ExprMatrix(static_cast<int>(rows.size()), a.m());
  a.f.resize(rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const int row = rows[k];
    const GiNaC::ex& fk = plant.f()[static_cast<size_t>(row)];
    for (std::size_t i = 0; i < plant.u().size(); ++i) {
      if (!GiNaC::normal(fk.diff(plant.u()[i])).is_zero()) {
        throw InputError(spec.dynamics_where[static_cast<size_t>(row)],
                         "MakeCascadeAffineModel: the plant input '" + plant.input_names()[i] +
                             "' enters the dynamics of the outer state '" +
                             a.state_names[k] +
                             "'; in a cascade only the inner_loop states may drive the outer "
                             "states");
      }
    }
    SplitAffine(spec, row, fk, static_cast<int>(k), a);
  }
  return a;
}

AffineModel ShiftOutputs(const AffineModel& model, const std::vector<double>& y_ref) {
  if (y_ref.size() != model.h.size()) {
    throw PreconditionError("ShiftOutputs: y_ref needs one value per output");
  }
  AffineModel shifted = model;
  for (size_t j = 0; j < y_ref.size(); ++j) {
    shifted.h[j] = model.h[j] - model::ExactRational(y_ref[j]);
  }
  return shifted;
}

}  // namespace stabilis::homotopy
