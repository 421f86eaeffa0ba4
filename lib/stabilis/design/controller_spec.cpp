#include "stabilis/design/controller_spec.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <limits>
#include <regex>

#include "stabilis/model/internal/yaml_helpers.hpp"

namespace stabilis::design {
namespace {

using model::yaml::CheckedKeys;
using model::yaml::KindName;
using model::yaml::ScalarDouble;
using model::yaml::Where;

int IndexOf(const std::vector<model::Variable>& vars, const std::string& name) {
  for (size_t i = 0; i < vars.size(); ++i) {
    if (vars[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

class ControllerReader {
 public:
  explicit ControllerReader(const model::PlantSpec& spec) : spec_(spec), file_(spec.file) {}

  std::optional<ControllerSpec> Read() {
    const YAML::Node root = model::yaml::SpecRoot(spec_);
    const YAML::Node node = root["controller"];
    if (!node) return std::nullopt;
    ControllerSpec c;
    c.where = Where(file_, node);
    CheckedKeys(file_, node, "controller",
                {"structure", "gains", "eigenvalues", "pick", "sample_period", "rate_limits"});
    ReadStructure(node["structure"], c);
    ReadTiming(node, c);
    const int modes = !!node["gains"] + !!node["eigenvalues"] + !!node["pick"];
    if (modes != 1) {
      throw InputError(c.where, modes == 0 ? "controller needs one of 'gains', 'eigenvalues' or 'pick'"
                                           : "controller takes exactly one of 'gains', "
                                             "'eigenvalues' and 'pick'");
    }
    if (node["gains"]) {
      c.mode = DesignMode::kGains;
      c.mode_where = Where(file_, node["gains"]);
      ReadGains(node["gains"], c);
    } else if (node["eigenvalues"]) {
      c.mode = DesignMode::kEigenvalues;
      c.mode_where = Where(file_, node["eigenvalues"]);
      ReadEigenvalues(node["eigenvalues"], c);
    } else {
      c.mode = DesignMode::kPick;
      c.mode_where = Where(file_, node["pick"]);
      ReadPick(node["pick"], c);
    }
    return c;
  }

 private:
  int State(const YAML::Node& node) {
    if (!node.IsScalar()) throw InputError(Where(file_, node), "expected a state name, found " + KindName(node));
    const int i = IndexOf(spec_.states, node.Scalar());
    if (i < 0) throw InputError(Where(file_, node), "'" + node.Scalar() + "' is not a declared state");
    return i;
  }
  int Input(const YAML::Node& node) {
    const int j = IndexOf(spec_.inputs, node.Scalar());
    if (j < 0) throw InputError(Where(file_, node), "'" + node.Scalar() + "' is not a declared input");
    return j;
  }

  void ReadTiming(const YAML::Node& node, ControllerSpec& c) {
    c.rate_limits = Eigen::VectorXd::Constant(spec_.m(), std::numeric_limits<double>::infinity());
    if (const YAML::Node ts = node["sample_period"]) {
      c.sample_period = ScalarDouble(file_, ts, "sample_period");
      if (c.sample_period < 0) throw InputError(Where(file_, ts), "sample_period must be >= 0 " + spec_.time_unit + " (0: continuous)");
    }
    const YAML::Node rates = node["rate_limits"];
    if (!rates) return;
    CheckedKeys(file_, rates, "rate_limits", {});
    for (auto it = rates.begin(); it != rates.end(); ++it) {
      const int j = Input(it->first);
      const double r = ScalarDouble(file_, it->second, "a rate limit");
      if (!(r > 0)) throw InputError(Where(file_, it->second), "a rate limit must be > 0 (units/s)");
      c.rate_limits(j) = r;
    }
    if (c.sample_period == 0) {
      throw InputError(Where(file_, rates), "rate_limits need a sample_period > 0: a rate limit acts per sample");
    }
  }

  void ReadStructure(const YAML::Node& node, ControllerSpec& c) {
    const int m = spec_.m(), n = spec_.n();
    if (!node) {
      c.structure = StructureKind::kFull;
      c.mask = FullMask(m, n);
      return;
    }
    if (node.IsScalar()) {
      if (node.Scalar() == "full") {
        c.structure = StructureKind::kFull;
        c.mask = FullMask(m, n);
      } else if (node.Scalar() == "auto") {
        c.structure = StructureKind::kAuto;
      } else {
        throw InputError(Where(file_, node), "structure must be 'full', 'auto' or a mapping "
                                             "input: [states], found '" + node.Scalar() + "'");
      }
      return;
    }
    CheckedKeys(file_, node, "structure", {});
    c.structure = StructureKind::kMask;
    c.mask = GainMask::Constant(m, n, false);
    for (auto it = node.begin(); it != node.end(); ++it) {
      const int j = Input(it->first);
      if (!it->second.IsSequence()) {
        throw InputError(Where(file_, it->second), "the states fed back to '" + it->first.Scalar() +
                                                       "' must be a list, found " + KindName(it->second));
      }
      // A named copy: `for (... : it->second)` iterates a member of the iterator's temporary
      // proxy, destroyed before the loop body runs (ASan: stack-use-after-scope).
      const YAML::Node states = it->second;
      for (const YAML::Node& s : states) {
        const int i = State(s);
        if (c.mask(j, i)) throw InputError(Where(file_, s), "state '" + s.Scalar() + "' listed twice");
        c.mask(j, i) = true;
      }
    }
  }

  void ReadGains(const YAML::Node& node, ControllerSpec& c) {
    const int m = spec_.m(), n = spec_.n();
    c.gains = Eigen::MatrixXd::Zero(m, n);
    std::vector<std::vector<YAML::Node>> at(m, std::vector<YAML::Node>(n));
    if (node.IsSequence()) {  // rows of K
      if (static_cast<int>(node.size()) != m) {
        throw InputError(Where(file_, node), "gains has " + std::to_string(node.size()) +
                                                 " rows, expected one per input (" + std::to_string(m) + ")");
      }
      for (int j = 0; j < m; ++j) {
        if (!node[j].IsSequence() || static_cast<int>(node[j].size()) != n) {
          throw InputError(Where(file_, node[j]), "gain row " + std::to_string(j + 1) +
                                                      " must list " + std::to_string(n) + " numbers");
        }
        for (int i = 0; i < n; ++i) {
          c.gains(j, i) = ScalarDouble(file_, node[j][i], "a gain");
          at[j][i] = node[j][i];
        }
      }
    } else if (node.IsMap()) {  // input: {state: gain}
      CheckedKeys(file_, node, "gains", {});
      for (auto it = node.begin(); it != node.end(); ++it) {
        const int j = Input(it->first);
        CheckedKeys(file_, it->second, "the gains of '" + it->first.Scalar() + "'", {});
        for (auto g = it->second.begin(); g != it->second.end(); ++g) {
          const int i = State(g->first);
          c.gains(j, i) = ScalarDouble(file_, g->second, "a gain");
          at[j][i] = g->second;
        }
      }
    } else {
      throw InputError(Where(file_, node), "gains must be rows of K or a mapping input: {state: gain}");
    }
    if (c.structure == StructureKind::kMask) {
      for (int j = 0; j < m; ++j) {
        for (int i = 0; i < n; ++i) {
          if (c.gains(j, i) != 0 && !c.mask(j, i)) {
            throw InputError(Where(file_, at[j][i]),
                             "gain from '" + spec_.states[i].name + "' to '" + spec_.inputs[j].name +
                                 "' is outside the structure (that input feeds back only its main states)");
          }
        }
      }
    }
  }

  void ReadEigenvalues(const YAML::Node& node, ControllerSpec& c) {
    if (!node.IsSequence() || static_cast<int>(node.size()) != spec_.n()) {
      throw InputError(Where(file_, node), "eigenvalues must list " + std::to_string(spec_.n()) +
                                               " values (one per state)" +
                                               (node.IsSequence() ? ", found " + std::to_string(node.size()) : ""));
    }
    c.eigenvalues.resize(spec_.n());
    const GiNaC::ex imaginary = GiNaC::I;
    for (size_t k = 0; k < node.size(); ++k) {
      const YAML::Node& e = node[k];
      std::complex<double> value;
      if (e.IsSequence() && e.size() == 2) {
        value = {ScalarDouble(file_, e[0], "a real part"), ScalarDouble(file_, e[1], "an imaginary part")};
      } else {
        model::SymbolLookup lookup = [&](const std::string& name, const SourcePosition&) -> std::optional<GiNaC::ex> {
          if (name == "i" || name == "j") return imaginary;
          return std::nullopt;
        };
        // "2i" is the usual way to write an imaginary part: read it as 2*i.
        YAML::Node text(std::regex_replace(e.Scalar(), std::regex("([0-9.])([ij])\\b"), "$1*$2"));
        text.SetTag(e.Tag());
        GiNaC::ex v;
        try {
          v = GiNaC::evalf(model::yaml::ScalarExpression(file_, text, "an eigenvalue", lookup));
        } catch (const InputError& error) {
          throw InputError(Where(file_, e), error.message());
        }
        if (!GiNaC::is_a<GiNaC::numeric>(v)) {
          throw InputError(Where(file_, e), "an eigenvalue must be a (complex) number");
        }
        const GiNaC::numeric z = GiNaC::ex_to<GiNaC::numeric>(v);
        value = {GiNaC::real(z).to_double(), GiNaC::imag(z).to_double()};
      }
      c.eigenvalues(static_cast<Eigen::Index>(k)) = value;
    }
    // Complex eigenvalues of a real matrix come in conjugate pairs.
    for (Eigen::Index k = 0; k < c.eigenvalues.size(); ++k) {
      const auto z = c.eigenvalues(k);
      if (z.imag() == 0) continue;
      bool paired = false;
      for (Eigen::Index l = 0; l < c.eigenvalues.size(); ++l) {
        paired |= l != k && c.eigenvalues(l) == std::conj(z);
      }
      if (!paired) {
        throw InputError(Where(file_, node[k]), "complex eigenvalue without its conjugate (a real K "
                                                "places conjugate pairs)");
      }
    }
  }

  void ReadPick(const YAML::Node& node, ControllerSpec& c) {
    CheckedKeys(file_, node, "pick", {"objective", "gain_bounds", "input_limits", "state_radius",
                                      "decay_bound", "damping_floor", "max_evaluations", "seed",
                                      "equilibrium_shift_limits"});
    PickOptions& p = c.pick;
    if (const YAML::Node o = node["objective"]) {
      if (o.IsScalar() && (o.Scalar() == "min_certified_eps" || o.Scalar() == "max_certified_region" ||
                           o.Scalar() == "max_robust_margin")) {
        if (o.Scalar() == "max_robust_margin" && spec_.UncertainParameters().empty()) {
          throw InputError(Where(file_, o), "objective max_robust_margin needs parameters with a range or "
                                            "tolerance in the spec (there are none)");
        }
        c.certified_objective = o.Scalar();
      } else if (!o.IsScalar() || !StringToPickObjective(o.Scalar(), &p.objective)) {
        throw InputError(Where(file_, o), "objective must be max_decay, min_gain_norm, max_damping_floor, "
                                          "min_certified_eps, max_certified_region or max_robust_margin");
      }
    }
    if (const YAML::Node b = node["gain_bounds"]) {
      if (!b.IsSequence() || b.size() != 2) throw InputError(Where(file_, b), "gain_bounds must be [lower, upper]");
      p.gain_lower = ScalarDouble(file_, b[0], "a gain bound");
      p.gain_upper = ScalarDouble(file_, b[1], "a gain bound");
    }
    if (const YAML::Node l = node["input_limits"]) {
      if (!l.IsSequence() || static_cast<int>(l.size()) != spec_.m()) {
        throw InputError(Where(file_, l), "input_limits must list one bound per input");
      }
      Eigen::VectorXd limits(spec_.m());
      for (int j = 0; j < spec_.m(); ++j) limits(j) = ScalarDouble(file_, l[j], "an input limit");
      p.input_limits = limits;
    }
    if (node["state_radius"]) p.state_radius = ScalarDouble(file_, node["state_radius"], "state_radius");
    if (node["decay_bound"]) p.decay_bound = ScalarDouble(file_, node["decay_bound"], "decay_bound");
    if (node["damping_floor"]) p.damping_floor = ScalarDouble(file_, node["damping_floor"], "damping_floor");
    if (node["max_evaluations"]) {
      p.max_evaluations = static_cast<int>(ScalarDouble(file_, node["max_evaluations"], "max_evaluations"));
    }
    if (node["seed"]) p.seed = static_cast<std::uint64_t>(ScalarDouble(file_, node["seed"], "seed"));
    if (const YAML::Node limits = node["equilibrium_shift_limits"]) ReadShiftLimits(limits, c);
    std::string error;
    if (!p.IsValid(&error)) throw InputError(Where(file_, node), error);
  }

  // {state: largest |x_e(p) − x*| over the box}, for the certified objectives on specs with ranges.
  void ReadShiftLimits(const YAML::Node& node, ControllerSpec& c) {
    if (c.certified_objective.empty()) {
      throw InputError(Where(file_, node), "equilibrium_shift_limits need a certified objective (min_certified_eps, "
                                           "max_certified_region or max_robust_margin): only those prove x_e(p)");
    }
    if (spec_.UncertainParameters().empty()) {
      throw InputError(Where(file_, node), "equilibrium_shift_limits need parameters with a range or tolerance in "
                                           "the spec (there are none: the loop rests at x* itself)");
    }
    if (!node.IsMap() || node.size() == 0) {
      throw InputError(Where(file_, node), "equilibrium_shift_limits must map states to bounds, e.g. {x1: 0.01}");
    }
    c.equilibrium_shift_limits = Eigen::VectorXd::Constant(spec_.n(), std::numeric_limits<double>::infinity());
    for (auto it = node.begin(); it != node.end(); ++it) {
      const int k = State(it->first);
      const double bound = ScalarDouble(file_, it->second, "an equilibrium shift limit");
      if (!(bound > 0) || !std::isfinite(bound)) {
        throw InputError(Where(file_, it->second), "an equilibrium shift limit must be a finite value > 0 (units of the state)");
      }
      c.equilibrium_shift_limits(k) = bound;
    }
  }

  const model::PlantSpec& spec_;
  std::string file_;
};

}  // namespace

std::string StructureKindToString(StructureKind kind) {
  switch (kind) {
    case StructureKind::kMask: return "mask";
    case StructureKind::kFull: return "full";
    case StructureKind::kAuto: return "auto";
  }
  return "?";
}

std::string DesignModeToString(DesignMode mode) {
  switch (mode) {
    case DesignMode::kGains: return "gains";
    case DesignMode::kEigenvalues: return "eigenvalues";
    case DesignMode::kPick: return "pick";
  }
  return "?";
}

bool StringToStructureKind(const std::string& text, StructureKind* out) {
  for (StructureKind k : {StructureKind::kMask, StructureKind::kFull, StructureKind::kAuto}) {
    if (text == StructureKindToString(k)) {
      *out = k;
      return true;
    }
  }
  return false;
}

bool StringToDesignMode(const std::string& text, DesignMode* out) {
  for (DesignMode m : {DesignMode::kGains, DesignMode::kEigenvalues, DesignMode::kPick}) {
    if (text == DesignModeToString(m)) {
      *out = m;
      return true;
    }
  }
  return false;
}

std::optional<ControllerSpec> ReadControllerSpec(const model::PlantSpec& spec) {
  return ControllerReader(spec).Read();
}

}  // namespace stabilis::design
