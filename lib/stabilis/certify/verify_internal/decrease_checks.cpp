// The verifier's proof of the direct decrease claim (design_checks.hpp, CheckDecrease; the
// mathematics is in certify/decrease_region.hpp). Independent of the designer's branch and bound:
// its own derivatives (Dual<Ball> forward mode over the spec's expression tree), Arb balls, its
// own subdivision and its own test of which sub-boxes miss Ω_c.
//
// Coordinates: the state error e itself, Ω_c = {eᵀRe ≤ c}, and the box around it the prover's B_c
// (e = Ty with T = L⁻ᵀ took 1.9x the sub-boxes on the cart-pole).
// Over a sub-box E = [lo, hi] of that box, z = z* + M·E in ball arithmetic (x_k = x*_k + E_k,
// u_j = u*_j − Σ_k K_jk E_k) with unit gradients in z gives a ball matrix that holds ∂f/∂z(z* + Me)
// for every e ∈ E, and RobustNFromJacobian with θ, φ′ for ψ, φ encloses
// N(e) = −(J(e)ᵀR + RJ(e) + (θ + φ′)R). A sub-box is proven by Rump's criterion on that enclosure,
// at the vertices of its Jacobian's varying entries (ProveByJacobianVertices), or by the centred
// form about its centre along each coordinate, states and parameters (ProveCentredOverStates; on
// the fuel cell with four ranges it proves the designer's level, 1.43x what the two first forms
// reach); otherwise it is halved along its widest coordinate. A sub-box misses Ω_c when
//   mᵀRm − 2|Rm|ᵀh > c   (m its centre, h its half-widths; eᵀRe = mᵀRm + 2(Rm)ᵀt + tᵀRt, tᵀRt ≥ 0),
// evaluated in ball arithmetic, lower end against c. Cost per sub-box: one Dual<Ball> evaluation
// of f in n + m directions, O(n³) ball operations and one Rump test.
// When ∂f/∂z depends on only k < n components of z (found by JacobianVariables), the subdivision
// runs in those k components instead (ReducedCoordinates): the other components take their whole
// range over Ω_c, so the claim proven is the same whichever components are chosen.
// Parameter ranges: f over (x, u, p), the parameters of the spec's box as more coordinates of each
// sub-box (after the states', subdivided with them, never tested against Ω_c), so the claim is
// proven for every p too. The moving form: every z is about the proven box of z_e(p)
// (LoopUnderTest::ZCentre), not tied to p (sound, looser), and w̄ has no constant term.
// A claim with inner_c > 0: the Jacobian condition on Ω_inner_c only, and the shell
// inner_c ≤ eᵀRe ≤ c by V̇ itself (decrease_shell_checks.cpp), after it.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "stabilis/certify/verify_internal/design_checks.hpp"
#include "stabilis/certify/verify_internal/jets.hpp"

