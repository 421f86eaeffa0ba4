#include "stabilis/certify/verify_internal/remainder_prover.hpp"

#include <arb_mat.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include "stabilis/certify/verify_definiteness.hpp"

namespace stabilis::certify::verify::internal {
namespace {

constexpr double kNoEnclosure = std::numeric_limits<double>::infinity();

// √(Σ |x_k|²), an upper bound from the magnitudes' upper ends.
Ball NormUpper(const std::vector<Ball>& x) {
  Ball sum(0.0);
  for (const Ball& v : x) {
    const Ball m(v.MagnitudeUpper());
    sum += m * m;
  }
  return Sqrt(sum);
}

double Up(const Ball& x) { return x.Upper(); }

// The next double above / below a non-negative bound read from the spec (the decimal it came
// from lies within half an ulp).
double NextUp(double x) { return x == 0 ? 0.0 : std::nextafter(x, kNoEnclosure); }
double NextDown(double x) { return x == 0 ? 0.0 : std::nextafter(x, 0.0); }

// Upper bound of the 2-norm of a set of n × m matrices given by entrywise magnitude bounds:
// min(‖|B|‖_F, √(‖|B|‖₁ ‖|B|‖_∞)).
double MatrixNormUpper(const std::vector<double>& magnitudes, int rows, int cols) {
  Ball frobenius(0.0);
  std::vector<Ball> row_sum(static_cast<std::size_t>(rows), Ball(0.0));
  std::vector<Ball> col_sum(static_cast<std::size_t>(cols), Ball(0.0));
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      const Ball b(magnitudes[static_cast<std::size_t>(i * cols + j)]);
      frobenius += b * b;
      row_sum[static_cast<std::size_t>(i)] += b;
      col_sum[static_cast<std::size_t>(j)] += b;
    }
  }
  Ball inf_norm(0.0), one_norm(0.0);
  for (const Ball& b : row_sum) inf_norm = Max(inf_norm, b);
  for (const Ball& b : col_sum) one_norm = Max(one_norm, b);
  return std::min(Up(Sqrt(frobenius)), Up(Sqrt(inf_norm * one_norm)));
}

// The smallest double ≥ x with at most 30 significant bits (x > 0 finite; others unchanged).
double QuantizeUp(double x) {
  if (!(x > 0) || !std::isfinite(x)) return x;
  int exponent = 0;
  const double mantissa = std::frexp(x, &exponent);  // x = mantissa · 2^exponent, mantissa in [0.5, 1)
  return std::ldexp(std::ceil(std::ldexp(mantissa, 30)), exponent - 30);
}

// A parameter ball as a constant of the evaluation's number type: zero derivatives (exact zeros,
// so that the jets skip them).
Ball ParameterConstant(const Ball& p, const Ball&) { return p; }
Dual<Ball> ParameterConstant(const Ball& p, const Dual<Ball>& like) {
  Dual<Ball> d = FromRational(Rational(0), like);
  d.value = p;
  return d;
}
Taylor2<Ball> ParameterConstant(const Ball& p, const Taylor2<Ball>& like) {
  Taylor2<Ball> t = FromRational(Rational(0), like);
  t.value = p;
  return t;
}

}  // namespace

template <typename T>
std::vector<T> RemainderProver::EvaluateOverBox(std::vector<T> z, const T& like) const {
  if (!robust_) return f_.Evaluate(z, like);
  for (const Ball& p : parameters_.box) z.push_back(ParameterConstant(p, like));
  return parameters_.f->Evaluate(z, like);
}

PointLinearization LinearizeAt(const ExpressionTree& f, const std::vector<Real>& z_star) {
  const std::size_t nz = z_star.size();
  const Real zero(Rational(0));
  std::vector<Dual<Real>> z;
  for (std::size_t k = 0; k < nz; ++k) {
    Dual<Real> d{z_star[k], std::vector<Real>(nz, zero)};
    d.grad[k] = Real(Rational(1));
    z.push_back(std::move(d));
  }
  const Dual<Real> like{zero, std::vector<Real>(nz, zero)};
  const std::vector<Dual<Real>> out = f.Evaluate(z, like);
  PointLinearization lin;
  for (const auto& d : out) {
    lin.f0.push_back(d.value);
    lin.J.push_back(d.grad);
  }
  return lin;
}

