#include "nonlinear/random_plant.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace stabilis::soak {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// Built with append(): GCC 12 warns falsely (-Wrestrict) on "x" + std::to_string(k).
std::string Indexed(const char* prefix, int index) {
  return std::string(prefix).append(std::to_string(index));
}

std::string VariableName(int var, int n) {
  return var < n ? Indexed("x", var + 1) : Indexed("u", var - n + 1);
}

double FactorValue(const Factor& f, double z) {
  switch (f.kind) {
    case Factor::Kind::kPower:
      return f.power == 1 ? z : f.power == 2 ? z * z : z * z * z;
    case Factor::Kind::kSin:
      return std::sin(z);
    case Factor::Kind::kCos:
      return std::cos(z);
    case Factor::Kind::kTanh:
      return std::tanh(z);
    case Factor::Kind::kAtan:
      return std::atan(z);
  }
  return 0;
}

double FactorDerivative(const Factor& f, double z) {
  switch (f.kind) {
    case Factor::Kind::kPower:
      return f.power == 1 ? 1.0 : f.power == 2 ? 2 * z : 3 * z * z;
    case Factor::Kind::kSin:
      return std::cos(z);
    case Factor::Kind::kCos:
      return -std::sin(z);
    case Factor::Kind::kTanh: {
      const double t = std::tanh(z);
      return 1 - t * t;
    }
    case Factor::Kind::kAtan:
      return 1 / (1 + z * z);
  }
  return 0;
}

// The factor as spec text with the variable written as `var` (a name or a parenthesised value).
std::string FactorText(const Factor& f, const std::string& var) {
  switch (f.kind) {
    case Factor::Kind::kPower:
      return f.power == 1 ? var : std::string(var).append("^").append(std::to_string(f.power));
    case Factor::Kind::kSin:
      return std::string("sin(").append(var).append(")");
    case Factor::Kind::kCos:
      return std::string("cos(").append(var).append(")");
    case Factor::Kind::kTanh:
      return std::string("tanh(").append(var).append(")");
    case Factor::Kind::kAtan:
      return std::string("atan(").append(var).append(")");
  }
  return var;
}

// Whether the factor vanishes at z = 0 (so a term holding it vanishes at a zero coordinate).
bool VanishesAtZero(const Factor& f) { return f.kind != Factor::Kind::kCos; }

double TermValue(const Term& t, const VectorXd& z) {
  double v = t.coefficient.value;
  for (const Factor& f : t.factors) v *= FactorValue(f, z(f.var));
  return v;
}

// Σ_terms written with each variable replaced by `names[var]`; a term with a factor that is 0
// at the operating point is left out when `skip_vanishing`.
std::string RowText(const std::vector<Term>& terms, const std::vector<std::string>& names,
                    const std::vector<bool>& zero, bool skip_vanishing) {
  std::string text;
  for (const Term& t : terms) {
    bool vanishes = false;
    for (const Factor& f : t.factors) vanishes = vanishes || (zero[f.var] && VanishesAtZero(f));
    if (skip_vanishing && vanishes) continue;
    std::string body;
    bool negative = false;
    if (!t.parameter.empty()) {
      body = t.parameter;
    } else {
      negative = t.coefficient.text[0] == '-';
      body = negative ? t.coefficient.text.substr(1) : t.coefficient.text;
    }
    for (const Factor& f : t.factors) body.append("*").append(FactorText(f, names[f.var]));
    if (!text.empty())
      text.append(negative ? " - " : " + ");
    else if (negative)
      text.append("-");
    text.append(body);
  }
  return text;
}

// PBH: σ_min([A − λI, B]) ≥ tol·max(1, ‖[A B]‖₂) at every eigenvalue λ of A.
bool Controllable(const MatrixXd& A, const MatrixXd& B) {
  const Eigen::Index n = A.rows(), m = B.cols();
  MatrixXd AB(n, n + m);
  AB << A, B;
  const double scale = std::max(1.0, Eigen::JacobiSVD<MatrixXd>(AB).singularValues()(0));
  const Eigen::VectorXcd lambda = Eigen::EigenSolver<MatrixXd>(A, false).eigenvalues();
  for (Eigen::Index k = 0; k < n; ++k) {
    Eigen::MatrixXcd M(n, n + m);
    M.leftCols(n) = A.cast<std::complex<double>>() - lambda(k) * Eigen::MatrixXcd::Identity(n, n);
    M.rightCols(m) = B.cast<std::complex<double>>();
    const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXcd>(M).singularValues();
    if (!(s(n - 1) >= 1e-3 * scale)) return false;
  }
  return true;
}

