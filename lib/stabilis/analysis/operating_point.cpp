#include "stabilis/analysis/operating_point.hpp"

#include "stabilis/model/error.hpp"

#include <ceres/ceres.h>
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "stabilis/model/tape.hpp"

namespace stabilis::analysis {
namespace {

// Scale of f near a point: the largest magnitude among the terms of each component, so
// "f ≈ 0" is judged relative to the sizes that cancel (gravity against a motor force, ...).
double TermScale(const std::vector<GiNaC::ex>& f, const GiNaC::exmap& at) {
  double scale = 0;
  for (const auto& fi : f) {
    GiNaC::ex e = GiNaC::expand(fi);
    auto visit = [&](const GiNaC::ex& term) {
      GiNaC::ex v = GiNaC::evalf(term.subs(at));
      if (GiNaC::is_a<GiNaC::numeric>(v)) {
        scale = std::max(scale, std::abs(GiNaC::ex_to<GiNaC::numeric>(v).to_double()));
      }
    };
    if (GiNaC::is_a<GiNaC::add>(e)) {
      for (size_t k = 0; k < e.nops(); ++k) visit(e.op(k));
    } else {
      visit(e);
    }
  }
  return scale;
}

// f(z_fixed ∪ z_free) with the Jacobian's free columns, for Ceres.
class TrimCost final : public ceres::CostFunction {
 public:
  TrimCost(model::Tape tape, std::vector<double> z, std::vector<int> free, int n)
      : tape_(std::move(tape)), z_(std::move(z)), free_(std::move(free)), n_(n),
        out_(tape_.num_outputs()), work_(tape_.workspace_size()) {
    set_num_residuals(n_);
    mutable_parameter_block_sizes()->push_back(static_cast<int>(free_.size()));
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    for (size_t k = 0; k < free_.size(); ++k) z_[free_[k]] = parameters[0][k];
    tape_.Evaluate(z_.data(), out_.data(), work_.data());
    const int nz = static_cast<int>(z_.size());
    for (int i = 0; i < n_; ++i) residuals[i] = out_[i];
    if (jacobians && jacobians[0]) {
      const int nf = static_cast<int>(free_.size());
      for (int i = 0; i < n_; ++i) {
        for (int k = 0; k < nf; ++k) jacobians[0][i * nf + k] = out_[n_ + i * nz + free_[k]];
      }
    }
    for (double v : out_) {
      if (!std::isfinite(v)) return false;  // Ceres shrinks the step
    }
    return true;
  }