RemainderProver::RemainderProver(const ExpressionTree& f, const std::vector<Real>& z_star, const Eigen::MatrixXd& K,
                                 const std::vector<std::vector<Real>>& A_C, const Eigen::MatrixXd& R, double r_lo,
                                 const DisturbanceBounds& disturbances)
    : RemainderProver(f, z_star, K, A_C, R, r_lo, disturbances, ParameterBox{}) {}

RemainderProver::RemainderProver(const ExpressionTree& f, const std::vector<Real>& z_star, const Eigen::MatrixXd& K,
                                 const std::vector<std::vector<Real>>& A_C, const Eigen::MatrixXd& R, double r_lo,
                                 const DisturbanceBounds& disturbances, const ParameterBox& parameters)
    : f_(f), K_(K), R_(R), A_C_(A_C), r_lo_(r_lo), disturbances_(disturbances) {
  n_ = static_cast<int>(R.rows());
  m_ = static_cast<int>(K.rows());
  for (const Real& v : z_star) z_star_.push_back(v.ball());
  robust_ = parameters.f != nullptr && !parameters.box.empty();
  if (robust_) parameters_ = parameters;
  moving_ = robust_ && parameters.centre.size() == z_star_.size();
  centre_ = moving_ ? parameters.centre : z_star_;

  // f(z*) (robust: over P), and D = ∂f/∂z(z*)·M − A_C in exact arithmetic where possible
  // (robust: D ≡ 0, A_C(p) being ∂f/∂z(z*; p)·M by definition).
  const PointLinearization lin = LinearizeAt(f, z_star);
  std::vector<Ball> f0;
  if (robust_) {
    f0 = EvaluateOverBox(z_star_, Ball(0.0));
  } else {
    for (const Real& v : lin.f0) f0.push_back(v.ball());
  }
  f0_norm_upper_ = Up(NormUpper(f0));
  constant_upper_ = moving() ? 0.0 : f0_norm_upper_;
  mismatch_zero_ = true;
  std::vector<Ball> mismatch;
  for (int i = 0; i < n_ && !robust_; ++i) {
    for (int k = 0; k < n_; ++k) {
      Real d = lin.J[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)] -
               A_C[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)];
      for (int j = 0; j < m_; ++j) {
        if (K(j, k) == 0) continue;
        d = d - lin.J[static_cast<std::size_t>(i)][static_cast<std::size_t>(n_ + j)] *
                    Real(Rational::FromDouble(K(j, k)));
      }
      mismatch_zero_ = mismatch_zero_ && d.IsExactZero();
      mismatch.push_back(d.ball());
    }
  }
  mismatch_frobenius_ = mismatch_zero_ ? 0.0 : Up(NormUpper(mismatch));

  // R⁻¹ enclosed (Cholesky in ball arithmetic; fails unless R is provably positive definite).
  arb_mat_t Rb, Rinv;
  arb_mat_init(Rb, n_, n_);
  arb_mat_init(Rinv, n_, n_);
  for (int i = 0; i < n_; ++i)
    for (int j = 0; j < n_; ++j) arb_set_d(arb_mat_entry(Rb, i, j), R(i, j));
  r_inverse_ok_ = arb_mat_spd_inv(Rinv, Rb, kBallPrecision) != 0;
  for (int i = 0; i < n_; ++i) {
    for (int j = 0; j < n_; ++j) {
      Ball b;
      arb_set(b.get(), arb_mat_entry(Rinv, i, j));
      r_inverse_.push_back(std::move(b));
    }
  }
  arb_mat_clear(Rb);
  arb_mat_clear(Rinv);
  lambda_min_estimate_ = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(R, Eigen::EigenvaluesOnly).eigenvalues()(0);

  auto norm_upper = [](double norm, const std::vector<double>& parts) {
    if (parts.empty()) return NextUp(norm);
    Ball sum(0.0);
    for (double b : parts) sum += Square(Ball(NextUp(b)));
    return Up(Sqrt(sum));
  };
  input_norm_upper_ = norm_upper(disturbances.input_norm, disturbances.input);
  state_norm_upper_ = norm_upper(disturbances.state_norm, disturbances.state);
}

