#include "stabilis/certify/falsification.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "stabilis/model/error.hpp"
#include "stabilis/model/tape.hpp"

namespace stabilis::certify {

bool FalsificationOptions::IsValid(std::string* error) const {
  std::string problem;
  if (samples < 1) problem = fmt::format("samples = {}, expected >= 1", samples);
  else if (!(growth > 1.0) || !std::isfinite(growth)) problem = fmt::format("growth = {}, expected > 1", growth);
  else if (!(max_ratio > 1.0) || !std::isfinite(max_ratio)) problem = fmt::format("max_ratio = {}, expected > 1", max_ratio);
  else if (bisection_steps < 0) problem = fmt::format("bisection_steps = {}, expected >= 0", bisection_steps);
  else if (polish_starts < 0 || polish_iterations < 0) {
    problem = fmt::format("polish_starts = {}, polish_iterations = {}, expected >= 0", polish_starts, polish_iterations);
  }
  else return true;
  if (error) *error = "FalsificationOptions: " + problem;
  return false;
}

namespace {

// V̇(e) = 2eᵀR (f(x* + e, u* − Ke + d_u) + d_x) under the admissible disturbance the header
// names, in doubles (Tapes of f and of ∂f/∂u).
class Decrease {
 public:
  Decrease(const ClosedLoopModel& model, const Eigen::MatrixXd& R) : model_(model), R_(R) {
    std::vector<GiNaC::symbol> z = model.x;
    z.insert(z.end(), model.u.begin(), model.u.end());
    std::vector<GiNaC::ex> dfdu;
    for (const GiNaC::ex& fi : model.f)
      for (const GiNaC::symbol& uj : model.u) dfdu.push_back(fi.diff(uj));
    f_tape_ = model::Tape::Compile(model.f, z);
    b_tape_ = model::Tape::Compile(dfdu, z);
    z_.resize(z.size());
    f_.resize(model.f.size());
    b_.resize(dfdu.size());
    work_.resize(std::max(f_tape_.workspace_size(), b_tape_.workspace_size()));
  }

  double operator()(const Eigen::VectorXd& e) {
    const auto n = e.size();
    const auto m = static_cast<Eigen::Index>(model_.u.size());
    const Eigen::VectorXd Re = R_ * e;
    Eigen::VectorXd u = model_.u_star - model_.K * e;
    if (model_.input_bound > 0 && m > 0) {
      Load(e, u);
      b_tape_.Evaluate(z_.data(), b_.data(), work_.data());
      const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> B(b_.data(), n, m);
      const Eigen::VectorXd g = B.transpose() * Re;
      if (g.norm() > 0) u += model_.input_bound * g / g.norm();
    }
    Load(e, u);
    f_tape_.Evaluate(z_.data(), f_.data(), work_.data());
    const Eigen::Map<const Eigen::VectorXd> f(f_.data(), n);
    return 2.0 * Re.dot(f) + 2.0 * model_.state_bound * Re.norm();
  }

 private:
  void Load(const Eigen::VectorXd& e, const Eigen::VectorXd& u) {
    const auto n = e.size();
    for (Eigen::Index k = 0; k < n; ++k) z_[static_cast<std::size_t>(k)] = model_.x_star(k) + e(k);
    for (Eigen::Index j = 0; j < u.size(); ++j) z_[static_cast<std::size_t>(n + j)] = u(j);
  }

