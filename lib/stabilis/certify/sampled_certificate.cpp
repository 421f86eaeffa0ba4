#include "stabilis/certify/sampled_certificate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <span>

#include <fmt/core.h>

#include "stabilis/certify/interval_eval.hpp"
#include "stabilis/certify/stein.hpp"
#include "stabilis/certify/zoh.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::certify {
namespace {

constexpr double kSampledUnbounded = std::numeric_limits<double>::infinity();

// ζ̄(c) and the hold's excursion r(c) by interval enclosures over the box E × (V ⊕ d_u)
// (sampled_certificate.hpp), for one R: the continuous certificate's RemainderBounder gives the
// widths, the enclosures of f and its Hessians and ‖f(x*, u*)‖.
class HoldRemainder {
 public:
  // A, B: the nominal linearisation Φ is made from; with parameter ranges ζ also carries
  // (∂f/∂z(z*; p) − [A B]) w over the box (the plant's first-order departure from A, B).
  HoldRemainder(const ClosedLoopModel& model, const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& R,
                double Ts)
      : model_(model), bounder_(model, R), Ts_(Ts), n_(static_cast<int>(model.x.size())),
        m_(static_cast<int>(model.u.size())), b_norm_(B.norm() * (1 + 1e-12)) {
    if (model.robust()) {
      std::vector<Interval> z_star;
      for (int k = 0; k < n_; ++k) z_star.push_back(Interval(model.x_star(k)));
      for (int j = 0; j < m_; ++j) z_star.push_back(Interval(model.u_star(j)));
      std::vector<Interval> J;
      bounder_.EncloseJacobian(z_star, &J);
      mismatch_ = Eigen::MatrixXd(n_, n_ + m_);
      for (int i = 0; i < n_; ++i)
        for (int a = 0; a < n_ + m_; ++a) {
          const double nominal = a < n_ ? A(i, a) : B(i, a - n_);
          mismatch_(i, a) = Magnitude(J[static_cast<std::size_t>(i * (n_ + m_) + a)] - Interval(nominal));
        }
    }
  }

  struct Value {
    double zeta_bar = kSampledUnbounded;
    Eigen::VectorXd excursion;
    bool bounded = false;
    std::string detail;
  };

  Eigen::VectorXd StateWidths(double c) const { return bounder_.BoxHalfWidths(c); }

  // ζ̄(c) and r(c), the iteration for r started from `start` (zero when empty).
  Value At(double c, const Eigen::VectorXd& start = Eigen::VectorXd()) const {
    Value out;
    const Eigen::VectorXd h = bounder_.BoxHalfWidths(c), g = bounder_.GainReach(c);
    const double du = model_.input_bound, dx = model_.state_bound;
    std::vector<Interval> z(n_ + m_, Interval(0.0));
    auto set_box = [&](const Eigen::VectorXd& r) {
      for (int k = 0; k < n_; ++k) z[k] = Interval(model_.x_star(k)) + Interval(-(h(k) + r(k)), h(k) + r(k));
      for (int j = 0; j < m_; ++j) z[n_ + j] = Interval(model_.u_star(j)) + Interval(-(g(j) + du), g(j) + du);
    };
    // A priori enclosure of the hold: r ← 1.001 Tₛ (sup_E |f| + d̄_x) until Tₛ (sup_E |f| + d̄_x) ≤ r.
    Eigen::VectorXd r = start.size() == n_ ? start : Eigen::VectorXd::Zero(n_);
    std::vector<Interval> fz, hz;
    bool enclosed = false;
    for (int iteration = 0; iteration < 60 && !enclosed; ++iteration) {
      set_box(r);
      bounder_.EncloseF(z, &fz);
      Eigen::VectorXd need(n_);
      enclosed = true;
      for (int k = 0; k < n_; ++k) {
        need(k) = (Interval(Ts_) * (Interval(Magnitude(fz[k])) + Interval(dx))).upper();
        if (!std::isfinite(need(k))) {
          out.detail = fmt::format("f{} is unbounded on the hold's box", k + 1);
          return out;
        }
        if (need(k) > r(k)) enclosed = false;
      }
      if (!enclosed) r = need * 1.001;
    }
    if (!enclosed) {
      out.detail = "the a-priori enclosure of the hold did not converge (Ts too long for this level)";
      return out;
    }
    set_box(r);
    bounder_.EncloseHessian(z, &hz);
    std::vector<double> w(n_ + m_);
    for (int k = 0; k < n_; ++k) w[k] = h(k) + r(k);
    for (int j = 0; j < m_; ++j) w[n_ + j] = g(j) + du;
    std::vector<double> quad(n_);
    std::size_t idx = 0;
    const int nz = n_ + m_;
    for (int i = 0; i < n_; ++i) {
      Interval q(0.0);
      for (int a = 0; a < nz; ++a)
        for (int b = a; b < nz; ++b, ++idx) {
          const double mag = Magnitude(hz[idx]);
          if (!std::isfinite(mag)) {
            out.detail = fmt::format("a second derivative of f{} is unbounded on the hold's box", i + 1);
            return out;
          }
          q = q + Interval(a == b ? 0.5 : 1.0) * Interval(mag) * Interval(w[a]) * Interval(w[b]);
        }
      quad[i] = q.upper();
    }
    Interval quad_norm(0.0);
    for (double q : quad) quad_norm = quad_norm + boost::numeric::square(Interval(q));
    // Parameter ranges: |(∂f/∂z(z*; p) − [A B]) w|_i ≤ Σ_a |ΔJ_ia| w_a over the box.
    Interval linear_norm(0.0);
    for (Eigen::Index i = 0; i < mismatch_.rows(); ++i) {
      Interval row(0.0);
      for (int a = 0; a < nz; ++a) row = row + Interval(mismatch_(i, a)) * Interval(w[a]);
      linear_norm = linear_norm + boost::numeric::square(Interval(row.upper()));
    }
    out.zeta_bar = (Interval(bounder_.ResidualNormUpper()) + Interval(b_norm_) * Interval(du) +
                    boost::numeric::sqrt(linear_norm) + boost::numeric::sqrt(quad_norm) + Interval(dx))
                       .upper();
    out.excursion = r;
    out.bounded = std::isfinite(out.zeta_bar);
    return out;
  }

