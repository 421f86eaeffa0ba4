#include "stabilis/certify/decrease_shell.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "stabilis/model/error.hpp"

namespace stabilis::certify {
namespace {

std::size_t Packed(std::size_t k, std::size_t l, std::size_t n) { return k * n - k * (k + 1) / 2 + l; }  // k ≤ l

// sup over |t| ≤ r of φ(t) = a(m + t)² + b t + c t² (a, b, c, m, r doubles): for a provably concave φ
// it lies below its tangent at the (floating-point) clamped maximiser t̂; otherwise the max is at
// an end. Rounded up.
double QuadraticSup(double a, double b, double c, double m, double r) {
  const Interval A(a), B(b), C(c), M(m), Rr(r);
  const auto phi = [&](const Interval& t) { return A * (M + t) * (M + t) + B * t + C * t * t; };
  if ((A + C).upper() < 0) {
    const Interval t(std::clamp(-(2.0 * a * m + b) / (2.0 * (a + c)), -r, r));
    const Interval slope = Interval(2.0) * A * (M + t) + B + Interval(2.0) * C * t;
    return (phi(t) + boost::numeric::max(slope * (-Rr - t), slope * (Rr - t))).upper();
  }
  return std::max(phi(-Rr).upper(), phi(Rr).upper());
}

}  // namespace

ShellDecreaseProver::ShellDecreaseProver(const ClosedLoopModel& model, const Eigen::MatrixXd& R) {
  model.Validate();
  if (model.moving_equilibrium) {
    throw PreconditionError("ShellDecreaseProver: a fixed operating point only (not the moving form)");
  }
  n_ = static_cast<int>(model.x.size());
  m_ = static_cast<int>(model.u.size());
  np_ = model.parameters.size();
  if (R.rows() != n_ || R.cols() != n_) throw PreconditionError("ShellDecreaseProver: R is not n x n");
  const std::size_t n = static_cast<std::size_t>(n_);
  R_ = 0.5 * (R + R.transpose());
  const Eigen::LLT<Eigen::MatrixXd> llt(R_);
  if (llt.info() != Eigen::Success) throw PreconditionError("ShellDecreaseProver: R is not positive definite");
  Eigen::MatrixXd M(n_ + m_, n_);
  M << Eigen::MatrixXd::Identity(n_, n_), -model.K;
  std::vector<GiNaC::symbol> z(model.x.begin(), model.x.end());
  z.insert(z.end(), model.u.begin(), model.u.end());

  // J₀: the model's A_C, the linearisation at z* (any matrix is sound: it only chooses the
  // coordinates and splits h into q and p), then y = Lᵀe and the eigenvectors V of the quadratic
  // part of h at e = 0 in y, L⁻¹(RJ₀ + J₀ᵀR)L⁻ᵀ: T = L⁻ᵀV.
  const Eigen::MatrixXd& J0 = model.A_C;
  const Eigen::MatrixXd L_inv_t = llt.matrixU().solve(Eigen::MatrixXd::Identity(n_, n_));
  const Eigen::MatrixXd RJ = R_ * J0;
  const Eigen::MatrixXd quadratic = L_inv_t.transpose() * (RJ + RJ.transpose()) * L_inv_t;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(0.5 * (quadratic + quadratic.transpose()));
  if (eigen.info() != Eigen::Success) throw PreconditionError("ShellDecreaseProver: the quadratic part has no eigenbasis");
  T_ = L_inv_t * eigen.eigenvectors();
  lambda_ = eigen.eigenvalues();

  // f along z = z* + M T w as expressions of w (e = Tw, u = u* − K e), and their first and second
  // derivatives in w, exactly (GiNaC).
  for (int k = 0; k < n_; ++k) w_.emplace_back("w" + std::to_string(k + 1));
  // The programs' inputs: w, then the uncertain parameters (a robust model).
  std::vector<GiNaC::symbol> inputs = w_;
  inputs.insert(inputs.end(), model.parameters.symbols.begin(), model.parameters.symbols.end());
  const std::size_t np = static_cast<std::size_t>(np_);
  for (int j = 0; j < np_; ++j) {
    p_lower_.push_back(model.parameters.lower(j));
    p_upper_.push_back(model.parameters.upper(j));
    p_nominal_.push_back(model.parameters.nominal(j));
  }
  std::vector<GiNaC::ex> e(n);
  for (std::size_t b = 0; b < n; ++b) {
    e[b] = 0;
    for (std::size_t l = 0; l < n; ++l) e[b] += GiNaC::numeric(T_(static_cast<Eigen::Index>(b), static_cast<Eigen::Index>(l))) * w_[l];
  }
  GiNaC::exmap along;
  for (int a = 0; a < n_ + m_; ++a) {
    GiNaC::ex v = a < n_ ? e[static_cast<std::size_t>(a)] : GiNaC::ex(0);
    for (int b = 0; a >= n_ && b < n_; ++b) v -= GiNaC::numeric(model.K(a - n_, b)) * e[static_cast<std::size_t>(b)];
    along[z[static_cast<std::size_t>(a)]] = GiNaC::numeric(a < n_ ? model.x_star(a) : model.u_star(a - n_)) + v;
  }
  std::vector<GiNaC::ex> outputs, gradients, hessians, sensitivities, star;
  const std::vector<GiNaC::ex>& f = model.robust() ? model.f_uncertain : model.f;
  for (const GiNaC::ex& fi : f) outputs.push_back(fi.subs(along));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = 0; k < n; ++k) gradients.push_back(outputs[i].diff(w_[k]));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = 0; k < n; ++k)
      for (std::size_t l = k; l < n; ++l) hessians.push_back(gradients[i * n + k].diff(w_[l]));
  // A robust model: ∂f/∂p along z* + MTw, and f(z*; p) with ∂f/∂p there, for the mean-value form
  // in p of the centre's value.
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < np; ++j) sensitivities.push_back(outputs[i].diff(model.parameters.symbols[j]));
  std::vector<GiNaC::ex> first = outputs;
  first.insert(first.end(), gradients.begin(), gradients.end());
  first.insert(first.end(), sensitivities.begin(), sensitivities.end());
  point_program_ = ExpressionProgram::Compile(first, inputs);
  std::vector<GiNaC::ex> second = gradients;
  second.insert(second.end(), hessians.begin(), hessians.end());
  box_program_ = ExpressionProgram::Compile(second, inputs);
  GiNaC::exmap at_star;
  for (std::size_t k = 0; k < n; ++k) at_star[w_[k]] = 0;
  for (std::size_t i = 0; i < n; ++i) star.push_back(outputs[i].subs(at_star));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < np; ++j) star.push_back(sensitivities[i * np + j].subs(at_star));
  std::vector<GiNaC::symbol> parameters(model.parameters.symbols.begin(), model.parameters.symbols.end());
  star_program_ = ExpressionProgram::Compile(star, parameters);

  // P = TᵀR, J₀T, G = TᵀRT and D = Tᵀ(RJ₀ + J₀ᵀR)T − diag(λ), entry by entry in intervals.
  const auto at = [](const Eigen::MatrixXd& X, std::size_t i, std::size_t j) {
    return Interval(X(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)));
  };
  std::vector<Interval> S(n * n, Interval(0.0));  // RJ₀ + J₀ᵀR
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b)
      for (std::size_t l = 0; l < n; ++l) S[a * n + b] += at(R_, a, l) * at(J0, l, b) + at(J0, l, a) * at(R_, l, b);
  P_.assign(n * n, Interval(0.0));
  J0T_.assign(n * n, Interval(0.0));
  G_.assign(n * n, Interval(0.0));
  D0_.assign(n * n, Interval(0.0));
  Interval spread(0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) {
      for (std::size_t b = 0; b < n; ++b) {
        P_[i * n + j] += at(T_, b, i) * at(R_, b, j);
        J0T_[i * n + j] += at(J0, i, b) * at(T_, b, j);
        for (std::size_t a = 0; a < n; ++a) {
          const Interval t = at(T_, a, i) * at(T_, b, j);
          G_[i * n + j] += t * at(R_, a, b);
          D0_[i * n + j] += t * S[a * n + b];
        }
      }
      if (i == j) D0_[i * n + j] -= Interval(lambda_(static_cast<Eigen::Index>(i)));
      const Interval off = G_[i * n + j] - Interval(i == j ? 1.0 : 0.0);
      spread += off * off;
    }
  g_spread_ = boost::numeric::sqrt(spread).upper();
}

