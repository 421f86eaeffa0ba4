#include "stabilis/certify/certified_pick.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <optional>
#include <random>
#include <sstream>
#include <vector>

#include "stabilis/certify/moving_equilibrium.hpp"
#include "stabilis/certify/robust_certificate.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::certify {

namespace {

constexpr double kInfScore = std::numeric_limits<double>::infinity();
// Scores of certified points are logarithms (|score| < 750); these penalties lie above all of them
// and order the failures: not certified < not Hurwitz. A penalty is added to a distance so that
// COBYLA's linear models still point back towards the feasible set.
constexpr double kBeyondShiftLimitsPenalty = 1e3;
constexpr double kNotCertifiedPenalty = 1e4;
constexpr double kNotHurwitzPenalty = 1e5;

[[noreturn]] void Fail(const std::string& text) {
  throw InputError({}, "PickCertifiedGains: " + text);
}

std::string Num(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

// One evaluated point.
struct PickEvaluation {
  bool certified = false;  // the certificate is certified and the input limits hold
  double score = kInfScore;     // minimised: log ε_att or −log r, or a penalty
  double value = 0.0;      // natural objective: ε_att or region radius
  double psi = 0.0;
  Eigen::MatrixXd K;
  Certificate certificate;
  Eigen::VectorXd shift;  // sup |x_e(p) − x*| per state, when the options limit it
};

class Problem {
 public:
  Problem(const ClosedLoopModel& model, const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
          const design::GainMask& mask, const Eigen::MatrixXd& S,
          const CertifiedPickOptions& options)
      : model_(model), A_(A), B_(B), mask_(mask), S_(S), options_(options) {
    certificate_options_ = options.certificate;
    certificate_options_.estimate = false;
    certificate_options_.interval_proof = true;
    // The moving form is open to every candidate or to none (MovingFormOf does not depend on K).
    moving_ = MovingFormOf(model).has_value();
  }

  double SpectralAbscissa(const Eigen::MatrixXd& K) const {
    const Eigen::MatrixXd A_C = A_ - B_ * K;
    Eigen::EigenSolver<Eigen::MatrixXd> solver(A_C, false);
    if (solver.info() != Eigen::Success) return kInfScore;
    return solver.eigenvalues().real().maxCoeff();
  }

  // Relative input-limit violations (r·‖K(i,:)‖₂ − u_max,i)/u_max,i; ≤ 0 means the limit holds.
  Eigen::VectorXd InputViolation(const Eigen::MatrixXd& K) const {
    const auto& limits = options_.bounds.input_limits;
    if (!limits.has_value()) return Eigen::VectorXd::Zero(0);
    Eigen::VectorXd v(K.rows());
    for (Eigen::Index i = 0; i < K.rows(); ++i)
      v(i) = (options_.bounds.state_radius * K.row(i).norm() - (*limits)(i)) / (*limits)(i);
    return v;
  }

  bool InBox(const Eigen::VectorXd& gains) const {
    return (gains.array() >= options_.bounds.gain_lower).all() &&
           (gains.array() <= options_.bounds.gain_upper).all();
  }

  // v = (free gains, t); ψ = t·ψ_max(K).
  PickEvaluation Evaluate(const Eigen::VectorXd& v) {
    ClosedLoopModel model;
    PickEvaluation e = EvaluateCertificate(v, &model);
    const Eigen::VectorXd& limits = options_.equilibrium_shift_limits;
    if (limits.size() == 0 || !(e.score < kBeyondShiftLimitsPenalty)) return e;
    // A scored point: where does its loop rest over the box?
    const auto largest = [](const Eigen::VectorXd& lower, const Eigen::VectorXd& upper) -> Eigen::VectorXd {
      return lower.cwiseAbs().cwiseMax(upper.cwiseAbs());
    };
    e.shift = Eigen::VectorXd::Zero(limits.size());  // x_e(p) = x* for every p when !moving_
    if (e.certificate.robust && e.certificate.robust->equilibrium) {
      e.shift = largest(e.certificate.robust->equilibrium->lower, e.certificate.robust->equilibrium->upper);
    } else if (moving_) {
      const EquilibriumEnclosure enclosure = EncloseEquilibrium(model, model.parameters);
      e.shift = enclosure.enclosed ? largest(enclosure.lower, enclosure.upper)
                                   : Eigen::VectorXd::Constant(limits.size(), kInfScore);
    }
    double excess = 0.0;  // the largest shift/limit over the limited states
    for (Eigen::Index k = 0; k < limits.size(); ++k) {
      if (std::isfinite(limits(k))) excess = std::max(excess, e.shift(k) / limits(k));
    }
    if (excess > 1.0) {
      e.score = kBeyondShiftLimitsPenalty + (std::isfinite(excess) ? std::log(excess) : 1e2);
      e.certified = false;
    }
    return e;
  }

  // The point's certificate and score without the shift limits; *model gets the loop it was
  // scored in (about x* or about x_e(p)).
  PickEvaluation EvaluateCertificate(const Eigen::VectorXd& v, ClosedLoopModel* scored) {
    ++evaluations_;
    const int p = static_cast<int>(v.size()) - 1;
    PickEvaluation e;
    e.K = design::UnpackFree(v.head(p), mask_);
    const double alpha = SpectralAbscissa(e.K);
    if (!(alpha < 0.0)) {
      e.score = kNotHurwitzPenalty + (std::isfinite(alpha) ? std::log1p(alpha / scale_) : 1e3);
      return e;
    }
    e.psi = v(p) * (-2.0 * alpha);
    ClosedLoopModel& model = *scored;
    model = model_;
    model.K = e.K;
    model.A_C = A_ - B_ * e.K;
    CertificateOptions o = certificate_options_;
    o.psi = e.psi;
    // Candidates are scored with the spec's S: a semidefinite search per candidate would cost more
    // than the score is worth (the design certifies the pick's K again, with the search).
    o.common_lyapunov = CertificateOptions::CommonSearch::kOff;
    e.certificate = CertifyClosedLoop(model, S_, o);
    std::optional<RobustMargin> margin_found;  // when the choice below needed it
    if (!e.certificate.certified && moving_) {
      // As `design` certifies (pipeline::CertifyAboutTheEquilibrium): about x* first, about each
      // plant's own equilibrium x_e(p) when that fails. An uncertified moving form is kept for the
      // margin only when the form about x* has no margin to score.
      ClosedLoopModel about_x_e = model;
      about_x_e.moving_equilibrium = true;
      Certificate moved = CertifyClosedLoop(about_x_e, S_, o);
      const bool margin = options_.objective == CertifiedObjective::kMaxRobustMargin;
      if (moved.certified || (margin && Scoreable(moved) && !Scoreable(e.certificate))) {
        model = std::move(about_x_e);
        e.certificate = std::move(moved);
      } else if (margin && Scoreable(moved)) {
        // Neither is certified on the spec's box: score the larger of the two margins.
        RobustMargin fixed = FindRobustMargin(model, e.certificate, o, CoarseMargin());
        RobustMargin about = FindRobustMargin(about_x_e, moved, o, CoarseMargin());
        if (about.margin > fixed.margin) {
          model = std::move(about_x_e);
          e.certificate = std::move(moved);
          margin_found = std::move(about);
        } else {
          margin_found = std::move(fixed);
        }
      }
    }
    const Eigen::VectorXd violation = InputViolation(e.K);
    const double worst = violation.size() > 0 ? violation.maxCoeff() : -1.0;
    const Certificate& c = e.certificate;
    if (options_.objective == CertifiedObjective::kMaxRobustMargin) {
      // The margin is defined with or without a certificate on the spec's box (below 1 without).
      if (!Scoreable(c)) {
        e.score = kNotCertifiedPenalty + std::abs(v(p) - 0.5);
        return e;
      }
      const RobustMargin m = margin_found ? *margin_found : FindRobustMargin(model, c, o, CoarseMargin());
      e.value = m.margin;
      e.score = -std::log(std::max(m.margin, 1e-6));
      e.certified = c.certified && worst <= 0.0 && InBox(v.head(p));
      return e;
    }
    const bool kmin = options_.objective == CertifiedObjective::kMinEps;
    const bool usable =
        c.certified && (kmin ? std::isfinite(c.eps_attracting) && c.eps_attracting >= 0.0
                             : std::isfinite(c.region_radius) && c.region_radius > 0.0);
    if (!usable) {
      // Distance of t from its middle: without a certificate the optimiser is steered towards
      // moderate ψ.
      e.score = kNotCertifiedPenalty + std::abs(v(p) - 0.5);
      return e;
    }
    e.value = kmin ? c.eps_attracting : c.region_radius;
    e.score = kmin ? std::log(std::max(c.eps_attracting, 1e-300)) : -std::log(c.region_radius);
    // Points beyond the input limits are scored (COBYLA handles the constraint) but never returned.
    e.certified = worst <= 0.0 && InBox(v.head(p));
    return e;
  }

  // A robustness margin can be found from c (below 1 when c is not certified on the spec's box).
  static bool Scoreable(const Certificate& c) { return c.robust && c.R.size() > 0 && c.lambda_min_R > 0; }
  static RobustMarginOptions CoarseMargin() {
    RobustMarginOptions coarse;
    coarse.bisection_steps = 6;
    coarse.parameter_steps = 0;
    return coarse;
  }

  void set_scale(double scale) { scale_ = scale; }
  int evaluations() const { return evaluations_; }

 private:
  const ClosedLoopModel& model_;
  const Eigen::MatrixXd& A_;
  const Eigen::MatrixXd& B_;
  const design::GainMask& mask_;
  const Eigen::MatrixXd& S_;
  const CertifiedPickOptions& options_;
  CertificateOptions certificate_options_;
  double scale_ = 1.0;  // spectral scale of the plant, for the non-Hurwitz penalty
  int evaluations_ = 0;
  bool moving_ = false;  // the moving form may be tried (MovingFormOf)
};

struct RunContext {
  Problem* problem;
  PickEvaluation best;  // best returnable (certified, within limits) point
  Eigen::VectorXd best_v;
  bool have_best = false;
};

double Objective(unsigned dim, const double* x, double*, void* data) {
  auto* ctx = static_cast<RunContext*>(data);
  const Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(x, dim);
  PickEvaluation e = ctx->problem->Evaluate(v);
  const double score = e.score;
  if (e.certified && (!ctx->have_best || e.score < ctx->best.score)) {
    ctx->best = std::move(e);
    ctx->best_v = v;
    ctx->have_best = true;
  }
  return std::isfinite(score) ? score : 1e300;
}

struct LimitData {
  const Problem* problem;
  const design::GainMask* mask;
  int p;
};

void InputLimitConstraints(unsigned m, double* result, unsigned dim, const double* x, double*,
                           void* data) {
  const auto* d = static_cast<const LimitData*>(data);
  const Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(x, dim);
  const Eigen::VectorXd violation =
      d->problem->InputViolation(design::UnpackFree(v.head(d->p), *d->mask));
  for (unsigned i = 0; i < m; ++i) result[i] = violation(i);
}

}  // namespace

std::string CertifiedObjectiveToString(CertifiedObjective objective) {
  switch (objective) {
    case CertifiedObjective::kMinEps: return "min_certified_eps";
    case CertifiedObjective::kMaxRegion: return "max_certified_region";
    case CertifiedObjective::kMaxRobustMargin: return "max_robust_margin";
  }
  return "max_certified_region";
}

bool StringToCertifiedObjective(const std::string& name, CertifiedObjective* objective) {
  if (name == "min_certified_eps")
    *objective = CertifiedObjective::kMinEps;
  else if (name == "max_certified_region")
    *objective = CertifiedObjective::kMaxRegion;
  else if (name == "max_robust_margin")
    *objective = CertifiedObjective::kMaxRobustMargin;
  else
    return false;
  return true;
}

bool CertifiedPickOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& text) {
    if (error != nullptr) *error = "CertifiedPickOptions: " + text;
    return false;
  };
  std::string inner;
  if (!bounds.IsValid(&inner)) return fail("bounds: " + inner);
  if (max_evaluations < 10)
    return fail("max_evaluations = " + std::to_string(max_evaluations) + ", expected >= 10");
  if (restarts < 0) return fail("restarts = " + std::to_string(restarts) + ", expected >= 0");
  if (!(restart_spread > 0) || !std::isfinite(restart_spread))
    return fail("restart_spread = " + Num(restart_spread) + ", expected a finite value > 0");
  if (!(t_margin > 0 && t_margin < 0.5))
    return fail("t_margin = " + Num(t_margin) + ", expected in (0, 0.5)");
  if (!certificate.IsValid(&inner)) return fail("certificate: " + inner);
  return true;
}

