#include "stabilis/homotopy/scenario_spec.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "stabilis/homotopy/homotopy_spec.hpp"
#include "stabilis/homotopy/internal/section_reader.hpp"
#include "stabilis/model/plant_model.hpp"
#include "stabilis/model/internal/yaml_helpers.hpp"

namespace stabilis::homotopy {

TimeSignal TimeSignal::Constant(double value) {
  TimeSignal s;
  s.kind_ = Kind::kConstant;
  s.constant_ = value;
  return s;
}

TimeSignal TimeSignal::Expression(const GiNaC::ex& e, const GiNaC::symbol& t) {
  TimeSignal s;
  s.kind_ = Kind::kExpression;
  s.tape_ = model::Tape::Compile({e}, {t});
  s.workspace_.assign(s.tape_.workspace_size(), 0.0);
  return s;
}

TimeSignal TimeSignal::Table(std::vector<double> times, std::vector<double> values) {
  TimeSignal s;
  s.kind_ = Kind::kTable;
  s.times_ = std::move(times);
  s.values_ = std::move(values);
  return s;
}

double TimeSignal::operator()(double t) const {
  switch (kind_) {
    case Kind::kConstant:
      return constant_;
    case Kind::kExpression: {
      double value = 0;
      tape_.Evaluate(&t, &value, workspace_.data());
      return value;
    }
    case Kind::kTable: {
      if (t <= times_.front()) return values_.front();
      if (t >= times_.back()) return values_.back();
      const std::size_t k =
          static_cast<std::size_t>(std::upper_bound(times_.begin(), times_.end(), t) - times_.begin()) - 1;
      const double t0 = times_[k], t1 = times_[k + 1], v0 = values_[k], v1 = values_[k + 1];
      return v0 + (v1 - v0) * ((t - t0) / (t1 - t0));
    }
  }
  return 0;
}

Eigen::VectorXd VectorSignal::operator()(double t) const {
  Eigen::VectorXd v = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(components.size()));
  for (std::size_t i = 0; i < components.size(); ++i) {
    if (components[i]) v(static_cast<Eigen::Index>(i)) = (*components[i])(t);
  }
  return v;
}

double AccuracyQuantity::Evaluate(const Eigen::VectorXd& y) const {
  workspace.resize(value.workspace_size());
  double out = 0;
  value.Evaluate(y.data(), &out, workspace.data());
  return out;
}

const char* ScenarioSimulatorToString(ScenarioSimulator s) {
  return s == ScenarioSimulator::kSampled ? "sampled" : "continuous";
}
const char* ScenarioControllerToString(ScenarioController c) {
  return c == ScenarioController::kPlain ? "plain" : "homotopy";
}

namespace {

using internal::SectionReader;
using model::yaml::Where;

constexpr double kMaxDuration = 1e4;  // s: 10^7 recorded samples at the 1 ms grid

int IndexOf(const std::vector<std::string>& names, const std::string& name) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  return -1;
}

std::vector<std::string> StateNames(const model::PlantSpec& spec) {
  std::vector<std::string> names;
  for (const auto& s : spec.states) names.push_back(s.name);
  return names;
}

class ScenarioReader {
 public:
  ScenarioReader(const model::PlantSpec& spec, const HomotopySpec& settings, int r_max,
                 const std::vector<std::string>& model_states)
      : spec_(spec), settings_(settings), r_max_(r_max), model_states_(model_states), read_(spec),
        file_(spec.file) {}

