// The linear part of a robust certificate over the box P of the spec's parameter ranges
// (design_checks.hpp, CheckRobustLinear; the claim is stated in verify_design.hpp).
//
// Claim (L): for every p ∈ P,
//   N(p) = −(A_C(p)ᵀR + R A_C(p) + ψR) − φR ≻ 0,   A_C(p) = A(p) − B(p)K,  [A(p) B(p)] = ∂f/∂z(z*; p),
// with the stored z* = (x*, u*), K, R, ψ, φ. Then L = eᵀRe obeys L̇ ≤ −φL + λ_max δ̄²/ψ for every p,
// as in the nominal lemma. Method, a branch and bound over P:
//  * enclosure — over a sub-box Q ⊆ P, [A B](Q) by forward mode over balls (Dual<Ball>: z at the
//    stored point with unit gradients, p as the balls of Q with zero gradients), then A_C(Q) and
//    N(Q) by ball operations, so that every entry encloses N(p)'s for all p ∈ Q at once; Rump's
//    criterion (verify_definiteness.hpp) on its midpoint and radius proves N(p) ≻ 0 on all of Q.
//  * Jacobian vertices — when the enclosure alone does not prove it, J(p) for p ∈ Q lies in the box
//    of [A B](Q)'s ball entries, the convex hull of that box's vertices (each varying entry at an
//    end of its ball); N is affine in J and the positive definite cone is convex, so Rump's
//    criterion at every vertex (at most 2^10) proves N(p) ≻ 0 on Q without the enclosure's loss.
//  * bisection — a sub-box that is not proven is halved at the exact rational midpoint of the
//    parameter whose width is largest relative to its full range (the first on ties). Unproven
//    sub-boxes wait in a queue ordered by the smallest eigenvalue of their parent's midpoint
//    matrix, worst first, so that a false claim meets the region where it fails early.
//  * disproof — at each vertex of an unproven sub-box that is a point of P (its coordinates are
//    exact ends of the ranges or split points) where N(p) is not clearly positive definite in
//    floating point (λ_min of its midpoint ≤ 1e-6 of its largest entry), N(p) ≻ 0 is tested once: by exact LDLᵀ on the
//    exact rational N(p) when the data are rational (A_C(p) from LinearizeAt over Real) and the
//    options allow the exact path, otherwise by Rump's test on the point enclosure, whose
//    witness vector disproves it. A failure is REFUTED naming the vertex.
//  * budget — at most VerifyOptions::robust_max_boxes sub-boxes are examined; when they run out
//    without a disproof the check is NOT PROVEN.
// Cost per sub-box: one Dual<Ball> evaluation of f in n + m directions, O(n³) ball operations for
// N and one Rump test (n³/3 flops); per vertex tested, one exact evaluation and an exact LDLᵀ.
#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <set>
#include <sstream>

#include "stabilis/certify/verify_definiteness.hpp"
#include "stabilis/certify/verify_internal/design_checks.hpp"
#include "stabilis/certify/verify_internal/jets.hpp"

