#include "stabilis/certify/decrease_region.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "stabilis/certify/interval_eval.hpp"
#include "stabilis/certify/robust_certificate.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::certify {
namespace {

// f(x + Ty, u − KTy) over (x, u, y), T = L⁻ᵀ with R = LLᵀ: its Jacobian in z = (x, u) at z* is
// J(Ty) = ∂f/∂z(z* + MTy), the coordinates y in the role of the robust machinery's uncertain
// parameters. In y, Ω_c is the ball ‖y‖² ≤ c (up to T's rounding), whatever the states' units, and
// the law's deviation −KTy over a box of y is close to its true reach over the ball.
ClosedLoopModel ShiftedByTheError(const ClosedLoopModel& model, const Eigen::MatrixXd& T) {
  ClosedLoopModel shifted = model;
  const int n = static_cast<int>(model.x.size()), m = static_cast<int>(model.u.size());
  ParameterBox& box = shifted.parameters;
  for (int k = 0; k < n; ++k) {
    box.names.push_back("y" + std::to_string(k + 1));
    box.symbols.emplace_back(box.names.back());
  }
  std::vector<GiNaC::ex> e(static_cast<std::size_t>(n), GiNaC::ex(0));
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < n; ++j) {
      if (T(k, j) != 0) e[static_cast<std::size_t>(k)] += GiNaC::numeric(T(k, j)) * box.symbols[static_cast<std::size_t>(j)];
    }
  }
  GiNaC::exmap shift;
  for (int k = 0; k < n; ++k) shift[model.x[static_cast<std::size_t>(k)]] = model.x[static_cast<std::size_t>(k)] + e[static_cast<std::size_t>(k)];
  for (int j = 0; j < m; ++j) {
    GiNaC::ex u = model.u[static_cast<std::size_t>(j)];
    for (int k = 0; k < n; ++k) {
      if (model.K(j, k) != 0) u -= GiNaC::numeric(model.K(j, k)) * e[static_cast<std::size_t>(k)];
    }
    shift[model.u[static_cast<std::size_t>(j)]] = u;
  }
  shifted.f_uncertain.clear();
  for (const GiNaC::ex& f : model.f) shifted.f_uncertain.push_back(f.subs(shift));
  box.nominal = box.lower = box.upper = Eigen::VectorXd::Zero(n);
  return shifted;
}

// Rounds x up (down) by `margin` relative and two ulps (an exact 0 stays 0).
double RaiseBy(double x, double margin) { return x == 0 ? 0.0 : OutwardRounding::Up(x * (1.0 + margin), 2); }
double LowerBy(double x, double margin) { return OutwardRounding::Down(x * (1.0 - margin), 2); }

}  // namespace

bool DecreaseRegionOptions::IsValid(std::string* error) const {
  if (!(rate_fraction > 0 && rate_fraction < 1)) *error = "rate_fraction must be in (0, 1)";
  else if (max_boxes < 1 || growth_steps < 1 || bisection_steps < 0) *error = "max_boxes and growth_steps must be >= 1, bisection_steps >= 0";
  else if (!(level_cap > 0)) *error = "level_cap must be > 0";
  else if (!(relative_margin >= 0 && relative_margin < 1e-2)) *error = "relative_margin must be in [0, 1e-2)";
  else return true;
  return false;
}

std::string DescribeDecreaseMethod() {
  return "direct decrease: -(J(e)'R + R J(e) + (theta + phi')R) >= 0 for every e in Omega_c (J the closed loop's "
         "Jacobian, by branch and bound over the box around Omega_c), so V' <= -phi' V + lambda_max(R) w^2/theta (theta the "
         "weight of Young's inequality on 2e'Rw) with "
         "w the residual and disturbance terms only";
}