namespace stabilis::certify::verify::internal {
namespace {

struct StateBox {
  std::vector<double> lo, hi;
};

// Provably no point y of the box has yᵀGy ≤ c (G as balls).
bool MissesTheEllipsoid(const StateBox& box, const BallMatrix& G, double c) {
  const std::size_t n = G.size();  // the state coordinates (the parameters' follow them)
  std::vector<Ball> mid, half;
  for (std::size_t k = 0; k < n; ++k) {
    mid.push_back((Ball(box.lo[k]) + Ball(box.hi[k])) * Ball(0.5));
    half.push_back((Ball(box.hi[k]) - Ball(box.lo[k])) * Ball(0.5));
  }
  Ball lower(0.0);
  for (std::size_t i = 0; i < n; ++i) {
    Ball row(0.0);
    for (std::size_t j = 0; j < n; ++j) row += G[i][j] * mid[j];
    lower += mid[i] * row - Ball(2.0) * Ball(row.MagnitudeUpper()) * half[i];
  }
  return lower.Lower() > c;
}

// ∂f/∂z over the ball values z (n + m of them) and the parameter balls p (one per parameter, f over
// (x, u, p)), or at the spec's nominal parameters (f) when p is empty: n rows of n + m ball entries.
BallMatrix JacobianAtValues(const LoopUnderTest& loop, const std::vector<Ball>& values, const std::vector<Ball>& p) {
  const std::size_t nz = values.size();
  const Ball zero(0.0);
  std::vector<Dual<Ball>> z;
  for (std::size_t a = 0; a < nz; ++a) {
    Dual<Ball> d{values[a], std::vector<Ball>(nz, zero)};
    d.grad[a] = Ball(1.0);
    z.push_back(std::move(d));
  }
  for (const Ball& q : p) z.push_back(Dual<Ball>{q, std::vector<Ball>(nz, zero)});
  const Dual<Ball> like{zero, std::vector<Ball>(nz, zero)};
  const std::vector<Dual<Ball>> rows = p.empty() ? loop.f.Evaluate(z, like) : loop.f_uncertain.Evaluate(z, like);
  BallMatrix J;
  for (const Dual<Ball>& row : rows) J.push_back(row.grad);
  return J;
}

// The parameter coordinates of a sub-box (those after the first `first`), as balls.
std::vector<Ball> ParametersOf(const StateBox& box, std::size_t first) {
  std::vector<Ball> p;
  for (std::size_t q = first; q < box.lo.size(); ++q) p.push_back(Ball::Union(Ball(box.lo[q]), Ball(box.hi[q])));
  return p;
}


// ∂f/∂z at the ball values z (J, n rows of n + m) and, per component a of (z, p), the slope of
// A_C = J_x − J_u K along it: S_a[i][b] = ∂²f_i/∂z_b∂w_a − Σ_j ∂²f_i/∂u_j∂w_a K_jb, w = (z, p); with
// parameter balls p, f over (x, u, p) (second-order jets in every component of w).
void ComponentSlopes(const LoopUnderTest& loop, const Eigen::MatrixXd& K, const std::vector<Ball>& z,
                     const std::vector<Ball>& p, BallMatrix* J, std::vector<BallMatrix>* S) {
  std::vector<Ball> values = z;
  values.insert(values.end(), p.begin(), p.end());
  const std::size_t d = values.size(), nz = z.size();
  const std::size_t n = static_cast<std::size_t>(K.cols());
  const Ball zero(0.0);
  const std::vector<Taylor2<Ball>> rows = JetsInEveryComponent(p.empty() ? loop.f : loop.f_uncertain, values);
  J->clear();
  for (const Taylor2<Ball>& row : rows) J->emplace_back(row.grad.begin(), row.grad.begin() + static_cast<std::ptrdiff_t>(nz));
  const auto H = [&](std::size_t i, std::size_t a, std::size_t b) -> const Ball& {
    return rows[i].hess[Taylor2<Ball>::Index(std::min(a, b), std::max(a, b), d)];
  };
  S->assign(d, BallMatrix(n, std::vector<Ball>(n, zero)));
  for (std::size_t w = 0; w < d; ++w) {
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t b = 0; b < n; ++b) {
        Ball entry = H(i, b, w);
        for (Eigen::Index j = 0; j < K.rows(); ++j) {
          const double gain = K(j, static_cast<Eigen::Index>(b));
          if (gain != 0) entry -= H(i, n + static_cast<std::size_t>(j), w) * Ball(gain);
        }
        (*S)[w][i][b] = std::move(entry);
      }
    }
  }
}

// z_c + M·e for ball values e of the state error (M = [I; −K]; z_c = z*, or the moving form's box
// of z_e(p)).
std::vector<Ball> ZOfError(const LoopUnderTest& loop, const Eigen::MatrixXd& K, const std::vector<Ball>& e) {
  const std::size_t n = static_cast<std::size_t>(K.cols());
  std::vector<Ball> values = loop.ZCentre(K);
  for (std::size_t a = 0; a < values.size(); ++a) {
    if (a < n) {
      values[a] += e[a];
    } else {
      for (std::size_t k = 0; k < n; ++k) {
        const double gain = K(static_cast<Eigen::Index>(a - n), static_cast<Eigen::Index>(k));
        if (gain != 0) values[a] -= Ball(gain) * e[k];
      }
    }
  }
  return values;
}

