#include "stabilis/certify/decrease_region.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "stabilis/certify/decrease_shell.hpp"
#include "stabilis/certify/interval_eval.hpp"
#include "stabilis/certify/moving_equilibrium.hpp"
#include "stabilis/certify/robust_certificate.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::certify {
namespace {

// f(z + E·Ty) over (x, u, y): E is (n + m) × k, T = L⁻ᵀ with LLᵀ the shape of Ω_c's image in the k
// coordinates. With E = M = [I; −K] (k = n) and R = LLᵀ, that is f(x + Ty, u − KTy), whose Jacobian
// in z at z* is J(Ty) = ∂f/∂z(z* + MTy). With E the unit columns of the k < n components ∂f/∂z
// depends on (JacobianComponents) and LLᵀ = Q⁻¹, Q = PR⁻¹Pᵀ (P the rows of M for them), the
// Jacobian at z* + E·Ty is J(e) for every e with Pe = Ty: the other components do not enter it.
// The coordinates y play the robust machinery's uncertain parameters; in y, the image of Ω_c is
// the ball ‖y‖² ≤ c (up to T's rounding), whatever the states' units.
// A robust model keeps its own parameters p first (f is then f(x, u; p)), and in the moving form
// the shift ξ = x_e(p) − x* follows them as parameters over Krawczyk's box `shift` (z = z* + Mξ +
// E·Ty, ξ not tied to p: looser, never unsound); y comes last. The result is a model about z*.
ClosedLoopModel ShiftedByTheError(const ClosedLoopModel& model, const Eigen::MatrixXd& E, const Eigen::MatrixXd& T,
                                  const EquilibriumEnclosure* shift) {
  ClosedLoopModel shifted = model;
  shifted.moving_equilibrium = false;
  const int n = static_cast<int>(model.x.size()), k = static_cast<int>(T.rows());
  ParameterBox& box = shifted.parameters;
  if (!model.robust()) box = ParameterBox{};
  const int first_shift = box.size();
  std::vector<double> lower(box.lower.data(), box.lower.data() + box.size());
  std::vector<double> upper(box.upper.data(), box.upper.data() + box.size());
  std::vector<double> nominal(box.nominal.data(), box.nominal.data() + box.size());
  if (shift) {
    for (int i = 0; i < n; ++i) {
      box.names.push_back("xi" + std::to_string(i + 1));
      box.symbols.emplace_back(box.names.back());
      lower.push_back(std::min(shift->lower(i), 0.0));
      upper.push_back(std::max(shift->upper(i), 0.0));
      nominal.push_back(0.0);
    }
  }
  const int first_y = static_cast<int>(box.symbols.size());
  for (int i = 0; i < k; ++i) {
    box.names.push_back("y" + std::to_string(i + 1));
    box.symbols.emplace_back(box.names.back());
    lower.push_back(0.0), upper.push_back(0.0), nominal.push_back(0.0);
  }
  const Eigen::MatrixXd ET = E * T;
  GiNaC::exmap substitution;
  for (Eigen::Index a = 0; a < ET.rows(); ++a) {
    GiNaC::ex v = 0;
    for (Eigen::Index j = 0; j < k; ++j) {
      if (ET(a, j) != 0) v += GiNaC::numeric(ET(a, j)) * box.symbols[static_cast<std::size_t>(first_y + j)];
    }
    if (shift) {  // (Mξ)_a: ξ_a for a state, −Σ_l K_jl ξ_l for input j
      for (int l = 0; l < n; ++l) {
        const double weight = a < n ? (a == l ? 1.0 : 0.0) : -model.K(a - n, l);
        if (weight != 0) v += GiNaC::numeric(weight) * box.symbols[static_cast<std::size_t>(first_shift + l)];
      }
    }
    if (v.is_zero()) continue;
    const GiNaC::symbol& z = a < n ? model.x[static_cast<std::size_t>(a)] : model.u[static_cast<std::size_t>(a - n)];
    substitution[z] = z + v;
  }
  const std::vector<GiNaC::ex>& f = model.robust() ? model.f_uncertain : model.f;
  shifted.f_uncertain.clear();
  for (const GiNaC::ex& fi : f) shifted.f_uncertain.push_back(fi.subs(substitution));
  const auto to_vector = [](const std::vector<double>& v) {
    return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())));
  };
  box.lower = to_vector(lower);
  box.upper = to_vector(upper);
  box.nominal = to_vector(nominal);
  return shifted;
}

