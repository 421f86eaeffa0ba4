#include "stabilis/model/spec.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <utility>

#include "stabilis/model/design_hash.hpp"
#include "stabilis/model/sha256.hpp"
#include "stabilis/model/tape.hpp"
#include "stabilis/model/tape_codegen.hpp"
#include "stabilis/model/internal/yaml_helpers.hpp"

namespace stabilis::model {
namespace {

using yaml::CheckedKeys;
using yaml::KindName;
using yaml::ScalarBool;
using yaml::ScalarDouble;
using yaml::ScalarExpression;
using yaml::Where;

const std::vector<std::string> kTopLevelKeys = {
    "stabilis", "name",        "title",       "source",     "notes",      "time_unit",  "parameters",
    "states",   "inputs",      "dynamics",    "outputs",    "operating_point",
    "uncertainty", "controller", "certificate", "simulation", "baseline", "homotopy",
    "scenarios"};

const std::set<std::string> kReservedNames = {"sin", "cos",  "tan",  "exp", "log", "sqrt",
                                              "tanh", "atan", "abs", "pi",  "t"};


bool IsFiniteReal(const GiNaC::ex& value) {
  GiNaC::ex v;
  try {
    v = GiNaC::evalf(value);
  } catch (const std::exception&) {  // CLN: floating-point underflow/overflow (exp(-1e4000))
    return false;
  }
  if (!GiNaC::is_a<GiNaC::numeric>(v)) return false;
  const GiNaC::numeric& n = GiNaC::ex_to<GiNaC::numeric>(v);
  if (!n.is_real() || !std::isfinite(n.to_double())) return false;
  // CLN's floats have a huge exponent range but no exact argument reduction: evalf gives
  // exp(10^4000) = 1.0 and sin(10^4000) = 0.0 without an error (tools/fuzz/RESULTS.md). The same
  // value in doubles, as the tape, the simulator and the runtime compute it, overflows to a
  // non-finite number there, so it is required to be finite too. Values the tape cannot compile
  // (functions it does not know) keep the CLN answer alone.
  try {
    Tape tape = Tape::Compile({value}, {});
    double in_doubles = 0;
    tape.Evaluate(nullptr, &in_doubles);
    return std::isfinite(in_doubles);
  } catch (const std::invalid_argument&) {
    return true;
  }
}

// Exact values (parameters, operating points) must stay small enough to evaluate: each derived
// parameter can double the size of an expression (p2: sin(p1) + cos(p1)) or multiply the length
// of its numbers (p2: p1*p1*p1), and evalf() then runs for ever (tools/fuzz/RESULTS.md). Limits:
constexpr size_t kMaxValueNodes = 10000;  // nodes of the expression, as a tree
constexpr int kMaxValueBits = 65536;      // bits of a numerator or denominator in it

// Whether `e` has more than `budget` nodes as a tree (shared subexpressions count each time).
bool MoreNodesThan(const GiNaC::ex& e, size_t& budget) {
  if (budget == 0) return true;
  --budget;
  for (size_t i = 0; i < e.nops(); ++i) {
    if (MoreNodesThan(e.op(i), budget)) return true;
  }
  return false;
}

bool HasHugeNumber(const GiNaC::ex& e) {
  if (GiNaC::is_a<GiNaC::numeric>(e)) {
    const GiNaC::numeric& n = GiNaC::ex_to<GiNaC::numeric>(e);
    for (const GiNaC::numeric& part : {n.real(), n.imag()}) {
      if (part.is_rational() &&
          (part.numer().int_length() > kMaxValueBits || part.denom().int_length() > kMaxValueBits)) {
        return true;
      }
    }
    return false;
  }
  for (size_t i = 0; i < e.nops(); ++i) {
    if (HasHugeNumber(e.op(i))) return true;
  }
  return false;
}

// Empty if `value` is within the limits above, else what is wrong with it.
std::string ValueSizeProblem(const GiNaC::ex& value) {
  size_t budget = kMaxValueNodes;
  if (MoreNodesThan(value, budget)) {
    return "its exact value is too large an expression (more than " +
           std::to_string(kMaxValueNodes) + " nodes)";
  }
  if (HasHugeNumber(value)) {
    return "its exact value holds a number of more than " + std::to_string(kMaxValueBits) + " bits";
  }
  return {};
}

// Sizes that keep `stabilis check` bounded in time and memory (tests/hardening): the exact
// Jacobians are dense n × (n + m) matrices of expressions and cost about (n + m) times the size
// of the dynamics to build, and GiNaC's normal() there grows quadratically with the number of
// terms of a sum (measured: 3000 distinct terms 0.7 s, 10 000 11 s, 50 000 polynomial terms
// 185 s). No physical model comes near.
constexpr size_t kMaxVariables = 1000;                // states, and inputs
constexpr size_t kMaxExpressionNodes = 20000;         // one dynamics or output expression
constexpr size_t kMaxTotalExpressionNodes = 100000;   // all of them together

// Line and column (1-based, in characters) of the first byte of `text` that is not part of
// well-formed UTF-8 (YAML streams are Unicode; free text goes into JSON, which must be UTF-8),
// or {0, 0} when all of it is.
std::pair<int, int> FirstInvalidUtf8(const std::string& text) {
  int line = 1, column = 1;
  for (size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    size_t len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    if (len == 0 || i + len > text.size()) return {line, column};
    unsigned long code = len == 1 ? c : c & (0x7F >> len);
    for (size_t k = 1; k < len; ++k) {
      const auto d = static_cast<unsigned char>(text[i + k]);
      if ((d >> 6) != 0x2) return {line, column};
      code = (code << 6) | (d & 0x3F);
    }
    // Overlong forms, UTF-16 surrogates and values beyond U+10FFFF are not UTF-8 either.
    const unsigned long min_code[5] = {0, 0, 0x80, 0x800, 0x10000};
    if (code < min_code[len] || (code >= 0xD800 && code <= 0xDFFF) || code > 0x10FFFF) {
      return {line, column};
    }
    if (c == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
    i += len;
  }
  return {0, 0};
}

class SpecReader {
 public:
  SpecReader(const std::string& text, const std::string& file) : file_(file) {
    spec_.file = file;
    spec_.raw_text = text;
    spec_.hash = Sha256Hex(text);
  }

  PlantSpec Read() {
    if (auto [line, column] = FirstInvalidUtf8(spec_.raw_text); line > 0) {
      throw InputError({file_, line, column}, "the file is not valid UTF-8 (a byte sequence that "
                                              "encodes no character starts here)");
    }
    YAML::Node root;
    try {
      root = YAML::Load(spec_.raw_text);
    } catch (const YAML::ParserException& e) {
      throw InputError({file_, e.mark.line + 1, e.mark.column + 1}, "YAML syntax: " + e.msg);
    }
    if (!root.IsMap()) {
      throw InputError({file_, 1, 1}, "a plant spec must be a YAML mapping, found " +
                                          KindName(root));
    }
    CheckedKeys(file_, root, "the spec", kTopLevelKeys);
    if (root["scenarios"] && !root["homotopy"]) {
      throw InputError(Where(file_, root["scenarios"]),
                       "'scenarios' are the experiments of a homotopy spec's report; a state-feedback "
                       "spec describes its experiments in 'simulation' and 'baseline'");
    }
    ReadHeader(root);
    // States and inputs first, so that a parameter using one gets a precise message.
    ReadVariables(Required(root, "states"), "states", spec_.states);
    ReadVariables(Required(root, "inputs"), "inputs", spec_.inputs);
    ReadParameters(root["parameters"]);
    ReadDynamics(Required(root, "dynamics"));
    if (root["outputs"]) ReadOutputs(root["outputs"]);
    ReadOperatingPoint(Required(root, "operating_point"));
    if (root["uncertainty"]) ReadUncertainty(root["uncertainty"]);
    for (auto it = root.begin(); it != root.end(); ++it) spec_.sections.push_back(it->first.Scalar());
    spec_.parsed = std::make_shared<const internal::ParsedSpecText>(internal::ParsedSpecText{root});
    spec_.design_hash = SpecDesignHash(spec_);
    return std::move(spec_);
  }

 private:
  YAML::Node Required(const YAML::Node& root, const std::string& key) {
    YAML::Node node = root[key];
    if (!node) throw InputError({file_, 1, 1}, "missing required section '" + key + "'");
    return node;
  }

  std::string ScalarString(const YAML::Node& node, const std::string& what) {
    if (!node.IsScalar()) {
      throw InputError(Where(file_, node), what + " must be text, found " + KindName(node));
    }
    return node.Scalar();
  }

  void ReadHeader(const YAML::Node& root) {
    YAML::Node version = Required(root, "stabilis");
    if (!version.IsScalar() || version.Scalar() != "1") {
      throw InputError(Where(file_, version),
                       "unsupported spec format version '" +
                           (version.IsScalar() ? version.Scalar() : KindName(version)) +
                           "' (this Stabilis reads 'stabilis: 1')");
    }
    YAML::Node name = Required(root, "name");
    spec_.name = ScalarString(name, "name");
    if (!IsCIdentifier(spec_.name)) {
      throw InputError(Where(file_, name), "name must be an identifier (letters, digits, '_'), "
                                           "found '" + spec_.name + "'");
    }
    if (root["title"]) spec_.title = ScalarString(root["title"], "title");
    if (root["source"]) spec_.source = ScalarString(root["source"], "source");
    if (root["notes"]) spec_.notes = ScalarString(root["notes"], "notes");
    for (auto it = root.begin(); it != root.end(); ++it) {
      if (it->first.Scalar() == "time_unit") spec_.time_unit = ReadTimeUnit(it->first, it->second);
    }
  }

  // `time_unit:` is text naming the unit of t ("s", "min", "h"); only labels use it. A plain number
  // (`time_unit: 3`, a time scale where a unit name was meant) and empty text are mistakes.
  // `key` positions the error for a missing value (yaml-cpp marks it at the next line).
  std::string ReadTimeUnit(const YAML::Node& key, const YAML::Node& node) {
    const std::string expected = "time_unit must be the name of the unit of time t (e.g. 's' or 'min')";
    if (node.IsNull()) throw InputError(Where(file_, key), expected + ", found nothing");
    if (!node.IsScalar()) throw InputError(Where(file_, node), expected + ", found " + KindName(node));
    const std::string& text = node.Scalar();
    if (node.Tag() != "!" && ParseExactDecimal(text)) {
      throw InputError(Where(file_, node), expected + ", found the number " + text);
    }
    if (text.find_first_not_of(" \t") == std::string::npos) {
      throw InputError(Where(file_, node), expected + ", found empty text");
    }
    return text;
  }

  void Declare(const std::string& name, const YAML::Node& at, const std::string& kind) {
    if (!IsCIdentifier(name)) {
      throw InputError(Where(file_, at), kind + " name must be an identifier, found '" + name + "'");
    }
    if (kReservedNames.count(name)) {
      throw InputError(Where(file_, at), "'" + name + "' is reserved and cannot name a " + kind);
    }
    auto [it, fresh] = declared_.emplace(name, kind);
    if (!fresh) {
      throw InputError(Where(file_, at),
                       "duplicate name '" + name + "' (already declared as a " + it->second + ")");
    }
  }

  // --- parameters -------------------------------------------------------------------------
  void ReadParameters(const YAML::Node& node) {
    if (!node) return;
    std::vector<std::string> names = CheckedKeys(file_, node, "parameters", {});
    std::vector<YAML::Node> value_nodes;
    for (auto it = node.begin(); it != node.end(); ++it) {
      const std::string name = it->first.Scalar();
      Declare(name, it->first, "parameter");
      Parameter p;
      p.name = name;
      p.symbol = GiNaC::symbol(name);
      p.where = Where(file_, it->first);
      const YAML::Node entry = it->second;
      YAML::Node value = entry;  // (YAML::Node's operator= writes through: rebind with reset)
      if (entry.IsMap()) {
        CheckedKeys(file_, entry, "parameter '" + name + "'",
                    {"value", "unit", "description", "range", "tolerance"});
        if (entry["unit"]) p.unit = ScalarString(entry["unit"], "unit");
        if (!entry["value"]) {
          throw InputError(Where(file_, entry), "parameter '" + name + "' has no 'value'");
        }
        value.reset(entry["value"]);
        if (entry["range"] && entry["tolerance"]) {
          throw InputError(Where(file_, entry["tolerance"]),
                           "parameter '" + name + "' has both 'range' and 'tolerance': give one");
        }
        if (entry["range"]) range_nodes_[spec_.parameters.size()] = entry["range"];
        if (entry["tolerance"]) range_nodes_[spec_.parameters.size()] = entry["tolerance"];
      }
      param_index_[name] = spec_.parameters.size();
      spec_.parameters.push_back(std::move(p));
      value_nodes.push_back(value);
    }
    // Parse every definition, recording which parameters each one uses.
    std::vector<std::vector<size_t>> uses(spec_.parameters.size());
    for (size_t i = 0; i < spec_.parameters.size(); ++i) {
      Parameter& p = spec_.parameters[i];
      const std::string what = "parameter '" + p.name + "'";
      SymbolLookup lookup = [&](const std::string& name,
                                const SourcePosition& where) -> std::optional<GiNaC::ex> {
        auto found = param_index_.find(name);
        if (found == param_index_.end()) {
          auto kind = declared_.find(name);
          if (kind != declared_.end()) {
            throw InputError(where, what + " may use only parameters, but '" + name +
                                        "' is a " + kind->second);
          }
          return std::nullopt;
        }
        uses[i].push_back(found->second);
        return spec_.parameters[found->second].symbol;
      };
      p.definition = ScalarExpression(file_, value_nodes[i], what, lookup);
      p.derived = !GiNaC::is_a<GiNaC::numeric>(p.definition);
      definition_nodes_.push_back(value_nodes[i]);
    }
    // Resolve in dependency order; a cycle is an error naming the whole loop.
    std::vector<int> state(spec_.parameters.size(), 0);  // 0 new, 1 on stack, 2 done
    std::vector<size_t> stack;
    std::function<void(size_t)> visit = [&](size_t i) {
      if (state[i] == 2) return;
      if (state[i] == 1) {
        std::string loop;
        auto from = std::find(stack.begin(), stack.end(), i);
        for (auto it = from; it != stack.end(); ++it) loop += spec_.parameters[*it].name + " -> ";
        loop += spec_.parameters[i].name;
        throw InputError(Where(file_, definition_nodes_[i]),
                         "cyclic definition of parameters: " + loop);
      }
      state[i] = 1;
      stack.push_back(i);
      for (size_t j : uses[i]) visit(j);
      stack.pop_back();
      Parameter& p = spec_.parameters[i];
      // The value is the definition parsed again with each parameter it uses bound to its
      // value (not definition.subs(values)), so that the expression parser's checks apply to
      // the values: a division by zero, or an exact power too large to compute (p^p with
      // p = 10^300 hung in subs(), see tools/fuzz/RESULTS.md).
      SymbolLookup resolved = [&](const std::string& name,
                                  const SourcePosition&) -> std::optional<GiNaC::ex> {
        auto found = param_index_.find(name);
        if (found == param_index_.end()) return std::nullopt;
        return spec_.parameters[found->second].value;
      };
      try {
        p.value = ScalarExpression(file_, definition_nodes_[i], "parameter '" + p.name + "'",
                                   resolved);
      } catch (const InputError& e) {
        throw InputError(Where(file_, definition_nodes_[i]),
                         "parameter '" + p.name + "' cannot be evaluated: " + e.message());
      } catch (const std::exception& e) {
        throw InputError(Where(file_, definition_nodes_[i]),
                         "parameter '" + p.name + "' cannot be evaluated: " + e.what());
      }
      if (std::string problem = ValueSizeProblem(p.value); !problem.empty()) {
        throw InputError(Where(file_, definition_nodes_[i]),
                         "parameter '" + p.name + "' cannot be used: " + problem);
      }
      if (!IsFiniteReal(p.value)) {
        throw InputError(Where(file_, definition_nodes_[i]),
                         "parameter '" + p.name + "' is not a finite real number (it evaluates "
                         "to " + ToText(p.value) + ")");
      }
      state[i] = 2;
    };
    for (size_t i = 0; i < spec_.parameters.size(); ++i) visit(i);
    for (const auto& [i, node] : range_nodes_) ReadRange(spec_.parameters[i], node);
  }

  // `range: [lo, hi]` (numbers, lo < hi, containing the value) or `tolerance: P%` (P > 0, of a
  // non-zero value): the parameter's uncertainty interval. Derived parameters take none.
  void ReadRange(Parameter& p, const YAML::Node& node) {
    const std::string what = "parameter '" + p.name + "'";
    const SourcePosition where = Where(file_, node);
    if (p.derived) {
      throw InputError(where, what + " is derived (" + ToText(p.definition) + "): it inherits the ranges of the "
                              "parameters it uses and may not have one of its own");
    }
    ParameterRange range;
    range.where = where;
    const SymbolLookup numbers_only = [&](const std::string& name, const SourcePosition& at) -> std::optional<GiNaC::ex> {
      throw InputError(at, "the range of " + what + " must be numbers, not '" + name + "'");
    };
    const GiNaC::numeric value = GiNaC::ex_to<GiNaC::numeric>(p.value);
    if (node.IsSequence()) {
      if (node.size() != 2) {
        throw InputError(where, "the range of " + what + " must be [lower, upper], found " +
                                    std::to_string(node.size()) + " entries");
      }
      range.lower = ScalarExpression(file_, node[0], "the range of " + what, numbers_only);
      range.upper = ScalarExpression(file_, node[1], "the range of " + what, numbers_only);
      for (const auto& [bound, at] : {std::pair{range.lower, node[0]}, {range.upper, node[1]}}) {
        if (!IsFiniteReal(bound)) {
          throw InputError(Where(file_, at), "the range of " + what + " must be finite real numbers");
        }
      }
      const GiNaC::numeric lo = GiNaC::ex_to<GiNaC::numeric>(range.lower);
      const GiNaC::numeric hi = GiNaC::ex_to<GiNaC::numeric>(range.upper);
      if (!(lo < hi)) {
        throw InputError(where, "the range of " + what + " is empty or a single point: [" + ToText(range.lower) +
                                    ", " + ToText(range.upper) + "] (write lower < upper)");
      }
      if (value < lo || value > hi) {
        throw InputError(where, "the range of " + what + ", [" + ToText(range.lower) + ", " + ToText(range.upper) +
                                    "], does not contain its value " + ToText(p.value));
      }
      range.given = "range [" + ToText(range.lower) + ", " + ToText(range.upper) + "]";
    } else {
      std::string text = node.IsScalar() ? node.Scalar() : "";
      if (text.size() < 2 || text.back() != '%') {
        throw InputError(where, "the tolerance of " + what + " must be a percentage such as 5%, found '" + text + "'");
      }
      text.pop_back();
      YAML::Node percent_node = YAML::Load(text);
      GiNaC::ex percent;
      try {
        percent = ScalarExpression(file_, percent_node, "the tolerance of " + what, numbers_only);
      } catch (const InputError&) {
        throw InputError(where, "the tolerance of " + what + " must be a percentage such as 5%, found '" +
                                    node.Scalar() + "'");
      }
      if (!IsFiniteReal(percent) || !(GiNaC::ex_to<GiNaC::numeric>(percent) > 0) ||
          !(GiNaC::ex_to<GiNaC::numeric>(percent) < 100)) {
        throw InputError(where, "the tolerance of " + what + " must be above 0% and below 100%, found " + node.Scalar());
      }
      if (value.is_zero()) {
        throw InputError(where, what + ": a tolerance of its value 0 is the single point 0: give a range");
      }
      const GiNaC::ex half = GiNaC::abs(p.value) * percent / 100;
      range.lower = p.value - half;
      range.upper = p.value + half;
      range.given = "tolerance " + node.Scalar();
    }
    p.range = std::move(range);
  }

  static std::string ToText(const GiNaC::ex& e) {
    std::ostringstream out;
    out << e;
    return out.str();
  }

  // --- states and inputs ------------------------------------------------------------------
  void ReadVariables(const YAML::Node& node, const std::string& what, std::vector<Variable>& out) {
    if (!node.IsSequence() || node.size() == 0) {
      throw InputError(Where(file_, node), what + " must be a non-empty list, found " +
                                               KindName(node));
    }
    const std::string kind = what == "states" ? "state" : "input";
    if (node.size() > kMaxVariables) {
      throw InputError(Where(file_, node[kMaxVariables]),
                       "too many " + what + ": at most " + std::to_string(kMaxVariables) +
                           " are supported, found " + std::to_string(node.size()));
    }
    for (const YAML::Node& item : node) {
      Variable v;
      YAML::Node name_node = item;
      if (item.IsMap()) {
        CheckedKeys(file_, item, "a " + kind, {"name", "unit", "description", "bounds"});
        if (!item["name"]) throw InputError(Where(file_, item), "a " + kind + " needs a 'name'");
        name_node.reset(item["name"]);
        if (item["unit"]) v.unit = ScalarString(item["unit"], "unit");
        if (item["description"]) v.description = ScalarString(item["description"], "description");
        if (item["bounds"]) v.bounds = ReadBounds(item["bounds"], kind);
      }
      v.name = ScalarString(name_node, kind + " name");
      Declare(v.name, name_node, kind);
      v.symbol = GiNaC::symbol(v.name);
      v.where = Where(file_, name_node);
      out.push_back(std::move(v));
    }
  }

  Bounds ReadBounds(const YAML::Node& node, const std::string& kind) {
    if (!node.IsSequence() || node.size() != 2) {
      throw InputError(Where(file_, node), kind + " bounds must be a list [lower, upper]" +
                                               std::string(node.IsSequence() ? ", found " +
                                               std::to_string(node.size()) + " entries" : ""));
    }
    Bounds b{ScalarDouble(file_, node[0], "a lower bound"),
             ScalarDouble(file_, node[1], "an upper bound")};
    if (!(b.lower < b.upper)) {
      throw InputError(Where(file_, node), kind + " bounds need lower < upper");
    }
    return b;
  }

  // --- dynamics and outputs ---------------------------------------------------------------
  SymbolLookup ModelLookup(bool allow_inputs, const std::string& what) {
    return [this, allow_inputs, what](const std::string& name,
                                      const SourcePosition& where) -> std::optional<GiNaC::ex> {
      if (auto p = param_index_.find(name); p != param_index_.end()) {
        return spec_.parameters[p->second].symbol;
      }
      for (const auto& v : spec_.states) {
        if (v.name == name) return v.symbol;
      }
      for (const auto& v : spec_.inputs) {
        if (v.name == name) {
          if (!allow_inputs) {
            throw InputError(where, what + " may not use the input '" + name + "'");
          }
          return v.symbol;
        }
      }
      return std::nullopt;
    };
  }

  // Enforces kMaxExpressionNodes and kMaxTotalExpressionNodes (dynamics and outputs).
  void CheckExpressionSize(const GiNaC::ex& e, const YAML::Node& at, const std::string& what) {
    size_t budget = kMaxExpressionNodes;
    if (MoreNodesThan(e, budget)) {
      throw InputError(Where(file_, at), what + " is too large: more than " +
                                             std::to_string(kMaxExpressionNodes) +
                                             " nodes (terms, factors, numbers and names)");
    }
    expression_nodes_ += kMaxExpressionNodes - budget;
    if (expression_nodes_ > kMaxTotalExpressionNodes) {
      throw InputError(Where(file_, at), "the dynamics and outputs are too large together: more "
                                         "than " + std::to_string(kMaxTotalExpressionNodes) +
                                         " nodes (reached at " + what + ")");
    }
  }

  void ReadDynamics(const YAML::Node& node) {
    const size_t n = spec_.states.size();
    spec_.dynamics.assign(n, GiNaC::ex());
    spec_.dynamics_where.assign(n, {});
    std::vector<YAML::Node> entries(n);
    std::vector<bool> given(n, false);  // (a default YAML::Node is a valid null, not "absent")
    if (node.IsSequence()) {
      if (node.size() != n) {
        throw InputError(Where(file_, node), "dynamics has " + std::to_string(node.size()) +
                                                 " entries but there are " + std::to_string(n) +
                                                 " states");
      }
      for (size_t i = 0; i < n; ++i) {
        entries[i] = node[i];
        given[i] = true;
      }
    } else if (node.IsMap()) {
      CheckedKeys(file_, node, "dynamics", {});
      for (auto it = node.begin(); it != node.end(); ++it) {
        const std::string key = it->first.Scalar();
        size_t i = 0;
        while (i < n && spec_.states[i].name != key) ++i;
        if (i == n) {
          throw InputError(Where(file_, it->first),
                           "dynamics given for '" + key + "', which is not a declared state");
        }
        entries[i] = it->second;
        given[i] = true;
      }
      for (size_t i = 0; i < n; ++i) {
        if (!given[i]) {
          throw InputError(Where(file_, node),
                           "no dynamics for state '" + spec_.states[i].name + "'");
        }
      }
    } else {
      throw InputError(Where(file_, node), "dynamics must be a mapping state: expression (or a "
                                           "list in state order), found " + KindName(node));
    }
    for (size_t i = 0; i < n; ++i) {
      const std::string what = "the dynamics of '" + spec_.states[i].name + "'";
      spec_.dynamics[i] = ScalarExpression(file_, entries[i], what, ModelLookup(true, what));
      CheckExpressionSize(spec_.dynamics[i], entries[i], what);
      spec_.dynamics_where[i] = Where(file_, entries[i]);
    }
  }

  void ReadOutputs(const YAML::Node& node) {
    std::vector<std::pair<std::string, YAML::Node>> entries;
    if (node.IsMap()) {
      CheckedKeys(file_, node, "outputs", {});
      for (auto it = node.begin(); it != node.end(); ++it) {
        Declare(it->first.Scalar(), it->first, "output");
        entries.emplace_back(it->first.Scalar(), it->second);
      }
    } else if (node.IsSequence()) {
      for (size_t i = 0; i < node.size(); ++i) {
        std::string name = "y";
        name += std::to_string(i + 1);  // not "y" + ...: GCC 12 warns falsely (-Wrestrict)
        entries.emplace_back(name, node[i]);
      }
    } else {
      throw InputError(Where(file_, node), "outputs must be a mapping name: expression, found " +
                                               KindName(node));
    }
    for (auto& [name, value] : entries) {
      const std::string what = "output '" + name + "'";
      spec_.output_names.push_back(name);
      spec_.outputs.push_back(ScalarExpression(file_, value, what, ModelLookup(false, what)));
      CheckExpressionSize(spec_.outputs.back(), value, what);
    }
  }

  // --- operating point --------------------------------------------------------------------
  // Reads a list (exact length) or a mapping by name (a subset when `partial`) of values that
  // may be expressions of parameters. Unset entries stay empty expressions.
  // The values of `node` (a list, or a mapping name -> value when `partial`); *given_out (may be
  // null) says which were given: a value of 0 and an absent one are different things.
  std::vector<GiNaC::ex> ReadPoint(const YAML::Node& node, const std::vector<Variable>& vars,
                                   const std::string& what, bool partial,
                                   std::vector<bool>* given_out = nullptr) {
    std::vector<GiNaC::ex> values(vars.size());
    std::vector<YAML::Node> entries(vars.size());
    std::vector<bool> given(vars.size(), false);
    if (node.IsSequence()) {
      if (node.size() != vars.size()) {
        throw InputError(Where(file_, node), what + " has " + std::to_string(node.size()) +
                                                 " entries, expected " +
                                                 std::to_string(vars.size()));
      }
      for (size_t i = 0; i < vars.size(); ++i) {
        entries[i] = node[i];
        given[i] = true;
      }
    } else if (node.IsMap()) {
      CheckedKeys(file_, node, what, {});
      for (auto it = node.begin(); it != node.end(); ++it) {
        const std::string key = it->first.Scalar();
        size_t i = 0;
        while (i < vars.size() && vars[i].name != key) ++i;
        if (i == vars.size()) {
          throw InputError(Where(file_, it->first), "'" + key + "' in " + what + " is not one of the " +
                                                        "declared names");
        }
        entries[i] = it->second;
        given[i] = true;
      }
      if (!partial) {
        for (size_t i = 0; i < vars.size(); ++i) {
          if (!given[i]) {
            throw InputError(Where(file_, node), what + " gives no value for '" + vars[i].name + "'");
          }
        }
      }
    } else {
      throw InputError(Where(file_, node), what + " must be a list or a mapping, found " +
                                               KindName(node));
    }
    GiNaC::exmap params = spec_.ParameterValues();
    for (size_t i = 0; i < vars.size(); ++i) {
      if (!given[i]) continue;
      const std::string item = what + " '" + vars[i].name + "'";
      SymbolLookup lookup = [&](const std::string& name,
                                const SourcePosition& where) -> std::optional<GiNaC::ex> {
        if (auto p = param_index_.find(name); p != param_index_.end()) {
          return spec_.parameters[p->second].value;
        }
        if (declared_.count(name)) {
          throw InputError(where, item + " may use only parameters, not '" + name + "'");
        }
        return std::nullopt;
      };
      values[i] = ScalarExpression(file_, entries[i], item, lookup);
      if (std::string problem = ValueSizeProblem(values[i]); !problem.empty()) {
        throw InputError(Where(file_, entries[i]), item + " cannot be used: " + problem);
      }
      if (!IsFiniteReal(values[i])) {
        throw InputError(Where(file_, entries[i]), item + " is not a finite real number");
      }
    }
    if (given_out) *given_out = given;
    return values;
  }

  void ReadOperatingPoint(const YAML::Node& node) {
    OperatingPointSpec& op = spec_.operating_point;
    op.where = Where(file_, node);
    CheckedKeys(file_, node, "operating_point", {"states", "inputs", "trim", "equilibrium"});
    const size_t n = spec_.states.size(), m = spec_.inputs.size();
    if (const YAML::Node declared = node["equilibrium"]) {
      op.declared_equilibrium = ScalarBool(file_, declared, "operating_point equilibrium");
    }
    if (node["trim"]) {
      if (node["states"] || node["inputs"]) {
        throw InputError(Where(file_, node), "operating_point takes either 'trim' or "
                                             "'states' and 'inputs', not both");
      }
      if (!op.declared_equilibrium) {
        throw InputError(Where(file_, node["equilibrium"]),
                         "a trim solves f(x*, u*) = 0, so it cannot declare 'equilibrium: false'; "
                         "give the point as 'states' and 'inputs' instead");
      }
      YAML::Node trim = node["trim"];
      CheckedKeys(file_, trim, "trim", {"states", "inputs", "guess"});
      op.kind = OperatingPointSpec::Kind::kTrim;
      // A held value may be 0, which is also GiNaC::ex()'s value: freedom is read from what was given.
      std::vector<bool> x_given(n, false), u_given(m, false);
      op.x = trim["states"] ? ReadPoint(trim["states"], spec_.states, "trim states", true, &x_given)
                            : std::vector<GiNaC::ex>(n);
      op.u = trim["inputs"] ? ReadPoint(trim["inputs"], spec_.inputs, "trim inputs", true, &u_given)
                            : std::vector<GiNaC::ex>(m);
      op.x_guess.assign(n, 0.0);
      op.u_guess.assign(m, 0.0);
      for (size_t i = 0; i < n; ++i) op.x_free.push_back(!x_given[i]);
      for (size_t j = 0; j < m; ++j) op.u_free.push_back(!u_given[j]);
      op.guess_where = Where(file_, trim["guess"] ? trim["guess"] : trim);
      if (trim["guess"]) {
        YAML::Node guess = trim["guess"];
        CheckedKeys(file_, guess, "trim guess", {});
        for (auto it = guess.begin(); it != guess.end(); ++it) {
          const std::string key = it->first.Scalar();
          double value = ScalarDouble(file_, it->second, "trim guess '" + key + "'");
          bool found = false;
          for (size_t i = 0; i < n; ++i) {
            if (spec_.states[i].name == key) {
              if (!op.x_free[i]) {
                throw InputError(Where(file_, it->first), "'" + key + "' is held fixed; a guess "
                                                          "is only for free variables");
              }
              op.x_guess[i] = value;
              found = true;
            }
          }
          for (size_t j = 0; j < m; ++j) {
            if (spec_.inputs[j].name == key) {
              if (!op.u_free[j]) {
                throw InputError(Where(file_, it->first), "'" + key + "' is held fixed; a guess "
                                                          "is only for free variables");
              }
              op.u_guess[j] = value;
              found = true;
            }
          }
          if (!found) {
            throw InputError(Where(file_, it->first), "'" + key + "' is not a state or an input");
          }
        }
      }
      size_t free_count = 0;
      for (bool f : op.x_free) free_count += f;
      for (bool f : op.u_free) free_count += f;
      if (free_count == 0) {
        throw InputError(Where(file_, trim), "trim holds every variable fixed: nothing to solve");
      }
      return;
    }
    op.kind = OperatingPointSpec::Kind::kExplicit;
    if (!node["states"]) throw InputError(Where(file_, node), "operating_point needs 'states'");
    if (!node["inputs"]) throw InputError(Where(file_, node), "operating_point needs 'inputs'");
    op.x = ReadPoint(node["states"], spec_.states, "operating-point states", false);
    op.u = ReadPoint(node["inputs"], spec_.inputs, "operating-point inputs", false);
    op.x_free.assign(n, false);
    op.u_free.assign(m, false);
  }

  // --- uncertainty ------------------------------------------------------------------------
  void ReadBound(const YAML::Node& node, size_t size, const std::string& what, double& norm,
                 std::vector<double>& components) {
    if (node.IsScalar()) {
      norm = ScalarDouble(file_, node, what);
    } else if (node.IsSequence()) {
      if (node.size() != size) {
        throw InputError(Where(file_, node), what + " has " + std::to_string(node.size()) +
                                                 " entries, expected " + std::to_string(size));
      }
      double sum = 0;
      for (size_t i = 0; i < size; ++i) {
        components.push_back(ScalarDouble(file_, node[i], what + " entry"));
        sum += components.back() * components.back();
      }
      norm = std::sqrt(sum);
    } else {
      throw InputError(Where(file_, node), what + " must be a number (a bound on the Euclidean "
                                              "norm) or a list of per-channel bounds");
    }
    if (norm < 0 || std::any_of(components.begin(), components.end(), [](double c) { return c < 0; })) {
      throw InputError(Where(file_, node), what + " must be non-negative");
    }
  }

  void ReadUncertainty(const YAML::Node& node) {
    UncertaintySpec& u = spec_.uncertainty;
    u.where = Where(file_, node);
    CheckedKeys(file_, node, "uncertainty", {"input", "state"});
    if (node["input"]) {
      ReadBound(node["input"], spec_.inputs.size(), "input uncertainty", u.input_norm,
                u.input_components);
    }
    if (node["state"]) {
      ReadBound(node["state"], spec_.states.size(), "state uncertainty", u.state_norm,
                u.state_components);
    }
  }

  std::string file_;
  PlantSpec spec_;
  std::map<std::string, std::string> declared_;  // name -> kind
  std::map<std::string, size_t> param_index_;
  std::vector<YAML::Node> definition_nodes_;
  std::map<size_t, YAML::Node> range_nodes_;  // parameter index -> its `range` or `tolerance`
  size_t expression_nodes_ = 0;  // of the dynamics and outputs read so far
};

}  // namespace

GiNaC::exmap PlantSpec::ParameterValues() const {
  GiNaC::exmap values;
  for (const auto& p : parameters) values[p.symbol] = p.value;
  return values;
}

std::vector<size_t> PlantSpec::UncertainParameters() const {
  std::vector<size_t> out;
  for (size_t i = 0; i < parameters.size(); ++i)
    if (parameters[i].range) out.push_back(i);
  return out;
}

GiNaC::exmap PlantSpec::UncertainSubstitution() const {
  // Definitions over the other parameters' symbols, resolved until only uncertain symbols (and
  // numbers) remain; the definitions are acyclic (ReadParameters), so this ends.
  GiNaC::exmap one_step;
  for (const auto& p : parameters) {
    if (p.range) continue;
    one_step[p.symbol] = p.derived ? p.definition : p.value;
  }
  GiNaC::exmap out;
  for (const auto& p : parameters) {
    if (p.range) continue;
    GiNaC::ex e = one_step[p.symbol];
    for (size_t depth = 0; depth <= parameters.size(); ++depth) {
      const GiNaC::ex next = e.subs(one_step);
      if (next.is_equal(e)) break;
      e = next;
    }
    out[p.symbol] = e;
  }
  return out;
}

PlantSpec PlantSpec::AtUncertainValues(const std::vector<double>& values) const {
  const std::vector<size_t> uncertain = UncertainParameters();
  if (values.size() != uncertain.size()) {
    throw PreconditionError("PlantSpec::AtUncertainValues: " + std::to_string(values.size()) + " values for " +
                            std::to_string(uncertain.size()) + " uncertain parameters");
  }
  GiNaC::exmap at;
  for (size_t k = 0; k < uncertain.size(); ++k) {
    if (!std::isfinite(values[k])) throw PreconditionError("PlantSpec::AtUncertainValues: a non-finite value");
    // The double's exact value: mantissa · 2^exponent with an integer mantissa of 53 bits.
    int exponent = 0;
    const double mantissa = std::frexp(values[k], &exponent);
    const GiNaC::numeric integer(static_cast<long>(std::ldexp(mantissa, 53)));
    at[parameters[uncertain[k]].symbol] = integer * GiNaC::pow(GiNaC::numeric(2), exponent - 53);
  }
  PlantSpec out = *this;
  const GiNaC::exmap substitution = UncertainSubstitution();
  for (auto& p : out.parameters) {
    p.value = (p.range ? p.symbol.subs(at) : p.symbol.subs(substitution).subs(at)).eval();
    p.range.reset();
  }
  return out;
}

bool PlantSpec::HasSection(const std::string& key) const {
  for (const auto& s : sections)
    if (s == key) return true;
  return false;
}

PlantSpec ParsePlantSpec(const std::string& text, const std::string& path) {
  return SpecReader(text, path).Read();
}

PlantSpec ReadPlantSpec(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError({path, 0, 0}, "cannot read the file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return ParsePlantSpec(buffer.str(), path);
}

}  // namespace stabilis::model
