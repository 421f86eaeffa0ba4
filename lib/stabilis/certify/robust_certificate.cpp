#include "stabilis/certify/robust_certificate.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <queue>
#include <sstream>

#include "stabilis/certify/interval_eval.hpp"
#include "stabilis/certify/moving_equilibrium.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::certify {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEps = std::numeric_limits<double>::epsilon();
// The centred form enumerates 2^k vertices; above this many parameters only the interval form runs.
constexpr int kMaxVertexParameters = 10;
// The entry-vertex form enumerates 2^N vertices of the N entries of ∂f/∂z that vary.
constexpr int kMaxVaryingEntries = 10;
// From this many varying parameters on (2^6 vertices, more than a program samples), the margin's
// common-R search is shortened.
constexpr int kManyParameters = 6;

// ∂f/∂z of the robust model, row-major n × (n + m), and the variables (x, u, p) it is compiled over.
std::vector<GiNaC::ex> RobustJacobian(const ClosedLoopModel& model) {
  std::vector<GiNaC::symbol> z = model.x;
  z.insert(z.end(), model.u.begin(), model.u.end());
  std::vector<GiNaC::ex> jacobian;
  for (const GiNaC::ex& f : model.f_uncertain)
    for (const GiNaC::symbol& s : z) jacobian.push_back(f.diff(s));
  return jacobian;
}
std::vector<GiNaC::symbol> RobustVariables(const ClosedLoopModel& model) {
  std::vector<GiNaC::symbol> zp = model.x;
  zp.insert(zp.end(), model.u.begin(), model.u.end());
  zp.insert(zp.end(), model.parameters.symbols.begin(), model.parameters.symbols.end());
  return zp;
}

// A_C(p) = J(z*; p)·M from the compiled Jacobian, z* = (x*, u*) as `z_star`.
Eigen::MatrixXd ClosedLoopAt(const ExpressionProgram& jacobian, const ClosedLoopModel& model,
                             const std::vector<double>& z_star, const Eigen::VectorXd& p) {
  const int n = static_cast<int>(model.x.size()), nz = n + static_cast<int>(model.u.size());
  std::vector<double> in = z_star;
  for (Eigen::Index k = 0; k < p.size(); ++k) in.push_back(p(k));
  std::vector<double> j(static_cast<std::size_t>(n * nz));
  jacobian.Evaluate(std::span<const double>(in), std::span<double>(j));
  Eigen::MatrixXd J(n, nz);
  for (int i = 0; i < n; ++i)
    for (int a = 0; a < nz; ++a) J(i, a) = j[static_cast<std::size_t>(i * nz + a)];
  return J.leftCols(n) - J.rightCols(nz - n) * model.K;
}

std::vector<double> OperatingPoint(const ClosedLoopModel& model) {
  std::vector<double> z(model.x_star.data(), model.x_star.data() + model.x_star.size());
  z.insert(z.end(), model.u_star.data(), model.u_star.data() + model.u_star.size());
  return z;
}

// min over s ∈ {±1}^k of λ_min(W + Σ_q s_q steps[q]) (λ_min is concave, so this is its minimum over
// the box of the t_q ∈ [−1, 1]), less a slack τ of a few n·u of the magnitudes. The vertex the
// first-order expansion at W predicts (s_q = −sign vᵀ steps[q] v, v the eigenvector of λ_min(W))
// gives a first minimum m; every vertex V is then cleared by a Cholesky factorisation of
// V − (m − τ)I, and only those it does not clear get an eigenvalue solve (which may lower m). So
// the result is what an eigenvalue solve at every vertex gives, up to τ and the factorisation's
// rounding (≈ n(n+1)u‖V‖, within the callers' allowances), at a Cholesky's cost for the vertices it
// clears (the mass chain's 8 parameters: the linear proof 1.38 -> 0.27 s, the same bounds).
// *scale gets the largest ‖V‖_F met.
double MinEigenvalueOverVertices(const Eigen::MatrixXd& W, const std::vector<Eigen::MatrixXd>& steps, double* scale) {
  const Eigen::Index n = W.rows();
  const auto k = steps.size();
  const auto vertex = [&](unsigned long bits) {
    Eigen::MatrixXd V = W;
    for (std::size_t q = 0; q < k; ++q) V += ((bits >> q) & 1 ? 1.0 : -1.0) * steps[q];
    return V;
  };
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> at_centre(W);
  const Eigen::VectorXd v = at_centre.eigenvectors().col(0);
  unsigned long predicted = 0;
  for (std::size_t q = 0; q < k; ++q)
    if (v.dot(steps[q] * v) < 0) predicted |= 1UL << q;
  double lowest =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(vertex(predicted), Eigen::EigenvaluesOnly).eigenvalues()(0);
  Eigen::LLT<Eigen::MatrixXd> cholesky(n);
  double largest = W.norm(), tau = 0.0;
  for (unsigned long bits = 0; bits < (1UL << k); ++bits) {
    Eigen::MatrixXd V = vertex(bits);
    const double norm = V.norm();
    largest = std::max(largest, norm);
    tau = std::max(tau, 4.0 * static_cast<double>(n) * kEps * (norm + std::abs(lowest)));
    if (bits == predicted) continue;
    V.diagonal().array() -= lowest - tau;
    cholesky.compute(V);
    if (cholesky.info() == Eigen::Success) continue;
    V.diagonal().array() += lowest - tau;
    lowest = std::min(lowest, Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(V, Eigen::EigenvaluesOnly).eigenvalues()(0));
  }
  *scale = largest;
  return lowest - tau - 2.0 * static_cast<double>(n * (n + 1)) * kEps * (largest + std::abs(lowest));
}

