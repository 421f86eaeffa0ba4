// The verifier's proof of the shell claim of the direct decrease proof (certify/decrease_shell.hpp
// has the mathematics): for every e with c₀ ≤ eᵀRe ≤ c,
//   h(e) = 2eᵀR [f(z* + Me) − f(z*)] + κ eᵀRe ≤ 0,   κ = θ + φ′.
// Independent of the designer's branch and bound: the spec's expression tree, second-order jets
// (Taylor2<Ball>) for the Hessians, Arb balls, its own coordinates and subdivision.
//
// Coordinates: w with e = Tw, T = L⁻ᵀV (R = LLᵀ, V the eigenvectors of L⁻¹(RJ₀ + J₀ᵀR)L⁻ᵀ with
// J₀ the midpoints of the verifier's A_C, all in floating point: any T is sound, this one makes h's quadratic part
// diagonal, Σ λ′_k w_k² with λ′ = λ + κ). The shell in w is c₀ ≤ wᵀGw ≤ c with G = TᵀRT enclosed,
// so that (1 − s)|w|² ≤ wᵀGw ≤ (1 + s)|w|² with s ≥ ‖G − I‖_F.
// Over a sub-box W (centre m, half-widths r), h = q + p with q(w) = Σ λ′_k w_k² and
// p(w) = wᵀDw + 2eᵀR r(e), r(e) = g(e) − J₀e, D = Tᵀ(RJ₀ + J₀ᵀR + κR)T − diag(λ′): Taylor's
// theorem for p about m with the Hessian enclosed over the box,
//   ∇p(m) = 2Dm + Tᵀ(2R r(e_m) + 2(J(e_m) − J₀)ᵀRe_m),
//   ∇²p(W) ⊆ Tᵀ[2(RΔJ(E) + ΔJ(E)ᵀR) + 2Σ_i (RE)_i MᵀH_i(Z)M]T + 2D,
// gives sup_W h ≤ p(m) + ½ Σ_{k≠l} |∇²p_kl| r_k r_l + Σ_k sup_{|t| ≤ r_k} [λ′_k(m_k + t)² + (∇p(m))_k t
// + ½ sup(∇²p_kk) t²], each 1D maximum bounded by the tangent at a clamped maximiser (concave) or
// taken at an end. A sub-box is discarded when it misses the shell, proven when that bound is ≤ 0,
// and otherwise halved along the coordinate with the largest part of the bound (depth first), within
// `max_boxes`.
// A robust loop (ranges, a fixed z*): h(e; p) with g = f(z* + Me; p) − f(z*; p), for every p of the
// box P ⊇ the ranges, subdivided with w: the enclosures above over (W, P), the centre's value by
// the mean-value form in p, g(w_m; p_m) + (∂f/∂p(z* + MTw_m; P) − ∂f/∂p(z*; P))(P − p_m) (Dual jets
// seeded along w and p). The moving form (e = x − x_e(p)): g = f(z_e(p) + Me; p) − f(z_e(p); p) with
// z_e(p) = z* + Mξ, the shift ξ taken as n more parameters over the box the verifier proved for
// x_e(p) − x* (CheckMovingEquilibrium), not tied to p: a claim for every (p, ξ) of P × Ξ holds at
// ξ = ξ(p). The mean-value term in ξ vanishes with w (∂g/∂ξ = (∂f/∂z(z_e + Me) − ∂f/∂z(z_e))M).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <sstream>
#include <string>
#include <vector>

#include "stabilis/certify/verify_internal/design_checks.hpp"
#include "stabilis/certify/verify_internal/jets.hpp"