// The components of z = (x, u) that occur in some ∂f_i/∂z_b (exactly, symbolically; for every p).
std::vector<int> JacobianComponents(const ClosedLoopModel& model) {
  const int n = static_cast<int>(model.x.size()), m = static_cast<int>(model.u.size());
  std::vector<GiNaC::symbol> z(model.x.begin(), model.x.end());
  z.insert(z.end(), model.u.begin(), model.u.end());
  std::vector<GiNaC::ex> jacobian;
  // Over (x, u, p) with ranges: a term whose coefficient is 0 at the nominal p still counts.
  for (const GiNaC::ex& f : model.robust() ? model.f_uncertain : model.f)
    for (const GiNaC::symbol& b : z) jacobian.push_back(f.diff(b));
  std::vector<int> used;
  for (int a = 0; a < n + m; ++a) {
    const bool occurs = std::any_of(jacobian.begin(), jacobian.end(),
                                    [&](const GiNaC::ex& entry) { return entry.has(z[static_cast<std::size_t>(a)]); });
    if (occurs) used.push_back(a);
  }
  return used;
}

// Rounds x up (down) by `margin` relative and two ulps (an exact 0 stays 0).
double RaiseBy(double x, double margin) { return x == 0 ? 0.0 : OutwardRounding::Up(x * (1.0 + margin), 2); }
double LowerBy(double x, double margin) { return OutwardRounding::Down(x * (1.0 - margin), 2); }

constexpr const char* kSearchRange = "the search's range";

// The shell extension (decrease_shell.hpp) of a record whose Jacobian condition holds on
// Ω_{region_c}: doubling from that level while claim (S) and η < φ′c hold (and below `cap`), then
// bisection on log c. `disturbance_at(level, θ)` gives w̄ and η there. The record keeps its
// level when no larger one is proven; otherwise region_c, w̄, η, the ultimate level and ε move to
// the new level and inner_c holds the old one.
template <class DisturbanceAt>
void ExtendByTheShell(const ShellDecreaseProver& shell, const Certificate& certificate,
                      const DecreaseRegionOptions& options, double cap,
                      const DisturbanceAt& disturbance_at, DecreaseRecord* record) {
  // κ ≥ θ + φ′ (rounded up, as the verifier takes it: a larger κ asks more).
  const double inner = record->region_c, kappa = OutwardRounding::Up(record->young_weight + record->rate);
  const int budget = options.ShellBoxesFor(static_cast<int>(certificate.R.rows()));
  struct Level {
    bool holds = false;
    double w = 0, eta = 0;
    ShellDecision decision;
    std::string why;
  };
  const auto test = [&](double level) {
    Level out;
    ++record->levels;
    const auto w = disturbance_at(level, record->young_weight);
    out.w = w.w, out.eta = w.eta, out.why = w.why;
    if (!w.ok) return out;
    out.decision = shell.Decide(inner, level, kappa, budget);
    out.holds = out.decision.proven;
    if (!out.holds) {
      out.why = out.decision.refuted
                    ? fmt::format("V' > -phi' V + eta at a point of the shell {:.6g} <= e'Re <= {:.6g} (the shell proof "
                                  "beyond the Jacobian condition's level)",
                                  inner, level)
                    : fmt::format("the shell {:.6g} <= e'Re <= {:.6g}: not proven within {} sub-boxes", inner, level,
                                  budget);
    }
    return out;
  };
  Level good, bad;
  double good_c = inner, bad_c = 0;
  for (int step = 0; step < options.growth_steps && good_c < cap; ++step) {
    const double level = std::min(2.0 * good_c, cap);
    Level next = test(level);
    if (!next.holds) {
      bad = next, bad_c = level;
      break;
    }
    good = next, good_c = level;
  }
  if (bad_c > 0) {
    bool thinner_tried = false;
    for (int step = 0; step < options.shell_bisection_steps; ++step) {
      // A first shell that ran out of sub-boxes without a refutation: one thinner shell is tried,
      // no more. The sub-boxes cover the whole sphere, so a thinner shell costs less only where the
      // box count depends on the thickness: the four-state spring chain of region_dimension.sh
      // fails 2x its inner level within 4,000 and proves √2x (0.223 -> 0.392 of c_f); the robust
      // manipulator fails both (moving_shell.sh).
      if (!(good_c > inner) && !bad.decision.refuted) {
        if (thinner_tried) break;
        thinner_tried = true;
      }
      const double mid = std::sqrt(good_c * bad_c);
      Level next = test(mid);
      if (next.holds) good = next, good_c = mid;
      else bad = next, bad_c = mid;
    }
  }
  if (good_c > inner) {
    record->inner_c = inner;
    record->region_c = good_c;
    record->region_radius = LowerBy(boost::numeric::sqrt(Interval(good_c) / Interval(certificate.lambda_max_R)).lower(),
                                    options.relative_margin);
    record->disturbance_bound = good.w;
    record->eta = good.eta;
    record->ultimate_c = RaiseBy((Interval(good.eta) / Interval(record->rate)).upper(), options.relative_margin);
    record->eps = RaiseBy((Interval(good.eta) / (Interval(certificate.lambda_min_R) * Interval(record->rate))).upper(),
                          options.relative_margin);
    record->shell_boxes = good.decision.boxes;
    record->shell_discarded = good.decision.discarded;
    record->limited_by_cap = bad_c == 0 && good_c >= cap;
  }
  // Why no larger level: the shell's reason, after the Jacobian condition's when the shell added
  // nothing.
  const std::string why = bad_c > 0 ? bad.why : good_c >= cap ? "the level cap (the input bounds)" : "";
  if (good_c > inner) record->limited_by = why;
  else if (!why.empty()) record->limited_by += "; beyond it, " + why;
}

}  // namespace