namespace stabilis::certify::verify::internal {
namespace {

// Vertices of one sub-box tested for a disproof at most (2^8: every vertex up to 8 uncertain
// parameters; beyond, those that vary the first 8).
constexpr unsigned long kMaxVerticesPerBox = 256;
// The Jacobian-vertex form checks 2^N vertices of the N entries of ∂f/∂z that vary over a sub-box.
constexpr std::size_t kMaxVaryingEntries = 10;

// A sub-box of P: [lo_k, hi_k] per parameter, exact rationals; an end is a point of P when it is
// an exact end of the spec's range or a split point (an end enclosing an inexact range end lies
// just outside P and is never tested for a disproof).
struct RobustSubBox {
  std::vector<Rational> lo, hi;
  std::vector<bool> lo_in_p, hi_in_p;
  double priority = -std::numeric_limits<double>::infinity();  // smaller is examined first
};

struct RobustBoxOrder {
  bool operator()(const RobustSubBox& a, const RobustSubBox& b) const { return a.priority > b.priority; }
};

// [A B](Q) = ∂f/∂z(z*; p) for every p in the balls `p` (one per uncertain parameter): n rows of
// n + m ball entries.
// In the moving form, z ranges over the proven box of z_e(p) instead (LoopUnderTest::ZCentre).
BallMatrix EncloseRobustJacobian(const LoopUnderTest& loop, const Eigen::MatrixXd& K, const std::vector<Ball>& p) {
  const std::size_t nz = loop.z_star.size();
  const Ball zero(0.0);
  const std::vector<Ball> centre = loop.ZCentre(K);
  std::vector<Dual<Ball>> z;
  for (std::size_t k = 0; k < nz; ++k) {
    Dual<Ball> d{centre[k], std::vector<Ball>(nz, zero)};
    d.grad[k] = Ball(1.0);
    z.push_back(std::move(d));
  }
  for (const Ball& value : p) z.push_back(Dual<Ball>{value, std::vector<Ball>(nz, zero)});
  const Dual<Ball> like{zero, std::vector<Ball>(nz, zero)};
  const std::vector<Dual<Ball>> jacobian = loop.f_uncertain.Evaluate(z, like);
  BallMatrix J;
  for (const Dual<Ball>& row : jacobian) J.push_back(row.grad);
  return J;
}

}  // namespace

// N = −(A_CᵀR + RA_C + (ψ + φ)R) with A_C = J_x − J_u K, in ball arithmetic from the ball
// matrix J (n rows of n + m): it encloses N for every Jacobian J encloses.
BallMatrix RobustNFromJacobian(const BallMatrix& J, const Eigen::MatrixXd& K, const ClaimedCertificate& c) {
  const std::size_t n = J.size();
  const Ball zero(0.0);
  BallMatrix A_C(n, std::vector<Ball>(n, zero));
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < n; ++k) {
      Ball entry = J[i][k];
      for (Eigen::Index j = 0; j < K.rows(); ++j) {
        const double gain = K(j, static_cast<Eigen::Index>(k));
        if (gain != 0) entry -= J[i][n + static_cast<std::size_t>(j)] * Ball(gain);
      }
      A_C[i][k] = std::move(entry);
    }
  }
  const Ball shift = Ball(c.psi) + Ball(c.phi);  // exact sum of the stored ψ and φ
  BallMatrix N(n, std::vector<Ball>(n, zero));
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i; j < n; ++j) {
      Ball s(0.0);
      for (std::size_t k = 0; k < n; ++k) {
        s += A_C[k][i] * Ball(c.R(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(j)));
        s += Ball(c.R(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k))) * A_C[k][j];
      }
      N[i][j] = -(s + shift * Ball(c.R(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j))));
      N[j][i] = N[i][j];
    }
  }
  return N;
}

// The Jacobian-vertex form over a sub-box Q: every J(p), p ∈ Q, lies in the box of J's ball
// entries, which is the convex hull of its vertices (each varying entry at the lower or upper end
// of its ball, as an exact double); N is affine in J and the positive definite matrices are a
// convex cone, so N ≻ 0 at every vertex proves N(p) ≻ 0 on all of Q. Rump's criterion at each
// vertex, on the thin enclosure of N there. False when an entry is not finite, more than
// kMaxVaryingEntries entries vary, or a vertex is not proven.
bool ProveByJacobianVertices(const BallMatrix& J, const Eigen::MatrixXd& K, const ClaimedCertificate& c) {
  std::vector<std::pair<std::size_t, std::size_t>> varying;
  for (std::size_t i = 0; i < J.size(); ++i) {
    for (std::size_t a = 0; a < J[i].size(); ++a) {
      if (!std::isfinite(J[i][a].Lower()) || !std::isfinite(J[i][a].Upper())) return false;
      if (J[i][a].Upper() > J[i][a].Lower()) varying.emplace_back(i, a);
    }
  }
  if (varying.empty() || varying.size() > kMaxVaryingEntries) return false;
  // N is affine in J: N at the corner with every varying entry at its lower end, plus, for each
  // entry moved to its upper end, the step −w(v R_i· + R_·i vᵀ), w the entry's width, R_i· row i of R
  // (R_·i its column) and v = e_a (a state column) or −K_jᵀ (input j's column), in ball arithmetic.
  const std::size_t n = J.size();
  BallMatrix corner = J;
  for (const auto& [i, a] : varying) corner[i][a] = Ball(J[i][a].Lower());
  const BallMatrix base = RobustNFromJacobian(corner, K, c);
  std::vector<BallMatrix> steps;
  for (const auto& [i, a] : varying) {
    const Ball width = Ball(J[i][a].Upper()) - Ball(J[i][a].Lower());
    std::vector<Ball> v(n, Ball(0.0));
    if (a < n) {
      v[a] = Ball(1.0);
    } else {
      for (std::size_t k = 0; k < n; ++k) v[k] = Ball(-K(static_cast<Eigen::Index>(a - n), static_cast<Eigen::Index>(k)));
    }
    BallMatrix step(n, std::vector<Ball>(n, Ball(0.0)));
    for (std::size_t p = 0; p < n; ++p) {
      for (std::size_t q = 0; q < n; ++q) {
        const Ball r_pi(c.R(static_cast<Eigen::Index>(p), static_cast<Eigen::Index>(i)));
        const Ball r_iq(c.R(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(q)));
        step[p][q] = -(width * (v[p] * r_iq + r_pi * v[q]));
      }
    }
    steps.push_back(std::move(step));
  }
  for (unsigned long bits = 0; bits < (1ul << varying.size()); ++bits) {
    BallMatrix vertex = base;
    for (std::size_t q = 0; q < varying.size(); ++q) {
      if (!((bits >> q) & 1ul)) continue;
      for (std::size_t p = 0; p < n; ++p)
        for (std::size_t r = 0; r < n; ++r) vertex[p][r] += steps[q][p][r];
    }
    if (!ProveBallMatrixPositive(vertex).proven()) return false;
  }
  return true;
}