namespace stabilis::certify::verify::internal {
namespace {

using BallVector = std::vector<Ball>;

class ShellProver {
 public:
  ShellProver(const LoopUnderTest& loop, const Eigen::MatrixXd& K, const Eigen::MatrixXd& R_stored, double kappa)
      : loop_(loop), n_(static_cast<std::size_t>(K.cols())), nz_(n_ + static_cast<std::size_t>(K.rows())),
        n_ranges_(loop.parameter_box.size()), np_(n_ranges_ + loop.equilibrium_shift.size()), kappa_(kappa) {
    const Eigen::Index n = K.cols(), m = K.rows();
    R_ = 0.5 * (R_stored + R_stored.transpose());
    M_.resize(n + m, n);
    M_ << Eigen::MatrixXd::Identity(n, n), -K;
    for (const Real& v : loop.z_star) z_star_.push_back(v.ball());
    for (const Ball& p : loop.parameter_box) p_lower_.push_back(p.Lower()), p_upper_.push_back(p.Upper());
    // The moving form: the shift ξ = x_e(p) − x* over its proven box, after the ranges (not tied to p:
    // looser, never unsound).
    for (const Ball& xi : loop.equilibrium_shift) p_lower_.push_back(xi.Lower()), p_upper_.push_back(xi.Upper());
    // J₀: the midpoints of the verifier's own A_C (any matrix is sound: it only chooses T).
    J0_.resize(n, n);
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j)
        J0_(i, j) = loop.A_C_used[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)].ball().Mid();
    const Eigen::LLT<Eigen::MatrixXd> llt(R_);
    usable_ = llt.info() == Eigen::Success && J0_.allFinite();
    if (!usable_) return;
    const Eigen::MatrixXd L_inv_t = llt.matrixU().solve(Eigen::MatrixXd::Identity(n, n));
    const Eigen::MatrixXd RJ = R_ * J0_;
    const Eigen::MatrixXd quadratic = L_inv_t.transpose() * (RJ + RJ.transpose()) * L_inv_t;
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(0.5 * (quadratic + quadratic.transpose()));
    usable_ = eigen.info() == Eigen::Success;
    if (!usable_) return;
    T_ = L_inv_t * eigen.eigenvectors();
    // λ′ = λ + κ as balls, D and G − I entry by entry.
    const Ball k(kappa);
    for (Eigen::Index i = 0; i < n; ++i) weight_.push_back(Ball(eigen.eigenvalues()(i)) + k);
    std::vector<Ball> S(n_ * n_, Ball(0.0));  // RJ₀ + J₀ᵀR + κR
    for (std::size_t a = 0; a < n_; ++a)
      for (std::size_t b = 0; b < n_; ++b) {
        Ball entry = k * Ball(R_(Index(a), Index(b)));
        for (std::size_t l = 0; l < n_; ++l) {
          entry += Ball(R_(Index(a), Index(l))) * Ball(J0_(Index(l), Index(b)));
          entry += Ball(J0_(Index(l), Index(a))) * Ball(R_(Index(l), Index(b)));
        }
        S[a * n_ + b] = entry;
      }
    Ball spread(0.0);
    for (std::size_t i = 0; i < n_; ++i)
      for (std::size_t j = 0; j < n_; ++j) {
        Ball d(0.0), g(0.0);
        for (std::size_t a = 0; a < n_; ++a)
          for (std::size_t b = 0; b < n_; ++b) {
            const Ball t = Ball(T_(Index(a), Index(i))) * Ball(T_(Index(b), Index(j)));
            d += t * S[a * n_ + b];
            g += t * Ball(R_(Index(a), Index(b)));
          }
        G_.push_back(g);
        if (i == j) d -= weight_[i], g -= Ball(1.0);
        D_.push_back(d);
        spread += g * g;
      }
    for (std::size_t a = 0; a < nz_; ++a)
      for (std::size_t j = 0; j < n_; ++j) {
        Ball s(0.0);
        for (std::size_t b = 0; b < n_; ++b)
          if (M_(Index(a), Index(b)) != 0) s += Ball(M_(Index(a), Index(b))) * Ball(T_(Index(b), Index(j)));
        MT_.push_back(s);
      }
    for (std::size_t i = 0; i < n_; ++i)
      for (std::size_t j = 0; j < n_; ++j) {
        Ball p(0.0), q(0.0);
        for (std::size_t b = 0; b < n_; ++b) {
          p += Ball(T_(Index(b), Index(i))) * Ball(R_(Index(b), Index(j)));
          q += Ball(J0_(Index(i), Index(b))) * Ball(T_(Index(b), Index(j)));
        }
        P_.push_back(p);
        J0T_.push_back(q);
      }
    spread_ = Sqrt(spread).Upper();
    usable_ = std::isfinite(spread_) && spread_ < 0.5;
  }
  bool usable() const { return usable_; }

