#include "stabilis/design/pick.hpp"
#include "stabilis/linalg/dense.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include <nlopt.hpp>

#include "stabilis/model/error.hpp"

namespace stabilis::design {

namespace {

[[noreturn]] void Fail(const std::string& message) { throw InputError(SourcePosition{}, "PickGains: " + message); }

std::string Num(double v) {
  std::ostringstream out;
  out.precision(6);
  out << v;
  return out.str();
}

// Everything the objective and the constraints need at one K.
struct Evaluation {
  double abscissa = std::numeric_limits<double>::infinity();  // α(A_C)
  double damping = -std::numeric_limits<double>::infinity();  // ζ_min
  double gain_norm = 0;                                       // ‖K‖_F
  Eigen::VectorXd row_norms;                                  // ‖K(i,:)‖₂
  bool ok = false;                                            // eigen-solver succeeded
};

class PickProblem {
 public:
  PickProblem(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const GainMask& mask, const PickOptions& options)
      : A_(A), B_(B), mask_(mask), options_(options), entries_(FreeEntries(mask)) {}

  Evaluation Evaluate(const Eigen::VectorXd& x) const {
    Evaluation e;
    const Eigen::MatrixXd K = UnpackFree(x, mask_);
    e.gain_norm = K.norm();
    e.row_norms = K.rowwise().norm();
    if (!K.allFinite()) return e;
    Eigen::EigenSolver<Eigen::MatrixXd> eig(A_ - B_ * K, false);
    if (eig.info() != Eigen::Success) return e;
    const Eigen::VectorXcd lambda = eig.eigenvalues();
    e.abscissa = lambda.real().maxCoeff();
    e.damping = std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < lambda.size(); ++i) {
      const double modulus = std::abs(lambda(i));
      e.damping = std::min(e.damping, modulus > 0 ? -lambda(i).real() / modulus : 0.0);
    }
    e.ok = true;
    return e;
  }

  // The minimised quantity (natural objective with the sign that makes smaller better).
  double Minimised(const Evaluation& e) const {
    if (!e.ok) return std::numeric_limits<double>::max();
    switch (options_.objective) {
      case PickObjective::kMaxDecay: return e.abscissa;
      case PickObjective::kMinGainNorm: return e.gain_norm;
      case PickObjective::kMaxDampingFloor: return -e.damping;
    }
    return e.abscissa;
  }
  double Natural(const Evaluation& e) const {
    const double f = Minimised(e);
    return options_.objective == PickObjective::kMinGainNorm ? f : -f;
  }

  // Constraint values c_k(x) ≤ 0, dimensionless.
  std::vector<double> Constraints(const Evaluation& e) const {
    std::vector<double> c;
    if (options_.input_limits.has_value())
      for (Eigen::Index i = 0; i < options_.input_limits->size(); ++i) {
        const double u = (*options_.input_limits)(i);
        c.push_back((options_.state_radius * e.row_norms(i) - u) / u);
      }
    const bool decay = options_.objective != PickObjective::kMaxDecay;
    if (decay) c.push_back(e.ok ? (e.abscissa + options_.decay_bound) / decay_scale_ : 1.0);
    if (options_.damping_floor > 0 && options_.objective != PickObjective::kMaxDampingFloor)
      c.push_back(e.ok ? options_.damping_floor - e.damping : 1.0);
    return c;
  }
  int ConstraintCount() const {
    int count = options_.input_limits.has_value() ? static_cast<int>(options_.input_limits->size()) : 0;
    if (options_.objective != PickObjective::kMaxDecay) ++count;
    if (options_.damping_floor > 0 && options_.objective != PickObjective::kMaxDampingFloor) ++count;
    return count;
  }

  bool InBox(const Eigen::VectorXd& x) const {
    return (x.array() >= options_.gain_lower).all() && (x.array() <= options_.gain_upper).all();
  }
  bool Feasible(const Eigen::VectorXd& x, const Evaluation& e) const {
    if (!e.ok || !InBox(x)) return false;
    for (double c : Constraints(e))
      if (!(c <= 0)) return false;
    return true;
  }