CertifiedPickResult PickCertifiedGains(const ClosedLoopModel& model_template,
                                       const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                       const design::GainMask& mask, const Eigen::MatrixXd& K_start,
                                       double psi_start, const Eigen::MatrixXd& S,
                                       const CertifiedPickOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) Fail(error);
  const Eigen::Index n = A.rows();
  if (n < 1 || A.cols() != n)
    Fail("expected a square non-empty A, got " + std::to_string(A.rows()) + "x" +
         std::to_string(A.cols()));
  if (B.rows() != n || B.cols() < 1)
    Fail("expected B with " + std::to_string(n) + " rows, got " + std::to_string(B.rows()) + "x" +
         std::to_string(B.cols()));
  const Eigen::Index m = B.cols();
  if (mask.rows() != m || mask.cols() != n || K_start.rows() != m || K_start.cols() != n)
    Fail("expected mask and K_start of size " + std::to_string(m) + "x" + std::to_string(n));
  if (S.rows() != n || S.cols() != n)
    Fail("expected S of size " + std::to_string(n) + "x" + std::to_string(n));
  if (!A.allFinite() || !B.allFinite() || !K_start.allFinite() || !S.allFinite())
    Fail("A, B, K_start and S must be finite");
  if (!(psi_start >= 0) || !std::isfinite(psi_start))
    Fail("psi_start = " + Num(psi_start) + ", expected a finite value >= 0");
  if (design::FreeEntryCount(mask) == 0) Fail("the gain mask has no free entry");
  if (!design::RespectsMask(K_start, mask))
    Fail("K_start has non-zero entries outside the mask " + design::MaskToString(mask));
  if (options.bounds.input_limits.has_value() && options.bounds.input_limits->size() != m)
    Fail("input_limits has " + std::to_string(options.bounds.input_limits->size()) +
         " entries, expected " + std::to_string(m));
  if (static_cast<Eigen::Index>(model_template.x.size()) != n ||
      static_cast<Eigen::Index>(model_template.u.size()) != m)
    Fail("the model has " + std::to_string(model_template.x.size()) + " states and " +
         std::to_string(model_template.u.size()) + " inputs, expected " + std::to_string(n) +
         " and " + std::to_string(m));
  const int p = design::FreeEntryCount(mask);
  const int dim = p + 1;
  if (options.max_evaluations < 2 * (dim + 1))
    Fail("max_evaluations = " + std::to_string(options.max_evaluations) + ", expected >= " +
         std::to_string(2 * (dim + 1)) + " for " + std::to_string(p) + " free gains and psi");
  const Eigen::VectorXd& limits = options.equilibrium_shift_limits;
  if (limits.size() > 0) {
    if (limits.size() != n)
      Fail("equilibrium_shift_limits has " + std::to_string(limits.size()) + " entries, expected " + std::to_string(n));
    if (!(limits.array() > 0).all())
      Fail("every equilibrium_shift_limits entry must be > 0 (+inf where unlimited)");
    if (!model_template.robust()) Fail("equilibrium_shift_limits need a model with parameter ranges");
  }
  {
    ClosedLoopModel probe = model_template;
    probe.K = K_start;
    probe.A_C = A - B * K_start;
    probe.Validate();
  }

  Problem problem(model_template, A, B, mask, S, options);
  const double lo_t = options.t_margin, hi_t = 1.0 - options.t_margin;
  const double gl = options.bounds.gain_lower, gu = options.bounds.gain_upper;
  problem.set_scale(std::max({A.norm(), (B * K_start).norm(), 1e-12}));

  // Start point (K_start, t_start = ψ_start/ψ_max; ψ_start = 0 means ψ_max/2).
  const double alpha_start = problem.SpectralAbscissa(K_start);
  double t_start = 0.5;
  if (alpha_start < 0.0 && psi_start > 0.0) t_start = psi_start / (-2.0 * alpha_start);
  Eigen::VectorXd v_start(dim);
  v_start.head(p) = design::PackFree(K_start, mask);
  v_start(p) = std::clamp(t_start, lo_t, hi_t);

  CertifiedPickResult result;
  result.equilibrium_shift_limits = limits;
  const bool kmin = options.objective == CertifiedObjective::kMinEps;
  // The start exactly as given (ψ_start itself, unclamped when admissible).
  Eigen::VectorXd v_given = v_start;
  if (alpha_start < 0.0 && psi_start > 0.0) v_given(p) = t_start;
  const PickEvaluation start = problem.Evaluate(v_given);
  result.objective_before = start.certified ? start.value : (kmin ? kInfScore : 0.0);

  RunContext ctx{&problem, {}, {}, false};
  if (start.certified) {
    ctx.best = start;
    ctx.best_v = v_given;
    ctx.have_best = true;
  }

  LimitData limit_data{&problem, &mask, p};
  std::vector<double> lower(dim, gl), upper(dim, gu);
  lower[p] = lo_t;
  upper[p] = hi_t;
  std::mt19937_64 rng(options.bounds.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<std::string> statuses;
  std::vector<int> budgets;

  auto run = [&](const Eigen::VectorXd& v0, int budget) {
    nlopt::opt opt(nlopt::LN_COBYLA, static_cast<unsigned>(dim));
    opt.set_lower_bounds(lower);
    opt.set_upper_bounds(upper);
    opt.set_min_objective(Objective, &ctx);
    if (options.bounds.input_limits.has_value())
      opt.add_inequality_mconstraint(InputLimitConstraints, &limit_data,
                                     std::vector<double>(m, 1e-9));
    opt.set_maxeval(budget);
    opt.set_xtol_rel(1e-6);
    opt.set_ftol_abs(1e-9);
    std::vector<double> x(v0.data(), v0.data() + dim), step(dim);
    for (int i = 0; i < p; ++i) {
      x[i] = std::clamp(x[i], gl, gu);
      step[i] = std::clamp(0.25 * std::abs(x[i]), 1e-3 * (gu - gl), 0.25 * (gu - gl));
    }
    x[p] = std::clamp(x[p], lo_t, hi_t);
    step[p] = 0.25 * std::min(x[p] - lo_t, hi_t - x[p]) + 1e-3;
    opt.set_initial_step(step);
    double f = 0.0;
    const int before = problem.evaluations();
    std::string status = "ok";
    try {
      const nlopt::result r = opt.optimize(x, f);
      status = r == nlopt::MAXEVAL_REACHED ? "budget" : "converged";
    } catch (const std::exception& ex) {
      status = std::string("stopped: ") + ex.what();
    }
    statuses.push_back(status);
    budgets.push_back(problem.evaluations() - before);
  };

  // The start evaluation counts against the budget.
  const int total = options.max_evaluations - 1;
  const int first_budget = options.restarts > 0 ? total / 2 : total;
  run(v_start, first_budget);
  for (int k = 0; k < options.restarts; ++k) {
    const int remaining = options.max_evaluations - problem.evaluations();
    const int budget = remaining / (options.restarts - k);
    if (budget < dim + 2) break;
    const Eigen::VectorXd centre = ctx.have_best ? ctx.best_v : v_start;
    Eigen::VectorXd v = centre;
    for (int i = 0; i < p; ++i) {
      v(i) = centre(i) != 0.0 ? centre(i) * std::exp(options.restart_spread * normal(rng))
                              : options.restart_spread * 1e-2 * (gu - gl) * normal(rng);
      v(i) = std::clamp(v(i), gl, gu);
    }
    const double logit =
        std::log(centre(p) / (1.0 - centre(p))) + options.restart_spread * normal(rng);
    v(p) = std::clamp(1.0 / (1.0 + std::exp(-logit)), lo_t, hi_t);
    run(v, budget);
  }

  result.evaluations = problem.evaluations();
  {
    std::ostringstream text;
    text << "NLopt LN_COBYLA(" << budgets.front() << ", " << statuses.front() << ")";
    if (budgets.size() > 1) {
      text << " + " << budgets.size() - 1 << " seeded LN_COBYLA restarts(";
      for (std::size_t i = 1; i < budgets.size(); ++i) text << (i > 1 ? ", " : "") << budgets[i];
      text << ")";
    }
    text << "; interval-proof certificates";
    result.optimizer = text.str();
  }

  std::ostringstream message;
  const std::string name = kmin ? "finite-time bound eps_T"
                                : options.objective == CertifiedObjective::kMaxRobustMargin ? "robustness margin"
                                                                                          : "region radius";
  if (!ctx.have_best) {
    result.K = K_start;
    result.psi = start.psi;
    result.certificate = start.certificate;
    result.certificate.certified = false;
    result.objective_after = result.objective_before;
    message << "no certified point: the start (psi = " << start.psi << ") is not certified"
            << (start.certificate.message.empty() ? "" : " (" + start.certificate.message + ")")
            << " and none of " << result.evaluations
            << " evaluations within the gain bounds and input limits"
            << (limits.size() > 0 ? " and the equilibrium shift limits" : "")
            << " gave an interval-proved certificate";
    result.message = message.str();
    return result;
  }
  result.K = ctx.best.K;
  result.psi = ctx.best.psi;
  result.certificate = ctx.best.certificate;
  result.objective_after = ctx.best.value;
  result.equilibrium_shift = ctx.best.shift;
  result.improved = start.certified ? (kmin ? result.objective_after < result.objective_before
                                            : result.objective_after > result.objective_before)
                                    : true;
  message << name << " "
          << (start.certified ? Num(result.objective_before)
                              : std::string(limits.size() > 0 ? "(start not certified within the shift limits)"
                                                              : "(start not certified)"))
          << " -> " << result.objective_after << " at psi = " << result.psi
          << " (psi_max = " << result.certificate.psi_max << "), " << result.evaluations
          << " evaluations, interval proof";
  if (!result.improved) message << "; no improvement over the start";
  if (limits.size() > 0) {
    // The limited states' proven shifts (the others are not part of the claim).
    message << "; proven sup |x_e(p) - x*| over the box:";
    bool first = true;
    for (Eigen::Index k = 0; k < n; ++k) {
      if (!std::isfinite(limits(k))) continue;
      message << (first ? " " : ", ") << model_template.x[static_cast<std::size_t>(k)].get_name() << " "
              << Num(result.equilibrium_shift(k)) << " (limit " << Num(limits(k)) << ")";
      first = false;
    }
  }
  result.message = message.str();
  return result;
}

}  // namespace stabilis::certify