  const ClosedLoopModel& model_;
  const Eigen::MatrixXd& R_;
  model::Tape f_tape_, b_tape_;
  std::vector<double> z_, f_, b_, work_;
};

}  // namespace

FalsificationBound FalsifyRegion(const ClosedLoopModel& model, const Eigen::MatrixXd& R, double ultimate_c,
                                 double region_c, const FalsificationOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw PreconditionError("FalsifyRegion: " + error);
  const auto n = static_cast<Eigen::Index>(model.x.size());
  if (R.rows() != n || R.cols() != n || model.K.cols() != n || model.x_star.size() != n) {
    throw PreconditionError("FalsifyRegion: R, K and x* must match the model's states");
  }
  if (!(region_c > 0.0) || !std::isfinite(region_c) || !(ultimate_c >= 0.0) || !(ultimate_c < region_c)) {
    throw PreconditionError("FalsifyRegion: expected 0 <= ultimate_c < region_c < inf");
  }
  const Eigen::LLT<Eigen::MatrixXd> llt(R);
  if (llt.info() != Eigen::Success) throw PreconditionError("FalsifyRegion: R is not positive definite");
  // Unit-sphere directions z, fixed for every level: e = √c L⁻ᵀ z has eᵀRe = c.
  std::mt19937_64 rng(options.seed);
  std::normal_distribution<double> normal;
  const Eigen::MatrixXd L_inv_T = llt.matrixU().solve(Eigen::MatrixXd::Identity(n, n));  // U = Lᵀ
  std::vector<Eigen::VectorXd> directions;
  for (int s = 0; s < options.samples; ++s) {
    Eigen::VectorXd z(n);
    for (Eigen::Index k = 0; k < n; ++k) z(k) = normal(rng);
    if (z.norm() > 0) directions.push_back(L_inv_T * (z / z.norm()));
  }
  const std::size_t random_directions = directions.size();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(R);
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::VectorXd v = eig.eigenvectors().col(k) / std::sqrt(eig.eigenvalues()(k));  // vᵀRv = 1
    directions.push_back(v);
    directions.push_back(-v);
  }