  struct Outcome {
    bool proven = false, refuted = false;
    int boxes = 0, proven_boxes = 0, outside = 0;
  };

  Outcome Prove(double inner_c, double c, int max_boxes) const {
    Outcome out;
    const Ball one_minus = Ball(1.0) - Ball(spread_), one_plus = Ball(1.0) + Ball(spread_);
    // Every w of the shell has (1 − s)|w|² ≤ wᵀGw ≤ c.
    const double half = std::nextafter(Sqrt(Ball(c) / one_minus).Upper(), kInfinity);
    struct Box {
      std::vector<double> lo, hi;
    };
    Box all{std::vector<double>(n_, -half), std::vector<double>(n_, half)};
    all.lo.insert(all.lo.end(), p_lower_.begin(), p_lower_.end());  // a robust loop: P ⊇ the ranges last
    all.hi.insert(all.hi.end(), p_upper_.begin(), p_upper_.end());
    std::vector<Box> pending{std::move(all)};
    while (!pending.empty()) {
      if (out.boxes >= max_boxes) return out;
      Box box = std::move(pending.back());
      pending.pop_back();
      ++out.boxes;
      Ball low(0.0), high(0.0);
      for (std::size_t k = 0; k < n_; ++k) {
        const double lo = box.lo[k], hi = box.hi[k];
        const Ball near(lo > 0 ? lo : hi < 0 ? -hi : 0.0), far(std::max(-lo, hi));
        low += near * near;
        high += far * far;
      }
      if ((low * one_minus).Lower() > c || (high * one_plus).Upper() < inner_c) {
        ++out.outside;
        continue;
      }
      bool refuted = false;
      std::vector<double> share;
      if (Bound(box, inner_c, c, one_minus, one_plus, &refuted, &share)) {
        ++out.proven_boxes;
        continue;
      }
      if (refuted) {
        out.refuted = true;
        return out;
      }
      // Halve along the coordinate that carries the largest part of the bound (the widest when the
      // bound was not formed); a box that holds w = 0 along its widest coordinate of w when the
      // chosen one is less than an eighth as wide (h vanishes at the origin: such a box is left only
      // by cutting its part about the origin off into the inner ball).
      bool inner_part = true;  // the box holds w = 0
      for (std::size_t k = 0; k < n_; ++k) inner_part = inner_part && box.lo[k] <= 0 && box.hi[k] >= 0;
      std::size_t split = 0, widest = 0;
      for (std::size_t k = 1; k < n_ + np_; ++k) {
        const bool larger = share.size() == n_ + np_ ? share[k] > share[split]
                                                     : box.hi[k] - box.lo[k] > box.hi[split] - box.lo[split];
        if (larger) split = k;
        if (k < n_ && box.hi[k] - box.lo[k] > box.hi[widest] - box.lo[widest]) widest = k;
      }
      if (inner_part && box.hi[split] - box.lo[split] < 0.125 * (box.hi[widest] - box.lo[widest])) split = widest;
      const double middle = 0.5 * (box.lo[split] + box.hi[split]);
      if (!(middle > box.lo[split] && middle < box.hi[split])) return out;
      Box upper = box;
      box.hi[split] = middle;
      upper.lo[split] = middle;
      pending.push_back(std::move(upper));
      pending.push_back(std::move(box));
    }
    out.proven = true;
    return out;
  }

 private:
  static constexpr double kInfinity = std::numeric_limits<double>::infinity();
  static Eigen::Index Index(std::size_t i) { return static_cast<Eigen::Index>(i); }

