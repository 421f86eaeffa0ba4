#include "stabilis/certify/verify_internal/design_checks.hpp"

#include <cmath>
#include <sstream>

namespace stabilis::certify::verify::internal {

std::string Digits17(double x) {
  std::ostringstream text;
  text.precision(17);
  text << x;
  return text.str();
}

std::string Digits6(double x) {
  std::ostringstream text;
  text.precision(6);
  text << x;
  return text.str();
}

ParameterMap ParametersOf(const model::PlantSpec& spec) {
  ParameterMap parameters;
  for (const model::Parameter& p : spec.parameters) parameters[p.symbol] = p.definition;
  return parameters;
}

std::vector<GiNaC::symbol> VariablesOf(const model::PlantSpec& spec) {
  std::vector<GiNaC::symbol> v;
  for (const auto& s : spec.states) v.push_back(s.symbol);
  for (const auto& s : spec.inputs) v.push_back(s.symbol);
  return v;
}

Real ConstantValue(const GiNaC::ex& e, const ParameterMap& parameters) {
  const ExpressionTree tree = ExpressionTree::Compile({e}, {}, parameters);
  return tree.Evaluate<Real>({}, Real(Rational()))[0];
}

LoopUnderTest MakeLoop(const model::PlantSpec& spec, const Eigen::VectorXd& x_star, const Eigen::VectorXd& u_star,
                       const Eigen::MatrixXd& K, const Eigen::MatrixXd& A_C_stored) {
  const int n = spec.n(), m = spec.m();
  LoopUnderTest loop{ExpressionTree::Compile(spec.dynamics, VariablesOf(spec), ParametersOf(spec)), {}, {}, {}, false,
                     {}, {}};
  for (int k = 0; k < n; ++k) loop.z_star.emplace_back(Q(x_star(k)));
  for (int j = 0; j < m; ++j) loop.z_star.emplace_back(Q(u_star(j)));
  loop.lin = internal::LinearizeAt(loop.f, loop.z_star);
  loop.exact = true;
  for (int i = 0; i < n; ++i) {
    std::vector<Real> row;
    for (int k = 0; k < n; ++k) {
      Real value = loop.lin.J[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)];
      for (int j = 0; j < m; ++j) {
        if (K(j, k) != 0) value = value - loop.lin.J[static_cast<std::size_t>(i)][static_cast<std::size_t>(n + j)] * Real(Q(K(j, k)));
      }
      loop.exact = loop.exact && value.IsExact();
      row.push_back(std::move(value));
    }
    loop.A_C_exact.push_back(std::move(row));
  }
  if (loop.exact) {
    loop.A_C_used = loop.A_C_exact;
  } else {
    for (int i = 0; i < n; ++i) {
      std::vector<Real> row;
      for (int k = 0; k < n; ++k) row.emplace_back(Q(A_C_stored(i, k)));
      loop.A_C_used.push_back(std::move(row));
    }
  }
  const model::UncertaintySpec& u = spec.uncertainty;
  loop.disturbances = {u.input_norm, u.state_norm, u.input_components, u.state_components};
  return loop;
}

}  // namespace stabilis::certify::verify::internal