  FalsificationBound out;
  Decrease vdot(model, R);
  // The worst sample on level c: V̇ and its point, after a local ascent of V̇ on the level set
  // from the best `polish_starts` samples (the failing set can be a thin wedge that random points
  // miss: on the six-state manipulator sampling alone put c_f at 3.29, the ascent at 0.267).
  using Point = std::pair<double, Eigen::VectorXd>;
  const auto value_at = [&](const Eigen::VectorXd& e) {
    const double v = vdot(e);
    ++out.evaluations;
    return std::isnan(v) ? std::numeric_limits<double>::infinity() : v;
  };
  // The ascent's preconditioner in y: P = V diag(1/|λ|) Vᵀ from the quadratic part of V̇ at e = 0,
  // L⁻¹(RA_C + A_CᵀR)L⁻ᵀ = V diag(λ) Vᵀ, so that its fast and slow directions are climbed alike
  // (without it the ascent crawls where R is ill-conditioned: the manipulator's λ span 1.05 to 3,708).
  Eigen::MatrixXd precondition = Eigen::MatrixXd::Identity(n, n);
  if (model.A_C.rows() == n && model.A_C.cols() == n && model.A_C.allFinite()) {
    const Eigen::MatrixXd RA = R * model.A_C;
    const Eigen::MatrixXd quadratic = L_inv_T.transpose() * (RA + RA.transpose()) * L_inv_T;
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> q(0.5 * (quadratic + quadratic.transpose()));
    const Eigen::VectorXd magnitude = q.eigenvalues().cwiseAbs();
    if (q.info() == Eigen::Success && magnitude.maxCoeff() > 0) {
      const Eigen::VectorXd inverse = magnitude.cwiseMax(1e-12 * magnitude.maxCoeff()).cwiseInverse();
      precondition = q.eigenvectors() * inverse.asDiagonal() * q.eigenvectors().transpose();
    }
  }
  // Ascent in y = Lᵀe on the sphere |y| = √c from `from`: forward-difference gradient,
  // preconditioned, its tangential part, a step along it projected back onto the sphere, doubled
  // after a gain, halved after a loss; stops at the first V̇ ≥ 0 (a witness on the level set).
  const auto ascend = [&](const Point& from, double c) {
    const double scale = std::sqrt(c), h = 1e-7 * scale;
    Eigen::VectorXd y = llt.matrixU() * from.second;
    double value = from.first, step = 0.05 * scale;
    for (int it = 0; it < options.polish_iterations && value < 0.0 && step > 1e-9 * scale; ++it) {
      Eigen::VectorXd gradient(n);
      for (Eigen::Index k = 0; k < n && value < 0.0; ++k) {
        Eigen::VectorXd yk = y;
        yk(k) += h;
        yk *= scale / yk.norm();
        const double v = value_at(L_inv_T * yk);
        if (v >= 0.0) y = yk, value = v;
        gradient(k) = (v - value) / h;
      }
      if (value >= 0.0) break;
      gradient = precondition * gradient;
      gradient -= gradient.dot(y) / y.squaredNorm() * y;
      if (!gradient.allFinite() || !(gradient.norm() > 0)) break;
      Eigen::VectorXd trial = y + step * gradient / gradient.norm();
      trial *= scale / trial.norm();
      const double v = value_at(L_inv_T * trial);
      if (v > value) y = trial, value = v, step *= 2.0;
      else step *= 0.5;
    }
    return Point{value, L_inv_T * y};
  };
  const auto worst_on = [&](double c) {
    const double scale = std::sqrt(c);
    const std::size_t keep = static_cast<std::size_t>(options.polish_starts);
    std::vector<Point> best;  // the largest V̇ first, at most polish_starts of them
    Point worst{-std::numeric_limits<double>::infinity(), Eigen::VectorXd()};
    for (std::size_t k = 0; k < directions.size(); ++k) {
      Point p{value_at(scale * directions[k]), scale * directions[k]};
      if (!(p.first < worst.first)) worst = p;
      // The starts: random samples only (R's axes are where V̇'s quadratic part is stationary when
      // S = I, so an ascent from them does not move).
      if (k >= random_directions || keep == 0 || (best.size() == keep && !(p.first > best.back().first))) continue;
      best.insert(std::upper_bound(best.begin(), best.end(), p,
                                   [](const Point& a, const Point& b) { return a.first > b.first; }),
                  std::move(p));
      if (best.size() > keep) best.pop_back();
    }
    for (std::size_t s = 0; s < best.size() && worst.first < 0.0; ++s) {
      Point top = ascend(best[s], c);
      if (top.first > worst.first) worst = std::move(top);
    }
    return worst;
  };
  const double top = options.max_ratio * region_c;
  double clean = std::max(ultimate_c, region_c * 1e-12);
  double c = clean * options.growth;
  for (; c <= top * options.growth; c *= options.growth) {
    c = std::min(c, top);
    const auto [v, e] = worst_on(c);
    out.scanned_to = c;
    if (v >= 0.0) {
      out.found = true;
      out.level = c;
      out.witness = e;
      out.witness_vdot = v;
      break;
    }
    clean = c;
    if (c >= top) break;
  }
  if (out.found) {
    // Bisection on log c between the last clean level and the first failing one.
    double lo = clean, hi = out.level;
    for (int k = 0; k < options.bisection_steps; ++k) {
      const double mid = std::sqrt(lo * hi);
      const auto [v, e] = worst_on(mid);
      if (v >= 0.0) {
        hi = mid;
        out.witness = e;
        out.witness_vdot = v;
      } else {
        lo = mid;
      }
    }
    out.level = hi;
    out.contradicts_certificate = out.level <= region_c && out.level > ultimate_c;
  }
  out.method = fmt::format(
      "sampled: V' = 2e'R f_cl(e, d) under an admissible disturbance at {} points per level (random on the level set and R's "
      "axes) and a local ascent on the level set from the {} largest, levels x{:g} from the ultimate level, then {} "
      "bisection steps; {}",
      directions.size(), options.polish_starts, options.growth, options.bisection_steps,
      out.found ? fmt::format("V' >= 0 first at c = {:.6g} (V' = {:.3g} there)", out.level, out.witness_vdot)
                : fmt::format("V' < 0 at every sample up to c = {:.6g}", out.scanned_to));
  return out;
}

}  // namespace stabilis::certify