  // f along z = z* + M T w for the parameters p (a robust loop), with the derivatives in w (the
  // seeds' gradients are the columns of MT), and in p too when the seed has n + n_p directions: a
  // Dual at a point, second-order jets over a box. In the moving form p ends with the shift ξ, and
  // z = z* + Mξ + MTw (the gradient along ξ_l is M's column l).
  template <class Jet>
  static constexpr bool kJet = requires(Jet t) { t.grad; };
  template <class Jet>
  static Ball& ValueOf(Jet& t) {
    if constexpr (kJet<Jet>) return t.value;
    else return t;
  }
  template <class Jet>
  std::vector<Jet> AlongW(const BallVector& w, const BallVector& p, Jet seed) const {
    std::vector<Jet> z;
    for (std::size_t a = 0; a < nz_; ++a) {
      Jet t = seed;
      ValueOf(t) = z_star_[a];
      for (std::size_t j = 0; j < n_; ++j) {
        if (IsStructuralZero(MT_[a * n_ + j])) continue;
        ValueOf(t) += MT_[a * n_ + j] * w[j];
        if constexpr (kJet<Jet>) t.grad[j] = MT_[a * n_ + j];
      }
      for (std::size_t l = n_ranges_; l < np_; ++l) {  // (Mξ)_a
        const double weight = M_(Index(a), Index(l - n_ranges_));
        if (weight == 0) continue;
        ValueOf(t) += Ball(weight) * p[l];
        if constexpr (kJet<Jet>) {
          if (t.grad.size() == n_ + np_) t.grad[n_ + l] = Ball(weight);
        }
      }
      z.push_back(std::move(t));
    }
    if (np_ == 0) return loop_.f.Evaluate(z, seed);
    for (std::size_t j = 0; j < n_ranges_; ++j) {
      Jet t = seed;
      ValueOf(t) = p[j];
      if constexpr (kJet<Jet>) {
        if (t.grad.size() == n_ + np_) t.grad[n_ + j] = Ball(1.0);
      }
      z.push_back(std::move(t));
    }
    return loop_.f_uncertain.Evaluate(z, seed);
  }