std::vector<double> RemainderProver::BoxHalfWidths(double c) const {
  std::vector<double> w(static_cast<std::size_t>(n_), kNoEnclosure);
  if (!r_inverse_ok_) return w;
  for (int k = 0; k < n_; ++k) {
    w[static_cast<std::size_t>(k)] = Up(Sqrt(Ball(c) * r_inverse_[static_cast<std::size_t>(k * n_ + k)]));
  }
  return w;
}

double RemainderProver::GainReach(int j, double c) const {
  if (!r_inverse_ok_) return kNoEnclosure;
  Ball q(0.0);
  for (int a = 0; a < n_; ++a) {
    if (K_(j, a) == 0) continue;
    for (int b = 0; b < n_; ++b) {
      if (K_(j, b) == 0) continue;
      q += Ball(K_(j, a)) * r_inverse_[static_cast<std::size_t>(a * n_ + b)] * Ball(K_(j, b));
    }
  }
  return Up(Sqrt(Ball(c) * q));
}

Ball RemainderProver::RInverseForm(const std::vector<Ball>& g) const {
  if (!r_inverse_ok_ || g.size() != static_cast<std::size_t>(n_)) return Ball::Unbounded();
  Ball q(0.0);
  for (int a = 0; a < n_; ++a) {
    Ball row(0.0);
    for (int b = 0; b < n_; ++b) row += r_inverse_[static_cast<std::size_t>(a * n_ + b)] * g[static_cast<std::size_t>(b)];
    q += g[static_cast<std::size_t>(a)] * row;
  }
  return q;
}

std::vector<Ball> RemainderProver::BoxValues(double c) const {
  const std::size_t n = static_cast<std::size_t>(n_);
  const std::vector<double> w = BoxHalfWidths(c);
  std::vector<Ball> values;
  for (std::size_t k = 0; k < n; ++k) values.push_back(centre_[k] + Ball::Around(0.0, w[k]));
  for (int j = 0; j < m_; ++j) {
    Ball u = centre_[n + static_cast<std::size_t>(j)];
    for (std::size_t k = 0; k < n; ++k) {
      if (K_(j, static_cast<Eigen::Index>(k)) != 0) u -= Ball(K_(j, static_cast<Eigen::Index>(k))) * Ball::Around(0.0, w[k]);
    }
    // On Omega_c, |k_j'e| <= sqrt(c k_j' R^-1 k_j) (GainReach): the box's image intersected with it.
    const double reach = GainReach(j, c);
    if (std::isfinite(reach)) {
      const Ball& u_star = centre_[n + static_cast<std::size_t>(j)];
      const double lower = std::max(u.Lower(), (u_star - Ball(reach)).Lower());
      const double upper = std::min(u.Upper(), (u_star + Ball(reach)).Upper());
      if (lower <= upper) u = Ball::Hull(lower, upper);
    }
    values.push_back(std::move(u));
  }
  return values;
}

