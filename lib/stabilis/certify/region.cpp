#include "stabilis/certify/region.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

#include "stabilis/certify/moving_equilibrium.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::certify {

namespace {

constexpr double kUnbounded = std::numeric_limits<double>::infinity();
// Relative inflation of the few floating-point (non-interval) quantities of the proof.
constexpr double kFloatMargin = 1e-10;

std::string Dims(Eigen::Index rows, Eigen::Index cols) {
  return std::to_string(rows) + "x" + std::to_string(cols);
}

// Upper bound of sqrt(Σ v_k²) for non-negative v, rounded outward.
double UpperNorm(const std::vector<double>& v) {
  Interval sum(0.0);
  for (double x : v) sum = sum + boost::numeric::square(Interval(x));
  return boost::numeric::sqrt(sum).upper();
}

}  // namespace

void ClosedLoopModel::Validate() const {
  const auto fail = [](const std::string& what) { throw PreconditionError("ClosedLoopModel: " + what); };
  const auto n = static_cast<Eigen::Index>(x.size());
  const auto m = static_cast<Eigen::Index>(u.size());
  if (n == 0) fail("no states");
  if (static_cast<Eigen::Index>(f.size()) != n) {
    fail("f has " + std::to_string(f.size()) + " components but there are " + std::to_string(n) +
         " states");
  }
  if (x_star.size() != n) fail("x_star has size " + std::to_string(x_star.size()) + ", expected " + std::to_string(n));
  if (u_star.size() != m) fail("u_star has size " + std::to_string(u_star.size()) + ", expected " + std::to_string(m));
  if (K.rows() != m || K.cols() != n) fail("K is " + Dims(K.rows(), K.cols()) + ", expected " + Dims(m, n));
  if (A_C.rows() != n || A_C.cols() != n) fail("A_C is " + Dims(A_C.rows(), A_C.cols()) + ", expected " + Dims(n, n));
  if (!(input_bound >= 0.0) || !std::isfinite(input_bound)) fail("input_bound = " + std::to_string(input_bound) + ", expected a finite value >= 0");
  if (!(state_bound >= 0.0) || !std::isfinite(state_bound)) fail("state_bound = " + std::to_string(state_bound) + ", expected a finite value >= 0");
  if (!x_star.allFinite() || !u_star.allFinite() || !K.allFinite() || !A_C.allFinite()) fail("non-finite entries in x_star, u_star, K or A_C");
  if (u_min.size() != u_max.size() || (u_min.size() != 0 && u_min.size() != m)) {
    fail("u_min and u_max need " + std::to_string(m) + " entries each, or none");
  }
  for (Eigen::Index j = 0; j < u_min.size(); ++j) {
    if (!(u_min(j) <= u_max(j))) fail("u_min exceeds u_max for input " + std::to_string(j + 1));
  }
  if (robust()) {
    const auto k = static_cast<Eigen::Index>(parameters.symbols.size());
    if (static_cast<Eigen::Index>(f_uncertain.size()) != n) {
      fail("f_uncertain has " + std::to_string(f_uncertain.size()) + " components, expected " + std::to_string(n));
    }
    if (parameters.names.size() != parameters.symbols.size() || parameters.nominal.size() != k ||
        parameters.lower.size() != k || parameters.upper.size() != k) {
      fail("the parameter box needs " + std::to_string(k) + " names, nominal values and bounds");
    }
    for (Eigen::Index i = 0; i < k; ++i) {
      if (!(parameters.lower(i) <= parameters.nominal(i) && parameters.nominal(i) <= parameters.upper(i)) ||
          !std::isfinite(parameters.lower(i)) || !std::isfinite(parameters.upper(i))) {
        fail("parameter " + parameters.names[static_cast<std::size_t>(i)] + ": expected finite lower <= nominal <= upper");
      }
    }
  } else if (!f_uncertain.empty()) {
    fail("f_uncertain without uncertain parameters");
  }
}

ParameterBox ParameterBox::Scaled(double s) const {
  ParameterBox out = *this;
  out.lower = nominal + s * (lower - nominal);
  out.upper = nominal + s * (upper - nominal);
  // Outward by an ulp: the scaled ends must contain the exact ones.
  for (Eigen::Index k = 0; k < out.lower.size(); ++k) {
    out.lower(k) = std::min(std::nextafter(out.lower(k), -kUnbounded), nominal(k));
    out.upper(k) = std::max(std::nextafter(out.upper(k), kUnbounded), nominal(k));
  }
  return out;
}

bool EstimateOptions::IsValid(std::string* error) const {
  std::ostringstream text;
  if (max_evaluations < 10) text << "max_evaluations = " << max_evaluations << ", expected >= 10";
  else if (!(local_xtol_rel > 0.0)) text << "local_xtol_rel = " << local_xtol_rel << ", expected > 0";
  else if (!(safety_factor >= 1.0) || !std::isfinite(safety_factor)) text << "safety_factor = " << safety_factor << ", expected finite >= 1";
  else return true;
  if (error) *error = "EstimateOptions: " + text.str();
  return false;
}