// ∂f/∂z over z_c + M·E (z_c = z*, or the moving form's box of z_e(p)) and the sub-box's parameters
// (a box with the state coordinates only: at the nominal parameters): n rows of n + m ball entries.
BallMatrix JacobianOverStates(const LoopUnderTest& loop, const Eigen::MatrixXd& K, const StateBox& box) {
  const std::size_t n = static_cast<std::size_t>(K.cols());
  std::vector<Ball> e;
  for (std::size_t k = 0; k < n; ++k) e.push_back(Ball::Union(Ball(box.lo[k]), Ball(box.hi[k])));
  return JacobianAtValues(loop, ZOfError(loop, K, e), ParametersOf(box, n));
}

// The centred form over a sub-box of (e, p) in the state coordinates (ProveCentredVertices), second
// order in its widths where the ball enclosure and the vertex form are first order: the slope of
// A_C along e_q is S_q − Σ_j K_jq S_{n+j} (z moves by M's column q), along p_r it is S_{n+m+r}. At
// most 10 directions (2^q vertices); false beyond.
bool ProveCentredOverStates(const LoopUnderTest& loop, const Eigen::MatrixXd& K, const StateBox& box,
                            const ClaimedCertificate& at) {
  const std::size_t n = static_cast<std::size_t>(K.cols()), m = static_cast<std::size_t>(K.rows());
  const std::size_t q = box.lo.size();  // n states, then the parameters
  if (q > 10) return false;
  std::vector<Ball> mid, over, half;
  for (std::size_t k = 0; k < q; ++k) {
    const Ball lo(box.lo[k]), hi(box.hi[k]);
    mid.push_back((lo + hi) * Ball(0.5));
    over.push_back(Ball::Union(lo, hi));
    half.push_back((hi - lo) * Ball(0.5));
  }
  const auto split = [](const std::vector<Ball>& w, std::size_t from, std::size_t to) {
    return std::vector<Ball>(w.begin() + static_cast<std::ptrdiff_t>(from), w.begin() + static_cast<std::ptrdiff_t>(to));
  };
  const auto along = [&](const std::vector<BallMatrix>& S) {
    std::vector<BallMatrix> dA;
    for (std::size_t k = 0; k < n; ++k) {
      BallMatrix slope = S[k];
      for (std::size_t j = 0; j < m; ++j) {
        const double gain = K(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(k));
        if (gain == 0) continue;
        for (std::size_t i = 0; i < n; ++i)
          for (std::size_t b = 0; b < n; ++b) slope[i][b] -= Ball(gain) * S[n + j][i][b];
      }
      dA.push_back(std::move(slope));
    }
    for (std::size_t r = n; r < q; ++r) dA.push_back(S[m + r]);  // S's index n + m + (r − n)
    return dA;
  };
  BallMatrix J_centre, ignored;
  std::vector<BallMatrix> S_centre, S_over;
  ComponentSlopes(loop, K, ZOfError(loop, K, split(mid, 0, n)), split(mid, n, q), &J_centre, &S_centre);
  ComponentSlopes(loop, K, ZOfError(loop, K, split(over, 0, n)), split(over, n, q), &ignored, &S_over);
  return ProveCentredVertices(RobustNFromJacobian(J_centre, K, at), along(S_centre), along(S_over), half, at.R);
}

// The components of z = (x, u) that ∂f/∂z depends on over B (the box of z over Ω_c): with every
// component spread over its range, a component that, pinned at z*, leaves every entry as wide
// (to 1e-9 relative) is left out; so is one that, spread alone, leaves every entry as narrow as at
// z*. A guess, not a proof: the reduced subdivision gives the left-out components their whole
// range B, so a wrong guess costs sub-boxes, never soundness.
std::vector<std::size_t> JacobianVariables(const LoopUnderTest& loop, const std::vector<Ball>& range) {
  const std::size_t nz = loop.z_star.size();
  std::vector<Ball> point;
  for (const Real& v : loop.z_star) point.push_back(v.ball());
  const std::vector<Ball>& p = loop.parameter_box;
  const BallMatrix J0 = JacobianAtValues(loop, point, p), J_all = JacobianAtValues(loop, range, p);
  const auto width = [](const Ball& b) { return b.Upper() - b.Lower(); };
  std::vector<std::size_t> used;
  for (std::size_t a = 0; a < nz; ++a) {
    std::vector<Ball> alone = point, pinned = range;
    alone[a] = range[a];
    pinned[a] = point[a];
    const BallMatrix J_alone = JacobianAtValues(loop, alone, p), J_pinned = JacobianAtValues(loop, pinned, p);
    bool depends = false;
    for (std::size_t i = 0; i < J0.size() && !depends; ++i)
      for (std::size_t b = 0; b < J0[i].size() && !depends; ++b) {
        const double scale = std::max(std::abs(J0[i][b].Mid()), std::abs(J_all[i][b].Mid()));
        depends = !(width(J_alone[i][b]) <= 4.0 * width(J0[i][b]) + 1e-12 * scale) ||
                  !(width(J_pinned[i][b]) >= (1 - 1e-9) * width(J_all[i][b]));
      }
    if (depends) used.push_back(a);
  }
  return used;
}