double SpectralAbscissa(const MatrixXd& M) {
  return Eigen::EigenSolver<MatrixXd>(M, false).eigenvalues().real().maxCoeff();
}

// Bass's gains (file comment), rounded to 4 significant digits; nullopt when the rounded loop is
// not clearly stable or the gains are beyond 1e4.
std::optional<std::vector<std::vector<Decimal>>> BassGains(Random& r, const MatrixXd& A,
                                                           const MatrixXd& B, double* psi_max) {
  const Eigen::Index n = A.rows(), m = B.cols();
  const Eigen::VectorXcd lambda = Eigen::EigenSolver<MatrixXd>(A, false).eigenvalues();
  const double alpha = std::max(0.0, -lambda.real().minCoeff()) + r.LogUniform(0.2, 3);
  VectorXd w(m);
  for (Eigen::Index j = 0; j < m; ++j) w(j) = r.LogUniform(0.3, 3);
  const MatrixXd M = A + alpha * MatrixXd::Identity(n, n);
  const MatrixXd Q = 2 * B * w.asDiagonal() * B.transpose();
  // (I ⊗ M + M ⊗ I) vec Z = vec Q (column-major vec).
  MatrixXd L = MatrixXd::Zero(n * n, n * n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index k = 0; k < n; ++k) {
        L(i + j * n, k + j * n) += M(i, k);  // (M Z)_ij = Σ_k M_ik Z_kj
        L(i + j * n, i + k * n) += M(j, k);  // (Z Mᵀ)_ij = Σ_k Z_ik M_jk
      }
  const VectorXd z = L.partialPivLu().solve(Eigen::Map<const VectorXd>(Q.data(), n * n));
  MatrixXd Z = Eigen::Map<const MatrixXd>(z.data(), n, n);
  Z = 0.5 * (Z + Z.transpose()).eval();
  Eigen::LLT<MatrixXd> llt(Z);
  if (llt.info() != Eigen::Success) return std::nullopt;
  const MatrixXd K = w.asDiagonal() * B.transpose() * llt.solve(MatrixXd::Identity(n, n));
  std::vector<std::vector<Decimal>> gains(static_cast<std::size_t>(m));
  MatrixXd K_rounded(m, n);
  for (Eigen::Index j = 0; j < m; ++j) {
    for (Eigen::Index k = 0; k < n; ++k) {
      if (!(std::fabs(K(j, k)) < 1e4)) return std::nullopt;
      gains[static_cast<std::size_t>(j)].push_back(MakeDecimal(K(j, k), 4));
      K_rounded(j, k) = gains[static_cast<std::size_t>(j)].back().value;
    }
  }
  const double abscissa = SpectralAbscissa(A - B * K_rounded);
  if (!(abscissa < -0.3 * alpha)) return std::nullopt;
  *psi_max = -2 * abscissa;
  return gains;
}

// A random stable spectrum of n distinct values: reals and complex pairs.
std::vector<std::pair<Decimal, Decimal>> RandomSpectrum(Random& r, int n, double* psi_max) {
  for (;;) {
    std::vector<std::pair<Decimal, Decimal>> s;
    while (static_cast<int>(s.size()) < n) {
      if (static_cast<int>(s.size()) + 2 <= n && r.Chance(0.35)) {
        const Decimal re = MakeDecimal(-r.LogUniform(0.2, 4), 2),
                      im = MakeDecimal(r.LogUniform(0.1, 3), 2);
        s.push_back({re, im});
        s.push_back({re, MakeDecimal(-im.value, 2)});
      } else {
        s.push_back({MakeDecimal(-r.LogUniform(0.2, 5), 2), MakeDecimal(0, 1)});
      }
    }
    bool distinct = true;
    double scale = 0, min_re = 1e300;
    for (const auto& [re, im] : s) {
      scale = std::max(scale, std::hypot(re.value, im.value));
      min_re = std::min(min_re, -re.value);
    }
    for (std::size_t a = 0; a < s.size(); ++a)
      for (std::size_t b = a + 1; b < s.size(); ++b)
        distinct = distinct && std::hypot(s[a].first.value - s[b].first.value,
                                          s[a].second.value - s[b].second.value) > 0.05 * scale;
    if (!distinct) continue;
    *psi_max = 2 * min_re;
    return s;
  }
}