  // Objective callback: evaluates, counts, and remembers the best strictly feasible point.
  double Objective(const Eigen::VectorXd& x) {
    const Evaluation e = Evaluate(x);
    ++evaluations_;
    const double f = Minimised(e);
    if (Feasible(x, e) && f < best_f_) {
      best_f_ = f;
      best_x_ = x;
    }
    return f;
  }

  void set_decay_scale(double s) { decay_scale_ = s; }
  int evaluations() const { return evaluations_; }
  bool has_best() const { return best_x_.size() > 0; }
  double best_f() const { return best_f_; }
  double penalty_weight() const { return penalty_weight_; }
  void set_penalty_weight(double w) { penalty_weight_ = w; }
  const Eigen::VectorXd& best_x() const { return best_x_; }
  int parameter_count() const { return static_cast<int>(entries_.size()); }

 private:
  const Eigen::MatrixXd& A_;
  const Eigen::MatrixXd& B_;
  const GainMask& mask_;
  const PickOptions& options_;
  std::vector<std::pair<int, int>> entries_;
  double decay_scale_ = 1.0;
  double penalty_weight_ = 1.0;
  int evaluations_ = 0;
  double best_f_ = std::numeric_limits<double>::infinity();
  Eigen::VectorXd best_x_;
};

// Inward margin on the nonlinear constraints handed to NLopt, so that the points it converges
// to satisfy the exact constraints checked by PickProblem::Feasible.
constexpr double kConstraintMargin = 1e-9;

struct ConstraintData {
  PickProblem* problem;
  int index;
};

double ObjectiveThunk(unsigned n, const double* x, double* grad, void* data) {
  (void)grad;  // derivative-free algorithms only
  auto* problem = static_cast<PickProblem*>(data);
  return problem->Objective(Eigen::Map<const Eigen::VectorXd>(x, n));
}

// Exact-penalty objective for the bound-constrained subplex stage: f + w Σ max(0, c_k).
double PenaltyThunk(unsigned n, const double* x, double* grad, void* data) {
  (void)grad;
  auto* problem = static_cast<PickProblem*>(data);
  const Eigen::Map<const Eigen::VectorXd> xv(x, n);
  const double f = problem->Objective(xv);
  double violation = 0;
  for (double c : problem->Constraints(problem->Evaluate(xv))) violation += std::max(0.0, c + kConstraintMargin);
  return f + problem->penalty_weight() * violation;
}

double ConstraintThunk(unsigned n, const double* x, double* grad, void* data) {
  (void)grad;
  auto* d = static_cast<ConstraintData*>(data);
  const Evaluation e = d->problem->Evaluate(Eigen::Map<const Eigen::VectorXd>(x, n));
  return d->problem->Constraints(e)[d->index] + kConstraintMargin;
}

// Runs one NLopt stage from x (updated in place to NLopt's answer); returns NLopt's status text.
std::string RunStage(nlopt::algorithm algorithm, PickProblem* problem, const PickOptions& options, int max_eval,
                     std::vector<double>* x, std::vector<ConstraintData>* constraint_data) {
  const unsigned p = static_cast<unsigned>(problem->parameter_count());
  nlopt::opt opt(algorithm, p);
  opt.set_lower_bounds(std::vector<double>(p, options.gain_lower));
  opt.set_upper_bounds(std::vector<double>(p, options.gain_upper));
  if (algorithm == nlopt::LN_SBPLX) {
    opt.set_min_objective(PenaltyThunk, problem);
  } else {
    opt.set_min_objective(ObjectiveThunk, problem);
    for (auto& d : *constraint_data) opt.add_inequality_constraint(ConstraintThunk, &d, 0.0);
  }
  opt.set_maxeval(std::max(max_eval, 1));
  if (algorithm == nlopt::LN_COBYLA || algorithm == nlopt::LN_SBPLX) {
    opt.set_xtol_rel(options.local_xtol_rel);
    std::vector<double> step(p);
    const double width = options.gain_upper - options.gain_lower;
    for (unsigned k = 0; k < p; ++k) step[k] = std::max(0.1 * std::abs((*x)[k]), 1e-3 * width);
    opt.set_initial_step(step);
  }
  double minf = 0;
  try {
    const nlopt::result r = opt.optimize(*x, minf);
    return std::to_string(static_cast<int>(r));
  } catch (const std::exception& error) {
    // Roundoff or a forced stop leaves the best point in PickProblem; report and go on.
    return std::string("stopped: ") + error.what();
  }
}

}  // namespace

