#include "stabilis/sim/simulation_spec.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>

#include "stabilis/model/internal/yaml_helpers.hpp"

namespace stabilis::sim {
namespace {

using model::yaml::CheckedKeys;
using model::yaml::KindName;
using model::yaml::ScalarDouble;
using model::yaml::Where;

int IndexOf(const std::vector<model::Variable>& vars, const YAML::Node& node, const std::string& file,
            const char* kind) {
  if (node.IsScalar()) {
    for (size_t i = 0; i < vars.size(); ++i)
      if (vars[i].name == node.Scalar()) return static_cast<int>(i);
  }
  throw InputError(Where(file, node), "expected a declared " + std::string(kind) + ", found " +
                                          (node.IsScalar() ? "'" + node.Scalar() + "'" : KindName(node)));
}

// A number for every entry, or a list of `count` numbers.
Eigen::VectorXd PerChannel(const std::string& file, const YAML::Node& node, int count, const std::string& what) {
  if (node.IsScalar()) return Eigen::VectorXd::Constant(count, ScalarDouble(file, node, what));
  if (!node.IsSequence() || static_cast<int>(node.size()) != count) {
    throw InputError(Where(file, node), what + " must be a number or a list of " + std::to_string(count));
  }
  Eigen::VectorXd v(count);
  for (int i = 0; i < count; ++i) v(i) = ScalarDouble(file, node[i], what);
  return v;
}

double Positive(const std::string& file, const YAML::Node& node, const std::string& what) {
  const double v = ScalarDouble(file, node, what);
  if (!(v > 0)) throw InputError(Where(file, node), what + " must be > 0");
  return v;
}

DisturbanceChannel ReadChannel(const std::string& file, const YAML::Node& node, const std::vector<model::Variable>& vars,
                               const char* kind) {
  DisturbanceChannel c;
  CheckedKeys(file, node, std::string(kind) + " disturbance", {"distribution", "amplitude", "hold", "channels"});
  const int count = static_cast<int>(vars.size());
  if (const YAML::Node d = node["distribution"]) {
    if (!d.IsScalar() || !StringToDistribution(d.Scalar(), &c.distribution)) {
      throw InputError(Where(file, d), "distribution must be uniform01 (uniform on [0, 1), as MATLAB's rand), "
                                       "uniform_symmetric or gaussian");
    }
  }
  if (!node["amplitude"]) throw InputError(Where(file, node), std::string("the ") + kind + " disturbance needs an amplitude");
  Eigen::VectorXd a = PerChannel(file, node["amplitude"], count, "amplitude");
  for (int i = 0; i < count; ++i) {
    if (!(a(i) >= 0)) throw InputError(Where(file, node["amplitude"]), "amplitudes must be >= 0");
  }
  if (const YAML::Node ch = node["channels"]) {
    if (!ch.IsSequence()) throw InputError(Where(file, ch), "channels must be a list of names");
    Eigen::VectorXd masked = Eigen::VectorXd::Zero(count);
    for (const YAML::Node& name : ch) {
      const int i = IndexOf(vars, name, file, kind);
      masked(i) = a(i);
    }
    a = masked;
  }
  c.amplitude.assign(a.data(), a.data() + a.size());
  if (node["hold"]) c.hold = Positive(file, node["hold"], "hold");
  return c;
}

}  // namespace

std::optional<SimulationSpec> ReadSimulationSpec(const model::PlantSpec& spec) {
  const std::string& file = spec.file;
  const YAML::Node node = model::yaml::SpecRoot(spec)["simulation"];
  if (!node) return std::nullopt;
  SimulationSpec s;
  s.where = Where(file, node);
  CheckedKeys(file, node, "simulation",
              {"x0", "t_final", "output_step", "rtol", "atol", "integrator", "disturbances", "seed", "monte_carlo",
               "settling_band", "published"});
  if (!node["x0"]) throw InputError(s.where, "simulation needs x0 (the initial state)");
  s.x0 = PerChannel(file, node["x0"], spec.n(), "x0");
  SimulationOptions& o = s.options;
  o.time_unit = spec.time_unit;
  if (!node["t_final"])
    throw InputError(s.where, "simulation needs t_final (in " + spec.time_unit + ")");
  o.t_final = Positive(file, node["t_final"], "t_final");
  o.output_step = std::min(1e-3, o.t_final);
  if (node["output_step"]) o.output_step = Positive(file, node["output_step"], "output_step");
  if (node["rtol"]) o.rtol = Positive(file, node["rtol"], "rtol");
  if (node["atol"]) o.atol = Positive(file, node["atol"], "atol");
  if (const YAML::Node i = node["integrator"]) {
    if (!i.IsScalar() || !StringToIntegrator(i.Scalar(), &o.integrator)) {
      throw InputError(Where(file, i), "integrator must be auto (exponential when the run has breakpoints, "
                                       "CVODE otherwise), cvode, rosenbrock or exponential, found " +
                                           (i.IsScalar() ? "'" + i.Scalar() + "'" : KindName(i)));
    }
  }
  if (const YAML::Node d = node["disturbances"]) {
    CheckedKeys(file, d, "disturbances", {"input", "state"});
    if (d["input"]) o.input = ReadChannel(file, d["input"], spec.inputs, "input");
    if (d["state"]) o.state = ReadChannel(file, d["state"], spec.states, "state");
  }
  if (node["seed"]) {
    const double seed = ScalarDouble(file, node["seed"], "seed");
    if (seed < 0 || seed != std::floor(seed) || seed > 9e15) {
      throw InputError(Where(file, node["seed"]), "seed must be a non-negative integer");
    }
    s.seed = static_cast<std::uint64_t>(seed);
  }
  if (node["monte_carlo"]) {
    const double runs = ScalarDouble(file, node["monte_carlo"], "monte_carlo");
    if (runs < 1 || runs > 1e6 || runs != std::floor(runs)) {
      throw InputError(Where(file, node["monte_carlo"]), "monte_carlo must be a whole number of runs in [1, 1e6]");
    }
    s.monte_carlo = static_cast<int>(runs);
  }
  if (const YAML::Node pub = node["published"]) {
    CheckedKeys(file, pub, "published", {"proposed", "baseline", "source", "note"});
    if (pub["proposed"]) s.published_proposed = ScalarDouble(file, pub["proposed"], "published proposed RMSE");
    if (pub["baseline"]) s.published_baseline = ScalarDouble(file, pub["baseline"], "published baseline RMSE");
    if (pub["source"]) s.published_source = pub["source"].Scalar();
    if (pub["note"]) s.published_note = pub["note"].Scalar();
  }
  if (node["settling_band"]) s.metrics.settling_band = Positive(file, node["settling_band"], "settling_band");
  std::string error;
  if (!o.IsValid(spec.n(), spec.m(), &error)) throw InputError(s.where, error);
  return s;
}

std::optional<SlidingModeSpec> ReadBaselineSpec(const model::PlantSpec& spec) {
  const std::string& file = spec.file;
  const YAML::Node node = model::yaml::SpecRoot(spec)["baseline"];
  if (!node) return std::nullopt;
  CheckedKeys(file, node, "baseline", {"sliding_mode"});
  const YAML::Node smc = node["sliding_mode"];
  if (!smc) throw InputError(Where(file, node), "baseline needs a sliding_mode entry");
  SlidingModeSpec b;
  b.where = Where(file, smc);
  CheckedKeys(file, smc, "sliding_mode", {"surfaces", "switching_gain", "boundary_layer"});
  for (const char* key : {"surfaces", "switching_gain", "boundary_layer"}) {
    if (!smc[key]) throw InputError(b.where, std::string("sliding_mode needs '") + key + "'");
  }
  const int n = spec.n(), m = spec.m();
  b.C = Eigen::MatrixXd::Zero(m, n);
  const YAML::Node surfaces = smc["surfaces"];
  CheckedKeys(file, surfaces, "surfaces", {});
  for (auto it = surfaces.begin(); it != surfaces.end(); ++it) {
    const int j = IndexOf(spec.inputs, it->first, file, "input");
    CheckedKeys(file, it->second, "the surface of '" + it->first.Scalar() + "'", {});
    for (auto jt = it->second.begin(); jt != it->second.end(); ++jt) {
      b.C(j, IndexOf(spec.states, jt->first, file, "state")) = ScalarDouble(file, jt->second, "a surface coefficient");
    }
  }
  b.rho = PerChannel(file, smc["switching_gain"], m, "switching_gain");
  b.phi = PerChannel(file, smc["boundary_layer"], m, "boundary_layer");
  for (int j = 0; j < m; ++j) {
    if (!(b.rho(j) > 0)) throw InputError(Where(file, smc["switching_gain"]), "switching_gain must be > 0");
    if (!(b.phi(j) > 0)) throw InputError(Where(file, smc["boundary_layer"]), "boundary_layer must be > 0");
  }
  return b;
}

}  // namespace stabilis::sim
