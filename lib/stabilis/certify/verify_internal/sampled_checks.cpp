// The verifier's proof of the sampled certificate (certify/sampled_certificate.hpp gives the
// mathematics): its own A, B (loop_under_test.cpp), a rigorous enclosure of the zero-order hold
// by Arb's arb_mat_exp of the augmented matrix, the contraction and the logarithmic norm by
// Rump's definiteness criterion on ball matrices, and its own enclosures of f and of the Hessians
// over the hold's box (Taylor2<Ball>), never the designer's.
#include <arb_mat.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "stabilis/certify/verify_definiteness.hpp"
#include "stabilis/certify/verify_internal/design_checks.hpp"
#include "stabilis/certify/verify_internal/jets.hpp"

namespace stabilis::certify::verify::internal {
namespace {

double Up(double x) { return std::nextafter(x, std::numeric_limits<double>::infinity()); }

BallMatrix Zeros(std::size_t rows, std::size_t cols) { return BallMatrix(rows, std::vector<Ball>(cols, Ball(0.0))); }

BallMatrix Multiply(const BallMatrix& X, const BallMatrix& Y) {
  BallMatrix Z = Zeros(X.size(), Y.front().size());
  for (std::size_t i = 0; i < X.size(); ++i)
    for (std::size_t k = 0; k < Y.size(); ++k) {
      if (arb_is_zero(X[i][k].get())) continue;
      for (std::size_t j = 0; j < Y[k].size(); ++j) Z[i][j] += X[i][k] * Y[k][j];
    }
  return Z;
}

BallMatrix FromDoubles(const Eigen::MatrixXd& M) {
  BallMatrix out = Zeros(static_cast<std::size_t>(M.rows()), static_cast<std::size_t>(M.cols()));
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    for (Eigen::Index j = 0; j < M.cols(); ++j) out[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] = Ball(M(i, j));
  return out;
}

// exp([A B; 0 0] Tₛ) enclosed; returns Φ = e^(ATₛ) − ΓBK as balls.
BallMatrix EnclosePhi(const LoopUnderTest& loop, const Eigen::MatrixXd& K, double Ts, bool* finite) {
  const auto n = static_cast<slong>(loop.lin.J.size());
  const auto m = static_cast<slong>(K.rows());
  arb_mat_t M, E;
  arb_mat_init(M, n + m, n + m);
  arb_mat_init(E, n + m, n + m);
  const Ball T(Ts);
  for (slong i = 0; i < n; ++i)
    for (slong a = 0; a < n + m; ++a) {
      const Ball entry = loop.lin.J[static_cast<std::size_t>(i)][static_cast<std::size_t>(a)].ball() * T;
      arb_set(arb_mat_entry(M, i, a), entry.get());
    }
  arb_mat_exp(E, M, kBallPrecision);
  BallMatrix Phi = Zeros(static_cast<std::size_t>(n), static_cast<std::size_t>(n));
  *finite = true;
  for (slong i = 0; i < n; ++i)
    for (slong k = 0; k < n; ++k) {
      Ball v;
      arb_set(v.get(), arb_mat_entry(E, i, k));
      for (slong j = 0; j < m; ++j) {
        if (K(j, k) == 0) continue;
        Ball g;
        arb_set(g.get(), arb_mat_entry(E, i, n + j));
        v -= g * Ball(K(j, k));
      }
      *finite = *finite && v.IsFinite();
      Phi[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)] = std::move(v);
    }
  arb_mat_clear(M);
  arb_mat_clear(E);
  return Phi;
}

// The verifier's own ζ̄ over the hold from Ω_c with the excursion r, or +inf when the a-priori
// enclosure Tₛ (sup_E |f_k| + d̄_x) ≤ r_k fails for some k (then *detail names it).
struct HoldBound {
  double zeta_bar = std::numeric_limits<double>::infinity();
  bool enclosure_holds = false;
  std::string detail;
};

class HoldProver {
 public:
  HoldProver(const LoopUnderTest& loop, const RemainderProver& prover, double Ts, int m)
      : loop_(loop), prover_(prover), Ts_(Ts), n_(static_cast<int>(loop.lin.J.size())), m_(m) {
    const DisturbanceBounds& d = loop.disturbances;
    du_ = Up(d.input_norm);
    for (double v : d.input) du_ = std::max(du_, Up(v));
    dx_norm_ = Up(d.state_norm);
    if (!d.state.empty()) {
      Ball s(0.0);
      for (double v : d.state) s += Square(Ball(Up(v)));
      dx_norm_ = std::max(dx_norm_, Sqrt(s).Upper());
    }
    dx_.assign(static_cast<std::size_t>(n_), Up(d.state_norm));
    for (std::size_t k = 0; k < d.state.size() && k < dx_.size(); ++k) dx_[k] = std::min(dx_[k], Up(d.state[k]));
    Ball b(0.0);
    for (int i = 0; i < n_; ++i)
      for (int j = 0; j < m_; ++j) b += Square(loop.lin.J[static_cast<std::size_t>(i)][static_cast<std::size_t>(n_ + j)].ball());
    b_frobenius_ = Sqrt(b).Upper();
    // Parameter ranges: the plant over the spec's box P (f over (x, u, p)); ζ then carries
    // ‖f(x*, u*; p)‖ and the first-order departure |∂f/∂z(z*; P) − [A B]| from the nominal A, B.
    if (loop.robust()) {
      std::vector<Ball> at;
      for (const Real& value : loop.z_star) at.push_back(value.ball());
      at.insert(at.end(), loop.parameter_box.begin(), loop.parameter_box.end());
      const std::vector<Taylor2<Ball>> jets = JetsInEveryComponent(loop.f_uncertain, at);
      Ball offset(0.0);
      departure_.assign(static_cast<std::size_t>(n_), std::vector<double>(static_cast<std::size_t>(n_ + m_), 0.0));
      for (int i = 0; i < n_; ++i) {
        offset += Square(Ball(jets[static_cast<std::size_t>(i)].value.MagnitudeUpper()));
        for (int a = 0; a < n_ + m_; ++a) {
          const Ball d = jets[static_cast<std::size_t>(i)].grad[static_cast<std::size_t>(a)] -
                         loop.lin.J[static_cast<std::size_t>(i)][static_cast<std::size_t>(a)].ball();
          departure_[static_cast<std::size_t>(i)][static_cast<std::size_t>(a)] = d.MagnitudeUpper();
        }
      }
      residual_ = Sqrt(offset).Upper();
    } else {
      residual_ = prover.ResidualNormUpper();
    }
  }

