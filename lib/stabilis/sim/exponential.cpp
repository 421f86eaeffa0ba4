#include "stabilis/sim/exponential.hpp"

#include "stabilis/model/error.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace stabilis::sim {
namespace {

constexpr double kStepSafety = 0.9;     // as Rodas4
constexpr double kMaxGrowth = 6.0;  // bound of the proposal h_new / h
constexpr int kTaylorDegree = 11;  // of φ₅(X), ‖X‖₁ ≤ ½: 2^−12 · 5!/17! < 1e-16 relative
constexpr double kScaledNorm = 0.5;
constexpr double kDrift = 0.05;  // h‖J − L‖₁ above which a checked L is replaced

// y += M x (N×N column-major, plain loops: at N ≈ 7 they beat Eigen's general kernels).
void AddMatVec(const Eigen::MatrixXd& M, const Eigen::VectorXd& x, Eigen::VectorXd& y) {
  const int n = static_cast<int>(x.size());
  const double* m = M.data();
  double* out = y.data();
  for (int k = 0; k < n; ++k) {
    const double xk = x(k);
    const double* col = m + static_cast<size_t>(k) * n;
    for (int i = 0; i < n; ++i) out[i] += col[i] * xk;
  }
}

// C = A B for N×N matrices already sized (no temporaries).
void Product(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, Eigen::MatrixXd& C) {
  C.noalias() = A * B;
}

}  // namespace

PhiFunctions::PhiFunctions(int n) : x_(n, n) {
  for (Eigen::MatrixXd& m : phi_) m.resize(n, n);
  for (Eigen::MatrixXd& m : half_) m.resize(n, n);
  for (Eigen::MatrixXd& m : products_) m.resize(n, n);
}

int PhiFunctions::Compute(const Eigen::MatrixXd& Z) {
  const double norm = Z.cwiseAbs().colwise().sum().maxCoeff();
  int s = 1;
  if (norm > kScaledNorm)
    s = std::max(1, static_cast<int>(std::ceil(std::log2(norm / kScaledNorm))));
  x_ = Z * std::ldexp(1.0, -s);
  // φ_K(X) = Σ_{j=0..p} X^j / (j+K)! by Horner, then φ_k = X φ_{k+1} + I/k! down to φ₀.
  double factorial = 1;  // (p + K)!
  for (int k = 2; k <= kTaylorDegree + kMaxPhi; ++k) factorial *= k;
  Eigen::MatrixXd& top = phi_[kMaxPhi];
  top.setIdentity();
  top /= factorial;
  for (int j = kTaylorDegree - 1; j >= 0; --j) {
    factorial /= (j + kMaxPhi + 1);  // (j + K)!
    Product(x_, top, products_[0]);
    top = products_[0];
    top.diagonal().array() += 1.0 / factorial;
  }
  double inverse_factorial[kMaxPhi + 1];
  inverse_factorial[0] = 1;
  for (int k = 1; k <= kMaxPhi; ++k) inverse_factorial[k] = inverse_factorial[k - 1] / k;
  for (int k = kMaxPhi - 1; k >= 0; --k) {
    Product(x_, phi_[k + 1], phi_[k]);
    phi_[k].diagonal().array() += inverse_factorial[k];
  }
  for (int level = 0; level < s; ++level) {
    if (level == s - 1) {
      for (int k = 0; k < kHalfPhi; ++k) half_[k] = phi_[k + 1];
    }
    // φ_k(2X) = 2^{−k} (φ₀ φ_k + Σ_{j=1..k} φ_j/(k−j)!), from the old φ's; φ₀(2X) = φ₀².
    for (int k = 0; k <= kMaxPhi; ++k) Product(phi_[0], phi_[k], products_[k]);
    for (int k = kMaxPhi; k >= 1; --k) {
      Eigen::MatrixXd& next = products_[k];
      for (int j = 1; j <= k; ++j) next += inverse_factorial[k - j] * phi_[j];
      next *= std::ldexp(1.0, -k);
    }
    for (int k = 0; k <= kMaxPhi; ++k) phi_[k].swap(products_[k]);
  }
  return s;
}

EulerPathGramian::EulerPathGramian(int n) : gram(n, n), half_gram(n, n) {
  for (Eigen::MatrixXd* m : {&x_, &p_, &w_, &g11_, &g12_, &a_, &b_, &c_, &t1_, &t2_, &t3_}) m->resize(n, n);
}