// −(dAᵀR + R dA) in ball arithmetic (design_checks.hpp).
BallMatrix LyapunovSlope(const BallMatrix& dA, const Eigen::MatrixXd& R) {
  const std::size_t n = dA.size();
  BallMatrix D(n, std::vector<Ball>(n, Ball(0.0)));
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      Ball s(0.0);
      for (std::size_t r = 0; r < n; ++r) {
        s += dA[r][i] * Ball(R(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(j)));
        s += Ball(R(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(r))) * dA[r][j];
      }
      D[i][j] = -s;
    }
  }
  return D;
}

bool ProveCentredVertices(const BallMatrix& N_centre, const std::vector<BallMatrix>& dA_centre,
                          const std::vector<BallMatrix>& dA_box, const std::vector<Ball>& half, const Eigen::MatrixXd& R) {
  const std::size_t n = N_centre.size(), q = dA_centre.size();
  if (q == 0 || q > 16 || dA_box.size() != q || half.size() != q) return false;
  std::vector<BallMatrix> D;
  Ball spread(0.0);  // E, rounded up by the ball operations
  for (std::size_t k = 0; k < q; ++k) {
    D.push_back(LyapunovSlope(dA_centre[k], R));
    // |Δ_k| ≤ |dA(Q) − dA(centre)|ᵀ|R| + |R||dA(Q) − dA(centre)| entrywise; its Frobenius norm.
    BallMatrix deviation(n, std::vector<Ball>(n, Ball(0.0)));
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t a = 0; a < n; ++a) deviation[i][a] = Ball((dA_box[k][i][a] - dA_centre[k][i][a]).MagnitudeUpper());
    Ball frobenius_squared(0.0);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; j < n; ++j) {
        Ball s(0.0);
        for (std::size_t r = 0; r < n; ++r) {
          s += deviation[r][i] * Ball(std::abs(R(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(j))));
          s += Ball(std::abs(R(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(r)))) * deviation[r][j];
        }
        const double magnitude = s.MagnitudeUpper();
        if (!std::isfinite(magnitude)) return false;
        frobenius_squared += Ball(magnitude) * Ball(magnitude);
      }
    }
    spread += Sqrt(Ball(frobenius_squared.Upper())) * half[k];
  }
  const double shift = spread.Upper();
  if (!std::isfinite(shift)) return false;
  BallMatrix base = N_centre;
  for (std::size_t i = 0; i < n; ++i) base[i][i] -= Ball(shift);
  for (unsigned long v = 0; v < (1ul << q); ++v) {
    BallMatrix N = base;
    for (std::size_t k = 0; k < q; ++k) {
      const Ball t = (v >> k) & 1ul ? half[k] : -half[k];
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = 0; j < n; ++j) N[i][j] += t * D[k][i][j];
    }
    if (!ProveBallMatrixPositive(N).proven()) return false;
  }
  return true;
}