  // f (nominal), or f over (x, u, p) with the spec's box appended to z.
  std::vector<Ball> F(const std::vector<Ball>& z) const {
    if (!loop_.robust()) return loop_.f.Evaluate(z, Ball(0.0));
    std::vector<Ball> zp = z;
    zp.insert(zp.end(), loop_.parameter_box.begin(), loop_.parameter_box.end());
    return loop_.f_uncertain.Evaluate(zp, Ball(0.0));
  }

  // Box of the hold from Ω_c with excursion r: x* + (h + r), u* + (g + d_u).
  std::vector<Ball> Box(double c, const std::vector<double>& r) const {
    const std::vector<double> h = prover_.BoxHalfWidths(c);
    std::vector<Ball> z;
    for (int k = 0; k < n_; ++k) z.push_back(loop_.z_star[static_cast<std::size_t>(k)].ball() + Ball::Around(0.0, Up(h[static_cast<std::size_t>(k)] + r[static_cast<std::size_t>(k)])));
    for (int j = 0; j < m_; ++j) z.push_back(loop_.z_star[static_cast<std::size_t>(n_ + j)].ball() + Ball::Around(0.0, Up(prover_.GainReach(j, c) + du_)));
    return z;
  }

  // Whether Tₛ (sup |f_k| + d̄_x,k) ≤ r_k on the box of (c, r); `need` gets the left sides.
  bool Encloses(double c, const std::vector<double>& r, std::vector<double>* need) const {
    const std::vector<Ball> f = F(Box(c, r));
    bool ok = true;
    need->assign(static_cast<std::size_t>(n_), 0.0);
    for (int k = 0; k < n_; ++k) {
      const Ball lhs = Ball(Ts_) * (Ball(f[static_cast<std::size_t>(k)].MagnitudeUpper()) + Ball(dx_[static_cast<std::size_t>(k)]));
      (*need)[static_cast<std::size_t>(k)] = lhs.Upper();
      if (!lhs.IsFinite() || !DefinitelyLessEqual(lhs, Ball(r[static_cast<std::size_t>(k)]))) ok = false;
    }
    return ok;
  }

