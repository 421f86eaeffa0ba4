#include "stabilis/model/internal/yaml_helpers.hpp"

#include <algorithm>
#include <cmath>

namespace stabilis::model::yaml {

const YAML::Node SpecRoot(const PlantSpec& spec) {
  if (spec.parsed) return spec.parsed->root;
  return YAML::Load(spec.raw_text);
}


std::vector<std::string> CheckedKeys(const std::string& file, const YAML::Node& node,
                                     const std::string& what,
                                     const std::vector<std::string>& allowed) {
  if (!node.IsMap()) {
    throw InputError(Where(file, node), what + " must be a mapping, found " + KindName(node));
  }
  std::vector<std::string> keys;
  std::set<std::string> seen;
  for (auto it = node.begin(); it != node.end(); ++it) {
    if (!it->first.IsScalar()) {
      throw InputError(Where(file, it->first), "keys of " + what + " must be plain names");
    }
    const std::string key = it->first.Scalar();
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw InputError(Where(file, it->first),
                       "unknown key '" + key + "' in " + what + " (expected one of: " + list + ")");
    }
    if (!seen.insert(key).second) {
      throw InputError(Where(file, it->first), "duplicate key '" + key + "' in " + what);
    }
    keys.push_back(key);
  }
  return keys;
}

double ScalarDouble(const std::string& file, const YAML::Node& node, const std::string& what) {
  if (!node.IsScalar()) {
    throw InputError(Where(file, node), what + " must be a number, found " + KindName(node));
  }
  const std::string& text = node.Scalar();
  auto exact = ParseExactDecimal(text);
  if (!exact) {
    std::string lower = text;
    std::transform(lower.begin(), lower.end(), lower.begin(), ::tolower);
    if (lower.find("nan") != std::string::npos || lower.find("inf") != std::string::npos) {
      throw InputError(Where(file, node), what + " must be finite, found '" + text + "'");
    }
    throw InputError(Where(file, node), what + " must be a number, found '" + text + "'");
  }
  double value = exact->to_double();
  if (!std::isfinite(value)) {
    throw InputError(Where(file, node), what + " overflows a double: '" + text + "'");
  }
  return value;
}

bool ScalarBool(const std::string& file, const YAML::Node& node, const std::string& what) {
  if (!node.IsScalar()) {
    throw InputError(Where(file, node), what + " must be true or false, found " + KindName(node));
  }
  const std::string& text = node.Scalar();
  if (text == "true") return true;
  if (text == "false") return false;
  throw InputError(Where(file, node), what + " must be true or false, found '" + text + "'");
}

GiNaC::ex ScalarExpression(const std::string& file, const YAML::Node& node,
                           const std::string& what, const SymbolLookup& lookup) {
  if (!node.IsScalar()) {
    throw InputError(Where(file, node),
                     what + " must be a number or an expression, found " + KindName(node));
  }
  const std::string& text = node.Scalar();
  std::string lower = text;
  std::transform(lower.begin(), lower.end(), lower.begin(), ::tolower);
  if (lower == ".nan" || lower == "nan" || lower == ".inf" || lower == "-.inf" ||
      lower == "+.inf" || lower == "inf" || lower == "-inf") {
    throw InputError(Where(file, node), what + " must be finite, found '" + text + "'");
  }
  return ParseExpression(text, TextStart(file, node), lookup);
}

}  // namespace stabilis::model::yaml