Factor Power(int var, int p) { return {Factor::Kind::kPower, var, p}; }
Factor Function(Factor::Kind kind, int var) { return {kind, var, 1}; }

// One nonlinear monomial: products, squares, cubes, trigonometric and saturating functions of
// the states, and inputs entering non-affinely or through a state-dependent gain.
std::vector<Factor> NonlinearFactors(Random& r, int n, int m) {
  const int a = r.Int(0, n - 1), b = r.Int(0, n - 1), j = n + r.Int(0, m - 1);
  switch (r.Int(0, 12)) {
    case 0:
      return {Power(a, 1), Power(b, 1)};
    case 1:
      return {Power(a, 2)};
    case 2:
      return {Power(a, 3)};
    case 3:
      return {Power(a, 1), Power(j, 1)};
    case 4:
      return {Function(Factor::Kind::kSin, a)};
    case 5:
      return {Function(Factor::Kind::kCos, a)};
    case 6:
      return {Function(Factor::Kind::kSin, a), Power(j, 1)};
    case 7:
      return {Power(a, 1), Function(Factor::Kind::kCos, b)};
    case 8:
      return {Function(Factor::Kind::kTanh, a)};
    case 9:
      return {Function(Factor::Kind::kAtan, a)};
    case 10:
      return {Power(a, 2), Power(b, 1)};
    case 11:
      return r.Chance(0.5) ? std::vector<Factor>{Power(j, 2)}
                           : std::vector<Factor>{Function(Factor::Kind::kTanh, j)};
    default:
      return {Function(Factor::Kind::kSin, a), Function(Factor::Kind::kCos, b)};
  }
}

std::string Join(const std::vector<std::string>& items) {
  std::string s = "[";
  for (std::size_t k = 0; k < items.size(); ++k) s += (k ? ", " : "") + items[k];
  return s + "]";
}

Decimal SmallBound(Random& r) { return MakeDecimal(r.LogUniform(1e-6, 1e-3), 2); }

}  // namespace

double Random::LogUniform(double a, double b) {
  return std::exp(Uniform(std::log(a), std::log(b)));
}

Decimal MakeDecimal(double value, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, value);
  Decimal d{buffer, 0};
  if (d.text == "-0") d.text = "0";
  d.value = std::strtod(d.text.c_str(), nullptr);
  return d;
}

bool Uncertainty::any() const {
  bool some = input_norm.value > 0 || state_norm.value > 0;
  for (const Decimal& d : input) some = some || d.value > 0;
  for (const Decimal& d : state) some = some || d.value > 0;
  return some;
}

Eigen::VectorXd RandomPlant::F(const Eigen::VectorXd& z) const {
  VectorXd f(n);
  for (int i = 0; i < n; ++i) {
    double s = offset[static_cast<std::size_t>(i)];
    for (const Term& t : terms[static_cast<std::size_t>(i)]) s += TermValue(t, z);
    f(i) = s;
  }
  return f;
}

Eigen::MatrixXd RandomPlant::Jacobian(const Eigen::VectorXd& z) const {
  MatrixXd J = MatrixXd::Zero(n, n + m);
  for (int i = 0; i < n; ++i) {
    for (const Term& t : terms[static_cast<std::size_t>(i)]) {
      for (std::size_t a = 0; a < t.factors.size(); ++a) {
        double d = t.coefficient.value * FactorDerivative(t.factors[a], z(t.factors[a].var));
        for (std::size_t b = 0; b < t.factors.size(); ++b) {
          if (b != a) d *= FactorValue(t.factors[b], z(t.factors[b].var));
        }
        J(i, t.factors[a].var) += d;
      }
    }
  }
  return J;
}