// Subdivision in the k < n components v = P e of z − z* that ∂f/∂z depends on (P the rows of
// M = [I; −K] for them): the image of Ω_c is {v : vᵀ(PR⁻¹Pᵀ)⁻¹v ≤ c}. Sub-boxes V of v:
//  * root: |v_a| ≤ the prover's half-width (a state) or GainReach (an input), both rigorous;
//  * ∂f/∂z over V: the components in V, every other component over its whole range over Ω_c
//    (`range`, the prover's BoxValues);
//  * V misses the image when, for a multiplier λ (any λ is sound; the one of the nearest point
//    in floating point is used), 2 min_{v∈V} λᵀv − gᵀR⁻¹g > c with g = Pᵀλ, because
//    eᵀRe ≥ 2λᵀPe − (Pᵀλ)ᵀR⁻¹(Pᵀλ) for every e (the square |R^½e − R^−½Pᵀλ|² ≥ 0).
class ReducedCoordinates {
 public:
  ReducedCoordinates(const LoopUnderTest& loop, const Eigen::MatrixXd& K, const Eigen::MatrixXd& R,
                     const RemainderProver& prover, double c, std::vector<std::size_t> used, std::vector<Ball> range)
      : loop_(loop), K_(K), prover_(prover), c_(c), used_(std::move(used)), range_(std::move(range)),
        centre_(loop.ZCentre(K)) {
    const Eigen::Index n = K.cols(), k = static_cast<Eigen::Index>(used_.size());
    P_ = Eigen::MatrixXd::Zero(k, n);
    for (Eigen::Index i = 0; i < k; ++i) {
      const std::size_t a = used_[static_cast<std::size_t>(i)];
      if (a < static_cast<std::size_t>(n)) P_(i, static_cast<Eigen::Index>(a)) = 1.0;
      else P_.row(i) = -K.row(static_cast<Eigen::Index>(a) - n);
    }
    if (k == 0) return;  // ∂f/∂z constant: nothing to subdivide in, the caller keeps e
    const Eigen::MatrixXd Q = P_ * R.ldlt().solve(P_.transpose());
    const Eigen::LLT<Eigen::MatrixXd> llt(0.5 * (Q + Q.transpose()));
    usable_ = llt.info() == Eigen::Success && Q.allFinite();
    if (usable_) {
      Q_inv_ = llt.solve(Eigen::MatrixXd::Identity(k, k));
      const Eigen::VectorXd d = llt.matrixLLT().diagonal();
      usable_ = Q_inv_.allFinite() && d.minCoeff() > 1e-6 * d.maxCoeff();  // P of full row rank, well conditioned
    }
    const std::vector<double> half = prover.BoxHalfWidths(c);
    for (std::size_t a : used_) {
      const double w = a < static_cast<std::size_t>(n) ? half[a] : prover.GainReach(static_cast<int>(a) - static_cast<int>(n), c);
      usable_ = usable_ && std::isfinite(w);
      root_.lo.push_back(-w);
      root_.hi.push_back(w);
    }
  }
  bool usable() const { return usable_; }
  const StateBox& root() const { return root_; }

  BallMatrix Jacobian(const StateBox& box) const {
    std::vector<Ball> values = range_;
    for (std::size_t i = 0; i < used_.size(); ++i) {
      const std::size_t a = used_[i];
      values[a] = centre_[a] + Ball::Union(Ball(box.lo[i]), Ball(box.hi[i]));
    }
    return JacobianAtValues(loop_, values, ParametersOf(box, used_.size()));
  }