void EulerPathGramian::Compute(const Eigen::MatrixXd& Z) {
  const double norm = std::max(1.0, Z.cwiseAbs().colwise().sum().maxCoeff());
  const int m = std::max(1, static_cast<int>(std::ceil(std::log2(8 * norm))));
  const double theta0 = std::ldexp(1.0, -m);  // θ₀ ‖Ā‖₁ ≤ 1/8
  x_ = theta0 * Z;
  // E(θ₀) = [P W; 0 I]: W = θ₀ φ₁(X) by Horner on φ₁'s Taylor polynomial (degree 10:
  // (1/8)^11 / 12! < 1e-18), P = I + X W / θ₀.
  constexpr int kDegree = 10;
  double factorial = 1;  // (j + 1)!
  for (int k = 2; k <= kDegree + 1; ++k) factorial *= k;
  w_.setIdentity();
  w_ /= factorial;
  for (int j = kDegree - 1; j >= 0; --j) {
    factorial /= (j + 2);
    t1_.noalias() = x_ * w_;
    w_ = t1_;
    w_.diagonal().array() += 1.0 / factorial;
  }
  p_.noalias() = x_ * w_;
  p_.diagonal().array() += 1.0;
  w_ *= theta0;
  // G(θ₀) = θ₀ Σ_k Y_k/(k+1)!, Y₀ = Ē, Y_{k+1} = X̄ᵀY_k + Y_k X̄ with X̄ = θ₀Ā = [X θ₀I; 0 0]; in
  // blocks Y = [A B; Bᵀ C]: A' = XᵀA + AX, B' = XᵀB + θ₀A, C' = θ₀(B + Bᵀ). ‖ℒ_X̄‖ ≤ 1/4:
  // 15 terms leave (1/4)^15/16! < 1e-21.
  constexpr int kTerms = 15;
  a_.setIdentity();
  b_.setZero();
  c_.setZero();
  g11_ = a_;
  g12_ = b_;
  gram = c_;
  factorial = 1;
  for (int k = 1; k <= kTerms; ++k) {
    t1_.noalias() = x_.transpose() * a_;
    t2_.noalias() = x_.transpose() * b_;
    c_ = theta0 * (b_ + b_.transpose());
    b_ = t2_ + theta0 * a_;
    a_ = t1_ + t1_.transpose();
    factorial *= (k + 1);
    g11_ += a_ / factorial;
    g12_ += b_ / factorial;
    gram += c_ / factorial;
  }
  g11_ *= theta0;
  g12_ *= theta0;
  gram *= theta0;
  // m doublings: G(2θ) = G + EᵀGE, E(2θ) = E², in blocks (G₁₁, G₁₂, G₂₂ = gram):
  //   G₁₁ += PᵀG₁₁P,  G₁₂ += Pᵀ(G₁₁W + G₁₂),  G₂₂ = 2G₂₂ + Wᵀ(G₁₁W + G₁₂) + G₁₂ᵀW,
  //   W = PW + W,  P = P².
  for (int k = 0; k < m; ++k) {
    if (k == m - 1) half_gram = 0.5 * (gram + gram.transpose());
    t2_ = g12_;
    t2_.noalias() += g11_ * w_;        // G₁₁W + G₁₂ (old)
    t3_.noalias() = g12_.transpose() * w_;  // G₁₂ᵀW (old)
    gram *= 2;
    gram.noalias() += w_.transpose() * t2_;
    gram += t3_;
    g12_.noalias() += p_.transpose() * t2_;
    t1_.noalias() = g11_ * p_;
    g11_.noalias() += p_.transpose() * t1_;
    t1_ = w_;
    t1_.noalias() += p_ * w_;
    w_ = t1_;
    t1_.noalias() = p_ * p_;
    p_ = t1_;
  }
  gram = 0.5 * (gram + gram.transpose());
}