  // True when h ≤ 0 is proven on the box; *refuted when h > 0 at its centre, inside the shell.
  // In w: h = Σ λ′_k w_k² + p, p(w) = wᵀDw + 2wᵀP r(w), P = TᵀR, r = g − J₀Tw, ΔJ = ∂g/∂w − J₀T:
  //   ∇p = 2Dw + 2P r + 2ΔJᵀPᵀw,   ∇²p = 2D + 2(PΔJ + ΔJᵀPᵀ) + 2Σ_i (Pᵀw)_i ∇²g_i.
  template <class Box>
  bool Bound(const Box& box, double inner_c, double c, const Ball& one_minus, const Ball& one_plus, bool* refuted,
             std::vector<double>* share) const {
    BallVector Wm, W, Pm, P;
    std::vector<Ball> radius, p_radius;
    for (std::size_t k = 0; k < n_ + np_; ++k) {
      const Ball lo(box.lo[k]), hi(box.hi[k]);
      (k < n_ ? Wm : Pm).push_back((lo + hi) * Ball(0.5));
      (k < n_ ? W : P).push_back(Ball::Union(lo, hi));
      (k < n_ ? radius : p_radius).push_back((hi - lo) * Ball(0.5));
    }
    const Ball zero(0.0);
    // At the centre: g = f(z* + MTw_m; p) − f(z*; p) and ∂g/∂w. A robust loop over the parameter
    // sub-box P: g by the mean-value form in p about its centre p_m,
    // g ∈ g(w_m; p_m) + (∂f/∂p(z* + MTw_m; P) − ∂f/∂p(z*; P))(P − p_m), and ∂g/∂w over (w_m, P).
    const BallVector origin(n_, zero);
    const std::vector<Ball> at_centre = AlongW(Wm, Pm, zero), at_star = AlongW(origin, Pm, zero);
    const std::vector<Dual<Ball>> centre = AlongW(Wm, P, Dual<Ball>{zero, BallVector(n_ + np_, zero)});
    BallVector gm(n_, zero), dg_dp(n_ * np_, zero);
    for (std::size_t i = 0; i < n_; ++i) gm[i] = at_centre[i] - at_star[i];
    if (np_ > 0) {
      const std::vector<Dual<Ball>> star = AlongW(origin, P, Dual<Ball>{zero, BallVector(n_ + np_, zero)});
      for (std::size_t i = 0; i < n_; ++i)
        for (std::size_t j = 0; j < np_; ++j) {
          dg_dp[i * np_ + j] = centre[i].grad[n_ + j] - star[i].grad[n_ + j];
          gm[i] += dg_dp[i * np_ + j] * Ball::Union(-p_radius[j], p_radius[j]);
        }
    }
    BallVector rm = gm, PtW(n_, zero), Pg(n_, zero);
    for (std::size_t i = 0; i < n_; ++i)
      for (std::size_t j = 0; j < n_; ++j) {
        rm[i] -= J0T_[i * n_ + j] * Wm[j];
        PtW[i] += P_[j * n_ + i] * Wm[j];  // (Pᵀw)_i = (Re)_i
      }
    Ball hm = zero;
    for (std::size_t k = 0; k < n_; ++k) {
      Ball s = zero;
      for (std::size_t i = 0; i < n_; ++i) s += P_[k * n_ + i] * gm[i];
      Ball gw = zero;
      for (std::size_t l = 0; l < n_; ++l) gw += G_[k * n_ + l] * Wm[l];
      hm += Wm[k] * (Ball(2.0) * s + Ball(kappa_) * gw);
    }
    if (!hm.IsFinite()) return false;
    Ball level(0.0);
    for (const Ball& w : Wm) level += w * w;
    if (hm.Lower() > 0 && (level * one_minus).Lower() >= inner_c && (level * one_plus).Upper() <= c) {
      *refuted = true;
      return false;
    }
    std::vector<double> part(n_ + np_, 0.0);
    for (std::size_t j = 0; j < np_; ++j) {  // the parameter's part of h's range at w_m: |2(Re_m)ᵀ ∂g/∂p_j| r_j
      Ball s = zero;
      for (std::size_t i = 0; i < n_; ++i) s += Ball(2.0) * PtW[i] * dg_dp[i * np_ + j];
      part[n_ + j] = (Ball(s.MagnitudeUpper()) * p_radius[j]).Upper();
    }
    BallVector grad(n_, zero);
    for (std::size_t k = 0; k < n_; ++k) {
      Ball s = zero;
      for (std::size_t l = 0; l < n_; ++l) s += D_[k * n_ + l] * Wm[l];
      for (std::size_t i = 0; i < n_; ++i) {
        s += P_[k * n_ + i] * rm[i];
        s += (centre[i].grad[k] - J0T_[i * n_ + k]) * PtW[i];
      }
      grad[k] = Ball(2.0) * s;
    }
    // Over the box: ∂g/∂w and ∇²g_i.
    const std::size_t packed = n_ * (n_ + 1) / 2;
    const std::vector<Taylor2<Ball>> jets =
        AlongW(W, P, Taylor2<Ball>{zero, BallVector(n_, zero), BallVector(packed, zero)});
    BallVector PtWbox(n_, zero), dJ(n_ * n_, zero);
    for (std::size_t i = 0; i < n_; ++i)
      for (std::size_t j = 0; j < n_; ++j) {
        PtWbox[i] += P_[j * n_ + i] * W[j];
        dJ[i * n_ + j] = jets[i].grad[j] - J0T_[i * n_ + j];
      }
    std::vector<double> diagonal(n_, 0.0);
    Ball bound = hm;
    for (std::size_t k = 0; k < n_; ++k)
      for (std::size_t l = k; l < n_; ++l) {
        Ball entry = Ball(2.0) * (D_[k * n_ + l] + D_[l * n_ + k]) * Ball(0.5);
        Ball s = zero;
        for (std::size_t i = 0; i < n_; ++i) {
          s += P_[k * n_ + i] * dJ[i * n_ + l] + P_[l * n_ + i] * dJ[i * n_ + k];
          s += PtWbox[i] * jets[i].hess[Taylor2<Ball>::Index(k, l, n_)];
        }
        entry += Ball(2.0) * s;
        if (!entry.IsFinite()) return false;
        if (k == l) diagonal[k] = entry.Upper();
        else {
          const Ball term = Ball(entry.MagnitudeUpper()) * radius[k] * radius[l];  // both (k, l) and (l, k), halved
          bound += term;
          part[k] += 0.5 * term.Upper(), part[l] += 0.5 * term.Upper();
        }
      }
    for (std::size_t k = 0; k < n_; ++k) {
      if (!grad[k].IsFinite()) return false;
      bound -= weight_[k] * Wm[k] * Wm[k];
      // sup over |t| ≤ r of a(m + t)² + b t + c t² (a = sup λ′_k, b = mid ∇p_k, c = ½ sup ∇²p_kk),
      // plus the gradient's radius times r.
      const double a = weight_[k].Upper(), m = Wm[k].Mid(), b = grad[k].Mid(), c2 = 0.5 * diagonal[k];
      const double rk = radius[k].Upper();
      const Ball A(a), Mk(m), B(b), C(c2), Rk(rk);
      const auto phi = [&](const Ball& t) { return A * (Mk + t) * (Mk + t) + B * t + C * t * t; };
      double sup;
      if ((A + C).Upper() < 0) {  // provably concave
        const Ball t(std::clamp(-(2.0 * a * m + b) / (2.0 * (a + c2)), -rk, rk));
        const Ball slope = Ball(2.0) * A * (Mk + t) + B + Ball(2.0) * C * t;
        sup = (phi(t) + Ball(std::max((slope * (-Rk - t)).Upper(), (slope * (Rk - t)).Upper()))).Upper();
      } else {
        sup = std::max(phi(-Rk).Upper(), phi(Rk).Upper());
      }
      const Ball spread_k = Ball(std::max(grad[k].Upper() - b, b - grad[k].Lower())) * Rk;
      bound += Ball(sup) + spread_k;
      part[k] += sup - a * m * m + spread_k.Upper();
    }
    *share = std::move(part);
    return bound.Upper() <= 0;
  }