bool RegionOptions::IsValid(std::string* error) const {
  std::ostringstream text;
  if (!(radius_min > 0.0)) text << "radius_min = " << radius_min << ", expected > 0";
  else if (!(radius_max > radius_min) || !std::isfinite(radius_max)) text << "radius_max = " << radius_max << ", expected finite > radius_min = " << radius_min;
  else if (!(grid_factor > 1.0) || !std::isfinite(grid_factor)) text << "grid_factor = " << grid_factor << ", expected finite > 1";
  else if (bisection_steps < 0) text << "bisection_steps = " << bisection_steps << ", expected >= 0";
  else if (chain_steps < 0) text << "chain_steps = " << chain_steps << ", expected >= 0";
  else if (!(chain_fraction > 0.0 && chain_fraction < 1.0)) text << "chain_fraction = " << chain_fraction << ", expected in (0, 1)";
  else if (!(level_cap > 0.0)) text << "level_cap = " << level_cap << ", expected > 0";
  else if (!(level_backoff >= 0.0 && level_backoff < 0.5)) text << "level_backoff = " << level_backoff << ", expected in [0, 0.5)";
  else if (!(chain_stop >= 0.0 && chain_stop < 1.0)) text << "chain_stop = " << chain_stop << ", expected in [0, 1)";
  else return true;
  if (error) *error = "RegionOptions: " + text.str();
  return false;
}

RemainderBounder::RemainderBounder(const ClosedLoopModel& model, const Eigen::MatrixXd& R)
    : model_(model) {
  model.Validate();
  n_ = static_cast<int>(model.x.size());
  m_ = static_cast<int>(model.u.size());
  if (R.rows() != n_ || R.cols() != n_) {
    throw PreconditionError("RemainderBounder: R is " + Dims(R.rows(), R.cols()) + ", expected " + Dims(n_, n_));
  }
  R_ = 0.5 * (R + R.transpose());
  Eigen::LLT<Eigen::MatrixXd> llt(R_);
  if (llt.info() != Eigen::Success) throw PreconditionError("RemainderBounder: R is not positive definite");
  const Eigen::MatrixXd L = llt.matrixL();
  chol_inv_t_ = L.transpose().triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(n_, n_));
  R_inv_ = llt.solve(Eigen::MatrixXd::Identity(n_, n_));
  lambda_min_R_ = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(R_, Eigen::EigenvaluesOnly).eigenvalues()(0) *
                  (1.0 - kFloatMargin);

  M_.resize(n_ + m_, n_);
  M_.topRows(n_).setIdentity();
  if (m_ > 0) M_.bottomRows(m_) = -model.K;
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> pencil(M_.transpose() * M_, R_,
                                                                    Eigen::EigenvaluesOnly);
  kappa_ = pencil.eigenvalues().maxCoeff() * (1.0 + kFloatMargin);

  std::vector<GiNaC::symbol> z = model.x;
  z.insert(z.end(), model.u.begin(), model.u.end());
  const int nz = n_ + m_;
  // The enclosures run over (z, p) in the robust form.
  const std::vector<GiNaC::ex>& f_box = model.robust() ? model.f_uncertain : model.f;
  std::vector<GiNaC::symbol> zp = z;
  zp.insert(zp.end(), model.parameters.symbols.begin(), model.parameters.symbols.end());
  std::vector<GiNaC::ex> jacobian, hessian, input_jacobian;
  for (int i = 0; i < n_; ++i) {
    for (int a = 0; a < nz; ++a) {
      jacobian.push_back(model.f[i].diff(z[a]));
      const GiNaC::ex d = f_box[i].diff(z[a]);
      for (int b = a; b < nz; ++b) hessian.push_back(d.diff(z[b]));
    }
    for (int j = 0; j < m_; ++j) input_jacobian.push_back(f_box[i].diff(model.u[j]));
  }
  f_program_ = ExpressionProgram::Compile(model.f, z);
  f_box_program_ = ExpressionProgram::Compile(f_box, zp);
  hessian_program_ = ExpressionProgram::Compile(hessian, zp);
  input_jacobian_program_ = ExpressionProgram::Compile(input_jacobian, zp);
  for (int k = 0; k < n_; ++k) centre_.push_back(Interval(model.x_star(k)));
  for (int j = 0; j < m_; ++j) centre_.push_back(Interval(model.u_star(j)));
  if (model.robust()) {
    for (Eigen::Index k = 0; k < model.parameters.nominal.size(); ++k) p_nominal_.push_back(model.parameters.nominal(k));
    if (model.moving_equilibrium) loop_equilibrium_ = std::make_shared<const LoopEquilibrium>(model);
    SetParameterBox(model.parameters);  // sets f0_norm_ over the box
  }

  // ‖f(x*, u*)‖ and J = ∂f/∂z at the operating point.
  std::vector<double> z_star(nz);
  for (int k = 0; k < n_; ++k) z_star[k] = model.x_star(k);
  for (int j = 0; j < m_; ++j) z_star[n_ + j] = model.u_star(j);
  if (!model.robust()) {
    std::vector<Interval> z_point(nz, Interval(0.0));
    for (int k = 0; k < nz; ++k) z_point[k] = Interval(z_star[k]);
    std::vector<Interval> f0(n_, Interval(0.0));
    f_program_.Evaluate(std::span<const Interval>(z_point), std::span<Interval>(f0));
    std::vector<double> f0_mag(n_);
    for (int i = 0; i < n_; ++i) f0_mag[i] = Magnitude(f0[i]);
    f0_norm_ = UpperNorm(f0_mag);
    offset_norm_ = f0_norm_;
  }

  const ExpressionProgram jacobian_program = ExpressionProgram::Compile(jacobian, z);
  std::vector<double> j_values(jacobian.size());
  jacobian_program.Evaluate(std::span<const double>(z_star), std::span<double>(j_values));
  Eigen::MatrixXd J(n_, nz);
  for (int i = 0; i < n_; ++i)
    for (int a = 0; a < nz; ++a) J(i, a) = j_values[static_cast<std::size_t>(i * nz + a)];
  // ‖J M − A_C‖₂ ≤ ‖J M − A_C‖_F; zero (up to rounding) when A_C is the exact linearisation. In
  // the robust form it is zero by definition: the remainder is taken against A_C(p) = J(p) M.
  linear_mismatch_ = model.robust() ? 0.0 : (J * M_ - model.A_C).norm() * (1.0 + kFloatMargin);
  if (!std::isfinite(linear_mismatch_)) linear_mismatch_ = kUnbounded;
}

