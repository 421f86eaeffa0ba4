// Reading values of the homotopy spec's sections (`homotopy`, `scenarios`): numbers that may be
// expressions of parameters, lists, and states given as a list or a mapping, each checked with
// the position of the offending entry. Private to lib/stabilis/homotopy.
#pragma once

#include <yaml-cpp/yaml.h>

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "stabilis/linalg/dense.hpp"
#include "stabilis/model/error.hpp"
#include "stabilis/model/spec.hpp"

namespace stabilis::homotopy::internal {

class SectionReader {
 public:
  explicit SectionReader(const model::PlantSpec& spec) : spec_(spec), file_(spec.file) {}

  // Symbols an expression may use besides the parameters (which are replaced by their exact
  // values): name -> expression, nullopt for an unknown name.
  using ExtraSymbols = std::function<std::optional<GiNaC::ex>(const std::string& name)>;

  // A scalar expression of parameters (and of `extra`), exact.
  GiNaC::ex Expression(const YAML::Node& node, const std::string& what, const ExtraSymbols& extra = {}) const;

  // A scalar expression of parameters, as a finite double.
  double Value(const YAML::Node& node, const std::string& what) const;

  // A list of `size` values, or (when `scalar_ok`) one value for all.
  Eigen::VectorXd List(const YAML::Node& node, int size, const std::string& what, bool scalar_ok) const;

  // A plant state: a list in state order, or a mapping state -> value (missing ones 0).
  Eigen::VectorXd State(const YAML::Node& node, const std::string& what) const;

  const std::string& file() const { return file_; }

 private:
  const model::PlantSpec& spec_;
  const std::string& file_;
};

// True when s^r + c_{r−1} s^{r−1} + … + c_0 has all roots in the open left half-plane.
bool IsHurwitz(const std::vector<double>& c);

}  // namespace stabilis::homotopy::internal