ExponentialRK4::ExponentialRK4(int size, const RosenbrockOptions& options)
    : n_(size),
      o_(options),
      L_(std::max(size, 1), std::max(size, 1)),
      J_(L_.rows(), L_.cols()),
      Z_(L_.rows(), L_.cols()),
      phi_(L_.rows()),
      gramian_(L_.rows()) {
  std::string error;
  if (size < 1 || !o_.IsValid(size, &error)) {
    throw PreconditionError("ExponentialRK4: " +
                                (size < 1 ? fmt::format("size = {} must be >= 1", size) : error));
  }
  for (StepMatrices& c : cache_) {
    for (Eigen::MatrixXd* m :
         {&c.half_phi1, &c.a32, &c.phi1, &c.phi2, &c.a52, &c.a54, &c.b4, &c.b5}) {
      m->resize(size, size);
    }
  }
  for (Eigen::VectorXd* v :
       {&y0_, &f0_, &y_new_, &f_new_, &u_, &fu_, &d2_, &d3_, &d23_, &d4_, &d5_, &d6_, &ye_, &tmp_}) {
    v->resize(size);
  }
}

void ExponentialRK4::IntegrateSquaredDeviation(const Eigen::VectorXd& center, double atol) {
  if (center.size() != n_ || !center.allFinite() || !(atol > 0) || !std::isfinite(atol)) {
    throw PreconditionError(
        fmt::format("ExponentialRK4::IntegrateSquaredDeviation: center has {} entries for {} "
                    "components (must be equal and finite), atol = {} (must be > 0)",
                    center.size(), n_, atol));
  }
  center_ = center;
  ise_atol_ = atol;
  ise_on_ = true;
  ise_ = 0;
  for (StepMatrices& c : cache_) {
    for (Eigen::MatrixXd* m : {&c.gram, &c.moment2, &c.moment3, &c.dense4, &c.dense5})
      m->resize(n_, n_);
    c.l_version = -1;  // recompute with the new matrices
  }
}

void ExponentialRK4::RefreshLinearPart(RosenbrockSystem& system, const double* y) {
  system.Jacobian(y, L_);
  ++stats_.jacobian_evaluations;
  ++stats_.refreshes;
  ++l_version_;
  l_fresh_ = true;
}

const ExponentialRK4::StepMatrices& ExponentialRK4::Matrices(double h) {
  ++uses_;
  StepMatrices* oldest = &cache_[0];
  for (StepMatrices& c : cache_) {
    if (c.l_version == l_version_ && std::fabs(c.h - h) <= kSameStep * h) {
      c.last_use = uses_;
      return c;
    }
    if (c.last_use < oldest->last_use) oldest = &c;
  }
  StepMatrices& c = *oldest;
  Z_ = h * L_;
  phi_.Compute(Z_);
  ++stats_.phi_evaluations;
  c.h = h;
  c.l_version = l_version_;
  c.last_use = uses_;
  c.half_phi1 = (0.5 * h) * phi_.half(1);
  c.a32 = h * phi_.half(2);
  c.phi1 = h * phi_.phi(1);
  c.phi2 = h * phi_.phi(2);
  c.a52 = h * (0.5 * phi_.half(2) - phi_.phi(3) + 0.25 * phi_.phi(2) - 0.5 * phi_.half(3));
  c.a54 = (0.25 * h) * phi_.half(2) - c.a52;
  c.b4 = h * (4 * phi_.phi(3) - phi_.phi(2));
  c.b5 = h * (4 * phi_.phi(2) - 8 * phi_.phi(3));
  if (ise_on_) {
    gramian_.Compute(Z_);
    c.gram = (h * h * h) * gramian_.gram;
    c.moment2 = (h * h) * (phi_.phi(2) - 2 * phi_.phi(3) + 2 * phi_.phi(4));
    c.moment3 = (h * h) * (phi_.phi(2) - 3 * phi_.phi(3) + 6 * phi_.phi(4) - 6 * phi_.phi(5));
    c.dense4 = (0.5 * h) * (phi_.half(3) - 0.5 * phi_.half(2));
    c.dense5 = h * (phi_.half(2) - phi_.half(3));
  }
  return c;
}

void ExponentialRK4::Remainder(const Eigen::VectorXd& u, const Eigen::VectorXd& fu,
                               Eigen::VectorXd& d) {
  tmp_ = y0_ - u;  // D = F(U) − F₀ + L (y₀ − U)
  d = fu - f0_;
  AddMatVec(L_, tmp_, d);
}