  HoldBound Zeta(double c, const std::vector<double>& r) const {
    HoldBound out;
    std::vector<double> need;
    if (!Encloses(c, r, &need)) {
      out.detail = "the a-priori enclosure of the hold fails: Ts (sup|f| + d_x) exceeds the excursion";
      return out;
    }
    out.enclosure_holds = true;
    const std::size_t nz = static_cast<std::size_t>(n_ + m_);
    std::vector<Ball> box = Box(c, r);
    if (loop_.robust()) box.insert(box.end(), loop_.parameter_box.begin(), loop_.parameter_box.end());
    const std::size_t d = box.size();  // nz, and the parameters after z with ranges
    const std::vector<Taylor2<Ball>> jets = JetsInEveryComponent(loop_.robust() ? loop_.f_uncertain : loop_.f, box);
    const std::vector<double> h = prover_.BoxHalfWidths(c);
    std::vector<Ball> w;
    for (int k = 0; k < n_; ++k) w.emplace_back(Up(h[static_cast<std::size_t>(k)] + r[static_cast<std::size_t>(k)]));
    for (int j = 0; j < m_; ++j) w.emplace_back(Up(prover_.GainReach(j, c) + du_));
    Ball quad(0.0);
    for (int i = 0; i < n_; ++i) {
      Ball q(0.0);
      for (std::size_t a = 0; a < nz; ++a)
        for (std::size_t b = a; b < nz; ++b) {
          const Ball& H = jets[static_cast<std::size_t>(i)].hess[Taylor2<Ball>::Index(a, b, d)];
          q += (a == b ? Ball(0.5) : Ball(1.0)) * Ball(H.MagnitudeUpper()) * w[a] * w[b];
        }
      quad += Square(q);
    }
    Ball departure(0.0);  // ‖(∂f/∂z(z*; P) − [A B]) w‖, with ranges
    for (const std::vector<double>& row : departure_) {
      Ball sum(0.0);
      for (std::size_t a = 0; a < nz; ++a) sum += Ball(row[a]) * w[a];
      departure += Square(sum);
    }
    const Ball zeta = Ball(residual_) + Ball(b_frobenius_) * Ball(du_) + Sqrt(departure) + Sqrt(quad) + Ball(dx_norm_);
    if (zeta.IsFinite()) out.zeta_bar = zeta.Upper();
    else out.detail = "an enclosure of f or of its second derivatives over the hold's box is unbounded";
    return out;
  }

  // U(c) = (√λ_max g ζ̄/(1 − ρ))² with the stored λ_max, g, ρ and the verifier's ζ̄.
  Ball Attracted(double zeta, const ClaimedSampledCertificate& s) const {
    return Square(Sqrt(Ball(s.lambda_max_R)) * Ball(s.hold_gain) * Ball(zeta) / (Ball(1.0) - Ball(s.contraction)));
  }

 private:
  const LoopUnderTest& loop_;
  const RemainderProver& prover_;
  double Ts_;
  int n_, m_;
  double du_ = 0, dx_norm_ = 0, b_frobenius_ = 0;
  double residual_ = 0;  // ≥ ‖f(x*, u*)‖, over the box with ranges
  std::vector<double> dx_;
  std::vector<std::vector<double>> departure_;  // |∂f/∂z(z*; P) − [A B]| upper ends (ranges only)
};

}  // namespace