namespace {

// The centred (mean-value) form of N over the sub-box Q = [lo, hi], p_c its exact midpoint,
// t = p − p_c with |t_k| ≤ h_k: N(p) − N(p_c) = Σ_k t_k ∫₀¹ ∂N/∂p_k(p_c + s t) ds, and every ∂N/∂p_k
// on Q lies in the box D_k(Q) of its ball enclosure (convex, so the integral does too). Writing
// that integral as D_k(p_c) + Δ_k, |Δ_k| ≤ |D_k(Q) − D_k(p_c)| entrywise,
//   N(p) = [N(p_c) + Σ_k t_k D_k(p_c)] + Σ_k t_k Δ_k,   ‖Σ_k t_k Δ_k‖₂ ≤ E = Σ_k h_k ‖ |Δ_k| ‖_F.
// The bracket is affine in t and the positive definite matrices are a convex cone, so when
// bracket − E·I passes Rump's criterion at every vertex t ∈ {±h}^q, N(p) ≻ 0 on all of Q. The
// loss E is second order in the box's width (Δ_k is first order), against the first order of the
// enclosure of N(Q) entry by entry: the designer's centred form (robust_certificate.cpp), by the
// verifier's own jets. D_k = −(∂A_Cᵀ/∂p_k R + R ∂A_C/∂p_k), ∂A_C/∂p_k = ∂J_x/∂p_k − ∂J_u/∂p_k K from
// second-order jets of f in (z, p), z at the stored point. Up to kMaxCentredParameters varying
// parameters (2^q vertices).
constexpr std::size_t kMaxCentredParameters = 10;

// Second-order jets of f in (z, p) over the balls `p`, z at the stored point: [A B] (their
// gradients in z, as EncloseRobustJacobian gives it) and ∂A_C/∂p_k (n × n, one per parameter).
struct ClosedLoopJets {
  BallMatrix J;
  std::vector<BallMatrix> slopes;
};
ClosedLoopJets ClosedLoopSlopes(const LoopUnderTest& loop, const Eigen::MatrixXd& K, const std::vector<Ball>& p) {
  const std::size_t nz = loop.z_star.size(), q = p.size(), d = nz + q, packed = d * (d + 1) / 2;
  const std::size_t n = nz - static_cast<std::size_t>(K.rows());
  const Ball zero(0.0);
  std::vector<Taylor2<Ball>> v;
  for (std::size_t k = 0; k < nz; ++k) {
    Taylor2<Ball> t{loop.z_star[k].ball(), std::vector<Ball>(d, zero), std::vector<Ball>(packed, zero)};
    t.grad[k] = Ball(1.0);
    v.push_back(std::move(t));
  }
  for (std::size_t k = 0; k < q; ++k) {
    Taylor2<Ball> t{p[k], std::vector<Ball>(d, zero), std::vector<Ball>(packed, zero)};
    t.grad[nz + k] = Ball(1.0);
    v.push_back(std::move(t));
  }
  const Taylor2<Ball> like{zero, std::vector<Ball>(d, zero), std::vector<Ball>(packed, zero)};
  const std::vector<Taylor2<Ball>> rows = loop.f_uncertain.Evaluate(v, like);
  ClosedLoopJets out;
  for (const Taylor2<Ball>& row : rows) out.J.emplace_back(row.grad.begin(), row.grad.begin() + static_cast<std::ptrdiff_t>(nz));
  std::vector<BallMatrix>& slopes = out.slopes;
  slopes.assign(q, BallMatrix(n, std::vector<Ball>(n, zero)));
  for (std::size_t k = 0; k < q; ++k) {
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t a = 0; a < n; ++a) {
        Ball entry = rows[i].hess[Taylor2<Ball>::Index(a, nz + k, d)];
        for (Eigen::Index j = 0; j < K.rows(); ++j) {
          const double gain = K(j, static_cast<Eigen::Index>(a));
          if (gain != 0) entry -= rows[i].hess[Taylor2<Ball>::Index(n + static_cast<std::size_t>(j), nz + k, d)] * Ball(gain);
        }
        slopes[k][i][a] = std::move(entry);
      }
    }
  }
  return out;
}