double ExponentialRK4::SquaredDeviation(const StepMatrices& m, double h, double* err) {
  // z_E(τ) = z₀ + v(τ): ∫‖z_E‖² = h‖z₀‖² + 2 z₀ᵀ h² φ₂ F₀ + F₀ᵀ h³ G F₀.
  tmp_ = y0_ - center_;  // z₀
  u_.setZero();
  AddMatVec(m.phi2, f0_, u_);  // h φ₂ F₀
  fu_.setZero();
  AddMatVec(m.gram, f0_, fu_);
  const double along = h * tmp_.squaredNorm() + 2 * h * tmp_.dot(u_) + f0_.dot(fu_);
  // The departure r = y − y_E at τ = h (R) and, by the dense output, at h/2 (r½).
  d2_ = y_new_ - ye_;  // R
  d3_.setZero();
  AddMatVec(m.dense4, d4_, d3_);
  AddMatVec(m.dense5, d5_, d3_);  // r½
  // ∫ (τ/h)² z_E dτ and ∫ (τ/h)³ z_E dτ.
  d23_ = (h / 3) * tmp_;
  AddMatVec(m.moment2, f0_, d23_);
  fu_ = (h / 4) * tmp_;
  AddMatVec(m.moment3, f0_, fu_);
  // r(τ) = β s² + γ s³ (s = τ/h): through r(0) = 0, r'(0) = 0, r(h/2) = r½, r(h) = R.
  auto correction = [&](const Eigen::VectorXd& beta, const Eigen::VectorXd& gamma) {
    return 2 * (beta.dot(d23_) + gamma.dot(fu_)) +
           h * (beta.squaredNorm() / 5 + beta.dot(gamma) / 3 + gamma.squaredNorm() / 7);
  };
  tmp_ = 8 * d3_ - d2_;  // β
  u_ = d2_ - tmp_;       // γ = R − β
  const double cubic = correction(tmp_, u_);
  u_.setZero();
  const double quadratic = correction(d2_, u_);  // r = s² R
  const double increment = along + cubic;
  const double scale = ise_atol_ + o_.rtol * std::fabs(increment);
  const double r = (cubic - quadratic) / scale;
  *err = std::sqrt((*err * *err * n_ + r * r) / (n_ + 1));
  return increment;
}

double ExponentialRK4::Step(RosenbrockSystem& system, double h, double* increment) {
  const StepMatrices& m = Matrices(h);
  constexpr double inf = std::numeric_limits<double>::infinity();
  auto f = [&](const Eigen::VectorXd& at, Eigen::VectorXd& out) {
    ++stats_.rhs_evaluations;
    return system.Rhs(at.data(), out.data()) && out.allFinite();
  };
  // U₂ (kept in y_new_ while U₃ and U₅ need it), D₂.
  y_new_ = y0_;
  AddMatVec(m.half_phi1, f0_, y_new_);
  if (!f(y_new_, fu_)) return inf;
  Remainder(y_new_, fu_, d2_);
  // U₃ = U₂ + h φ_{2,½} D₂, D₃.
  u_ = y_new_;
  AddMatVec(m.a32, d2_, u_);
  if (!f(u_, fu_)) return inf;
  Remainder(u_, fu_, d3_);
  d23_ = d2_ + d3_;
  // U₅'s first part while U₂ is at hand: U₂ + h a₅₂ (D₂ + D₃).
  AddMatVec(m.a52, d23_, y_new_);
  // U₄ = y₀ + h φ₁ F₀ + h φ₂ (D₂ + D₃), D₄, with y_E(h) = y₀ + h φ₁ F₀ kept in ye_.
  ye_ = y0_;
  AddMatVec(m.phi1, f0_, ye_);
  u_ = ye_;
  AddMatVec(m.phi2, d23_, u_);
  if (!f(u_, fu_)) return inf;
  Remainder(u_, fu_, d4_);
  // U₅ = U₂ + h a₅₂ (D₂ + D₃) + h a₅₄ D₄, D₅.
  AddMatVec(m.a54, d4_, y_new_);
  if (!f(y_new_, fu_)) return inf;
  Remainder(y_new_, fu_, d5_);
  // y₁ = y₀ + h φ₁ F₀ + h b₄ D₄ + h b₅ D₅, F(y₁), D₆.
  y_new_ = ye_;
  AddMatVec(m.b4, d4_, y_new_);
  AddMatVec(m.b5, d5_, y_new_);
  if (!f(y_new_, f_new_)) return inf;
  Remainder(y_new_, f_new_, d6_);
  // e = h b₄ (D₄ − D₆).
  d6_ = d4_ - d6_;
  u_.setZero();
  AddMatVec(m.b4, d6_, u_);
  double err = o_.ErrorNorm(y0_.data(), y_new_.data(), u_.data());
  *increment = 0;
  if (ise_on_) *increment = SquaredDeviation(m, h, &err);
  return std::isfinite(err) ? err : inf;
}

