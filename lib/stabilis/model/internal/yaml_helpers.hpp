// Helpers for every reader of YAML inputs (plant specs and the sections later stages read
// from the same file): positions, duplicate-key checks, scalars as numbers or exact expressions.
// Private to the library (yaml-cpp is a private dependency): not installed.
#pragma once

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>
#include <vector>

#include "stabilis/model/error.hpp"
#include "stabilis/model/expression.hpp"
#include "stabilis/model/spec.hpp"

namespace stabilis::model {
namespace internal {
struct ParsedSpecText {
  YAML::Node root;
};
}  // namespace internal

namespace yaml {

// The YAML tree of `spec`'s text: the one ReadPlantSpec parsed (so no section is parsed twice),
// or, for a spec put together in code, raw_text parsed now. The tree is shared by every copy of
// the spec, so it is handed out const: yaml-cpp's non-const operator[] inserts into the tree,
// and assigning to a non-const Node rewires it.
const YAML::Node SpecRoot(const PlantSpec& spec);

inline SourcePosition Where(const std::string& file, const YAML::Node& node) {
  const YAML::Mark m = node.Mark();
  if (m.line < 0) return {file, 0, 0};
  return {file, m.line + 1, m.column + 1};
}

// Position of the first character of a scalar's text (after an opening quote).
inline SourcePosition TextStart(const std::string& file, const YAML::Node& node) {
  SourcePosition p = Where(file, node);
  if (node.Tag() == "!" && p.column > 0) ++p.column;  // quoted scalar
  return p;
}

inline std::string KindName(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null: return "nothing";
    case YAML::NodeType::Scalar: return "a scalar";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Map: return "a mapping";
    default: return "an undefined node";
  }
}

// Checks that `node` is a mapping whose keys are distinct scalars drawn from `allowed` (when
// non-empty) and returns the keys in file order. @throws InputError on the first offending key.
std::vector<std::string> CheckedKeys(const std::string& file, const YAML::Node& node,
                                     const std::string& what,
                                     const std::vector<std::string>& allowed);

// A scalar read as a finite double (decimal literal only). @throws InputError otherwise.
double ScalarDouble(const std::string& file, const YAML::Node& node, const std::string& what);

// A scalar read as a boolean: exactly `true` or `false` (not YAML 1.1's yes/no/on/off, which read
// as text in the rest of a spec). @throws InputError otherwise.
bool ScalarBool(const std::string& file, const YAML::Node& node, const std::string& what);

// A scalar parsed as an expression with `lookup`. Numbers stay exact.
GiNaC::ex ScalarExpression(const std::string& file, const YAML::Node& node,
                           const std::string& what, const SymbolLookup& lookup);

}  // namespace yaml
}  // namespace stabilis::model