  const LoopUnderTest& loop_;
  // n_ranges_: the uncertain parameters (0: the nominal loop); np_: with the moving form's n shifts
  std::size_t n_, nz_, n_ranges_, np_;
  double kappa_;
  Eigen::MatrixXd R_, M_, J0_, T_;
  BallVector z_star_, weight_, D_;
  std::vector<double> p_lower_, p_upper_;  // the parameter box P (robust loops)
  BallVector MT_, P_, J0T_, G_;  // M·T (nz × n), P = TᵀR, J₀T and G = TᵀRT (n × n), row-major
  double spread_ = kInfinity;
  bool usable_ = false;
};

}  // namespace

bool ProveDecreaseShell(const LoopUnderTest& loop, const Eigen::MatrixXd& K, const Eigen::MatrixXd& R, double inner_c,
                        double c, double kappa, int max_boxes, std::string* detail, int* boxes) {
  if (boxes) *boxes = 0;
  std::ostringstream text;
  const std::string about = loop.moving() ? "z_e(p)" : "z*";
  text << "for every e with " << Digits6(inner_c) << " <= e'Re <= " << Digits6(c) << ": 2e'R(f(" << about << " + Me"
       << (loop.robust() ? "; p) - f(" + about + "; p)" : ") - f(z*)") << ") + (theta + phi') e'Re <= 0"
       << (loop.robust() ? " for every p in the box" : "")
       << (loop.moving() ? " (z_e(p) = z* + M xi, xi over the proven box of x_e(p) - x*)" : "");
  if (!(inner_c > 0 && c > inner_c && kappa > 0)) {
    *detail = text.str() + ": needs 0 < inner_c < c and theta + phi' > 0";
    return false;
  }
  const ShellProver prover(loop, K, R, kappa);
  if (!prover.usable()) {
    *detail = text.str() + ": no coordinates (R not positive definite in floating point, or f not finite at z*)";
    return false;
  }
  const ShellProver::Outcome out = prover.Prove(inner_c, c, max_boxes);
  if (boxes) *boxes = out.boxes;
  if (out.proven) {
    text << ", proven on " << out.proven_boxes << " sub-boxes in R-scaled coordinates (" << out.outside
         << " more miss the shell)";
  } else if (out.refuted) {
    text << ": refuted, h > 0 at a sub-box centre inside the shell";
  } else {
    text << ": not proven within " << max_boxes << " sub-boxes (" << out.proven_boxes << " proven, " << out.outside
         << " outside the shell)";
  }
  *detail = text.str();
  return out.proven;
}

}  // namespace stabilis::certify::verify::internal