// ∂f/∂z over (z, p) compiled once, and R's Cholesky factor: the pieces of every sub-box bound.
// With R = LLᵀ and Ã(p) = Lᵀ A_C(p) L⁻ᵀ,
//   W(p) = L⁻¹ S′(p) L⁻ᵀ = −(Ã(p) + Ã(p)ᵀ) − ψI,
// so an enclosure of A_C carries into W through |Lᵀ| · |L⁻ᵀ| (a factor about √κ(R)), not through
// |L⁻¹| |R| |L⁻ᵀ| (about κ(R)).
//
// Moving form (ClosedLoopModel::moving_equilibrium): A_C(p) = J(z_e(p); p)·M at the loop's own
// equilibrium, z_e(p) = (x_e(p), u* − K(x_e(p) − x*)) ∈ Z_e = (X_e, u* − K(X_e − x*)) with X_e
// Krawczyk's enclosure over `box`; every enclosure runs over Z_e × Q (Z_e is not subdivided, so
// the bound converges to the infimum over Z_e × P, a little below φ_P), the centred form is off
// (it would need x_e's own derivative in p), and point values are at Newton's x_e(p).
class LinearPart {
 public:
  LinearPart(const ClosedLoopModel& model, const Eigen::MatrixXd& R, double psi, const ParameterBox& box)
      : model_(model), psi_(psi) {
    n_ = static_cast<int>(model.x.size());
    m_ = static_cast<int>(model.u.size());
    const std::vector<GiNaC::symbol> zp = RobustVariables(model);
    const std::vector<GiNaC::ex> jacobian = RobustJacobian(model);
    std::vector<GiNaC::ex> slopes;
    k_ = model.parameters.size();
    for (const GiNaC::symbol& q : model.parameters.symbols)
      for (const GiNaC::ex& e : jacobian) slopes.push_back(e.diff(q));
    jacobian_ = ExpressionProgram::Compile(jacobian, zp);
    slopes_ = ExpressionProgram::Compile(slopes, zp);
    const Eigen::MatrixXd Rs = 0.5 * (R + R.transpose());
    Eigen::LLT<Eigen::MatrixXd> llt(Rs);
    if (llt.info() != Eigen::Success) throw PreconditionError("BoundRobustLinear: R is not positive definite");
    L_t_ = llt.matrixL().transpose();
    L_inv_t_ = L_t_.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(n_, n_));
    L_t_abs_ = L_t_.cwiseAbs();
    L_inv_t_abs_ = L_inv_t_.cwiseAbs();
    M_.resize(n_ + m_, n_);
    M_.topRows(n_).setIdentity();
    if (m_ > 0) M_.bottomRows(m_) = -model.K;
    z_star_ = OperatingPoint(model);
    for (double v : z_star_) z_box_.push_back(Interval(v));
    if (model.moving_equilibrium) {
      const EquilibriumEnclosure equilibrium = equilibrium_.emplace(model).Enclose(box);
      enclosed_ = equilibrium.enclosed;
      if (enclosed_) z_box_ = equilibrium_->ZBox(equilibrium);
    }
  }

  // False in the moving form when the equilibrium could not be enclosed (every bound is −inf).
  bool enclosed() const { return enclosed_; }

  // λ_min(S′(p), R) at one p (+inf, no information, where the moving form's Newton fails).
  double PointValue(const Eigen::VectorXd& p) const {
    const std::vector<double> z = PointFor(p);
    if (z.empty()) return kInf;
    const Eigen::MatrixXd W = ScaledAt(z, p);
    if (!W.allFinite()) return -kInf;
    return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(W, Eigen::EigenvaluesOnly).eigenvalues()(0);
  }

  // The centred form with the vertices of the box (second order in the box's width): with
  // p = p_c + t, |t_k| ≤ h_k, W(p) = W(p_c) + Σ_k t_k ∂_k W(ξ) ∈ W(p_c) + Σ_k t_k ∂_k W(p_c) + E,
  // |E| ≤ Σ_k h_k |[∂_k W](Q) − ∂_k W(p_c)|. λ_min of the affine part is concave in t, so its
  // minimum over the box is at a vertex; Weyl's inequality takes ‖E‖_F off. −inf when an
  // enclosure is unbounded; used for up to kMaxVertexParameters parameters.
  double CentredLower(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) const {
    if (model_.moving_equilibrium) return -kInf;
    const Eigen::VectorXd centre = 0.5 * (lo + hi), h = 0.5 * (hi - lo);
    const Eigen::MatrixXd W_c = ScaledAt(z_star_, centre);
    std::vector<double> in = z_star_;
    for (Eigen::Index q = 0; q < centre.size(); ++q) in.push_back(centre(q));
    const int nz = n_ + m_;
    const std::size_t per = static_cast<std::size_t>(n_ * nz);
    std::vector<double> slope_point(per * static_cast<std::size_t>(k_));
    slopes_.Evaluate(std::span<const double>(in), std::span<double>(slope_point));
    std::vector<Interval> box;
    for (double v : z_star_) box.push_back(Interval(v));
    for (Eigen::Index q = 0; q < lo.size(); ++q) box.push_back(Interval(lo(q), hi(q)));
    std::vector<Interval> slope_box(per * static_cast<std::size_t>(k_), Interval(0.0));
    slopes_.Evaluate(std::span<const Interval>(box), std::span<Interval>(slope_box));
    std::vector<Eigen::MatrixXd> D(static_cast<std::size_t>(k_));
    Eigen::MatrixXd E = Eigen::MatrixXd::Zero(n_, n_);
    for (int q = 0; q < k_; ++q) {
      Eigen::MatrixXd J(n_, nz), dev(n_, nz);
      for (int i = 0; i < n_; ++i) {
        for (int a = 0; a < nz; ++a) {
          const std::size_t at = static_cast<std::size_t>(q) * per + static_cast<std::size_t>(i * nz + a);
          J(i, a) = slope_point[at];
          const Interval& b = slope_box[at];
          dev(i, a) = std::max(OutwardRounding::Up(b.upper() - J(i, a)), OutwardRounding::Up(J(i, a) - b.lower()));
        }
      }
      if (!J.allFinite() || !dev.allFinite()) return -kInf;
      // ∂_k A_C = ∂J_x − ∂J_u K, ∂_k W = −(∂Ã + ∂Ãᵀ); the deviation through magnitudes.
      const Eigen::MatrixXd dA = J.leftCols(n_) - J.rightCols(m_) * model_.K;
      const Eigen::MatrixXd dA_dev = dev.leftCols(n_) + dev.rightCols(m_) * model_.K.cwiseAbs();
      const Eigen::MatrixXd dA_t = L_t_ * dA * L_inv_t_;
      D[static_cast<std::size_t>(q)] = -(dA_t + dA_t.transpose());
      const Eigen::MatrixXd dev_t = L_t_abs_ * dA_dev * L_inv_t_abs_;
      E += h(q) * (dev_t + dev_t.transpose());
    }
    if (!W_c.allFinite() || !E.allFinite()) return -kInf;
    // Only the parameters that vary over the box span vertices (a margin search holds the others).
    std::vector<int> spans;
    for (int q = 0; q < k_; ++q)
      if (h(q) > 0) spans.push_back(q);
    std::vector<Eigen::MatrixXd> steps;
    for (int q : spans) steps.push_back(h(q) * D[static_cast<std::size_t>(q)]);
    double scale = 0.0;
    const double lowest = MinEigenvalueOverVertices(W_c, steps, &scale);
    // E's own rounding and the eigensolver's error: a few n·u of the magnitudes.
    return lowest - E.norm() * (1 + 1e-12) - 10.0 * (n_ + k_ + 2) * kEps * scale;
  }

  int parameters() const { return k_; }

  // The entry-vertex form: J(p) = ∂f/∂z(z*; p) ∈ [J](Q) entrywise, A_C = J·M is linear in J's
  // entries and W affine in them, so λ_min(W) (concave) is smallest at a vertex of the box of the
  // entries of J that vary. Rigorous whatever the dependence on p (the enclosure contains every
  // J(p), p ∈ Q); loses only the correlation between entries. Used when at most
  // kMaxVaryingEntries entries vary; NaN otherwise (−inf when an enclosure is unbounded).
  double EntryVertexLower(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) const {
    if (!enclosed_) return -kInf;
    Eigen::MatrixXd J_mid, J_rad;
    if (!EncloseJacobian(lo, hi, &J_mid, &J_rad)) return -kInf;
    std::vector<std::pair<int, int>> varying;
    for (int i = 0; i < n_; ++i)
      for (int a = 0; a < n_ + m_; ++a)
        if (J_rad(i, a) > 0) varying.emplace_back(i, a);
    if (static_cast<int>(varying.size()) > kMaxVaryingEntries) return std::numeric_limits<double>::quiet_NaN();
    const Eigen::MatrixXd mid = J_mid * M_;
    const Eigen::MatrixXd A_t = L_t_ * mid * L_inv_t_;
    const Eigen::MatrixXd W_mid = -(A_t + A_t.transpose()) - psi_ * Eigen::MatrixXd::Identity(n_, n_);
    // ∂W/∂J_ia = −(Lᵀe_i · M_a L⁻ᵀ + its transpose) (M_a row a of M), times the entry's radius.
    std::vector<Eigen::MatrixXd> step;
    Eigen::MatrixXd magnitude = W_mid.cwiseAbs();
    for (const auto& [i, a] : varying) {
      const Eigen::MatrixXd one = L_t_.col(i) * (M_.row(a) * L_inv_t_);
      step.push_back(-J_rad(i, a) * (one + one.transpose()));
      magnitude += step.back().cwiseAbs();
    }
    double ignored = 0.0;
    const double lowest = MinEigenvalueOverVertices(W_mid, step, &ignored);
    // The rounding of the products and the eigensolver's error: a few n·u of the magnitudes.
    const Eigen::MatrixXd reach = L_t_abs_ * ((J_mid.cwiseAbs() + J_rad) * M_.cwiseAbs()) * L_inv_t_abs_;
    return lowest - 10.0 * (n_ + m_ + 2) * kEps * (reach.norm() + magnitude.norm());
  }

  // The best lower bound of λ_min(S′(p), R) over [lo, hi] of the interval form (first order in the
  // width), the centred form (second order; with `centred` only: 2^k vertices) and the entry-vertex
  // form, tried in that order; returned as soon as it reaches `enough`.
  double Lower(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, bool centred,
               double enough = std::numeric_limits<double>::infinity()) const {
    double best = BoxLower(lo, hi);
    if (best >= enough) return best;
    if (centred) best = std::max(best, CentredLower(lo, hi));
    if (best >= enough) return best;
    const double entry_vertex = EntryVertexLower(lo, hi);
    if (!std::isnan(entry_vertex)) best = std::max(best, entry_vertex);
    return best;
  }

  // A lower bound of λ_min(S′(p), R) over the box [lo, hi] by the interval form (first order in
  // the width; −inf when an enclosure is unbounded).
  double BoxLower(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) const {
    if (!enclosed_) return -kInf;
    Eigen::MatrixXd mid, rad;
    if (!EncloseClosedLoop(lo, hi, &mid, &rad)) return -kInf;
    const Eigen::MatrixXd A_t = L_t_ * mid * L_inv_t_;
    Eigen::MatrixXd W = -(A_t + A_t.transpose()) - psi_ * Eigen::MatrixXd::Identity(n_, n_);
    // rad Ã ≤ |Lᵀ| rad A_C |L⁻ᵀ|, plus the rounding of the two products (4n·u of their magnitudes).
    const Eigen::MatrixXd rad_t = L_t_abs_ * rad * L_inv_t_abs_ +
                                  4.0 * (n_ + 2) * kEps * (L_t_abs_ * mid.cwiseAbs() * L_inv_t_abs_);
    const Eigen::MatrixXd spread = rad_t + rad_t.transpose();
    if (!W.allFinite() || !spread.allFinite()) return -kInf;
    const double lambda = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(W, Eigen::EigenvaluesOnly).eigenvalues()(0);
    // The eigensolver's error: a few n·u·‖W‖.
    return lambda - spread.norm() * (1 + 1e-12) - 10.0 * n_ * kEps * W.norm();
  }

 private:
  // [J](Q) = ∂f/∂z(z*; Q) (moving form: over Z_e × Q), row-major n × (n + m).
  std::vector<Interval> JacobianOver(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) const {
    std::vector<Interval> in = z_box_;
    for (Eigen::Index k = 0; k < lo.size(); ++k) in.push_back(Interval(lo(k), hi(k)));
    std::vector<Interval> j(static_cast<std::size_t>(n_ * (n_ + m_)), Interval(0.0));
    jacobian_.Evaluate(std::span<const Interval>(in), std::span<Interval>(j));
    return j;
  }

  // [J](Q) as midpoints and radii; false when an entry is unbounded.
  bool EncloseJacobian(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, Eigen::MatrixXd* mid,
                       Eigen::MatrixXd* rad) const {
    const int nz = n_ + m_;
    const std::vector<Interval> j = JacobianOver(lo, hi);
    mid->resize(n_, nz);
    rad->resize(n_, nz);
    for (int i = 0; i < n_; ++i) {
      for (int a = 0; a < nz; ++a) {
        const Interval& v = j[static_cast<std::size_t>(i * nz + a)];
        if (!IsBounded(v)) return false;
        (*mid)(i, a) = boost::numeric::median(v);
        (*rad)(i, a) = v.upper() > v.lower() ? std::max(OutwardRounding::Up(v.upper() - (*mid)(i, a)),
                                                        OutwardRounding::Up((*mid)(i, a) - v.lower()))
                                            : 0.0;  // a point: exact
      }
    }
    return true;
  }

  // [A_C](Q) = [J](Q)·M as midpoints and radii; false when an entry is unbounded.
  bool EncloseClosedLoop(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, Eigen::MatrixXd* mid_out,
                         Eigen::MatrixXd* rad_out) const {
    const int nz = n_ + m_;
    const std::vector<Interval> j = JacobianOver(lo, hi);
    const auto J = [&](int i, int a) -> const Interval& { return j[static_cast<std::size_t>(i * nz + a)]; };
    Eigen::MatrixXd mid(n_, n_), rad(n_, n_);
    for (int i = 0; i < n_; ++i) {
      for (int k = 0; k < n_; ++k) {
        Interval a = J(i, k);
        for (int q = 0; q < m_; ++q) {
          if (model_.K(q, k) != 0) a = a - J(i, n_ + q) * Interval(model_.K(q, k));
        }
        if (!IsBounded(a)) return false;
        mid(i, k) = boost::numeric::median(a);
        rad(i, k) = a.upper() > a.lower()
                        ? std::max(OutwardRounding::Up(a.upper() - mid(i, k)), OutwardRounding::Up(mid(i, k) - a.lower()))
                        : 0.0;
      }
    }
    *mid_out = std::move(mid);
    *rad_out = std::move(rad);
    return true;
  }

  // L⁻¹ S′(p) L⁻ᵀ = −(Ã + Ãᵀ) − ψI at one p, the Jacobian taken at z (PointFor(p)).
  Eigen::MatrixXd ScaledAt(const std::vector<double>& z, const Eigen::VectorXd& p) const {
    const Eigen::MatrixXd A_t = L_t_ * ClosedLoopAt(jacobian_, model_, z, p) * L_inv_t_;
    return -(A_t + A_t.transpose()) - psi_ * Eigen::MatrixXd::Identity(n_, n_);
  }

  // z* or, in the moving form, Newton's z_e(p) (empty when it does not converge).
  std::vector<double> PointFor(const Eigen::VectorXd& p) const {
    return model_.moving_equilibrium ? equilibrium_->PointAt(p) : z_star_;
  }

  const ClosedLoopModel& model_;
  double psi_ = 0;
  bool enclosed_ = true;
  std::optional<LoopEquilibrium> equilibrium_;  // the moving form only
  std::vector<Interval> z_box_;  // z* as points, or Z_e in the moving form
  int n_ = 0, m_ = 0, k_ = 0;
  ExpressionProgram jacobian_, slopes_;  // ∂f/∂z, and ∂²f/∂z∂p_k (k-major)
  Eigen::MatrixXd L_t_, L_inv_t_, L_t_abs_, L_inv_t_abs_;  // Lᵀ, L⁻ᵀ and their magnitudes
  Eigen::MatrixXd M_;                                      // [I; −K]
  std::vector<double> z_star_;
};

