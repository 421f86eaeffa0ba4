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
  LoopUnderTest loop;
  const ParameterMap parameters = ParametersOf(spec);
  loop.f = ExpressionTree::Compile(spec.dynamics, VariablesOf(spec), parameters);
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

  // Robust mode: the uncertain parameters become variables after x and u. The compiler looks a
  // symbol up among the variables before the parameter map, and every other parameter keeps its
  // definition (a derived one over the others' symbols), so a derived parameter that uses an
  // uncertain one compiles to an expression of that variable.
  const std::vector<size_t> uncertain = spec.UncertainParameters();
  if (!uncertain.empty()) {
    std::vector<GiNaC::symbol> variables = VariablesOf(spec);
    ParameterMap others = parameters;
    for (size_t i : uncertain) {
      const model::Parameter& p = spec.parameters[i];
      variables.push_back(p.symbol);
      others.erase(p.symbol);
      Real lower = ConstantValue(p.range->lower, parameters), upper = ConstantValue(p.range->upper, parameters);
      loop.parameter_box.push_back(Ball::Union(lower.ball(), upper.ball()));
      loop.parameter_lower.push_back(std::move(lower));
      loop.parameter_upper.push_back(std::move(upper));
      loop.parameter_names.push_back(p.name);
    }
    loop.f_uncertain = ExpressionTree::Compile(spec.dynamics, variables, others);
  }
  return loop;
}

RemainderProver MakeRemainderProver(const LoopUnderTest& loop, const Eigen::MatrixXd& K, const Eigen::MatrixXd& R,
                                    double r_lo) {
  if (!loop.robust()) return RemainderProver(loop.f, loop.z_star, K, loop.A_C_used, R, r_lo, loop.disturbances);
  // Over P the linear part is A_C(p) itself (no stored matrix stands in for it): the witnesses at
  // the nominal p use the verifier's A_C(p0), exact or a ball.
  return RemainderProver(loop.f, loop.z_star, K, loop.A_C_exact, R, r_lo, loop.disturbances,
                         ParameterBox{&loop.f_uncertain, loop.parameter_box,
                                      loop.moving() ? loop.ZCentre(K) : std::vector<Ball>{}});
}

std::vector<Taylor2<Ball>> JetsInEveryComponent(const ExpressionTree& f, const std::vector<Ball>& values) {
  const std::size_t d = values.size(), packed = d * (d + 1) / 2;
  const Ball zero(0.0);
  std::vector<Taylor2<Ball>> z;
  for (std::size_t a = 0; a < d; ++a) {
    Taylor2<Ball> t{values[a], std::vector<Ball>(d, zero), std::vector<Ball>(packed, zero)};
    t.grad[a] = Ball(1.0);
    z.push_back(std::move(t));
  }
  return f.Evaluate(z, Taylor2<Ball>{zero, std::vector<Ball>(d, zero), std::vector<Ball>(packed, zero)});
}

std::vector<Ball> LoopUnderTest::ZCentre(const Eigen::MatrixXd& K) const {
  std::vector<Ball> z;
  for (const Real& v : z_star) z.push_back(v.ball());
  const std::size_t n = equilibrium_shift.size();
  for (std::size_t k = 0; k < n; ++k) {
    z[k] += equilibrium_shift[k];
    for (Eigen::Index j = 0; j < K.rows(); ++j) {
      const double gain = K(j, static_cast<Eigen::Index>(k));
      if (gain != 0) z[n + static_cast<std::size_t>(j)] -= Ball(gain) * equilibrium_shift[k];
    }
  }
  return z;
}

}  // namespace stabilis::certify::verify::internal