double RemainderProver::InputTerm(const std::vector<Ball>& values) const {
  if (m_ == 0 || !(input_norm_upper_ > 0)) return 0.0;
  const std::size_t n = static_cast<std::size_t>(n_), m = static_cast<std::size_t>(m_);
  const Ball zero(0.0);
  std::vector<Dual<Ball>> zu;
  for (std::size_t k = 0; k < n; ++k) zu.push_back({values[k], std::vector<Ball>(m, zero)});
  for (std::size_t j = 0; j < m; ++j) {
    const double widen = disturbances_.input.empty() ? input_norm_upper_ : NextUp(disturbances_.input[j]);
    Dual<Ball> d{values[n + j] + Ball::Around(0.0, widen), std::vector<Ball>(m, zero)};
    d.grad[j] = Ball(1.0);
    zu.push_back(std::move(d));
  }
  const Dual<Ball> like_u{zero, std::vector<Ball>(m, zero)};
  const std::vector<Dual<Ball>> b = EvaluateOverBox(zu, like_u);
  std::vector<double> magnitudes;
  for (const auto& row : b) {
    for (const Ball& entry : row.grad) magnitudes.push_back(entry.MagnitudeUpper());
  }
  const double b_norm = MatrixNormUpper(magnitudes, n_, m_);
  if (!std::isfinite(b_norm)) return kNoEnclosure;
  return Up(Ball(b_norm) * Ball(input_norm_upper_));
}

DeltaEnclosure RemainderProver::DisturbanceBound(double c) const {
  DeltaEnclosure out;
  out.value = kNoEnclosure;
  if (!(c >= 0) || !std::isfinite(c) || !r_inverse_ok_ || !std::isfinite(f0_norm_upper_)) {
    out.detail = "not enclosed: the level is not finite, R^-1 or f(x*, u*) could not be enclosed";
    return out;
  }
  const double input = InputTerm(BoxValues(c));
  if (!std::isfinite(input)) {
    out.detail = "the enclosure of df/du over the box around Omega_c widened by the input disturbance is unbounded";
    return out;
  }
  out.value = Up(Ball(constant_upper_) + Ball(input) + Ball(state_norm_upper_));
  out.bounded = std::isfinite(out.value);
  std::ostringstream text;
  text.precision(6);
  text << "|f(x*,u*)| " << f0_norm_upper_ << " + input " << input << " + state " << state_norm_upper_;
  out.detail = text.str();
  return out;
}