struct SubBox {
  Eigen::VectorXd lo, hi;
  double lower = 0;
  bool operator<(const SubBox& other) const { return lower > other.lower; }  // smallest lower on top
};

// The parameters that vary over the box (a margin search holds the others at their nominal values).
std::vector<int> VaryingParameters(const ParameterBox& box) {
  std::vector<int> spans;
  for (int q = 0; q < box.size(); ++q)
    if (box.upper(q) > box.lower(q)) spans.push_back(q);
  return spans;
}

// Halves `parent` across its widest side relative to `width` (the root box's sides); false when
// that side cannot be split in floating point.
bool Bisect(const SubBox& parent, const Eigen::VectorXd& width, SubBox* left, SubBox* right) {
  Eigen::Index axis = 0;
  (parent.hi - parent.lo).cwiseQuotient(width).maxCoeff(&axis);
  const double cut = 0.5 * (parent.lo(axis) + parent.hi(axis));
  if (!(cut > parent.lo(axis) && cut < parent.hi(axis))) return false;
  *left = parent;
  *right = parent;
  left->hi(axis) = cut;
  right->lo(axis) = cut;
  return true;
}

// The preconditions of the branch and bounds below, in `caller`'s name.
void RequireParameterBox(const char* caller, const ClosedLoopModel& model, const Eigen::MatrixXd& R, double psi,
                         const ParameterBox& box) {
  if (!model.robust() || box.size() != model.parameters.size()) {
    throw PreconditionError(std::string(caller) + ": the model has no parameter box of that size");
  }
  if (R.rows() != static_cast<Eigen::Index>(model.x.size()) || R.cols() != R.rows() || !(psi > 0)) {
    throw PreconditionError(std::string(caller) + ": R must be n x n and psi > 0");
  }
}