std::string PickObjectiveToString(PickObjective objective) {
  switch (objective) {
    case PickObjective::kMaxDecay: return "max_decay";
    case PickObjective::kMinGainNorm: return "min_gain_norm";
    case PickObjective::kMaxDampingFloor: return "max_damping_floor";
  }
  return "max_decay";
}

bool StringToPickObjective(const std::string& name, PickObjective* objective) {
  for (PickObjective o : {PickObjective::kMaxDecay, PickObjective::kMinGainNorm, PickObjective::kMaxDampingFloor})
    if (name == PickObjectiveToString(o)) {
      *objective = o;
      return true;
    }
  return false;
}

bool PickOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& text) {
    if (error != nullptr) *error = "PickOptions: " + text;
    return false;
  };
  if (!std::isfinite(gain_lower) || !std::isfinite(gain_upper) || !(gain_lower < gain_upper))
    return fail("gain_lower = " + Num(gain_lower) + ", gain_upper = " + Num(gain_upper) +
                ", expected finite bounds with gain_lower < gain_upper");
  if (!(state_radius > 0) || !std::isfinite(state_radius))
    return fail("state_radius = " + Num(state_radius) + ", expected a finite value > 0");
  if (input_limits.has_value())
    for (Eigen::Index i = 0; i < input_limits->size(); ++i)
      if (!((*input_limits)(i) > 0) || !std::isfinite((*input_limits)(i)))
        return fail("input_limits[" + std::to_string(i) + "] = " + Num((*input_limits)(i)) + ", expected a finite value > 0");
  if (!std::isfinite(decay_bound) || decay_bound < 0) return fail("decay_bound = " + Num(decay_bound) + ", expected >= 0");
  if (objective != PickObjective::kMaxDecay && !(decay_bound > 0))
    return fail("decay_bound = " + Num(decay_bound) + ", expected > 0 for objective " + PickObjectiveToString(objective));
  if (!(damping_floor >= 0 && damping_floor < 1)) return fail("damping_floor = " + Num(damping_floor) + ", expected in [0, 1)");
  if (max_evaluations < 1) return fail("max_evaluations = " + std::to_string(max_evaluations) + ", expected >= 1");
  if (!(global_fraction >= 0 && global_fraction < 1))
    return fail("global_fraction = " + Num(global_fraction) + ", expected in [0, 1)");
  if (!(local_xtol_rel > 0 && local_xtol_rel < 1))
    return fail("local_xtol_rel = " + Num(local_xtol_rel) + ", expected in (0, 1)");
  return true;
}