void RemainderBounder::SetParameterBox(const ParameterBox& box) {
  if (!model_.robust() || box.size() != model_.parameters.size()) {
    throw PreconditionError("RemainderBounder::SetParameterBox: the model's parameters are needed");
  }
  p_box_.clear();
  for (int k = 0; k < box.size(); ++k) p_box_.push_back(Interval(box.lower(k), box.upper(k)));
  // ‖f(x*, u*; p)‖ over the box.
  std::vector<Interval> z_point;
  for (int k = 0; k < n_; ++k) z_point.push_back(Interval(model_.x_star(k)));
  for (int j = 0; j < m_; ++j) z_point.push_back(Interval(model_.u_star(j)));
  const std::vector<Interval> zp = WithParameters(z_point);
  std::vector<Interval> f0(n_, Interval(0.0));
  f_box_program_.Evaluate(std::span<const Interval>(zp), std::span<Interval>(f0));
  std::vector<double> f0_mag(n_);
  for (int i = 0; i < n_; ++i) f0_mag[i] = Magnitude(f0[i]);
  offset_norm_ = f0_norm_ = UpperNorm(f0_mag);
  equilibrium_.reset();
  moving_failure_.clear();
  centre_ = z_point;
  if (loop_equilibrium_) {
    // About x_e(p), where F(x_e(p); p) = 0: no constant term, every box centred on Z_e.
    auto equilibrium = std::make_shared<const EquilibriumEnclosure>(loop_equilibrium_->Enclose(box));
    if (equilibrium->enclosed) {
      centre_ = loop_equilibrium_->ZBox(*equilibrium);
      equilibrium_ = std::move(equilibrium);
      f0_norm_ = 0.0;
    } else {
      moving_failure_ = equilibrium->detail;
      f0_norm_ = kUnbounded;
    }
  }
}

std::vector<Interval> RemainderBounder::WithParameters(std::span<const Interval> z_box) const {
  std::vector<Interval> out(z_box.begin(), z_box.end());
  out.insert(out.end(), p_box_.begin(), p_box_.end());
  return out;
}

std::vector<double> RemainderBounder::WithParameters(std::span<const double> z) const {
  std::vector<double> out(z.begin(), z.end());
  out.insert(out.end(), p_nominal_.begin(), p_nominal_.end());
  return out;
}

double RemainderBounder::InputBoundLevel(double margin) const {
  double level = std::numeric_limits<double>::infinity();
  if (model_.u_min.size() != m_ || model_.u_max.size() != m_) return level;
  // R⁻¹ in floating point errs by about n·u·κ(R) relative.
  const double kappa = R_.norm() * R_inv_.norm();
  const double slack = margin + 10 * n_ * std::numeric_limits<double>::epsilon() * kappa;
  for (int j = 0; j < m_; ++j) {
    // The moving form's law is u* − Kξ − K e, ξ = x_e(p) − x*: the command's centre moves by −Kξ.
    const Interval& centre = centre_[static_cast<std::size_t>(n_ + j)];
    const double room =
        !equilibrium_ ? std::min(model_.u_max(j) - model_.u_star(j), model_.u_star(j) - model_.u_min(j))
                      : std::min(OutwardRounding::Down(model_.u_max(j) - centre.upper()),
                                 OutwardRounding::Down(centre.lower() - model_.u_min(j)));
    if (!std::isfinite(room)) continue;
    if (!(room > 0)) return 0.0;
    const Eigen::RowVectorXd k = model_.K.row(j);
    const double reach = (k * R_inv_ * k.transpose())(0, 0) * (1 + slack);
    if (reach > 0) level = std::min(level, room * room / reach * (1 - slack));
  }
  return level;
}

Eigen::VectorXd RemainderBounder::GainReach(double c) const {
  Eigen::VectorXd g(m_);
  for (int j = 0; j < m_; ++j) {
    const Eigen::RowVectorXd k = model_.K.row(j);
    g(j) = OutwardRounding::Up(std::sqrt(c * (k * R_inv_ * k.transpose())(0, 0) * (1.0 + kFloatMargin)), 2);
  }
  return g;
}

void RemainderBounder::EncloseF(std::span<const Interval> z_box, std::vector<Interval>* f) const {
  f->assign(static_cast<std::size_t>(n_), Interval(0.0));
  const std::vector<Interval> zp = WithParameters(z_box);
  f_box_program_.Evaluate(std::span<const Interval>(zp), std::span<Interval>(*f));
}