bool ProveByCentredForm(const LoopUnderTest& loop, const Eigen::MatrixXd& K, const ClaimedCertificate& c,
                        const std::vector<Rational>& lo, const std::vector<Rational>& hi) {
  // Its jets hold z at z*: not for the moving form, whose z_e(p) moves with p.
  if (loop.moving()) return false;
  const std::size_t q = lo.size();
  std::vector<std::size_t> spans;
  std::vector<Ball> centre, box, half;
  for (std::size_t k = 0; k < q; ++k) {
    centre.emplace_back((lo[k] + hi[k]) * Rational(1, 2));
    box.push_back(Ball::Union(Ball(lo[k]), Ball(hi[k])));
    half.emplace_back((hi[k] - lo[k]) * Rational(1, 2));
    if (!(hi[k] - lo[k]).IsZero()) spans.push_back(k);
  }
  if (spans.empty() || spans.size() > kMaxCentredParameters) return false;
  const ClosedLoopJets centre_jets = ClosedLoopSlopes(loop, K, centre);
  const std::vector<BallMatrix> over_box = ClosedLoopSlopes(loop, K, box).slopes;
  std::vector<BallMatrix> at_centre_spans, over_box_spans;
  std::vector<Ball> half_spans;
  for (std::size_t k : spans) {
    at_centre_spans.push_back(centre_jets.slopes[k]);
    over_box_spans.push_back(over_box[k]);
    half_spans.push_back(half[k]);
  }
  return ProveCentredVertices(RobustNFromJacobian(centre_jets.J, K, c), at_centre_spans, over_box_spans, half_spans, c.R);
}

// The smallest eigenvalue of N's midpoint (floating point: an ordering, never a proof).
double MidpointLambdaMin(const BallMatrix& N) {
  const auto n = static_cast<Eigen::Index>(N.size());
  Eigen::MatrixXd mid(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) mid(i, j) = N[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)].Mid();
  if (!mid.allFinite()) return -std::numeric_limits<double>::infinity();
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(mid, Eigen::EigenvaluesOnly).eigenvalues()(0);
}

// N(p) ≻ 0 at one point p of P (exact rationals): exact LDLᵀ when N(p) is rational and `exact`,
// otherwise Rump's test on its (thin) enclosure. kDisproven is a disproof at p.
DefinitenessResult TestRobustVertex(const LoopUnderTest& loop, const Eigen::MatrixXd& K, const ClaimedCertificate& c,
                                    const std::vector<Rational>& p, bool exact) {
  std::vector<Real> z = loop.z_star;
  for (const Rational& value : p) z.emplace_back(value);
  const PointLinearization lin = LinearizeAt(loop.f_uncertain, z);
  const std::size_t n = loop.z_star.size() - static_cast<std::size_t>(K.rows());
  RealMatrix A_C(n, std::vector<Real>(n));
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < n; ++k) {
      Real entry = lin.J[i][k];
      for (Eigen::Index j = 0; j < K.rows(); ++j) {
        const double gain = K(j, static_cast<Eigen::Index>(k));
        if (gain != 0) entry -= lin.J[i][n + static_cast<std::size_t>(j)] * Real(Q(gain));
      }
      A_C[i][k] = std::move(entry);
    }
  }
  const Real shift = Real(Q(c.psi)) + Real(Q(c.phi));
  RealMatrix N(n, std::vector<Real>(n));
  bool rational = true;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i; j < n; ++j) {
      Real s(Rational(0));
      for (std::size_t k = 0; k < n; ++k) {
        s += A_C[k][i] * Real(Q(c.R(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(j))));
        s += Real(Q(c.R(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)))) * A_C[k][j];
      }
      N[i][j] = -(s + shift * Real(Q(c.R(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)))));
      N[j][i] = N[i][j];
      rational = rational && N[i][j].IsExact();
    }
  }
  if (rational && exact) {
    ExactMatrix M(static_cast<int>(n), static_cast<int>(n));
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j)
        M(static_cast<int>(i), static_cast<int>(j)) = GiNaC::numeric(N[i][j].rational().ToString().c_str());
    return ProvePositiveDefiniteExact(M);
  }
  BallMatrix enclosure(n, std::vector<Ball>(n));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) enclosure[i][j] = N[i][j].ball();
  return ProveBallMatrixPositive(enclosure);
}

std::string RationalForPeople(const Rational& q) {
  const std::string exact = q.ToString();
  const std::string approximate = Digits6(q.ToDoubleApproximation());
  return exact == approximate ? exact : approximate + " (" + exact + ")";
}

}  // namespace