  // The centred form over V (ProveCentredVertices), second order in V's widths where the ball
  // enclosure and the vertex form are first order: with v the k components and w the others,
  // J(v, w) = J(v_c, w) + Σ_q (v − v_c)_q ∂J/∂v_q(ξ, w) for each fixed w, the slopes enclosed over
  // V (and w over its range) by second-order jets of f in every component of z; the balls of
  // J(v_c, ·) and of the slopes at v_c cover w (they are thin when ∂f/∂z depends on v alone).
  bool ProveCentred(const StateBox& box, const ClaimedCertificate& at) const {
    const std::size_t k = used_.size();
    if (k == 0 || k > kMaxCentredComponents) return false;
    std::vector<Ball> centre = range_, over = range_, half;
    for (std::size_t i = 0; i < k; ++i) {
      const std::size_t a = used_[i];
      const Ball lo(box.lo[i]), hi(box.hi[i]);
      centre[a] = centre_[a] + (lo + hi) * Ball(0.5);
      over[a] = centre_[a] + Ball::Union(lo, hi);
      half.push_back((hi - lo) * Ball(0.5));
    }
    // The parameters, like the components not subdivided, as balls over the sub-box's range.
    const std::vector<Ball> p = ParametersOf(box, k);
    BallMatrix J_centre;
    std::vector<BallMatrix> dA_centre, dA_over;
    Slopes(centre, p, &J_centre, &dA_centre);
    BallMatrix ignored;
    Slopes(over, p, &ignored, &dA_over);
    return ProveCentredVertices(RobustNFromJacobian(J_centre, K_, at), dA_centre, dA_over, half, at.R);
  }

  bool Misses(const StateBox& box) const {
    const Eigen::Index k = static_cast<Eigen::Index>(used_.size()), n = K_.cols();
    Eigen::VectorXd mid(k), half(k);
    for (Eigen::Index i = 0; i < k; ++i) {
      mid(i) = 0.5 * (box.lo[static_cast<std::size_t>(i)] + box.hi[static_cast<std::size_t>(i)]);
      half(i) = 0.5 * (box.hi[static_cast<std::size_t>(i)] - box.lo[static_cast<std::size_t>(i)]);
    }
    const Eigen::VectorXd s = Q_inv_ * mid;
    const double nearest = s.dot(mid) - s.cwiseAbs().dot(half), size = s.dot(mid);
    if (!(nearest > 0 && size > 0)) return false;
    const Eigen::VectorXd lambda = (nearest / size) * s;
    Ball linear(0.0);
    for (Eigen::Index i = 0; i < k; ++i) {
      const double end = lambda(i) >= 0 ? box.lo[static_cast<std::size_t>(i)] : box.hi[static_cast<std::size_t>(i)];
      linear += Ball(lambda(i)) * Ball(end);
    }
    std::vector<Ball> g(static_cast<std::size_t>(n), Ball(0.0));
    for (Eigen::Index i = 0; i < k; ++i) {
      const std::size_t a = used_[static_cast<std::size_t>(i)];
      if (a < static_cast<std::size_t>(n)) {
        g[a] += Ball(lambda(i));
      } else {
        for (Eigen::Index j = 0; j < n; ++j) {
          const double gain = K_(static_cast<Eigen::Index>(a) - n, j);
          if (gain != 0) g[static_cast<std::size_t>(j)] -= Ball(lambda(i)) * Ball(gain);
        }
      }
    }
    return (Ball(2.0) * linear - prover_.RInverseForm(g)).Lower() > c_;
  }

 private:
  static constexpr std::size_t kMaxCentredComponents = 10;  // 2^k vertices

  // ∂f/∂z at the ball values z (J, n rows of n + m) and, per subdivided component v_q, the slope
  // of A_C along it (ComponentSlopes; with parameter ranges over the parameter balls p).
  void Slopes(const std::vector<Ball>& z, const std::vector<Ball>& p, BallMatrix* J, std::vector<BallMatrix>* dA) const {
    std::vector<BallMatrix> S;
    ComponentSlopes(loop_, K_, z, p, J, &S);
    dA->clear();
    for (std::size_t a : used_) dA->push_back(std::move(S[a]));
  }