double ParameterInterval::Lower() const {
  return tolerance ? value.value - std::fabs(value.value) * percent.value / 100 : lower.value;
}

double ParameterInterval::Upper() const {
  return tolerance ? value.value + std::fabs(value.value) * percent.value / 100 : upper.value;
}

std::string ParameterInterval::Yaml() const {
  return tolerance ? "tolerance: " + percent.text + "%"
                   : "range: [" + lower.text + ", " + upper.text + "]";
}

std::vector<std::string> RandomPlant::ParameterNames() const {
  std::vector<std::string> names;
  for (const auto& row : terms)
    for (const Term& t : row)
      if (!t.parameter.empty()) names.push_back(t.parameter);
  return names;
}

RandomPlant RandomPlant::AtParameters(
    const std::vector<std::pair<std::string, double>>& values) const {
  RandomPlant out = *this;
  VectorXd z_star(n + m);
  for (int k = 0; k < n + m; ++k)
    z_star(k) = (k < n ? x_star[static_cast<std::size_t>(k)]
                       : u_star[static_cast<std::size_t>(k - n)])
                    .value;
  for (int i = 0; i < n; ++i) {
    auto& row = out.terms[static_cast<std::size_t>(i)];
    for (Term& t : row) {
      for (const auto& [name, value] : values)
        if (t.parameter == name) t.coefficient.value = value;
    }
    // o_i = r_i − Σ terms at z*: a row without an offset has r_i = 0 and only terms that vanish
    // at z* (exactly 0 in doubles too), so it keeps 0.
    double offset = residual[static_cast<std::size_t>(i)].value;
    for (const Term& t : row) offset -= TermValue(t, z_star);
    out.offset[static_cast<std::size_t>(i)] = offset;
  }
  return out;
}

std::string SpecWithRanges(const RandomPlant& plant, const std::vector<ParameterInterval>& ranges) {
  std::istringstream in(plant.yaml);
  std::ostringstream out;
  std::string line;
  bool in_parameters = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] != ' ') in_parameters = line == "parameters:";
    if (in_parameters) {
      for (const auto& row : plant.terms) {
        for (const Term& t : row) {
          if (t.parameter.empty() || line.rfind("  " + t.parameter + ":", 0) != 0) continue;
          line = "  " + t.parameter + ": " + t.coefficient.text;
          for (const ParameterInterval& r : ranges) {
            if (r.parameter == t.parameter)
              line = "  " + t.parameter + ": {value: " + t.coefficient.text + ", " + r.Yaml() + "}";
          }
        }
      }
    }
    out << line << "\n";
  }
  return out.str();
}

void AddParameterRanges(RandomPlant* plant, Random& r, double share) {
  std::vector<std::string> names = plant->ParameterNames();
  if (names.empty() || !r.Chance(share)) return;
  std::shuffle(names.begin(), names.end(), r.engine());
  const int count = std::min(static_cast<int>(names.size()), r.Int(1, 3));
  for (int k = 0; k < count; ++k) {
    ParameterInterval interval;
    interval.parameter = names[static_cast<std::size_t>(k)];
    for (const auto& row : plant->terms)
      for (const Term& t : row)
        if (t.parameter == interval.parameter) interval.value = t.coefficient;
    const double v = interval.value.value;
    interval.tolerance = r.Chance(0.5);
    if (interval.tolerance) {
      interval.percent = MakeDecimal(r.LogUniform(1, 20), 2);
    } else {
      // Asymmetric: each end 1–20 % of |v| away, 4 digits (rounding moves an end by < 0.05 % of
      // itself, so the value stays strictly inside).
      interval.lower = MakeDecimal(v - std::fabs(v) * r.LogUniform(0.01, 0.2), 4);
      interval.upper = MakeDecimal(v + std::fabs(v) * r.LogUniform(0.01, 0.2), 4);
    }
    plant->ranges.push_back(interval);
  }
  plant->yaml = SpecWithRanges(*plant, plant->ranges);
  std::string what = ", ranges";
  for (const ParameterInterval& i : plant->ranges)
    what += " " + i.parameter + " " + i.Yaml();
  plant->description += what;
}