 private:
  model::Tape tape_;
  mutable std::vector<double> z_;
  std::vector<int> free_;
  int n_;
  mutable std::vector<double> out_, work_;
};

// One expression that must be a finite real number at the operating point, and where to say so.
struct PointCheck {
  const GiNaC::ex* e;
  const SourcePosition* where;
  std::string what;
};

// `point` names the point in the message ("the operating point", "the trim's guess (…)").
[[noreturn]] void NotFiniteAt(const PointCheck& c, const std::string& point, const std::string& problem) {
  throw InputError(*c.where, c.what + " cannot be evaluated at " + point + ": " + problem);
}

// f, ∂f/∂x, ∂f/∂u and ∂h/∂x must be finite real numbers at the point, or every later stage
// fails without saying where (division by zero at x*, 10^400·x): reported at the dynamics entry
// (the outputs, whose positions the spec does not keep, at the operating point).
//
// First in double precision by the compiled tape, which never throws: GiNaC's subs() leaks the
// terms it was building when an evaluation throws (0^(-1), log(0)), so it must not be the test
// for the usual singularities. The simulator and the runtime evaluate these expressions in
// doubles too, so a value that is not a finite double there is unusable even if its exact value
// exists (exp(1000)·exp(−1000)). Then exactly, for what doubles cannot see (an exact zero of an
// irrational expression, complex values).
void CheckDefinedAt(const model::PlantSpec& spec, const model::PlantModel& model,
                    const OperatingPoint& op, const GiNaC::exmap& at, const std::string& point) {
  const auto& xs = model.state_names();
  const auto& us = model.input_names();
  std::vector<PointCheck> checks;
  for (int i = 0; i < model.n(); ++i) {
    const SourcePosition* where = &spec.dynamics_where[i];
    const std::string what = "the dynamics of '" + xs[i] + "'";
    checks.push_back({&model.f()[i], where, what});
    for (int j = 0; j < model.n(); ++j) {
      checks.push_back({&model.dfdx()(i, j), where, "the derivative by '" + xs[j] + "' of " + what});
    }
    for (int j = 0; j < model.m(); ++j) {
      checks.push_back({&model.dfdu()(i, j), where, "the derivative by '" + us[j] + "' of " + what});
    }
  }
  for (int i = 0; i < model.dhdx().rows; ++i) {
    for (int j = 0; j < model.n(); ++j) {
      checks.push_back({&model.dhdx()(i, j), &spec.operating_point.where,
                        "the derivative by '" + xs[j] + "' of output '" + spec.output_names.at(i) + "'"});
    }
  }

  std::vector<GiNaC::ex> outputs;
  outputs.reserve(checks.size());
  for (const auto& c : checks) outputs.push_back(*c.e);
  std::vector<GiNaC::symbol> z_symbols(model.x());
  z_symbols.insert(z_symbols.end(), model.u().begin(), model.u().end());
  std::vector<double> z(op.x.data(), op.x.data() + op.x.size());
  z.insert(z.end(), op.u.data(), op.u.data() + op.u.size());
  try {
    const model::Tape tape = model::Tape::Compile(outputs, z_symbols);
    std::vector<double> values(tape.num_outputs()), work(tape.workspace_size());
    tape.Evaluate(z.data(), values.data(), work.data());
    for (size_t k = 0; k < checks.size(); ++k) {
      if (!std::isfinite(values[k])) {
        NotFiniteAt(checks[k], point, "its value is not a finite double there (a division by zero, the log "
                               "or a fractional power of zero or of a negative number, or an overflow)");
      }
    }
  } catch (const std::invalid_argument&) {
    // Not compilable to doubles (e.g. a complex constant): the exact test below decides.
  }

  for (const auto& c : checks) {
    std::string problem;
    try {
      const double value = model::ToDouble(c.e->subs(at));
      if (!std::isfinite(value)) problem = "its value does not fit in a double";
    } catch (const std::exception& error) {  // GiNaC: exact 1/0; ToDouble: complex value
      problem = std::string("it is undefined there (") + error.what() + ")";
    }
    if (!problem.empty()) NotFiniteAt(c, point, problem);
  }
}

void Evaluate(const model::PlantSpec& spec, const model::PlantModel& model, OperatingPoint& op,
              const std::string& point = "the operating point") {
  const GiNaC::exmap at = model.PointMap(op.x_exact, op.u_exact);
  op.x = model::PlantModel::ToDouble(op.x_exact);
  op.u = model::PlantModel::ToDouble(op.u_exact);
  CheckDefinedAt(spec, model, op, at, point);
  std::vector<GiNaC::ex> residual;
  op.exact = true;
  for (const auto& fi : model.f()) {
    GiNaC::ex r = fi.subs(at);
    if (!GiNaC::is_a<GiNaC::numeric>(r) || !GiNaC::ex_to<GiNaC::numeric>(r).is_rational()) {
      op.exact = false;
    }
    residual.push_back(r);
  }
  for (const auto& v : op.x_exact) op.exact &= GiNaC::is_a<GiNaC::numeric>(v);
  for (const auto& v : op.u_exact) op.exact &= GiNaC::is_a<GiNaC::numeric>(v);
  op.residual = model::PlantModel::ToDouble(residual);
  op.residual_norm = op.residual.norm();
  const double scale = TermScale(model.f(), at);
  bool exactly_zero = true;
  for (const auto& r : residual) exactly_zero &= r.is_zero();
  op.is_equilibrium =
      exactly_zero || op.residual.lpNorm<Eigen::Infinity>() <= 1e-9 * std::max(1.0, scale);
}

// The trim tape's outputs at z = (x, u): f_i, then ∂f_i/∂z_j at n + i·nz + j.
struct TapeValues {
  Eigen::VectorXd f;  // n
  Eigen::MatrixXd J;  // n × nz, ∂f/∂z
  bool finite = true;  // every entry of f and J is a finite double
};

TapeValues EvaluateTrimTape(const model::Tape& tape, const std::vector<double>& z, int n) {
  const int nz = static_cast<int>(z.size());
  std::vector<double> out(tape.num_outputs()), work(tape.workspace_size());
  tape.Evaluate(z.data(), out.data(), work.data());
  TapeValues v;
  v.f = Eigen::Map<const Eigen::VectorXd>(out.data(), n);
  v.J = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(out.data() + n, n, nz);
  for (double value : out) v.finite = v.finite && std::isfinite(value);
  return v;
}

// z with its free entries replaced by `unknowns`.
std::vector<double> WithFree(std::vector<double> z, const std::vector<int>& free, const std::vector<double>& unknowns) {
  for (size_t k = 0; k < free.size(); ++k) z[free[k]] = unknowns[k];
  return z;
}

// TrimSummary's uniqueness fields: the numerical null space of J = ∂f/∂z_free at the point that
// trim returned.
void CountFreeDirections(const TapeValues& at, const std::vector<int>& free, int n, const model::PlantModel& model,
                         TrimSummary& trim) {
  const int k = static_cast<int>(free.size());
  Eigen::MatrixXd J(n, k);
  for (int c = 0; c < k; ++c) J.col(c) = at.J.col(free[c]);
  trim.free_names.clear();
  for (int c : free) trim.free_names.push_back(c < n ? model.state_names()[c] : model.input_names()[c - n]);
  if (!J.allFinite()) {  // the caller's point check has already thrown for a non-finite ∂f
    trim.jacobian_rank = 0;
    trim.free_directions = 0;
    return;
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J);
  const Eigen::VectorXd& sigma = svd.singularValues();
  const double sigma_max = sigma.size() ? sigma(0) : 0.0;
  trim.rank_tolerance = std::max(n, k) * std::numeric_limits<double>::epsilon() * sigma_max;
  trim.jacobian_rank = 0;
  for (Eigen::Index i = 0; i < sigma.size(); ++i) trim.jacobian_rank += sigma(i) > trim.rank_tolerance;
  trim.free_directions = k - trim.jacobian_rank;
}

// max Re λ(∂f/∂x) at the point (NaN when ∂f/∂x is not finite there).
double SpectralAbscissa(const TapeValues& at, int n) {
  const Eigen::MatrixXd A = at.J.leftCols(n);
  if (!A.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  const Eigen::EigenSolver<Eigen::MatrixXd> eig(A, /*computeEigenvectors=*/false);
  return eig.eigenvalues().real().maxCoeff();
}

// One solve of f(z) = 0 over the free unknowns of z, from `start`, with the trust-region
// `strategy` (Ceres' Levenberg–Marquardt or Powell's dogleg).
struct TrimRun {
  std::vector<double> unknowns;
  bool usable = false;
  int iterations = 0;
  double initial_residual = 0;                                  // ‖f‖₂ at the start
  double residual_inf = std::numeric_limits<double>::infinity();  // ‖f‖∞ at the end (doubles)
  std::string message;
};

TrimRun SolveTrim(const model::Tape& tape, const std::vector<double>& z, const std::vector<int>& free, int n,
                  const std::vector<double>& start, ceres::TrustRegionStrategyType strategy, int max_iterations) {
  TrimRun run;
  run.unknowns = start;
  ceres::Problem problem;
  problem.AddResidualBlock(new TrimCost(tape, z, free, n), nullptr, run.unknowns.data());
  ceres::Solver::Options solver_options;
  solver_options.max_num_iterations = max_iterations;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.trust_region_strategy_type = strategy;
  solver_options.function_tolerance = 1e-16;
  solver_options.gradient_tolerance = 1e-16;
  solver_options.parameter_tolerance = 1e-16;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  run.usable = summary.IsSolutionUsable();
  run.iterations = static_cast<int>(summary.iterations.size());
  run.initial_residual = std::sqrt(2 * summary.initial_cost);
  run.message = summary.message;
  const Eigen::VectorXd f = EvaluateTrimTape(tape, WithFree(z, free, run.unknowns), n).f;
  run.residual_inf = f.allFinite() ? f.lpNorm<Eigen::Infinity>() : std::numeric_limits<double>::infinity();
  return run;
}

// The radical-inverse (Halton) coordinate of `index` in `base`: a deterministic, evenly spread
// sequence in [0, 1).
double Halton(int index, int base) {
  double f = 1, r = 0;
  for (; index > 0; index /= base) {
    f /= base;
    r += f * (index % base);
  }
  return r;
}

std::vector<int> FirstPrimes(std::size_t count) {
  std::vector<int> primes;
  for (int c = 2; primes.size() < count; ++c) {
    bool prime = true;
    for (int p : primes) prime = prime && c % p != 0;
    if (prime) primes.push_back(c);
  }
  return primes;
}

}  // namespace

bool TrimOptions::IsValid(std::string* error) const {
  if (max_iterations < 1) {
    if (error) *error = "TrimOptions::max_iterations must be ≥ 1, is " + std::to_string(max_iterations);
    return false;
  }
  if (!(residual_tolerance > 0)) {
    if (error) *error = "TrimOptions::residual_tolerance must be > 0";
    return false;
  }
  return true;
}

OperatingPoint FindOperatingPoint(const model::PlantSpec& spec, const model::PlantModel& model,
                                  const TrimOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw PreconditionError("FindOperatingPoint: " + error);
  const auto& ops = spec.operating_point;
  OperatingPoint op;
  op.x_exact = ops.x;
  op.u_exact = ops.u;
  if (ops.kind == model::OperatingPointSpec::Kind::kExplicit) {
    Evaluate(spec, model, op);
    return op;
  }

  // Trim: z = (x, u); free entries start at the guess.
  const int n = model.n(), m = model.m();
  std::vector<GiNaC::symbol> z_symbols(model.x());
  z_symbols.insert(z_symbols.end(), model.u().begin(), model.u().end());
  std::vector<double> z(n + m);
  std::vector<int> free;
  for (int i = 0; i < n; ++i) {
    z[i] = ops.x_free[i] ? ops.x_guess[i] : model::ToDouble(ops.x[i]);
    if (ops.x_free[i]) free.push_back(i);
  }
  for (int j = 0; j < m; ++j) {
    z[n + j] = ops.u_free[j] ? ops.u_guess[j] : model::ToDouble(ops.u[j]);
    if (ops.u_free[j]) free.push_back(n + j);
  }
  std::vector<GiNaC::ex> outputs(model.f());
  for (int i = 0; i < n; ++i) {
    for (const auto& s : z_symbols) outputs.push_back(model.f()[i].diff(s));
  }
  const model::Tape tape = model::Tape::Compile(outputs, z_symbols);

  std::vector<double> guess;
  for (int k : free) guess.push_back(z[k]);
  // The point of a solve's unknowns, evaluated exactly (the solved doubles as exact rationals keep
  // A, B exactly computable); `point` names it in errors.
  auto point_at = [&](const std::vector<double>& unknowns, const std::string& point = "the operating point") {
    OperatingPoint p;
    p.x_exact = ops.x;
    p.u_exact = ops.u;
    for (size_t k = 0; k < free.size(); ++k) {
      const GiNaC::ex value = model::ExactRational(unknowns[k]);
      if (free[k] < n) {
        p.x_exact[free[k]] = value;
      } else {
        p.u_exact[free[k] - n] = value;
      }
    }
    Evaluate(spec, model, p, point);
    return p;
  };

  // 1. Levenberg–Marquardt from the guess; 2. when it stalls (a badly scaled, stiff f such as an
  // Arrhenius rate), Powell's dogleg from the guess, which is what MINPACK's hybrd does for a
  // square system. A guess where f or its Jacobian is not finite gives the solvers nothing to work
  // with (Ceres only logs it): it is skipped, and said so at its position if nothing else helps.
  const std::string from_guess = "Levenberg-Marquardt from the guess";
  const bool guess_defined = EvaluateTrimTape(tape, z, n).finite;
  TrimRun run;
  run.unknowns = guess;
  bool converged = false;
  std::string method = from_guess;
  std::string stalled;  // what the runs from the guess ended with, when neither converged
  if (guess_defined) {
    run = SolveTrim(tape, z, free, n, guess, ceres::LEVENBERG_MARQUARDT, options.max_iterations);
    op = point_at(run.unknowns);
    converged = run.usable && op.is_equilibrium;
    if (!converged) {
      const TrimRun dogleg = SolveTrim(tape, z, free, n, guess, ceres::DOGLEG, options.max_iterations);
      if (dogleg.usable && dogleg.residual_inf < run.residual_inf) {
        OperatingPoint p = point_at(dogleg.unknowns);
        if (p.is_equilibrium || p.residual_norm < op.residual_norm) {
          converged = p.is_equilibrium;
          op = std::move(p);
          run = dogleg;
          method = "Powell's dogleg from the guess (Levenberg-Marquardt stalled)";
        }
      }
      if (!converged) stalled = run.message;
    }
  }

  // 3. When every free unknown has bounds: search the box from deterministic starts, for a
  // solution when the guess gave none, and for the other steady states it holds.
  std::vector<std::pair<double, double>> box;
  for (int c : free) {
    const std::optional<model::Bounds>& b = c < n ? spec.states[c].bounds : spec.inputs[c - n].bounds;
    if (!b || !std::isfinite(b->lower) || !std::isfinite(b->upper) || !(b->lower < b->upper)) break;
    box.emplace_back(b->lower, b->upper);
  }
  const bool bounded = !free.empty() && box.size() == free.size() && options.multistart_starts > 0;
  auto scaled_distance = [&](const std::vector<double>& a, const std::vector<double>& b) {
    double d = 0;
    for (size_t k = 0; k < box.size(); ++k) d = std::max(d, std::abs(a[k] - b[k]) / (box[k].second - box[k].first));
    return d;
  };
  std::vector<TrimRun> roots;
  if (bounded) {
    const std::vector<int> primes = FirstPrimes(free.size());
    for (int s = 1; s <= options.multistart_starts; ++s) {
      std::vector<double> start(free.size());
      for (size_t k = 0; k < free.size(); ++k) {
        start[k] = box[k].first + Halton(s, primes[k]) * (box[k].second - box[k].first);
      }
      if (!EvaluateTrimTape(tape, WithFree(z, free, start), n).finite) continue;
      TrimRun r = SolveTrim(tape, z, free, n, start, ceres::DOGLEG, options.max_iterations);
      if (!r.usable || !(r.residual_inf <= 1e-9 * std::max(1.0, r.initial_residual))) continue;
      bool inside = true;
      for (size_t k = 0; k < box.size(); ++k) {
        const double slack = 1e-9 * (box[k].second - box[k].first);
        inside = inside && r.unknowns[k] >= box[k].first - slack && r.unknowns[k] <= box[k].second + slack;
      }
      bool known = false;
      for (const TrimRun& root : roots) known = known || scaled_distance(root.unknowns, r.unknowns) <= 1e-6;
      if (inside && !known) roots.push_back(std::move(r));
    }
  }
  if (!converged && !roots.empty()) {
    const TrimRun* nearest = &roots.front();
    for (const TrimRun& r : roots) {
      if (scaled_distance(r.unknowns, guess) < scaled_distance(nearest->unknowns, guess)) nearest = &r;
    }
    OperatingPoint p = point_at(nearest->unknowns);
    if (p.is_equilibrium) {
      converged = true;
      op = std::move(p);
      run = *nearest;
      method = "Powell's dogleg from a start in the bounds (the runs from the guess stalled)";
    }
  }
  if (!guess_defined && !converged) {
    // The point check names what is undefined there; the error belongs at the guess.
    std::string start;
    for (int c : free) {
      const std::string& name = c < n ? model.state_names()[c] : model.input_names()[c - n];
      start += (start.empty() ? "" : ", ") + name + " = " + fmt::format("{:.6g}", z[c]);
    }
    try {
      op = point_at(guess, "the trim's guess (" + start + "; 0 for a free variable the guess does not give)");
    } catch (const InputError& e) {
      throw InputError(ops.guess_where,
                       e.message() + "; give a guess where f and its derivatives are defined" +
                           (bounded ? " (no start in the bounds converged either)"
                                    : ", or bounds for the free variables, which are then searched"));
    }
  }
  for (const TrimRun& r : roots) {
    if (converged && scaled_distance(r.unknowns, run.unknowns) <= 1e-6) continue;
    const std::vector<double> at = WithFree(z, free, r.unknowns);
    SteadyState state;
    state.x = Eigen::Map<const Eigen::VectorXd>(at.data(), n);
    state.u = Eigen::Map<const Eigen::VectorXd>(at.data() + n, m);
    state.spectral_abscissa = SpectralAbscissa(EvaluateTrimTape(tape, at, n), n);
    state.stable = state.spectral_abscissa < 0;
    op.trim.other_steady_states.push_back(std::move(state));
  }

  const TapeValues at_point = EvaluateTrimTape(tape, WithFree(z, free, run.unknowns), n);
  CountFreeDirections(at_point, free, n, model, op.trim);
  op.trim.spectral_abscissa = SpectralAbscissa(at_point, n);
  op.trim.stable = op.trim.spectral_abscissa < 0;
  op.trim.attempted = true;
  op.trim.method = method;
  op.trim.multistart_starts = bounded ? options.multistart_starts : 0;
  op.trim.iterations = run.iterations;
  op.trim.initial_residual = run.initial_residual;
  op.trim.final_residual = op.residual_norm;
  op.trim.converged = converged;
  op.trim.message = op.trim.converged
                        ? (method == from_guess ? std::string("trim converged") : "trim converged by " + method)
                        : "trim did not reach an equilibrium: ‖f(x*, u*)‖ = " +
                              std::to_string(op.residual_norm) + " after " +
                              std::to_string(op.trim.iterations) + " iterations (" + stalled + ")" +
                              (bounded ? "; no solution either from " + std::to_string(options.multistart_starts) +
                                             " starts in the bounds"
                                       : "; give the free unknowns bounds to search them");
  return op;
}

}  // namespace stabilis::analysis