std::vector<Interval> ShellDecreaseProver::StarAt(const std::vector<Interval>& p) const {
  std::vector<Interval> out(static_cast<std::size_t>(star_program_.num_outputs()));
  star_program_.Evaluate(std::span<const Interval>(p), std::span<Interval>(out));
  return out;
}

double ShellDecreaseProver::ValueAt(const Eigen::VectorXd& w, const std::vector<double>& p, double kappa) const {
  const std::size_t n = static_cast<std::size_t>(n_);
  std::vector<double> in(w.data(), w.data() + n), values(static_cast<std::size_t>(point_program_.num_outputs()));
  in.insert(in.end(), p.begin(), p.end());
  point_program_.Evaluate(std::span<const double>(in), std::span<double>(values));
  std::vector<double> star(static_cast<std::size_t>(star_program_.num_outputs()));
  star_program_.Evaluate(std::span<const double>(p), std::span<double>(star));
  const Eigen::VectorXd e = T_ * w, Re = R_ * e;
  double h = kappa * e.dot(Re);
  for (std::size_t i = 0; i < n; ++i) h += 2.0 * Re(static_cast<Eigen::Index>(i)) * (values[i] - star[i]);
  return h;
}

bool ShellDecreaseProver::ProvenOn(const std::vector<double>& lo, const std::vector<double>& hi, double inner_c,
                                   double c, double kappa, BoxOutcome* outcome, std::vector<double>* share) const {
  const std::size_t n = static_cast<std::size_t>(n_), np = static_cast<std::size_t>(np_);
  share->clear();  // a bound not formed leaves no parts (the split then takes the widest coordinate)
  const Interval one_minus = Interval(1.0) - Interval(g_spread_), one_plus = Interval(1.0) + Interval(g_spread_);
  // The programs' inputs: (w_m, p_m) at the centre, (w_m, P) and (W, P) over the parameter sub-box.
  std::vector<Interval> Wm(n), W(n), centre(n + np), centre_box(n + np), whole(n + np), Pm(np), Pbox(np);
  std::vector<double> radius(n), p_radius(np);
  for (std::size_t k = 0; k < n + np; ++k) {
    const double mid = 0.5 * (lo[k] + hi[k]);
    const double r = OutwardRounding::Up(std::max(mid - lo[k], hi[k] - mid));
    centre[k] = PointInterval(mid);
    whole[k] = Interval(lo[k], hi[k]);
    centre_box[k] = k < n ? centre[k] : whole[k];
    if (k < n) Wm[k] = centre[k], W[k] = whole[k], radius[k] = r;
    else Pm[k - n] = centre[k], Pbox[k - n] = whole[k], p_radius[k - n] = r;
  }
  // At the centre: g = f − f(z*; p) and ∂g/∂w. Over a parameter sub-box, g by the mean-value form
  // in p about p_m, g(w_m; p) ∈ g(w_m; p_m) + ∂g/∂p(w_m; P)(P − p_m), and ∂g/∂w over (w_m, P).
  std::vector<Interval> values(static_cast<std::size_t>(point_program_.num_outputs()));
  point_program_.Evaluate(std::span<const Interval>(centre), std::span<Interval>(values));
  const std::vector<Interval> star = StarAt(Pm);
  std::vector<Interval> g(n), r(n), PtW(n, Interval(0.0)), dg_dp(n * np, Interval(0.0));
  for (std::size_t i = 0; i < n; ++i) g[i] = values[i] - star[i];
  if (np > 0) {
    point_program_.Evaluate(std::span<const Interval>(centre_box), std::span<Interval>(values));
    const std::vector<Interval> star_box = StarAt(Pbox);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < np; ++j) {
        dg_dp[i * np + j] = values[n + n * n + i * np + j] - star_box[n + i * np + j];
        g[i] += dg_dp[i * np + j] * Interval(-p_radius[j], p_radius[j]);
      }
  }
  for (std::size_t i = 0; i < n; ++i) {
    r[i] = g[i];
    for (std::size_t j = 0; j < n; ++j) {
      r[i] -= J0T_[i * n + j] * Wm[j];
      PtW[i] += P_[j * n + i] * Wm[j];  // (Pᵀw)_i = (Re)_i
    }
  }
  Interval hm(0.0), level(0.0);
  for (std::size_t k = 0; k < n; ++k) {
    Interval Pg(0.0), Gw(0.0);
    for (std::size_t i = 0; i < n; ++i) Pg += P_[k * n + i] * g[i], Gw += G_[k * n + i] * Wm[i];
    hm += Wm[k] * (Interval(2.0) * Pg + Interval(kappa) * Gw);
    level += Wm[k] * Wm[k];
  }
  if (!IsBounded(hm)) return false;
  if ((level * one_minus).lower() >= inner_c && (level * one_plus).upper() <= c) {
    outcome->worst = std::max(outcome->worst, boost::numeric::median(hm) / boost::numeric::median(level));
    if (hm.lower() > 0) {  // h > 0 at w_m for every p of the sub-box
      outcome->refuted = true;
      return false;
    }
  }
  share->assign(n + np, 0.0);
  for (std::size_t j = 0; j < np; ++j) {  // the parameter's part of h's range at w_m: |2(Re_m)ᵀ ∂g/∂p_j| r_j
    Interval s(0.0);
    for (std::size_t i = 0; i < n; ++i) s += Interval(2.0) * PtW[i] * dg_dp[i * np + j];
    (*share)[n + j] = Magnitude(s) * p_radius[j];
  }
  // ∇p(w_m) = 2Dw + 2Pr + 2ΔJᵀPᵀw, D = D₀ + κ(G − I).
  const auto D = [&](std::size_t k, std::size_t l) {
    return D0_[k * n + l] + Interval(kappa) * (G_[k * n + l] - Interval(k == l ? 1.0 : 0.0));
  };
  std::vector<Interval> grad(n);
  for (std::size_t k = 0; k < n; ++k) {
    Interval s(0.0);
    for (std::size_t l = 0; l < n; ++l) s += D(k, l) * Wm[l];
    for (std::size_t i = 0; i < n; ++i) s += P_[k * n + i] * r[i] + (values[n + i * n + k] - J0T_[i * n + k]) * PtW[i];
    grad[k] = Interval(2.0) * s;
    if (!IsBounded(grad[k])) return false;
  }
  // Over the box: ∂g/∂w and ∇²g_i; ∇²p = 2D + 2(PΔJ + ΔJᵀPᵀ) + 2Σ_i (Pᵀw)_i ∇²g_i.
  std::vector<Interval> box(static_cast<std::size_t>(box_program_.num_outputs()));
  box_program_.Evaluate(std::span<const Interval>(whole), std::span<Interval>(box));
  const std::size_t hessian_at = n * n, packed = n * (n + 1) / 2;
  std::vector<Interval> PtWbox(n, Interval(0.0));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) PtWbox[i] += P_[j * n + i] * W[j];
  std::vector<double> diagonal(n, 0.0);
  Interval bound = hm;
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t l = k; l < n; ++l) {
      Interval s(0.0);
      for (std::size_t i = 0; i < n; ++i) {
        s += P_[k * n + i] * (box[i * n + l] - J0T_[i * n + l]) + P_[l * n + i] * (box[i * n + k] - J0T_[i * n + k]);
        s += PtWbox[i] * box[hessian_at + i * packed + Packed(k, l, n)];
      }
      const Interval entry = D(k, l) + D(l, k) + Interval(2.0) * s;
      if (!IsBounded(entry)) return false;
      if (k == l) {
        diagonal[k] = entry.upper();
        continue;
      }
      // ½ Σ_{k≠l} |H_kl| r_k r_l, each pair once.
      const Interval term = Interval(Magnitude(entry)) * Interval(radius[k]) * Interval(radius[l]);
      bound += term;
      (*share)[k] += 0.5 * term.upper(), (*share)[l] += 0.5 * term.upper();
    }
  for (std::size_t k = 0; k < n; ++k) {
    const Interval weight = Interval(lambda_(static_cast<Eigen::Index>(k))) + Interval(kappa);
    bound -= weight * Wm[k] * Wm[k];
    const double m = boost::numeric::median(Wm[k]), b = boost::numeric::median(grad[k]);
    const double sup = QuadraticSup(weight.upper(), b, 0.5 * diagonal[k], m, radius[k]);
    const Interval spread_k = Interval(std::max(grad[k].upper() - b, b - grad[k].lower())) * Interval(radius[k]);
    bound += Interval(sup) + spread_k;
    (*share)[k] += sup - weight.upper() * m * m + spread_k.upper();
  }
  return bound.upper() <= 0;
}

