#include "stabilis/homotopy/internal/section_reader.hpp"

#include <cmath>
#include <limits>

#include "stabilis/model/plant_model.hpp"
#include "stabilis/model/internal/yaml_helpers.hpp"

namespace stabilis::homotopy::internal {

using model::yaml::Where;

GiNaC::ex SectionReader::Expression(const YAML::Node& node, const std::string& what,
                                    const ExtraSymbols& extra) const {
  const model::SymbolLookup lookup = [this, &extra](const std::string& name,
                                                    const SourcePosition&) -> std::optional<GiNaC::ex> {
    for (const auto& p : spec_.parameters) {
      if (p.name == name) return p.value;
    }
    if (extra) return extra(name);
    return std::nullopt;
  };
  return model::yaml::ScalarExpression(file_, node, what, lookup);
}

double SectionReader::Value(const YAML::Node& node, const std::string& what) const {
  const GiNaC::ex e = Expression(node, what);
  double value = std::numeric_limits<double>::quiet_NaN();
  try {
    value = model::ToDouble(e);
  } catch (const std::exception&) {
    // reported below
  }
  if (!std::isfinite(value)) {
    throw InputError(Where(file_, node), what + " must be a finite real number");
  }
  return value;
}

Eigen::VectorXd SectionReader::List(const YAML::Node& node, int size, const std::string& what,
                                    bool scalar_ok) const {
  if (scalar_ok && node.IsScalar()) return Eigen::VectorXd::Constant(size, Value(node, what));
  if (!node.IsSequence() || static_cast<int>(node.size()) != size) {
    throw InputError(Where(file_, node), what + " must be a list of " + std::to_string(size) +
                                             (scalar_ok ? " numbers or one number" : " numbers") +
                                             ", found " + model::yaml::KindName(node));
  }
  Eigen::VectorXd v(size);
  for (int i = 0; i < size; ++i) v(i) = Value(node[i], "an entry of " + what);
  return v;
}

Eigen::VectorXd SectionReader::State(const YAML::Node& node, const std::string& what) const {
  const int n = spec_.n();
  if (!node.IsMap()) return List(node, n, what, false);
  model::yaml::CheckedKeys(file_, node, what, {});
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  for (auto it = node.begin(); it != node.end(); ++it) {
    int i = 0;
    while (i < n && spec_.states[static_cast<size_t>(i)].name != it->first.Scalar()) ++i;
    if (i == n) {
      throw InputError(Where(file_, it->first),
                       what + " gives '" + it->first.Scalar() + "', which is not a declared state");
    }
    x(i) = Value(it->second, what + " '" + it->first.Scalar() + "'");
  }
  return x;
}

bool IsHurwitz(const std::vector<double>& c) {
  const int r = static_cast<int>(c.size());
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(r, r);
  for (int k = 0; k + 1 < r; ++k) companion(k, k + 1) = 1;
  for (int k = 0; k < r; ++k) companion(r - 1, k) = -c[static_cast<size_t>(k)];
  return companion.eigenvalues().real().maxCoeff() < 0;
}

}  // namespace stabilis::homotopy::internal