ClosedLoopModel WithTheShiftAsParameters(const ClosedLoopModel& model, const EquilibriumEnclosure& shift) {
  if (!model.robust() || !shift.enclosed) {
    throw PreconditionError("WithTheShiftAsParameters: needs a robust model and an enclosed equilibrium");
  }
  const Eigen::Index nz = static_cast<Eigen::Index>(model.x.size() + model.u.size());
  return ShiftedByTheError(model, Eigen::MatrixXd(nz, 0), Eigen::MatrixXd(0, 0), &shift);
}

int DecreaseRegionOptions::ShellBoxesFor(int n) const {
  long boxes = shell_max_boxes;
  for (int k = 4; k < n && boxes < shell_max_boxes_ceiling; ++k) boxes *= 2;
  return static_cast<int>(std::max<long>(shell_max_boxes, std::min<long>(boxes, shell_max_boxes_ceiling)));
}

bool DecreaseRegionOptions::IsValid(std::string* error) const {
  if (!(rate_fraction > 0 && rate_fraction < 1)) *error = "rate_fraction must be in (0, 1)";
  else if (max_boxes < 1 || growth_steps < 1 || bisection_steps < 0) *error = "max_boxes and growth_steps must be >= 1, bisection_steps >= 0";
  else if (shell_max_boxes < 0 || shell_max_boxes_ceiling < 0 || shell_bisection_steps < 0) *error = "shell_max_boxes, shell_max_boxes_ceiling and shell_bisection_steps must be >= 0";
  else if (!(level_cap > 0)) *error = "level_cap must be > 0";
  else if (!(relative_margin >= 0 && relative_margin < 1e-2)) *error = "relative_margin must be in [0, 1e-2)";
  else return true;
  return false;
}

std::string DescribeDecreaseMethod() {
  return "direct decrease: -(J(e)'R + R J(e) + (theta + phi')R) >= 0 for every e in Omega_c (J the closed loop's "
         "Jacobian, by branch and bound over the box around Omega_c, or around its image in the components of (x, u) "
         "that J depends on: subdivided_in), so V' <= -phi' V + lambda_max(R) w^2/theta (theta the "
         "weight of Young's inequality on 2e'Rw) with "
         "w the residual and disturbance terms only; with inner_c > 0 the Jacobian condition holds on "
         "Omega_inner_c and, on the shell inner_c <= e'Re <= c, 2e'R(f(z* + Me) - f(z*)) + (theta + phi') e'Re <= 0 "
         "(second-order Taylor forms over sub-boxes in R-scaled coordinates; with parameter ranges f(.; p) for every p "
         "of the box, subdivided with them; in the moving form about z_e(p) instead of z*, the shift x_e(p) - x* "
         "subdivided over its proven box like a parameter), which gives the same inequality there";
}

