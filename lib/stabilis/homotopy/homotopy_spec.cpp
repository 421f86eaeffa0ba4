#include "stabilis/homotopy/homotopy_spec.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <limits>
#include <optional>

#include "stabilis/homotopy/internal/section_reader.hpp"
#include "stabilis/model/internal/yaml_helpers.hpp"

namespace stabilis::homotopy {
namespace {

using model::yaml::Where;
using internal::IsHurwitz;
using internal::SectionReader;

// Index of a declared state, or −1.
int StateIndex(const model::PlantSpec& spec, const std::string& name) {
  for (int i = 0; i < spec.n(); ++i)
    if (spec.states[static_cast<size_t>(i)].name == name) return i;
  return -1;
}

}  // namespace

std::vector<int> ReadInnerLoopStates(const model::PlantSpec& spec) {
  const std::string& file = spec.file;
  const YAML::Node section = model::yaml::SpecRoot(spec)["homotopy"];
  if (!section || !section.IsMap()) return {};  // ReadHomotopySpec reports a missing section
  const YAML::Node inner = section["inner_loop"];
  if (!inner) return {};
  if (!inner.IsMap()) {
    throw InputError(Where(file, inner),
                     "homotopy.inner_loop must be a mapping with 'states', 'kp' and 'ki'");
  }
  model::yaml::CheckedKeys(file, inner, "inner_loop", {"states", "kp", "ki", "input_limit"});
  for (const char* key : {"states", "kp", "ki"}) {
    if (!inner[key]) {
      throw InputError(Where(file, inner), std::string("homotopy.inner_loop needs '") + key + "'");
    }
  }
  const YAML::Node states = inner["states"];
  const int m = spec.m();
  if (!states.IsSequence() || static_cast<int>(states.size()) != m) {
    throw InputError(Where(file, states),
                     "inner_loop.states must list " + std::to_string(m) +
                         " states (one per plant input; the outer loop commands them in "
                         "output order), found " + model::yaml::KindName(states));
  }
  std::vector<int> indices;
  for (std::size_t k = 0; k < states.size(); ++k) {
    const YAML::Node entry = states[k];
    const int i = entry.IsScalar() ? StateIndex(spec, entry.Scalar()) : -1;
    if (i < 0) {
      throw InputError(Where(file, entry), "inner_loop.states: '" +
                                               (entry.IsScalar() ? entry.Scalar() : "?") +
                                               "' is not a declared state");
    }
    for (int j : indices) {
      if (j == i) throw InputError(Where(file, entry), "inner_loop.states lists '" + entry.Scalar() + "' twice");
    }
    indices.push_back(i);
  }
  if (static_cast<int>(indices.size()) >= spec.n()) {
    throw InputError(Where(file, states),
                     "inner_loop.states leaves no state for the outer loop");
  }
  return indices;
}

HomotopySpec ReadHomotopySpec(const model::PlantSpec& spec, int r_max) {
  const std::string& file = spec.file;
  const YAML::Node root = model::yaml::SpecRoot(spec);
  const YAML::Node node = root["homotopy"];
  if (!node) {
    throw InputError({file, 0, 0}, "ReadHomotopySpec: the spec has no 'homotopy' section");
  }
  model::yaml::CheckedKeys(file, node, "homotopy",
                           {"alpha", "outer_gain", "outer_integral_gain", "x0", "y_ref", "u_max",
                            "sample_period", "inner_loop"});
  const SectionReader read(spec);
  HomotopySpec h;
  h.where = Where(file, node);
  for (const char* key : {"alpha", "outer_gain", "x0"}) {
    if (!node[key]) {
      throw InputError(h.where, std::string("homotopy needs '") + key + "'");
    }
  }
  h.alpha = read.Value(node["alpha"], "alpha");
  if (!(h.alpha > 0)) throw InputError(Where(file, node["alpha"]), "alpha must be > 0");

  const YAML::Node gain = node["outer_gain"];
  const Eigen::VectorXd c =
      read.List(gain, r_max, "outer_gain (r_max = " + std::to_string(r_max) + ")", r_max == 1);
  h.outer_gain.assign(c.data(), c.data() + c.size());
  if (!IsHurwitz(h.outer_gain)) {
    throw InputError(Where(file, gain),
                     "outer_gain must make s^r + c_{r-1} s^{r-1} + ... + c_0 "
                     "Hurwitz (all roots with negative real part)");
  }
  if (const YAML::Node ki = node["outer_integral_gain"]) {
    h.outer_integral_gain = read.Value(ki, "outer_integral_gain");
    std::vector<double> augmented{h.outer_integral_gain};
    augmented.insert(augmented.end(), h.outer_gain.begin(), h.outer_gain.end());
    if (!(h.outer_integral_gain >= 0) || (h.outer_integral_gain > 0 && !IsHurwitz(augmented))) {
      throw InputError(Where(file, ki),
                       "outer_integral_gain k_I must be >= 0 and make s^(r+1) + c_{r-1} s^r + ... + "
                       "c_0 s + k_I Hurwitz");
    }
  }
  h.x0 = read.State(node["x0"], "x0");
  if (const YAML::Node ts = node["sample_period"]) {
    h.sample_period = read.Value(ts, "sample_period");
    if (!(h.sample_period > 0)) throw InputError(Where(file, ts), "sample_period must be > 0");
  }
  h.inner_states = ReadInnerLoopStates(spec);
  const int m = h.inner_states.empty() ? spec.m() : static_cast<int>(h.inner_states.size());
  if (!h.inner_states.empty()) {
    const YAML::Node inner = node["inner_loop"];
    h.inner_kp = read.List(inner["kp"], m, "inner_loop.kp", true);
    h.inner_ki = read.List(inner["ki"], m, "inner_loop.ki", true);
    if (!(h.inner_kp.minCoeff() > 0) || !(h.inner_ki.minCoeff() > 0)) {
      throw InputError(Where(file, inner),
                       "inner_loop.kp and inner_loop.ki must be > 0 (s^2 + kp s + ki Hurwitz)");
    }
    h.inner_input_limit = Eigen::VectorXd::Constant(m, std::numeric_limits<double>::infinity());
    if (const YAML::Node limit = inner["input_limit"]) {
      h.inner_input_limit = read.List(limit, m, "inner_loop.input_limit", true);
      if (!(h.inner_input_limit.minCoeff() > 0)) {
        throw InputError(Where(file, limit), "inner_loop.input_limit must be > 0");
      }
    }
  }
  h.y_ref = node["y_ref"] ? read.List(node["y_ref"], m, "y_ref", false) : Eigen::VectorXd::Zero(m);
  h.u_max = Eigen::VectorXd::Constant(m, std::numeric_limits<double>::infinity());
  if (const YAML::Node u_max = node["u_max"]) {
    h.u_max = read.List(u_max, m, "u_max", true);
    if (!(h.u_max.minCoeff() > 0)) throw InputError(Where(file, u_max), "u_max must be > 0");
  }
  return h;
}

}  // namespace stabilis::homotopy