DeltaEnclosure RemainderProver::Bound(double c) const {
  DeltaEnclosure out;
  out.value = kNoEnclosure;
  if (!(c >= 0) || !std::isfinite(c)) {
    out.detail = "the level c is not a finite number >= 0";
    return out;
  }
  if (!r_inverse_ok_) {
    out.detail = "R^-1 could not be enclosed (R is not provably positive definite)";
    return out;
  }
  if (!std::isfinite(f0_norm_upper_)) {
    out.detail = "f(x*, u*) could not be enclosed";
    return out;
  }
  const std::size_t n = static_cast<std::size_t>(n_), nz = static_cast<std::size_t>(n_ + m_);
  const std::vector<double> w = BoxHalfWidths(c);
  const std::vector<Ball> values = BoxValues(c);

  // z over the box as second-order jets in e: x_k = x*_k + e_k, u_j = u*_j − Σ_k K_jk e_k.
  const Ball zero(0.0);
  const std::size_t packed = n * (n + 1) / 2;
  std::vector<Taylor2<Ball>> z;
  for (std::size_t k = 0; k < n; ++k) {
    Taylor2<Ball> t{values[k], std::vector<Ball>(n, zero), std::vector<Ball>(packed, zero)};
    t.grad[k] = Ball(1.0);
    z.push_back(std::move(t));
  }
  for (int j = 0; j < m_; ++j) {
    Taylor2<Ball> t{values[n + static_cast<std::size_t>(j)], std::vector<Ball>(n, zero),
                    std::vector<Ball>(packed, zero)};
    for (std::size_t k = 0; k < n; ++k) {
      if (K_(j, static_cast<Eigen::Index>(k)) != 0) t.grad[k] = Ball(-K_(j, static_cast<Eigen::Index>(k)));
    }
    z.push_back(std::move(t));
  }
  const Taylor2<Ball> like{zero, std::vector<Ball>(n, zero), std::vector<Ball>(packed, zero)};
  const std::vector<Taylor2<Ball>> jets = EvaluateOverBox(z, like);
  // The same box as jets in z = (x, u) itself, for bound (d): the Hessian before the pull-back
  // through K, and v the reach of each coordinate of (e, -K e) over Omega_c.
  const std::size_t packed_z = nz * (nz + 1) / 2;
  std::vector<Taylor2<Ball>> z_own;
  std::vector<double> v(nz);
  for (std::size_t a = 0; a < nz; ++a) {
    Taylor2<Ball> t{z[a].value, std::vector<Ball>(nz, zero), std::vector<Ball>(packed_z, zero)};
    t.grad[a] = Ball(1.0);
    v[a] = a < n ? w[a] : (z[a].value - centre_[a]).MagnitudeUpper();
    z_own.push_back(std::move(t));
  }
  const Taylor2<Ball> like_z{zero, std::vector<Ball>(nz, zero), std::vector<Ball>(packed_z, zero)};
  const std::vector<Taylor2<Ball>> jets_z = EvaluateOverBox(z_own, like_z);

  // Second-order term: t_i per component, the smaller of bounds (a) and (b).
  const Ball c_ball(c), r_lo(r_lo_);
  std::vector<Ball> half_t;
  for (int i = 0; i < n_; ++i) {
    const Taylor2<Ball>& jet = jets[static_cast<std::size_t>(i)];
    Eigen::MatrixXd mid(n_, n_), rad(n_, n_);
    Ball frobenius(0.0);
    bool finite = true;
    for (std::size_t p = 0; p < n; ++p) {
      for (std::size_t q = p; q < n; ++q) {
        const Ball& g = jet.hess[Taylor2<Ball>::Index(p, q, n)];
        if (!g.IsFinite()) finite = false;
        const double mid_pq = g.Mid();
        mid(p, q) = mid(q, p) = mid_pq;
        rad(p, q) = rad(q, p) = (g - Ball(mid_pq)).MagnitudeUpper();
        const Ball magnitude(g.MagnitudeUpper());
        frobenius += (p == q ? Ball(1.0) : Ball(2.0)) * magnitude * magnitude;
      }
    }
    if (!finite) {
      std::ostringstream text;
      text << "the enclosure of the second derivatives of f" << i + 1
           << " over the box around Omega_c is unbounded (a pole, or a function outside its domain)";
      out.detail = text.str();
      return out;
    }
    double t = Up(Sqrt(frobenius) / r_lo);  // (a)
    // (b): t R ∓ [G_i] ≻ 0 proven, from the floating-point estimate upward.
    if (t > 0 && mid.allFinite() && rad.allFinite()) {
      Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> pencil(mid, R_, Eigen::EigenvaluesOnly);
      if (pencil.info() == Eigen::Success && lambda_min_estimate_ > 0) {
        const double spectral = pencil.eigenvalues().cwiseAbs().maxCoeff();
        // Quantised upward to 30 significant bits: estimates that differ in their last bits
        // (another eigensolver path, another machine) try the same t.
        double candidate = QuantizeUp((spectral + rad.norm() / lambda_min_estimate_) * (1 + 1e-9) +
                                      1e-12 * mid.norm() / lambda_min_estimate_);
        for (int attempt = 0; attempt < 3 && candidate < t;
             ++attempt, candidate = QuantizeUp(candidate * (1 + std::pow(1e3, attempt) * 1e-6))) {
          bool proven = true;
          for (double sign : {-1.0, 1.0}) {
            Eigen::MatrixXd m_mid(n_, n_), m_rad(n_, n_);
            for (int p = 0; p < n_; ++p) {
              for (int q = p; q < n_; ++q) {
                const Ball entry = Ball(candidate) * Ball(R_(p, q)) +
                                   Ball(sign) * jet.hess[Taylor2<Ball>::Index(static_cast<std::size_t>(p),
                                                                               static_cast<std::size_t>(q), n)];
                const double em = entry.Mid();
                m_mid(p, q) = m_mid(q, p) = em;
                m_rad(p, q) = m_rad(q, p) = (entry - Ball(em)).MagnitudeUpper();
              }
            }
            if (!ProvePositiveDefiniteRigorous(m_mid, m_rad).proven()) {
              proven = false;
              break;
            }
          }
          if (proven) {
            t = candidate;
            break;
          }
        }
      }
    }
    // (c): |e'H e| <= sum_pq |H_pq| w_p w_q, each curvature weighed by its own coordinates' reach.
    Ball coordinatewise(0.0);
    for (std::size_t p = 0; p < n; ++p) {
      for (std::size_t q = p; q < n; ++q) {
        const Ball magnitude(jet.hess[Taylor2<Ball>::Index(p, q, n)].MagnitudeUpper());
        coordinatewise += (p == q ? Ball(1.0) : Ball(2.0)) * magnitude * Ball(w[p]) * Ball(w[q]);
      }
    }
    // (d): |(Me)'H_z (Me)| <= sum_ab |H_z,ab| v_a v_b, in z before the pull-back through K.
    Ball in_z(0.0);
    for (std::size_t a = 0; a < nz; ++a) {
      for (std::size_t b = a; b < nz; ++b) {
        const Ball magnitude(jets_z[static_cast<std::size_t>(i)].hess[Taylor2<Ball>::Index(a, b, nz)].MagnitudeUpper());
        in_z += (a == b ? Ball(1.0) : Ball(2.0)) * magnitude * Ball(v[a]) * Ball(v[b]);
      }
    }
    Ball best = Ball(0.5) * c_ball * Ball(t);
    for (const Ball& other : {Ball(0.5) * coordinatewise, Ball(0.5) * in_z}) {
      if (other.IsFinite() && other.Upper() < best.Upper()) best = other;
    }
    half_t.push_back(best);
  }
  const double quadratic = Up(NormUpper(half_t));

  // First-order mismatch ‖D e‖ ≤ ‖|D|‖_F √(c / r_lo).
  const double linear = mismatch_zero_ ? 0.0 : Up(Ball(mismatch_frobenius_) * Sqrt(c_ball / r_lo));

  // Input disturbance through ∂f/∂u over the box widened by the input bound.
  const double input = InputTerm(values);
  if (!std::isfinite(input)) {
    out.detail = "the enclosure of df/du over the box around Omega_c widened by the input disturbance is unbounded";
    return out;
  }
  (void)nz;

  const Ball total = Ball(constant_upper_) + Ball(linear) + Ball(quadratic) + Ball(input) + Ball(state_norm_upper_);
  out.value = Up(total);
  out.bounded = std::isfinite(out.value);
  std::ostringstream text;
  text.precision(6);
  if (moving()) {
    text << "over every p in the parameter box, about the moving equilibrium x_e(p): constant term 0 (f vanishes "
         << "there) + linear 0 (A_C(p) = df/dz(z_e(p);p) M) + second order " << quadratic << " + input " << input
         << " + state " << state_norm_upper_;
  } else if (robust_) {
    text << "over every p in the parameter box: sup_p |f(x*,u*;p)| " << f0_norm_upper_
         << " + linear 0 (D = 0: A_C(p) = df/dz(z*;p) M by construction) + second order " << quadratic
         << " + input " << input << " + state " << state_norm_upper_;
  } else {
    text << "|f(x*,u*)| " << f0_norm_upper_ << " + linear " << linear << " + second order " << quadratic
         << " + input " << input << " + state " << state_norm_upper_;
  }
  out.detail = text.str();
  return out;
}