  // The largest level at which u* − K e stays within the input bounds on Ω_c (+inf without).
  double InputBoundLevel(double margin) const { return bounder_.InputBoundLevel(margin); }

 private:
  const ClosedLoopModel& model_;
  RemainderBounder bounder_;
  double Ts_;
  int n_, m_;
  double b_norm_;
  Eigen::MatrixXd mismatch_;  // |∂f/∂z(z*; P) − [A B]| entrywise, upper ends (empty without ranges)
};

// Linear numbers at Tₛ: Φ, R, ρ, ν, g, rounded outward by `margin`.
struct SampledLinear {
  SampledCertificate cert;
  bool ok = false;
};

SampledLinear LinearPart(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& K, double Ts,
                         double psi_request, double margin, const std::string& time_unit) {
  SampledLinear out;
  SampledCertificate& s = out.cert;
  s.sample_period = Ts;
  const ZeroOrderHold zoh = DiscretizeZeroOrderHold(A, B, K, Ts);
  s.Phi = zoh.Phi;
  const Eigen::Index n = A.rows();
  // ψ_max from ρ(Φ), then the Stein solve at the requested (or half the largest) shift.
  const Eigen::VectorXcd eig = Eigen::EigenSolver<Eigen::MatrixXd>(s.Phi, false).eigenvalues();
  s.spectral_radius = eig.cwiseAbs().maxCoeff();
  s.psi_max = s.spectral_radius > 0 ? -2.0 * std::log(s.spectral_radius) / Ts : kSampledUnbounded;
  if (!(s.spectral_radius < 1.0)) {
    s.status = SampledCertificate::Status::kNoSolution;
    s.message = fmt::format("the sampled loop is not stable at Ts = {:.6g} {}: spectral radius of Phi = {:.6g} >= 1", Ts, time_unit,
                            s.spectral_radius);
    return out;
  }
  s.psi = psi_request > 0 ? psi_request : (std::isfinite(s.psi_max) ? 0.5 * s.psi_max : 0.0);
  const SteinSolution stein = SolveShiftedStein(s.Phi, Eigen::MatrixXd::Identity(n, n), s.psi, Ts);
  if (stein.status == SteinSolution::Status::kNoSolution) {
    s.status = SampledCertificate::Status::kNoSolution;
    s.message = fmt::format("psi = {:.6g} is not below psi_max = {:.6g} of the sampled loop", s.psi, s.psi_max);
    return out;
  }
  Eigen::LLT<Eigen::MatrixXd> llt(stein.R);
  if (!stein.ok() || llt.info() != Eigen::Success) {
    s.status = SampledCertificate::Status::kNumericalFailure;
    s.message = "the Stein solve failed: " + stein.message;
    return out;
  }
  s.R = stein.R;
  const Eigen::VectorXd lr = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(s.R, Eigen::EigenvaluesOnly).eigenvalues();
  const double eps = std::numeric_limits<double>::epsilon();
  const double slack = 10.0 * static_cast<double>(n) * eps * lr(n - 1);
  s.lambda_min_R = lr(0) * (1 - margin) - slack;
  s.lambda_max_R = lr(n - 1) * (1 + margin) + slack;
  if (!(s.lambda_min_R > 0)) {
    s.status = SampledCertificate::Status::kNumericalFailure;
    s.message = "R is too ill-conditioned for its smallest eigenvalue to be proven";
    return out;
  }
  s.mu = OutwardRounding::Up(s.lambda_max_R / s.lambda_min_R, 2);
  const Eigen::MatrixXd P = s.Phi.transpose() * s.R * s.Phi;
  const Eigen::VectorXd lp = Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd>(
                                 0.5 * (P + P.transpose()), s.R, Eigen::EigenvaluesOnly)
                                 .eigenvalues();
  const double rho2 = std::max(0.0, lp(n - 1)) * (1 + margin) + 10.0 * static_cast<double>(n) * eps * s.mu;
  s.contraction = OutwardRounding::Up(std::sqrt(rho2), 2);
  if (!(s.contraction < 1.0)) {
    s.status = SampledCertificate::Status::kNumericalFailure;
    s.message = fmt::format("||Phi||_R = {:.6g} is not below 1 after rounding", s.contraction);
    return out;
  }
  const Eigen::MatrixXd sym = 0.5 * (A + A.transpose());
  const Eigen::VectorXd ls = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(sym, Eigen::EigenvaluesOnly).eigenvalues();
  // Strictly above μ₂(A) (the verifier proves νI − (A + Aᵀ)/2 ≻ 0, which for A = 0 needs ν > 0).
  s.log_norm = ls(n - 1) + (std::abs(ls(n - 1)) * margin + 10.0 * static_cast<double>(n) * eps * sym.norm()) + 1e-300;
  // g = Tₛ expm1(νTₛ)/(νTₛ), rounded up.
  const double x = s.log_norm * Ts;
  const double g = x == 0 ? Ts : Ts * std::expm1(x) / x;
  s.hold_gain = OutwardRounding::Up(g * (1 + margin), 4);
  out.ok = true;
  return out;
}

struct LevelValue {
  bool holds = false;
  double beta = kSampledUnbounded;  // √λ_max g ζ̄(c)
  HoldRemainder::Value hold;
};

// With `verifier` (the independent verifier's enclosure of the same hold), ζ̄ is the larger of the
// two and r one that the verifier accepts too (widened by 1 % until it does, at most 8 times).
LevelValue Evaluate(const HoldRemainder& hold, const SampledCertificate& s, double c, double margin,
                    const HoldBoundFunction& verifier = nullptr) {
  LevelValue out;
  out.hold = hold.At(c);
  if (!out.hold.bounded) return out;
  if (verifier) {
    bool accepted = false;
    for (int attempt = 0; attempt < 8 && !accepted && out.hold.bounded; ++attempt) {
      const Eigen::VectorXd& r = out.hold.excursion;
      const auto [zeta, encloses] = verifier(c, std::vector<double>(r.data(), r.data() + r.size()));
      if (encloses && std::isfinite(zeta)) {
        out.hold.zeta_bar = std::max(out.hold.zeta_bar, zeta);
        accepted = true;
      } else if (!encloses) {
        out.hold = hold.At(c, r * 1.01);
      } else {
        break;
      }
    }
    if (!accepted) {
      out.hold.bounded = false;
      return out;
    }
  }
  out.hold.zeta_bar = OutwardRounding::Up(out.hold.zeta_bar * (1 + margin), 2);
  out.beta = (boost::numeric::sqrt(Interval(s.lambda_max_R)) * Interval(s.hold_gain) * Interval(out.hold.zeta_bar)).upper();
  const double room = ((Interval(1.0) - Interval(s.contraction)) * boost::numeric::sqrt(Interval(c))).lower();
  out.holds = out.beta < room * (1 - margin);
  return out;
}

// U(c) = (β/(1 − ρ))², rounded up.
double AttractedLevel(double beta, double contraction) {
  return boost::numeric::square(Interval(beta) / (Interval(1.0) - Interval(contraction))).upper();
}

// The region, the chain and the final box for the linear numbers in `s`.
void NonlinearPart(const ClosedLoopModel& model, const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                   const SampledCertificateOptions& options,
                   double margin, SampledCertificate* s) {
  const HoldRemainder hold(model, A, B, s->R, s->sample_period);
  const HoldBoundFunction verifier =
      options.independent_hold ? options.independent_hold(s->R, s->lambda_min_R) : HoldBoundFunction();
  auto evaluate = [&](double c) { return Evaluate(hold, *s, c, margin, verifier); };
  const RegionOptions& ro = options.region;
  double cap = std::min(ro.level_cap, hold.InputBoundLevel(margin));
  const double c_lo = s->lambda_min_R * ro.radius_min * ro.radius_min;
  double c_hi = std::min(cap, s->lambda_max_R * ro.radius_max * ro.radius_max);
  // Geometric scan upward; the largest level that holds, then bisection to the next failing one.
  double best = 0, fail_above = 0;
  for (double c = c_lo; c <= c_hi * (1 + 1e-12); c *= ro.grid_factor * ro.grid_factor) {
    if (evaluate(c).holds) {
      best = c;
      fail_above = 0;
    } else if (best > 0 && fail_above == 0) {
      fail_above = c;
    }
  }
  if (best == 0) {
    s->status = SampledCertificate::Status::kNoRegion;
    s->message = fmt::format("no level of the sampled loop at Ts = {:.6g} {} is invariant: the hold's remainder "
                             "exceeds (1 - ||Phi||_R) sqrt(c) on every scanned level",
                             s->sample_period, options.time_unit);
    return;
  }
  if (fail_above == 0 && best * ro.grid_factor * ro.grid_factor > c_hi) {
    if (evaluate(c_hi).holds) best = c_hi; else fail_above = c_hi;
  }
  if (fail_above > 0) {
    double lo = best, hi = fail_above;
    for (int k = 0; k < ro.bisection_steps; ++k) {
      const double mid = std::sqrt(lo * hi);
      (evaluate(mid).holds ? lo : hi) = mid;
    }
    best = lo;
  }
  double region = best * (1 - ro.level_backoff);
  LevelValue top = evaluate(region);
  if (!top.holds) top = evaluate(region = best);
  s->region_c = region;
  s->radius = OutwardRounding::Down(std::sqrt(region / s->lambda_max_R), 2);
  s->zeta_bar = top.hold.zeta_bar;
  s->excursion = top.hold.excursion;
  // Chain: c_{j+1} = U_j + ½ (c_j − U_j) while it shortens the level by more than chain_stop.
  s->chain = {region};
  s->chain_excursion = {top.hold.excursion};
  double finite_time = 0;
  double c = region;
  LevelValue at = top;
  for (int step = 0; step < options.chain_steps; ++step) {
    const double U = AttractedLevel(at.beta, s->contraction);
    const double next = U + 0.5 * (c - U);
    // Near the region level the links are short (U(c) ≈ c there); the stop applies below half of it.
    if (!(next < c) || (c < 0.5 * region && !(next < c * (1 - options.chain_stop)))) break;
    const LevelValue v = evaluate(next);
    if (!v.holds) break;
    // Samples to cross from √c to √next: ⌈ln((√next − √U)/(√c − √U))/ln ρ⌉.
    const double ratio = (std::sqrt(next) - std::sqrt(U)) / (std::sqrt(c) - std::sqrt(U));
    finite_time += std::ceil(std::log(ratio) / std::log(s->contraction) + 1e-9) * s->sample_period;
    s->chain.push_back(next);
    s->chain_excursion.push_back(v.hold.excursion);
    c = next;
    at = v;
  }
  s->attracting_c = c;
  s->ultimate_c = AttractedLevel(at.beta, s->contraction);
  s->finite_time = OutwardRounding::Up(finite_time * (1 + 1e-12), 2);
  const Eigen::VectorXd h = hold.StateWidths(c);
  s->final_box = (h + at.hold.excursion).unaryExpr([](double v) { return OutwardRounding::Up(v, 2); });
  s->status = SampledCertificate::Status::kCertified;
  s->certified = !options.prove;
  s->message = fmt::format("sampled loop at Ts = {:.6g} {}: ||Phi||_R <= {:.6g}, region c = {:.6g} (radius {:.4g}), "
                           "ultimate level {:.4g}{}",
                           s->sample_period, options.time_unit, s->contraction, s->region_c, s->radius, s->ultimate_c,
                           model.robust() ? "; for every parameter in the box (Phi at the nominal parameters, the "
                                            "plant's departure from it in zeta_bar)"
                                          : "");
}

// Whether any region is found at Tₛ (the bisection's predicate; no prover).
bool Certifies(const ClosedLoopModel& model, const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double Ts,
               const SampledCertificateOptions& options) {
  SampledLinear lin = LinearPart(A, B, model.K, Ts, options.psi, options.relative_margin, options.time_unit);
  if (!lin.ok) return false;
  SampledCertificateOptions quick = options;
  quick.prove = nullptr;
  quick.independent_hold = nullptr;
  quick.chain_steps = 0;
  quick.region.bisection_steps = 0;
  NonlinearPart(model, A, B, quick, options.relative_margin, &lin.cert);
  return lin.cert.status == SampledCertificate::Status::kCertified;
}

}  // namespace