bool CheckMovingEquilibrium(const ClaimedCertificate& c, const Eigen::MatrixXd& K, LoopUnderTest* loop, Checks* checks) {
  const ClaimedCertificate::Equilibrium& e = *c.equilibrium;
  const std::vector<std::string> fields = {"certificate.robust.equilibrium", "controller.K", "operating_point.x"};
  const std::size_t nz = loop->z_star.size(), n = nz - static_cast<std::size_t>(K.rows());
  const auto fail = [&](const std::string& why) {
    checks->Add("moving equilibrium", Outcome::kUnproven, why, Stage::kNonlinear, fields);
    return false;
  };
  if (e.lower.size() != n || e.upper.size() != n) return fail("the document's box has the wrong size");
  // X = x* + [lower, upper], its exact ends enclosed: lo_in ≤ every end below, hi_in ≥ every end above.
  std::vector<Ball> X;
  std::vector<double> inner_lo(n), inner_hi(n);
  for (std::size_t k = 0; k < n; ++k) {
    if (!(e.lower[k] <= e.upper[k]) || !std::isfinite(e.lower[k]) || !std::isfinite(e.upper[k])) {
      return fail("the document's box is not a finite box");
    }
    const Ball lo = loop->z_star[k].ball() + Ball(e.lower[k]), hi = loop->z_star[k].ball() + Ball(e.upper[k]);
    inner_lo[k] = lo.Upper();  // K(X) must lie above this, strictly
    inner_hi[k] = hi.Lower();  // and below this
    X.push_back(Ball::Hull(lo.Lower(), hi.Upper()));
  }
  const Ball zero(0.0);
  // F(x; p) = f(x, u* − K(x − x*); p) over the balls x (with ∂F/∂x as the jets' gradients) and P.
  const auto evaluate = [&](const std::vector<Ball>& x) {
    std::vector<Dual<Ball>> z;
    for (std::size_t k = 0; k < n; ++k) {
      Dual<Ball> d{x[k], std::vector<Ball>(n, zero)};
      d.grad[k] = Ball(1.0);
      z.push_back(std::move(d));
    }
    for (Eigen::Index j = 0; j < K.rows(); ++j) {
      Dual<Ball> u{loop->z_star[n + static_cast<std::size_t>(j)].ball(), std::vector<Ball>(n, zero)};
      for (std::size_t k = 0; k < n; ++k) {
        const double gain = K(j, static_cast<Eigen::Index>(k));
        if (gain == 0) continue;
        u.value -= Ball(gain) * (x[k] - loop->z_star[k].ball());
        u.grad[k] = Ball(-gain);
      }
      z.push_back(std::move(u));
    }
    for (const Ball& p : loop->parameter_box) z.push_back(Dual<Ball>{p, std::vector<Ball>(n, zero)});
    return loop->f_uncertain.Evaluate(z, Dual<Ball>{zero, std::vector<Ball>(n, zero)});
  };
  std::vector<Ball> x_tilde;
  for (std::size_t k = 0; k < n; ++k) x_tilde.push_back(Ball(X[k].Mid()));
  const std::vector<Dual<Ball>> at_tilde = evaluate(x_tilde);
  // Y: the floating-point inverse of the midpoint Jacobian at x̃ (any Y serves the theorem).
  Eigen::MatrixXd J_mid(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = 0; k < n; ++k) J_mid(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) = at_tilde[i].grad[k].Mid();
  const Eigen::MatrixXd Y = J_mid.allFinite() ? Eigen::MatrixXd(J_mid.partialPivLu().inverse()) : J_mid;
  if (!Y.allFinite()) return fail("the closed loop's Jacobian at the box's midpoint is not invertible in floating point");
  const std::vector<Dual<Ball>> over_box = evaluate(X);
  bool inside = true;
  std::size_t failing = 0;
  double failing_lo = 0, failing_hi = 0;
  for (std::size_t i = 0; i < n && inside; ++i) {
    Ball k_i = x_tilde[i];
    for (std::size_t q = 0; q < n; ++q) k_i -= Ball(Y(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(q))) * at_tilde[q].value;
    for (std::size_t k = 0; k < n; ++k) {
      Ball entry(i == k ? 1.0 : 0.0);
      for (std::size_t q = 0; q < n; ++q) {
        entry -= Ball(Y(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(q))) * over_box[q].grad[k];
      }
      k_i += entry * (X[k] - x_tilde[k]);
    }
    inside = k_i.Lower() > inner_lo[i] && k_i.Upper() < inner_hi[i];
    if (!inside) failing = i, failing_lo = k_i.Lower(), failing_hi = k_i.Upper();
  }
  if (!inside) {
    return fail("Krawczyk's test fails on the document's box: K(X) for state " + std::to_string(failing + 1) + " is [" + Digits6(failing_lo) + ", " + Digits6(failing_hi) +
                "], not inside X = [" + Digits6(inner_lo[failing]) + ", " + Digits6(inner_hi[failing]) + "]");
  }
  // The document's displacement bounds ‖x − x*‖₂ over the box.
  Ball squares(0.0);
  for (std::size_t k = 0; k < n; ++k) {
    const double magnitude = std::max(std::abs(e.lower[k]), std::abs(e.upper[k]));
    squares += Ball(magnitude) * Ball(magnitude);
  }
  const Ball largest = Sqrt(squares);
  if (!DefinitelyLessEqual(largest, Ball(e.displacement))) {
    return fail("the document's displacement " + Digits17(e.displacement) + " is below the box's largest |x_e - x*|, " +
                Digits6(largest.Upper()));
  }
  checks->Add("moving equilibrium", Outcome::kProven,
              "for every p in the parameter box the closed loop has exactly one equilibrium x_e(p) in x* + the "
              "document's box (Krawczyk's test in ball arithmetic), |x_e(p) - x*| <= " + Digits6(e.displacement),
              Stage::kNonlinear, fields);
  for (std::size_t k = 0; k < n; ++k) loop->equilibrium_shift.push_back(Ball::Hull(e.lower[k], e.upper[k]));
  return true;
}