bool RemainderProver::ScaleInto(double c, Eigen::VectorXd* e) const {
  for (int attempt = 0; attempt < 4; ++attempt) {
    Ball q(0.0);
    for (int i = 0; i < n_; ++i) {
      for (int j = 0; j < n_; ++j) q += Ball((*e)(i)) * Ball(R_(i, j)) * Ball((*e)(j));
    }
    const double upper = q.Upper();
    if (!std::isfinite(upper)) return false;
    if (upper <= c) return true;
    *e *= std::sqrt(c / upper) * (1 - 1e-12 * std::pow(10.0, attempt));
  }
  return false;
}

double RemainderProver::PointLowerBound(const Eigen::VectorXd& e) const {
  const std::size_t n = static_cast<std::size_t>(n_);
  std::vector<Ball> z;
  for (std::size_t k = 0; k < n; ++k) z.push_back(z_star_[k] + Ball(e(static_cast<Eigen::Index>(k))));
  for (int j = 0; j < m_; ++j) {
    Ball u = z_star_[n + static_cast<std::size_t>(j)];
    for (int k = 0; k < n_; ++k) {
      if (K_(j, k) != 0) u -= Ball(K_(j, k)) * Ball(e(k));
    }
    z.push_back(std::move(u));
  }
  std::vector<Ball> a_e(n, Ball(0.0));
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < n; ++k) a_e[i] += A_C_[i][k].ball() * Ball(e(static_cast<Eigen::Index>(k)));
  }
  // The disturbances tried: none, and each input channel at ± its bound.
  std::vector<std::vector<Ball>> inputs = {z};
  for (int j = 0; j < m_; ++j) {
    const double bound = disturbances_.input.empty() ? NextDown(disturbances_.input_norm)
                                                     : NextDown(disturbances_.input[static_cast<std::size_t>(j)]);
    if (bound <= 0) continue;
    for (double sign : {-1.0, 1.0}) {
      std::vector<Ball> zd = z;
      zd[n + static_cast<std::size_t>(j)] += Ball(sign * bound);
      inputs.push_back(std::move(zd));
    }
  }
  double best = 0.0;
  for (const auto& zi : inputs) {
    const std::vector<Ball> fz = f_.Evaluate(zi, Ball(0.0));
    // v = f(z + d_u) − A_C e, then the worst state disturbance: along v for a norm bound,
    // d_x,i = sign(v_i)·b_i for channel bounds.
    Ball sum(0.0);
    for (std::size_t i = 0; i < n; ++i) {
      const Ball v = fz[i] - a_e[i];
      if (!v.IsFinite()) return 0.0;
      const double extra = disturbances_.state.empty() ? 0.0 : NextDown(disturbances_.state[i]);
      const Ball magnitude(v.MagnitudeLower());
      sum += Square(magnitude + Ball(extra));
    }
    Ball norm = Sqrt(sum);
    if (disturbances_.state.empty()) norm += Ball(NextDown(disturbances_.state_norm));
    best = std::max(best, std::max(0.0, norm.Lower()));
  }
  return best;
}