void RemainderBounder::EncloseHessian(std::span<const Interval> z_box, std::vector<Interval>* hessian) const {
  hessian->assign(static_cast<std::size_t>(hessian_program_.num_outputs()), Interval(0.0));
  const std::vector<Interval> zp = WithParameters(z_box);
  hessian_program_.Evaluate(std::span<const Interval>(zp), std::span<Interval>(*hessian));
}

void RemainderBounder::EncloseJacobian(std::span<const Interval> z_box, std::vector<Interval>* jacobian) const {
  if (!model_.robust()) throw PreconditionError("RemainderBounder::EncloseJacobian: for the robust form only");
  // Compiled here, not with the other programs: one sampled hold asks for it once, and the
  // continuous certificate's bounders (one per candidate of a pick) never do.
  std::vector<GiNaC::symbol> zp = model_.x;
  zp.insert(zp.end(), model_.u.begin(), model_.u.end());
  const std::size_t nz = zp.size();
  zp.insert(zp.end(), model_.parameters.symbols.begin(), model_.parameters.symbols.end());
  std::vector<GiNaC::ex> derivatives;
  for (const GiNaC::ex& f : model_.f_uncertain)
    for (std::size_t a = 0; a < nz; ++a) derivatives.push_back(f.diff(zp[a]));
  const ExpressionProgram program = ExpressionProgram::Compile(derivatives, zp);
  jacobian->assign(derivatives.size(), Interval(0.0));
  const std::vector<Interval> values = WithParameters(z_box);
  program.Evaluate(std::span<const Interval>(values), std::span<Interval>(*jacobian));
}

Eigen::VectorXd RemainderBounder::BoxHalfWidths(double c) const {
  Eigen::VectorXd w(n_);
  for (int k = 0; k < n_; ++k) w(k) = OutwardRounding::Up(std::sqrt(c * R_inv_(k, k) * (1.0 + kFloatMargin)), 2);
  return w;
}

std::vector<Interval> RemainderBounder::ZBox(double c) const {
  const Eigen::VectorXd w = BoxHalfWidths(c);
  std::vector<Interval> z_box(static_cast<std::size_t>(n_ + m_), Interval(0.0));
  // Centred on z* (points), or on the moving form's Z_e = (x* + ξ, u* − Kξ).
  for (int k = 0; k < n_; ++k) z_box[k] = centre_[k] + Interval(-w(k), w(k));
  // u = u* − K e over Ω_c: the box's image Σ_k |K_jk| w_k, intersected with the law's reach
  // √(c k_jᵀR⁻¹k_j) (the exact range of k_jᵀe over the ellipsoid; much smaller when K mixes states
  // of different scales).
  const Eigen::VectorXd reach = GainReach(c);
  for (int j = 0; j < m_; ++j) {
    const Interval& centre = centre_[static_cast<std::size_t>(n_ + j)];
    Interval uj = centre;
    for (int k = 0; k < n_; ++k) uj = uj - Interval(model_.K(j, k)) * Interval(-w(k), w(k));
    const Interval law = centre + Interval(-reach(j), reach(j));
    z_box[n_ + j] = boost::numeric::overlap(uj, law) ? boost::numeric::intersect(uj, law) : uj;
  }
  return z_box;
}

double RemainderBounder::InputTerm(std::span<const Interval> z_box) const {
  if (m_ == 0 || !(model_.input_bound > 0.0)) return 0.0;
  std::vector<Interval> zu(z_box.begin(), z_box.end());
  for (int j = 0; j < m_; ++j) zu[n_ + j] = zu[n_ + j] + Interval(-model_.input_bound, model_.input_bound);
  std::vector<Interval> b(static_cast<std::size_t>(n_ * m_), Interval(0.0));
  const std::vector<Interval> zup = WithParameters(zu);
  input_jacobian_program_.Evaluate(std::span<const Interval>(zup), std::span<Interval>(b));
  std::vector<double> mags;
  for (const Interval& v : b) mags.push_back(Magnitude(v));
  const double b_norm = UpperNorm(mags);
  if (!std::isfinite(b_norm)) return kUnbounded;
  return (Interval(model_.input_bound) * Interval(b_norm)).upper();
}

DeltaBound RemainderBounder::DisturbanceBound(double c) const {
  DeltaBound result;
  result.value = kUnbounded;
  if (!(c >= 0.0) || !std::isfinite(c) || !std::isfinite(f0_norm_)) {
    result.detail = "the level is not finite, or f is not finite at the operating point";
    return result;
  }
  const double input_term = InputTerm(ZBox(c));
  if (!std::isfinite(input_term)) {
    result.detail = "enclosure of df/du over the box is unbounded";
    return result;
  }
  result.value = (Interval(f0_norm_) + Interval(input_term) + Interval(model_.state_bound)).upper();
  result.bounded = std::isfinite(result.value);
  std::ostringstream text;
  text << "|f(x*,u*)| " << f0_norm_ << " + input " << input_term << " + state " << model_.state_bound;
  result.detail = text.str();
  return result;
}

