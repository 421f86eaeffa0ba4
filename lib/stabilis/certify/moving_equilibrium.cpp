#include "stabilis/certify/moving_equilibrium.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "stabilis/certify/interval_eval.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::certify {
namespace {

constexpr int kInflations = 12;  // widenings of X before the test is given up
constexpr int kTightenings = 8;  // X ← K(X) ∩ X rounds once it holds

}  // namespace

// F and ∂f/∂z of the robust model over (x, u, p), compiled once per loop.
struct LoopEquilibrium::Programs {
  ExpressionProgram f, jacobian;
  int n = 0, m = 0;

  explicit Programs(const ClosedLoopModel& model) {
    n = static_cast<int>(model.x.size());
    m = static_cast<int>(model.u.size());
    std::vector<GiNaC::symbol> z = model.x;
    z.insert(z.end(), model.u.begin(), model.u.end());
    std::vector<GiNaC::symbol> zp = z;
    zp.insert(zp.end(), model.parameters.symbols.begin(), model.parameters.symbols.end());
    std::vector<GiNaC::ex> derivatives;
    for (const GiNaC::ex& fi : model.f_uncertain)
      for (const GiNaC::symbol& s : z) derivatives.push_back(fi.diff(s));
    f = ExpressionProgram::Compile(model.f_uncertain, zp);
    jacobian = ExpressionProgram::Compile(derivatives, zp);
  }
};

namespace {
using LoopPrograms = LoopEquilibrium::Programs;

// (x, u* − K(x − x*), p) for a box or point x and a parameter box or point.
template <typename T>
std::vector<T> LoopInputs(const ClosedLoopModel& model, const std::vector<T>& x, const std::vector<T>& p) {
  const int n = static_cast<int>(x.size()), m = static_cast<int>(model.u.size());
  std::vector<T> in = x;
  for (int j = 0; j < m; ++j) {
    T u = T(model.u_star(j));
    for (int k = 0; k < n; ++k) {
      if (model.K(j, k) != 0) u = u - T(model.K(j, k)) * (x[static_cast<std::size_t>(k)] - T(model.x_star(k)));
    }
    in.push_back(u);
  }
  in.insert(in.end(), p.begin(), p.end());
  return in;
}

// ∂F/∂x = ∂f/∂x − ∂f/∂u·K from the row-major n × (n + m) values of ∂f/∂z.
template <typename T>
std::vector<T> LoopJacobian(const ClosedLoopModel& model, const std::vector<T>& j, int n, int m) {
  std::vector<T> out(static_cast<std::size_t>(n * n), T(0.0));
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < n; ++k) {
      T v = j[static_cast<std::size_t>(i * (n + m) + k)];
      for (int q = 0; q < m; ++q) {
        if (model.K(q, k) != 0) v = v - j[static_cast<std::size_t>(i * (n + m) + n + q)] * T(model.K(q, k));
      }
      out[static_cast<std::size_t>(i * n + k)] = v;
    }
  }
  return out;
}

Eigen::VectorXd NewtonAt(const ClosedLoopModel& model, const LoopPrograms& programs, const Eigen::VectorXd& p,
                         bool* converged) {
  const int n = programs.n, m = programs.m;
  std::vector<double> pp(p.data(), p.data() + p.size());
  Eigen::VectorXd x = model.x_star;
  bool ok = false;
  for (int step = 0; step < 50; ++step) {
    const std::vector<double> in = LoopInputs(model, std::vector<double>(x.data(), x.data() + n), pp);
    std::vector<double> f(static_cast<std::size_t>(n)), j(static_cast<std::size_t>(n * (n + m)));
    programs.f.Evaluate(std::span<const double>(in), std::span<double>(f));
    programs.jacobian.Evaluate(std::span<const double>(in), std::span<double>(j));
    const std::vector<double> jf = LoopJacobian(model, j, n, m);
    const Eigen::VectorXd F = Eigen::Map<const Eigen::VectorXd>(f.data(), n);
    const Eigen::MatrixXd J = Eigen::Map<const Eigen::Matrix<double, -1, -1, Eigen::RowMajor>>(jf.data(), n, n);
    if (!F.allFinite() || !J.allFinite()) break;
    const double scale = 1.0 + J.cwiseAbs().rowwise().sum().maxCoeff() * (1.0 + x.cwiseAbs().maxCoeff());
    if (F.norm() <= 64 * std::numeric_limits<double>::epsilon() * scale) {
      ok = true;
      break;
    }
    const Eigen::VectorXd dx = J.partialPivLu().solve(F);
    if (!dx.allFinite()) break;
    x -= dx;
  }
  if (converged) *converged = ok;
  return x;
}

double UpperTwoNorm(const std::vector<Interval>& v) {
  Interval sum(0.0);
  for (const Interval& x : v) sum = sum + boost::numeric::square(Interval(Magnitude(x)));
  return boost::numeric::sqrt(sum).upper();
}

}  // namespace