PickResult PickGains(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const GainMask& mask,
                     const Eigen::MatrixXd& K_start, const PickOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) Fail(error);
  CheckStructuredProblem("PickGains", A, B, mask);
  const Eigen::Index n = A.rows(), m = B.cols();
  if (K_start.rows() != m || K_start.cols() != n)
    Fail("expected K_start of size " + std::to_string(m) + "x" + std::to_string(n));
  if (!K_start.allFinite()) Fail("K_start must be finite");
  if (!RespectsMask(K_start, mask)) Fail("K_start has non-zero entries outside the mask " + MaskToString(mask));
  if (options.input_limits.has_value() && options.input_limits->size() != m)
    Fail("input_limits has " + std::to_string(options.input_limits->size()) + " entries, expected " + std::to_string(m));
  const int p = FreeEntryCount(mask);
  if (options.max_evaluations < 10 * (p + 1))
    Fail("max_evaluations = " + std::to_string(options.max_evaluations) + ", expected >= " + std::to_string(10 * (p + 1)) +
         " for " + std::to_string(p) + " free gains");

  PickProblem problem(A, B, mask, options);
  const Eigen::VectorXd x_start = PackFree(K_start, mask);
  const Evaluation e_start = problem.Evaluate(x_start);
  // Decay constraint scale: the requested rate, or the plant's own spectral scale.
  problem.set_decay_scale(std::max({options.decay_bound, std::abs(e_start.abscissa) * 1e-3, 1e-12}));
  problem.set_penalty_weight(100.0 * std::max(std::abs(problem.Minimised(e_start)), 1e-3));

  PickResult result;
  result.objective = options.objective;
  result.larger_is_better = options.objective != PickObjective::kMinGainNorm;
  result.objective_before = problem.Natural(e_start);
  result.abscissa_before = e_start.abscissa;
  result.damping_before = e_start.damping;
  result.feasible_before = problem.Feasible(x_start, e_start);
  problem.Objective(x_start);  // counts, and records the start if feasible

  std::vector<ConstraintData> constraint_data;
  for (int k = 0; k < problem.ConstraintCount(); ++k) constraint_data.push_back({&problem, k});

  const Eigen::ArrayXd clipped = x_start.array().max(options.gain_lower).min(options.gain_upper);
  const int budget = options.max_evaluations - 1;
  const int global_budget = static_cast<int>(options.global_fraction * budget);
  // The local share: one COBYLA run from the best global point, one from K_start, then restarts
  // from the incumbent (a fresh simplex helps COBYLA past kinks of α) until one stops improving.
  const int local_budget = (budget - global_budget) / 4;
  std::ostringstream optimizer;
  optimizer << "NLopt";
  std::vector<double> x(clipped.data(), clipped.data() + p);
  if (global_budget > 0) {
    nlopt::srand(static_cast<unsigned long>(options.seed));
    RunStage(nlopt::GN_ISRES, &problem, options, global_budget, &x, &constraint_data);
    optimizer << " GN_ISRES(" << global_budget << " evals) +";
  }
  if (problem.has_best()) x.assign(problem.best_x().data(), problem.best_x().data() + p);
  RunStage(nlopt::LN_COBYLA, &problem, options, local_budget, &x, &constraint_data);
  x.assign(clipped.data(), clipped.data() + p);
  RunStage(nlopt::LN_COBYLA, &problem, options, local_budget, &x, &constraint_data);
  int restarts = 0, stalls = 0;
  while (problem.has_best() && problem.evaluations() < options.max_evaluations && stalls < 2) {
    const double before = problem.best_f();
    x.assign(problem.best_x().data(), problem.best_x().data() + p);
    const int left = options.max_evaluations - problem.evaluations();
    RunStage(restarts % 2 == 0 ? nlopt::LN_SBPLX : nlopt::LN_COBYLA, &problem, options, std::min(left, local_budget), &x,
             &constraint_data);
    ++restarts;
    stalls = problem.best_f() < before - 1e-12 * std::max(std::abs(before), 1.0) ? 0 : stalls + 1;
  }
  optimizer << " LN_COBYLA x2 + " << restarts
            << " restarts alternating LN_SBPLX (exact penalty) / LN_COBYLA (derivative-free; COBYLA and ISRES"
               " take the constraints natively; best strictly feasible point kept)";
  result.optimizer = optimizer.str();
  result.evaluations = problem.evaluations();

  const Eigen::VectorXd x_final = problem.has_best() ? problem.best_x() : x_start;
  result.K = UnpackFree(x_final, mask);
  const Evaluation e_final = problem.Evaluate(x_final);
  result.objective_after = problem.Natural(e_final);
  result.abscissa_after = e_final.abscissa;
  result.damping_after = e_final.damping;
  result.bounds_respected = RespectsMask(result.K, mask) && problem.Feasible(x_final, e_final);
  result.improved = result.larger_is_better ? result.objective_after > result.objective_before
                                            : result.objective_after < result.objective_before;

  std::ostringstream msg;
  const std::string name = PickObjectiveToString(options.objective);
  if (!problem.has_best()) {
    msg << name << ": no point satisfying every bound and constraint was found in " << result.evaluations
        << " evaluations; K_start returned unchanged";
  } else {
    msg << name << ": objective " << Num(result.objective_before) << " -> " << Num(result.objective_after)
        << (result.improved ? "" : " (no improvement found)") << ", spectral abscissa " << Num(result.abscissa_before)
        << " -> " << Num(result.abscissa_after) << ", " << result.evaluations << " evaluations";
    if (!result.feasible_before) msg << "; K_start violated a bound or constraint";
  }
  result.message = msg.str();
  return result;
}

}  // namespace stabilis::design