bool CheckRobustLinear(const ClaimedCertificate& c, const Eigen::MatrixXd& K, const LoopUnderTest& loop,
                       const VerifyOptions& options, Checks* checks, DesignVerification* out) {
  const std::vector<std::string> fields = {"certificate.R", "certificate.psi", "certificate.phi", "controller.K"};
  const std::size_t q = loop.parameter_box.size();
  std::string box_text;
  for (std::size_t k = 0; k < q; ++k) {
    box_text += (k ? ", " : "") + loop.parameter_names[k] + " in [" + Digits6(loop.parameter_lower[k].ball().Mid()) +
                ", " + Digits6(loop.parameter_upper[k].ball().Mid()) + "]";
  }
  const std::string statement =
      "for every p in the box (" + box_text + "): -(A_C(p)^T R + R A_C(p) + psi R) - phi R > 0" +
      (loop.moving() ? std::string(", A_C(p) at the closed loop's equilibrium x_e(p) (every z_e in its proven box)") : "");
  if (!std::isfinite(c.psi) || !std::isfinite(c.phi) || !c.R.allFinite()) {
    checks->Add("robust linear part", Outcome::kUnproven, statement + ": not attempted, psi, phi and R must be finite",
                Stage::kLinear, fields);
    out->robust_boxes = 0;
    return false;
  }
  const bool exact = options.method == VerifyOptions::MethodChoice::kExact ||
                     (options.method == VerifyOptions::MethodChoice::kAuto && c.R.rows() <= options.exact_max_n);

  // P itself: exact ends where the ranges are rational, outward-rounded ends (not points of P)
  // where they are not.
  RobustSubBox full;
  std::vector<double> full_width(q);
  for (std::size_t k = 0; k < q; ++k) {
    const Real& lower = loop.parameter_lower[k];
    const Real& upper = loop.parameter_upper[k];
    full.lo.push_back(lower.IsExact() ? lower.rational() : Q(lower.ball().Lower()));
    full.hi.push_back(upper.IsExact() ? upper.rational() : Q(upper.ball().Upper()));
    full.lo_in_p.push_back(lower.IsExact());
    full.hi_in_p.push_back(upper.IsExact());
    full_width[k] = (full.hi[k] - full.lo[k]).ToDoubleApproximation();
  }
  std::priority_queue<RobustSubBox, std::vector<RobustSubBox>, RobustBoxOrder> pending;
  pending.push(std::move(full));
  std::set<std::vector<std::string>> tested;  // vertices already tested, by their exact coordinates
  int examined = 0, proven_boxes = 0;
  double worst_estimate = std::numeric_limits<double>::infinity();
  while (!pending.empty() && examined < options.robust_max_boxes) {
    RobustSubBox box = pending.top();
    pending.pop();
    ++examined;
    std::vector<Ball> balls;
    for (std::size_t k = 0; k < q; ++k) balls.push_back(Ball::Union(Ball(box.lo[k]), Ball(box.hi[k])));
    const BallMatrix J = EncloseRobustJacobian(loop, K, balls);
    const BallMatrix N = RobustNFromJacobian(J, K, c);
    if (ProveBallMatrixPositive(N).proven() || ProveByCentredForm(loop, K, c, box.lo, box.hi) ||
        ProveByJacobianVertices(J, K, c)) {
      ++proven_boxes;
      continue;
    }
    // A disproof at the sub-box's vertices that are points of P (about z*: not in the moving
    // form, whose z_e(p) at a vertex is known only as a box).
    const unsigned long vertices = loop.moving() ? 0ul : q >= 8 ? kMaxVerticesPerBox : (1ul << q);
    for (unsigned long v = 0; v < vertices; ++v) {
      std::vector<Rational> point;
      std::vector<std::string> key;
      bool in_p = true;
      for (std::size_t k = 0; k < q && in_p; ++k) {
        const bool upper = k < 64 && ((v >> k) & 1ul);
        in_p = upper ? box.hi_in_p[k] : box.lo_in_p[k];
        point.push_back(upper ? box.hi[k] : box.lo[k]);
        key.push_back(point.back().ToString());
      }
      if (!in_p || !tested.insert(key).second) continue;
      // Only a vertex whose N(p) is not clearly positive definite in floating point can disprove
      // the claim; the exact test (rational LDLᵀ) is kept for those.
      std::vector<Ball> thin;
      for (const Rational& value : point) thin.emplace_back(value);
      const BallMatrix N_vertex = RobustNFromJacobian(EncloseRobustJacobian(loop, K, thin), K, c);
      double scale = 0;
      for (const auto& row : N_vertex)
        for (const Ball& entry : row) scale = std::max(scale, std::abs(entry.Mid()));
      if (MidpointLambdaMin(N_vertex) > 1e-6 * scale) continue;
      const DefinitenessResult at_vertex = TestRobustVertex(loop, K, c, point, exact);
      if (at_vertex.outcome == Outcome::kDisproven) {
        std::string where;
        for (std::size_t k = 0; k < q; ++k) {
          where += (k ? ", " : "") + loop.parameter_names[k] + " = " + RationalForPeople(point[k]);
        }
        checks->Add("robust linear part", Outcome::kDisproven,
                    statement + " fails at the vertex " + where + " of a sub-box: " + at_vertex.detail, Stage::kLinear,
                    fields);
        out->robust_boxes = examined;
        return false;
      }
    }
    // Halve along the parameter of largest relative width, at the exact midpoint.
    const double estimate = MidpointLambdaMin(N);
    worst_estimate = std::min(worst_estimate, estimate);
    std::size_t split = 0;
    double widest = -1;
    for (std::size_t k = 0; k < q; ++k) {
      const double relative = (box.hi[k] - box.lo[k]).ToDoubleApproximation() / full_width[k];
      if (relative > widest) widest = relative, split = k;
    }
    const Rational middle = (box.lo[split] + box.hi[split]) * Rational(1, 2);
    RobustSubBox lower = box, upper = std::move(box);
    lower.hi[split] = middle;
    lower.hi_in_p[split] = true;
    upper.lo[split] = middle;
    upper.lo_in_p[split] = true;
    lower.priority = upper.priority = estimate;
    pending.push(std::move(lower));
    pending.push(std::move(upper));
  }
  if (pending.empty()) {
    checks->Add("robust linear part", Outcome::kProven,
                statement + ", proven on " + std::to_string(proven_boxes) +
                    " sub-boxes (Rump's criterion on the ball enclosure of N over each, or at every vertex of "
                    "the box of its Jacobian's entries)",
                Stage::kLinear, fields);
    out->robust_boxes = proven_boxes;
    return true;
  }
  std::ostringstream text;
  text << statement << ": not proven within robust_max_boxes = " << options.robust_max_boxes << " sub-boxes ("
       << proven_boxes << " proven, " << tested.size() << " vertices tested, none refutes it; the smallest midpoint "
       << "eigenvalue met is " << Digits6(worst_estimate) << ")";
  checks->Add("robust linear part", Outcome::kUnproven, text.str(), Stage::kLinear, fields);
  out->robust_boxes = examined;
  return false;
}

}  // namespace stabilis::certify::verify::internal