DefinitenessResult ProveBallMatrixPositive(const BallMatrix& X) {
  const auto n = static_cast<Eigen::Index>(X.size());
  Eigen::MatrixXd mid(n, n), rad(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) {
      const Ball s = (X[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] +
                      X[static_cast<std::size_t>(j)][static_cast<std::size_t>(i)]) *
                     Ball(0.5);
      mid(i, j) = s.Mid();
      rad(i, j) = (s - Ball(mid(i, j))).MagnitudeUpper();
    }
  mid = (0.5 * (mid + mid.transpose())).eval();  // exact: the entries are already symmetric
  return ProvePositiveDefiniteRigorous(mid, rad);
}

HoldBoundFunction MakeIndependentHoldBound(std::shared_ptr<const LoopUnderTest> loop, const Eigen::MatrixXd& K,
                                           const Eigen::MatrixXd& R, double r_lo, double sample_period) {
  auto prover = std::make_shared<const RemainderProver>(loop->f, loop->z_star, K, loop->A_C_used, R, r_lo,
                                                        loop->disturbances);
  auto hold = std::make_shared<const HoldProver>(*loop, *prover, sample_period, static_cast<int>(K.rows()));
  return [loop, prover, hold](double c, const std::vector<double>& r) {
    const HoldBound b = hold->Zeta(c, r);
    return std::pair<double, bool>{b.zeta_bar, b.enclosure_holds};
  };
}