DeltaBound RemainderBounder::Prove(double c) const {
  DeltaBound result;
  result.value = kUnbounded;
  if (!(c >= 0.0) || !std::isfinite(c)) {
    result.detail = "level c = " + std::to_string(c) + " is not a finite value >= 0";
    return result;
  }
  if (!moving_failure_.empty()) {
    result.detail = "the moving equilibrium: " + moving_failure_;
    return result;
  }
  if (!std::isfinite(f0_norm_) || !std::isfinite(linear_mismatch_)) {
    result.detail = "f or its Jacobian is not finite at the operating point";
    return result;
  }
  const int nz = n_ + m_;
  const Eigen::VectorXd w = BoxHalfWidths(c);
  const std::vector<Interval> z_box = ZBox(c);

  // Second-order term, per component i the smallest of three rigorous bounds of ½ sup |eᵀ Mᵀ H_i(ξ) M e|:
  //  (a) ½ ‖H̄_i‖_F κ c  (magnitudes of the enclosures, ‖Me‖² ≤ κ c);
  //  (b) ½ (max |λ(G_i, R)| + ‖Δ_i‖_F / λ_min(R)) c, with the interval matrix [G_i] = Mᵀ [H_i] M
  //      = mid G_i ± Δ_i (pulled back to e; exact for constant Hessians up to the eigenvalue margin);
  //  (c) ½ Σ_pq |[G_i]|_pq w_p w_q, w the half-widths of the box around Ω_c (|e_p| ≤ w_p there): it
  //      weighs each curvature by its own coordinates' reach, where (a) and (b) take whole norms;
  //  (d) ½ Σ_ab |[H_i]|_ab v_a v_b in z = (x, u), v the reach of (Me)_a over Ω_c (w for the states,
  //      the input's interval above for the inputs): (c) before the pull-back through K, which an
  //      input's curvature needs when K spreads it over every state.
  Eigen::VectorXd v(nz);
  for (int k = 0; k < n_; ++k) v(k) = w(k);
  for (int j = 0; j < m_; ++j) {
    const Interval& uj = z_box[n_ + j];
    v(n_ + j) = std::max(OutwardRounding::Up(uj.upper() - model_.u_star(j)), OutwardRounding::Up(model_.u_star(j) - uj.lower()));
  }
  std::vector<Interval> h(static_cast<std::size_t>(hessian_program_.num_outputs()), Interval(0.0));
  {
    const std::vector<Interval> zp = WithParameters(z_box);
    hessian_program_.Evaluate(std::span<const Interval>(zp), std::span<Interval>(h));
  }
  std::vector<double> quad(n_);
  std::size_t idx = 0;
  std::vector<std::string> names;
  for (const auto& s : model_.x) names.push_back(s.get_name());
  for (const auto& s : model_.u) names.push_back(s.get_name());
  for (int i = 0; i < n_; ++i) {
    std::vector<double> entries;
    std::vector<Interval> H(static_cast<std::size_t>(nz * nz), Interval(0.0));
    for (int a = 0; a < nz; ++a) {
      for (int b = a; b < nz; ++b, ++idx) {
        const double mag = Magnitude(h[idx]);
        if (!std::isfinite(mag)) {
          result.detail = "enclosure of d2 f" + std::to_string(i + 1) + "/d" + names[a] + " d" + names[b] +
                          " over the box is unbounded";
          return result;
        }
        entries.push_back(mag);
        if (a != b) entries.push_back(mag);  // the symmetric entry
        H[static_cast<std::size_t>(a * nz + b)] = H[static_cast<std::size_t>(b * nz + a)] = h[idx];
      }
    }
    const double bound_a = (Interval(0.5 * kappa_) * Interval(c) * Interval(UpperNorm(entries))).upper();
    Interval in_z(0.0);
    for (int a = 0; a < nz; ++a) {
      for (int b = 0; b < nz; ++b) {
        in_z = in_z + Interval(Magnitude(H[static_cast<std::size_t>(a * nz + b)])) * Interval(v(a)) * Interval(v(b));
      }
    }
    const double bound_d = (Interval(0.5) * in_z).upper();
    // [G] = Mᵀ [H] M in interval arithmetic.
    Eigen::MatrixXd G_mid(n_, n_);
    std::vector<double> radii;
    for (int p = 0; p < n_; ++p) {
      for (int q = 0; q < n_; ++q) {
        Interval g(0.0);
        for (int a = 0; a < nz; ++a) {
          if (M_(a, p) == 0.0) continue;
          Interval row(0.0);
          for (int b = 0; b < nz; ++b) {
            if (M_(b, q) != 0.0) row = row + H[static_cast<std::size_t>(a * nz + b)] * Interval(M_(b, q));
          }
          g = g + Interval(M_(a, p)) * row;
        }
        G_mid(p, q) = boost::numeric::median(g);
        radii.push_back(std::max(OutwardRounding::Up(g.upper() - G_mid(p, q)),
                                 OutwardRounding::Up(G_mid(p, q) - g.lower())));
      }
    }
    Interval coordinatewise(0.0);
    for (int p = 0; p < n_; ++p) {
      for (int q = 0; q < n_; ++q) {
        const double magnitude = OutwardRounding::Up(std::abs(G_mid(p, q)) + radii[static_cast<std::size_t>(p * n_ + q)]);
        coordinatewise = coordinatewise + Interval(magnitude) * Interval(w(p)) * Interval(w(q));
      }
    }
    const double bound_c = (Interval(0.5) * coordinatewise).upper();
    G_mid = 0.5 * (G_mid + G_mid.transpose());
    const Eigen::VectorXd lambda =
        Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd>(G_mid, R_, Eigen::EigenvaluesOnly).eigenvalues();
    const double spectral = std::max(std::abs(lambda(0)), std::abs(lambda(n_ - 1))) * (1.0 + kFloatMargin) +
                            kFloatMargin * G_mid.norm() / lambda_min_R_;
    const double spread = (Interval(UpperNorm(radii)) / Interval(lambda_min_R_)).upper();
    const double bound_b = (Interval(0.5) * Interval(c) * (Interval(spectral) + Interval(spread))).upper();
    quad[i] = std::isfinite(bound_b) ? std::min(bound_a, bound_b) : bound_a;
    if (std::isfinite(bound_c)) quad[i] = std::min(quad[i], bound_c);
    if (std::isfinite(bound_d)) quad[i] = std::min(quad[i], bound_d);
  }
  const double quadratic = UpperNorm(quad);

  // First-order mismatch ‖J M − A_C‖₂ · max ‖e‖ over Ω_c.
  const double e_max = boost::numeric::sqrt(Interval(c) / Interval(lambda_min_R_)).upper();
  const double linear = linear_mismatch_ == 0.0 ? 0.0 : (Interval(linear_mismatch_) * Interval(e_max)).upper();

  // Input disturbance: ‖∂f/∂u‖_F over the box widened by ±input_bound in every input.
  const double input_term = InputTerm(z_box);
  if (!std::isfinite(input_term)) {
    result.detail = "enclosure of df/du over the box is unbounded";
    return result;
  }

  Interval total = Interval(f0_norm_) + Interval(linear) + Interval(quadratic) + Interval(input_term) +
                   Interval(model_.state_bound);
  result.value = total.upper();
  result.bounded = std::isfinite(result.value);
  std::ostringstream text;
  if (equilibrium_) {
    text << "about the moving equilibrium x_e(p) (F(x_e(p); p) = 0) + linear mismatch 0 (against A_C(p) at x_e(p))";
  } else if (model_.robust()) {
    text << "|f(x*,u*;p)| over the parameter box " << f0_norm_ << " + linear mismatch 0 (against A_C(p))";
  } else {
    text << "|f(x*,u*)| " << f0_norm_ << " + linear mismatch " << linear;
  }
  text << " + second order " << quadratic
       << " + input " << input_term << " + state " << model_.state_bound;
  result.detail = text.str();
  return result;
}