// The certificate's R, ψ and linear numbers checked on one parameter box: φ_P there (capped by the
// nominal φ) and the largest invariant level with the remainder bound over the box.
class ScaleChecker {
 public:
  ScaleChecker(const ClosedLoopModel& model, const Certificate& c, const CertificateOptions& certificate_options,
               const RobustLinearOptions& linear)
      : model_(model), c_(c), linear_(linear), bounder_(model, c.R) {
    region_ = certificate_options.region;
    region_.level_cap = std::min(region_.level_cap, bounder_.InputBoundLevel(certificate_options.relative_margin));
  }

  RobustScalePoint Check(const ParameterBox& box) {
    RobustScalePoint point;
    const RobustLinearBound linear = BoundRobustLinear(model_, c_.R, c_.psi, box, linear_);
    point.phi = linear.bounded ? std::min(c_.robust->phi_nominal, linear.phi_lower * (1 - 1e-6)) : 0.0;
    if (!(point.phi > 0) || !(region_.level_cap > 0)) return point;
    bounder_.SetParameterBox(box);
    const RegionResult r = FindLargestRegion([&](double level) { return bounder_.Prove(level); }, point.phi, c_.psi,
                                             c_.lambda_min_R, c_.lambda_max_R, region_);
    point.holds = r.found;
    if (r.found) {
      point.region_c = r.region_c;
      point.ultimate_c = r.eta / point.phi;
    }
    return point;
  }