  Scenario Read(const YAML::Node& key, const YAML::Node& node, const std::vector<Scenario>& earlier) const {
    const std::string name = key.Scalar();
    const std::string what = "scenario '" + name + "'";
    const bool plain_name = !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
      return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    });
    if (!plain_name) {
      throw InputError(Where(file_, key), what + ": a scenario's name is letters, digits and '_' (it names files)");
    }
    if (!node.IsMap()) throw InputError(Where(file_, node), what + " must be a mapping");
    model::yaml::CheckedKeys(file_, node, what,
                             {"caption", "simulator", "controller", "duration", "x0", "outer_gain",
                              "output_offset", "measured_state_offset", "noise", "plots", "must_arrive",
                              "measured_error_after_arrival", "compare_to", "accuracy"});
    Scenario s;
    s.name = name;
    s.where = Where(file_, node);
    if (const YAML::Node c = node["caption"]) s.caption = Text(c, what + " caption");
    if (const YAML::Node sim = node["simulator"]) {
      const std::string text = Text(sim, what + " simulator");
      if (text == "sampled") {
        s.simulator = ScenarioSimulator::kSampled;
      } else if (text != "continuous") {
        throw InputError(Where(file_, sim), what + ": simulator must be 'continuous' or 'sampled', found '" +
                                                text + "'");
      }
    }
    const bool sampled = s.simulator == ScenarioSimulator::kSampled;
    auto continuous_only = [&](const char* key) {
      if (sampled && node[key]) {
        throw InputError(Where(file_, node[key]),
                         what + ": '" + key + "' applies to continuous runs only (simulator: sampled)");
      }
    };
    auto sampled_only = [&](const char* key) {
      if (!sampled && node[key]) {
        throw InputError(Where(file_, node[key]),
                         what + ": '" + key + "' applies to sampled runs only (simulator: continuous)");
      }
    };
    continuous_only("controller");
    continuous_only("outer_gain");
    sampled_only("measured_state_offset");
    sampled_only("compare_to");
    if (const YAML::Node c = node["controller"]) {
      const std::string text = Text(c, what + " controller");
      if (text == "plain") {
        s.controller = ScenarioController::kPlain;
      } else if (text != "homotopy") {
        throw InputError(Where(file_, c),
                         what + ": controller must be 'homotopy' or 'plain', found '" + text + "'");
      }
    }
    if (!node["duration"]) throw InputError(s.where, what + " needs 'duration' (s)");
    s.duration = Positive(node["duration"], what + " duration");
    if (s.duration > kMaxDuration) {
      throw InputError(Where(file_, node["duration"]),
                       what + ": duration must be <= 1e4 s (the runs keep a sample every millisecond)");
    }
    if (const YAML::Node x0 = node["x0"]) s.x0 = read_.State(x0, what + " x0");
    if (const YAML::Node gain = node["outer_gain"]) s.outer_gain = OuterGain(gain, what);
    if (const YAML::Node dy = node["output_offset"]) {
      s.output_offset = Signals(dy, spec_.output_names, "output", what + " output_offset");
    }
    if (const YAML::Node dx = node["measured_state_offset"]) {
      s.measured_state_offset = Signals(dx, StateNames(spec_), "state", what + " measured_state_offset");
    }
    if (const YAML::Node noise = node["noise"]) s.noise = Noise(noise, sampled, what + " noise");
    if (const YAML::Node p = node["plots"]) s.plots = Bool(p, what + " plots");
    if (const YAML::Node p = node["must_arrive"]) s.must_arrive = Bool(p, what + " must_arrive");
    if (const YAML::Node e = node["measured_error_after_arrival"]) {
      s.measured_error_after_arrival = read_.Value(e, what + " measured_error_after_arrival");
      if (!(s.measured_error_after_arrival >= 0)) {
        throw InputError(Where(file_, e), what + ": measured_error_after_arrival must be >= 0");
      }
    }
    if (const YAML::Node c = node["compare_to"]) {
      s.compare_to = Text(c, what + " compare_to");
      bool found = false;
      for (const auto& e : earlier) {
        found = found || (e.name == s.compare_to && e.simulator == ScenarioSimulator::kContinuous);
      }
      if (!found) {
        throw InputError(Where(file_, c), what + ": compare_to '" + s.compare_to +
                                              "' is not an earlier continuous scenario");
      }
    }
    if (const YAML::Node a = node["accuracy"]) s.accuracy = Accuracy(a, what + " accuracy");
    return s;
  }

 private:
  std::string Text(const YAML::Node& node, const std::string& what) const {
    if (!node.IsScalar()) {
      throw InputError(Where(file_, node), what + " must be text, found " + model::yaml::KindName(node));
    }
    return node.Scalar();
  }

  bool Bool(const YAML::Node& node, const std::string& what) const { return model::yaml::ScalarBool(file_, node, what); }

  double Positive(const YAML::Node& node, const std::string& what) const {
    const double v = read_.Value(node, what);
    if (!(v > 0)) throw InputError(Where(file_, node), what + " must be > 0");
    return v;
  }

  std::vector<double> OuterGain(const YAML::Node& node, const std::string& what) const {
    const Eigen::VectorXd c =
        read_.List(node, r_max_, what + " outer_gain (r_max = " + std::to_string(r_max_) + ")", r_max_ == 1);
    std::vector<double> gain(c.data(), c.data() + c.size());
    std::vector<double> augmented{settings_.outer_integral_gain};
    augmented.insert(augmented.end(), gain.begin(), gain.end());
    if (!internal::IsHurwitz(gain) || (settings_.outer_integral_gain > 0 && !internal::IsHurwitz(augmented))) {
      throw InputError(Where(file_, node), what + ": outer_gain must make the outer loop Hurwitz (as "
                                                  "homotopy.outer_gain, with its outer_integral_gain)");
    }
    return gain;
  }

  // A number, an expression of t and the parameters, or {table: [[t, v], ...]}.
  TimeSignal Signal(const YAML::Node& node, const std::string& what) const {
    if (node.IsMap()) {
      model::yaml::CheckedKeys(file_, node, what, {"table"});
      const YAML::Node table = node["table"];
      if (!table || !table.IsSequence() || table.size() == 0) {
        throw InputError(Where(file_, node), what + ": a table is {table: [[t0, v0], [t1, v1], ...]}");
      }
      std::vector<double> times, values;
      for (std::size_t k = 0; k < table.size(); ++k) {
        const YAML::Node point = table[k];
        if (!point.IsSequence() || point.size() != 2) {
          throw InputError(Where(file_, point), what + ": each table point is [t, value]");
        }
        const double t = read_.Value(point[0], what + " time");
        if (!times.empty() && !(t > times.back())) {
          throw InputError(Where(file_, point[0]), what + ": table times must increase strictly");
        }
        times.push_back(t);
        values.push_back(read_.Value(point[1], what + " value"));
      }
      return TimeSignal::Table(std::move(times), std::move(values));
    }
    const GiNaC::symbol t("t");
    const GiNaC::ex e = read_.Expression(node, what, [&t](const std::string& name) -> std::optional<GiNaC::ex> {
      if (name == "t") return GiNaC::ex(t);
      return std::nullopt;
    });
    if (!e.has(t)) return TimeSignal::Constant(read_.Value(node, what));
    try {
      return TimeSignal::Expression(e, t);
    } catch (const std::invalid_argument& error) {
      throw InputError(Where(file_, node), what + ": " + error.what());
    }
  }

  // A mapping name -> signal over `names` (one component each, absent ones 0).
  VectorSignal Signals(const YAML::Node& node, const std::vector<std::string>& names, const std::string& kind,
                       const std::string& what) const {
    model::yaml::CheckedKeys(file_, node, what, {});
    VectorSignal v;
    v.components.resize(names.size());
    for (auto it = node.begin(); it != node.end(); ++it) {
      const int i = IndexOf(names, it->first.Scalar());
      if (i < 0) {
        throw InputError(Where(file_, it->first),
                         what + " gives '" + it->first.Scalar() + "', which is not a declared " + kind);
      }
      v.components[static_cast<std::size_t>(i)] = Signal(it->second, what + " '" + it->first.Scalar() + "'");
    }
    return v;
  }

  ScenarioNoise Noise(const YAML::Node& node, bool sampled, const std::string& what) const {
    model::yaml::CheckedKeys(file_, node, what, {"states", "variance", "stddev", "hold", "seed"});
    ScenarioNoise noise;
    const YAML::Node states = node["states"];
    if (!states || !states.IsSequence() || states.size() == 0) {
      throw InputError(Where(file_, states ? states : node), what + " needs 'states': a list of state names");
    }
    const std::vector<std::string>& names = sampled ? StateNames(spec_) : model_states_;
    for (std::size_t k = 0; k < states.size(); ++k) {
      const std::string name = Text(states[k], what + " state");
      const int i = IndexOf(names, name);
      if (i < 0) {
        throw InputError(Where(file_, states[k]),
                         what + ": '" + name + "' is not a state of the " +
                             (sampled ? std::string("plant") : std::string("model the continuous run simulates")) +
                             " (" + JoinNames(names) + ")");
      }
      if (std::find(noise.states.begin(), noise.states.end(), i) != noise.states.end()) {
        throw InputError(Where(file_, states[k]), what + " lists '" + name + "' twice");
      }
      noise.states.push_back(i);
      noise.state_names.push_back(name);
    }
    const YAML::Node variance = node["variance"], stddev = node["stddev"];
    if (static_cast<bool>(variance) == static_cast<bool>(stddev)) {
      throw InputError(Where(file_, node), what + " needs exactly one of 'variance' and 'stddev'");
    }
    noise.stddev = variance ? std::sqrt(Positive(variance, what + " variance")) : Positive(stddev, what + " stddev");
    if (const YAML::Node hold = node["hold"]) {
      if (sampled) {
        throw InputError(Where(file_, hold), what + ": a sampled run draws new noise at every sample (no 'hold')");
      }
      noise.hold = Positive(hold, what + " hold");
      if (!(noise.hold >= 1e-6)) {
        throw InputError(Where(file_, hold), what + ": hold must be >= 1e-6 s (each hold period is one restart "
                                                    "of the integrator)");
      }
    } else if (!sampled) {
      throw InputError(Where(file_, node), what + " needs 'hold' (s) in a continuous run");
    }
    if (const YAML::Node seed = node["seed"]) {
      const double v = model::yaml::ScalarDouble(file_, seed, what + " seed");
      if (!(v >= 0) || v != std::floor(v) || v > 9007199254740992.0) {
        throw InputError(Where(file_, seed), what + ": seed must be an integer >= 0");
      }
      noise.seed = static_cast<std::uint64_t>(v);
    }
    return noise;
  }

  ScenarioAccuracy Accuracy(const YAML::Node& node, const std::string& what) const {
    model::yaml::CheckedKeys(file_, node, what, {"window", "quantities"});
    ScenarioAccuracy a;
    if (const YAML::Node w = node["window"]) a.window = Positive(w, what + " window");
    const YAML::Node list = node["quantities"];
    if (!list || !list.IsSequence() || list.size() == 0) {
      throw InputError(Where(file_, list ? list : node), what + " needs 'quantities': a list");
    }
    std::vector<GiNaC::symbol> y;
    for (const auto& name : spec_.output_names) y.emplace_back(name);
    for (std::size_t k = 0; k < list.size(); ++k) {
      const YAML::Node q = list[k];
      const std::string qwhat = what + " quantity " + std::to_string(k + 1);
      model::yaml::CheckedKeys(file_, q, qwhat, {"label", "value", "reference", "tolerance", "track", "track_until"});
      for (const char* key : {"label", "value", "reference", "tolerance"}) {
        if (!q[key]) throw InputError(Where(file_, q), qwhat + " needs '" + key + "'");
      }
      AccuracyQuantity quantity;
      quantity.label = Text(q["label"], qwhat + " label");
      quantity.value_text = Text(q["value"], qwhat + " value");
      const GiNaC::ex value =
          read_.Expression(q["value"], qwhat + " value (an expression of the outputs)",
                           [&](const std::string& name) -> std::optional<GiNaC::ex> {
                             const int j = IndexOf(spec_.output_names, name);
                             if (j < 0) return std::nullopt;
                             return GiNaC::ex(y[static_cast<std::size_t>(j)]);
                           });
      try {
        quantity.value = model::Tape::Compile({value}, y);
      } catch (const std::invalid_argument& error) {
        throw InputError(Where(file_, q["value"]), qwhat + " value: " + error.what());
      }
      quantity.reference = read_.Value(q["reference"], qwhat + " reference");
      if (quantity.reference == 0) {
        throw InputError(Where(file_, q["reference"]), qwhat + ": reference must be nonzero (errors are relative)");
      }
      quantity.tolerance = Positive(q["tolerance"], qwhat + " tolerance");
      if (static_cast<bool>(q["track"]) != static_cast<bool>(q["track_until"])) {
        throw InputError(Where(file_, q), qwhat + ": 'track' and 'track_until' go together");
      }
      if (q["track"]) {
        quantity.track = Signal(q["track"], qwhat + " track");
        quantity.track_until = Positive(q["track_until"], qwhat + " track_until");
      }
      a.quantities.push_back(std::move(quantity));
    }
    return a;
  }

  static std::string JoinNames(const std::vector<std::string>& names) {
    std::string s;
    for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
    return s;
  }

  const model::PlantSpec& spec_;
  const HomotopySpec& settings_;
  int r_max_;
  const std::vector<std::string>& model_states_;
  SectionReader read_;
  const std::string& file_;
};