LoopEquilibrium::LoopEquilibrium(const ClosedLoopModel& model) : model_(model) {
  if (!model.robust()) throw PreconditionError("LoopEquilibrium: a robust model is needed");
  programs_ = std::make_shared<const Programs>(model);
}

EquilibriumEnclosure EncloseEquilibrium(const ClosedLoopModel& model, const ParameterBox& box) {
  return LoopEquilibrium(model).Enclose(box);
}

std::optional<ClosedLoopModel> MovingFormOf(const ClosedLoopModel& loop) {
  if (!loop.robust() || loop.moving_equilibrium || !(LoopEquilibrium(loop).Offset(loop.parameters) > 0)) {
    return std::nullopt;
  }
  ClosedLoopModel moving = loop;
  moving.moving_equilibrium = true;
  return moving;
}

Eigen::VectorXd LoopEquilibrium::At(const Eigen::VectorXd& p, bool* converged) const {
  if (p.size() != model_.parameters.size()) throw PreconditionError("LoopEquilibrium::At: a point of the wrong size");
  return NewtonAt(model_, *programs_, p, converged);
}

std::vector<double> LoopEquilibrium::PointAt(const Eigen::VectorXd& p) const {
  bool converged = false;
  const Eigen::VectorXd x = At(p, &converged);
  if (!converged) return {};
  const Eigen::VectorXd u = model_.u_star - model_.K * (x - model_.x_star);
  std::vector<double> z(x.data(), x.data() + x.size());
  z.insert(z.end(), u.data(), u.data() + u.size());
  return z;
}

std::vector<Interval> LoopEquilibrium::ZBox(const EquilibriumEnclosure& enclosure) const {
  const int n = programs_->n, m = programs_->m;
  if (!enclosure.enclosed || enclosure.lower.size() != n) throw PreconditionError("LoopEquilibrium::ZBox: no enclosure");
  std::vector<Interval> z;
  for (int k = 0; k < n; ++k) z.push_back(Interval(model_.x_star(k)) + Interval(enclosure.lower(k), enclosure.upper(k)));
  for (int j = 0; j < m; ++j) {
    Interval u(model_.u_star(j));
    for (int k = 0; k < n; ++k)
      if (model_.K(j, k) != 0) u = u - Interval(model_.K(j, k)) * Interval(enclosure.lower(k), enclosure.upper(k));
    z.push_back(u);
  }
  return z;
}

double LoopEquilibrium::Offset(const ParameterBox& box) const {
  if (box.size() != model_.parameters.size()) {
    throw PreconditionError("LoopEquilibrium::Offset: a box over the model's parameters is needed");
  }
  const int n = programs_->n;
  std::vector<Interval> P, x_star;
  for (int k = 0; k < box.size(); ++k) P.push_back(Interval(box.lower(k), box.upper(k)));
  for (int k = 0; k < n; ++k) x_star.push_back(Interval(model_.x_star(k)));
  std::vector<Interval> f(static_cast<std::size_t>(n), Interval(0.0));
  programs_->f.Evaluate(std::span<const Interval>(LoopInputs(model_, x_star, P)), std::span<Interval>(f));
  return UpperTwoNorm(f);
}