Eigen::VectorXd RemainderBounder::Remainder(const Eigen::VectorXd& e) const {
  const int nz = n_ + m_;
  std::vector<double> z(nz), f(n_);
  for (int k = 0; k < n_; ++k) z[k] = model_.x_star(k) + e(k);
  if (m_ > 0) {
    const Eigen::VectorXd u = model_.u_star - model_.K * e;
    for (int j = 0; j < m_; ++j) z[n_ + j] = u(j);
  }
  f_program_.Evaluate(std::span<const double>(z), std::span<double>(f));
  return Eigen::Map<const Eigen::VectorXd>(f.data(), n_) - model_.A_C * e;
}

double RemainderBounder::DeltaNormAt(const Eigen::VectorXd& e) const {
  double value = Remainder(e).norm() + model_.state_bound;
  if (m_ > 0 && model_.input_bound > 0.0) {
    std::vector<double> z(n_ + m_), b(static_cast<std::size_t>(n_ * m_));
    const Eigen::VectorXd u = model_.u_star - model_.K * e;
    for (int k = 0; k < n_; ++k) z[k] = model_.x_star(k) + e(k);
    for (int j = 0; j < m_; ++j) z[n_ + j] = u(j);
    const std::vector<double> zp = WithParameters(std::span<const double>(z));
    input_jacobian_program_.Evaluate(std::span<const double>(zp), std::span<double>(b));
    const Eigen::MatrixXd B = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(b.data(), n_, m_);
    value += model_.input_bound * Eigen::JacobiSVD<Eigen::MatrixXd>(B).singularValues()(0);
  }
  return value;
}

namespace {

// Local searches of the estimate, from its best samples.
constexpr int kEstimateLocalStarts = 5;

// The steps α_a = φ_d^−(a+1) of the R_d sequence (Roberts 2018): x_k = frac(½ + k α), φ_d the
// positive root of x^(d+1) = x + 1 (the golden ratio for d = 1). Low discrepancy in every
// dimension, with no table of primes.
std::vector<double> SequenceSteps(unsigned dim) {
  double phi = 2.0;
  for (int i = 0; i < 64; ++i) phi = std::pow(1.0 + phi, 1.0 / (dim + 1.0));
  std::vector<double> alpha(dim);
  double power = 1.0;
  for (unsigned a = 0; a < dim; ++a) alpha[a] = (power /= phi);
  return alpha;
}

}  // namespace