bool CheckSampled(const model::PlantSpec& spec, const DesignClaim& claim, const LoopUnderTest& loop, Checks* checks) {
  const ClaimedSampledCertificate& s = *claim.sampled;
  const std::vector<std::string> all{"sampled_certificate"};
  const bool claims = s.certified || s.status == "certified";
  checks->Fact("sampled certificate status", s.certified == (s.status == "certified"),
               "status '" + s.status + "', certified " + (s.certified ? "true" : "false"), Stage::kInput,
               {"sampled_certificate.status", "sampled_certificate.certified"});
  if (!claims) return false;
  const int n = spec.n(), m = spec.m();
  const auto n_ = static_cast<Eigen::Index>(n);
  checks->Fact("sampled period", s.sample_period == claim.sample_period && s.sample_period > 0,
               "Ts = " + Digits17(s.sample_period) + " s is the controller's (" + Digits17(claim.sample_period) + " s)",
               Stage::kConsistency, {"sampled_certificate.sample_period", "limits.sample_period"});
  std::vector<double> numbers{s.psi, s.lambda_min_R, s.lambda_max_R, s.mu, s.contraction, s.log_norm, s.hold_gain,
                              s.zeta_bar, s.c, s.radius, s.attracting_c, s.ultimate_c, s.finite_time};
  numbers.insert(numbers.end(), s.excursion.begin(), s.excursion.end());
  numbers.insert(numbers.end(), s.chain.begin(), s.chain.end());
  numbers.insert(numbers.end(), s.final_box.begin(), s.final_box.end());
  const bool shaped = s.R.rows() == n_ && s.R.cols() == n_ && s.R.allFinite() &&
                      s.excursion.size() == static_cast<std::size_t>(n) && s.final_box.size() == static_cast<std::size_t>(n) &&
                      !s.chain.empty() &&
                      std::all_of(numbers.begin(), numbers.end(), [](double x) { return std::isfinite(x); }) &&
                      s.lambda_min_R > 0 && s.contraction >= 0 && s.contraction < 1 && s.hold_gain > 0 && s.c > 0 &&
                      s.zeta_bar >= 0 && s.sample_period > 0 && (s.R - s.R.transpose()).cwiseAbs().maxCoeff() == 0 &&
                      std::all_of(s.excursion.begin(), s.excursion.end(), [](double x) { return x >= 0; });
  checks->Fact("sampled certificate numbers", shaped,
               shaped ? "R is n x n and symmetric, 0 <= rho < 1, every number finite"
                      : "a malformed sampled certificate: sizes, symmetry of R, 0 <= rho < 1 or finiteness",
               Stage::kInput, all);
  if (!shaped || !(s.sample_period == claim.sample_period)) return true;
  bool excursions_ok = s.chain_excursion.size() == s.chain.size();
  for (const std::vector<double>& r : s.chain_excursion) {
    excursions_ok = excursions_ok && r.size() == static_cast<std::size_t>(n) &&
                    std::all_of(r.begin(), r.end(), [](double x) { return std::isfinite(x) && x >= 0; });
  }
  checks->Fact("sampled chain excursions", excursions_ok,
               excursions_ok ? "one finite excursion r >= 0 per level of the chain"
                             : "region.excursions needs one finite n-vector r >= 0 per level of the chain",
               Stage::kInput, {"sampled_certificate.region.excursions"});
  if (!excursions_ok) return true;
  const bool ends = s.chain.front() == s.c && s.chain.back() == s.attracting_c;
  checks->Fact("sampled chain's ends", ends,
               ends ? "the chain runs from c to attracting_c" : "the chain does not run from c to attracting_c",
               Stage::kInput,
               {"sampled_certificate.region.chain", "sampled_certificate.region.c", "sampled_certificate.region.attracting_c"});
  if (!ends) return true;

  // R ≻ 0 with r_lo ≤ λ(R) ≤ r_hi, μ ≥ r_hi / r_lo.
  const BallMatrix R = FromDoubles(s.R);
  BallMatrix lower = R, upper = Zeros(static_cast<std::size_t>(n), static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
    lower[i][i] -= Ball(s.lambda_min_R);
    for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) upper[i][j] = -R[i][j];
    upper[i][i] += Ball(s.lambda_max_R);
  }
  const DefinitenessResult lo = ProveBallMatrixPositive(lower), hi = ProveBallMatrixPositive(upper);
  checks->Add("sampled lambda_min(R) >= r_lo", lo.outcome, lo.detail, Stage::kSampled, {"sampled_certificate.lambda_min_R", "sampled_certificate.R"});
  checks->Add("sampled lambda_max(R) <= r_hi", hi.outcome, hi.detail, Stage::kSampled, {"sampled_certificate.lambda_max_R", "sampled_certificate.R"});
  checks->Fact("sampled mu >= r_hi / r_lo", Q(s.mu) * Q(s.lambda_min_R) >= Q(s.lambda_max_R),
               "mu = " + Digits17(s.mu), Stage::kSampled, {"sampled_certificate.mu"});

  // ρ² R − ΦᵀRΦ ≻ 0 with the verifier's own Φ.
  bool finite = false;
  const BallMatrix Phi = EnclosePhi(loop, claim.K, s.sample_period, &finite);
  BallMatrix PhiT = Zeros(static_cast<std::size_t>(n), static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i)
    for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) PhiT[i][j] = Phi[j][i];
  BallMatrix contraction = Multiply(PhiT, Multiply(R, Phi));
  const Ball rho2 = Square(Ball(s.contraction));
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i)
    for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) contraction[i][j] = rho2 * R[i][j] - contraction[i][j];
  const DefinitenessResult rho =
      finite ? ProveBallMatrixPositive(contraction)
             : DefinitenessResult{Outcome::kUnproven, Method::kRigorous, -1, std::nan(""), "exp(A Ts) could not be enclosed"};
  checks->Add("||Phi||_R <= rho (zero-order hold, Arb arb_mat_exp)", rho.outcome,
              "rho = " + Digits17(s.contraction) + ": " + rho.detail, Stage::kSampled, {"sampled_certificate.contraction", "sampled_certificate.R"});

  // ν I − (A + Aᵀ)/2 ≻ 0, and g ≥ ∫₀^Tₛ e^(νs) ds.
  BallMatrix lognorm = Zeros(static_cast<std::size_t>(n), static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i)
    for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j)
      lognorm[i][j] = -(loop.lin.J[i][j].ball() + loop.lin.J[j][i].ball()) * Ball(0.5) + (i == j ? Ball(s.log_norm) : Ball(0.0));
  const DefinitenessResult nu = ProveBallMatrixPositive(lognorm);
  checks->Add("log norm mu_2(A) < nu", nu.outcome, "nu = " + Digits17(s.log_norm) + ": " + nu.detail, Stage::kSampled,
              {"sampled_certificate.log_norm"});
  const Ball T(s.sample_period), v(s.log_norm);
  // (e^(νTₛ) − 1)/ν by Arb's expm1 (no cancellation for small νTₛ).
  Ball g = T;
  if (s.log_norm != 0) {
    Ball expm1;
    arb_expm1(expm1.get(), (v * T).get(), kBallPrecision);
    g = expm1 / v;
  }
  checks->Fact("hold gain >= integral of exp(nu s) over the period", DefinitelyLessEqual(g, Ball(s.hold_gain)),
               "proven integral <= " + Digits17(g.Upper()) + ", claimed " + Digits17(s.hold_gain), Stage::kSampled,
               {"sampled_certificate.hold_gain"});
  if (!lo.proven()) return true;

  // The hold from Ω_c: the stored excursion, the verifier's ζ̄, the invariance inequality.
  const RemainderProver prover(loop.f, loop.z_star, claim.K, loop.A_C_used, s.R, s.lambda_min_R, loop.disturbances);
  const HoldProver hold(loop, prover, s.sample_period, m);
  const HoldBound top = hold.Zeta(s.c, s.excursion);
  checks->Add("hold excursion", top.enclosure_holds ? Outcome::kProven : Outcome::kUnproven,
              top.enclosure_holds ? "Ts (sup |f| + d_x) <= r on the box around Omega_c widened by r" : top.detail,
              Stage::kSampled, {"sampled_certificate.excursion", "sampled_certificate.region.c"});
  checks->Add("zeta_bar >= sup |zeta| over the hold", top.zeta_bar <= s.zeta_bar ? Outcome::kProven : Outcome::kUnproven,
              "the verifier's zeta_bar <= " + Digits6(top.zeta_bar) +
                  (loop.robust() ? " over the spec's parameter box (the plant's departure from A, B included)" : "") +
                  ", claimed " + Digits6(s.zeta_bar) +
                  (top.detail.empty() ? "" : " (" + top.detail + ")"),
              Stage::kSampled, {"sampled_certificate.zeta_bar", "sampled_certificate.region.c"});
  // √λ_max g ζ̄ < (1 − ρ)√c ⟺ λ_max g² ζ̄² < (1 − ρ)² c, exact on the stored numbers.
  const Rational beta2 = Q(s.lambda_max_R) * Q(s.hold_gain) * Q(s.hold_gain) * Q(s.zeta_bar) * Q(s.zeta_bar);
  const Rational room = (Rational(1) - Q(s.contraction)) * (Rational(1) - Q(s.contraction)) * Q(s.c);
  checks->Fact("Omega_c invariant at the samples", beta2 < room,
               "lambda_max g^2 zeta_bar^2 " + std::string(beta2 < room ? "<" : ">=") + " (1 - rho)^2 c", Stage::kSampled,
               {"sampled_certificate.region.c", "sampled_certificate.zeta_bar"});
  checks->Fact("sampled radius", Q(s.radius) * Q(s.radius) * Q(s.lambda_max_R) <= Q(s.c),
               "radius^2 lambda_max <= c", Stage::kSampled, {"sampled_certificate.region.radius"});
  // The law within the input bounds on Ω_c.
  if (claim.has_limits) {
    bool inside = true;
    for (int j = 0; j < m; ++j) {
      const double reach = prover.GainReach(j, s.c);
      if (std::isfinite(claim.u_max(j)) && !DefinitelyLess(Ball(claim.u_star(j)) + Ball(reach), Ball(claim.u_max(j)))) inside = false;
      if (std::isfinite(claim.u_min(j)) && !DefinitelyLess(Ball(claim.u_min(j)), Ball(claim.u_star(j)) - Ball(reach))) inside = false;
    }
    checks->Add("sampled law within the input bounds on Omega_c", inside ? Outcome::kProven : Outcome::kUnproven,
                inside ? "u* - K e stays inside [u_min, u_max]" : "u* - K e may reach an input bound on Omega_c",
                Stage::kSampled, {"sampled_certificate.region.c", "limits.u_min", "limits.u_max"});
  }

  // The chain: every link c_j → c_{j+1} has U(c_j) < c_{j+1} < c_j with the verifier's ζ̄; the
  // number of samples per link gives the finite time; the final box and the ultimate level.
  bool links = true;
  std::string failure;
  Ball time(0.0);
  const Ball log_rho = Log(Ball(s.contraction));
  for (std::size_t j = 0; j + 1 < s.chain.size() && links; ++j) {
    const double cj = s.chain[j], next = s.chain[j + 1];
    // The stored excursion of the level, proven by the a-priori enclosure inside Zeta.
    const HoldBound b = hold.Zeta(cj, s.chain_excursion[j]);
    const Ball U = hold.Attracted(b.zeta_bar, s);
    if (!b.enclosure_holds) {
      links = false;
      failure = "level " + std::to_string(j) + ": its excursion does not enclose the hold (" + b.detail + ")";
      break;
    }
    if (!(next < cj) || !U.IsFinite() || !DefinitelyLess(U, Ball(next))) {
      links = false;
      failure = "link " + std::to_string(j + 1) + ": U(c_j) = " + Digits6(U.Upper()) + " is not below c_{j+1} = " + Digits6(next);
      break;
    }
    const Ball ratio = (Sqrt(Ball(next)) - Sqrt(U)) / (Sqrt(Ball(cj)) - Sqrt(U));
    const Ball samples = Log(ratio) / log_rho;
    time += Ball(std::ceil(samples.Upper())) * T;
  }
  checks->Add("sampled chain of levels", links ? Outcome::kProven : Outcome::kUnproven,
              links ? std::to_string(s.chain.size()) + " levels, each link with U(c_j) < c_{j+1}" : failure, Stage::kSampled,
              {"sampled_certificate.region.chain", "sampled_certificate.region.excursions"});
  if (!links) return true;
  checks->Fact("sampled finite time", time.IsFinite() && DefinitelyLessEqual(time, Ball(s.finite_time)),
               "proven T <= " + Digits6(time.Upper()) + " s, claimed " + Digits17(s.finite_time) + " s", Stage::kSampled,
               {"sampled_certificate.region.finite_time"});
  const HoldBound last = hold.Zeta(s.attracting_c, s.chain_excursion.back());
  const Ball U_last = hold.Attracted(last.zeta_bar, s);
  checks->Fact("sampled ultimate level", U_last.IsFinite() && DefinitelyLessEqual(U_last, Ball(s.ultimate_c)),
               "U(attracting_c) <= " + Digits6(U_last.Upper()) + ", claimed " + Digits6(s.ultimate_c), Stage::kSampled,
               {"sampled_certificate.region.ultimate_c", "sampled_certificate.region.excursions"});
  // final_box: the a-priori enclosure with r = final_box − h(attracting_c) holds on that box.
  const std::vector<double> h = prover.BoxHalfWidths(s.attracting_c);
  std::vector<double> r_box(static_cast<std::size_t>(n));
  bool box_ok = true;
  for (int k = 0; k < n; ++k) {
    r_box[static_cast<std::size_t>(k)] = (Ball(s.final_box[static_cast<std::size_t>(k)]) - Ball(h[static_cast<std::size_t>(k)])).Lower();
    if (!(r_box[static_cast<std::size_t>(k)] >= 0)) box_ok = false;
  }
  std::vector<double> need;
  box_ok = box_ok && hold.Encloses(s.attracting_c, r_box, &need);
  checks->Add("sampled final box, between samples too", box_ok ? Outcome::kProven : Outcome::kUnproven,
              box_ok ? "|e_k(t)| <= final_box_k for all t after finite_time"
                     : "final_box does not hold the box around Omega_attracting_c widened by the hold's excursion",
              Stage::kSampled, {"sampled_certificate.region.final_box"});
  return true;
}

}  // namespace stabilis::certify::verify::internal