std::string SampledStatusToString(SampledCertificate::Status status) {
  switch (status) {
    case SampledCertificate::Status::kCertified: return "certified";
    case SampledCertificate::Status::kNoRegion: return "no_region";
    case SampledCertificate::Status::kNotProvable: return "not_provable";
    case SampledCertificate::Status::kNoSolution: return "no_solution";
    case SampledCertificate::Status::kNumericalFailure: return "numerical_failure";
  }
  return "numerical_failure";
}

bool StringToSampledStatus(const std::string& text, SampledCertificate::Status* out) {
  using S = SampledCertificate::Status;
  for (S s : {S::kCertified, S::kNoRegion, S::kNotProvable, S::kNoSolution, S::kNumericalFailure}) {
    if (text == SampledStatusToString(s)) {
      *out = s;
      return true;
    }
  }
  return false;
}

SampledCertificate CertifySampledLoop(const ClosedLoopModel& model, const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                      double sample_period, const SampledCertificateOptions& options) {
  model.Validate();
  const auto n = static_cast<Eigen::Index>(model.x.size()), m = static_cast<Eigen::Index>(model.u.size());
  if (A.rows() != n || A.cols() != n || B.rows() != n || B.cols() != m) {
    throw PreconditionError("sampled certificate: A must be n x n and B n x m for the loop's n states and m inputs");
  }
  if (!(sample_period > 0) || !std::isfinite(sample_period)) {
    throw PreconditionError("sampled certificate: the sample period must be a finite number > 0 s");
  }
  SampledCertificate out;
  std::optional<SampledCertificate> refused;  // the last claim the verifier did not prove
  double margin = options.relative_margin;
  for (int attempt = 0; attempt < std::max(1, options.prove_attempts); ++attempt, margin *= 1000) {
    SampledLinear lin = LinearPart(A, B, model.K, sample_period, options.psi, margin, options.time_unit);
    out = lin.cert;
    if (lin.ok) NonlinearPart(model, A, B, options, margin, &out);
    if (out.status != SampledCertificate::Status::kCertified || !options.prove) {
      // Wider margins that lose the region say less than the verifier's reason for the narrower one.
      if (refused) out = *refused;
      break;
    }
    out.certified = true;  // the claim as it would be written
    const verify::VerificationReport report = options.prove(out);
    out.verification = report.BriefReport();
    if (report.verified()) break;
    out.certified = false;
    out.status = SampledCertificate::Status::kNotProvable;
    out.message = "the independent verifier did not prove the sampled certificate: " + out.verification;
    refused = out;
  }
  if (options.largest_period && out.status != SampledCertificate::Status::kNumericalFailure) {
    // Bisection between a certified and a failing period, both found by doubling from Tₛ.
    double lo = 0, hi = 0;
    if (Certifies(model, A, B, sample_period, options)) {
      lo = sample_period;
      for (hi = 2 * sample_period; hi < 1e6 * sample_period && Certifies(model, A, B, hi, options); hi *= 2) lo = hi;
    } else {
      hi = sample_period;
      for (lo = sample_period / 2; lo > 1e-6 * sample_period && !Certifies(model, A, B, lo, options); lo /= 2) hi = lo;
      if (!Certifies(model, A, B, lo, options)) lo = 0;
    }
    if (lo > 0) {
      for (int k = 0; k < options.period_bisection_steps && hi / lo > 1 + 1e-4; ++k) {
        const double mid = std::sqrt(lo * hi);
        (Certifies(model, A, B, mid, options) ? lo : hi) = mid;
      }
    }
    out.largest_sample_period = lo;
  }
  return out;
}

}  // namespace stabilis::certify
