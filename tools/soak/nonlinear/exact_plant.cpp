#include "nonlinear/exact_plant.hpp"

#include <cmath>
#include <cstdint>
#include <stdexcept>

namespace stabilis::soak {

numeric Exact(double x) {
  if (!std::isfinite(x)) throw std::invalid_argument("Exact: not a finite double");
  if (x == 0) return 0;
  int exponent = 0;
  const double fraction =
      std::frexp(x, &exponent);  // x = fraction · 2^exponent, 0.5 ≤ |fraction| < 1
  const auto mantissa = static_cast<std::int64_t>(std::ldexp(fraction, 53));  // exact: 53 bits
  const numeric two(2);
  return numeric(static_cast<long>(mantissa)) * two.power(numeric(exponent - 53));
}

ExactVector Exact(const Eigen::VectorXd& x) {
  ExactVector v;
  for (Eigen::Index i = 0; i < x.size(); ++i) v.push_back(Exact(x(i)));
  return v;
}

ExactMatrix Exact(const Eigen::MatrixXd& M) {
  ExactMatrix E(static_cast<std::size_t>(M.rows()));
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    for (Eigen::Index j = 0; j < M.cols(); ++j)
      E[static_cast<std::size_t>(i)].push_back(Exact(M(i, j)));
  return E;
}

numeric ExactDecimal(const std::string& text) {
  // mantissa digits with an optional point, then an optional exponent: parsed by hand so that
  // no floating-point reading intervenes.
  std::size_t k = 0;
  bool negative = false;
  if (k < text.size() && (text[k] == '-' || text[k] == '+')) negative = text[k++] == '-';
  numeric mantissa = 0;
  int scale = 0;
  bool point = false, digits = false;
  for (; k < text.size(); ++k) {
    const char ch = text[k];
    if (ch >= '0' && ch <= '9') {
      mantissa = mantissa * 10 + (ch - '0');
      digits = true;
      if (point) --scale;
    } else if (ch == '.' && !point) {
      point = true;
    } else {
      break;
    }
  }
  if (!digits) throw std::invalid_argument("ExactDecimal: '" + text + "' is not a decimal");
  if (k < text.size()) {
    if (text[k] != 'e' && text[k] != 'E')
      throw std::invalid_argument("ExactDecimal: '" + text + "' is not a decimal");
    scale += std::stoi(text.substr(k + 1));
  }
  const numeric value = mantissa * numeric(10).power(numeric(scale));
  return negative ? -value : value;
}

PrecisionGuard::PrecisionGuard() : saved_(GiNaC::Digits) { GiNaC::Digits = kDigits; }
PrecisionGuard::~PrecisionGuard() { GiNaC::Digits = saved_; }

int Sign(const numeric& value, const numeric& scale) {
  if (value.is_rational()) return value > 0 ? 1 : value < 0 ? -1 : 0;
  const numeric tolerance =
      numeric(1, 1000000000000000LL) * numeric(1, 1000000000000000LL) * Abs(scale);
  if (value > tolerance) return 1;
  if (value < -tolerance) return -1;
  return 0;
}

ExactVector Times(const ExactMatrix& M, const ExactVector& x) {
  ExactVector y;
  for (const ExactVector& row : M) {
    numeric s = 0;
    for (std::size_t j = 0; j < row.size(); ++j) {
      if (!row[j].is_zero() && !x[j].is_zero()) s += row[j] * x[j];
    }
    y.push_back(s);
  }
  return y;
}

numeric Dot(const ExactVector& a, const ExactVector& b) {
  numeric s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

numeric Abs(const numeric& x) { return x < 0 ? -x : x; }

GiNaC::exmap ParameterBox::At(const ExactVector& values) const {
  GiNaC::exmap at;
  for (std::size_t k = 0; k < symbols.size(); ++k) at[symbols[k]] = values[k];
  return at;
}

std::vector<ExactVector> ParameterBox::Vertices() const {
  std::vector<ExactVector> out;
  for (std::size_t index = 0; index < (std::size_t{1} << size()); ++index) {
    ExactVector v;
    for (std::size_t k = 0; k < size(); ++k) v.push_back((index >> k) & 1 ? upper[k] : lower[k]);
    out.push_back(std::move(v));
  }
  return out;
}

ParameterBox BoxOf(const model::PlantSpec& spec) {
  ParameterBox box;
  for (const std::size_t i : spec.UncertainParameters()) {
    const model::Parameter& p = spec.parameters[i];
    box.symbols.push_back(p.symbol);
    box.names.push_back(p.name);
    box.lower.push_back(GiNaC::ex_to<numeric>(p.range->lower));
    box.upper.push_back(GiNaC::ex_to<numeric>(p.range->upper));
    box.nominal.push_back(GiNaC::ex_to<numeric>(p.value));
  }
  return box;
}

PrecisePlant::PrecisePlant(const model::PlantSpec& spec) {
  Build(spec, spec.ParameterValues(), {});
}

PrecisePlant::PrecisePlant(const model::PlantSpec& spec, const GiNaC::exmap& uncertain) {
  Build(spec, spec.UncertainSubstitution(), uncertain);
}

void PrecisePlant::Build(const model::PlantSpec& spec, const GiNaC::exmap& parameters,
                         const GiNaC::exmap& uncertain) {
  for (const auto& s : spec.states) x_.push_back(s.symbol);
  for (const auto& s : spec.inputs) u_.push_back(s.symbol);
  for (const GiNaC::ex& f : spec.dynamics) {
    // Derived parameters may refer to others: substitute until none is left.
    GiNaC::ex e = f;
    for (std::size_t pass = 0; pass <= spec.parameters.size(); ++pass) e = e.subs(parameters);
    if (!uncertain.empty()) e = e.subs(uncertain);
    f_.push_back(e);
    std::vector<GiNaC::ex> row;
    for (const GiNaC::symbol& s : x_) row.push_back(e.diff(s));
    for (const GiNaC::symbol& s : u_) row.push_back(e.diff(s));
    jacobian_.push_back(std::move(row));
  }
}

numeric PrecisePlant::Value(const GiNaC::ex& e, const GiNaC::exmap& point) const {
  const GiNaC::ex v = e.subs(point);
  if (GiNaC::is_a<numeric>(v) && GiNaC::ex_to<numeric>(v).is_rational())
    return GiNaC::ex_to<numeric>(v);
  PrecisionGuard guard;
  const GiNaC::ex approx = GiNaC::evalf(v);
  if (!GiNaC::is_a<numeric>(approx) || !GiNaC::ex_to<numeric>(approx).is_real()) {
    throw std::runtime_error("PrecisePlant: f does not evaluate to a real number at the point");
  }
  return GiNaC::ex_to<numeric>(approx);
}

ExactVector PrecisePlant::F(const ExactVector& x, const ExactVector& u) const {
  GiNaC::exmap point;
  for (std::size_t k = 0; k < x_.size(); ++k) point[x_[k]] = x[k];
  for (std::size_t j = 0; j < u_.size(); ++j) point[u_[j]] = u[j];
  ExactVector out;
  for (const GiNaC::ex& f : f_) out.push_back(Value(f, point));
  return out;
}

ExactMatrix PrecisePlant::Jacobian(const ExactVector& x, const ExactVector& u,
                                   bool* rational) const {
  GiNaC::exmap point;
  for (std::size_t k = 0; k < x_.size(); ++k) point[x_[k]] = x[k];
  for (std::size_t j = 0; j < u_.size(); ++j) point[u_[j]] = u[j];
  ExactMatrix J;
  *rational = true;
  for (const auto& row : jacobian_) {
    ExactVector values;
    for (const GiNaC::ex& d : row) {
      values.push_back(Value(d, point));
      *rational = *rational && values.back().is_rational();
    }
    J.push_back(std::move(values));
  }
  return J;
}

}  // namespace stabilis::soak
