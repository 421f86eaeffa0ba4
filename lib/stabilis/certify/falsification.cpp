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
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(R);
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::VectorXd v = eig.eigenvectors().col(k) / std::sqrt(eig.eigenvalues()(k));  // vᵀRv = 1
    directions.push_back(v);
    directions.push_back(-v);
  }

  FalsificationBound out;
  Decrease vdot(model, R);
  // The worst sample on level c: V̇ and its point.
  const auto worst_on = [&](double c) {
    std::pair<double, Eigen::VectorXd> worst{-std::numeric_limits<double>::infinity(), Eigen::VectorXd()};
    const double scale = std::sqrt(c);
    for (const Eigen::VectorXd& d : directions) {
      const Eigen::VectorXd e = scale * d;
      const double v = vdot(e);
      ++out.evaluations;
      if (!(v < worst.first)) worst = {std::isnan(v) ? std::numeric_limits<double>::infinity() : v, e};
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
      "axes), levels x{:g} from the ultimate level, then {} bisection steps; {}",
      directions.size(), options.growth, options.bisection_steps,
      out.found ? fmt::format("V' >= 0 first at c = {:.6g} (V' = {:.3g} there)", out.level, out.witness_vdot)
                : fmt::format("V' < 0 at every sample up to c = {:.6g}", out.scanned_to));
  return out;
}

}  // namespace stabilis::certify