DeltaBound RemainderBounder::Estimate(double c, const EstimateOptions& options) const {
  DeltaBound result;
  result.value = kUnbounded;
  std::string error;
  if (!options.IsValid(&error)) throw PreconditionError(error);
  if (!(c >= 0.0) || !std::isfinite(c)) {
    result.detail = "level c = " + std::to_string(c) + " is not a finite value >= 0";
    return result;
  }
  const double sqrt_c = std::sqrt(c);
  bool saw_non_finite = false;
  // The unit cube onto the unit ball by the radial stretch v ↦ v·‖v‖∞/‖v‖₂, then onto Ω_c.
  auto to_error = [&](const double* v) {
    Eigen::Map<const Eigen::VectorXd> vv(v, n_);
    const double norm2 = vv.norm();
    Eigen::VectorXd w = Eigen::VectorXd::Zero(n_);
    if (norm2 > 0.0) w = vv * (vv.cwiseAbs().maxCoeff() / norm2);
    return Eigen::VectorXd(sqrt_c * (chol_inv_t_ * w));
  };
  struct Context {
    const RemainderBounder* self;
    decltype(to_error)* map;
    bool* non_finite;
  } context{this, &to_error, &saw_non_finite};
  auto objective = [](unsigned, const double* v, double*, void* data) -> double {
    auto* ctx = static_cast<Context*>(data);
    const double value = ctx->self->DeltaNormAt((*ctx->map)(v));
    if (!std::isfinite(value)) {
      *ctx->non_finite = true;
      return 1e300;
    }
    return value;
  };

  const unsigned dim = static_cast<unsigned>(n_);
  std::vector<double> best_v(dim, 0.0);
  double best = objective(dim, best_v.data(), nullptr, &context);
  // Deterministic seeds: the ± ends of every principal axis of the ellipsoid.
  for (unsigned k = 0; k < dim; ++k) {
    for (double sign : {-1.0, 1.0}) {
      std::vector<double> v(dim, 0.0);
      v[k] = sign;
      const double value = objective(dim, v.data(), nullptr, &context);
      if (value > best) best = value, best_v = v;
    }
  }
  // A low-discrepancy sample of half the budget (the R_d sequence), then local searches from the
  // best few points with the rest. NLopt's GN_MLSL_LDS did the same with a local search wherever
  // no better sample lay near, at a bookkeeping cost quadratic in the sample count (70 % of a
  // pendulum's whole design).
  const int samples = options.max_evaluations / 2;
  const int starts = std::min(kEstimateLocalStarts, std::max(1, samples));
  std::vector<std::pair<double, std::vector<double>>> top;  // the best `starts` samples, best first
  const auto keep = [&](double value, const std::vector<double>& v) {
    if (static_cast<int>(top.size()) == starts && !(value > top.back().first)) return;
    const auto at = std::find_if(top.begin(), top.end(), [&](const auto& entry) { return value > entry.first; });
    top.insert(at, {value, v});
    if (static_cast<int>(top.size()) > starts) top.pop_back();
  };
  keep(best, best_v);
  const std::vector<double> alpha = SequenceSteps(dim);
  std::vector<double> v(dim);
  for (int k = 1; k <= samples; ++k) {
    const double index = static_cast<double>(k + options.seed % 1024);
    for (unsigned a = 0; a < dim; ++a) {
      const double unit = 0.5 + index * alpha[a];
      v[a] = 2.0 * (unit - std::floor(unit)) - 1.0;
    }
    const double value = objective(dim, v.data(), nullptr, &context);
    if (value < 1e300) keep(value, v);
  }
  std::string status = "ok";
  const int local_budget = std::max(20, (options.max_evaluations - samples) / starts);
  for (const auto& [start_value, start] : top) {
    nlopt::opt local(dim >= 2 ? nlopt::LN_BOBYQA : nlopt::LN_COBYLA, dim);
    local.set_xtol_rel(options.local_xtol_rel);
    local.set_maxeval(local_budget);
    local.set_lower_bounds(std::vector<double>(dim, -1.0));
    local.set_upper_bounds(std::vector<double>(dim, 1.0));
    local.set_max_objective(objective, &context);
    std::vector<double> x = start;
    double value = start_value;
    try {
      local.optimize(x, value);
    } catch (const std::exception& ex) {
      status = std::string("NLopt stopped: ") + ex.what();
    }
    if (value > best && value < 1e300) best = value, best_v = x;
    if (start_value > best && start_value < 1e300) best = start_value, best_v = start;
  }
  if (saw_non_finite) {
    result.detail = "delta is not finite somewhere in the region (" + status + ")";
    return result;
  }
  result.value = best * options.safety_factor;
  result.bounded = std::isfinite(result.value);
  std::ostringstream text;
  text << "R_d sample(" << samples << ")+" << top.size() << "x" << (dim >= 2 ? "LN_BOBYQA" : "LN_COBYLA")
       << " max |delta| = " << best << " (" << status << ")";
  result.detail = text.str();
  return result;
}