 private:
  const ClosedLoopModel& model_;
  const Certificate& c_;
  RobustLinearOptions linear_;
  RemainderBounder bounder_;
  RegionOptions region_;
};

}  // namespace

bool RobustLinearOptions::IsValid(std::string* error) const {
  std::string problem;
  if (max_boxes < 1) problem = "max_boxes = " + std::to_string(max_boxes) + ", expected >= 1";
  else if (!(relative_gap >= 0) || !std::isfinite(relative_gap)) problem = "relative_gap must be finite and >= 0";
  if (problem.empty()) return true;
  if (error) *error = "RobustLinearOptions: " + problem;
  return false;
}

bool RobustMarginOptions::IsValid(std::string* error) const {
  std::string problem;
  if (!(s_max >= 1) || !std::isfinite(s_max)) problem = "s_max must be finite and >= 1";
  else if (bisection_steps < 0 || parameter_steps < 0 || common_steps < 0) {
    problem = "bisection_steps, parameter_steps and common_steps must be >= 0";
  }
  else if (!linear.IsValid(&problem)) {}
  if (problem.empty()) return true;
  if (error) *error = "RobustMarginOptions: " + problem;
  return false;
}

RobustLinearBound BoundRobustLinear(const ClosedLoopModel& model, const Eigen::MatrixXd& R, double psi,
                                    const ParameterBox& box, const RobustLinearOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw PreconditionError("BoundRobustLinear: " + error);
  RequireParameterBox("BoundRobustLinear", model, R, psi, box);
  const LinearPart part(model, R, psi, box);
  RobustLinearBound out;
  const Eigen::VectorXd width = (box.upper - box.lower).cwiseMax(std::numeric_limits<double>::min());
  auto consider_point = [&](const Eigen::VectorXd& p) {
    const double v = part.PointValue(p);
    if (out.worst_point.size() == 0 || v < out.phi_upper) {
      out.phi_upper = v;
      out.worst_point = p;
    }
  };
  consider_point(box.nominal);
  std::priority_queue<SubBox> queue;
  const std::vector<int> spans = VaryingParameters(box);
  const bool centred = static_cast<int>(spans.size()) <= kMaxVertexParameters && !model.moving_equilibrium;
  SubBox root{box.lower, box.upper, part.Lower(box.lower, box.upper, centred)};
  consider_point(0.5 * (box.lower + box.upper));
  // The vertices: where the infimum sits for a monotone dependence, and a quick refutation.
  if (static_cast<int>(spans.size()) <= kMaxVertexParameters) {
    for (long vertex = 0; vertex < (1L << spans.size()); ++vertex) {
      Eigen::VectorXd p = box.lower;
      for (std::size_t b = 0; b < spans.size(); ++b)
        if ((vertex >> b) & 1) p(spans[b]) = box.upper(spans[b]);
      consider_point(p);
    }
  }
  queue.push(root);
  int count = 1;
  while (true) {
    const SubBox& worst = queue.top();
    const double gap = out.phi_upper - worst.lower;
    // A point with λ_min ≤ 0 decides that the linear part fails: no need to bound further.
    if (gap <= options.relative_gap * std::abs(out.phi_upper) || count >= options.max_boxes || !(out.phi_upper > 0)) break;
    SubBox parent = worst;
    queue.pop();
    SubBox left, right;
    if (!Bisect(parent, width, &left, &right)) {  // cannot split further
      queue.push(parent);
      break;
    }
    for (SubBox* child : {&left, &right}) {
      child->lower = part.Lower(child->lo, child->hi, centred);
      consider_point(0.5 * (child->lo + child->hi));
      queue.push(*child);
    }
    ++count;
  }
  const SubBox& worst = queue.top();
  out.boxes = static_cast<int>(queue.size());
  out.phi_lower = worst.lower;
  out.tightest_lower = worst.lo;
  out.tightest_upper = worst.hi;
  out.bounded = std::isfinite(worst.lower);
  if (!out.bounded) {
    out.detail = part.enclosed() ? "an enclosure of df/dz over a parameter sub-box is unbounded"
                                 : "the closed loop's equilibrium x_e(p) could not be enclosed over the box";
  }
  return out;
}