double RemainderProver::WitnessLowerBound(double c, int random_points, unsigned seed) const {
  // The witnesses evaluate δ about x* at the nominal p; the moving form's δ is about x_e(p).
  if (!(c > 0) || !std::isfinite(c) || moving()) return 0.0;
  std::vector<Eigen::VectorXd> points;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(R_);
  for (int k = 0; k < n_; ++k) {
    const double lambda = eig.eigenvalues()(k);
    if (!(lambda > 0)) continue;
    for (double sign : {-1.0, 1.0}) points.push_back(sign * std::sqrt(c / lambda) * eig.eigenvectors().col(k));
  }
  const Eigen::LLT<Eigen::MatrixXd> llt(R_);
  if (llt.info() == Eigen::Success) {
    const Eigen::MatrixXd R_inv = llt.solve(Eigen::MatrixXd::Identity(n_, n_));
    for (int k = 0; k < n_; ++k) {
      if (!(R_inv(k, k) > 0)) continue;
      for (double sign : {-1.0, 1.0}) points.push_back(sign * std::sqrt(c / R_inv(k, k)) * R_inv.col(k));
    }
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> gauss;
    const Eigen::MatrixXd U = llt.matrixU();
    for (int r = 0; r < random_points; ++r) {
      Eigen::VectorXd w(n_);
      for (int k = 0; k < n_; ++k) w(k) = gauss(rng);
      if (w.norm() == 0) continue;
      points.push_back(std::sqrt(c) * U.triangularView<Eigen::Upper>().solve(w / w.norm()));
    }
  }
  double best = 0.0;
  for (Eigen::VectorXd& e : points) {
    if (!e.allFinite() || !ScaleInto(c, &e)) continue;
    best = std::max(best, PointLowerBound(e));
  }
  return best;
}

}  // namespace stabilis::certify::verify::internal