ShellDecision ShellDecreaseProver::Decide(double inner_c, double c, double kappa, int max_boxes) const {
  if (!(inner_c > 0 && c > inner_c && kappa > 0 && max_boxes >= 1)) {
    throw PreconditionError("ShellDecreaseProver::Decide: needs 0 < inner_c < c, kappa > 0, max_boxes >= 1");
  }
  ShellDecision out;
  BoxOutcome outcome;
  const std::size_t n = static_cast<std::size_t>(n_), np = static_cast<std::size_t>(np_);

  // Cheap refutation first: h on the outer boundary, at fixed pseudo-random directions (a robust
  // model: every other one at a pseudo-random vertex of the parameter box, the rest at the nominal).
  std::mt19937 generator(20261225u);
  std::normal_distribution<double> normal;
  std::bernoulli_distribution coin;
  std::vector<double> p = p_nominal_;
  for (int k = 0; k < 256 * n_; ++k) {
    Eigen::VectorXd w(n_);
    for (int i = 0; i < n_; ++i) w(i) = normal(generator);
    w *= std::sqrt(c) / w.norm();
    for (std::size_t j = 0; j < np; ++j) p[j] = k % 2 == 0 ? p_nominal_[j] : coin(generator) ? p_upper_[j] : p_lower_[j];
    const double h = ValueAt(w, p, kappa);
    outcome.worst = std::max(outcome.worst, h / c);
    if (h > 0) {
      out.refuted = true;
      out.worst_value = outcome.worst;
      return out;
    }
  }
  const Interval one_minus = Interval(1.0) - Interval(g_spread_), one_plus = Interval(1.0) + Interval(g_spread_);
  if (!(one_minus.lower() > 0.5)) return out;  // T too far from R's inverse square root: nothing proven
  // The box around the shell: (1 − s)|w|² ≤ wᵀGw ≤ c.
  const double half = OutwardRounding::Up(boost::numeric::sqrt(Interval(c) / one_minus).upper(), 2);
  struct Box {
    std::vector<double> lo, hi;
  };
  Box all{std::vector<double>(n, -half), std::vector<double>(n, half)};
  all.lo.insert(all.lo.end(), p_lower_.begin(), p_lower_.end());
  all.hi.insert(all.hi.end(), p_upper_.begin(), p_upper_.end());
  std::vector<Box> pending{std::move(all)};
  std::vector<double> share;
  while (!pending.empty()) {
    if (out.boxes >= max_boxes) break;
    Box box = std::move(pending.back());
    pending.pop_back();
    ++out.boxes;
    Interval low(0.0), high(0.0);
    for (std::size_t k = 0; k < n; ++k) {
      const double near = box.lo[k] > 0 ? box.lo[k] : box.hi[k] < 0 ? -box.hi[k] : 0.0;
      const double far = std::max(-box.lo[k], box.hi[k]);
      low += Interval(near) * Interval(near);
      high += Interval(far) * Interval(far);
    }
    if ((low * one_minus).lower() > c || (high * one_plus).upper() < inner_c) {
      ++out.discarded;
      continue;
    }
    if (ProvenOn(box.lo, box.hi, inner_c, c, kappa, &outcome, &share)) continue;
    if (outcome.refuted) break;
    // Halve along the coordinate with the largest part of the bound (the widest when none is known).
    // A box that holds w = 0, when that coordinate is less than an eighth as wide as its widest one
    // of w, along the widest instead: h vanishes at the origin, so such a box is never proven and is
    // left only by cutting its part about the origin off into the inner ball. The bound's parts
    // ignore that: on the manipulator they are ~1e-16 along the linear subsystem's coordinates, and
    // the slabs through the origin were cut to widths of 1e-16 in the others (the thin shell
    // 7.5e-4 <= e'Re <= 1.5e-3: 9,879 sub-boxes before, 1,527 with this rule; the verifier's 700).
    bool inner_part = true;  // the box holds w = 0
    for (std::size_t k = 0; k < n; ++k) inner_part = inner_part && box.lo[k] <= 0 && box.hi[k] >= 0;
    std::size_t split = 0, widest = 0;
    for (std::size_t k = 1; k < n + np; ++k) {
      const bool larger = share.size() == n + np ? share[k] > share[split]
                                                 : box.hi[k] - box.lo[k] > box.hi[split] - box.lo[split];
      if (larger) split = k;
      if (k < n && box.hi[k] - box.lo[k] > box.hi[widest] - box.lo[widest]) widest = k;
    }
    if (inner_part && box.hi[split] - box.lo[split] < 0.125 * (box.hi[widest] - box.lo[widest])) split = widest;
    const double middle = 0.5 * (box.lo[split] + box.hi[split]);
    if (!(middle > box.lo[split] && middle < box.hi[split])) break;  // cannot be split: unproven
    Box upper = box;
    box.hi[split] = middle;
    upper.lo[split] = middle;
    pending.push_back(std::move(upper));
    pending.push_back(std::move(box));
  }
  out.refuted = outcome.refuted;
  out.proven = pending.empty() && !out.refuted;
  out.worst_value = outcome.worst;
  return out;
}

}  // namespace stabilis::certify