LinearDecision DecideRobustLinear(const ClosedLoopModel& model, const Eigen::MatrixXd& R, double psi,
                                  const ParameterBox& box, double target, const SubBoxTest& meets,
                                  const PointTest& member, int max_boxes) {
  if (max_boxes < 1) throw PreconditionError("DecideRobustLinear: max_boxes < 1");
  RequireParameterBox("DecideRobustLinear", model, R, psi, box);
  const LinearPart part(model, R, psi, box);
  LinearDecision out;
  const Eigen::VectorXd width = (box.upper - box.lower).cwiseMax(std::numeric_limits<double>::min());
  const bool centred = static_cast<int>(VaryingParameters(box).size()) <= kMaxVertexParameters;
  // A member point below the target ends the search (the claim is false in floating point).
  const auto consider_point = [&](const Eigen::VectorXd& p) {
    if (!member(p)) return;
    const double v = part.PointValue(p);
    if (v < out.worst_value) {
      out.worst_value = v;
      out.worst_point = p;
    }
    if (!(v >= target)) out.refuted = true;
  };
  std::priority_queue<SubBox> queue;
  // Examines one sub-box: done when it misses the set or its bound reaches the target.
  const auto examine = [&](const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
    ++out.boxes;
    if (!meets(lo, hi)) {
      ++out.discarded;
      return;
    }
    consider_point(0.5 * (lo + hi));
    const double lower = part.Lower(lo, hi, centred, target);
    if (!(lower >= target)) queue.push(SubBox{lo, hi, std::isnan(lower) ? -kInf : lower});
  };
  consider_point(box.nominal);
  examine(box.lower, box.upper);
  while (!queue.empty() && !out.refuted && out.boxes < max_boxes) {
    SubBox parent = queue.top();
    queue.pop();
    SubBox left, right;
    if (!Bisect(parent, width, &left, &right)) {  // cannot split further
      queue.push(parent);
      break;
    }
    examine(left.lo, left.hi);
    examine(right.lo, right.hi);
  }
  out.proven = queue.empty() && !out.refuted;
  return out;
}

