#include "stabilis/model/design_hash.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <map>

#include "stabilis/model/internal/yaml_helpers.hpp"
#include "stabilis/model/sha256.hpp"

namespace stabilis::model {
namespace {

// Version of the serialisation below; a change of it changes every design hash.
constexpr const char* kDesignHashHeader = "stabilis design hash 1\n";

void AppendSizedText(const std::string& text, std::string* out) {
  *out += std::to_string(text.size());
  *out += ':';
  *out += text;
}

// One node, length-prefixed: "~" null, "s" tag text scalar, "[" count items "]", "{" count
// key value … "}" (mappings in file order).
void AppendCanonicalNode(const YAML::Node& node, std::string* out) {
  switch (node.Type()) {
    case YAML::NodeType::Scalar:
      *out += 's';
      AppendSizedText(node.Tag(), out);
      AppendSizedText(node.Scalar(), out);
      return;
    case YAML::NodeType::Sequence:
      *out += '[' + std::to_string(node.size()) + ':';
      for (const YAML::Node& item : node) AppendCanonicalNode(item, out);
      *out += ']';
      return;
    case YAML::NodeType::Map:
      *out += '{' + std::to_string(node.size()) + ':';
      for (auto it = node.begin(); it != node.end(); ++it) {
        AppendCanonicalNode(it->first, out);
        AppendCanonicalNode(it->second, out);
      }
      *out += '}';
      return;
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      *out += '~';
      return;
  }
}

std::string HashPrefix12(const std::string& hash) {
  return hash.substr(0, std::min<std::size_t>(12, hash.size()));
}

}  // namespace

const std::vector<std::string>& ExperimentSections() {
  static const std::vector<std::string> sections = {"name",       "title",    "source",   "notes",
                                                    "simulation", "baseline", "scenarios"};
  return sections;
}

std::string SpecDesignHash(const PlantSpec& spec) {
  const YAML::Node root = yaml::SpecRoot(spec);
  std::string canonical = kDesignHashHeader;
  if (!root.IsMap()) {
    AppendCanonicalNode(root, &canonical);
    return Sha256Hex(canonical);
  }
  const std::vector<std::string>& excluded = ExperimentSections();
  std::map<std::string, YAML::Node>
      sections;  // sorted by key: the readers look sections up by name
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string key = it->first.Scalar();
    if (std::find(excluded.begin(), excluded.end(), key) == excluded.end())
      sections.emplace(key, it->second);
  }
  canonical += '{' + std::to_string(sections.size()) + ':';
  for (const auto& [key, value] : sections) {
    AppendSizedText(key, &canonical);
    AppendCanonicalNode(value, &canonical);
  }
  canonical += '}';
  return Sha256Hex(canonical);
}

SpecMatch MatchSpecHashes(const PlantSpec& spec, const std::string& file_sha256,
                          const std::string& design_sha256) {
  SpecMatch m;
  if (!design_sha256.empty()) {
    const std::string own = SpecDesignHash(spec);
    m.field = "spec.design_sha256";
    m.same = design_sha256 == own;
    if (!m.same) {
      m.detail = "design sha256 " + HashPrefix12(design_sha256) + " != the spec's " +
                 HashPrefix12(own) + " (a section a design depends on changed)";
    } else if (file_sha256 == spec.hash) {
      m.detail = "design sha256 " + HashPrefix12(own) + " is the spec's";
    } else {
      m.detail = "design sha256 " + HashPrefix12(own) +
                 " is the spec's (the file differs only in what no design depends on: comments, "
                 "layout, name, "
                 "title, source, notes, simulation, baseline or scenarios)";
    }
    return m;
  }
  m.field = "spec.sha256";
  m.same = file_sha256 == spec.hash;
  m.detail = m.same ? "sha256 " + HashPrefix12(spec.hash) +
                          " is the spec's (the document has no spec.design_sha256: the file's hash "
                          "is compared)"
                    : "sha256 " + HashPrefix12(file_sha256) + " != the spec's " +
                          HashPrefix12(spec.hash) +
                          " (the document has no spec.design_sha256: any edit of the file counts)";
  return m;
}

}  // namespace stabilis::model