RegionResult FindLargestRegion(const DeltaBoundFunction& delta_bar, double phi, double psi,
                               double lambda_min_R, double lambda_max_R, const RegionOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw PreconditionError(error);
  if (!(phi > 0.0) || !(psi > 0.0) || !(lambda_min_R > 0.0) || !(lambda_max_R >= lambda_min_R)) {
    throw PreconditionError("FindLargestRegion: expected phi > 0, psi > 0, 0 < lambda_min_R <= lambda_max_R");
  }
  RegionResult result;
  auto evaluate = [&](double c) {
    RegionSample sample;
    sample.c = c;
    const DeltaBound bound = delta_bar(c);
    ++result.evaluations;
    sample.delta_bar = bound.bounded ? bound.value : kUnbounded;
    sample.eta = bound.bounded ? lambda_max_R * bound.value * bound.value / psi : kUnbounded;
    sample.holds = bound.bounded && sample.eta < phi * c;
    if (bound.bounded && sample.eta / (phi * c) < result.min_eta_ratio) {
      result.min_eta_ratio = sample.eta / (phi * c);
      result.min_eta_ratio_c = c;
    }
    result.samples.push_back(sample);
    if (!bound.bounded) result.detail = bound.detail;
    return sample;
  };

  const double c_min = lambda_min_R * options.radius_min * options.radius_min;
  const double c_max_scan = lambda_max_R * options.radius_max * options.radius_max;
  const double c_max = std::min(c_max_scan, options.level_cap);
  const double step = options.grid_factor * options.grid_factor;
  double last_holding = 0.0, first_failing_after = 0.0;
  int failures_after_hold = 0;
  bool top_holds = false;
  for (double c = c_min;; c *= step) {
    const bool last = c >= c_max;
    if (last) c = c_max;
    const RegionSample s = evaluate(c);
    if (s.holds) {
      last_holding = c;
      first_failing_after = 0.0;
      failures_after_hold = 0;
      top_holds = last;
    } else if (last_holding > 0.0) {
      if (first_failing_after == 0.0) first_failing_after = c;
      // δ̄ is monotone in c: once unbounded it stays so; otherwise stop after three failures.
      if (!std::isfinite(s.delta_bar) || ++failures_after_hold >= 3) break;
    } else if (!std::isfinite(s.delta_bar)) {
      break;
    }
    if (last) break;
  }
  if (last_holding == 0.0) {
    if (result.detail.empty()) result.detail = "eta(c) >= phi*c at every scanned level";
    std::sort(result.samples.begin(), result.samples.end(), [](auto& a, auto& b) { return a.c < b.c; });
    return result;
  }
  result.found = true;
  result.limited_by_search = top_holds;
  result.limited_by_cap = top_holds && c_max < c_max_scan;
  double lo = last_holding, hi = first_failing_after;
  if (hi > 0.0) {
    for (int k = 0; k < options.bisection_steps && hi / lo > 1.0 + 1e-12; ++k) {
      const double mid = std::sqrt(lo * hi);
      if (evaluate(mid).holds) lo = mid; else hi = mid;
    }
  }
  std::sort(result.samples.begin(), result.samples.end(), [](auto& a, auto& b) { return a.c < b.c; });
  result.largest_c = lo;
  result.region_c = lo;
  for (const auto& s : result.samples) {
    if (s.c == lo) result.delta_bar = s.delta_bar, result.eta = s.eta;
  }
  // The claimed level sits a little below the largest one (when that still holds): at the largest
  // level φc − η(c) is ~0, and the descent would spend most of its time leaving it.
  if (hi > 0.0 && options.level_backoff > 0.0) {
    const RegionSample s = evaluate(lo * (1 - options.level_backoff));
    std::sort(result.samples.begin(), result.samples.end(), [](auto& a, auto& b) { return a.c < b.c; });
    if (s.holds) result.region_c = s.c, result.delta_bar = s.delta_bar, result.eta = s.eta;
  }
  // Chain argument: descend from region_c through levels c' < c with η(c) < φ c' and Ω_c' invariant.
  // Each step takes the smallest such sampled level, or evaluates η(c)/φ + fraction·(c − η(c)/φ).
  double current = result.region_c, current_eta = result.eta, current_delta = result.delta_bar;
  result.chain.push_back(current);
  for (int step = 0; step < options.chain_steps && current > c_min; ++step) {
    std::optional<RegionSample> candidate;
    for (const auto& s : result.samples) {
      if (s.c >= current) break;
      if (s.holds && current_eta < phi * s.c) {
        candidate = s;
        break;
      }
    }
    const double floor_level = current_eta / phi;
    const double target = std::max(c_min, floor_level + options.chain_fraction * (current - floor_level));
    double next = 0.0, next_eta = 0.0, next_delta = 0.0;
    if (target < current && (!candidate || target < candidate->c)) {
      const RegionSample s = evaluate(target);
      std::sort(result.samples.begin(), result.samples.end(), [](auto& a, auto& b) { return a.c < b.c; });
      if (s.holds) next = s.c, next_eta = s.eta, next_delta = s.delta_bar;
    }
    if (next == 0.0 && candidate) next = candidate->c, next_eta = candidate->eta, next_delta = candidate->delta_bar;
    if (next == 0.0) break;
    // Near the lower fixed point of η(c)/φ = c the steps shrink geometrically, each costing
    // ln(1/chain_fraction)/φ of time for a vanishing gain: stop there.
    if (current - next < options.chain_stop * current && current < 0.5 * result.region_c) break;
    // The band [next, current] takes at most ln((current − η/φ)/(next − η/φ))/φ, η = η(current),
    // written with φ·next − η > 0, the link's own condition, so that it cannot round to 0.
    result.finite_time += std::log1p(phi * (current - next) / (phi * next - current_eta)) / phi;
    current = next;
    current_eta = next_eta;
    current_delta = next_delta;
    result.chain.push_back(current);
  }
  result.attracting_c = current;
  result.attracting_eta = current_eta;
  result.attracting_delta_bar = current_delta;
  std::ostringstream text;
  text << "largest invariant level " << lo << ", claimed c = " << result.region_c << " (delta_bar = " << result.delta_bar << ", eta = " << result.eta
       << " < phi*c = " << phi * lo << ")" << (top_holds ? "; limited by the scanned range" : "")
       << "; attracting level " << current << " after " << result.evaluations << " evaluations";
  result.detail = text.str();
  return result;
}

}  // namespace stabilis::certify