std::vector<Eigen::MatrixXd> ClosedLoopMatricesAt(const ClosedLoopModel& model,
                                                  const std::vector<Eigen::VectorXd>& points) {
  if (!model.robust()) throw PreconditionError("ClosedLoopMatricesAt: the model has no parameter box");
  const ExpressionProgram jacobian = ExpressionProgram::Compile(RobustJacobian(model), RobustVariables(model));
  const std::vector<double> z_star = OperatingPoint(model);
  std::optional<LoopEquilibrium> equilibrium;
  if (model.moving_equilibrium) equilibrium.emplace(model);
  std::vector<Eigen::MatrixXd> out;
  for (const Eigen::VectorXd& p : points) {
    if (p.size() != model.parameters.size()) throw PreconditionError("ClosedLoopMatricesAt: a point of the wrong size");
    // At the loop's own equilibrium (Newton's; x* where it does not converge, a sample only).
    std::vector<double> z = equilibrium ? equilibrium->PointAt(p) : z_star;
    if (z.empty()) z = z_star;
    out.push_back(ClosedLoopAt(jacobian, model, z, p));
  }
  return out;
}

std::string DescribeParameterBox(const ParameterBox& box) {
  std::string out;
  for (int k = 0; k < box.size(); ++k) {
    if (k > 0) out += ", ";
    out += fmt::format("{} in [{:.6g}, {:.6g}]", box.names[static_cast<std::size_t>(k)], box.lower(k), box.upper(k));
  }
  return out;
}