  const LoopUnderTest& loop_;
  const Eigen::MatrixXd& K_;
  const RemainderProver& prover_;
  double c_;
  std::vector<std::size_t> used_;
  std::vector<Ball> range_;
  std::vector<Ball> centre_;  // z*, or the moving form's box of z_e(p)
  Eigen::MatrixXd P_, Q_inv_;
  StateBox root_;
  bool usable_ = false;
};

}  // namespace

bool CheckDecrease(const ClaimedCertificate& c, const DesignClaim& claim, const LoopUnderTest& loop,
                   const RemainderProver& prover, const VerifyOptions& options, bool subdivide, Checks* checks,
                   std::optional<int>* shell_boxes) {
  const Eigen::MatrixXd& K = claim.K;
  const ClaimedCertificate::Decrease& d = *c.decrease;
  const std::vector<std::string> fields = {"certificate.decrease.phi", "certificate.decrease.theta",
                                           "certificate.decrease.c", "certificate.R", "controller.K"};
  const bool finite = std::isfinite(d.phi) && std::isfinite(d.theta) && d.theta > 0 && std::isfinite(d.c) && std::isfinite(d.radius) && std::isfinite(d.w_bar) &&
                      std::isfinite(d.eta) && std::isfinite(d.ultimate_c) && std::isfinite(d.eps) && d.phi > 0 &&
                      d.c > 0 && d.w_bar >= 0 && d.radius >= 0 && std::isfinite(d.inner_c) && d.inner_c >= 0 &&
                      d.inner_c < d.c;
  checks->Fact("decrease: numbers", finite,
               finite ? "phi' = " + Digits17(d.phi) + " > 0, c = " + Digits17(d.c) + " > 0, every number finite"
                      : "phi', theta and c must be finite and > 0, w_bar, radius >= 0, 0 <= inner_c < c and every number "
                        "finite",
               Stage::kRegion, {"certificate.decrease"});
  if (!finite) return false;
  bool all = true;
  const auto fact = [&](std::string name, bool holds, std::string detail, std::vector<std::string> names) {
    checks->Fact(std::move(name), holds, std::move(detail), Stage::kRegion, std::move(names));
    all = all && holds;
  };
  const Rational theta = Q(d.theta), r_lo = Q(c.lambda_min_R), r_hi = Q(c.lambda_max_R), phi = Q(d.phi);
  const Rational w = Q(d.w_bar), eta = Q(d.eta), level = Q(d.c);
  const Rational eta_needed = r_hi * w * w / theta;
  fact("decrease: eta >= lambda_max(R) w_bar^2 / theta", eta_needed <= eta,
       "needs " + Digits6(eta_needed.ToDoubleApproximation()) + ", claimed " + Digits17(d.eta),
       {"certificate.decrease.eta", "certificate.decrease.w_bar", "certificate.decrease.theta"});
  fact("decrease: eta < phi' c (Omega_c is invariant)", eta < phi * level,
       "eta/(phi' c) = " + Digits17((eta / (phi * level)).ToDoubleApproximation()) + " (exact rationals)",
       {"certificate.decrease.eta", "certificate.decrease.c"});
  fact("decrease: eta / phi' <= ultimate_c", eta / phi <= Q(d.ultimate_c),
       "needs " + Digits6((eta / phi).ToDoubleApproximation()) + ", claimed " + Digits17(d.ultimate_c),
       {"certificate.decrease.ultimate_c"});
  fact("decrease: eps >= eta / (lambda_min(R) phi')", eta / (r_lo * phi) <= Q(d.eps),
       "needs " + Digits6((eta / (r_lo * phi)).ToDoubleApproximation()) + ", claimed " + Digits17(d.eps),
       {"certificate.decrease.eps"});
  fact("decrease: radius^2 lambda_max(R) <= c", Q(d.radius) * Q(d.radius) * r_hi <= level,
       "the ball of radius " + Digits6(d.radius) + " lies in Omega_c", {"certificate.decrease.radius"});

  const DeltaEnclosure disturbance = prover.DisturbanceBound(d.c);
  const bool covered = disturbance.bounded && disturbance.value <= d.w_bar;
  checks->Add("decrease: w_bar >= residual and disturbance terms over Omega_c",
              covered ? Outcome::kProven : Outcome::kUnproven,
              (disturbance.bounded ? "the verifier's bound " + Digits6(disturbance.value) + " (" + disturbance.detail +
                                         "), claimed " + Digits17(d.w_bar)
                                   : disturbance.detail),
              Stage::kRegion, {"certificate.decrease.w_bar", "certificate.decrease.c"});
  all = all && covered;
  // The decrease region is larger than the Rubio route's: the law must stay unclipped on it too.
  const bool unclipped = CheckLawWithinInputBounds(claim, prover, d.c, "the decrease region", "certificate.decrease.c", checks);
  all = all && unclipped;
  if (!all || !subdivide) {
    checks->Add("decrease: the Jacobian condition over Omega_c", Outcome::kUnproven,
                "not attempted: an earlier check of the document failed", Stage::kRegion, fields);
    return false;
  }

  // −(J(e)ᵀR + RJ(e) + (θ + φ′)R) ≻ 0 on Ω_c, by subdivision of the box around it
  // (RobustNFromJacobian forms ψ + φ: θ and φ′ stand in for them).
  // With a shell (inner_c > 0) the Jacobian condition is claimed on Ω_inner_c only.
  const double jacobian_c = d.inner_c > 0 ? d.inner_c : d.c;
  ClaimedCertificate at = c;
  at.psi = d.theta;
  at.phi = d.phi;
  // In the state coordinates themselves: halving them shrinks the Jacobian's enclosure fastest.
  const Eigen::Index n = c.R.rows();
  BallMatrix G(static_cast<std::size_t>(n), std::vector<Ball>(static_cast<std::size_t>(n), Ball(0.0)));
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) G[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] = Ball(c.R(i, j));
  StateBox root;
  for (double wk : prover.BoxHalfWidths(jacobian_c)) root.lo.push_back(-wk), root.hi.push_back(wk);
  // e = 0 is in Ω_c: N(0) = S′ − φ′R, where a φ′ beyond what R certifies is refuted at once. With
  // ranges at the nominal parameters, which are in the box (an enclosure over the box that is not
  // positive refutes nothing); not in the moving form, where e = 0 is z_e(p0), known as a box only.
  if (!loop.moving()) {
    StateBox origin;
    origin.lo.assign(static_cast<std::size_t>(n), 0.0);
    origin.hi.assign(static_cast<std::size_t>(n), 0.0);
    // (`origin` has no parameter coordinates: at the nominal parameters; z_c = z* out of the moving form.)
    const DefinitenessResult at_origin = ProveBallMatrixPositive(RobustNFromJacobian(JacobianOverStates(loop, K, origin), K, at));
    if (at_origin.outcome == Outcome::kDisproven) {
      checks->Add("decrease: the Jacobian condition over Omega_c", Outcome::kDisproven,
                  "-(A_C^T R + R A_C + (theta + phi')R) is not positive definite at e = 0" +
                      std::string(loop.robust() ? " and the nominal parameters: " : ": ") + at_origin.detail,
                  Stage::kRegion, fields);
      return false;
    }
  }
  // Fewer coordinates when ∂f/∂z depends on fewer than n components of z (the cart-pole's on θ,
  // θ' and F; a spring chain's on the positions): the same claim, sub-boxes of lower dimension.
  const std::vector<Ball> range = prover.BoxValues(jacobian_c);
  const std::vector<std::size_t> used = JacobianVariables(loop, range);
  const ReducedCoordinates reduced(loop, K, c.R, prover, jacobian_c, used, range);
  const bool reduce = used.size() < static_cast<std::size_t>(n) && reduced.usable();
  if (reduce) root = reduced.root();
  // The parameters last, over the spec's box (LoopUnderTest::parameter_box ⊇ each range).
  for (const Ball& q : loop.parameter_box) root.lo.push_back(q.Lower()), root.hi.push_back(q.Upper());
  std::vector<StateBox> pending{root};
  int examined = 0, proven = 0, outside = 0;
  bool bounded = true;
  while (!pending.empty() && examined < options.decrease_max_boxes) {
    StateBox box = std::move(pending.back());
    pending.pop_back();
    ++examined;
    if (reduce ? reduced.Misses(box) : MissesTheEllipsoid(box, G, jacobian_c)) {
      ++outside;
      continue;
    }
    const BallMatrix J = reduce ? reduced.Jacobian(box) : JacobianOverStates(loop, K, box);
    for (const auto& row : J)
      for (const Ball& entry : row) bounded = bounded && entry.IsFinite();
    if (ProveBallMatrixPositive(RobustNFromJacobian(J, K, at)).proven() || ProveByJacobianVertices(J, K, at) ||
        (reduce ? reduced.ProveCentred(box, at) : ProveCentredOverStates(loop, K, box, at))) {
      ++proven;
      continue;
    }
    std::size_t split = 0;
    double widest = -1;
    for (std::size_t k = 0; k < box.lo.size(); ++k) {
      const double relative = (box.hi[k] - box.lo[k]) / (root.hi[k] - root.lo[k]);
      if (relative > widest) widest = relative, split = k;
    }
    const double middle = 0.5 * (box.lo[split] + box.hi[split]);
    if (!(middle > box.lo[split] && middle < box.hi[split])) {
      pending.push_back(std::move(box));  // cannot be split further: stays unproven
      break;
    }
    StateBox upper = box;
    box.hi[split] = middle;
    upper.lo[split] = middle;
    pending.push_back(std::move(upper));
    pending.push_back(std::move(box));
  }
  std::string coordinates;
  if (reduce) {
    for (std::size_t a : used) {
      coordinates += (coordinates.empty() ? "" : ", ") +
                     (a < static_cast<std::size_t>(n) ? claim.states[a] : claim.inputs[a - static_cast<std::size_t>(n)]);
    }
    coordinates = " (subdivided in the " + std::to_string(used.size()) + " components of z that df/dz depends on: " +
                  coordinates + ")";
  }
  const std::string about = loop.moving() ? "z_e(p) + Me" : "z* + Me";
  const std::string statement =
      "for every e in Omega_c = {e'Re <= " + Digits6(jacobian_c) + "}" + (loop.robust() ? " and every p in the box" : "") +
      ": -(J(e)^T R + R J(e) + (theta + phi')R) > 0, J(e) = df/dz(" + about + ") M" + coordinates;
  std::ostringstream text;
  if (pending.empty()) {
    text << statement << ", proven on " << proven << " sub-boxes (" << outside << " more lie outside Omega_c)";
  } else {
    text << statement << ": not proven within decrease_max_boxes = " << options.decrease_max_boxes << " sub-boxes ("
         << proven << " proven, " << outside << " outside Omega_c"
         << (bounded ? "" : "; an enclosure of df/dz is unbounded: a pole or a domain boundary in the box") << ")";
  }
  checks->Add("decrease: the Jacobian condition over Omega_c", pending.empty() ? Outcome::kProven : Outcome::kUnproven,
              text.str(), Stage::kRegion, fields);
  if (!(d.inner_c > 0)) return all && pending.empty();
  // The shell inner_c ≤ eᵀRe ≤ c by V̇ itself, with κ ≥ θ + φ′ (rounded up: a larger κ asks more).
  std::string detail = "not attempted: the Jacobian condition on the inner level is not proven";
  bool shell = false;
  if (pending.empty()) {
    const double kappa = std::nextafter(d.theta + d.phi, std::numeric_limits<double>::infinity());
    int boxes = 0;
    shell = ProveDecreaseShell(loop, K, c.R, d.inner_c, d.c, kappa,
                               options.DecreaseShellBoxesFor(static_cast<int>(K.cols())), &detail, &boxes);
    *shell_boxes = boxes;
  }
  checks->Add("decrease: V' <= -phi' V + eta on the shell beyond the Jacobian condition",
              shell ? Outcome::kProven : Outcome::kUnproven, detail, Stage::kRegion,
              {"certificate.decrease.inner_c", "certificate.decrease.c", "certificate.decrease.theta",
               "certificate.decrease.phi", "certificate.R", "controller.K"});
  return all && pending.empty() && shell;
}

}  // namespace stabilis::certify::verify::internal