RandomPlant MakeRandomPlant(Random& r, const PlantOptions& options, long index) {
  for (;;) {
    RandomPlant p;
    const int small = std::min(5, options.max_n);
    p.n = options.max_n <= 5 || r.Chance(0.8) ? r.Int(1, small) : r.Int(6, options.max_n);
    p.m = r.Int(1, std::min(p.n, options.max_m));
    const int n = p.n, m = p.m;
    std::vector<bool> zero(static_cast<std::size_t>(n + m));
    VectorXd z_star(n + m);
    for (int k = 0; k < n + m; ++k) {
      const Decimal d =
          r.Chance(0.4) ? MakeDecimal(0, 1) : MakeDecimal(r.Uniform(-2, 2), r.Int(1, 3));
      (k < n ? p.x_star : p.u_star).push_back(d);
      zero[static_cast<std::size_t>(k)] = d.value == 0;
      z_star(k) = d.value;
    }
    // Terms: the linear part (A and B entries), then nonlinear monomials.
    const double nonlinear_scale = r.LogUniform(0.02, 1.0);
    int parameters = 0, nonlinear = 0;
    p.terms.resize(static_cast<std::size_t>(n));
    auto add = [&](int i, double coefficient, std::vector<Factor> factors) {
      Term t;
      t.coefficient = MakeDecimal(coefficient, r.Int(1, 3));
      if (t.coefficient.value == 0) return;
      if (r.Chance(0.3)) t.parameter = Indexed("p", ++parameters);
      t.factors = std::move(factors);
      p.terms[static_cast<std::size_t>(i)].push_back(std::move(t));
    };
    for (int i = 0; i < n; ++i) {
      for (int k = 0; k < n; ++k) {
        if (r.Chance(i == k ? 0.7 : 0.45)) add(i, r.Uniform(-2, 2), {Power(k, 1)});
      }
    }
    for (int j = 0; j < m; ++j) {
      const int forced = r.Int(0, n - 1);
      for (int i = 0; i < n; ++i) {
        if (i == forced || r.Chance(0.35))
          add(i, r.Uniform(-2, 2) + (i == forced ? 0.5 : 0.0), {Power(n + j, 1)});
      }
    }
    for (int i = 0; i < n; ++i) {
      const int count = r.Int(0, 3);
      for (int t = 0; t < count; ++t, ++nonlinear)
        add(i, nonlinear_scale * r.Uniform(-1, 1), NonlinearFactors(r, n, m));
    }
    if (nonlinear == 0) add(r.Int(0, n - 1), nonlinear_scale, NonlinearFactors(r, n, m));
    // Offsets: cancel the terms at (x*, u*), plus the residual of a non-equilibrium.
    p.equilibrium = r.Chance(0.85);
    p.residual.assign(static_cast<std::size_t>(n), MakeDecimal(0, 1));
    if (!p.equilibrium) {
      const int forced = r.Int(0, n - 1);
      for (int i = 0; i < n; ++i) {
        if (i == forced || r.Chance(0.3)) {
          p.residual[static_cast<std::size_t>(i)] =
              MakeDecimal((r.Chance(0.5) ? -1 : 1) * r.LogUniform(1e-5, 1e-2), 2);
        }
      }
    }
    std::vector<std::string> at_point(static_cast<std::size_t>(n + m)),
        names(static_cast<std::size_t>(n + m));
    for (int k = 0; k < n + m; ++k) {
      at_point[static_cast<std::size_t>(k)] = "(" +
                                              (k < n ? p.x_star[static_cast<std::size_t>(k)]
                                                     : p.u_star[static_cast<std::size_t>(k - n)])
                                                  .text +
                                              ")";
      names[static_cast<std::size_t>(k)] = VariableName(k, n);
    }
    std::vector<std::string> offset_text(static_cast<std::size_t>(n));
    p.offset.assign(static_cast<std::size_t>(n), 0.0);
    for (int i = 0; i < n; ++i) {
      const std::string cancel =
          RowText(p.terms[static_cast<std::size_t>(i)], at_point, zero, true);
      const Decimal& res = p.residual[static_cast<std::size_t>(i)];
      std::string text = cancel.empty() ? "" : "-(" + cancel + ")";
      if (res.value != 0)
        text += text.empty() ? res.text
                             : (res.value < 0 ? " - " + res.text.substr(1) : " + " + res.text);
      offset_text[static_cast<std::size_t>(i)] = text;
      double value = res.value;
      for (const Term& t : p.terms[static_cast<std::size_t>(i)]) value -= TermValue(t, z_star);
      p.offset[static_cast<std::size_t>(i)] = text.empty() ? 0.0 : value;
    }
    const MatrixXd J = p.Jacobian(z_star);
    const MatrixXd A = J.leftCols(n), B = J.rightCols(m);
    if (!Controllable(A, B)) continue;
    // Controller.
    p.by_eigenvalues = r.Chance(0.6);
    if (p.by_eigenvalues) {
      p.eigenvalues = RandomSpectrum(r, n, &p.psi_max_estimate);
    } else {
      auto gains = BassGains(r, A, B, &p.psi_max_estimate);
      if (!gains) continue;
      p.gains = std::move(*gains);
    }
    // ψ below ψ_max mostly, the default ψ_max/2 often, and a few beyond ψ_max (no certificate
    // exists: the design must say so and the verifier must read what it writes).
    const double psi_draw = r.Uniform(0, 1);
    if (psi_draw < 0.03)
      p.psi = MakeDecimal(r.Uniform(1.02, 1.5) * p.psi_max_estimate, 3);
    else if (psi_draw < 0.73)
      p.psi = MakeDecimal(r.Uniform(0.03, 0.97) * p.psi_max_estimate, 3);
    // Disturbances.
    Uncertainty& u = p.uncertainty;
    if (r.Chance(0.75)) {
      const bool input = r.Chance(0.6), state = !input || r.Chance(0.6);
      if (input) {
        u.input_per_channel = r.Chance(0.5);
        if (u.input_per_channel) {
          for (int j = 0; j < m; ++j)
            u.input.push_back(r.Chance(0.7) ? SmallBound(r) : MakeDecimal(0, 1));
        } else {
          u.input_norm = SmallBound(r);
        }
      }
      if (state) {
        u.state_per_channel = r.Chance(0.5);
        if (u.state_per_channel) {
          for (int i = 0; i < n; ++i)
            u.state.push_back(r.Chance(0.7) ? SmallBound(r) : MakeDecimal(0, 1));
        } else {
          u.state_norm = SmallBound(r);
        }
      }
    }
    // Input bounds around u*.
    p.input_bounds.assign(static_cast<std::size_t>(m), std::nullopt);
    const bool bounded = r.Chance(0.3);
    for (int j = 0; bounded && j < m; ++j) {
      if (!r.Chance(0.7)) continue;
      const double us = p.u_star[static_cast<std::size_t>(j)].value;
      const Decimal lo = MakeDecimal(us - r.LogUniform(0.2, 20), 3),
                    hi = MakeDecimal(us + r.LogUniform(0.2, 20), 3);
      if (lo.value < us && us < hi.value)
        p.input_bounds[static_cast<std::size_t>(j)] = std::make_pair(lo, hi);
    }

    // The spec.
    std::ostringstream y;
    y << "stabilis: 1\nname: soak_" << index
      << "\ntitle: random nonlinear plant of the design soak\n";
    std::ostringstream params;
    for (int i = 0; i < n; ++i)
      for (const Term& t : p.terms[static_cast<std::size_t>(i)])
        if (!t.parameter.empty())
          params << "  " << t.parameter << ": " << t.coefficient.text << "\n";
    for (int i = 0; i < n; ++i) {
      // The offset names the coefficients' parameters (a derived parameter).
      if (!offset_text[static_cast<std::size_t>(i)].empty()) {
        params << "  o" << i + 1 << ": \"" << offset_text[static_cast<std::size_t>(i)] << "\"\n";
      }
    }
    if (!params.str().empty()) y << "parameters:\n" << params.str();
    std::vector<std::string> state_names;
    for (int i = 0; i < n; ++i) state_names.push_back(VariableName(i, n));
    y << "states: " << Join(state_names) << "\ninputs:\n";
    for (int j = 0; j < m; ++j) {
      const auto& b = p.input_bounds[static_cast<std::size_t>(j)];
      if (b)
        y << "  - {name: u" << j + 1 << ", bounds: [" << b->first.text << ", " << b->second.text
          << "]}\n";
      else
        y << "  - u" << j + 1 << "\n";
    }
    y << "dynamics:\n";
    for (int i = 0; i < n; ++i) {
      std::string row = RowText(p.terms[static_cast<std::size_t>(i)], names, zero, false);
      if (!offset_text[static_cast<std::size_t>(i)].empty())
        row += (row.empty() ? "o" : " + o") + std::to_string(i + 1);
      y << "  x" << i + 1 << ": \"" << (row.empty() ? "0" : row) << "\"\n";
    }
    std::vector<std::string> xs, us;
    for (const Decimal& d : p.x_star) xs.push_back(d.text);
    for (const Decimal& d : p.u_star) us.push_back(d.text);
    y << "operating_point:\n  states: " << Join(xs) << "\n  inputs: " << Join(us) << "\n";
    if (u.any()) {
      y << "uncertainty:\n";
      auto bound = [&](const char* key, bool per_channel, const Decimal& norm,
                       const std::vector<Decimal>& channels) {
        if (per_channel) {
          std::vector<std::string> items;
          for (const Decimal& d : channels) items.push_back(d.text);
          y << "  " << key << ": " << Join(items) << "\n";
        } else if (norm.value > 0) {
          y << "  " << key << ": " << norm.text << "\n";
        }
      };
      bound("input", u.input_per_channel, u.input_norm, u.input);
      bound("state", u.state_per_channel, u.state_norm, u.state);
    }
    // A sampled controller in 30 % of the plants (drawn last, so the other draws of a round are
    // those of the soak before issue 22): Ts from 0.004 to 0.4 of the slowest closed-loop time
    // constant, beyond the held loop's limit now and then (an honest no_solution).
    if (r.Chance(0.3) && p.psi_max_estimate > 0) {
      p.sample_period = MakeDecimal(r.Uniform(0.004, 0.4) * 2 / p.psi_max_estimate, 3);
    }
    y << "controller:\n  structure: full\n";
    if (p.sample_period) y << "  sample_period: " << p.sample_period->text << "\n";
    if (p.by_eigenvalues) {
      std::vector<std::string> items;
      for (const auto& [re, im] : p.eigenvalues)
        items.push_back(im.value == 0 ? re.text : "[" + re.text + ", " + im.text + "]");
      y << "  eigenvalues: " << Join(items) << "\n";
    } else {
      std::vector<std::string> rows;
      for (const auto& row : p.gains) {
        std::vector<std::string> items;
        for (const Decimal& d : row) items.push_back(d.text);
        rows.push_back(Join(items));
      }
      y << "  gains: " << Join(rows) << "\n";
    }
    if (p.psi) y << "certificate:\n  psi: " << p.psi->text << "\n";
    p.yaml = y.str();

    std::ostringstream what;
    what << "n=" << n << " m=" << m << (p.equilibrium ? " equilibrium" : " non-equilibrium")
         << " nonlinear terms " << nonlinear << " (scale " << MakeDecimal(nonlinear_scale, 2).text
         << "), " << (p.by_eigenvalues ? "eigenvalues" : "Bass gains") << ", psi "
         << (p.psi ? p.psi->text : std::string("default")) << " of psi_max ~"
         << MakeDecimal(p.psi_max_estimate, 3).text << (u.any() ? ", disturbed" : "")
         << (bounded ? ", input bounds" : "")
         << (p.sample_period ? ", sampled at Ts " + p.sample_period->text : std::string());
    p.description = what.str();
    return p;
  }
}

}  // namespace stabilis::soak