std::vector<Scenario> DefaultScenarios() {
  Scenario plain;
  plain.name = "plain_fl";
  plain.controller = ScenarioController::kPlain;
  plain.duration = 4;
  Scenario hom;
  hom.name = "homotopy";
  hom.duration = 4;
  hom.plots = hom.must_arrive = true;
  Scenario sampled;
  sampled.name = "sampled";
  sampled.simulator = ScenarioSimulator::kSampled;
  sampled.duration = 4;
  sampled.plots = sampled.must_arrive = true;
  sampled.compare_to = "homotopy";
  return {plain, hom, sampled};
}

}  // namespace

std::vector<Scenario> ReadScenarios(const model::PlantSpec& spec, const HomotopySpec& settings, int r_max,
                                    const std::vector<std::string>& model_states) {
  const YAML::Node node = model::yaml::SpecRoot(spec)["scenarios"];
  if (!node) return DefaultScenarios();
  if (!node.IsMap() || node.size() == 0) {
    throw InputError(Where(spec.file, node),
                     "scenarios must be a mapping name -> scenario (see lib/stabilis/homotopy/scenario_spec.hpp)");
  }
  model::yaml::CheckedKeys(spec.file, node, "scenarios", {});
  const ScenarioReader reader(spec, settings, r_max, model_states);
  std::vector<Scenario> scenarios;
  for (auto it = node.begin(); it != node.end(); ++it) scenarios.push_back(reader.Read(it->first, it->second, scenarios));
  return scenarios;
}

}  // namespace stabilis::homotopy