EquilibriumEnclosure LoopEquilibrium::Enclose(const ParameterBox& box) const {
  if (box.size() != model_.parameters.size()) {
    throw PreconditionError("LoopEquilibrium::Enclose: a box over the model's parameters is needed");
  }
  const ClosedLoopModel& model = model_;
  const LoopPrograms& programs = *programs_;
  const int n = programs.n, m = programs.m;
  EquilibriumEnclosure out;
  out.displacement = std::numeric_limits<double>::infinity();
  std::vector<Interval> P;
  for (int k = 0; k < box.size(); ++k) P.push_back(Interval(box.lower(k), box.upper(k)));
  out.offset = Offset(box);

  bool converged = false;
  const Eigen::VectorXd centre = 0.5 * (box.lower + box.upper);
  const Eigen::VectorXd x_tilde = NewtonAt(model, programs, centre, &converged);
  if (!converged) {
    out.detail = "Newton's method finds no equilibrium of the closed loop at the box's centre";
    return out;
  }
  // Y = (∂F/∂x(x̃; centre))⁻¹ in floating point: any Y serves the test.
  std::vector<double> point_in = LoopInputs(model, std::vector<double>(x_tilde.data(), x_tilde.data() + n),
                                            std::vector<double>(centre.data(), centre.data() + centre.size()));
  std::vector<double> j_point(static_cast<std::size_t>(n * (n + m)));
  programs.jacobian.Evaluate(std::span<const double>(point_in), std::span<double>(j_point));
  const std::vector<double> jf = LoopJacobian(model, j_point, n, m);
  const Eigen::MatrixXd J = Eigen::Map<const Eigen::Matrix<double, -1, -1, Eigen::RowMajor>>(jf.data(), n, n);
  const Eigen::MatrixXd Y = J.partialPivLu().inverse();
  if (!Y.allFinite()) {
    out.detail = "the closed loop's Jacobian is singular at the equilibrium of the box's centre";
    return out;
  }
  // −Y F(x̃; P) in interval arithmetic.
  std::vector<Interval> x_tilde_i;
  for (int k = 0; k < n; ++k) x_tilde_i.push_back(Interval(x_tilde(k)));
  std::vector<Interval> f_tilde(static_cast<std::size_t>(n), Interval(0.0));
  programs.f.Evaluate(std::span<const Interval>(LoopInputs(model, x_tilde_i, P)), std::span<Interval>(f_tilde));
  std::vector<Interval> newton_step(static_cast<std::size_t>(n), Interval(0.0));
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < n; ++k) newton_step[i] = newton_step[i] - Interval(Y(i, k)) * f_tilde[k];
  // K(X) for a box X.
  const auto krawczyk = [&](const std::vector<Interval>& X) {
    ++out.rounds;
    std::vector<Interval> j(static_cast<std::size_t>(n * (n + m)), Interval(0.0));
    programs.jacobian.Evaluate(std::span<const Interval>(LoopInputs(model, X, P)), std::span<Interval>(j));
    const std::vector<Interval> jx = LoopJacobian(model, j, n, m);
    std::vector<Interval> result(static_cast<std::size_t>(n), Interval(0.0));
    for (int i = 0; i < n; ++i) {
      Interval sum = Interval(x_tilde(i)) + newton_step[i];
      for (int k = 0; k < n; ++k) {
        // (I − Y J)_ik
        Interval c(i == k ? 1.0 : 0.0);
        for (int q = 0; q < n; ++q) c = c - Interval(Y(i, q)) * jx[static_cast<std::size_t>(q * n + k)];
        sum = sum + c * (X[k] - Interval(x_tilde(k)));
      }
      result[i] = sum;
    }
    return result;
  };
  const auto inside = [&](const std::vector<Interval>& inner, const std::vector<Interval>& outer) {
    for (int k = 0; k < n; ++k) {
      if (!IsBounded(inner[k]) || !(inner[k].lower() > outer[k].lower() && inner[k].upper() < outer[k].upper())) return false;
    }
    return true;
  };
  std::vector<double> radius(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const double step = Magnitude(newton_step[k]);
    radius[k] = 2.0 * step + 1e-12 * (1.0 + std::abs(x_tilde(k)));
  }
  std::vector<Interval> X(static_cast<std::size_t>(n), Interval(0.0));
  for (int k = 0; k < n; ++k) X[k] = Interval(x_tilde(k) - radius[k], x_tilde(k) + radius[k]);
  bool holds = false;
  for (int round = 0; round < kInflations && !holds; ++round) {
    const std::vector<Interval> KX = krawczyk(X);
    if (inside(KX, X)) {
      holds = true;
      X = KX;  // K(X) ⊂ X holds the zero, and so does every later K(X) ∩ X
      break;
    }
    // ε-inflation: the hull of X and K(X), widened by half its radius.
    for (int k = 0; k < n; ++k) {
      if (!IsBounded(KX[k])) {
        out.detail = "the closed loop's Jacobian is unbounded over the box around the equilibrium";
        return out;
      }
      const double lo = std::min(X[k].lower(), KX[k].lower()), hi = std::max(X[k].upper(), KX[k].upper());
      const double mid = 0.5 * (lo + hi), half = 0.75 * (hi - lo);
      X[k] = Interval(mid - half, mid + half);
    }
  }
  if (!holds) {
    out.detail = "Krawczyk's test does not hold on any box tried around the equilibrium (the loop's Jacobian varies too "
                 "much over the parameter box)";
    return out;
  }
  for (int round = 0; round < kTightenings; ++round) {
    const std::vector<Interval> KX = krawczyk(X);
    for (int k = 0; k < n; ++k) {
      if (!IsBounded(KX[k]) || !boost::numeric::overlap(KX[k], X[k])) break;
      X[k] = boost::numeric::intersect(KX[k], X[k]);
    }
  }
  out.lower.resize(n);
  out.upper.resize(n);
  std::vector<Interval> shift;
  for (int k = 0; k < n; ++k) {
    const Interval s = X[k] - Interval(model.x_star(k));
    out.lower(k) = s.lower();
    out.upper(k) = s.upper();
    shift.push_back(s);
  }
  out.displacement = UpperTwoNorm(shift);
  out.enclosed = true;
  return out;
}

}  // namespace stabilis::certify