std::optional<DecreaseRecord> FindDecreaseRegion(const ClosedLoopModel& model, const Certificate& certificate,
                                                 const DecreaseRegionOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw PreconditionError("FindDecreaseRegion: " + error);
  model.Validate();
  const int n = static_cast<int>(model.x.size());
  const Certificate& c = certificate;
  if (c.R.rows() != n || c.R.cols() != n || !(c.phi > 0) || !(c.psi > 0) ||
      !(c.lambda_min_R > 0) || !(c.lambda_max_R >= c.lambda_min_R)) {
    return std::nullopt;
  }
  const double rate = LowerBy(options.rate_fraction * c.phi, options.relative_margin);
  if (!(rate > 0)) return std::nullopt;

  const Eigen::MatrixXd R = 0.5 * (c.R + c.R.transpose());
  if (Eigen::LLT<Eigen::MatrixXd>(R).info() != Eigen::Success) return std::nullopt;
  // The subdivision's coordinates: the components of z that ∂f/∂z depends on when they are fewer
  // than n (the image of Ω_c in them is {v : vᵀQ⁻¹v ≤ c}, Q = PR⁻¹Pᵀ), else e itself (Q = R⁻¹).
  const int m = static_cast<int>(model.u.size());
  const std::vector<int> used = JacobianComponents(model);
  Eigen::MatrixXd shape, E;  // the image of Ω_c is {vᵀ shape v ≤ c}, and z = z* + E v
  if (!used.empty() && static_cast<int>(used.size()) < n) {
    Eigen::MatrixXd P = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(used.size()), n);
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
      const int a = used[static_cast<std::size_t>(i)];
      if (a < n) P(i, a) = 1.0;
      else P.row(i) = -model.K.row(a - n);
    }
    const Eigen::MatrixXd Q = P * R.ldlt().solve(P.transpose());
    const Eigen::LLT<Eigen::MatrixXd> q(0.5 * (Q + Q.transpose()));
    const Eigen::VectorXd d = q.matrixLLT().diagonal();
    if (q.info() == Eigen::Success && Q.allFinite() && d.minCoeff() > 1e-6 * d.maxCoeff()) {
      shape = q.solve(Eigen::MatrixXd::Identity(Q.rows(), Q.cols()));
      shape = 0.5 * (shape + shape.transpose());
      E = Eigen::MatrixXd::Zero(n + m, P.rows());
      for (Eigen::Index i = 0; i < P.rows(); ++i) E(used[static_cast<std::size_t>(i)], i) = 1.0;
    }
  }
  if (shape.size() == 0) {
    shape = R;
    E.resize(n + m, n);
    E << Eigen::MatrixXd::Identity(n, n), -model.K;
  }
  const Eigen::Index dim = shape.rows();
  const Eigen::LLT<Eigen::MatrixXd> llt(shape);
  if (llt.info() != Eigen::Success) return std::nullopt;
  // In the components themselves (T = I), which halving shrinks the Jacobian's enclosure fastest
  // (on the cart-pole's θ, θ', F: 3.55 at 1500 sub-boxes against 3.08 with T = L⁻ᵀ); in e, the
  // R-scaled y = Lᵀe (T = L⁻ᵀ), where the states' units differ.
  const bool reduced = E.cols() < n;
  std::string subdivided_in;
  if (reduced) {
    for (int a : used) {
      const GiNaC::symbol& z = a < n ? model.x[static_cast<std::size_t>(a)] : model.u[static_cast<std::size_t>(a - n)];
      subdivided_in += (subdivided_in.empty() ? "" : ", ") + z.get_name();
    }
  }
  const Eigen::MatrixXd T = reduced ? Eigen::MatrixXd::Identity(dim, dim).eval()
                                    : llt.matrixU().solve(Eigen::MatrixXd::Identity(dim, dim)).eval();  // L⁻ᵀ
  const Eigen::MatrixXd G = T.transpose() * shape * T;  // the image of Ω_c is {yᵀGy ≤ c}
  const Eigen::MatrixXd G_abs = G.cwiseAbs();
  const Eigen::MatrixXd G_inv = G.inverse();  // the box around {yᵀGy ≤ c}: |y_k|² ≤ c (G⁻¹)_kk
  const RemainderBounder bounder(model, c.R);
  // The moving form needs its equilibrium enclosed (the bounder's Krawczyk test, over the box).
  const EquilibriumEnclosure* shift = model.moving_equilibrium ? bounder.Equilibrium() : nullptr;
  if (model.moving_equilibrium && !shift) return std::nullopt;
  const ClosedLoopModel shifted = ShiftedByTheError(model, E, T, shift);
  const int first_y = shifted.parameters.size() - static_cast<int>(dim);
  // The constant term of w: ‖f(x*, u*; p)‖ over the box, none about x_e(p) (F(x_e(p); p) = 0).
  const double residual = shift ? 0.0 : bounder.ResidualNormUpper();
  const double cap = std::min(options.level_cap, bounder.InputBoundLevel(options.relative_margin));

  // w̄ over Ω_level and η = λ_max w̄²/θ, which must stay below φ′·level.
  struct Disturbance {
    bool ok = false;
    double w = 0, eta = 0;
    std::string why;
  };
  const auto disturbance_at = [&](double level, double theta) {
    Disturbance out;
    // The disturbance part first: it is cheap and fails below λ_max w̄²/(θ φ′).
    const DeltaBound w = bounder.DisturbanceBound(level);
    if (!w.bounded) {
      out.why = "the residual and disturbance terms are not bounded: " + w.detail;
      return out;
    }
    // Stored with the residual counted twice: the verifier's enclosure of ‖f(x*, u*)‖, a value
    // that rounding dominates at an equilibrium, may differ from this one by a factor.
    out.w = RaiseBy(w.value + residual, 1e-2);
    // In interval arithmetic first: a residual of a few ulps makes η subnormal, where a relative
    // margin alone does not round up.
    out.eta = RaiseBy((Interval(c.lambda_max_R) * Interval(out.w) * Interval(out.w) / Interval(theta)).upper(),
                      options.relative_margin);
    if (!(out.eta < LowerBy(rate * level, options.relative_margin))) {
      out.why = fmt::format("the disturbance terms: eta = {:.6g} >= phi' c = {:.6g}", out.eta, rate * level);
      return out;
    }
    out.ok = true;
    return out;
  };

  // The level search with the Young weight θ: N(e) = −(JᵀR + RJ + (θ + φ′)R), η = λ_max w̄²/θ.
  const auto search = [&](double theta) {
    DecreaseRecord out;
    out.rate = rate;
    out.subdivided_in = subdivided_in;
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
      const Disturbance w = disturbance_at(level, theta);
      result.w = w.w, result.eta = w.eta, result.why = w.why;
      if (!w.ok) return result;
      // The box around the ball, widened for G ≠ I in the last bits (|y_k|² ≤ c (G⁻¹)_kk).
      // (The parameters p and the shift ξ, when there are any, come first, over their own box.)
      ParameterBox box = shifted.parameters;
      for (Eigen::Index k = 0; k < dim; ++k) {
        box.upper(first_y + k) = RaiseBy(std::sqrt(level * G_inv(k, k)), 1e-9);
        box.lower(first_y + k) = -box.upper(first_y + k);
      }
      const double reach = RaiseBy(level, options.relative_margin);
      // A sub-box misses Ω_c when mᵀGm − 2|Gm|ᵀh > c (tᵀGt ≥ 0 for t = y − m), with the rounding of
      // the floating-point evaluation taken off.
      const SubBoxTest meets = [&](const Eigen::VectorXd& lo_all, const Eigen::VectorXd& hi_all) {
        const Eigen::VectorXd lo = lo_all.tail(dim), hi = hi_all.tail(dim);
        const Eigen::VectorXd mid = 0.5 * (lo + hi), h = 0.5 * (hi - lo);
        const Eigen::VectorXd Gm = G * mid;
        const double lower = mid.dot(Gm) - 2.0 * Gm.cwiseAbs().dot(h);
        const double rounding = 4.0 * (static_cast<double>(dim) + 2) * std::numeric_limits<double>::epsilon() *
                                (mid.cwiseAbs().dot(G_abs * mid.cwiseAbs()) + 2.0 * (G_abs * mid.cwiseAbs()).dot(h));
        return !(lower - rounding > reach);
      };
      const PointTest member = [&](const Eigen::VectorXd& point) {
        const Eigen::VectorXd y = point.tail(dim);
        return y.dot(G * y) <= level;
      };
      result.decision = DecideRobustLinear(shifted, R, theta, box, rate, meets, member, options.max_boxes);
      result.holds = result.decision.proven;
      if (!result.holds) {
        if (result.decision.refuted) {
          result.why = fmt::format("the Jacobian condition fails at a point of Omega_c{} (smallest lambda_min(S'(e), R) "
                                   "{:.6g} < phi' = {:.6g})",
                                   shift ? " and of the box of x_e" : "", result.decision.worst_value, rate);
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
    out.limited_by = bad_c > 0 ? bad.why : (out.limited_by_cap ? "the level cap (the input bounds)" : kSearchRange);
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
  // The shell where the Jacobian condition stopped at a level of its own (not at the cap, nor at
  // the end of the search's range, as on a linear plant, where no level stops it).
  // The moving form: about z* with the shift ξ = x_e(p) − x* as parameters over Krawczyk's box, so
  // that g = f(z* + Mξ + Me; p) − f(z* + Mξ; p) is f(z_e(p) + Me; p) − f(z_e(p); p) at ξ = ξ(p).
  if (best.region_c > 0 && !best.limited_by_cap && best.limited_by != kSearchRange && options.shell_max_boxes > 0) {
    const ClosedLoopModel about = shift ? WithTheShiftAsParameters(model, *shift) : model;
    ExtendByTheShell(ShellDecreaseProver(about, R), c, options, cap, disturbance_at, &best);
  }
  return best;
}

}  // namespace stabilis::certify