std::optional<DecreaseRecord> FindDecreaseRegion(const ClosedLoopModel& model, const Certificate& certificate,
                                                 const DecreaseRegionOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw PreconditionError("FindDecreaseRegion: " + error);
  model.Validate();
  const int n = static_cast<int>(model.x.size());
  const Certificate& c = certificate;
  if (model.robust() || c.R.rows() != n || c.R.cols() != n || !(c.phi > 0) || !(c.psi > 0) ||
      !(c.lambda_min_R > 0) || !(c.lambda_max_R >= c.lambda_min_R)) {
    return std::nullopt;
  }
  const double rate = LowerBy(options.rate_fraction * c.phi, options.relative_margin);
  if (!(rate > 0)) return std::nullopt;

  const Eigen::MatrixXd R = 0.5 * (c.R + c.R.transpose());
  const Eigen::LLT<Eigen::MatrixXd> llt(R);
  if (llt.info() != Eigen::Success) return std::nullopt;
  const Eigen::MatrixXd T = llt.matrixU().solve(Eigen::MatrixXd::Identity(n, n));  // L⁻ᵀ
  const Eigen::MatrixXd G = T.transpose() * R * T;  // ≈ I: Ω_c = {yᵀGy ≤ c}
  const Eigen::MatrixXd G_abs = G.cwiseAbs();
  const ClosedLoopModel shifted = ShiftedByTheError(model, T);
  const RemainderBounder bounder(model, c.R);
  const double cap = std::min(options.level_cap, bounder.InputBoundLevel(options.relative_margin));

  // The level search with the Young weight θ: N(e) = −(JᵀR + RJ + (θ + φ′)R), η = λ_max w̄²/θ.
  const auto search = [&](double theta) {
    DecreaseRecord out;
    out.rate = rate;
    out.young_weight = theta;
    struct Level {
      bool holds = false;
      LinearDecision decision;
      double w = 0, eta = 0;
      std::string why;
    };
    const auto test = [&](double level) {
      Level result;
      ++out.levels;
      // The disturbance part first: it is cheap and fails below λ_max w̄²/(θ φ′).
      const DeltaBound w = bounder.DisturbanceBound(level);
      if (!w.bounded) {
        result.why = "the residual and disturbance terms are not bounded: " + w.detail;
        return result;
      }
      // Stored with the residual counted twice: the verifier's enclosure of ‖f(x*, u*)‖, a value
      // that rounding dominates at an equilibrium, may differ from this one by a factor.
      result.w = RaiseBy(w.value + bounder.ResidualNormUpper(), 1e-2);
      // In interval arithmetic first: a residual of a few ulps makes η subnormal, where a relative
      // margin alone does not round up.
      result.eta = RaiseBy(
          (Interval(c.lambda_max_R) * Interval(result.w) * Interval(result.w) / Interval(theta)).upper(),
          options.relative_margin);
      if (!(result.eta < LowerBy(rate * level, options.relative_margin))) {
        result.why = fmt::format("the disturbance terms: eta = {:.6g} >= phi' c = {:.6g}", result.eta, rate * level);
        return result;
      }
      // The box around the ball, widened for G ≠ I in the last bits (|y_k|² ≤ c (G⁻¹)_kk).
      ParameterBox box = shifted.parameters;
      const Eigen::MatrixXd G_inv = G.inverse();
      box.upper.resize(n);
      for (int k = 0; k < n; ++k) box.upper(k) = RaiseBy(std::sqrt(level * G_inv(k, k)), 1e-9);
      box.lower = -box.upper;
      const double reach = RaiseBy(level, options.relative_margin);
      // A sub-box misses Ω_c when mᵀGm − 2|Gm|ᵀh > c (tᵀGt ≥ 0 for t = y − m), with the rounding of
      // the floating-point evaluation taken off.
      const SubBoxTest meets = [&](const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
        const Eigen::VectorXd mid = 0.5 * (lo + hi), h = 0.5 * (hi - lo);
        const Eigen::VectorXd Gm = G * mid;
        const double lower = mid.dot(Gm) - 2.0 * Gm.cwiseAbs().dot(h);
        const double rounding = 4.0 * (n + 2) * std::numeric_limits<double>::epsilon() *
                                (mid.cwiseAbs().dot(G_abs * mid.cwiseAbs()) + 2.0 * (G_abs * mid.cwiseAbs()).dot(h));
        return !(lower - rounding > reach);
      };
      const PointTest member = [&](const Eigen::VectorXd& y) { return y.dot(G * y) <= level; };
      result.decision = DecideRobustLinear(shifted, R, theta, box, rate, meets, member, options.max_boxes);
      result.holds = result.decision.proven;
      if (!result.holds) {
        if (result.decision.refuted) {
          result.why = fmt::format("the Jacobian condition fails at a point of Omega_c (smallest lambda_min(S'(e), R) "
                                   "{:.6g} < phi' = {:.6g})",
                                   result.decision.worst_value, rate);
        } else {
          result.why = fmt::format("not proven within {} sub-boxes", options.max_boxes);
        }
      }
      return result;
    };
  
    // A start where the Jacobian is nearly A_C's: the Rubio route's level, or a small ball.
    double start = c.region_c > 0 && std::isfinite(c.region_c) ? c.region_c : c.lambda_max_R * 1e-6;
    start = std::min(start, cap);
    Level good, bad;
    double good_c = 0, bad_c = 0;
    Level first = test(start);
    if (first.holds) {
      good = first, good_c = start;
      double level = start;
      for (int step = 0; step < options.growth_steps; ++step) {
        if (level >= cap) break;
        level = std::min(2.0 * level, cap);
        Level next = test(level);
        if (!next.holds) {
          bad = next, bad_c = level;
          break;
        }
        good = next, good_c = level;
      }
    } else {
      bad = first, bad_c = start;
      double level = start;
      for (int step = 0; step < options.growth_steps; ++step) {
        level *= 0.5;
        Level next = test(level);
        if (next.holds) {
          good = next, good_c = level;
          break;
        }
        bad = next, bad_c = level;
      }
    }
    if (good_c > 0 && bad_c > good_c) {
      for (int step = 0; step < options.bisection_steps; ++step) {
        const double mid = std::sqrt(good_c * bad_c);
        Level next = test(mid);
        if (next.holds) good = next, good_c = mid;
        else bad = next, bad_c = mid;
      }
    }
    if (!(good_c > 0)) {
      out.limited_by = bad.why.empty() ? "no level was tried" : bad.why;
      return out;
    }
    out.region_c = good_c;
    out.region_radius = LowerBy(boost::numeric::sqrt(Interval(good_c) / Interval(c.lambda_max_R)).lower(),
                                options.relative_margin);
    out.disturbance_bound = good.w;
    out.eta = good.eta;
    out.ultimate_c = RaiseBy((Interval(good.eta) / Interval(rate)).upper(), options.relative_margin);
    out.eps = RaiseBy((Interval(good.eta) / (Interval(c.lambda_min_R) * Interval(rate))).upper(), options.relative_margin);
    out.boxes = good.decision.boxes;
    out.discarded = good.decision.discarded;
    out.limited_by_cap = !(bad_c > 0) && good_c >= cap;
    out.limited_by = bad_c > 0 ? bad.why : (out.limited_by_cap ? "the level cap (the input bounds)" : "the search's range");
    return out;
  };
  // θ = φ′ asks the least of the Jacobian; θ = ψ the least of the disturbance (η's weight): the
  // second is tried when the disturbance limited the first.
  DecreaseRecord best = search(rate);
  if (c.psi > rate && (!(best.region_c > 0) || best.limited_by.rfind("the disturbance terms", 0) == 0)) {
    DecreaseRecord other = search(c.psi);
    other.levels += best.levels;
    if (other.region_c > best.region_c) best = other;
    else best.levels = other.levels;
  }
  return best;
}

}  // namespace stabilis::certify