ExponentialRK4::Status ExponentialRK4::Integrate(RosenbrockSystem& system, double t, double t_end,
                                                 double* y, double* h, double* t_reached) {
  Eigen::Map<Eigen::VectorXd> y_out(y, n_);
  y0_ = y_out;
  Status status = Status::kOk;
  const double span = t_end - t;
  // The call's steps are span / 2^level; the first level is the smallest whose step is within
  // the proposal.
  const double proposal = *h > 0 ? *h : span;
  int level = 0;  // at most 52: a smaller step is below the rounding of t anyway
  while (level < 52 && std::ldexp(span, -level) > proposal * (1 + kSameStep)) ++level;
  long remaining = 1L << level;  // steps of the current size left to land on t_end
  double h_prop = proposal;
  if (!(span > 0)) {
    *t_reached = t;
    return Status::kOk;
  }
  ++stats_.rhs_evaluations;
  if (!system.Rhs(y, f0_.data()) || !f0_.allFinite()) {
    *t_reached = t;
    return Status::kRhsNotFinite;
  }
  if (l_version_ == 0) RefreshLinearPart(system, y);
  double step = std::ldexp(span, -level);
  while (remaining > 0) {
    if (stats_.steps + stats_.rejected >= o_.max_steps) {
      status = Status::kTooManySteps;
      break;
    }
    if (step <=
        16 * std::numeric_limits<double>::epsilon() * std::max(std::fabs(t), std::fabs(t_end))) {
      status = Status::kStepSizeUnderflow;
      break;
    }
    double increment = 0;
    const double err = Step(system, step, &increment);
    const double raw = err > 0 ? kStepSafety * std::pow(err, -0.25) : kMaxGrowth;
    if (err <= 1) {
      ++stats_.steps;
      --remaining;
      ise_ += increment;
      t = remaining == 0 ? t_end : t + step;
      y0_ = y_new_;
      f0_ = f_new_;
      l_fresh_ = false;
      h_prop = step * std::min(raw, kMaxGrowth);
      // A step that cannot cover what is left of the interval may be held back by a stale L:
      // compare L with the Jacobian here (cheap next to the φ's) and take it when they differ
      // by more than kDrift in h‖·‖₁, where the remainder's stiffness starts to cost accuracy.
      if (remaining > 0 && h_prop < static_cast<double>(remaining) * step) {
        system.Jacobian(y0_.data(), J_);
        ++stats_.jacobian_evaluations;
        if (step * (J_ - L_).cwiseAbs().colwise().sum().maxCoeff() > kDrift) {
          L_.swap(J_);
          ++stats_.refreshes;
          ++l_version_;
          l_fresh_ = true;
        }
      }
      if (raw >= 2 && remaining > 0 && remaining % 2 == 0) {
        step *= 2;
        remaining /= 2;
      }
      continue;
    }
    ++stats_.rejected;
    if (!l_fresh_) {  // first suspect the linear part: refresh it at y₀ and retry the same step
      RefreshLinearPart(system, y0_.data());
      continue;
    }
    // A fresh L and still too large: divide the step by the power of two the error asks for.
    int halvings = 1;
    if (std::isfinite(err)) {
      while (halvings < 4 && std::ldexp(1.0, halvings) * raw < 1) ++halvings;
    } else {
      halvings = 2;
    }
    if (remaining > (1L << 52)) {  // 2^52 steps to go: the step is below the rounding of t
      status = Status::kStepSizeUnderflow;
      break;
    }
    step = std::ldexp(step, -halvings);
    remaining <<= halvings;
    h_prop = step;
  }
  y_out = y0_;
  *h = h_prop;
  *t_reached = t;
  return status;
}

}  // namespace stabilis::sim