RobustMargin FindRobustMargin(const ClosedLoopModel& model, const Certificate& certificate,
                              const CertificateOptions& certificate_options, const RobustMarginOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw PreconditionError("FindRobustMargin: " + error);
  if (!model.robust() || !certificate.robust || certificate.R.size() == 0 || !(certificate.psi > 0) ||
      !(certificate.lambda_min_R > 0)) {
    throw PreconditionError("FindRobustMargin: a robust model and a certificate with R and its numbers are needed");
  }
  ScaleChecker checker(model, certificate, certificate_options, options.linear);
  RobustMargin out;
  std::string last_failure;
  // Whether the certificate holds on `box`: φ_P > 0 there and some level is invariant.
  auto holds = [&](const ParameterBox& box) {
    ++out.evaluations;
    const RobustScalePoint point = checker.Check(box);
    if (!point.holds) last_failure = point.phi > 0 ? "region" : "linear part";
    return point.holds;
  };
  // The largest s in (0, s_max] for which `holds(scaled(s))`, by doubling or halving from 1 and then
  // bisection; *failed_at the smallest failing s seen (+inf when none).
  auto search = [&](const std::function<ParameterBox(double)>& scaled, int steps, double* failed_at,
                    std::string* limited_by) {
    double good = 0.0, bad = kInf;
    double s = 1.0;
    if (holds(scaled(s))) {
      good = s;
      while (good < options.s_max) {
        s = std::min(2 * good, options.s_max);
        if (holds(scaled(s))) {
          good = s;
        } else {
          bad = s;
          *limited_by = last_failure;
          break;
        }
      }
    } else {
      bad = s;
      *limited_by = last_failure;
      for (int k = 0; k < 12 && good == 0.0; ++k) {
        s = bad / 2;
        if (holds(scaled(s))) good = s;
        else {
          bad = s;
          *limited_by = last_failure;
        }
      }
    }
    for (int k = 0; k < steps && std::isfinite(bad) && good > 0; ++k) {
      const double mid = 0.5 * (good + bad);
      if (holds(scaled(mid))) good = mid;
      else {
        bad = mid;
        *limited_by = last_failure;
      }
    }
    *failed_at = bad;
    return good;
  };
  const ParameterBox& full = model.parameters;
  out.margin = search([&](double s) { return full.Scaled(s); }, options.bisection_steps, &out.failed_at, &out.limited_by);
  out.at_least = !std::isfinite(out.failed_at);
  // Which parameter limits it; meaningless when no scale holds at all.
  if (options.parameter_steps > 0 && full.size() > 1 && out.margin > 0) {
    double smallest = kInf;
    for (int k = 0; k < full.size(); ++k) {
      auto only_k = [&](double s) {
        ParameterBox box = full.Scaled(s);
        for (int q = 0; q < full.size(); ++q) {
          if (q == k) continue;
          box.lower(q) = box.upper(q) = full.nominal(q);
        }
        return box;
      };
      double failed = kInf;
      std::string ignored;
      const double m = search(only_k, options.parameter_steps, &failed, &ignored);
      out.parameter_margins.push_back(std::isfinite(failed) ? m : options.s_max);
      if (std::isfinite(failed) && m < smallest) {
        smallest = m;
        out.limiting_parameter = full.names[static_cast<std::size_t>(k)];
      }
    }
  } else if (full.size() == 1 && out.margin > 0) {
    out.limiting_parameter = full.names[0];
  }
  // Only above a certified box: each scale costs a semidefinite search and a region's proof, which
  // is worth it to say how far a certificate reaches, not to look for one below the spec's box.
  if (options.search_common_R && certificate.certified) {
    CommonRobustMargin common;
    ClosedLoopModel scaled = model;
    CertificateOptions designer = certificate_options;
    designer.prove = nullptr;  // the designer's bounds, as for the margin above
    designer.independent_bound = nullptr;
    designer.estimate = false;
    // A search when the linear part fails only: one program per scale, not two.
    designer.common_lyapunov = CertificateOptions::CommonSearch::kWhenLinearFails;
    // From 6 varying parameters on, each failing scale runs every cutting round of programs over
    // 2k + 32 samples (about 2.4 s on the manipulator): the informational margin then takes fewer
    // cutting rounds and bisection steps (it errs low: a scale it cannot prove is reported as
    // failed, never one it has not proven as held).
    const bool many = static_cast<int>(VaryingParameters(full).size()) >= kManyParameters;
    if (many) designer.common_cutting_rounds = std::min(designer.common_cutting_rounds, 2);
    const int common_steps = many ? std::min(options.common_steps, 2) : options.common_steps;
    const auto holds_somehow = [&](double s) {
      ++common.evaluations;
      const ParameterBox box = full.Scaled(s);
      if (checker.Check(box).holds) return true;
      scaled.parameters = box;
      return CertifyClosedLoop(scaled, certificate.S, designer).certified;
    };
    double good = out.margin, bad = kInf;
    if (out.at_least) {
      good = options.s_max;
    } else {
      for (double s = std::max(2 * good, std::min(1.0, out.failed_at)); std::isfinite(s);) {
        if (!holds_somehow(s)) {
          bad = s;
          break;
        }
        good = s;
        if (good >= options.s_max) break;
        s = std::min(2 * good, options.s_max);
      }
    }
    for (int k = 0; k < common_steps && std::isfinite(bad); ++k) {
      const double mid = good > 0 ? 0.5 * (good + bad) : 0.5 * bad;
      (holds_somehow(mid) ? good : bad) = mid;
    }
    common.margin = good;
    common.failed_at = bad;
    common.at_least = !std::isfinite(bad);
    out.common = common;
  }
  return out;
}

std::vector<RobustScalePoint> ScanRobustScale(const ClosedLoopModel& model, const Certificate& certificate,
                                              const CertificateOptions& certificate_options,
                                              const std::vector<double>& scales, const RobustLinearOptions& linear) {
  if (!model.robust() || !certificate.robust || certificate.R.size() == 0 || !(certificate.psi > 0) ||
      !(certificate.lambda_min_R > 0)) {
    throw PreconditionError("ScanRobustScale: a robust model and a certificate with R and its numbers are needed");
  }
  ScaleChecker checker(model, certificate, certificate_options, linear);
  std::vector<RobustScalePoint> out;
  for (double s : scales) {
    if (!(s >= 0) || !std::isfinite(s)) throw PreconditionError("ScanRobustScale: scales must be finite and >= 0");
    out.push_back(checker.Check(model.parameters.Scaled(s)));
    out.back().scale = s;
  }
  return out;
}

}  // namespace stabilis::certify
